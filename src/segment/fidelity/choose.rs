//! The fidelity segmentation of a prepared model: its rows (computed once per model), the
//! manual edits as constraints, the solve, and the exact check over the triangles.
//!
//! # The check
//!
//! The solve predicts each band's stretch from row sums. Every band is then measured exactly
//! over its own wall triangles on the frustum the solve fitted ([`check_bands`]: each
//! triangle's singular values `σc = r/r_f`, `σm = 1/cos θ` and the equal-area scaling, the
//! tilted facets left out as the pipeline leaves them out). A band whose exact L2 is over the
//! bound, or in which triangles fold, must be split: its middle half may not lie in one band
//! ([`Constraints::split`]), and the path is solved again, at most [`CHECK_ROUNDS`] times.
//! The check is analytic per triangle, not the unrolled mesh's measure: it reads the wall
//! once (about a millisecond at 100k triangles), which keeps a re-cut within the TUI's budget.

use super::rows::{BandCheck, RowGrid, TriSample, check_bands, row_table, wall_samples};
use super::{
    BandFit, Bounds, Constraints, Decoration, DecorationParams, Relaxed, RowTable, Solution,
    Weights, solve,
};
use crate::analysis::curve::GradientCurve;
use crate::develop::frustum::Frustum;
use crate::mesh::Mesh;
use crate::params::{CUT_MATCH_FRAC, Params, cut_listed};
use crate::segment::merge::Group;
use glam::DVec2;

/// Rounds of the check after the first solve.
pub const CHECK_ROUNDS: usize = 3;

/// Cost of each fragment (in units of the whole wall's `L2² − 1`).
pub const FRAGMENT_COST: f64 = 2e-3;

/// Price of a cut through decoration: `DECORATION_PRICE · (DECORATION_FLOOR + G)`, far above
/// any fragment's misfit: decoration is cut only where the bound needs it.
pub const DECORATION_PRICE: f64 = 1.0;
/// The floor in [`DECORATION_PRICE`]'s price: a cut where the curve is near 0 inside decoration still costs.
pub const DECORATION_FLOOR: f64 = 0.05;

/// Price of a plain cut at a frieze's edge (falling to 0 at [`Params::min_band_pct`] from it,
/// or at the middle of a narrower gap).
pub const EDGE_PRICE: f64 = 1e-3;

/// Weight of a fragment's stretch over the bound, where it may pass it (see
/// [`Weights::penalty`]): a frieze on a strongly curved profile is kept whole, and its
/// fragment trimmed to it.
pub const OVER_BOUND_WEIGHT: f64 = 10.0;

/// The same for a fragment without a frieze, which cuts in plain or open rows could bring
/// within the bound ([`Weights::penalty_open`]).
pub const OVER_BOUND_OPEN_WEIGHT: f64 = 100.0;

/// A band with less of the wall's area than this share is no fragment.
pub const MIN_SHARE: f64 = 1e-2;

/// About this many candidate boundaries in the solve's regular grid (the coarse pass adds
/// the plain gaps' middles, the decoration's minima and the profile's turns).
pub const COARSE_CANDIDATES: usize = 100;

/// A part of a triangle turned more than this (degrees) from its row's mean tangent is left
/// out of the rows (see [`row_table`]).
pub const OFF_WALL_DEG: f64 = 75.0;

/// Rows whose curve is at most this fraction of ε are plain clay, where a cut is free and two
/// friezes part: between it and ε lie the weak parts of decoration (a dragon's sparse clouds)
/// that a cut still slices.
pub const PLAIN_FRACTION: f64 = 0.5;

/// A plain run's width, for the narrowest gap that parts two friezes, is measured out to
/// where the curve reaches this fraction of ε (between [`PLAIN_FRACTION`] and 1): a dip
/// whose plain floor is just under the narrowest gap at one ε is not closed at a slightly
/// lower one (the dragon jar's dip between its frieze and its neck band: 3.5 mm of rows at
/// most half of ε = 0.304, 4.7 mm at ε = 0.317, 7 mm out to three quarters of either).
pub const GAP_FRACTION: f64 = 0.75;

