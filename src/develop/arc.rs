//! Stage 8 for the cuts for fidelity: the arc-length development of a band whose profile is
//! curved.
//!
//! The frustum's development (Eqs. 2–5, [`crate::develop::frustum`]) projects every point of
//! the profile onto the fitted generator line: where the profile turns away from that line by
//! an angle `β` the meridian is shortened by `cos β` (a band turning 48° loses 10 % of its
//! height at its ends). This development keeps the meridian's length exactly instead:
//!
//! * the band's profile, the curve `(h, r)` its surface sweeps, is sampled in bins of the
//!   parameter `t` along the frustum's generator (the area-weighted mean offset `n` from the
//!   line in each bin); its arc length `S(t)` is the length of the polyline through those
//!   means, piecewise linear in `t` (and `S(0) = 0` at the generator's bottom end);
//! * the radius along the meridian is fitted as a line, `r ≈ a + b·s` (weighted least squares
//!   with weights `dA / r²`, which minimises the area-weighted mean of `(λ − 1)²`, `λ` the
//!   latitudinal stretch below; the meridional stretch is exactly 1);
//! * a point at arc length `s` and azimuth `φ` goes to polar radius `ρ = (a + b·s) / |b|`
//!   about the plane apex and polar angle `ψ = (φ − π)·|b|`, so that the ring at `s` develops
//!   onto an arc of length `2π (a + b·s)`: its latitudinal stretch is `λ = (a + b·s) / r`.
//!   `b = 0` is a rectangle (`X = a (φ − π)`, `Y = s`).
//!
//! The fragment's outline is still an annular sector (angle `2π |b|`) or a rectangle, so the
//! layout and the drawing are unchanged. On a true frustum the profile is the line itself:
//! `S(t) = t`, `a + b·s` is the radius exactly and the map is the frustum's development.
//! `S` increases with `t`, so a band whose frustum development does not fold does not fold
//! here either (up to slivers straddling a knot of `S`).

use crate::develop::frustum::Frustum;
use crate::develop::outline::Outline;
use crate::mesh::Mesh;
use glam::DVec2;
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

/// From this many vertices (triangles) on, the fit's per-vertex (per-triangle) terms are
/// computed in parallel; the sums over them stay sequential.
const PAR_MIN: usize = 8192;

/// Below this `|b|` (`dr/ds`) the development is a rectangle.
pub const CYLINDER_TOL: f64 = 1e-9;

/// Fewest and most bins of the profile along the generator.
const BINS_MIN: usize = 8;
const BINS_MAX: usize = 256;

/// Corners closer to the axis than this fraction of the band's largest radius are left out of
/// the radius fit (their weight `1/r²` would be unbounded; a disc's centre is exact anyway).
const R_FLOOR_REL: f64 = 1e-3;

/// An arc-length development made ready for many points ([`ArcLength::fit`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ArcLength {
    /// The generator's bottom end `(h, r)`, where `t = 0` and `s = 0`.
    origin: DVec2,
    /// Unit direction of the generator, bottom to top.
    dir: DVec2,
    /// Knots of `S`: parameters `t` (increasing) and arc lengths `s` there.
    knots_t: Vec<f64>,
    knots_s: Vec<f64>,
    /// The bins' start `t_lo` and width, and per bin the first knot at or past its start: a
    /// start for the search of [`ArcLength::s_at`] a step or two from its answer.
    t_lo: f64,
    step: f64,
    first_knot: Vec<u32>,
    /// The fitted radius at `s = 0` (`r ≈ a + b·s`), model units.
    pub a: f64,
    /// The fitted `dr/ds`: the sector's angle is `2π|b|`; 0 is a rectangle.
    pub b: f64,
    /// Plane `Y` of `s = 0` at `φ = π` (the generator's bottom height, as for the frustum).
    y0: f64,
}

