//! Cuts for fidelity: the segmentation chosen by the decoration and the geometry together.
//!
//! The paper cuts where the gradient curve crosses ε (Eq. 1) and merges plain segments by
//! radius (Eq. 6); neither looks at the geometry, and a thin frieze whose crossings cluster is
//! dropped. Here the cuts are the optimal path over the curve's rows (a row boundary is a
//! possible cut; a band `[i, j)` of rows is a possible fragment):
//!
//! ```text
//! best[j] = min over i < j of  best[i] + price(i) + fragment + misfit · area(i, j)/A · (L2²(i, j) − 1)
//! ```
//!
//! - `L2²(i, j) − 1` is the predicted stretch of the band's least-squares frustum
//!   ([`band::RowTable::band`], O(1) from prefix sums); a band that folds is not allowed, nor
//!   one above the stretch bounds ([`Bounds`]) unless it holds a frieze (then it pays for its
//!   excess, [`Weights::penalty`], on its frustum of least stretch,
//!   [`band::RowTable::band_best`], and is trimmed to its frieze);
//! - `price(k)` is what a cut at boundary `k` slices ([`Decoration`]): dear inside decoration
//!   (rising with the curve), ten times dearer inside a frieze (a decorated run over less
//!   than [`OPEN_SHARE`] of the pot: cut only where nothing else avoids a fold) than in
//!   decoration painted all over, nearly free in plain clay, a little dearer near a frieze's
//!   edge than in the middle of a gap;
//! - a band holding two friezes (decorated runs at least `frieze_min` rows tall, apart by a
//!   plain gap of at least `gap_min` rows) is not allowed: every two neighbouring friezes are
//!   separated, and a frieze, however thin, is never dropped;
//! - `fragment` is a constant per fragment: no cut that the bound, the friezes or a clear gain
//!   in stretch do not ask for.
//!
//! Painted all over, every row is decoration: the cuts go to the least decorated rows, only as
//! many as the bound needs. Manual edits are constraints ([`Constraints`]): a kept cut is
//! forced, a removed one forbidden, and a band the user merged is free of the bound.
//!
//! The path runs over a coarse grid of candidate boundaries (every `B`-th, the middle of
//! every plain run, the decoration's local minima, the forced cuts; `B` keeps the grid near
//! [`Weights::coarse`] candidates), then each cut is moved to its best row within `B` of it.
//! When no path satisfies every constraint, every band may pass the bound, or turn a row
//! beyond the tilt limit (which leaves it out of the rollout), at a steep price
//! ([`Weights::penalty_open`]), and all decoration costs what a frieze does (the bound cannot
//! hold anyway: no decoration is cut for it); then the frieze separation and the extra cuts
//! are dropped, then the folding test ([`Relaxed`]).

pub mod band;
pub mod choose;

pub mod rows;

pub use band::{BandFit, RowSums, RowTable, Sample, exact_l2, stretch};

/// A turn of the profile between two rows sharper than this (radians) makes a candidate
/// boundary of the coarse pass.
const MIN_TURN: f64 = 1e-3;

/// A decorated run over at least this share of the pot's rows is decoration painted all
/// over, cut where the bound needs it; a shorter one is a frieze, kept whole.
pub const OPEN_SHARE: f64 = 0.75;

/// A cut through a frieze costs this many times the price of decoration painted all over
/// ([`Decoration::inside_sealed`]).
pub(crate) const SEALED_FACTOR: f64 = 10.0;

/// Weight of the L∞ excess beside the `L2² − 1` excess of a band over its bounds.
const LINF_WEIGHT: f64 = 0.1;

/// [`RowTable::band_best`]'s search: within this many radians of the least-squares angle, to
/// this tolerance.
const SEARCH_REACH: f64 = 0.5;
const SEARCH_TOL: f64 = 2e-3;

/// The stretch bounds of a fragment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Largest predicted L2 stretch of a fragment.
    pub max_l2: f64,
    /// Largest predicted L∞ stretch of a fragment.
    pub max_linf: f64,
    /// A row turned more than `π/2 − fold_margin` (radians) from its frustum folds.
    pub fold_margin: f64,
}

