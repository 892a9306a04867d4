//! The wall as the fidelity segmentation sees it: per triangle a profile sample, spread over
//! the curve's rows into a [`RowTable`]; and the exact check of a segmentation's bands over
//! the triangles themselves.
//!
//! A triangle with corners `a, b, c` (local coordinates, `z` = height) gives the sample at its
//! centroid `(h̄, r̄)` (the mean of the corners' heights and radii), of weight its area, with
//! the tangent `t = (ñ_r, −ñ_h)/|·|` of its oriented normal `ñ = σ (n_z, n·ρ̂)`
//! (`n = (b − a) × (c − a)`, `ρ̂` the radial direction at the centroid, `σ` the sign of
//! `Σ n·ρ̂` over the wall: the wall's outward side, whichever way it is wound or faces).
//! A triangle spanning several rows is spread over them: each row gets the part of the area
//! its heights hold (the triangle's width along `h` is a tent between its lowest, middle and
//! highest corner), at the overlap's middle height and the radius the facet has there.

use super::band::{RowSums, RowTable, Sample, stretch};
use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// One wall triangle as the fidelity segmentation reads it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TriSample {
    /// At the centroid, weight = area.
    pub at: Sample,
    /// Lowest, middle and highest corner height.
    pub h: [f64; 3],
    /// Least and greatest corner radius.
    pub r: (f64, f64),
}

/// The rows of the gradient curve: `rows` rows of height `step`, row `k` centred at
/// `first + k·step` (the curve's heights); row 0 reaches down and row `rows − 1` up without
/// end, so that every height has a row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowGrid {
    /// Height of the centre of row 0, model units.
    pub first: f64,
    /// Height of a row, model units.
    pub step: f64,
    /// Number of rows.
    pub rows: usize,
}

impl RowGrid {
    /// The grid of the curve heights `heights` (increasing, evenly spaced); `None` with fewer
    /// than two rows or a spacing that is not positive.
    pub fn of(heights: &[f64]) -> Option<RowGrid> {
        let (&first, &last) = (heights.first()?, heights.last()?);
        let rows = heights.len();
        let step = (last - first) / (rows.max(2) - 1) as f64;
        (rows >= 2 && step > 0.0 && step.is_finite()).then_some(RowGrid { first, step, rows })
    }

    /// The row holding height `h` (NaN: row 0).
    pub fn row_of(&self, h: f64) -> usize {
        let x = ((h - self.first) / self.step).round();
        if x.is_nan() || x <= 0.0 {
            0
        } else {
            (x as usize).min(self.rows - 1)
        }
    }

    /// The height of boundary `k` (between rows `k − 1` and `k`), `k` in `1..rows`.
    pub fn boundary_height(&self, k: usize) -> f64 {
        self.first + (k as f64 - 0.5) * self.step
    }

    /// The boundary nearest height `h`, in `1..rows` (or 1 for a single row... never 0).
    pub fn boundary_of(&self, h: f64) -> usize {
        let x = ((h - self.first) / self.step + 0.5).round();
        if x.is_nan() || x <= 1.0 {
            1
        } else {
            (x as usize).min(self.rows - 1).max(1)
        }
    }
}

/// Triangles per parallel job.
const CHUNK: usize = 8192;

/// The [`TriSample`] of every triangle of a wall (`positions`, `triangles` in local
/// coordinates), in order (a degenerate one, without area or a corner out of range, has
/// weight 0), and the wall's facing `σ` (±1, see the module docs).
pub fn wall_samples(positions: &[DVec3], triangles: &[[u32; 3]]) -> (Vec<TriSample>, f64) {
    let corners = |t: &[u32; 3]| -> Option<[DVec3; 3]> {
        let [a, b, c] = t.map(|i| positions.get(i as usize).copied());
        Some([a?, b?, c?])
    };
    let facing = |p: &[DVec3; 3]| -> (DVec3, DVec2) {
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let radial = ((p[0] + p[1] + p[2]) / 3.0).truncate().normalize_or_zero();
        (n, DVec2::new(n.z, n.truncate().dot(radial)))
    };
    let outward: f64 = triangles
        .par_chunks(CHUNK)
        .map(|c| {
            c.iter()
                .filter_map(corners)
                .map(|p| facing(&p).1.y)
                .filter(|v| v.is_finite())
                .sum::<f64>()
        })
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    let sign = if outward < 0.0 { -1.0 } else { 1.0 };
    let samples = triangles
        .par_iter()
        .with_min_len(CHUNK)
        .map(|t| {
            let Some(p) = corners(t) else {
                return TriSample::default();
            };
            let (n, f) = facing(&p);
            let area = 0.5 * n.length();
            let r = p.map(|q| q.truncate().length());
            let mut h = p.map(|q| q.z);
            h.sort_by(f64::total_cmp);
            let nn = f * sign;
            let t = DVec2::new(nn.y, -nn.x).normalize_or_zero();
            let usable = area > 0.0
                && area.is_finite()
                && t != DVec2::ZERO
                && h.iter().all(|v| v.is_finite())
                && r.iter().all(|v| v.is_finite());
            TriSample {
                at: Sample {
                    w: if usable { area } else { 0.0 },
                    h: (h[0] + h[1] + h[2]) / 3.0,
                    r: (r[0] + r[1] + r[2]) / 3.0,
                    tangent: t,
                },
                h,
                r: (r[0].min(r[1]).min(r[2]), r[0].max(r[1]).max(r[2])),
            }
        })
        .collect();
    (samples, sign)
}