impl ArcLength {
    /// Fits the arc-length development of `mesh` (local coordinates, a band split at the seam
    /// or not) about the generator of `frustum`. `None` when the band has too little extent
    /// along the generator, or its radius fit fails (turns a full sector over, or reaches the
    /// axis inside the band): the frustum's development then serves.
    pub fn fit(mesh: &Mesh, frustum: &Frustum) -> Option<ArcLength> {
        let g = frustum.top - frustum.bottom;
        let len = g.length();
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let dir = g / len;
        let normal = DVec2::new(-dir.y, dir.x);
        let origin = frustum.bottom;
        let hr: Vec<DVec2> = mesh
            .positions
            .par_iter()
            .with_min_len(PAR_MIN)
            .map(|p| DVec2::new(p.z, p.truncate().length()))
            .collect();
        // Each triangle at its centroid: `(t, n, r, area)`. The centroid stands for the
        // triangle: a corner on the axis (a base's fan) would weigh its third of a large area
        // at r ≈ 0.
        let centroids: Vec<(f64, f64, f64, f64)> = mesh
            .triangles
            .par_iter()
            .with_min_len(PAR_MIN)
            .filter_map(|tri| {
                let [p, q, w] = tri.map(|i| mesh.positions.get(i as usize).copied());
                let area = 0.5 * (q? - p?).cross(w? - p?).length();
                let c = tri.iter().map(|&i| hr[i as usize]).sum::<DVec2>() / 3.0;
                let v = c - origin;
                let t = v.dot(dir);
                (area > 0.0 && area.is_finite() && t.is_finite()).then_some((
                    t,
                    v.dot(normal),
                    c.y,
                    area,
                ))
            })
            .collect();
        let (t_lo, t_hi) = centroids
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c.0), hi.max(c.0))
            });
        if t_hi.is_nan() || t_hi <= t_lo {
            return None;
        }
        let bins = ((hr.len() as f64).sqrt() / 2.0).round() as usize;
        let bins = bins.clamp(BINS_MIN, BINS_MAX);
        let step = (t_hi - t_lo) / bins as f64;
        let floor = R_FLOOR_REL * frustum.bottom.y.max(frustum.top.y);
        let mut sums = vec![BinSums::default(); bins];
        for &(t, n, r, area) in &centroids {
            let k = (((t - t_lo) / step).max(0.0) as usize).min(bins - 1);
            let x = &mut sums[k];
            x.area += area;
            x.area_t += area * t;
            x.area_n += area * n;
            x.per_r += area / r.max(floor);
            x.r2 += area * r * r;
        }
        let filled: Vec<&BinSums> = sums.iter().filter(|x| x.area > 0.0).collect();
        if filled.len() < 2 {
            return None;
        }
        let knots_t: Vec<f64> = filled.iter().map(|x| x.area_t / x.area).collect();
        let mut knots_s = Vec::with_capacity(filled.len());
        let mut s = 0.0;
        knots_s.push(0.0);
        for k in 1..filled.len() {
            let n = |x: &BinSums| x.area_n / x.area;
            s += DVec2::new(knots_t[k] - knots_t[k - 1], n(filled[k]) - n(filled[k - 1])).length();
            knots_s.push(s);
        }
        let first_knot = (0..bins)
            .map(|k| knots_t.partition_point(|&x| x < t_lo + k as f64 * step) as u32)
            .collect();
        let mut arc = ArcLength {
            origin,
            dir,
            knots_t,
            knots_s,
            t_lo,
            step,
            first_knot,
            a: 0.0,
            b: 0.0,
            y0: frustum.bottom.x,
        };
        let s0 = arc.s_at(0.0);
        for s in &mut arc.knots_s {
            *s -= s0;
        }
        // Each bin at its knot's arc length (its area's mean parameter).
        let samples: Vec<Sample> = filled
            .iter()
            .zip(&arc.knots_s)
            .map(|(x, &s)| Sample {
                s,
                area: x.area,
                per_r: x.per_r,
                r2: x.r2,
            })
            .collect();
        // The radius must stay positive over the triangles' centroids (a disc's centre vertex
        // may sit where the fitted radius reaches 0: its fan's triangles then close on the
        // apex, as a disc's do on a frustum).
        let (s_lo, s_hi) = (arc.s_at(t_lo), arc.s_at(t_hi));
        let (a, b) = minimise_stretch(&samples, (s_lo, s_hi), initial(&samples)?)?;
        let ok = |s: f64| a + b * s > 0.0;
        if !(b.abs() <= 1.0 && ok(s_lo) && ok(s_hi) && a.is_finite()) {
            return None;
        }
        arc.a = a;
        arc.b = b;
        Some(arc)
    }

    /// Arc length `S(t)`: piecewise linear through the knots, the end pieces extended.
    fn s_at(&self, t: f64) -> f64 {
        let (ts, ss) = (&self.knots_t, &self.knots_s);
        let n = ts.len();
        // `ts.partition_point(|&x| x <= t)`, from the bin's first knot.
        let bin = ((t - self.t_lo) / self.step).max(0.0) as usize;
        let mut k = self
            .first_knot
            .get(bin.min(self.first_knot.len().saturating_sub(1)))
            .map_or(0, |&k| k as usize);
        while k > 0 && ts[k - 1] > t {
            k -= 1;
        }
        while k < n && ts[k] <= t {
            k += 1;
        }
        let k = k.clamp(1, n - 1);
        let (t0, t1, s0, s1) = (ts[k - 1], ts[k], ss[k - 1], ss[k]);
        s0 + (s1 - s0) * (t - t0) / (t1 - t0)
    }

    /// Arc length of the point of height `h` and radius `r` (its projection on the generator).
    #[inline]
    pub fn s(&self, h: f64, r: f64) -> f64 {
        self.s_at(self.along(h, r))
    }

    fn is_cylinder(&self) -> bool {
        self.b.abs() <= CYLINDER_TOL
    }

    /// Plane position of the point at azimuth `phi` (from the seam), height `h`, radius `r`.
    /// The midpoint (`φ = π`) of the ring at `s = 0` lands at `(0, y0)`; not mirrored as seen
    /// from outside the pot.
    pub fn develop(&self, phi: f64, h: f64, r: f64) -> DVec2 {
        let s = self.s(h, r);
        if self.is_cylinder() {
            return DVec2::new(self.a * (phi - PI), self.y0 + s);
        }
        let k = self.b.abs();
        let rho = (self.a + self.b * s) / k;
        let psi = (phi - PI) * k;
        let half = (0.5 * psi).sin();
        let sag = 2.0 * rho * half * half;
        let y = if self.b < 0.0 {
            self.y0 + s + sag
        } else {
            self.y0 + s - sag
        };
        DVec2::new(rho * psi.sin(), y)
    }

    /// The parameter `t` along the generator of the point of height `h` and radius `r`: its
    /// arc length is `S(t)`, increasing with `t`.
    #[inline]
    pub fn along(&self, h: f64, r: f64) -> f64 {
        (DVec2::new(h, r) - self.origin).dot(self.dir)
    }

    /// Where [`ArcLength::develop`] puts a point across the band: its polar radius `ρ`
    /// (sector) or its `Y` (rectangle). Every point of a ring lies on that arc or line.
    pub fn across(&self, h: f64, r: f64) -> f64 {
        self.across_at(self.along(h, r))
    }

    /// [`ArcLength::across`] of the points at `t` along the generator ([`ArcLength::along`]):
    /// monotone in `t`.
    pub fn across_at(&self, t: f64) -> f64 {
        let s = self.s_at(t);
        if self.is_cylinder() {
            self.y0 + s
        } else {
            (self.a + self.b * s) / self.b.abs()
        }
    }

    /// The outline of a surface spanning `lo..hi` of [`ArcLength::across`].
    pub fn outline_across(&self, lo: f64, hi: f64) -> Outline {
        if self.is_cylinder() {
            return Outline::Rect {
                min: DVec2::new(-PI * self.a, lo),
                max: DVec2::new(PI * self.a, hi),
            };
        }
        let k = self.b.abs();
        let rho0 = self.a / k;
        let apex_above = self.b < 0.0;
        let apex_y = if apex_above {
            self.y0 + rho0
        } else {
            self.y0 - rho0
        };
        Outline::Sector {
            apex: DVec2::new(0.0, apex_y),
            rho_min: lo.max(0.0),
            rho_max: hi,
            theta: TAU * k,
            apex_above,
        }
    }
}