/// The costs of the path (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Cost of each fragment.
    pub fragment: f64,
    /// Weight of a band's `area share × (L2² − 1)`.
    pub misfit: f64,
    /// Weight of a band's `area share × excess` over its bounds when it holds a frieze
    /// (`excess = (L2² − max_l2²)⁺ + 0.1 (L∞ − max_linf)⁺`).
    pub penalty: f64,
    /// The same for a band without a frieze (which plain or open rows could cut further).
    pub penalty_open: f64,
    /// About this many candidate boundaries in the coarse pass (≥ 2).
    pub coarse: usize,
    /// A band with less than this share of the wall's area is no fragment.
    pub min_share: f64,
}

/// How the curve's rows are read: what is decoration, what is a frieze, and the price of a
/// cut at each row boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecorationParams {
    /// ε: rows above it are decoration.
    pub eps: f64,
    /// Plain runs shorter than this (rows) inside decoration are part of it (the gaps between
    /// rows of dots, a central stripe).
    pub gap_min: usize,
    /// Decorated runs at least this tall (rows) are friezes, kept whole and apart.
    pub frieze_min: usize,
    /// A plain boundary nearer than this (rows) to decoration costs up to `near_edge`,
    /// falling linearly to 0 at this distance (or the middle of a narrower gap).
    pub edge_margin: f64,
    /// Price of a cut through decoration: `in_decoration · (floor + G)`.
    pub in_decoration: f64,
    /// The floor of that price, so that a cut where `G` is near 0 still costs.
    pub floor: f64,
    /// Price of a plain cut at a frieze's edge.
    pub near_edge: f64,
}

/// The curve's rows read by [`DecorationParams`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decoration {
    /// Per row: inside decoration (after closing the narrow plain gaps).
    pub decorated: Vec<bool>,
    /// Per row: the frieze it belongs to, `u32::MAX` for none.
    pub frieze: Vec<u32>,
    /// Per frieze: is it kept whole (it covers less than [`OPEN_SHARE`] of the rows)? A
    /// decorated run over most of the pot (painted all over) is cut where the bound needs it.
    pub sealed: Vec<bool>,
    /// Per boundary `0..=n`: the price of a cut there (0 at the ends).
    pub price: Vec<f64>,
    /// Per boundary `k`: the first frieze row `≥ k` (`n` when none).
    next_frieze: Vec<usize>,
    /// Per boundary `k`: one past the last frieze row `< k` (0 when none).
    prev_frieze: Vec<usize>,
}

/// No frieze.
const NO_FRIEZE: u32 = u32::MAX;

impl Decoration {
    /// Reads the curve `g` (one value per row, bottom first).
    pub fn of(g: &[f64], p: &DecorationParams) -> Decoration {
        let n = g.len();
        let mut decorated: Vec<bool> = g.iter().map(|&v| v > p.eps).collect();
        // Close the plain runs narrower than gap_min next to decoration (at the pot's ends
        // too: the curve's end rows have no interior pixels).
        let runs = runs_of(&decorated);
        if runs.len() > 1 {
            for &(a, b, d) in &runs {
                if !d && b - a < p.gap_min {
                    decorated[a..b].iter_mut().for_each(|x| *x = true);
                }
            }
        }
        let runs = runs_of(&decorated);
        let mut frieze = vec![NO_FRIEZE; n];
        let mut sealed = Vec::new();
        for &(a, b, d) in &runs {
            if d && b - a >= p.frieze_min.max(1) {
                frieze[a..b]
                    .iter_mut()
                    .for_each(|x| *x = sealed.len() as u32);
                sealed.push(((b - a) as f64) < OPEN_SHARE * n as f64);
            }
        }
        let mut next_frieze = vec![n; n + 1];
        for k in (0..n).rev() {
            next_frieze[k] = if frieze[k] != NO_FRIEZE {
                k
            } else {
                next_frieze[k + 1]
            };
        }
        let mut prev_frieze = vec![0; n + 1];
        for k in 1..=n {
            prev_frieze[k] = if frieze[k - 1] != NO_FRIEZE {
                k
            } else {
                prev_frieze[k - 1]
            };
        }
        // Distance (rows) from each boundary to the nearest decorated row's middle.
        let mut below = vec![f64::INFINITY; n + 1];
        let mut last: Option<usize> = None;
        for k in 0..=n {
            if let Some(m) = last {
                below[k] = k as f64 - (m as f64 + 0.5);
            }
            if k < n && decorated[k] {
                last = Some(k);
            }
        }
        let mut above = vec![f64::INFINITY; n + 1];
        let mut next: Option<usize> = None;
        for k in (0..=n).rev() {
            if k < n && decorated[k] {
                next = Some(k);
            }
            if let Some(m) = next {
                above[k] = m as f64 + 0.5 - k as f64;
            }
        }
        let mut run_len = vec![0usize; n];
        for &(a, b, _) in &runs {
            run_len[a..b].iter_mut().for_each(|x| *x = b - a);
        }
        let mut price = vec![0.0; n + 1];
        for k in 1..n {
            let (lo, hi) = (k - 1, k);
            price[k] = if decorated[lo] || decorated[hi] {
                let gk = g[lo].max(g[hi]);
                let gk = if gk.is_finite() { gk.max(0.0) } else { 1.0 };
                p.in_decoration * (p.floor + gk)
            } else {
                let dist = below[k].min(above[k]);
                let margin = p.edge_margin.min(0.5 * run_len[hi] as f64).max(0.5);
                if dist.is_finite() {
                    p.near_edge * (1.0 - dist / margin).clamp(0.0, 1.0)
                } else {
                    0.0
                }
            };
        }
        Decoration {
            decorated,
            frieze,
            sealed,
            price,
            next_frieze,
            prev_frieze,
        }
    }

