//! The outline of a developed fragment (annular sector or rectangle) and its geometry:
//! sampling as a polygon, bounds, containment.

use glam::DVec2;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The outline of a developed frustum in the plane (model units, before layout).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Outline {
    /// Annular sector centred on `apex`, radii `rho_min..rho_max`, spanning `theta` radians
    /// symmetric about the vertical through the apex; the band lies below the apex when
    /// `apex_above` (narrowing upward), above it otherwise.
    Sector {
        /// The apex of the developed cone, plane coordinates.
        apex: DVec2,
        /// The inner radius of the sector (model units).
        rho_min: f64,
        /// The outer radius of the sector (model units).
        rho_max: f64,
        /// The sector's angle, radians.
        theta: f64,
        /// The band lies below the apex (the frustum narrows upward).
        apex_above: bool,
    },
    /// Axis-aligned rectangle (a cylinder's development).
    Rect {
        /// The corner of least x and y, plane coordinates.
        min: DVec2,
        /// The corner of greatest x and y, plane coordinates.
        max: DVec2,
    },
}

/// Angles within this of 2π count as a full turn (a disc or an annulus).
const FULL_TURN_EPS: f64 = 1e-9;

/// Smallest tolerance used for sampling, relative to the outline's size, so that a zero,
/// negative or NaN `tol` still gives a finite polygon.
const MIN_REL_TOL: f64 = 1e-7;

impl Outline {
    /// A closed polygon (counter-clockwise, no repeated end point) within `tol` of the outline.
    ///
    /// Every vertex lies on the exact outline. Arcs are cut into chords with the
    /// chord–sagitta rule: a chord subtending `δ` on an arc of radius `ρ` strays
    /// `ρ·(1 − cos(δ/2))` from it, so `δ = 2·acos(1 − tol/ρ)`; every arc gets an even number of
    /// chords (at least one per quarter turn), so its midpoint `ψ' = 0` is a vertex and the
    /// polygon is exactly mirror-symmetric about the apex's vertical.
    ///
    /// A full-turn sector (`theta ≈ 2π`) is a disc (`rho_min = 0`: the sampled outer circle)
    /// or an annulus, given as a keyhole: the outer circle, a cut along the seam, the inner
    /// circle backwards and the cut back (the two cut edges coincide; the region enclosed is
    /// the annulus and point-in-polygon tests treat it so). `tol` is in model units; values
    /// below `1e-7` of the outline's size are raised to that.
    pub fn polygon(&self, tol: f64) -> Vec<DVec2> {
        match *self {
            Outline::Rect { min, max } => {
                vec![min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)]
            }
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let tol = effective_tol(tol, rho_max);
                let full = is_full_turn(theta);
                let theta = if full { TAU } else { theta.max(0.0) };
                // Increasing ψ' turns counter-clockwise about the apex when the band lies below
                // it, clockwise when it lies above; the outer arc must run counter-clockwise.
                let ccw = if apex_above { 1.0 } else { -1.0 };
                let n_outer = arc_chords(rho_max, theta, tol);
                let mut out = Vec::with_capacity(n_outer + arc_chords(rho_min, theta, tol) + 2);
                let half = (n_outer / 2) as i64;
                let outer_end = if full && rho_min <= 0.0 {
                    half - 1
                } else {
                    half
                };
                for k in -half..=outer_end {
                    let psi = ccw * theta * (k as f64) / (n_outer as f64);
                    out.push(apex + rho_max * sector_dir(psi, apex_above));
                }
                if rho_min > 0.0 {
                    let n_inner = arc_chords(rho_min, theta, tol);
                    let half = (n_inner / 2) as i64;
                    for k in (-half..=half).rev() {
                        let psi = ccw * theta * (k as f64) / (n_inner as f64);
                        out.push(apex + rho_min * sector_dir(psi, apex_above));
                    }
                } else if !full {
                    out.push(apex);
                }
                out
            }
        }
    }

    /// Bounding box `(min, max)`, exact: the corners plus the outer arc's extreme points in
    /// ±X and ±Y that fall within the sector's angle.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match *self {
            Outline::Rect { min, max } => (min.min(max), min.max(max)),
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let half = if is_full_turn(theta) {
                    PI
                } else {
                    0.5 * theta.max(0.0)
                };
                let corner = sector_dir(half, apex_above);
                let mirror = DVec2::new(-corner.x, corner.y);
                let mut lo = apex + rho_max * corner;
                let mut hi = lo;
                for p in [
                    apex + rho_max * mirror,
                    apex + rho_min * corner,
                    apex + rho_min * mirror,
                ] {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                let axis = if apex_above { -1.0 } else { 1.0 };
                // Extreme directions: ψ' = 0 (along the axis), ±π/2 (sideways), π (against).
                let extremes = [
                    (0.0, DVec2::new(0.0, axis)),
                    (FRAC_PI_2, DVec2::X),
                    (FRAC_PI_2, DVec2::NEG_X),
                    (PI, DVec2::new(0.0, -axis)),
                ];
                for (psi, dir) in extremes {
                    if psi <= half {
                        let p = apex + rho_max * dir;
                        lo = lo.min(p);
                        hi = hi.max(p);
                    }
                }
                (lo, hi)
            }
        }
    }

    /// Is `p` inside (or on) the outline? A point of a sector is inside when
    /// `rho_min ≤ |p − apex| ≤ rho_max` and its angle from the band's axis is at most `θ/2`
    /// (tested as `v·axis ≥ |v|·cos(θ/2)`, no trigonometry per point); boundaries are
    /// inclusive up to a relative `1e-12`.
    pub fn contains(&self, p: DVec2) -> bool {
        self.inside_test().contains(p)
    }

    /// [`Outline::contains`] with its per-outline constants (`cos(θ/2)`, the tolerance)
    /// worked out once, for loops that test many points.
    pub fn inside_test(&self) -> InsideTest {
        let (cos_half, eps) = match *self {
            Outline::Rect { .. } => (1.0, 0.0),
            Outline::Sector { rho_max, theta, .. } => (
                (0.5 * theta).cos(),
                1e-12 * rho_max.abs().max(f64::MIN_POSITIVE),
            ),
        };
        InsideTest {
            outline: *self,
            cos_half,
            eps,
        }
    }
}

