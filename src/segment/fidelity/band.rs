//! A band's frustum and its distortion in O(1), from prefix sums over the curve's rows.
//!
//! # The wall as row samples
//!
//! The wall is described by weighted samples of its profile: area `w` at height `h`, radius
//! `r`, with the unit tangent `t = (cos ψ, sin ψ)` of the profile in the `(h, r)` half-plane
//! (the direction "up the wall" as its outward normal `ñ = (n_h, n_r)` gives it:
//! `t = (n_r, −n_h)`; a tangent with `t_h < 0` is an undercut, a face turned back). Each
//! sample falls into one row of the gradient curve; a band is a run of rows `[i, j)`.
//!
//! # The band's frustum
//!
//! [`RowTable::band`] fits the frustum the pipeline fits (`FitKind::Lsq`): the area-weighted
//! orthogonal least-squares line through the centroid `m = (h̄, r̄)` along the principal
//! direction `d = (cos β, sin β)` of the covariance, with `d_h ≥ 0`.
//!
//! # Its distortion (Sander's stretch after the equal-area scaling)
//!
//! Developing onto the frustum maps a sample to the foot of its perpendicular on the
//! generator, at radius `r_f = r − d⊥ cos β` (`d⊥ = (r − r̄) cos β − (h − h̄) sin β`, the
//! signed distance to the line). The development keeps the circumferential and meridional
//! directions orthogonal, so the plane → 3D map's singular values are exactly
//!
//! ```text
//! σc = r / r_f,     σm = 1 / cos θ,   cos θ = t · d
//! ```
//!
//! (`θ` the angle between the wall and the generator; `σm = √(1 + r'²) √(1 + s²) / (1 + s r')`
//! in slopes). The fragment's L2 after scaling its plane to the 3D area is
//! `L2² = mean(1/(σc σm)) · mean((σc² + σm²)/2)` (means weighted by `w`). With
//! `δc = σc − 1 ≈ cos β · d⊥ / r` and `δm = σm − 1 ≈ x/2`, `x = sin² θ`, to second order
//!
//! ```text
//! L2² − 1 ≈ var(δc + δm) + ½ mean((δc − δm)²)
//! ```
//!
//! (area change plus anisotropy; both terms are ≥ 0 by construction, and the first order
//! cancels: a uniform scale is absorbed by the scaling; the meridional `δm` is of the same size
//! as `δc` on a curved profile, so their product counts). Every mean is a
//! polynomial in `(cos β, sin β, h̄, r̄)` of sums over the band's samples of `w·hᵃ·rᵇ`,
//! `w·hᵃ/rᵇ` and `w·(t_h)ᵃ·(t_r)ᵇ`; their prefix sums over rows make each band O(1).
//! [`exact_l2`] is the exact form over samples, for the tests and the check after unrolling.
//!
//! # Folding
//!
//! A sample folds when `cos θ ≤ 0` (the wall turns more than 90° away from the generator) or
//! `r_f ≤ 0` (it projects past the apex). With range-minimum/maximum tables over the rows'
//! mean tangent angles `ψ̄`, `max |θ|` over a band is O(1) (`θ = ψ̄ − β` is monotonic in `ψ̄`),
//! and so is its meridional stretch `sec(max |θ|)`; `r_f` is tested at the band's end rows
//! and at its rows of least and greatest mean radius.

use glam::DVec2;

/// One weighted sample of the wall's profile (model units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Wall area the sample stands for (squared model units, ≥ 0).
    pub w: f64,
    /// Height, model units.
    pub h: f64,
    /// Radius, model units.
    pub r: f64,
    /// Unit tangent `(dh, dr)` of the profile, up the wall (see the module docs).
    pub tangent: DVec2,
}

/// The number of summed terms per row.
const TERMS: usize = 27;

/// A direction with `|d_h|` at most this is flat (see [`RowTable::band`]).
const FLAT_TOL: f64 = 1e-12;

/// Radii below this fraction of the table's scale are taken at it in the `1/r` terms (a
/// sample on the axis has no circumference to stretch).
const R_FLOOR: f64 = 1e-4;

/// The summed terms of a set of samples, in the table's scaled coordinates
/// (`h' = (h − h0)/L`, `r' = r/L`): `w, wh, wr, whh, whr, wrr, w/r, wh/r, w/r², wh/r², wh²/r²,
/// w v², w uv, w u², w v⁴, w v³u, w v²u², w vu³, w u⁴, w u, w v, w v²/r, w uv/r, w u²/r,
/// w h v²/r, w h uv/r, w h u²/r` with `t = (u, v)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowSums(pub [f64; TERMS]);