/// Calls `f(row, w, h, r, t)` for the part of triangle `s` in each row of `grid` it spans
/// (see the module docs).
#[inline]
fn spread(s: &TriSample, grid: &RowGrid, f: &mut impl FnMut(usize, f64, f64, f64, DVec2)) {
    let a = s.at;
    if a.w <= 0.0 {
        return;
    }
    let [lo, mid, hi] = s.h;
    let (k0, k1) = (grid.row_of(lo), grid.row_of(hi));
    if k0 == k1 {
        f(k0, a.w, a.h, a.r, a.tangent);
        return;
    }
    // The tent of the triangle's width along h, sampled at each overlap's middle.
    let tent = |h: f64| {
        if h <= mid {
            if mid > lo { (h - lo) / (mid - lo) } else { 1.0 }
        } else if hi > mid {
            (hi - h) / (hi - mid)
        } else {
            1.0
        }
    };
    // Each row's overlap, or (over more than MAX_PARTS rows) equal parts of the height, each
    // in the row of its middle: (row, middle height, weight).
    let rows = k1 - k0 + 1;
    let parts = rows.min(MAX_PARTS);
    let part = |q: usize| -> (usize, f64, f64) {
        let (b0, b1, k) = if rows <= MAX_PARTS {
            let k = k0 + q;
            let b0 = if k == k0 { lo } else { grid.boundary_height(k) };
            let b1 = if k == k1 {
                hi
            } else {
                grid.boundary_height(k + 1)
            };
            (b0, b1, k)
        } else {
            let step = (hi - lo) / parts as f64;
            let (b0, b1) = (lo + q as f64 * step, lo + (q + 1) as f64 * step);
            (b0, b1, grid.row_of(0.5 * (b0 + b1)))
        };
        let hc = 0.5 * (b0 + b1);
        (k, hc, (b1 - b0).max(0.0) * tent(hc).max(0.0))
    };
    let total: f64 = (0..parts).map(|q| part(q).2).sum();
    if total.is_nan() || total <= 0.0 {
        f(grid.row_of(a.h), a.w, a.h, a.r, a.tangent);
        return;
    }
    let slope = if a.tangent.x.abs() > 1e-9 {
        a.tangent.y / a.tangent.x
    } else {
        0.0
    };
    for q in 0..parts {
        let (k, hc, p) = part(q);
        if p > 0.0 {
            let r = (a.r + (hc - a.h) * slope).clamp(s.r.0, s.r.1);
            f(k, a.w * p / total, hc, r, a.tangent);
        }
    }
}

/// A triangle spanning more rows than this is spread over this many equal parts of its
/// height.
const MAX_PARTS: usize = 4;