    /// Is boundary `k` inside a frieze kept whole (not decoration painted all over)?
    pub fn inside_sealed(&self, k: usize) -> bool {
        let n = self.rows();
        k > 0
            && k < n
            && self.frieze[k] != NO_FRIEZE
            && self.frieze[k - 1] == self.frieze[k]
            && self.sealed[self.frieze[k] as usize]
    }

    /// Do rows `[i, j)` hold a row of a frieze kept whole?
    pub fn holds_sealed(&self, i: usize, j: usize) -> bool {
        let mut k = self.next_frieze[i.min(self.rows())];
        while k < j {
            let id = self.frieze[k];
            if self.sealed[id as usize] {
                return true;
            }
            // Past this frieze.
            while k < j && self.frieze[k] == id {
                k += 1;
            }
            k = self.next_frieze[k.min(self.rows())];
        }
        false
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.decorated.len()
    }

    /// Do rows `[i, j)` hold (parts of) two different friezes?
    pub fn two_friezes(&self, i: usize, j: usize) -> bool {
        let (a, b) = (self.next_frieze[i], self.prev_frieze[j]);
        a < j && b > i && self.frieze[a] != self.frieze[b - 1]
    }
}

/// The runs of equal values of `v`: `(start, end, value)`.
fn runs_of(v: &[bool]) -> Vec<(usize, usize, bool)> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=v.len() {
        if k == v.len() || v[k] != v[start] {
            out.push((start, k, v[start]));
            start = k;
        }
    }
    out
}

/// Manual edits and the checks' findings, as constraints on the path.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Constraints {
    /// Boundaries that must be cuts.
    pub forced: Vec<usize>,
    /// Per boundary `0..=n`: no cut there (empty: none forbidden).
    pub forbidden: Vec<bool>,
    /// Per row: a band holding such a row (one the user merged) is free of the stretch bound
    /// and of the frieze separation (empty: none).
    pub exempt: Vec<bool>,
    /// Row ranges `[a, b)` that must not lie in one band (a fragment the check after
    /// unrolling found over the bound).
    pub split: Vec<(usize, usize)>,
}

/// Which constraints the solution had to drop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Relaxed {
    /// None.
    #[default]
    None,
    /// Some fragment is over the stretch bound: one holding a frieze kept whole, or, when no
    /// path keeps the bound, any (each paying for its excess).
    Bound,
    /// The frieze separation and the check's extra cuts (no path kept them without folding).
    Separation,
    /// Also the folding test.
    Folding,
}

/// The chosen cuts.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Boundaries, increasing, in `1..n`.
    pub cuts: Vec<usize>,
    /// Each band's fit (`cuts.len() + 1` of them).
    pub bands: Vec<BandFit>,
    /// The constraints the solution had to drop.
    pub relaxed: Relaxed,
    /// The path's total cost.
    pub cost: f64,
}

/// What a band is to the path at one level of relaxation.
enum Verdict {
    Cost(f64),
    /// Not allowed.
    Skip,
    /// Not allowed, nor any longer band ending at the same boundary.
    Stop,
}

