//! Facets that a segment's frustum cannot carry: those standing across it.
//!
//! Development maps a point at `(φ, h, r)` to the plane through its closest point on the
//! frustum's generator (see [`Frustum::develop`]). A facet lying along the frustum keeps its
//! shape; one standing across it — a horizontal ledge or the underside of a flange on a steep
//! band, the rim of a lid seen edge-on, the sides of relief — collapses onto a sliver, and a few
//! such slivers dominate the distortion (the stretch grows like `1 / cos θ` with `θ` the angle
//! between the facet's normal and the frustum's). They carry little decoration that could be
//! read in the drawing anyway, so they are left out and counted.
//!
//! The frustum's unit normal at azimuth `φ`, for the generator `g = top − bottom = (Δh, Δr)`,
//! is `N = (Δh ρ̂ − Δr ẑ) / |g|` with `ρ̂ = (cos φ, sin φ, 0)`; a facet with unit normal `n`
//! (either orientation) has `cos θ = |n · N|`. A flat ring (`Δh = 0`) has `N = ±ẑ`.

use crate::develop::frustum::Frustum;
use crate::mesh::Mesh;
use glam::{DVec2, DVec3};
use serde::Serialize;

/// What was left out of one segment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Tilted {
    /// Facets left out.
    pub triangles: usize,
    /// Their area, squared model units.
    pub area: f64,
}

/// Angle in degrees between the normal of triangle `t` of `piece` (local coordinates) and the
/// frustum's normal at its centroid's azimuth, in `0..=90` (either orientation); `None` for
/// a degenerate triangle (no normal), a corner out of range, or a centroid on the axis.
pub fn tilt_deg(piece: &Mesh, t: usize, frustum: &Frustum) -> Option<f64> {
    Some(tilt_cos(piece, t, frustum)?.acos().to_degrees())
}

/// `piece` without the facets tilted more than `max_deg` degrees from `frustum`
/// ([`tilt_deg`]), and what was left out. Degenerate facets are kept (they carry no area and
/// the distortion measure skips them). `max_deg ≥ 90` keeps everything.
pub fn drop_tilted(piece: &Mesh, frustum: &Frustum, max_deg: f64) -> (Mesh, Tilted) {
    drop_tilted_owned(piece.clone(), frustum, max_deg)
}

/// From this many triangles on, the tilts are measured in parallel.
const PAR_MIN: usize = 16384;

/// [`drop_tilted`] taking the piece by value: returned as it is (no copy) when nothing is
/// left out. The test is [`tilt_deg`]'s without the `acos`: a facet is left out when
/// `cos θ < cos(max_deg)` (`acos` decreases), all of them with a normal when `max_deg < 0`.
pub fn drop_tilted_owned(piece: Mesh, frustum: &Frustum, max_deg: f64) -> (Mesh, Tilted) {
    let (piece, tilted, _) = drop_tilted_used(piece, frustum, max_deg);
    (piece, tilted)
}

/// Per vertex of a filtered piece the vertex of the piece it is, and per triangle the
/// triangle.
pub(crate) type KeptOf = (Vec<u32>, Vec<u32>);

/// [`drop_tilted_owned`], also returning, when facets were left out (and the vertices
/// renumbered), the vertex of `piece` each vertex of the result is and the triangle of
/// `piece` each triangle of the result is.
pub(crate) fn drop_tilted_used(
    piece: Mesh,
    frustum: &Frustum,
    max_deg: f64,
) -> (Mesh, Tilted, Option<KeptOf>) {
    drop_tilted_known(piece, frustum, max_deg, None)
}

/// What the tilt test needs of one triangle with corners `a, b, c` (local coordinates),
/// whatever the frustum: with `n = (b − a) × (c − a)` and `c_xy = (a + b + c)_xy`, the dot
/// `n_xy · c_xy`, `n_z`, `|n|²` and `|c_xy|`, each computed as [`drop_tilted_owned`]'s test
/// computes it (the same bits), so that the test of a triangle left whole by the cuts can
/// read them from its wall triangle's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TiltTerms {
    ndc: f64,
    nz: f64,
    n2: f64,
    l: f64,
}