/// The [`RowTable`] of `tris` over the rows of `grid`, coordinates scaled by the pot's
/// height (`scale`) about `h0`. A part of a triangle turned from its row's mean tangent by
/// more than the angle whose cosine is `cos_keep` is left out (a facet standing across the
/// wall there: a floor seen through the foot, a ledge; no band's frustum can carry it, and the
/// tilt test leaves it out of the rollout). Also returns the rows' mean tangents (unit; zero
/// for a row without area).
pub fn row_table(
    tris: &[TriSample],
    grid: &RowGrid,
    h0: f64,
    scale: f64,
    cos_keep: f64,
) -> (RowTable, Vec<DVec2>) {
    let n = grid.rows;
    let inv = 1.0 / scale;
    // The rows' mean tangents.
    let tangents: Vec<Vec<DVec2>> = tris
        .par_chunks(CHUNK)
        .map(|c| {
            let mut tan = vec![DVec2::ZERO; n];
            for s in c {
                spread(s, grid, &mut |k, w, _, _, t| tan[k] += w * t);
            }
            tan
        })
        .collect();
    let mut mean = vec![DVec2::ZERO; n];
    for t in &tangents {
        for (m, v) in mean.iter_mut().zip(t) {
            *m += *v;
        }
    }
    let mean: Vec<DVec2> = mean.iter().map(|t| t.normalize_or_zero()).collect();
    type Acc = (Vec<RowSums>, Vec<DVec2>, Vec<DVec2>);
    let chunk = |tris: &[TriSample]| -> Acc {
        let mut sums = vec![RowSums::default(); n];
        let mut tan = vec![DVec2::ZERO; n];
        let mut hr = vec![DVec2::ZERO; n];
        for s in tris {
            spread(s, grid, &mut |k, w, h, r, t| {
                if t.dot(mean[k]) < cos_keep {
                    return;
                }
                let (w, h, r) = (w * inv * inv, (h - h0) * inv, r * inv);
                sums[k].add_scaled(w, h, r, t);
                tan[k] += w * t;
                hr[k] += w * DVec2::new(h, r);
            });
        }
        (sums, tan, hr)
    };
    let parts: Vec<Acc> = tris.par_chunks(CHUNK).map(chunk).collect();
    let mut sums = vec![RowSums::default(); n];
    let mut tan = vec![DVec2::ZERO; n];
    let mut hr = vec![DVec2::ZERO; n];
    for (s, t, p) in &parts {
        for k in 0..n {
            sums[k] = sums[k].plus(&s[k]);
            tan[k] += t[k];
            hr[k] += p[k];
        }
    }
    (RowTable::from_rows(h0, scale, &sums, &tan, &hr), mean)
}

/// A band's exact figures over its triangles on its frustum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BandCheck {
    /// L2 and L∞ after the equal-area scaling, over the triangles kept (1 when none).
    pub l2: f64,
    /// L∞ after the equal-area scaling, over the triangles kept (1 when none).
    pub linf: f64,
    /// Triangles that fold (turned back from the generator, or past the apex) and are not
    /// left out as tilted.
    pub folded: usize,
    /// Their area.
    pub folded_area: f64,
    /// The band's area.
    pub area: f64,
}