/// Sums over one bin of the profile's triangles (at their centroids, weighted by their areas).
#[derive(Clone, Copy, Debug, Default)]
struct BinSums {
    area: f64,
    /// Σ A t and Σ A n: the centroids' parameter along the generator and offset from it.
    area_t: f64,
    area_n: f64,
    /// Σ A / r.
    per_r: f64,
    /// Σ A r².
    r2: f64,
}

/// One bin as the stretch sees it: its arc length, area, Σ A/r and Σ A r².
#[derive(Clone, Copy, Debug)]
struct Sample {
    s: f64,
    area: f64,
    per_r: f64,
    r2: f64,
}

/// The squared L2 stretch (after the equal-area scaling) of the development `(a, b)`, times 2,
/// with its gradient and Hessian in `(a, b)`.
///
/// A ring at arc length `s` and radius `r` develops onto an arc of radius `a + b s` over the
/// same angle span as its circle: the plane stretches it by `λ = (a + b s) / r` along the ring
/// and not at all along the meridian. Sander's stretch is of the plane-to-surface map, so its
/// singular values are `1/λ` and `1`; scaling the plane by `k` with `k² = E[1] / E[λ]` (equal
/// areas; `E` the area-weighted mean) divides both by `k`, and
/// `2 L2² = E[λ]·(1 + E[λ⁻²])` (with `E` normalised by the total area).
fn stretch(samples: &[Sample], a: f64, b: f64) -> Option<(f64, DVec2, [f64; 3])> {
    let total: f64 = samples.iter().map(|x| x.area).sum();
    let (mut m1, mut g1) = (0.0, DVec2::ZERO);
    let (mut m2, mut g2, mut h2) = (0.0, DVec2::ZERO, [0.0; 3]);
    for x in samples {
        let q = a + b * x.s;
        if q.is_nan() || q <= 0.0 {
            return None;
        }
        // Σ A λ = q Σ A/r; Σ A λ⁻² = Σ A r² / q².
        m1 += q * x.per_r;
        g1 += DVec2::new(x.per_r, x.s * x.per_r);
        let inv2 = x.r2 / (q * q);
        m2 += inv2;
        let d = -2.0 * inv2 / q;
        g2 += DVec2::new(d, d * x.s);
        let dd = 6.0 * inv2 / (q * q);
        h2[0] += dd;
        h2[1] += dd * x.s;
        h2[2] += dd * x.s * x.s;
    }
    let (m1, g1) = (m1 / total, g1 / total);
    let (m2, g2) = (m2 / total, g2 / total);
    let h2 = h2.map(|v| v / total);
    let f = m1 * (1.0 + m2);
    let g = g1 * (1.0 + m2) + g2 * m1;
    let h = [
        2.0 * g1.x * g2.x + m1 * h2[0],
        g1.x * g2.y + g1.y * g2.x + m1 * h2[1],
        2.0 * g1.y * g2.y + m1 * h2[2],
    ];
    f.is_finite().then_some((f, g, h))
}