impl TiltTerms {
    /// The terms of the triangle `a, b, c`.
    #[inline]
    pub fn of(a: DVec3, b: DVec3, c: DVec3) -> TiltTerms {
        let n = (b - a).cross(c - a);
        let cxy = (a + b + c).truncate();
        TiltTerms {
            ndc: n.truncate().dot(cxy),
            nz: n.z,
            n2: n.length_squared(),
            l: cxy.length(),
        }
    }

    /// The terms of every triangle of `mesh` (in parallel; `TiltTerms::default()`, never
    /// left out, for one with a corner index out of range).
    pub fn of_mesh(mesh: &Mesh) -> Vec<TiltTerms> {
        use rayon::prelude::*;
        mesh.triangles
            .par_iter()
            .with_min_len(PAR_MIN / 2)
            .map(|tri| {
                let [a, b, c] = tri.map(|v| mesh.positions.get(v as usize).copied());
                match (a, b, c) {
                    (Some(a), Some(b), Some(c)) => TiltTerms::of(a, b, c),
                    _ => TiltTerms::default(),
                }
            })
            .collect()
    }

    /// Is the triangle left out of a frustum of generator `g` (`g2 = |g|²`) at the squared
    /// cosine limit `cos2`? `cos θ = |n · N'| / (|n| |N'|)` with `N' = (g.x c_xy, −|c_xy| g.y)`
    /// (`|N'| = |c_xy| |g|`), compared squared: `(g.x n_xy·c_xy − |c_xy| g.y n_z)² <
    /// cos² |n|² |c_xy|² |g|²`. Not for a degenerate triangle (no normal), a centroid on the
    /// axis, or a generator without a finite, positive length.
    ///
    /// The caller tests `g2` once (`0 < g2 < ∞`); here `0 < x < ∞` is `x > 0` and finite, and
    /// the tests are combined without branches (the product of an unusable triangle may be
    /// NaN, which its flags then outweigh).
    /// [`TiltTerms::dropped`], signed with `facing = Some(σ)` (see [`drop_tilted_facing`]):
    /// also dropped when `σ (n · N') < 0`.
    #[inline]
    fn dropped_facing(&self, g: DVec2, g2: f64, cos2: f64, facing: Option<f64>) -> bool {
        let across = self.dropped(g, g2, cos2);
        match facing {
            None => across,
            Some(sigma) => {
                let TiltTerms { ndc, nz, n2, l } = *self;
                let inf = f64::INFINITY;
                let usable = (n2 > 0.0) & (n2 < inf) & (l > 0.0) & (l < inf);
                across | (usable & (sigma * (g.x * ndc - l * g.y * nz) < 0.0))
            }
        }
    }

    #[inline]
    fn dropped(&self, g: DVec2, g2: f64, cos2: f64) -> bool {
        let TiltTerms { ndc, nz, n2, l } = *self;
        let inf = f64::INFINITY;
        let usable = (n2 > 0.0) & (n2 < inf) & (l > 0.0) & (l < inf);
        let dot = g.x * ndc - l * g.y * nz;
        usable & (dot * dot < cos2 * n2 * l * l * g2)
    }
}

/// Margin of [`TiltRange::clear`]: a run is passed only when every triangle's `cos θ` is
/// beyond the limit by this much, far more than the rounding of the test it stands for.
const RANGE_MARGIN: f64 = 1e-9;

/// Magnitudes within which [`TiltRange`] trusts a triangle's terms (their products in the
/// test can neither overflow nor underflow); a run with a usable triangle outside is never
/// passed.
const RANGE_SANE: (f64, f64) = (1e-100, 1e100);

/// The facing directions of a run of triangles, taken together so that a frustum can pass
/// the whole run at once: the bounding box of `v = (n·ĉ, n_z) / |n|` (`ĉ` the unit direction
/// of `c_xy`) over the usable triangles of the run (those `TiltTerms::dropped` tests;
/// `|v| ≤ 1`). A triangle is left out when `|ĝ_x v_x − ĝ_y v_y| < cos(max_deg)` (`ĝ = g/|g|`),
/// a linear function of `v` whose extremes over the box are at its corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TiltRange {
    lo: DVec2,
    hi: DVec2,
    /// Every usable triangle's terms are within [`RANGE_SANE`].
    sane: bool,
}