/// What the fidelity segmentation needs of a wall, computed once per model.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// The curve's rows (`None`: fewer than two, no cut possible).
    pub grid: Option<RowGrid>,
    /// The wall's row sums.
    pub table: RowTable,
    /// The wall's triangles as samples (for the check), those the rows leave out with
    /// weight 0.
    pub tris: Vec<TriSample>,
    /// The wall's facing `σ` (±1): its triangles face the way of `σ (n·ρ̂)`.
    pub facing: f64,
    /// `tris` sorted by centroid height, made the first time a re-cut needs it (the measured
    /// last step of [`choose`]) and kept for the next ones.
    by_height: std::sync::OnceLock<Vec<TriSample>>,
    /// The last cuts chosen with no cut switched off, and what they were chosen for: a re-cut
    /// that switches cuts off keeps the others ([`choose`]) and reads them from here.
    base: BaseCuts,
}

/// The cuts of the last [`choose`] with no cut switched off, with its parameters and `ε`.
#[derive(Debug, Default)]
struct BaseCuts(std::sync::Mutex<Option<(Params, u64, Vec<f64>)>>);

impl Clone for BaseCuts {
    fn clone(&self) -> BaseCuts {
        BaseCuts(std::sync::Mutex::new(
            self.0.lock().map_or(None, |g| g.clone()),
        ))
    }
}

impl Inputs {
    /// The inputs of `wall` (local coordinates) over the rows of `curve`, heights scaled by
    /// the pot's `height`.
    pub fn of(wall: &Mesh, curve: &GradientCurve, height: f64) -> Inputs {
        Inputs::of_samples(
            wall_samples(&wall.positions, &wall.triangles),
            curve,
            height,
        )
    }

    /// [`Inputs::of`] from the wall's samples and facing ([`wall_samples`]).
    pub fn of_samples(
        (tris, facing): (Vec<TriSample>, f64),
        curve: &GradientCurve,
        height: f64,
    ) -> Inputs {
        let grid = RowGrid::of(&curve.heights);
        let scale = if height > 0.0 && height.is_finite() {
            height
        } else {
            1.0
        };
        let cos_keep = OFF_WALL_DEG.to_radians().cos();
        let (table, tris) = match &grid {
            Some(g) => {
                let (table, mean) = row_table(&tris, g, 0.5 * scale, scale, cos_keep);
                // The check measures what the rows hold: a triangle turned from its row's
                // mean tangent is left out of it too (no cut changes its stretch).
                let tris = tris
                    .into_iter()
                    .map(|mut t| {
                        if t.at.tangent.dot(mean[g.row_of(t.at.h)]) < cos_keep {
                            t.at.w = 0.0;
                        }
                        t
                    })
                    .collect();
                (table, tris)
            }
            None => (RowTable::default(), tris),
        };
        Inputs {
            grid,
            table,
            tris,
            facing,
            by_height: std::sync::OnceLock::new(),
            base: BaseCuts::default(),
        }
    }

    /// [`Inputs::tris`] sorted by centroid height (a stable sort, made once).
    fn tris_by_height(&self) -> &[TriSample] {
        self.by_height.get_or_init(|| {
            let mut tris = self.tris.clone();
            tris.sort_by(|a, b| a.at.h.total_cmp(&b.at.h));
            tris
        })
    }
}

/// The chosen cuts and what was found on the way.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Choice {
    /// The cuts (heights, increasing).
    pub cuts: Vec<f64>,
    /// Which constraints had to be dropped.
    pub relaxed: Relaxed,
    /// Per band, the solve's prediction and the exact check.
    pub bands: Vec<BandFit>,
    /// Per band, the exact figures over its triangles ([`BandCheck`]).
    pub checks: Vec<BandCheck>,
    /// Solves run (1 + the check's rounds).
    pub solves: usize,
    /// The wall's facing ([`Inputs::facing`]): the tilt test leaves out the facets facing
    /// away from their frustum.
    pub facing: f64,
    /// Per band, its frustum of least stretch ([`generator`]), `None` where the pipeline's own
    /// least-squares fit stands (a band without area, a line within 30° of horizontal).
    pub frusta: Vec<Option<Frustum>>,
}