/// The exact figures of the bands between `cuts` (heights, increasing), each developed on its
/// frustum `lines[k]` (a point of the generator and its unit direction, `d_h ≥ 0`), over the
/// triangles `tris` (each in the band of its centroid); triangles turned more than the angle
/// whose cosine is `cos_tilt` from their frustum are left out (as the tilted facets are), and
/// with `backward` so are those facing away from it (`cos θ < 0`), else they fold.
pub fn check_bands(
    tris: &[TriSample],
    cuts: &[f64],
    lines: &[(DVec2, DVec2)],
    cos_tilt: f64,
    backward: bool,
) -> Vec<BandCheck> {
    #[derive(Clone, Copy, Default)]
    struct Acc {
        w: f64,
        inv: f64,
        sq: f64,
        big: f64,
        folded: usize,
        folded_area: f64,
        area: f64,
    }
    let nb = cuts.len() + 1;
    let job = |chunk: &[TriSample]| -> Vec<Acc> {
        let mut acc = vec![Acc::default(); nb];
        for s in chunk {
            let a = s.at;
            if a.w <= 0.0 {
                continue;
            }
            let k = cuts.partition_point(|&c| c < a.h);
            let Some(&(p, d)) = lines.get(k) else {
                continue;
            };
            let x = &mut acc[k];
            x.area += a.w;
            let cos = a.tangent.dot(d);
            if cos.abs() < cos_tilt || (backward && cos < 0.0) {
                continue;
            }
            match stretch(a.h, a.r, a.tangent, p, d) {
                Some((sc, sm)) => {
                    x.w += a.w;
                    x.inv += a.w / (sc * sm);
                    x.sq += a.w * 0.5 * (sc * sc + sm * sm);
                    x.big = x.big.max(sc.max(sm));
                }
                None => {
                    x.folded += 1;
                    x.folded_area += a.w;
                }
            }
        }
        acc
    };
    let parts: Vec<Vec<Acc>> = tris.par_chunks(CHUNK).map(job).collect();
    let mut total = vec![Acc::default(); nb];
    for p in &parts {
        for (t, a) in total.iter_mut().zip(p) {
            t.w += a.w;
            t.inv += a.inv;
            t.sq += a.sq;
            t.big = t.big.max(a.big);
            t.folded += a.folded;
            t.folded_area += a.folded_area;
            t.area += a.area;
        }
    }
    total
        .iter()
        .map(|a| {
            let (l2, linf) = if a.w > 0.0 {
                let k2 = a.inv / a.w;
                ((k2 * a.sq / a.w).sqrt(), a.big * k2.sqrt())
            } else {
                (1.0, 1.0)
            };
            BandCheck {
                l2,
                linf,
                folded: a.folded,
                folded_area: a.folded_area,
                area: a.area,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::synth::{PotSpec, revolve};

    fn cone_wall() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let spec = PotSpec {
            profile: vec![
                DVec2::new(0.0, 40.0),
                DVec2::new(30.0, 55.0),
                DVec2::new(90.0, 40.0),
            ],
            around: 96,
            rings_per_span: 12,
            base: false,
            texture_size: (4, 4),
        };
        let m = revolve(&spec, &|_, _| [0, 0, 0]);
        (m.positions, m.triangles)
    }

    #[test]
    fn samples_face_up_the_wall_and_keep_the_area() {
        let (p, t) = cone_wall();
        let (s, sign) = wall_samples(&p, &t);
        assert_eq!(sign, 1.0);
        let area: f64 = t
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| p[i as usize]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
        let sum: f64 = s.iter().map(|s| s.at.w).sum();
        assert!((sum - area).abs() < 1e-9 * area);
        for x in &s {
            // Up the wall: the first span widens (r' = 0.5), the second narrows (−0.25).
            let want = if x.at.h < 30.0 { 0.5 } else { -0.25 };
            assert!(
                (x.at.tangent.y / x.at.tangent.x - want).abs() < 2e-3,
                "{x:?}"
            );
        }
        // Reversed winding: the same tangents.
        let flipped: Vec<[u32; 3]> = t.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let (s2, sign2) = wall_samples(&p, &flipped);
        assert_eq!(sign2, -1.0);
        for (a, b) in s.iter().zip(&s2) {
            assert!((a.at.tangent - b.at.tangent).length() < 1e-12);
        }
    }

    #[test]
    fn rows_spread_the_area_and_a_band_at_the_kink_fits_each_span() {
        let (p, t) = cone_wall();
        let (s, _) = wall_samples(&p, &t);
        let heights: Vec<f64> = (0..360).map(|k| k as f64 * 0.25).collect();
        let grid = RowGrid::of(&heights).unwrap();
        let (table, _) = row_table(&s, &grid, 45.0, 90.0, 0.0);
        let sum: f64 = s.iter().map(|s| s.at.w).sum();
        assert!((table.total_area() - sum).abs() < 1e-9 * sum);
        // Boundary 120 is at h = 29.875: the kink at 30 lies in row 120.
        let k = grid.boundary_of(29.9);
        assert_eq!(k, 120);
        let lower = table.band(0, k, 0.05);
        let upper = table.band(k + 1, 360, 0.05);
        assert!(lower.l2_sq_minus_1 < 1e-4 && upper.l2_sq_minus_1 < 1e-4);
        assert!(table.band(0, 360, 0.05).l2_sq_minus_1 > 10.0 * lower.l2_sq_minus_1);
        // The exact check agrees: each span on its own line is nearly isometric.
        let lines = [
            (DVec2::new(0.0, 40.0), DVec2::new(1.0, 0.5).normalize()),
            (DVec2::new(30.0, 55.0), DVec2::new(1.0, -0.25).normalize()),
        ];
        let c = check_bands(&s, &[30.0], &lines, 0.0, false);
        for b in &c {
            assert!(b.l2 < 1.001 && b.folded == 0, "{b:?}");
        }
        // The two spans swapped: the wall turns back from nothing, but stretches.
        let swapped = [lines[1], lines[0]];
        let c = check_bands(&s, &[30.0], &swapped, 0.0, false);
        assert!(c.iter().all(|b| b.l2 > 1.01), "{c:?}");
    }
}