impl TiltRange {
    /// The range of the triangles `terms`.
    pub fn of(terms: &[TiltTerms]) -> TiltRange {
        let (a, b) = RANGE_SANE;
        let in_range = |x: f64| x > a && x < b;
        let mut r = TiltRange {
            lo: DVec2::INFINITY,
            hi: DVec2::NEG_INFINITY,
            sane: true,
        };
        for t in terms {
            let inf = f64::INFINITY;
            let usable = (t.n2 > 0.0) & (t.n2 < inf) & (t.l > 0.0) & (t.l < inf);
            if !usable {
                continue;
            }
            let n = t.n2.sqrt();
            let v = DVec2::new(t.ndc / (t.l * n), t.nz / n);
            r.sane &= in_range(t.n2) && in_range(t.l) && v.is_finite();
            r.lo = r.lo.min(v);
            r.hi = r.hi.max(v);
        }
        r
    }

    /// The ranges of every run of `len` (≥ 1) triangles of `terms`, in order (in parallel).
    pub fn of_runs(terms: &[TiltTerms], len: usize) -> Vec<TiltRange> {
        use rayon::prelude::*;
        terms.par_chunks(len.max(1)).map(TiltRange::of).collect()
    }

    /// [`TiltRange::clear`], signed with `facing = Some(σ)`: every triangle of the run also
    /// faces the frustum's way.
    #[inline]
    fn clear_facing(&self, g: DVec2, g2: f64, cos_max: f64, facing: Option<f64>) -> bool {
        let Some(sigma) = facing else {
            return self.clear(g, g2, cos_max);
        };
        if !self.sane {
            return false;
        }
        if !(self.lo.x <= self.hi.x && self.lo.y <= self.hi.y) {
            return true;
        }
        let u = g / g2.sqrt();
        let f = |x: f64, y: f64| sigma * (u.x * x - u.y * y);
        let min = [
            f(self.lo.x, self.lo.y),
            f(self.lo.x, self.hi.y),
            f(self.hi.x, self.lo.y),
            f(self.hi.x, self.hi.y),
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min);
        min > cos_max + RANGE_MARGIN
    }

    /// Does a frustum of generator `g` (`g2 = |g|²`, within [`RANGE_SANE`]) keep every
    /// triangle of the run at the cosine limit `cos_max` (in `0..=1`), with a margin of
    /// [`RANGE_MARGIN`]? `false` when unsure: then its triangles are tested one by one.
    #[inline]
    fn clear(&self, g: DVec2, g2: f64, cos_max: f64) -> bool {
        if !self.sane {
            return false;
        }
        if !(self.lo.x <= self.hi.x && self.lo.y <= self.hi.y) {
            // No usable triangle: none is left out.
            return true;
        }
        let u = g / g2.sqrt();
        let f = |x: f64, y: f64| u.x * x - u.y * y;
        let corners = [
            f(self.lo.x, self.lo.y),
            f(self.lo.x, self.hi.y),
            f(self.hi.x, self.lo.y),
            f(self.hi.x, self.hi.y),
        ];
        let min = corners.iter().copied().fold(f64::INFINITY, f64::min);
        let max = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let limit = cos_max + RANGE_MARGIN;
        min > limit || max < -limit
    }
}

/// Tilt terms known before the test: triangle `t` of the piece is triangle `origin[t]` of a
/// mesh whose [`TiltTerms`] are `terms` (same corners, same order; `origin[t] ≥ terms.len()`,
/// e.g. `u32::MAX`, for one it does not have). Used only when `origin` has one entry per
/// triangle of the piece.
#[derive(Clone, Copy, Debug)]
pub(crate) struct KnownTilt<'a> {
    pub origin: &'a [u32],
    pub terms: &'a [TiltTerms],
    /// The [`TiltRange`] of every run of `run` triangles of `terms` (empty: none known), so
    /// that a triangle of a run the frustum passes whole is not read.
    pub ranges: &'a [TiltRange],
    pub run: usize,
}

/// [`drop_tilted_used`], reading the tilt terms of the triangles `known` has from it instead
/// of computing them from the piece's corners (the same terms, so the same result bit for
/// bit).
pub(crate) fn drop_tilted_known(
    piece: Mesh,
    frustum: &Frustum,
    max_deg: f64,
    known: Option<KnownTilt>,
) -> (Mesh, Tilted, Option<KeptOf>) {
    drop_tilted_facing(piece, frustum, max_deg, known, None)
}