impl RowSums {
    /// Adds the sample `(w, h, r, t)` given in scaled coordinates.
    #[inline]
    pub fn add_scaled(&mut self, w: f64, h: f64, r: f64, t: DVec2) {
        let s = &mut self.0;
        let ri = 1.0 / r.max(R_FLOOR);
        let (u, v) = (t.x, t.y);
        let (u2, v2) = (u * u, v * v);
        s[0] += w;
        s[1] += w * h;
        s[2] += w * r;
        s[3] += w * h * h;
        s[4] += w * h * r;
        s[5] += w * r * r;
        s[6] += w * ri;
        s[7] += w * h * ri;
        s[8] += w * ri * ri;
        s[9] += w * h * ri * ri;
        s[10] += w * h * h * ri * ri;
        s[11] += w * v2;
        s[12] += w * u * v;
        s[13] += w * u2;
        s[14] += w * v2 * v2;
        s[15] += w * v2 * v * u;
        s[16] += w * v2 * u2;
        s[17] += w * v * u2 * u;
        s[18] += w * u2 * u2;
        s[19] += w * u;
        s[20] += w * v;
        let (wr, whr) = (w * ri, w * h * ri);
        s[21] += wr * v2;
        s[22] += wr * u * v;
        s[23] += wr * u2;
        s[24] += whr * v2;
        s[25] += whr * u * v;
        s[26] += whr * u2;
    }

    /// The sums of both sets.
    #[inline]
    pub fn plus(&self, o: &RowSums) -> RowSums {
        let mut out = *self;
        for (a, b) in out.0.iter_mut().zip(&o.0) {
            *a += b;
        }
        out
    }

    #[inline]
    fn minus(&self, o: &RowSums) -> RowSums {
        let mut out = *self;
        for (a, b) in out.0.iter_mut().zip(&o.0) {
            *a -= b;
        }
        out
    }
}

/// What one row holds, besides its sums: the mean tangent angle and the mean `(h, r)` of its
/// samples (scaled), `None` for a row without area.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowMean {
    /// The mean tangent angle of the profile in the row, radians.
    pub psi: f64,
    /// The mean `(h, r)` of the row's samples, scaled (see [`RowTable::scale`]).
    pub hr: DVec2,
}

/// Per row of the curve, the sums of the wall's samples, as prefix sums, with range tables of
/// the rows' mean tangent angles and radii: every band's fit, distortion and folding test in
/// O(1).
#[derive(Clone, Debug, Default)]
pub struct RowTable {
    /// Scaling of the coordinates: `h' = (h − h0)/scale`, `r' = r/scale`.
    pub h0: f64,
    /// The scale `scale` of the coordinates (model units per scaled unit).
    pub scale: f64,
    /// `prefix[k]` = the sums of rows `0..k` (`rows + 1` entries).
    prefix: Vec<RowSums>,
    /// Per row, its mean (`None` without area).
    means: Vec<Option<RowMean>>,
    /// Range tables over the rows: min and max of `ψ̄`, and the rows of least and greatest
    /// mean radius.
    psi_min: Sparse,
    psi_max: Sparse,
    r_min: SparseArg,
    r_max: SparseArg,
}

/// The frustum of a band and its predicted distortion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandFit {
    /// The band's wall area (squared model units; 0: an empty band, nothing else is set).
    pub area: f64,
    /// A point `(h, r)` of the generator line (model units; the centroid for the
    /// least-squares line) and its unit direction `(cos β, sin β)`, `cos β ≥ 0`.
    pub centroid: DVec2,
    /// The generator line's unit direction `(cos β, sin β)`.
    pub direction: DVec2,
    /// Predicted `L2² − 1` of the fragment (second order, see the module docs; ≥ 0).
    pub l2_sq_minus_1: f64,
    /// Predicted L∞: the larger of the meridional stretch at the steepest row and
    /// `1 + 3·rms(δc)`, after the scaling.
    pub linf: f64,
    /// Largest `|θ|` over the band's rows (radians).
    pub max_turn: f64,
    /// Does some row fold (`|θ| ≥ 90° − margin` or `r_f ≤ 0`)?
    pub folds: bool,
    /// Does some probed row project past the apex (`r_f ≤ 0`)?
    pub past_apex: bool,
}