/// The optimal cuts for the rows of `table` read as `deco` (the same rows), under `cons`.
pub fn solve(
    table: &RowTable,
    deco: &Decoration,
    cons: &Constraints,
    bounds: &Bounds,
    weights: &Weights,
) -> Solution {
    let n = table.rows().min(deco.rows());
    if n == 0 {
        return Solution {
            cuts: Vec::new(),
            bands: vec![table.band(0, 0, bounds.fold_margin)],
            relaxed: Relaxed::None,
            cost: 0.0,
        };
    }
    let mut forced: Vec<usize> = cons
        .forced
        .iter()
        .copied()
        .filter(|&k| k > 0 && k < n)
        .collect();
    forced.sort_unstable();
    forced.dedup();
    let mut exempt_prefix = vec![0usize; n + 1];
    for k in 0..n {
        exempt_prefix[k + 1] = exempt_prefix[k] + usize::from(cons.exempt.get(k) == Some(&true));
    }
    let total = table.total_area().max(f64::MIN_POSITIVE);
    let margin = bounds.fold_margin;
    let limit = bounds.max_l2 * bounds.max_l2 - 1.0;
    // Decoration within a frieze with plain rows either side is cut only where nothing else
    // avoids a fold, at this many times the price of other decoration.
    // When no path keeps the bound (scan debris, a turn within a few rows), no decoration is
    // cut for it at the price of a frieze either.
    let price = |k: usize, level: Relaxed| -> f64 {
        let p = deco.price[k];
        let decorated = k > 0 && k < n && (deco.decorated[k - 1] || deco.decorated[k]);
        let dear = match level {
            Relaxed::None => deco.inside_sealed(k),
            Relaxed::Bound => decorated,
            _ => false,
        };
        if dear { p * SEALED_FACTOR } else { p }
    };
    let verdict = |i: usize, j: usize, level: Relaxed| -> Verdict {
        let exempt = exempt_prefix[j] > exempt_prefix[i];
        if level < Relaxed::Separation {
            if cons.split.iter().any(|&(a, b)| i <= a && j >= b) {
                return Verdict::Stop;
            }
            if !exempt && deco.two_friezes(i, j) {
                return if exempt_prefix[j] == 0 {
                    Verdict::Stop
                } else {
                    Verdict::Skip
                };
            }
        }
        // The bound is a price: steep for a band that could be cut further, lower for one
        // holding a frieze (cut only at a far higher price: it keeps its stretch, and its
        // fragment is trimmed to it).
        let frieze = deco.holds_sealed(i, j);
        let weight = if exempt {
            0.0
        } else if frieze {
            weights.penalty
        } else {
            weights.penalty_open
        };
        let excess = |f: &BandFit| {
            (f.l2_sq_minus_1 - limit).max(0.0) + LINF_WEIGHT * (f.linf - bounds.max_linf).max(0.0)
        };
        // Without a frieze, the bound holds unless no path keeps it.
        let hard = !exempt && !frieze && level < Relaxed::Bound;
        let cap = if hard { bounds.max_l2 } else { f64::INFINITY };
        let Some(mut f) = table.band_within(i, j, margin, cap) else {
            return Verdict::Skip;
        };
        if hard && f.linf > bounds.max_linf {
            return Verdict::Skip;
        }
        // Over the bound or folding with a frieze: the frustum of least stretch may do.
        if frieze && weight > 0.0 && (excess(&f) > 0.0 || f.folds) {
            let best = table.band_best(i, j, margin, SEARCH_REACH, SEARCH_TOL);
            if (best.folds, excess(&best)) < (f.folds, excess(&f)) {
                f = best;
            }
        }
        // Past the apex is a fold; a row turned from the frustum beyond the tilt limit is left
        // out of the rollout (the tilt test): when no path avoids it, a steep price.
        let turned = f.folds && !f.past_apex;
        if level < Relaxed::Folding && (f.past_apex || (turned && level < Relaxed::Bound)) {
            return Verdict::Skip;
        }
        let share = f.area / total;
        // A sliver of wall is no fragment (unless the user asks for it).
        if share < weights.min_share && !exempt && level < Relaxed::Folding {
            return Verdict::Skip;
        }
        let turn_price = if turned && level < Relaxed::Folding {
            weights.penalty_open * share
        } else {
            0.0
        };
        Verdict::Cost(
            weights.fragment
                + weights.misfit * share * f.l2_sq_minus_1
                + weight * share * excess(&f)
                + turn_price,
        )
    };
    let step = n.div_ceil(weights.coarse.max(2)).max(1);
    for level in [
        Relaxed::None,
        Relaxed::Bound,
        Relaxed::Separation,
        Relaxed::Folding,
    ] {
        let forbidden = |k: usize| cons.forbidden.get(k).copied().unwrap_or(false);
        let candidates = candidates(table, deco, &forced, step, n, &forbidden);
        let cut_price = |k: usize| price(k, level);
        let Some((mut cuts, _)) = shortest_path(&candidates, &forced, &cut_price, &verdict, level)
        else {
            continue;
        };
        refine(
            &mut cuts, &forced, step, n, &cut_price, &forbidden, &verdict, level,
        );
        if prune(&mut cuts, &forced, n, &cut_price, &verdict, level) {
            refine(
                &mut cuts, &forced, step, n, &cut_price, &forbidden, &verdict, level,
            );
        }
        let mut bands = Vec::with_capacity(cuts.len() + 1);
        let mut cost = 0.0;
        let mut at = 0;
        let mut over = false;
        for &e in cuts.iter().chain(std::iter::once(&n)) {
            let f = table.band_best(at, e, margin, SEARCH_REACH, SEARCH_TOL);
            let exempt = exempt_prefix[e] > exempt_prefix[at];
            over |= !exempt && (f.l2_sq_minus_1 > limit || f.linf > bounds.max_linf);
            bands.push(f);
            if let Verdict::Cost(c) = verdict(at, e, level) {
                cost += c;
            }
            cost += cut_price(at);
            at = e;
        }
        return Solution {
            cuts,
            bands,
            relaxed: if over {
                level.max(Relaxed::Bound)
            } else {
                level
            },
            cost,
        };
    }
    // Unreachable in practice (the last level allows every band between forced cuts).
    Solution {
        bands: vec![table.band(0, n, bounds.fold_margin)],
        cuts: forced,
        relaxed: Relaxed::Folding,
        cost: f64::INFINITY,
    }
}