/// [`drop_tilted_known`]; with `facing = Some(σ)` (±1, the way the wall faces: its facets'
/// normals `n` have `σ (n · N) > 0` for the frustum's outward normal `N`), the angle is
/// signed: a facet facing away from the frustum (`σ (n · N) < 0`, a floor seen through a foot,
/// the underside of a rolled rim, which would fold in the development) is left out whatever
/// its angle, and so is one within `max_deg` of standing across it (`max_deg ≥ 90` still
/// keeps everything).
pub(crate) fn drop_tilted_facing(
    piece: Mesh,
    frustum: &Frustum,
    max_deg: f64,
    known: Option<KnownTilt>,
    facing: Option<f64>,
) -> (Mesh, Tilted, Option<KeptOf>) {
    if max_deg >= 90.0 || max_deg.is_nan() {
        return (piece, Tilted::default(), None);
    }
    let cos_max = if max_deg < 0.0 {
        f64::INFINITY
    } else {
        max_deg.to_radians().cos()
    };
    let known = known.filter(|k| k.origin.len() == piece.triangles.len());
    let g = frustum.top - frustum.bottom;
    let (g2, cos2) = (g.length_squared(), cos_max * cos_max);
    if !(g2 > 0.0 && g2 < f64::INFINITY) {
        // No generator to stand across.
        return (piece, Tilted::default(), None);
    }
    let computed = |t: usize| -> bool {
        let Some(tri) = piece.triangles.get(t) else {
            return false;
        };
        let [a, b, c] = tri.map(|v| piece.positions.get(v as usize).copied());
        let (Some(a), Some(b), Some(c)) = (a, b, c) else {
            return false;
        };
        TiltTerms::of(a, b, c).dropped_facing(g, g2, cos2, facing)
    };
    // Per run of the known terms, whether the frustum keeps all of it (none when unsure of
    // the generator's size or of the limit).
    let (a, b) = RANGE_SANE;
    let passed: Vec<bool> = match known {
        Some(k)
            if k.run > 0
                && k.ranges.len() == k.terms.len().div_ceil(k.run)
                && g2 > a
                && g2 < b
                && (0.0..=1.0).contains(&cos_max) =>
        {
            k.ranges
                .iter()
                .map(|r| r.clear_facing(g, g2, cos_max, facing))
                .collect()
        }
        _ => Vec::new(),
    };
    // The flags of the triangles `start..start + out.len()`, in one loop.
    let job = |start: usize, out: &mut [bool]| match known {
        Some(k) => {
            for ((i, o), &w) in out.iter_mut().enumerate().zip(&k.origin[start..]) {
                let w = w as usize;
                *o = match k.terms.get(w) {
                    Some(_) if passed.get(w / k.run.max(1)) == Some(&true) => false,
                    Some(terms) => terms.dropped_facing(g, g2, cos2, facing),
                    None => computed(start + i),
                };
            }
        }
        None => {
            for (i, o) in out.iter_mut().enumerate() {
                *o = computed(start + i);
            }
        }
    };
    let mut drop = vec![false; piece.triangles.len()];
    if drop.len() >= PAR_MIN {
        use rayon::prelude::*;
        drop.par_chunks_mut(PAR_MIN / 2)
            .enumerate()
            .for_each(|(c, out)| job(c * (PAR_MIN / 2), out));
    } else {
        job(0, &mut drop);
    }
    let mut tilted = Tilted::default();
    for (t, _) in drop.iter().enumerate().filter(|(_, d)| **d) {
        tilted.triangles += 1;
        tilted.area += piece.triangle_area(t);
    }
    if tilted.triangles == 0 {
        return (piece, tilted, None);
    }
    let (kept, used, tris) =
        crate::segment::planes::filter_triangles_par_kept(&piece, |t| !drop[t]);
    (kept, tilted, Some((used, tris)))
}