impl BandFit {
    /// Predicted L2 stretch.
    pub fn l2(&self) -> f64 {
        (1.0 + self.l2_sq_minus_1).sqrt()
    }

    fn empty() -> BandFit {
        BandFit {
            area: 0.0,
            centroid: DVec2::ZERO,
            direction: DVec2::X,
            l2_sq_minus_1: 0.0,
            linf: 1.0,
            max_turn: 0.0,
            folds: false,
            past_apex: false,
        }
    }
}

impl RowTable {
    /// The table of `rows` rows from samples, each given with its row (`(row, sample)`;
    /// samples with a row out of range or a non-finite or non-positive weight are skipped).
    /// `h0` and `scale` (> 0) scale the coordinates; the pot's mid-height and height suit.
    pub fn from_samples(
        rows: usize,
        h0: f64,
        scale: f64,
        samples: impl IntoIterator<Item = (usize, Sample)>,
    ) -> RowTable {
        let mut sums = vec![RowSums::default(); rows];
        let mut tan = vec![DVec2::ZERO; rows];
        let mut hr = vec![DVec2::ZERO; rows];
        let inv = 1.0 / scale;
        for (k, s) in samples {
            if k >= rows || !(s.w > 0.0 && s.w.is_finite()) {
                continue;
            }
            let (h, r) = ((s.h - h0) * inv, s.r * inv);
            if !(h.is_finite() && r.is_finite() && s.tangent.is_finite()) {
                continue;
            }
            let w = s.w * inv * inv;
            sums[k].add_scaled(w, h, r, s.tangent);
            tan[k] += w * s.tangent;
            hr[k] += w * DVec2::new(h, r);
        }
        RowTable::from_rows(h0, scale, &sums, &tan, &hr)
    }

    /// The table from per-row sums (scaled coordinates) and, per row, `Σ w·t` and
    /// `Σ w·(h, r)` (for the rows' means).
    pub fn from_rows(
        h0: f64,
        scale: f64,
        sums: &[RowSums],
        tangent_sums: &[DVec2],
        hr_sums: &[DVec2],
    ) -> RowTable {
        let mut prefix = Vec::with_capacity(sums.len() + 1);
        let mut acc = RowSums::default();
        prefix.push(acc);
        for s in sums {
            acc = acc.plus(s);
            prefix.push(acc);
        }
        let means: Vec<Option<RowMean>> = sums
            .iter()
            .zip(tangent_sums)
            .zip(hr_sums)
            .map(|((s, t), hr)| {
                let w = s.0[0];
                (w > 0.0 && t.length_squared() > 0.0).then(|| RowMean {
                    psi: t.y.atan2(t.x),
                    hr: *hr / w,
                })
            })
            .collect();
        let psi: Vec<f64> = means
            .iter()
            .map(|m| m.map_or(f64::NAN, |m| m.psi))
            .collect();
        let r: Vec<f64> = means
            .iter()
            .map(|m| m.map_or(f64::NAN, |m| m.hr.y))
            .collect();
        RowTable {
            h0,
            scale,
            psi_min: Sparse::new(&psi, f64::min, f64::INFINITY),
            psi_max: Sparse::new(&psi, f64::max, f64::NEG_INFINITY),
            r_min: SparseArg::new(&r, |a, b| a < b),
            r_max: SparseArg::new(&r, |a, b| a > b),
            prefix,
            means,
        }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.prefix.len().saturating_sub(1)
    }

    /// The mean of row `k` (scaled), `None` without area or out of range.
    pub fn mean(&self, k: usize) -> Option<RowMean> {
        self.means.get(k).copied().flatten()
    }

    /// The whole wall's area (squared model units).
    pub fn total_area(&self) -> f64 {
        self.prefix.last().map_or(0.0, |s| s.0[0]) * self.scale * self.scale
    }

    /// The frustum of rows `[i, j)` and its predicted distortion, folding tested with the
    /// angular margin `fold_margin` (radians: a row turned more than `π/2 − fold_margin` from
    /// the generator folds). An empty band (no area) has `area` 0.
    pub fn band(&self, i: usize, j: usize, fold_margin: f64) -> BandFit {
        self.band_within(i, j, fold_margin, f64::INFINITY)
            .unwrap_or_else(BandFit::empty)
    }