/// The start of the minimisation: the least-squares line `r ≈ a + b s` with weights `A / r²`
/// (the second-order expansion of the stretch about `λ = 1`). From the bins' sums: each bin's
/// `r` taken as `√(Σ A r² / A)`.
fn initial(samples: &[Sample]) -> Option<(f64, f64)> {
    let (mut sw, mut ss, mut sss, mut sr, mut ssr) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for x in samples {
        let r = (x.r2 / x.area).sqrt();
        let w = x.area / (r * r);
        if !w.is_finite() {
            continue;
        }
        sw += w;
        ss += w * x.s;
        sss += w * x.s * x.s;
        sr += w * r;
        ssr += w * x.s * r;
    }
    if sw.is_nan() || sw <= 0.0 {
        return None;
    }
    let (ms, mr) = (ss / sw, sr / sw);
    let var = sss / sw - ms * ms;
    if var.is_nan() || var <= 0.0 {
        return None;
    }
    let b = (ssr / sw - ms * mr) / var;
    Some((mr - b * ms, b))
}

/// Newton's method on [`stretch`] from `start`, halving a step that does not lower it or that
/// takes the radius `a + b s` to 0 inside `span`; a few iterations reach rounding.
fn minimise_stretch(samples: &[Sample], span: (f64, f64), start: (f64, f64)) -> Option<(f64, f64)> {
    let inside = |a: f64, b: f64| a + b * span.0 > 0.0 && a + b * span.1 > 0.0;
    let (mut a, mut b) = start;
    if !inside(a, b) {
        return None;
    }
    let (mut f, mut g, mut h) = stretch(samples, a, b)?;
    for _ in 0..NEWTON_STEPS {
        let det = h[0] * h[2] - h[1] * h[1];
        // Newton's step where the Hessian is positive definite, else steepest descent.
        let mut step = if h[0] > 0.0 && det > 0.0 {
            -DVec2::new(h[2] * g.x - h[1] * g.y, h[0] * g.y - h[1] * g.x) / det
        } else {
            -g * (a.abs().max(1e-300) / g.length().max(1e-300)) * 1e-2
        };
        let mut moved = false;
        for _ in 0..HALVINGS {
            let (na, nb) = (a + step.x, b + step.y);
            if inside(na, nb)
                && let Some(next) = stretch(samples, na, nb)
                && next.0 < f
            {
                (a, b) = (na, nb);
                (f, g, h) = next;
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    Some((a, b))
}

/// Newton iterations of [`minimise_stretch`], and step halvings per iteration.
const NEWTON_STEPS: usize = 30;
const HALVINGS: usize = 40;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::distortion::distortion;
    use crate::develop::frustum::fit;
    use crate::develop::seam::split_at_seam_known;
    use crate::mesh::synth::{PotSpec, revolve};
    use crate::params::FitKind;

    fn pot(profile: &[(f64, f64)], around: usize, rings: usize) -> Mesh {
        revolve(
            &PotSpec {
                profile: profile.iter().map(|&(h, r)| DVec2::new(h, r)).collect(),
                around,
                rings_per_span: rings,
                base: false,
                texture_size: (2, 2),
            },
            &|_, _| [0, 0, 0],
        )
    }

    fn rollout(mesh: &Mesh, arc: &ArcLength) -> (Mesh, Vec<DVec2>) {
        let split = split_at_seam_known(mesh, 0.0, 1e-9, None, None);
        let plane = split
            .mesh
            .positions
            .iter()
            .zip(&split.phi)
            .map(|(p, &phi)| arc.develop(phi, p.z, p.truncate().length()))
            .collect();
        (split.mesh, plane)
    }

    /// On a true frustum, a cylinder and a flat ring the development is exact (an isometry):
    /// the knots lie on the generator, `S(t) = t`, and `a + b·s` is the radius.
    #[test]
    fn a_frustum_develops_exactly() {
        for profile in [
            [(0.0, 10.0), (20.0, 15.0)],
            [(0.0, 15.0), (20.0, 10.0)],
            [(0.0, 10.0), (20.0, 10.0)],
            [(5.0, 2.0), (5.0, 10.0)],
        ] {
            let mesh = pot(&profile, 180, 6);
            let f = fit(&mesh, profile[0].0, profile[1].0, FitKind::Lsq, false).expect("area");
            let arc = ArcLength::fit(&mesh, &f).expect("fits");
            let slant = (DVec2::from(profile[1]) - DVec2::from(profile[0])).length();
            assert!((arc.s(profile[1].0, profile[1].1) - slant).abs() < 1e-9 * slant);
            let (m, plane) = rollout(&mesh, &arc);
            let d = distortion(&m.positions, &plane, &m.triangles);
            assert!((d.l2 - 1.0).abs() < 1e-9, "{profile:?}: {d:?}");
            assert_eq!(d.flipped, 0);
        }
    }

    /// A band turning 48° (a shoulder): the meridian keeps its length, and the rollout is truer
    /// than the frustum's projection onto its generator.
    #[test]
    fn a_curved_band_keeps_its_meridian_length_and_is_truer() {
        let profile: Vec<(f64, f64)> = (0..=24)
            .map(|k| {
                let u = k as f64 / 24.0 * 48f64.to_radians();
                (40.0 * u.sin(), 60.0 + 40.0 * (1.0 - u.cos()))
            })
            .collect();
        let mesh = pot(&profile, 240, 8);
        let (h0, h1) = (profile[0].0, profile[24].0);
        let f = fit(&mesh, h0, h1, FitKind::Lsq, false).expect("area");
        let arc = ArcLength::fit(&mesh, &f).expect("fits");
        let length = 40.0 * 48f64.to_radians();
        let s = arc.s(h1, profile[24].1) - arc.s(h0, profile[0].1);
        // The polyline of the mesh's rings is a chord of the arc: shorter by (δ²/24) relative.
        assert!((s - length).abs() < 2e-3 * length, "{s} vs {length}");
        let (m, plane) = rollout(&mesh, &arc);
        let ours = distortion(&m.positions, &plane, &m.triangles);
        let split = split_at_seam_known(&mesh, 0.0, 1e-9, None, None);
        let theirs: Vec<DVec2> = split
            .mesh
            .positions
            .iter()
            .zip(&split.phi)
            .map(|(p, &phi)| f.develop(phi, p.z, p.truncate().length()))
            .collect();
        let frustum = distortion(&split.mesh.positions, &theirs, &split.mesh.triangles);
        assert_eq!(ours.flipped, 0);
        assert!(
            ours.l2 - 1.0 < 0.5 * (frustum.l2 - 1.0),
            "arc {ours:?} frustum {frustum:?}"
        );
    }
}