/// The fidelity cuts of the wall of `inputs` for `params`, with ε `eps` on `curve`, a pot of
/// `height` model units and `mm_per_unit` mm of the pot per model unit.
pub fn choose(
    inputs: &Inputs,
    curve: &GradientCurve,
    eps: f64,
    params: &Params,
    height: f64,
    mm_per_unit: f64,
) -> Choice {
    let Some(grid) = inputs.grid else {
        return Choice {
            facing: inputs.facing,
            ..Choice::default()
        };
    };
    let n = grid.rows;
    let rows_of = |len: f64| len / grid.step;
    let min_band = params.min_band_pct.max(0.0) / 100.0 * height;
    let frieze = (params.min_frieze_mm.max(0.0) / mm_per_unit.max(f64::MIN_POSITIVE)).min(min_band);
    let dp = DecorationParams {
        eps: PLAIN_FRACTION * eps,
        gap_min: (rows_of(0.5 * min_band).round() as usize).max(2),
        gap_eps: GAP_FRACTION * eps,
        frieze_min: (rows_of(frieze).round() as usize).max(2),
        edge_margin: rows_of(min_band).max(1.0),
        in_decoration: DECORATION_PRICE,
        floor: DECORATION_FLOOR,
        near_edge: EDGE_PRICE,
    };
    let values: Vec<f64> = curve.values.iter().take(n).copied().collect();
    let deco = Decoration::of(&values, &dp);
    let mut cons = constraints(&grid, &deco, params, height);
    // A cut switched off merges the two bands either side of it, and the others stay: the
    // cuts chosen without the switched-off ones are kept where those do not forbid them
    // (else the path, solved again, may move every cut).
    if !params.disabled_cuts.is_empty() {
        let without = Params {
            disabled_cuts: Vec::new(),
            ..params.clone()
        };
        let known = inputs.base.0.lock().ok().and_then(|g| {
            g.as_ref()
                .filter(|(p, e, _)| *p == without && *e == eps.to_bits())
                .map(|(_, _, c)| c.clone())
        });
        let base =
            known.unwrap_or_else(|| choose(inputs, curve, eps, &without, height, mm_per_unit).cuts);
        let (kept, off): (Vec<usize>, Vec<usize>) = base
            .iter()
            .map(|&h| grid.boundary_of(h))
            .filter(|&k| k > 0 && k < n)
            .partition(|&k| !cons.forbidden[k]);
        // Nor a new cut in the band a switched-off cut merged (the user's kept cuts stand).
        for k in off {
            let lo = kept.iter().rev().find(|&&c| c < k).map_or(0, |&c| c);
            let hi = kept.iter().find(|&&c| c > k).map_or(n, |&c| c);
            for j in lo + 1..hi {
                cons.forbidden[j] |= !cons.forced.contains(&j);
            }
        }
        cons.forced.extend(kept);
        cons.forced.sort_unstable();
        cons.forced.dedup();
    }
    let tilt = params.max_tilt_deg.clamp(0.0, 90.0);
    let bounds = Bounds {
        max_l2: params.max_stretch,
        max_linf: params.max_linf,
        fold_margin: (90.0 - tilt).max(1.0).to_radians(),
    };
    let weights = Weights {
        fragment: FRAGMENT_COST,
        misfit: 1.0,
        penalty: OVER_BOUND_WEIGHT,
        penalty_open: OVER_BOUND_OPEN_WEIGHT,
        coarse: COARSE_CANDIDATES,
        min_share: MIN_SHARE,
    };
    let cos_tilt = tilt.to_radians().cos();
    let mut best: Option<(usize, Solution, Vec<BandCheck>)> = None;
    let mut solves = 0;
    for _ in 0..=CHECK_ROUNDS {
        let sol = solve(&inputs.table, &deco, &cons, &bounds, &weights);
        solves += 1;
        // A split that only a relaxed path keeps (dropping the separation of the friezes)
        // is not worth it: the best so far stands.
        if best
            .as_ref()
            .is_some_and(|(_, s, _)| sol.relaxed > s.relaxed.max(Relaxed::Bound))
        {
            break;
        }
        let heights: Vec<f64> = sol.cuts.iter().map(|&k| grid.boundary_height(k)).collect();
        let lines: Vec<_> = sol
            .bands
            .iter()
            .map(|b| (b.centroid, b.direction))
            .collect();
        let checks = check_bands(&inputs.tris, &heights, &lines, cos_tilt, true);
        // The bands over the bound or folding, long enough to split.
        let mut bad = Vec::new();
        let mut at = 0;
        for (k, (&end, c)) in sol.cuts.iter().chain([&n]).zip(&checks).enumerate() {
            let exempt = (at..end).any(|r| cons.exempt.get(r) == Some(&true));
            // A band holding a frieze kept whole may pass the bound; none may fold.
            let over = (c.l2 > bounds.max_l2 && !deco.holds_sealed(at, end)) || c.folded_area > 0.0;
            if over && !exempt && end - at >= 4 * dp.gap_min {
                let q = (end - at) / 4;
                bad.push((k, (at + q, end - q)));
            }
            at = end;
        }
        let better = best
            .as_ref()
            .is_none_or(|(v, s, _)| (bad.len(), sol.relaxed) < (*v, s.relaxed));
        let done = bad.is_empty();
        let new: Vec<(usize, usize)> = bad
            .iter()
            .map(|b| b.1)
            .filter(|r| !cons.split.contains(r))
            .collect();
        if better {
            best = Some((bad.len(), sol, checks));
        }
        if done || new.is_empty() {
            break;
        }
        cons.split.extend(new);
    }
    let Some((_, sol, checks)) = best else {
        return Choice {
            facing: inputs.facing,
            ..Choice::default()
        };
    };
    // The prediction missed (a fragment over the bound that the splits did not mend): the
    // exact figures decide which of the cuts are worth keeping.
    let (sol, checks) = if checks.iter().any(|c| c.l2 > bounds.max_l2) {
        keep_cuts_by_measure(inputs, &grid, &deco, &cons, &bounds, cos_tilt, sol, checks)
    } else {
        (sol, checks)
    };
    let ends: Vec<f64> = std::iter::once(0.0)
        .chain(sol.cuts.iter().map(|&k| grid.boundary_height(k)))
        .chain(std::iter::once(height))
        .collect();
    let frusta = sol
        .bands
        .iter()
        .zip(ends.windows(2))
        .map(|(b, e)| generator(&inputs.table, &grid, b, e[0], e[1]))
        .collect();
    let cuts: Vec<f64> = sol.cuts.iter().map(|&k| grid.boundary_height(k)).collect();
    if params.disabled_cuts.is_empty()
        && let Ok(mut g) = inputs.base.0.lock()
    {
        *g = Some((params.clone(), eps.to_bits(), cuts.clone()));
    }
    Choice {
        frusta,
        cuts,
        relaxed: sol.relaxed,
        bands: sol.bands,
        checks,
        solves,
        facing: inputs.facing,
    }
}