    /// [`RowTable::band`], `None` as soon as the predicted L2 is found above `max_l2` (the
    /// folding test and L∞ not worked out then).
    pub fn band_within(
        &self,
        i: usize,
        j: usize,
        fold_margin: f64,
        max_l2: f64,
    ) -> Option<BandFit> {
        let Some(s) = self.sums(i, j) else {
            return Some(BandFit::empty());
        };
        let (m, d) = least_squares_line(&s);
        let fit = misfit(&s, m, d);
        if fit.l2m1 > max_l2 * max_l2 - 1.0 {
            return None;
        }
        Some(self.finish(&s, i, j, m, d, &fit, fold_margin))
    }

    /// The band's frustum of least predicted stretch and its fit: the generator's angle
    /// searched (golden section, to `angle_tol` radians) within `reach` radians of the
    /// least-squares line's, each angle's line placed to keep the band's area
    /// (`area_offset`). No worse than [`RowTable::band`]'s.
    pub fn band_best(
        &self,
        i: usize,
        j: usize,
        fold_margin: f64,
        reach: f64,
        angle_tol: f64,
    ) -> BandFit {
        let Some(s) = self.sums(i, j) else {
            return BandFit::empty();
        };
        let (m, d) = least_squares_line(&s);
        let start = misfit(&s, m, d);
        let beta0 = d.y.atan2(d.x);
        let at = |beta: f64| {
            let d = DVec2::new(beta.cos(), beta.sin());
            let p = m + DVec2::new(-d.y, d.x) * area_offset(&s, m, d);
            (misfit(&s, p, d), p, d)
        };
        // Golden section over β, kept within ±90° (d_h ≥ 0).
        let half = std::f64::consts::FRAC_PI_2 - 1e-6;
        let (mut a, mut b) = ((beta0 - reach).max(-half), (beta0 + reach).min(half));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut f1, mut f2) = (at(x1), at(x2));
        while b - a > angle_tol.max(1e-9) {
            if f1.0.l2m1 <= f2.0.l2m1 {
                (b, x2, f2) = (x2, x1, f1);
                x1 = b - g * (b - a);
                f1 = at(x1);
            } else {
                (a, x1, f1) = (x1, x2, f2);
                x2 = a + g * (b - a);
                f2 = at(x2);
            }
        }
        let best = if f1.0.l2m1 <= f2.0.l2m1 { f1 } else { f2 };
        let (fit, p, d) = if best.0.l2m1 < start.l2m1 {
            best
        } else {
            (start, m, d)
        };
        self.finish(&s, i, j, p, d, &fit, fold_margin)
    }

    /// The sums of rows `[i, j)`, `None` without area.
    fn sums(&self, i: usize, j: usize) -> Option<[f64; TERMS]> {
        let n = self.rows();
        let (i, j) = (i.min(n), j.min(n));
        if i >= j {
            return None;
        }
        let s = self.prefix[j].minus(&self.prefix[i]).0;
        let total = self.prefix[n].0[0];
        (s[0] > 1e-12 * total && s[0] > 0.0).then_some(s)
    }

    /// The band's fit on the line through `p` along `d` (scaled): the folding test and L∞.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        s: &[f64; TERMS],
        i: usize,
        j: usize,
        p: DVec2,
        d: DVec2,
        fit: &Misfit,
        fold_margin: f64,
    ) -> BandFit {
        let (c, sn) = (d.x, d.y);
        let beta = sn.atan2(c);
        let (pmin, pmax) = (self.psi_min.query(i, j), self.psi_max.query(i, j));
        let max_turn = if pmin <= pmax {
            (pmax - beta).abs().max((pmin - beta).abs())
        } else {
            0.0
        };
        let limit = std::f64::consts::FRAC_PI_2 - fold_margin.max(0.0);
        let turned = max_turn >= limit;
        let mut past_apex = false;
        let foot_radius = |k: usize| -> Option<f64> {
            let m = self.mean(k)?;
            let dperp = (m.hr.y - p.y) * c - (m.hr.x - p.x) * sn;
            Some(m.hr.y - dperp * c)
        };
        let probe = [
            Some(i),
            Some(j - 1),
            self.r_min.query(i, j),
            self.r_max.query(i, j),
        ];
        for k in probe.into_iter().flatten() {
            if foot_radius(k).is_some_and(|rf| rf <= 0.0) {
                past_apex = true;
            }
        }
        let scale = (1.0 - fit.x).max(0.0).sqrt();
        let sec = if max_turn < std::f64::consts::FRAC_PI_2 {
            1.0 / max_turn.cos()
        } else {
            f64::INFINITY
        };
        let circ = 1.0 + 3.0 * (fit.mean_dc2 - fit.mean_dc * fit.mean_dc).max(0.0).sqrt();
        BandFit {
            area: s[0] * self.scale * self.scale,
            centroid: DVec2::new(p.x * self.scale + self.h0, p.y * self.scale),
            direction: d,
            l2_sq_minus_1: fit.l2m1,
            linf: sec.max(circ) * scale.max(f64::MIN_POSITIVE),
            max_turn,
            folds: turned || past_apex,
            past_apex,
        }
    }
}