/// An [`Outline`] ready to test many points ([`Outline::inside_test`]).
#[derive(Clone, Copy, Debug)]
pub struct InsideTest {
    outline: Outline,
    /// `cos(θ/2)` of a sector.
    cos_half: f64,
    /// A sector's radial tolerance, `1e-12·rho_max`.
    eps: f64,
}

impl InsideTest {
    /// The outline tested.
    pub fn outline(&self) -> &Outline {
        &self.outline
    }

    /// Exactly [`Outline::contains`].
    #[inline]
    pub fn contains(&self, p: DVec2) -> bool {
        match self.outline {
            Outline::Rect { min, max } => {
                let (lo, hi) = (min.min(max), min.max(max));
                p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y
            }
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let v = p - apex;
                let r = v.length();
                let eps = self.eps;
                if !(r >= rho_min - eps && r <= rho_max + eps) {
                    return false;
                }
                if is_full_turn(theta) {
                    return true;
                }
                let along = if apex_above { -v.y } else { v.y };
                along >= r * self.cos_half - 1e-12 * r
            }
        }
    }
}

impl Outline {
    /// The outline moved by `offset`.
    pub fn translated(&self, offset: DVec2) -> Outline {
        match *self {
            Outline::Rect { min, max } => Outline::Rect {
                min: min + offset,
                max: max + offset,
            },
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => Outline::Sector {
                apex: apex + offset,
                rho_min,
                rho_max,
                theta,
                apex_above,
            },
        }
    }

    /// The midpoint of the top boundary (on the vertical through the apex, or the rectangle's
    /// centre line): where the fragment above touches this one on the pot.
    pub fn top_centre(&self) -> DVec2 {
        self.end_centre(true)
    }

    /// The midpoint of the bottom boundary (see [`Outline::top_centre`]).
    pub fn bottom_centre(&self) -> DVec2 {
        self.end_centre(false)
    }

    /// The midpoint of the top (`top`) or bottom boundary. A band below its apex has its top
    /// on the inner arc; a band above its apex, on the outer one.
    fn end_centre(&self, top: bool) -> DVec2 {
        match *self {
            Outline::Rect { min, max } => DVec2::new(
                0.5 * (min.x + max.x),
                if top {
                    min.y.max(max.y)
                } else {
                    min.y.min(max.y)
                },
            ),
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                apex_above,
                ..
            } => {
                let rho = if top == apex_above { rho_min } else { rho_max };
                apex + DVec2::new(0.0, if apex_above { -rho } else { rho })
            }
        }
    }

    /// Exact area in squared model units (`θ/2·(ρmax² − ρmin²)` for a sector).
    pub fn area(&self) -> f64 {
        match *self {
            Outline::Rect { min, max } => ((max.x - min.x) * (max.y - min.y)).abs(),
            Outline::Sector {
                rho_min,
                rho_max,
                theta,
                ..
            } => {
                let theta = if is_full_turn(theta) { TAU } else { theta };
                0.5 * theta * (rho_max * rho_max - rho_min * rho_min)
            }
        }
    }
}