/// The cuts of `sol` worth keeping by the exact figures of their bands (`checks`, over the
/// triangles): a shortest path over `sol`'s boundaries where a band costs its share of the
/// wall's area × its measured `L2² − 1`. A band of `sol` is always allowed (so the result is never worse than `sol` by
/// this measure); a band joining several may not fold, hold two friezes or pass over a
/// forced cut. Only run when a band is over the bound: a turn within a few rows (a foot
/// ring, a lip) can make the rows' second-order prediction miss, and a fragment cut off
/// there may stretch more than the band it came from.
#[allow(clippy::too_many_arguments)]
fn keep_cuts_by_measure(
    inputs: &Inputs,
    grid: &RowGrid,
    deco: &Decoration,
    cons: &Constraints,
    bounds: &Bounds,
    cos_tilt: f64,
    sol: Solution,
    checks: Vec<BandCheck>,
) -> (Solution, Vec<BandCheck>) {
    let n = grid.rows;
    let ends: Vec<usize> = std::iter::once(0)
        .chain(sol.cuts.iter().copied())
        .chain(std::iter::once(n))
        .collect();
    let m = ends.len();
    if m < 3 || checks.len() != m - 1 || sol.bands.len() != m - 1 {
        return (sol, checks);
    }
    let total: f64 = checks.iter().map(|c| c.area).sum();
    if total <= 0.0 {
        return (sol, checks);
    }
    let at = |k: usize| -> f64 {
        if k == 0 {
            f64::NEG_INFINITY
        } else if k == m - 1 {
            f64::INFINITY
        } else {
            grid.boundary_height(ends[k])
        }
    };
    let tris = inputs.tris_by_height();
    // Only the measured stretch counts: the path already paid for its cuts and fragments,
    // so a band is joined only where the measure shows the join stretches less than its
    // parts (the prediction missed there), never to save a cut's price.
    let cost_of = |c: &BandCheck| c.area / total * (c.l2 * c.l2 - 1.0).max(0.0);
    // band[a][b]: the fit and the exact figures of the band from boundary a to b, if allowed.
    let mut band: Vec<Vec<Option<(BandFit, BandCheck)>>> = vec![vec![None; m]; m];
    for a in 0..m - 1 {
        band[a][a + 1] = Some((sol.bands[a], checks[a]));
        for b in a + 2..m {
            let (i, j) = (ends[a], ends[b]);
            let exempt = (i..j).any(|r| cons.exempt.get(r) == Some(&true));
            if ends[a + 1..b].iter().any(|k| cons.forced.contains(k))
                || (!exempt && deco.two_friezes(i, j))
            {
                continue;
            }
            let fit = inputs.table.band(i, j, bounds.fold_margin);
            if fit.area <= 0.0 || fit.past_apex {
                continue;
            }
            let lo = tris.partition_point(|t| t.at.h <= at(a));
            let hi = tris.partition_point(|t| t.at.h <= at(b));
            let lines = [(fit.centroid, fit.direction)];
            let Some(&c) = check_bands(&tris[lo..hi], &[], &lines, cos_tilt, true).first() else {
                continue;
            };
            if c.folded_area > 0.0 {
                continue;
            }
            band[a][b] = Some((fit, c));
        }
    }
    let mut best = vec![(f64::INFINITY, usize::MAX); m];
    best[0].0 = 0.0;
    for b in 1..m {
        for a in 0..b {
            if let (Some((_, c)), true) = (&band[a][b], best[a].0.is_finite()) {
                let v = best[a].0 + cost_of(c);
                if v < best[b].0 {
                    best[b] = (v, a);
                }
            }
        }
    }
    let mut path = vec![m - 1];
    while let Some(&b) = path.last() {
        if b == 0 {
            break;
        }
        path.push(best[b].1);
    }
    path.reverse();
    if path.len() == m {
        return (sol, checks);
    }
    let mut bands = Vec::new();
    let mut new_checks = Vec::new();
    for w in path.windows(2) {
        let (fit, c) = band[w[0]][w[1]].expect("on the path");
        bands.push(fit);
        new_checks.push(c);
    }
    let cuts: Vec<usize> = path[1..path.len() - 1].iter().map(|&k| ends[k]).collect();
    (
        Solution {
            cuts,
            bands,
            relaxed: sol.relaxed,
            cost: best[m - 1].0,
        },
        new_checks,
    )
}