/// `cos θ` of [`tilt_deg`] (in `0..=1`), or `None` as there.
#[inline]
fn tilt_cos(piece: &Mesh, t: usize, frustum: &Frustum) -> Option<f64> {
    let [a, b, c] = piece
        .triangles
        .get(t)?
        .map(|v| piece.positions.get(v as usize).copied());
    let (a, b, c) = (a?, b?, c?);
    let n = (b - a).cross(c - a).try_normalize()?;
    let radial = ((a + b + c) / 3.0).truncate().try_normalize()?;
    let g = frustum.top - frustum.bottom;
    let normal = (DVec3::new(radial.x, radial.y, 0.0) * g.x - DVec3::Z * g.y).try_normalize()?;
    Some(n.dot(normal).abs().min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One facet at azimuth 0, radius 10: normal along `n` (unit), spanning 1 unit.
    fn facet(n: DVec3) -> Mesh {
        let n = n.normalize();
        let e1 = n.cross(DVec3::Y).try_normalize().unwrap_or(DVec3::X);
        let e2 = n.cross(e1);
        let c = DVec3::new(10.0, 0.0, 5.0);
        Mesh {
            positions: vec![
                c - e1 * 0.5 - e2 * 0.3,
                c + e1 * 0.5 - e2 * 0.3,
                c + e2 * 0.6,
            ],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        }
    }

    #[test]
    fn tilt_is_the_angle_between_normals() {
        let cylinder = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(10.0, 10.0),
        };
        // Facing out: 0°; facing up (a ledge): 90°; 30° up: 30°; facing in: 0° as well.
        let cases = [
            (DVec3::X, 0.0),
            (DVec3::Z, 90.0),
            (
                DVec3::new(30f64.to_radians().cos(), 0.0, 30f64.to_radians().sin()),
                30.0,
            ),
            (-DVec3::X, 0.0),
        ];
        for (n, want) in cases {
            let got = tilt_deg(&facet(n), 0, &cylinder).unwrap();
            assert!((got - want).abs() < 1e-9, "{n}: {got} vs {want}");
        }
        // A cone narrowing upward at 45°: its normal points out and up at 45°.
        let cone = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(5.0, 5.0),
        };
        let up45 = DVec3::new(1.0, 0.0, 1.0);
        assert!(tilt_deg(&facet(up45), 0, &cone).unwrap().abs() < 1e-9);
        assert!((tilt_deg(&facet(DVec3::X), 0, &cone).unwrap() - 45.0).abs() < 1e-9);
    }

    #[test]
    fn only_the_facets_beyond_the_limit_are_dropped() {
        let cylinder = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(10.0, 10.0),
        };
        let wall = facet(DVec3::X);
        let ledge = facet(DVec3::Z);
        let both = Mesh::join(&[&wall, &ledge]);
        let (kept, tilted) = drop_tilted(&both, &cylinder, 60.0);
        assert_eq!(kept.triangles.len(), 1);
        assert_eq!(tilted.triangles, 1);
        assert!((tilted.area - ledge.area()).abs() < 1e-12);
        assert!((kept.area() - wall.area()).abs() < 1e-12);
        let (all, none) = drop_tilted(&both, &cylinder, 90.0);
        assert_eq!((all.triangles.len(), none.triangles), (2, 0));
    }

    /// The kept triangles are reported, with the mesh `drop_tilted` keeps.
    #[test]
    fn the_kept_triangles_are_reported() {
        let cylinder = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(10.0, 10.0),
        };
        let facets: Vec<Mesh> = (0..12)
            .map(|k| {
                let a = (k as f64 * 8.0).to_radians();
                facet(DVec3::new(a.cos(), 0.0, a.sin()))
            })
            .collect();
        let piece = Mesh::join(&facets.iter().collect::<Vec<_>>());
        let n = piece.triangles.len() as u32;
        for max_deg in [30.0, 45.0, 61.0] {
            let (a, ta, ka) = drop_tilted_used(piece.clone(), &cylinder, max_deg);
            let (b, tb) = drop_tilted(&piece, &cylinder, max_deg);
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
            assert_eq!(ta, tb);
            let (verts, tris) = ka.unwrap();
            // 8° steps: the facets at 0..=max_deg are kept.
            let kept = (max_deg / 8.0) as u32 + 1;
            assert_eq!(tris, (0..kept).collect::<Vec<_>>(), "{max_deg}");
            assert_eq!(verts, (0..3 * kept).collect::<Vec<_>>(), "{max_deg}");
            assert_eq!(ta.triangles, (n - kept) as usize);
        }
    }

    /// Reading the tilt terms of a mesh the piece's triangles come from gives the result of
    /// computing them (some triangles known, some not, some known from another order).
    #[test]
    fn known_tilt_terms_drop_the_same_facets() {
        let cone = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(10.0, 7.0),
        };
        let facets: Vec<Mesh> = (0..24)
            .map(|k| {
                let a = (k as f64 * 4.0).to_radians();
                facet(DVec3::new(a.cos(), 0.3 * a.sin(), a.sin()))
            })
            .collect();
        let piece = Mesh::join(&facets.iter().collect::<Vec<_>>());
        let n = piece.triangles.len();
        // The "wall": the piece's triangles in reverse order, so origin[t] = n − 1 − t.
        let terms: Vec<TiltTerms> = TiltTerms::of_mesh(&piece).into_iter().rev().collect();
        let origin: Vec<u32> = (0..n)
            .map(|t| {
                if t % 5 == 3 {
                    u32::MAX
                } else {
                    (n - 1 - t) as u32
                }
            })
            .collect();
        let known = KnownTilt {
            origin: &origin,
            terms: &terms,
            ranges: &[],
            run: 0,
        };
        for max_deg in [-1.0, 0.0, 20.0, 41.0, 60.0, 89.0] {
            let (a, ta, ka) = drop_tilted_known(piece.clone(), &cone, max_deg, Some(known));
            let (b, tb, kb) = drop_tilted_used(piece.clone(), &cone, max_deg);
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{max_deg}");
            assert_eq!(ta, tb);
            assert_eq!(ka, kb);
        }
        let (_, some, _) = drop_tilted_known(piece.clone(), &cone, 30.0, Some(known));
        assert!(some.triangles > 0 && some.triangles < n);
    }

    /// Passing whole runs of known terms by their [`TiltRange`] drops the facets testing
    /// each one drops (runs passed and runs tested, facets dropped and kept, limits of every
    /// kind); and a run is passed only when its frustum keeps every triangle of it.
    #[test]
    fn tilt_ranges_pass_only_runs_kept_whole() {
        let cone = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(10.0, 7.0),
        };
        let mut facets: Vec<Mesh> = (0..120)
            .map(|k| {
                let a = (k as f64 * 1.5).to_radians();
                facet(DVec3::new(a.cos(), 0.2 * (0.1 * k as f64).sin(), a.sin()))
            })
            .collect();
        // A degenerate facet (no normal): never dropped.
        facets[37].positions[2] = facets[37].positions[0];
        let piece = Mesh::join(&facets.iter().collect::<Vec<_>>());
        let n = piece.triangles.len();
        let terms: Vec<TiltTerms> = TiltTerms::of_mesh(&piece).into_iter().rev().collect();
        let origin: Vec<u32> = (0..n)
            .map(|t| {
                if t % 7 == 3 {
                    u32::MAX
                } else {
                    (n - 1 - t) as u32
                }
            })
            .collect();
        let (mut passed, mut tested) = (0, 0);
        for run in [1, 4, 9] {
            let ranges = TiltRange::of_runs(&terms, run);
            let with = KnownTilt {
                origin: &origin,
                terms: &terms,
                ranges: &ranges,
                run,
            };
            for max_deg in [-1.0, 0.0, 20.0, 41.0, 60.0, 75.0, 89.0, 90.0] {
                let (a, ta, ka) = drop_tilted_known(piece.clone(), &cone, max_deg, Some(with));
                let (b, tb, kb) = drop_tilted_used(piece.clone(), &cone, max_deg);
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "{run} {max_deg}");
                assert_eq!((ta, ka), (tb, kb), "{run} {max_deg}");
                if !(0.0..90.0).contains(&max_deg) {
                    continue;
                }
                let g = cone.top - cone.bottom;
                let cos_max = max_deg.to_radians().cos();
                for (r, range) in ranges.iter().enumerate() {
                    if range.clear(g, g.length_squared(), cos_max) {
                        passed += 1;
                        for t in &terms[r * run..((r + 1) * run).min(n)] {
                            assert!(!t.dropped(g, g.length_squared(), cos_max * cos_max));
                        }
                    } else {
                        tested += 1;
                    }
                }
            }
        }
        assert!(passed > 0 && tested > 0, "{passed} passed, {tested} tested");
    }
}