/// Is `theta` a full turn (within [`FULL_TURN_EPS`] of 2π, or more)?
pub(crate) fn is_full_turn(theta: f64) -> bool {
    theta >= TAU - FULL_TURN_EPS
}

/// The unit direction from the apex at developed angle `psi` (ψ'): `(sin ψ', −cos ψ')` when the
/// band lies below the apex, `(sin ψ', cos ψ')` otherwise.
fn sector_dir(psi: f64, apex_above: bool) -> DVec2 {
    let (s, c) = psi.sin_cos();
    DVec2::new(s, if apex_above { -c } else { c })
}

/// `tol`, raised to [`MIN_REL_TOL`] of `size` (also when `tol` is NaN).
fn effective_tol(tol: f64, size: f64) -> f64 {
    let floor = MIN_REL_TOL * size.abs().max(f64::MIN_POSITIVE);
    if tol > floor { tol } else { floor }
}

/// Even number of chords for an arc of radius `rho` over `theta` radians staying within `tol`
/// (chord–sagitta rule), at least two and at least one per quarter turn.
fn arc_chords(rho: f64, theta: f64, tol: f64) -> usize {
    if rho.is_nan() || theta.is_nan() || rho <= 0.0 || theta <= 0.0 {
        return 2;
    }
    let step = if tol >= rho {
        PI
    } else {
        2.0 * (1.0 - tol / rho).acos()
    };
    let by_tol = (theta / step).ceil();
    let by_quarter = (theta / FRAC_PI_2).ceil();
    let n = by_tol.max(by_quarter).clamp(1.0, 1e8) as usize;
    n + (n & 1)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::raster::linework::segment_distance as seg_dist;

    fn sector(rho_min: f64, rho_max: f64, theta: f64, apex_above: bool) -> Outline {
        Outline::Sector {
            apex: DVec2::new(3.0, -2.0),
            rho_min,
            rho_max,
            theta,
            apex_above,
        }
    }

    fn cases() -> Vec<Outline> {
        let mut out = Vec::new();
        for above in [true, false] {
            out.push(sector(10.0, 25.0, 1.2, above));
            out.push(sector(40.0, 45.0, 3.9, above));
            out.push(sector(0.0, 20.0, 2.0, above));
            out.push(sector(5.0, 20.0, TAU, above));
            out.push(sector(0.0, 20.0, TAU, above));
        }
        out.push(Outline::Rect {
            min: DVec2::new(-3.0, 1.0),
            max: DVec2::new(4.0, 2.5),
        });
        out
    }

    /// Distance from `p` to the exact boundary (a full annulus keeps its cut along the seam).
    pub(crate) fn boundary_dist(o: &Outline, p: DVec2) -> f64 {
        match *o {
            Outline::Rect { min, max } => {
                let c = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
                (0..4)
                    .map(|i| seg_dist(p, c[i], c[(i + 1) % 4]))
                    .fold(f64::INFINITY, f64::min)
            }
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let v = p - apex;
                let r = v.length();
                let axis = if apex_above { -1.0 } else { 1.0 };
                let psi = v.x.atan2(axis * v.y);
                let half = 0.5 * theta.min(TAU);
                let mut d = f64::INFINITY;
                if psi.abs() <= half {
                    d = d.min((r - rho_max).abs());
                    if rho_min > 0.0 {
                        d = d.min((r - rho_min).abs());
                    }
                }
                for end in [-half, half] {
                    let dir = sector_dir(end, apex_above);
                    for rho in [rho_min, rho_max] {
                        d = d.min(p.distance(apex + rho * dir));
                    }
                    if !(is_full_turn(theta) && rho_min == 0.0) {
                        d = d.min(seg_dist(p, apex + rho_min * dir, apex + rho_max * dir));
                    }
                }
                d
            }
        }
    }

    /// Dense points of the exact boundary.
    fn boundary_samples(o: &Outline, n: usize) -> Vec<DVec2> {
        match *o {
            Outline::Rect { min, max } => {
                let c = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
                (0..4 * n)
                    .map(|k| c[k / n].lerp(c[(k / n + 1) % 4], (k % n) as f64 / n as f64))
                    .collect()
            }
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let disc = is_full_turn(theta) && rho_min == 0.0;
                let theta = theta.min(TAU);
                let mut out = Vec::new();
                for k in 0..=n {
                    let psi = theta * (k as f64 / n as f64 - 0.5);
                    let dir = sector_dir(psi, apex_above);
                    out.push(apex + rho_max * dir);
                    if disc {
                        continue;
                    }
                    out.push(apex + rho_min * dir);
                    let edge = sector_dir(0.5 * theta, apex_above);
                    let rho = rho_min + (rho_max - rho_min) * k as f64 / n as f64;
                    out.push(apex + rho * edge);
                    out.push(apex + rho * DVec2::new(-edge.x, edge.y));
                }
                out
            }
        }
    }

    fn signed_area(poly: &[DVec2]) -> f64 {
        let n = poly.len();
        0.5 * (0..n)
            .map(|i| poly[i].perp_dot(poly[(i + 1) % n]))
            .sum::<f64>()
    }

    fn inside_even_odd(p: DVec2, poly: &[DVec2]) -> bool {
        let n = poly.len();
        let mut inside = false;
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
        inside
    }

    #[test]
    fn polygon_is_ccw_and_within_tol_both_ways() {
        for tol in [0.5, 0.01] {
            for o in cases() {
                let poly = o.polygon(tol);
                let area = signed_area(&poly);
                assert!(area > 0.0, "{o:?}: not counter-clockwise");
                assert_ne!(poly.first(), poly.last(), "{o:?}: repeated end point");
                // Polygon → exact: vertices on the outline, every edge point within tol.
                let n = poly.len();
                for i in 0..n {
                    let (a, b) = (poly[i], poly[(i + 1) % n]);
                    assert!(boundary_dist(&o, a) < 1e-9, "{o:?}: vertex {a} off outline");
                    for k in 1..8 {
                        let q = a.lerp(b, k as f64 / 8.0);
                        assert!(
                            boundary_dist(&o, q) <= tol * (1.0 + 1e-9),
                            "{o:?} tol {tol}"
                        );
                    }
                }
                // Exact → polygon.
                for q in boundary_samples(&o, 400) {
                    let d = (0..n)
                        .map(|i| seg_dist(q, poly[i], poly[(i + 1) % n]))
                        .fold(f64::INFINITY, f64::min);
                    assert!(d <= tol * (1.0 + 1e-9), "{o:?}: {q} is {d} from polygon");
                }
                // Area close to exact, within perimeter × tol.
                let (lo, hi) = o.bounds();
                let perimeter = 4.0 * (hi - lo).max_element() * 2.0;
                assert!((area - o.area()).abs() <= perimeter * tol, "{o:?}");
            }
        }
    }

    #[test]
    fn polygon_region_matches_contains_away_from_boundary() {
        let tol = 0.05;
        for o in cases() {
            let poly = o.polygon(tol);
            let (lo, hi) = o.bounds();
            let (lo, hi) = (lo - DVec2::splat(1.0), hi + DVec2::splat(1.0));
            let mut checked = 0;
            for i in 0..61 {
                for j in 0..61 {
                    let p = lo + (hi - lo) * DVec2::new(i as f64 / 60.0, j as f64 / 60.0);
                    if boundary_dist(&o, p) <= 2.0 * tol {
                        continue;
                    }
                    assert_eq!(inside_even_odd(p, &poly), o.contains(p), "{o:?} at {p}");
                    checked += 1;
                }
            }
            assert!(checked > 1000);
        }
    }

    #[test]
    fn polygon_midpoints_and_chord_count() {
        let o = sector(10.0, 25.0, 1.2, false);
        let poly = o.polygon(0.01);
        // Both arcs have their ψ' = 0 point as a vertex.
        assert!(poly.contains(&o.top_centre()));
        assert!(poly.contains(&o.bottom_centre()));
        // Chord–sagitta: outer arc needs ⌈1.2 / (2·acos(1 − 0.01/25))⌉ = 22 chords.
        let step = 2.0 * (1.0f64 - 0.01 / 25.0).acos();
        let need = (1.2 / step).ceil() as usize;
        assert_eq!(need, 22);
        let inner = (1.2 / (2.0 * (1.0f64 - 0.01 / 10.0).acos())).ceil() as usize;
        let inner = inner + inner % 2;
        assert_eq!(poly.len(), need + 1 + inner + 1);
        assert!(o.polygon(0.1).len() < poly.len());
    }

    #[test]
    fn bounds_exact_both_orientations() {
        let s2 = 0.5f64.sqrt();
        let apex = DVec2::new(3.0, -2.0);
        let check = |o: Outline, lo: DVec2, hi: DVec2| {
            let (l, h) = o.bounds();
            assert!(
                l.distance(lo) < 1e-12 && h.distance(hi) < 1e-12,
                "{o:?}: {l} {h}"
            );
        };
        let q = FRAC_PI_2;
        check(
            sector(1.0, 2.0, q, true),
            apex + DVec2::new(-2.0 * s2, -2.0),
            apex + DVec2::new(2.0 * s2, -s2),
        );
        check(
            sector(1.0, 2.0, q, false),
            apex + DVec2::new(-2.0 * s2, s2),
            apex + DVec2::new(2.0 * s2, 2.0),
        );
        // Wider than a half turn: the sideways extremes and the raised tips count.
        check(
            sector(1.0, 2.0, 1.5 * PI, true),
            apex + DVec2::new(-2.0, -2.0),
            apex + DVec2::new(2.0, 2.0 * s2),
        );
        check(
            sector(1.0, 2.0, 1.5 * PI, false),
            apex + DVec2::new(-2.0, -2.0 * s2),
            apex + DVec2::new(2.0, 2.0),
        );
        check(
            sector(0.0, 2.0, q, false),
            apex + DVec2::new(-2.0 * s2, 0.0),
            apex + DVec2::new(2.0 * s2, 2.0),
        );
        check(
            sector(1.0, 2.0, TAU, true),
            apex - DVec2::splat(2.0),
            apex + DVec2::splat(2.0),
        );
        // Against dense sampling for every case.
        for o in cases() {
            let (lo, hi) = o.bounds();
            let pts = boundary_samples(&o, 20000);
            let (slo, shi) = pts
                .iter()
                .fold((pts[0], pts[0]), |(a, b), p| (a.min(*p), b.max(*p)));
            assert!(
                slo.cmpge(lo - 1e-12).all() && shi.cmple(hi + 1e-12).all(),
                "{o:?}"
            );
            assert!(slo.distance(lo) < 1e-5 && shi.distance(hi) < 1e-5, "{o:?}");
        }
    }

    #[test]
    fn contains_sector_and_rect() {
        let apex = DVec2::new(3.0, -2.0);
        let below = sector(1.0, 2.0, 1.0, true);
        assert!(below.contains(apex + DVec2::new(0.0, -1.5)));
        assert!(below.contains(apex + DVec2::new(0.0, -1.0)));
        assert!(!below.contains(apex + DVec2::new(0.0, 1.5)));
        assert!(!below.contains(apex + DVec2::new(0.0, -0.9)));
        assert!(!below.contains(apex + DVec2::new(0.0, -2.1)));
        let edge = 1.5 * sector_dir(0.5, true);
        assert!(below.contains(apex + edge));
        assert!(!below.contains(apex + 1.5 * sector_dir(0.52, true)));
        let above = sector(1.0, 2.0, 1.0, false);
        assert!(above.contains(apex + DVec2::new(0.0, 1.5)));
        assert!(!above.contains(apex + DVec2::new(0.0, -1.5)));
        // Wide sectors reach past the sides.
        let wide = sector(1.0, 2.0, 1.5 * PI, true);
        assert!(wide.contains(apex + DVec2::new(1.5, 0.1)));
        assert!(!wide.contains(apex + DVec2::new(0.0, 1.5)));
        let fan = sector(0.0, 2.0, 1.0, false);
        assert!(fan.contains(apex));
        let annulus = sector(1.0, 2.0, TAU, false);
        assert!(annulus.contains(apex + DVec2::new(0.0, -1.5)));
        assert!(!annulus.contains(apex));
        let disc = sector(0.0, 2.0, TAU, false);
        assert!(disc.contains(apex) && disc.contains(apex + DVec2::new(-1.0, -1.0)));
        let rect = Outline::Rect {
            min: DVec2::new(0.0, 0.0),
            max: DVec2::new(2.0, 1.0),
        };
        assert!(rect.contains(DVec2::new(2.0, 0.5)) && !rect.contains(DVec2::new(2.01, 0.5)));
    }

    #[test]
    fn translated_moves_everything() {
        let d = DVec2::new(-1.5, 7.0);
        for o in cases() {
            let t = o.translated(d);
            let ((a, b), (c, e)) = (o.bounds(), t.bounds());
            assert!((c - a - d).length() < 1e-12 && (e - b - d).length() < 1e-12);
            assert_eq!(t.top_centre(), o.top_centre() + d);
            assert!(t.contains(o.top_centre() + d));
            assert!((t.area() - o.area()).abs() < 1e-9);
        }
    }
}