/// A line within this angle (degrees) of horizontal keeps the pipeline's own fit (its extent
/// is then the vertices' projections, which the rows do not hold).
pub const STEEP_DEG: f64 = 30.0;

/// The frustum of band `band` between heights `h0` and `h1`: its line, from the feet of the
/// perpendiculars of the wall's profile points at `h0` and `h1` (each from its row's mean
/// point and tangent), so that the developed cut edges lie on the outline's arcs. `None`
/// without area, for a line within [`STEEP_DEG`] of horizontal, or when an end would lie past
/// the apex.
pub fn generator(
    table: &RowTable,
    grid: &RowGrid,
    band: &BandFit,
    h0: f64,
    h1: f64,
) -> Option<Frustum> {
    let d = band.direction;
    if band.area <= 0.0
        || d.x < STEEP_DEG.to_radians().sin()
        || h1.partial_cmp(&h0) != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    let profile_at = |h: f64| -> Option<DVec2> {
        let m = table.mean(grid.row_of(h))?;
        let (mh, mr) = (m.hr.x * table.scale + table.h0, m.hr.y * table.scale);
        let slope = m.psi.tan().clamp(-1e3, 1e3);
        Some(DVec2::new(h, (mr + (h - mh) * slope).max(0.0)))
    };
    let foot = |q: DVec2| band.centroid + d * (q - band.centroid).dot(d);
    let (bottom, top) = (foot(profile_at(h0)?), foot(profile_at(h1)?));
    (bottom.y >= 0.0 && top.y >= 0.0 && top.x > bottom.x && bottom.is_finite() && top.is_finite())
        .then_some(Frustum { bottom, top })
}