/// The predicted stretch of a band on a line (see the module docs).
#[derive(Clone, Copy, Debug)]
struct Misfit {
    /// `L2² − 1`.
    l2m1: f64,
    /// `mean(δc)`, `mean(δc²)` and `mean(δc + δm)`.
    mean_dc: f64,
    mean_dc2: f64,
    x: f64,
}

/// The band's least-squares line (the pipeline's `FitKind::Lsq`): its centroid and its unit
/// direction with `d_h ≥ 0` (the mean tangent orients a direction without height).
fn least_squares_line(s: &[f64; TERMS]) -> (DVec2, DVec2) {
    let iw = 1.0 / s[0];
    let (mh, mr) = (s[1] * iw, s[2] * iw);
    let chh = (s[3] * iw - mh * mh).max(0.0);
    let chr = s[4] * iw - mh * mr;
    let crr = (s[5] * iw - mr * mr).max(0.0);
    let d = crate::develop::frustum::principal_axis(chh, chr, crr);
    let mean_t = DVec2::new(s[19], s[20]);
    let d = if d.x.abs() <= FLAT_TOL {
        if d.dot(mean_t) < 0.0 { -d } else { d }
    } else if d.x < 0.0 {
        -d
    } else {
        d
    };
    (DVec2::new(mh, mr), d)
}

/// The coefficients `(A, B, C)` of `d⊥ / r = A + B·h/r + C/r` for the line through `p` along
/// `d`.
#[inline]
fn perp_terms(p: DVec2, d: DVec2) -> (f64, f64, f64) {
    (d.x, -d.y, -p.y * d.x + p.x * d.y)
}

/// The predicted stretch of the band of sums `s` on the line through `p` along the unit `d`
/// (scaled coordinates).
fn misfit(s: &[f64; TERMS], p: DVec2, d: DVec2) -> Misfit {
    let w = s[0];
    let iw = 1.0 / w;
    let (c, sn) = (d.x, d.y);
    // δc = c · d⊥ / r with d⊥ / r = A + B·h/r + C/r.
    let (a, b, cc) = perp_terms(p, d);
    let sum_dc = c * (a * w + b * s[7] + cc * s[6]);
    let sum_dc2 = c
        * c
        * (a * a * w
            + b * b * s[10]
            + cc * cc * s[8]
            + 2.0 * a * b * s[7]
            + 2.0 * a * cc * s[6]
            + 2.0 * b * cc * s[9]);
    // x = sin²θ = (v c − u s)² and δm ≈ x/2; x² = (v c − u s)⁴.
    let quad = |vv: f64, uv: f64, uu: f64| c * c * vv - 2.0 * c * sn * uv + sn * sn * uu;
    let sum_x = quad(s[11], s[12], s[13]).max(0.0);
    let (c2, s2) = (c * c, sn * sn);
    let sum_x2 = (c2 * c2 * s[14] - 4.0 * c2 * c * sn * s[15] + 6.0 * c2 * s2 * s[16]
        - 4.0 * c * s2 * sn * s[17]
        + s2 * s2 * s[18])
        .max(0.0);
    // Σ w δc x = c Σ w (A + B h/r + C/r) x.
    let sum_dc_x = c
        * (a * quad(s[11], s[12], s[13])
            + b * quad(s[24], s[25], s[26])
            + cc * quad(s[21], s[22], s[23]));
    // With δm = x/2 throughout: L2² − 1 ≈ var(δc + δm) + ½ mean((δc − δm)²), both ≥ 0.
    let (m_a, m_b) = (sum_dc * iw, 0.5 * sum_x * iw);
    let (m_aa, m_bb, m_ab) = (
        sum_dc2.max(0.0) * iw,
        0.25 * sum_x2 * iw,
        0.5 * sum_dc_x * iw,
    );
    let x = m_a + m_b;
    let var = (m_aa + 2.0 * m_ab + m_bb - x * x).max(0.0);
    let aniso = (0.5 * (m_aa - 2.0 * m_ab + m_bb)).max(0.0);
    Misfit {
        l2m1: var + aniso,
        mean_dc: m_a,
        mean_dc2: m_aa,
        x,
    }
}