/// The coarse pass's boundaries: `0`, `n`, every `step`-th, the middle of every plain run,
/// the decoration's local minima of price and the profile's sharpest turns (each over
/// `step` either side) and the forced ones, without the forbidden ones; increasing.
fn candidates(
    table: &RowTable,
    deco: &Decoration,
    forced: &[usize],
    step: usize,
    n: usize,
    forbidden: &dyn Fn(usize) -> bool,
) -> Vec<usize> {
    let mut c: Vec<usize> = (0..=n).step_by(step).collect();
    c.push(n);
    for &(a, b, d) in &runs_of(&deco.decorated) {
        if !d && a > 0 && b < n {
            c.push((a + b) / 2);
        }
    }
    let reach = step;
    for k in 1..n {
        if deco.decorated[k - 1] || deco.decorated[k] {
            let lo = k.saturating_sub(reach).max(1);
            let hi = (k + reach).min(n - 1);
            let p = deco.price[k];
            if (lo..=hi).all(|m| deco.price[m] >= p) {
                c.push(k);
            }
        }
    }
    // The turn of the profile at each boundary: the change of the rows' mean tangent angle.
    let turn: Vec<f64> = (0..=n)
        .map(
            |k| match (k.checked_sub(1).and_then(|a| table.mean(a)), table.mean(k)) {
                (Some(a), Some(b)) => (b.psi - a.psi).abs(),
                _ => 0.0,
            },
        )
        .collect();
    for k in 1..n {
        let lo = k.saturating_sub(reach).max(1);
        let hi = (k + reach).min(n - 1);
        if turn[k] > MIN_TURN && (lo..=hi).all(|m| turn[m] <= turn[k]) {
            c.push(k);
        }
    }
    c.extend_from_slice(forced);
    c.sort_unstable();
    c.dedup();
    c.retain(|&k| k == 0 || k == n || forced.contains(&k) || !forbidden(k));
    c
}