/// The manual edits of `params` as constraints on the rows of `grid`: a kept cut is forced
/// at its nearest boundary; a removed one forbids the boundaries within
/// [`CUT_MATCH_FRAC`] of the pot's `height` of it and those of the plain run it borders or
/// lies in (else the cut would only move within its gap), and makes its row exempt (the band
/// the user merged is free of the bound and of the frieze separation).
fn constraints(grid: &RowGrid, deco: &Decoration, params: &Params, height: f64) -> Constraints {
    let n = grid.rows;
    let window = CUT_MATCH_FRAC * height;
    let mut cons = Constraints {
        forbidden: vec![false; n + 1],
        exempt: vec![false; n],
        ..Constraints::default()
    };
    for &h in &params.disabled_cuts {
        if !h.is_finite() {
            continue;
        }
        for k in 1..n {
            if (grid.boundary_height(k) - h).abs() <= window {
                cons.forbidden[k] = true;
            }
        }
        let k = grid.boundary_of(h);
        // The plain rows either side of the boundary, out to the decoration.
        let mut lo = k;
        while lo > 0 && !deco.decorated[lo - 1] {
            lo -= 1;
        }
        let mut hi = k;
        while hi < n && !deco.decorated[hi] {
            hi += 1;
        }
        for f in &mut cons.forbidden[lo..=hi] {
            *f = true;
        }
        cons.exempt[grid.row_of(h)] = true;
    }
    cons.forced = params
        .kept_cuts
        .iter()
        .filter(|h| h.is_finite())
        .map(|&h| grid.boundary_of(h))
        .filter(|&k| k > 0 && k < n && !cons.forbidden[k])
        .collect();
    cons
}

/// The raw cuts of a fidelity segmentation and its fragments as runs of the raw pieces:
/// the raw cuts are its `cuts` and the Eq. 1 cuts `eq1` not within [`CUT_MATCH_FRAC`] of the
/// pot's `height` of one of them, increasing (the cuts a merge or a split by hand can switch);
/// each group is the run of raw pieces between two consecutive `cuts`.
pub fn raw_groups(cuts: &[f64], eq1: &[f64], height: f64) -> (Vec<f64>, Vec<Group>) {
    let mut raw: Vec<f64> = cuts.to_vec();
    raw.extend(
        eq1.iter()
            .copied()
            .filter(|&e| !cut_listed(cuts, e, height)),
    );
    raw.sort_by(f64::total_cmp);
    let mut groups = Vec::with_capacity(cuts.len() + 1);
    let mut start = 0;
    for (k, h) in raw.iter().enumerate() {
        if cuts.contains(h) {
            groups.push(start..=k);
            start = k + 1;
        }
    }
    groups.push(start..=raw.len());
    (raw, groups)
}