/// The offset `o` along the normal `n = (−d_r, d_h)` of the line through `p` along `d` that
/// keeps the band's area (scaled units): with `δc(o) = δc − o q`, `q = c/r`, the plane's area
/// matches the wall's to first order when `mean(δc + δm) = 0`, at
/// `o = (mean(δc) + mean(δm)) / mean(q)`. (A free offset would lower the stretch after the
/// equal-area scaling further, by drawing the fragment smaller or larger than the pot: the
/// drawing claims its scale, and fragments of unequal scales do not fit together.)
fn area_offset(s: &[f64; TERMS], p: DVec2, d: DVec2) -> f64 {
    let iw = 1.0 / s[0];
    let (c, sn) = (d.x, d.y);
    let (a, b, cc) = perp_terms(p, d);
    let quad = |vv: f64, uv: f64, uu: f64| c * c * vv - 2.0 * c * sn * uv + sn * sn * uu;
    let mean_q = c * s[6] * iw;
    let mean_dc = c * (a * s[0] + b * s[7] + cc * s[6]) * iw;
    let mean_dm = 0.5 * quad(s[11], s[12], s[13]).max(0.0) * iw;
    let o = (mean_dc + mean_dm) / mean_q;
    if o.is_finite() { o } else { 0.0 }
}

/// The exact singular values `(σc, σm)` of a sample developed on the frustum through
/// `centroid` along `direction` (unit, model units), or `None` when it folds
/// (`cos θ ≤ 0` or `r_f ≤ 0`).
#[inline]
pub fn stretch(
    h: f64,
    r: f64,
    tangent: DVec2,
    centroid: DVec2,
    direction: DVec2,
) -> Option<(f64, f64)> {
    let (c, s) = (direction.x, direction.y);
    let dperp = (r - centroid.y) * c - (h - centroid.x) * s;
    let rf = r - dperp * c;
    let cos = tangent.dot(direction);
    (rf > 0.0 && cos > 0.0).then(|| (r / rf, 1.0 / cos))
}

/// Exact L2 and L∞ (after the equal-area scaling) of samples developed on the frustum through
/// `centroid` along `direction`, and the area of the samples that fold (left out of the
/// figures). `(1, 1, folded)` when nothing unfolded has area.
pub fn exact_l2(samples: &[Sample], centroid: DVec2, direction: DVec2) -> (f64, f64, f64) {
    let (mut w, mut inv, mut sq, mut big, mut folded) = (0.0, 0.0, 0.0, 0.0f64, 0.0);
    for s in samples {
        match stretch(s.h, s.r, s.tangent, centroid, direction) {
            Some((a, b)) => {
                w += s.w;
                inv += s.w / (a * b);
                sq += s.w * 0.5 * (a * a + b * b);
                big = big.max(a.max(b));
            }
            None => folded += s.w,
        }
    }
    if w <= 0.0 {
        return (1.0, 1.0, folded);
    }
    let k2 = inv / w;
    ((k2 * sq / w).sqrt(), big * k2.sqrt(), folded)
}

/// A sparse table answering a fold (`min` or `max`) over any range of values in O(1); NaN
/// values are replaced by the fold's identity.
#[derive(Clone, Debug, Default)]
struct Sparse {
    levels: Vec<Vec<f64>>,
    identity: f64,
    op: Option<fn(f64, f64) -> f64>,
}

impl Sparse {
    fn new(values: &[f64], op: fn(f64, f64) -> f64, identity: f64) -> Sparse {
        let base: Vec<f64> = values
            .iter()
            .map(|&v| if v.is_nan() { identity } else { v })
            .collect();
        let mut levels = vec![base];
        let mut span = 1;
        while 2 * span <= values.len() {
            let prev = &levels[levels.len() - 1];
            let next: Vec<f64> = (0..=values.len() - 2 * span)
                .map(|k| op(prev[k], prev[k + span]))
                .collect();
            levels.push(next);
            span *= 2;
        }
        Sparse {
            levels,
            identity,
            op: Some(op),
        }
    }