/// The shortest path from boundary 0 to `n` over `cand` (increasing, from 0 to `n`),
/// through every forced boundary: the cuts and the cost, `None` when no path is allowed.
fn shortest_path(
    cand: &[usize],
    forced: &[usize],
    price: &dyn Fn(usize) -> f64,
    verdict: &dyn Fn(usize, usize, Relaxed) -> Verdict,
    level: Relaxed,
) -> Option<(Vec<usize>, f64)> {
    let m = cand.len();
    let mut best = vec![f64::INFINITY; m];
    let mut from = vec![usize::MAX; m];
    best[0] = 0.0;
    // The last forced candidate at or before each candidate.
    let mut last_forced = vec![0usize; m];
    for jj in 1..m {
        last_forced[jj] = if forced.binary_search(&cand[jj - 1]).is_ok() {
            jj - 1
        } else {
            last_forced[jj - 1]
        };
    }
    for jj in 1..m {
        let j = cand[jj];
        for ii in (last_forced[jj]..jj).rev() {
            if !best[ii].is_finite() {
                continue;
            }
            let i = cand[ii];
            match verdict(i, j, level) {
                Verdict::Stop => break,
                Verdict::Skip => {}
                Verdict::Cost(c) => {
                    let total = best[ii] + c + price(i);
                    if total < best[jj] {
                        best[jj] = total;
                        from[jj] = ii;
                    }
                }
            }
        }
    }
    if !best[m - 1].is_finite() {
        return None;
    }
    let mut cuts = Vec::new();
    let mut at = from[m - 1];
    while at != 0 && at != usize::MAX {
        cuts.push(cand[at]);
        at = from[at];
    }
    cuts.reverse();
    Some((cuts, best[m - 1]))
}

/// Moves each cut that is not forced to its cheapest boundary within `step − 1` of it (between
/// its neighbours, not forbidden, both bands allowed), twice over.
#[allow(clippy::too_many_arguments)]
fn refine(
    cuts: &mut [usize],
    forced: &[usize],
    step: usize,
    n: usize,
    price: &dyn Fn(usize) -> f64,
    forbidden: &dyn Fn(usize) -> bool,
    verdict: &dyn Fn(usize, usize, Relaxed) -> Verdict,
    level: Relaxed,
) {
    if step <= 1 {
        return;
    }
    let cost = |lo: usize, x: usize, hi: usize| -> Option<f64> {
        let a = match verdict(lo, x, level) {
            Verdict::Cost(c) => c,
            _ => return None,
        };
        let b = match verdict(x, hi, level) {
            Verdict::Cost(c) => c,
            _ => return None,
        };
        Some(a + b + price(x))
    };
    for _ in 0..2 {
        for q in 0..cuts.len() {
            let c = cuts[q];
            if forced.binary_search(&c).is_ok() {
                continue;
            }
            let lo = if q == 0 { 0 } else { cuts[q - 1] };
            let hi = cuts.get(q + 1).copied().unwrap_or(n);
            let Some(mut best) = cost(lo, c, hi) else {
                continue;
            };
            let (from, to) = (
                (c + 1).saturating_sub(step).max(lo + 1),
                (c + step - 1).min(hi - 1),
            );
            for x in from..=to {
                if x == c || forbidden(x) {
                    continue;
                }
                if let Some(v) = cost(lo, x, hi)
                    && v < best
                {
                    best = v;
                    cuts[q] = x;
                }
            }
        }
    }
}