/// The curve's value at height `h` (linear between rows; the end values beyond them; 0 for an
/// empty curve): how much decoration a cut there slices.
pub fn curve_at(curve: &GradientCurve, h: f64) -> f64 {
    let (hs, vs) = (&curve.heights, &curve.values);
    let n = hs.len().min(vs.len());
    if n == 0 {
        return 0.0;
    }
    let k = hs[..n].partition_point(|&x| x < h);
    if k == 0 {
        return vs[0];
    }
    if k >= n {
        return vs[n - 1];
    }
    let (h0, h1) = (hs[k - 1], hs[k]);
    let t = if h1 > h0 { (h - h0) / (h1 - h0) } else { 0.0 };
    vs[k - 1] + t * (vs[k] - vs[k - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_cuts_hold_the_chosen_and_eq1s_and_the_groups_run_between_the_chosen() {
        let (raw, groups) = raw_groups(&[30.0, 70.0], &[10.0, 29.9, 50.0, 90.0], 100.0);
        assert_eq!(raw, vec![10.0, 30.0, 50.0, 70.0, 90.0]);
        assert_eq!(groups, vec![0..=1, 2..=3, 4..=5]);
        let (raw, groups) = raw_groups(&[], &[10.0], 100.0);
        assert_eq!((raw, groups), (vec![10.0], vec![0..=1]));
    }

    /// Through the pipeline on the sample vase: a cut switched off by hand is gone and the
    /// friezes either side share a fragment; a raw cut kept by hand is a cut.
    #[test]
    fn manual_edits_override_the_fidelity_cuts() {
        use crate::pipeline::{prepare, segment};
        let (mesh, _) = crate::mesh::synth::sample(crate::mesh::synth::SampleKind::Vase);
        let params = Params {
            view_px: 512,
            ..Params::default()
        };
        let loaded = crate::io::Loaded {
            mesh,
            ..Default::default()
        };
        let prep = prepare("vase.obj", loaded, &params).unwrap();
        let seg = segment(&prep, &params).unwrap();
        assert!(seg.cuts.len() >= 2, "{:?}", seg.cuts);
        // Off: the first cut (between the zigzag and the lozenges).
        let off = Params {
            disabled_cuts: vec![seg.cuts[0]],
            ..params.clone()
        };
        let merged = segment(&prep, &off).unwrap();
        assert_eq!(merged.cuts.len(), seg.cuts.len() - 1, "{:?}", merged.cuts);
        assert!(
            !merged
                .cuts
                .iter()
                .any(|&c| (c - seg.cuts[0]).abs() < 0.05 * prep.height),
            "{:?}",
            merged.cuts
        );
        // The others stay where they were, whichever cut is switched off (solved again from
        // scratch, switching off the top cut moved the other two: [43.9, 105.6, 163.9] became
        // [58.3]).
        for k in 0..seg.cuts.len() {
            let off = Params {
                disabled_cuts: vec![seg.cuts[k]],
                ..params.clone()
            };
            let mut rest = seg.cuts.clone();
            rest.remove(k);
            assert_eq!(
                segment(&prep, &off).unwrap().cuts,
                rest,
                "cut {k} of {:?}",
                seg.cuts
            );
        }
        // Kept: an Eq. 1 cut the fidelity mode did not choose (a band's edge).
        let extra = *seg.raw_cuts.iter().find(|c| !seg.cuts.contains(c)).unwrap();
        let kept = Params {
            kept_cuts: vec![extra],
            ..params
        };
        let split = segment(&prep, &kept).unwrap();
        assert!(
            split
                .cuts
                .iter()
                .any(|&c| (c - extra).abs() <= CUT_MATCH_FRAC * prep.height),
            "{extra} not in {:?}",
            split.cuts
        );
    }

    #[test]
    fn the_curve_is_read_between_its_rows() {
        let c = GradientCurve {
            heights: vec![0.0, 1.0, 2.0],
            values: vec![0.0, 1.0, 0.5],
            raw_max: 1.0,
        };
        assert_eq!(curve_at(&c, -1.0), 0.0);
        assert_eq!(curve_at(&c, 0.5), 0.5);
        assert_eq!(curve_at(&c, 1.5), 0.75);
        assert_eq!(curve_at(&c, 9.0), 0.5);
    }
}