    /// The fold over `values[i..j]` (the identity when empty).
    fn query(&self, i: usize, j: usize) -> f64 {
        let Some(op) = self.op else {
            return self.identity;
        };
        if i >= j {
            return self.identity;
        }
        let level = (usize::BITS - 1 - (j - i).leading_zeros()) as usize;
        let t = &self.levels[level];
        op(t[i], t[j - (1 << level)])
    }
}

/// A sparse table of the index of the best value (by `better`) over any range, NaN never
/// best.
#[derive(Clone, Debug, Default)]
struct SparseArg {
    values: Vec<f64>,
    levels: Vec<Vec<u32>>,
    better: Option<fn(f64, f64) -> bool>,
}

impl SparseArg {
    fn new(values: &[f64], better: fn(f64, f64) -> bool) -> SparseArg {
        let pick = |a: u32, b: u32| -> u32 {
            let (x, y) = (values[a as usize], values[b as usize]);
            if x.is_nan() || (!y.is_nan() && better(y, x)) {
                b
            } else {
                a
            }
        };
        let mut levels = vec![(0..values.len() as u32).collect::<Vec<u32>>()];
        let mut span = 1;
        while 2 * span <= values.len() {
            let prev = &levels[levels.len() - 1];
            let next: Vec<u32> = (0..=values.len() - 2 * span)
                .map(|k| pick(prev[k], prev[k + span]))
                .collect();
            levels.push(next);
            span *= 2;
        }
        SparseArg {
            values: values.to_vec(),
            levels,
            better: Some(better),
        }
    }