/// Removes every cut that is not forced whose removal lowers the path's cost (the coarse grid
/// may need two cuts where one between its candidates does); whether any was removed.
fn prune(
    cuts: &mut Vec<usize>,
    forced: &[usize],
    n: usize,
    price: &dyn Fn(usize) -> f64,
    verdict: &dyn Fn(usize, usize, Relaxed) -> Verdict,
    level: Relaxed,
) -> bool {
    let cost = |a: usize, b: usize| match verdict(a, b, level) {
        Verdict::Cost(c) => Some(c),
        _ => None,
    };
    let mut removed = false;
    let mut q = 0;
    while q < cuts.len() {
        let c = cuts[q];
        let lo = if q == 0 { 0 } else { cuts[q - 1] };
        let hi = cuts.get(q + 1).copied().unwrap_or(n);
        if forced.binary_search(&c).is_err()
            && let (Some(a), Some(b), Some(m)) = (cost(lo, c), cost(c, hi), cost(lo, hi))
            && m < a + b + price(c)
        {
            cuts.remove(q);
            removed = true;
            continue;
        }
        q += 1;
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::band::tests::{profile_samples, table};
    use super::*;

    fn deco_params(eps: f64) -> DecorationParams {
        DecorationParams {
            eps,
            gap_min: 4,
            frieze_min: 4,
            edge_margin: 6.0,
            in_decoration: 1.0,
            floor: 0.05,
            near_edge: 1e-3,
        }
    }

    fn bounds(max_l2: f64) -> Bounds {
        Bounds {
            max_l2,
            max_linf: 1.5,
            fold_margin: 0.05,
        }
    }

    fn weights(coarse: usize) -> Weights {
        Weights {
            fragment: 2e-3,
            misfit: 1.0,
            penalty: 10.0,
            penalty_open: 100.0,
            coarse,
            min_share: 1e-3,
        }
    }

    /// The rows of `r(h)` over `[0, height]` with the curve `g`.
    fn setup(r: &dyn Fn(f64) -> f64, height: f64, g: &[f64]) -> (RowTable, Decoration) {
        let rows = g.len();
        let t = table(&profile_samples(r, 0.0, height, rows), rows, 0.0, height);
        (t, Decoration::of(g, &deco_params(0.25)))
    }

    #[test]
    fn one_exact_frustum_is_one_fragment() {
        for coarse in [1000, 50] {
            let (t, d) = setup(&|h| 40.0 + 0.3 * h, 100.0, &[0.0; 400]);
            let s = solve(
                &t,
                &d,
                &Constraints::default(),
                &bounds(1.001),
                &weights(coarse),
            );
            assert!(s.cuts.is_empty(), "{:?}", s.cuts);
            assert_eq!(s.relaxed, Relaxed::None);
            assert!(s.bands[0].l2_sq_minus_1 < 1e-12);
        }
    }

    #[test]
    fn two_frustums_meeting_at_a_kink_are_cut_at_the_kink() {
        // Kink at h = 37 of 100, rows of 0.25: boundary 148.
        let r = |h: f64| {
            if h < 37.0 {
                50.0 + 0.5 * h
            } else {
                68.5 - 0.4 * (h - 37.0)
            }
        };
        for coarse in [1000, 64] {
            let (t, d) = setup(&r, 100.0, &[0.0; 400]);
            let s = solve(
                &t,
                &d,
                &Constraints::default(),
                &bounds(1.005),
                &weights(coarse),
            );
            assert_eq!(s.cuts, vec![148], "coarse {coarse}");
            assert!(s.bands.iter().all(|b| b.l2_sq_minus_1 < 1e-9));
        }
    }

    /// A cylinder's curve with friezes at `bands` (row ranges, value 1) and, in the thin
    /// frieze `dots`, a dotted motif: 1 over its middle third only, 0.2 elsewhere in it.
    fn banded_curve(n: usize, bands: &[(usize, usize)], dots: (usize, usize)) -> Vec<f64> {
        let mut g = vec![0.02; n];
        for &(a, b) in bands {
            g[a..b].iter_mut().for_each(|v| *v = 1.0);
        }
        let third = (dots.1 - dots.0) / 3;
        // Touching dots: the curve dips between their rows.
        for (k, v) in g
            .iter_mut()
            .enumerate()
            .take(dots.1 - third)
            .skip(dots.0 + third)
        {
            *v = if (k - dots.0) % 6 < 4 { 0.9 } else { 0.1 };
        }
        g
    }

    #[test]
    fn cylinder_with_plain_gaps_is_cut_in_the_gaps_and_keeps_each_frieze_whole() {
        let n = 600;
        let bands = [(40, 140), (200, 320), (460, 560)];
        let dots = (360, 408);
        let g = banded_curve(n, &bands, dots);
        for coarse in [1000, 128] {
            let (t, d) = setup(&|_| 50.0, 150.0, &g);
            let s = solve(
                &t,
                &d,
                &Constraints::default(),
                &bounds(1.005),
                &weights(coarse),
            );
            let mut friezes: Vec<(usize, usize)> = bands.to_vec();
            friezes.push((dots.0 + 16, dots.1 - 16));
            friezes.sort();
            // One cut between every two neighbouring friezes, inside the gap, none elsewhere.
            assert_eq!(s.cuts.len(), friezes.len() - 1, "{:?}", s.cuts);
            for (c, pair) in s.cuts.iter().zip(friezes.windows(2)) {
                assert!(
                    *c >= pair[0].1 && *c <= pair[1].0,
                    "cut {c} between {pair:?}"
                );
            }
            assert_eq!(s.relaxed, Relaxed::None);
        }
    }

    #[test]
    fn a_foot_turned_under_never_shares_a_band_that_folds() {
        // A foot narrowing upward steeply (r' = −3 over 10 mm) under a body widening upward.
        let r = |h: f64| {
            if h < 10.0 {
                60.0 - 3.0 * h
            } else {
                30.0 + 1.0 * (h - 10.0)
            }
        };
        let g = vec![0.0; 300];
        let (t, d) = setup(&r, 60.0, &g);
        for max_l2 in [1.005, f64::INFINITY] {
            let b = Bounds {
                max_linf: f64::INFINITY,
                ..bounds(max_l2)
            };
            let s = solve(&t, &d, &Constraints::default(), &b, &weights(100));
            assert!(s.relaxed < Relaxed::Folding);
            assert!(s.bands.iter().all(|b| !b.folds), "{s:?}");
            assert_eq!(s.cuts.len(), 1);
            assert!((s.cuts[0] as i64 - 50).abs() <= 1, "{:?}", s.cuts);
        }
    }

    /// The fewest bands of at most `max_l2` over rows `0..n` (brute force over every row).
    fn fewest_bands(t: &RowTable, n: usize, b: &Bounds) -> usize {
        let mut best = vec![usize::MAX; n + 1];
        best[0] = 0;
        for j in 1..=n {
            for i in 0..j {
                let f = t.band(i, j, b.fold_margin);
                if best[i] != usize::MAX && !f.folds && f.l2() <= b.max_l2 && f.linf <= b.max_linf {
                    best[j] = best[j].min(best[i] + 1);
                }
            }
        }
        best[n]
    }

    #[test]
    fn painted_all_over_is_cut_at_the_curves_minima_as_few_times_as_the_bound_needs() {
        // A strongly curved profile, decorated everywhere, with dips of the curve every 40
        // rows (the gaps between motifs).
        let n = 400;
        let r = |h: f64| 30.0 + 25.0 * (h / 120.0 * std::f64::consts::PI).sin() + 0.002 * h * h;
        let g: Vec<f64> = (0..n)
            .map(|k| 0.7 + 0.25 * ((k as f64 - 20.0) / 40.0 * std::f64::consts::TAU).cos())
            .collect();
        // Minima at rows 0, 40, 80, …: boundaries 40 k (the dips are between rows 40k−1, 40k).
        let (t, d) = setup(&r, 120.0, &g);
        assert!(d.decorated.iter().all(|&x| x));
        let b = bounds(1.005);
        let s = solve(&t, &d, &Constraints::default(), &b, &weights(1000));
        assert_eq!(s.relaxed, Relaxed::None);
        assert_eq!(s.cuts.len() + 1, fewest_bands(&t, n, &b), "{:?}", s.cuts);
        assert!(!s.cuts.is_empty());
        for &c in &s.cuts {
            assert!(c % 40 <= 1 || c % 40 >= 39, "cut {c} is not at a minimum");
        }
        for f in &s.bands {
            assert!(f.l2() <= 1.005 && f.linf <= 1.5 && !f.folds, "{f:?}");
        }
    }

    #[test]
    fn manual_edits_are_constraints() {
        let n = 600;
        let bands = [(40, 140), (200, 320), (460, 560)];
        let g = banded_curve(n, &bands, (360, 408));
        let (t, d) = setup(&|_| 50.0, 150.0, &g);
        let free = solve(
            &t,
            &d,
            &Constraints::default(),
            &bounds(1.005),
            &weights(128),
        );
        // A forced cut is kept; a removed one's gap forbidden with its row exempt: the two
        // friezes either side share a fragment.
        let gap = free.cuts[0];
        let mut forbidden = vec![false; n + 1];
        forbidden[140..=200].iter_mut().for_each(|x| *x = true);
        let mut exempt = vec![false; n];
        exempt[gap] = true;
        let cons = Constraints {
            forced: vec![250],
            forbidden,
            exempt,
            split: Vec::new(),
        };
        let s = solve(&t, &d, &cons, &bounds(1.005), &weights(128));
        assert!(s.cuts.contains(&250), "{:?}", s.cuts);
        assert!(
            !s.cuts.iter().any(|&c| (140..=200).contains(&c)),
            "{:?}",
            s.cuts
        );
        assert_eq!(
            s.cuts.len(),
            free.cuts.len(),
            "{:?} vs {:?}",
            s.cuts,
            free.cuts
        );
        // A range that must be split gets a cut inside it.
        let cons = Constraints {
            split: vec![(220, 300)],
            ..Constraints::default()
        };
        let s = solve(&t, &d, &cons, &bounds(1.005), &weights(128));
        assert!(s.cuts.iter().any(|&c| c > 220 && c < 300), "{:?}", s.cuts);
    }
}