    /// The index of the best value of `values[i..j]`, `None` when empty or all NaN.
    fn query(&self, i: usize, j: usize) -> Option<usize> {
        let better = self.better?;
        if i >= j || j > self.values.len() {
            return None;
        }
        let level = (usize::BITS - 1 - (j - i).leading_zeros()) as usize;
        let t = &self.levels[level];
        let (a, b) = (t[i] as usize, t[j - (1 << level)] as usize);
        let (x, y) = (self.values[a], self.values[b]);
        let k = if x.is_nan() || (!y.is_nan() && better(y, x)) {
            b
        } else {
            a
        };
        (!self.values[k].is_nan()).then_some(k)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// Samples of the surface of revolution `r(h)` over `[h0, h1]`, one per row of `rows`
    /// (each row's area `2π r √(1 + r'²) Δh` at its middle).
    pub(crate) fn profile_samples(
        r: &dyn Fn(f64) -> f64,
        h0: f64,
        h1: f64,
        rows: usize,
    ) -> Vec<(usize, Sample)> {
        let dh = (h1 - h0) / rows as f64;
        (0..rows)
            .map(|k| {
                let h = h0 + (k as f64 + 0.5) * dh;
                let e = 1e-6 * (h1 - h0);
                let slope = (r(h + e) - r(h - e)) / (2.0 * e);
                let t = DVec2::new(1.0, slope).normalize();
                let w = TAU * r(h) * dh * (1.0 + slope * slope).sqrt();
                (
                    k,
                    Sample {
                        w,
                        h,
                        r: r(h),
                        tangent: t,
                    },
                )
            })
            .collect()
    }

    pub(crate) fn table(samples: &[(usize, Sample)], rows: usize, h0: f64, h1: f64) -> RowTable {
        RowTable::from_samples(rows, 0.5 * (h0 + h1), h1 - h0, samples.iter().copied())
    }

    fn assert_near(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    #[test]
    fn an_exact_frustum_fits_exactly_and_has_no_distortion() {
        for slope in [0.0, 0.3, -0.4] {
            let r = move |h: f64| 40.0 + slope * h;
            let s = profile_samples(&r, 0.0, 100.0, 200);
            let t = table(&s, 200, 0.0, 100.0);
            let f = t.band(0, 200, 0.05);
            assert!(f.l2_sq_minus_1 < 1e-12, "{slope}: {}", f.l2_sq_minus_1);
            assert_near(f.direction.y / f.direction.x, slope, 1e-9);
            assert!(!f.folds);
            assert_near(f.linf, 1.0, 1e-6);
            let only: Vec<Sample> = s.iter().map(|p| p.1).collect();
            let (l2, linf, folded) = exact_l2(&only, f.centroid, f.direction);
            assert_near(l2, 1.0, 1e-9);
            assert_near(linf, 1.0, 1e-9);
            assert_eq!(folded, 0.0);
        }
    }

    #[test]
    fn the_o1_prediction_follows_the_exact_stretch_of_a_curved_band() {
        // A bulging profile: the prediction within 10 % of the exact L2² − 1 over bands of
        // every size whose stretch stays moderate.
        let r = |h: f64| 50.0 + 12.0 * (h / 100.0 * std::f64::consts::PI).sin();
        let rows = 300;
        let s = table(&profile_samples(&r, 0.0, 100.0, rows), rows, 0.0, 100.0);
        let all = profile_samples(&r, 0.0, 100.0, rows);
        let mut checked = 0;
        for &(i, j) in &[(0, 300), (0, 150), (100, 250), (20, 60), (200, 300)] {
            let f = s.band(i, j, 0.05);
            let band: Vec<Sample> = all[i..j].iter().map(|p| p.1).collect();
            let (l2, linf, _) = exact_l2(&band, f.centroid, f.direction);
            let exact = l2 * l2 - 1.0;
            if exact > 1e-3 {
                continue;
            }
            checked += 1;
            assert!(
                (f.l2_sq_minus_1 - exact).abs() <= 0.1 * exact + 1e-9,
                "{i}..{j}: predicted {} exact {exact}",
                f.l2_sq_minus_1
            );
            // L∞ is a rough proxy.
            assert!(
                (f.linf - linf).abs() <= 0.5 * (linf - 1.0) + 2e-3,
                "{} {linf}",
                f.linf
            );
        }
        assert!(checked >= 3);
    }

    #[test]
    fn the_least_stretch_line_is_no_worse_and_its_prediction_is_exact() {
        // A strongly curved band: the searched line beats the least-squares one, and the
        // exact stretch on it agrees with its prediction.
        let r = |h: f64| 30.0 + 25.0 * (h / 120.0 * std::f64::consts::PI).sin();
        let rows = 240;
        let all = profile_samples(&r, 0.0, 120.0, rows);
        let t = table(&all, rows, 0.0, 120.0);
        for &(i, j) in &[(0, 120), (40, 200), (150, 240)] {
            let lsq = t.band(i, j, 0.05);
            let best = t.band_best(i, j, 0.05, 0.5, 1e-4);
            assert!(best.l2_sq_minus_1 <= lsq.l2_sq_minus_1 + 1e-15);
            let band: Vec<Sample> = all[i..j].iter().map(|p| p.1).collect();
            let (l2_lsq, _, _) = exact_l2(&band, lsq.centroid, lsq.direction);
            let (l2_best, _, _) = exact_l2(&band, best.centroid, best.direction);
            assert!(l2_best <= l2_lsq + 1e-6, "{i}..{j}: {l2_best} vs {l2_lsq}");
            let e = l2_best * l2_best - 1.0;
            assert!(
                (best.l2_sq_minus_1 - e).abs() <= 0.15 * e + 1e-7,
                "{} {e}",
                best.l2_sq_minus_1
            );
        }
    }

    #[test]
    fn a_profile_turned_back_folds_and_its_parts_do_not() {
        // A foot narrowing upward steeply (r' = −3), then a body widening (r' = +1.2).
        let r = |h: f64| {
            if h < 10.0 {
                60.0 - 3.0 * h
            } else {
                30.0 + 1.2 * (h - 10.0)
            }
        };
        let rows = 200;
        let all = profile_samples(&r, 0.0, 60.0, rows);
        let t = table(&all, rows, 0.0, 60.0);
        let kink = (10.0 / 60.0 * rows as f64).round() as usize;
        let whole = t.band(0, rows, 0.05);
        assert!(whole.folds || whole.linf > 2.0, "{whole:?}");
        assert!(!t.band(0, kink, 0.05).folds);
        assert!(!t.band(kink + 1, rows, 0.05).folds);
    }

    #[test]
    fn range_tables_answer_every_range() {
        let v = [3.0, f64::NAN, -1.0, 4.0, 1.5, 9.0, 2.0];
        let mn = Sparse::new(&v, f64::min, f64::INFINITY);
        let arg = SparseArg::new(&v, |a, b| a > b);
        for i in 0..v.len() {
            for j in i + 1..=v.len() {
                let want = v[i..j]
                    .iter()
                    .filter(|x| !x.is_nan())
                    .fold(f64::INFINITY, |a, &b| a.min(b));
                assert_eq!(mn.query(i, j), want);
                let best = (i..j)
                    .filter(|&k| !v[k].is_nan())
                    .max_by(|&a, &b| v[a].total_cmp(&v[b]));
                assert_eq!(arg.query(i, j), best);
            }
        }
    }
}
