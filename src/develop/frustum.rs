//! Stage 7: fitting a conical frustum to a segment, and its exact development (Eqs. 2–5).
//!
//! Everything happens in the `(h, r)` half-plane of the local frame: `h = z` (height along the
//! axis), `r = √(x² + y²)` (distance from the axis), model units. A frustum is the surface swept
//! by its *generator*, a straight segment of that half-plane, about the axis.
//!
//! # Fitting (stage 7)
//!
//! * [`FitKind::Lsq`]: area-weighted orthogonal (total) least squares of the profile: the line
//!   through the area-weighted centroid of `(h, r)` along the principal eigenvector of the
//!   area-weighted covariance. Unlike regressing `r` on `h` it treats both coordinates alike,
//!   so near-flat rings and discs (`h` nearly constant) fit as well as walls.
//!   *Integration:* on each triangle `(h, r)` is taken linear between its corners' values, so
//!   the triangle contributes its exact first and second moments of that linear field:
//!   `∫v dA = A·c` and `∫(v − m)(v − m)ᵀ dA = A/12·(Σᵢ uᵢuᵢᵀ + (Σᵢ uᵢ)(Σᵢ uᵢ)ᵀ)`, `uᵢ = vᵢ − m`,
//!   `A` the 3D area, `c` the mean of the corners. This fits the surface *sampled at the
//!   vertices*: it is exact (to rounding) when every vertex lies on one cone, and it ignores
//!   the chord effect (a flat facet lies inside the circle through its corners; the facets'
//!   own radii are smaller by a relative `O((edge/r)²)`).
//! * [`FitKind::Ends`]: the paper's fit, radii at the two ends: the mean radius of the vertices
//!   within a thin band of `h0` and of `h1` (see [`fit_ends`]).
//! * `cylinder = true`: equal radii, the area-weighted mean radius (the Figure 10 baselines),
//!   from `h0` to `h1`.
//!
//! The generator's extent: for a steep line (within 45° of the axis) the points of the line at
//! heights `h0` and `h1`; for a flat one (within [`FLAT_DEG_LO`] of horizontal) the extent of the
//! vertices' orthogonal projections on the line; in between the two extents are blended by a
//! smoothstep of the line's angle, so the ends move continuously as the fitted line turns. The
//! extent is clamped at the apex (`r = 0`) so that `r ≥ 0` on the whole generator.
//!
//! # Development (stage 8)
//!
//! A cone with slope `s = dr/dh ≠ 0` has its apex at `(hA, 0)`, half-angle `sin α = |s|/√(1+s²)`,
//! and develops into an annular sector of angle `Θ = 2π sin α` about the plane apex
//! `(0, YA)`. A point `(φ, h, r)` is projected on the generator line (closest point), giving
//! its slant distance `ρ` from the apex; its polar angle is `ψ' = (φ − π)·sin α` from the
//! vertical, and
//!
//! ```text
//! apex above (s < 0): X = ρ sin ψ', Y = YA − ρ cos ψ',  YA = h0 + ρ_bottom
//! apex below (s > 0): X = ρ sin ψ', Y = YA + ρ cos ψ',  YA = h0 − ρ_bottom
//! ```
//!
//! so the bottom arc's midpoint (`φ = π`) lands at `(0, h0)`. `Y` is evaluated in the
//! cancellation-free form `Y = h0 ± (ρ − ρ_bottom) ∓ 2ρ sin²(ψ'/2)`, which stays accurate
//! when the apex is far away (`ρ_bottom ~ r/|s|`); as `s → 0` it converges to the cylinder map
//! `X = r̄ (φ − π)`, `Y = h` with an error `O(|s|·size)`. Only for
//! `|s| ≤` [`CYLINDER_SLOPE_TOL`] is the cylinder map used, where the two differ by
//! `~3·10⁻⁹` of the size. (The `O(s)` gap is real geometry, not rounding: the developed
//! bottom arc has a sagitta `≈ r̄·|s|·π²/2` at the seam, and the radii differ from `r̄` by
//! `|s|·Δh/2`; measured `2.9·|s|·size` on a pot of height 20 and radius 10.) A flat disc (`s = ±∞`, `sin α = 1`) needs no special case: it
//! develops into a full disc with `ρ = r`.
//!
//! Orientation: with `(u, w, a)` right-handed, increasing `φ` moves to the right as seen from
//! outside the pot, and so does increasing `X`: the development is not mirrored (a triangle
//! counter-clockwise seen from outside stays counter-clockwise in the plane).

use crate::develop::outline::Outline;
use crate::mesh::Mesh;
use crate::params::FitKind;
use glam::{DVec2, DVec3};
use serde::Serialize;
use std::f64::consts::{PI, TAU};

/// Below this `|dr/dh|` a frustum is developed as a cylinder (rectangle). At this slope the
/// cone map and the cylinder map differ by about `3·10⁻⁹` of the frustum's size.
pub const CYLINDER_SLOPE_TOL: f64 = 1e-9;

/// Default band of [`fit_ends`], relative to the segment's size `max(h1 − h0, r_max)`.
pub const ENDS_BAND_REL: f64 = 1e-3;

/// A line within this angle (degrees) of horizontal takes its extent from the vertices'
/// projections only.
pub const FLAT_DEG_LO: f64 = 15.0;

/// A line at least this steep (degrees from horizontal) takes its extent from `h0`, `h1` only.
pub const FLAT_DEG_HI: f64 = 45.0;

/// A fitted direction with `|dh|` at most this (radians from horizontal, rounding level) is
/// taken as exactly flat; its orientation then follows the surface's facing.
pub const FLAT_DIR_TOL: f64 = 1e-12;

/// A conical frustum given by its generator segment in the `(h, r)` half-plane:
/// from `bottom = (h, r)` to `top = (h, r)` with `top.x >= bottom.x`. Covers cylinders
/// (equal r), cones narrowing either way, and flat rings/discs (equal h).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Frustum {
    /// The generator's bottom end `(h, r)`, model units.
    pub bottom: DVec2,
    /// The generator's top end `(h, r)`, model units.
    pub top: DVec2,
}

/// Fits the frustum of `segment` (local coordinates) over heights `[h0, h1]`.
/// `cylinder` forces equal radii (the Figure 10 baselines). `None` when the segment has no area.
///
/// See the module docs for the fits and the generator's extent. `FitKind::Ends` uses
/// [`fit_ends`] with a band of [`ENDS_BAND_REL`] of the segment's size, and falls back to the
/// least-squares fit when `h1 − h0` is below two bands (a flat ring has no two ends in `h`).
pub fn fit(segment: &Mesh, h0: f64, h1: f64, kind: FitKind, cylinder: bool) -> Option<Frustum> {
    let terms = ProfileTerms::of(segment);
    fit_parts(std::slice::from_ref(&terms), h0, h1, kind, cylinder)
}

/// [`fit`] of the union of the meshes whose [`ProfileTerms`] are `terms` (as [`Mesh::join`]
/// would make it, bottom first) without joining them. The sums run over the parts'
/// triangles in order, so the result is bit for bit that of `fit` on the joined mesh.
pub fn fit_parts(
    terms: &[ProfileTerms],
    h0: f64,
    h1: f64,
    kind: FitKind,
    cylinder: bool,
) -> Option<Frustum> {
    let visit = |f: &mut dyn FnMut(DVec2)| for_points(terms, f);
    fit_from(Moments::of(terms)?, &visit, h0, h1, kind, cylinder)
}

/// Calls its argument on the `(h, r)` corners of a set of triangles (every corner of every
/// triangle, in any order, repeats included; non-finite ones may be passed and are skipped):
/// what the extent of a flat line and [`FitKind::Ends`] need besides the moments.
pub type PointVisitor<'a> = dyn Fn(&mut dyn FnMut(DVec2)) + Sync + 'a;

/// [`fit_parts`] from the parts' combined [`MomentSums`] and a visitor of their corners
/// (called only when the line is within [`FLAT_DEG_HI`] of horizontal or for
/// [`FitKind::Ends`]). Equals `fit` of the joined mesh to rounding: the moments are the same
/// sums in another order (see [`MomentSums::combine`]).
pub fn fit_sums(
    sums: &MomentSums,
    points: &PointVisitor,
    h0: f64,
    h1: f64,
    kind: FitKind,
    cylinder: bool,
) -> Option<Frustum> {
    fit_from(sums.moments()?, points, h0, h1, kind, cylinder)
}

/// The fits of [`fit_parts`] and [`fit_sums`] from the moments and a corner visitor.
fn fit_from(
    moments: Moments,
    points: &PointVisitor,
    h0: f64,
    h1: f64,
    kind: FitKind,
    cylinder: bool,
) -> Option<Frustum> {
    let (h0, h1) = if h0 <= h1 { (h0, h1) } else { (h1, h0) };
    if cylinder {
        let r = moments.mean.y.max(0.0);
        return Some(Frustum {
            bottom: DVec2::new(h0, r),
            top: DVec2::new(h1, r),
        });
    }
    match kind {
        FitKind::Lsq => Some(fit_lsq(points, &moments, h0, h1)),
        FitKind::Ends => {
            let mut r_max = 0.0f64;
            points(&mut |p| {
                if p.is_finite() {
                    r_max = r_max.max(p.y);
                }
            });
            let band = ENDS_BAND_REL * (h1 - h0).max(r_max);
            if h1 - h0 < 2.0 * band {
                Some(fit_lsq(points, &moments, h0, h1))
            } else {
                fit_ends_visit(points, h0, h1, band)
            }
        }
    }
}

/// Area-weighted moments of the profiles of a set of triangles (`(h, r)` linear over each,
/// see the module docs), in a form that combines exactly: total area `A`, centroid `m`,
/// centred second moment `M = ∫(v − m)(v − m)ᵀ dA` (`[hh, hr, rr]`) and the facing sum.
///
/// Each set is summed in two passes (centroid, then about it), so pots far from the origin
/// lose nothing to cancellation; two sets combine by the parallel-axis formula (Chan et al.)
/// `A = A₁ + A₂`, `m = m₁ + δ A₂/A`, `M = M₁ + M₂ + δδᵀ A₁A₂/A` with `δ = m₂ − m₁`, which is
/// exact in exact arithmetic: the moments of a union of pieces are those of the joined mesh
/// to rounding.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MomentSums {
    /// Total area of the usable triangles (squared model units).
    pub area: f64,
    /// Area-weighted centroid `(h̄, r̄)` (zero when `area` is 0).
    pub mean: DVec2,
    /// Centred second moment `[M_hh, M_hr, M_rr]` (model units⁴).
    pub m2: [f64; 3],
    /// Sum of the triangles' facing normals (see [`TriTerms`]).
    pub facing: DVec2,
}

impl MomentSums {
    /// The moments of the triangles `tris` yields (iterated twice).
    pub fn of_tris<I>(tris: I) -> MomentSums
    where
        I: Iterator<Item = TriTerms> + Clone,
    {
        let mut area = 0.0;
        let mut first = DVec2::ZERO;
        let mut facing = DVec2::ZERO;
        for t in tris.clone() {
            if t.usable {
                area += t.area;
                first += t.area * (t.hr[0] + t.hr[1] + t.hr[2]) / 3.0;
            }
            if t.facing.is_finite() {
                facing += t.facing;
            }
        }
        if !(area > 0.0 && area.is_finite()) {
            return MomentSums {
                facing,
                ..MomentSums::default()
            };
        }
        let mean = first / area;
        let mut m2 = [0.0; 3];
        for t in tris {
            if t.usable {
                accumulate_centred(&mut m2, &t, mean);
            }
        }
        MomentSums {
            area,
            mean,
            m2,
            facing,
        }
    }

    /// The moments of the triangles `terms[i]` labelled `labels[i] < n`, one set per label
    /// (`n` of them; other labels are skipped). Two passes, like [`MomentSums::of_tris`].
    pub fn of_labelled(terms: &[TriTerms], labels: &[u32], n: usize) -> Vec<MomentSums> {
        let mut labels = labels.iter();
        MomentSums::of_labelling(terms, n, |_, _| labels.next().copied().unwrap_or(u32::MAX)).0
    }

    /// [`MomentSums::of_labelled`] with the labels given by `label(i, &terms[i])` as the first
    /// pass reaches each triangle (called once per triangle, in order), returned beside the
    /// moments: one pass fewer over `terms` than labelling them first. The same sums in the
    /// same order, so the same bits.
    pub fn of_labelling(
        terms: &[TriTerms],
        n: usize,
        mut label: impl FnMut(usize, &TriTerms) -> u32,
    ) -> (Vec<MomentSums>, Vec<u32>) {
        let mut out = vec![MomentSums::default(); n];
        let mut first = vec![DVec2::ZERO; n];
        let mut labels = Vec::with_capacity(terms.len());
        for (i, t) in terms.iter().enumerate() {
            let k = label(i, t);
            labels.push(k);
            let Some(s) = out.get_mut(k as usize) else {
                continue;
            };
            if t.usable {
                s.area += t.area;
                first[k as usize] += t.area * (t.hr[0] + t.hr[1] + t.hr[2]) / 3.0;
            }
            if t.facing.is_finite() {
                s.facing += t.facing;
            }
        }
        for (s, f) in out.iter_mut().zip(&first) {
            if s.area > 0.0 && s.area.is_finite() {
                s.mean = *f / s.area;
            } else {
                s.area = 0.0;
            }
        }
        for (t, &k) in terms.iter().zip(&labels) {
            if let Some(s) = out.get_mut(k as usize)
                && t.usable
                && s.area > 0.0
            {
                accumulate_centred(&mut s.m2, t, s.mean);
            }
        }
        (out, labels)
    }

    /// The moments of the union of the two sets (see the type's docs).
    pub fn combine(&self, other: &MomentSums) -> MomentSums {
        let facing = self.facing + other.facing;
        let area = self.area + other.area;
        if other.area <= 0.0 {
            return MomentSums { facing, ..*self };
        }
        if self.area <= 0.0 {
            return MomentSums { facing, ..*other };
        }
        let d = other.mean - self.mean;
        let w = self.area * other.area / area;
        MomentSums {
            area,
            mean: self.mean + d * (other.area / area),
            m2: [
                self.m2[0] + other.m2[0] + w * d.x * d.x,
                self.m2[1] + other.m2[1] + w * d.x * d.y,
                self.m2[2] + other.m2[2] + w * d.y * d.y,
            ],
            facing,
        }
    }

    /// The fits' moments; `None` without area.
    fn moments(&self) -> Option<Moments> {
        let has_area = self.area > 0.0 && self.area.is_finite();
        has_area.then(|| Moments {
            mean: self.mean,
            cov: self.m2.map(|c| c / self.area),
            facing: self.facing,
        })
    }
}

/// Adds triangle `t`'s second moment about `mean`, `A/12·(Σᵢ uᵢuᵢᵀ + (Σᵢ uᵢ)(Σᵢ uᵢ)ᵀ)`, to `m2`.
#[inline]
fn accumulate_centred(m2: &mut [f64; 3], t: &TriTerms, mean: DVec2) {
    let u = t.hr.map(|v| v - mean);
    let sum = u[0] + u[1] + u[2];
    let w = t.area / 12.0;
    m2[0] += w * (u.iter().map(|v| v.x * v.x).sum::<f64>() + sum.x * sum.x);
    m2[1] += w * (u.iter().map(|v| v.x * v.y).sum::<f64>() + sum.x * sum.y);
    m2[2] += w * (u.iter().map(|v| v.y * v.y).sum::<f64>() + sum.y * sum.y);
}

/// What the fits need of one triangle with corners `a, b, c` (local coordinates): its
/// `(h, r)` corners, 3D area and facing normal `(n.z, n·radial)` (`n = (b − a) × (c − a)`,
/// radial = the unit xy-direction of the centroid, or 0 on the axis). Square roots and cross
/// products, computed once per triangle; the fits skip the unusable ones (see
/// [`ProfileTerms`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TriTerms {
    hr: [DVec2; 3],
    area: f64,
    facing: DVec2,
    /// Positive, finite area and finite corners (counts in the moments), decided once.
    usable: bool,
}

impl TriTerms {
    /// The terms of the triangle `a, b, c`.
    #[inline]
    pub fn of(a: DVec3, b: DVec3, c: DVec3) -> TriTerms {
        TriTerms::with_radii(a, b, c, [a, b, c].map(|p| p.truncate().length()))
    }

    /// [`TriTerms::of`] with the corners' distances from the axis given (`r[k] =
    /// |corner k|` in xy, as `of` computes them): the same terms, for a caller that works out
    /// each vertex's radius once for all the triangles sharing it.
    #[inline]
    pub fn with_radii(a: DVec3, b: DVec3, c: DVec3, r: [f64; 3]) -> TriTerms {
        let n = (b - a).cross(c - a);
        let area = 0.5 * n.length();
        let hr = [
            DVec2::new(a.z, r[0]),
            DVec2::new(b.z, r[1]),
            DVec2::new(c.z, r[2]),
        ];
        let radial = ((a + b + c) / 3.0).truncate().normalize_or_zero();
        TriTerms {
            hr,
            area,
            facing: DVec2::new(n.z, n.truncate().dot(radial)),
            usable: has_area(area, &hr),
        }
    }

    /// The triangle's `(h, r)` corners.
    #[inline]
    pub fn hr(&self) -> [DVec2; 3] {
        self.hr
    }

    /// The terms of every triangle of `mesh` whose three corner indices are valid, in order.
    pub fn of_mesh(mesh: &Mesh) -> Vec<TriTerms> {
        mesh.triangles
            .iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions.get(i as usize).copied());
                Some(TriTerms::of(a?, b?, c?))
            })
            .collect()
    }
}

/// Counts in the moments: positive, finite area and finite corners.
#[inline]
fn has_area(area: f64, hr: &[DVec2; 3]) -> bool {
    area.is_finite() && area > 0.0 && hr.iter().all(|v| v.is_finite())
}

/// The per-triangle terms of a mesh that the fits sum ([`TriTerms`] of every triangle with
/// valid corner indices, in order). Computed once per piece, they make refitting runs of
/// pieces ([`fit_parts`]) cheap; they can also be gathered from the terms of a mesh the piece
/// was cut from, for the triangles it kept unchanged.
#[derive(Clone, Debug, Default)]
pub struct ProfileTerms {
    tris: Vec<TriTerms>,
}

impl ProfileTerms {
    /// The terms of `segment`.
    pub fn of(segment: &Mesh) -> ProfileTerms {
        ProfileTerms {
            tris: TriTerms::of_mesh(segment),
        }
    }

    /// Terms from per-triangle terms, in the order of the piece's triangles.
    pub fn from_tris(tris: Vec<TriTerms>) -> ProfileTerms {
        ProfileTerms { tris }
    }
}

/// Calls `f` on the finite `(h, r)` corners of every triangle of every part, in order (with
/// repeats), with plain loops.
#[inline]
fn for_points(parts: &[ProfileTerms], f: &mut dyn FnMut(DVec2)) {
    for part in parts {
        for t in &part.tris {
            for p in t.hr {
                if p.is_finite() {
                    f(p);
                }
            }
        }
    }
}

/// The paper's fit: `r0` = mean radius of the vertices with `|h − h0| ≤ band`, `r1` likewise
/// at `h1` (model units). When no vertex lies within the band of an end, the vertices within
/// `band` of the height closest to that end are used instead. The mean is over vertices (not
/// weighted by edge length). `None` when the segment has no referenced vertex.
pub fn fit_ends(segment: &Mesh, h0: f64, h1: f64, band: f64) -> Option<Frustum> {
    fit_ends_parts(
        std::slice::from_ref(&ProfileTerms::of(segment)),
        h0,
        h1,
        band,
    )
}

/// [`fit_ends`] of the union of `parts`.
fn fit_ends_parts(parts: &[ProfileTerms], h0: f64, h1: f64, band: f64) -> Option<Frustum> {
    fit_ends_visit(
        &|f: &mut dyn FnMut(DVec2)| for_points(parts, f),
        h0,
        h1,
        band,
    )
}

/// [`fit_ends`] of the corners `points` visits.
fn fit_ends_visit(points: &PointVisitor, h0: f64, h1: f64, band: f64) -> Option<Frustum> {
    let band = band.max(0.0);
    let radius_at = |h_end: f64| -> Option<f64> {
        let mut nearest = f64::INFINITY;
        points(&mut |p| {
            if p.is_finite() {
                nearest = nearest.min((p.x - h_end).abs());
            }
        });
        if !nearest.is_finite() {
            return None;
        }
        let reach = nearest + band;
        let (mut sum, mut count) = (0.0, 0usize);
        points(&mut |p| {
            if p.is_finite() && (p.x - h_end).abs() <= reach {
                sum += p.y;
                count += 1;
            }
        });
        (count > 0).then(|| sum / count as f64)
    };
    Some(Frustum {
        bottom: DVec2::new(h0, radius_at(h0)?),
        top: DVec2::new(h1, radius_at(h1)?),
    })
}

/// Area-weighted moments of the profile, `(h, r)` linear over each triangle.
struct Moments {
    /// Area-weighted centroid `(h̄, r̄)`.
    mean: DVec2,
    /// Area-weighted covariance `[c_hh, c_hr, c_rr]`.
    cov: [f64; 3],
    /// Sum of the triangles' area-weighted normals in `(h, r)` (which way the surface faces).
    facing: DVec2,
}

impl Moments {
    /// `None` when the parts have no area.
    fn of(terms: &[ProfileTerms]) -> Option<Moments> {
        // Plain nested loops (not flattened iterators), two passes: this runs on every Eq. 6
        // refit. The facing sum has its own accumulator, in triangle order.
        let mut area = 0.0;
        let mut first = DVec2::ZERO;
        let mut facing = DVec2::ZERO;
        for part in terms {
            for t in &part.tris {
                if t.usable {
                    let (hr, a) = (&t.hr, t.area);
                    area += a;
                    first += a * (hr[0] + hr[1] + hr[2]) / 3.0;
                }
                if t.facing.is_finite() {
                    facing += t.facing;
                }
            }
        }
        let has_area = area > 0.0 && area.is_finite();
        if !has_area {
            return None;
        }
        let mean = first / area;
        // Second pass about the centroid (no cancellation for pots far from the origin).
        let mut cov = [0.0; 3];
        for part in terms {
            for t in &part.tris {
                if t.usable {
                    accumulate_centred(&mut cov, t, mean);
                }
            }
        }
        Some(Moments {
            mean,
            cov: cov.map(|c| c / area),
            facing,
        })
    }

    /// Unit principal direction `(dh, dr)` with `dh > 0`. A flat profile (`|dh| ≤`
    /// [`FLAT_DIR_TOL`]) is made exactly flat, `(0, ±1)`, oriented by the way the surface faces:
    /// the outward normal is `(−dr, dh)` for every wall (bottom → top), so a ring facing down
    /// (a foot's underside) gets `(0, 1)` (inner edge = bottom, apex below) and one facing up
    /// gets `(0, −1)` (outer edge = bottom, apex above); either way the development is not
    /// mirrored as seen from the side the ring faces. An isotropic covariance (no preferred
    /// direction) gives the axis `(1, 0)`.
    fn direction(&self) -> DVec2 {
        let [chh, chr, crr] = self.cov;
        let d = principal_axis(chh, chr, crr);
        if d.x.abs() <= FLAT_DIR_TOL {
            DVec2::new(0.0, if self.facing.x > 0.0 { -1.0 } else { 1.0 })
        } else if d.x < 0.0 {
            -d
        } else {
            d
        }
    }
}

/// The unit principal direction of the covariance `[[chh, chr], [chr, crr]]`: of its two
/// eigenvector candidates the longer (the better conditioned); `(1, 0)` when isotropic or not
/// finite. Not oriented.
pub(crate) fn principal_axis(chh: f64, chr: f64, crr: f64) -> DVec2 {
    let half = 0.5 * (chh - crr);
    let lambda = 0.5 * (chh + crr) + (half * half + chr * chr).sqrt();
    let v1 = DVec2::new(chr, lambda - chh);
    let v2 = DVec2::new(lambda - crr, chr);
    let v = if v1.length_squared() >= v2.length_squared() {
        v1
    } else {
        v2
    };
    let len = v.length();
    if len > 0.0 && len.is_finite() {
        v / len
    } else {
        DVec2::X
    }
}

/// The least-squares generator, its extent chosen as described in the module docs.
fn fit_lsq(points: &PointVisitor, moments: &Moments, h0: f64, h1: f64) -> Frustum {
    let m = moments.mean;
    let d = moments.direction();
    // Weight of the h-ends extent: 1 for steep lines, 0 for flat ones, smooth in between.
    let from_horizontal = d.x.clamp(0.0, 1.0).asin().to_degrees();
    let w = smoothstep(FLAT_DEG_LO, FLAT_DEG_HI, from_horizontal);
    let (mut t_lo, mut t_hi) = (0.0, 0.0);
    if w < 1.0 {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        points(&mut |p| {
            if p.is_finite() {
                let t = (p - m).dot(d);
                lo = lo.min(t);
                hi = hi.max(t);
            }
        });
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 0.0) };
        t_lo += (1.0 - w) * lo;
        t_hi += (1.0 - w) * hi;
    }
    if w > 0.0 {
        // w > 0 only when the line is at least FLAT_DEG_LO from horizontal, so d.x is bounded
        // away from 0.
        t_lo += w * (h0 - m.x) / d.x;
        t_hi += w * (h1 - m.x) / d.x;
    }
    // Clamp at the apex so r ≥ 0 along the generator.
    let (lo_unclamped, hi_unclamped) = (t_lo, t_hi);
    if d.y != 0.0 {
        let t_apex = -m.y / d.y;
        if d.y > 0.0 {
            t_lo = t_lo.max(t_apex);
            t_hi = t_hi.max(t_apex);
        } else {
            t_lo = t_lo.min(t_apex);
            t_hi = t_hi.min(t_apex);
        }
    }
    let point = |t: f64| {
        let p = m + d * t;
        DVec2::new(p.x, p.y.max(0.0))
    };
    let mut bottom = point(t_lo);
    let mut top = point(t_hi);
    // Exactly at the asked heights (no rounding from m + d·t) unless clamped at the apex.
    if w == 1.0 && t_lo == lo_unclamped {
        bottom.x = h0;
    }
    if w == 1.0 && t_hi == hi_unclamped {
        top.x = h1;
    }
    Frustum { bottom, top }
}

/// `0` below `lo`, `1` above `hi`, the cubic smoothstep in between.
fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The derived quantities of a non-cylindrical frustum.
#[derive(Clone, Copy, Debug)]
struct Cone {
    /// `s < 0`: narrowing upward, the band lies below the plane apex.
    apex_above: bool,
    sin_a: f64,
    /// Unit generator direction pointing away from the apex, in `(h, r)`.
    away: DVec2,
    /// Slant distance from the apex to `bottom`.
    rho_bottom: f64,
    /// Slant distance from the apex to `top`.
    rho_top: f64,
}

impl Frustum {
    /// Slope `dr/dh` of the generator (±∞ for a flat ring, NaN for a zero-length one).
    pub fn slope(&self) -> f64 {
        (self.top.y - self.bottom.y) / (self.top.x - self.bottom.x)
    }

    /// Is this frustum developed as a cylinder (`|slope| ≤ slope_tol`, or a zero-length
    /// generator)?
    pub fn is_cylinder(&self, slope_tol: f64) -> bool {
        self.cone(slope_tol).is_none()
    }

    /// The cone's parameters, `None` for a cylinder.
    fn cone(&self, slope_tol: f64) -> Option<Cone> {
        let g = self.top - self.bottom;
        let (dh, dr) = (g.x, g.y);
        let len = g.length();
        let conical = dr.abs() > slope_tol * dh.abs() && len > 0.0 && len.is_finite();
        if !conical {
            return None;
        }
        let sin_a = dr.abs() / len;
        let away = g * dr.signum() / len;
        let rho_bottom = self.bottom.y / sin_a;
        let rho_top = (rho_bottom + g.dot(away)).abs();
        Some(Cone {
            apex_above: if dh >= 0.0 { dr < 0.0 } else { dr > 0.0 },
            sin_a,
            away,
            rho_bottom,
            rho_top,
        })
    }

    /// Developed plane position (model units) of a point at azimuth `phi` (from the seam,
    /// 0..2π), height `h` and radius `r`. φ = π maps to X = 0; the midpoint of the bottom arc
    /// lands at Y = bottom.x. Not mirrored as seen from outside the pot.
    ///
    /// Uses [`CYLINDER_SLOPE_TOL`]; see [`Frustum::develop_with`].
    pub fn develop(&self, phi: f64, h: f64, r: f64) -> DVec2 {
        self.develop_with(phi, h, r, CYLINDER_SLOPE_TOL)
    }

    /// [`Frustum::develop`] with the cylinder branch taken for `|dr/dh| ≤ slope_tol`.
    /// Cylinder: `X = r̄ (φ − π)`, `Y = h` with `r̄` the mean of the two radii. Cone: see the
    /// module docs; `ρ` is the distance from the apex to the closest point of the generator
    /// line (taken as `|·|` beyond the apex).
    pub fn develop_with(&self, phi: f64, h: f64, r: f64, slope_tol: f64) -> DVec2 {
        self.development(slope_tol).develop(phi, h, r)
    }

    /// The development of [`Frustum::develop_with`] for `slope_tol`, with what does not
    /// depend on the point (the cone's angle, apex distance and generator direction: a
    /// square root and four divisions) computed once, for developing many points.
    pub fn development(&self, slope_tol: f64) -> Development {
        Development {
            bottom: self.bottom,
            r_mean: 0.5 * (self.bottom.y + self.top.y),
            cone: self.cone(slope_tol),
        }
    }
}

/// A frustum's development map made ready for many points ([`Frustum::development`]).
#[derive(Clone, Copy, Debug)]
pub struct Development {
    bottom: DVec2,
    /// The cylinder's radius (mean of the two radii), used when `cone` is `None`.
    r_mean: f64,
    cone: Option<Cone>,
}

impl Development {
    /// [`Frustum::develop_with`] of the frustum and tolerance this was made from, the same
    /// value bit for bit.
    #[inline]
    pub fn develop(&self, phi: f64, h: f64, r: f64) -> DVec2 {
        let Some(cone) = self.cone else {
            return DVec2::new(self.r_mean * (phi - PI), h);
        };
        let t = (DVec2::new(h, r) - self.bottom).dot(cone.away);
        let rho_signed = cone.rho_bottom + t;
        let rho = rho_signed.abs();
        // ρ − ρ_bottom without cancellation when ρ_bottom is huge (apex far away).
        let delta = if rho_signed >= 0.0 {
            t
        } else {
            -2.0 * cone.rho_bottom - t
        };
        let psi = (phi - PI) * cone.sin_a;
        let half = (0.5 * psi).sin();
        let sag = 2.0 * rho * half * half; // ρ (1 − cos ψ')
        let x = rho * psi.sin();
        let y = if cone.apex_above {
            self.bottom.x - delta + sag
        } else {
            self.bottom.x + delta - sag
        };
        DVec2::new(x, y)
    }

    /// Where [`Development::develop`] puts a point of height `h` and radius `r` across the
    /// band: the slant distance `ρ` of its projection from the apex (cone; `|·|` beyond the
    /// apex), or `Y = h` (cylinder). Every point of a ring `(h, r)` develops onto the arc of
    /// radius `ρ` about the plane apex (or the line `Y = h`), whatever its azimuth.
    #[inline]
    pub fn across(&self, h: f64, r: f64) -> f64 {
        match self.cone {
            None => h,
            Some(cone) => (cone.rho_bottom + (DVec2::new(h, r) - self.bottom).dot(cone.away)).abs(),
        }
    }

    /// [`Frustum::outline`] with its arcs (cone) or its bottom and top edges (cylinder) at
    /// `lo` and `hi` of [`Development::across`] instead of at the generator's ends: the
    /// outline of a surface developed onto the frustum whose points span `lo..hi` across
    /// the band, so that its extreme rings lie on the arcs. Between the arcs the surface,
    /// continuous from ring to ring over the full turn, covers the sector (to its facets'
    /// chords). For the frustum's own surface `lo..hi` are the generator's ends and this is
    /// [`Frustum::outline`]. `lo` is raised to 0 for a cone; `lo > hi` (no point) gives
    /// [`Frustum::outline`] of the generator.
    pub fn outline_across(&self, frustum: &Frustum, lo: f64, hi: f64) -> Outline {
        if lo.partial_cmp(&hi).is_none_or(|o| o.is_gt()) {
            return frustum.outline();
        }
        let Some(cone) = self.cone else {
            return Outline::Rect {
                min: DVec2::new(-PI * self.r_mean, lo),
                max: DVec2::new(PI * self.r_mean, hi),
            };
        };
        let apex_y = if cone.apex_above {
            self.bottom.x + cone.rho_bottom
        } else {
            self.bottom.x - cone.rho_bottom
        };
        Outline::Sector {
            apex: DVec2::new(0.0, apex_y),
            rho_min: lo.max(0.0),
            rho_max: hi,
            theta: TAU * cone.sin_a,
            apex_above: cone.apex_above,
        }
    }
}

impl Frustum {
    /// The developed outline of the frustum band.
    ///
    /// Cone: `Sector` about the plane apex `(0, YA)` with `rho_min..rho_max` the slant
    /// distances of the two ends and `theta` = [`Frustum::sector_angle`]. Cylinder
    /// (`|slope| ≤` [`CYLINDER_SLOPE_TOL`]): `Rect` from `(−π r̄, h0)` to `(π r̄, h1)`.
    /// The developed bottom and top circles lie exactly on its arcs / edges.
    pub fn outline(&self) -> Outline {
        let Some(cone) = self.cone(CYLINDER_SLOPE_TOL) else {
            let r_mean = 0.5 * (self.bottom.y + self.top.y);
            return Outline::Rect {
                min: DVec2::new(-PI * r_mean, self.bottom.x),
                max: DVec2::new(PI * r_mean, self.top.x),
            };
        };
        let apex_y = if cone.apex_above {
            self.bottom.x + cone.rho_bottom
        } else {
            self.bottom.x - cone.rho_bottom
        };
        Outline::Sector {
            apex: DVec2::new(0.0, apex_y),
            rho_min: cone.rho_bottom.min(cone.rho_top),
            rho_max: cone.rho_bottom.max(cone.rho_top),
            theta: TAU * cone.sin_a,
            apex_above: cone.apex_above,
        }
    }

    /// Angle of the developed sector in radians (2π·sin α; 0 for a cylinder).
    pub fn sector_angle(&self) -> f64 {
        self.cone(CYLINDER_SLOPE_TOL)
            .map_or(0.0, |cone| TAU * cone.sin_a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::distortion::distortion;
    use crate::mesh::synth::{PotSpec, revolve};

    fn assert_near(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    fn assert_near2(a: DVec2, b: DVec2, tol: f64) {
        assert!((a - b).length() <= tol, "{a} vs {b} (tol {tol})");
    }

    /// An aligned synthetic pot (no base) with `around` columns.
    fn pot(profile: &[(f64, f64)], around: usize, rings_per_span: usize) -> Mesh {
        let spec = PotSpec {
            profile: profile.iter().map(|&(h, r)| DVec2::new(h, r)).collect(),
            around,
            rings_per_span,
            base: false,
            texture_size: (2, 2),
        };
        revolve(&spec, &|_, _| [0, 0, 0])
    }

    /// Develops every vertex of a `revolve` mesh, φ = 2πj/n from its column j (no seam split).
    fn develop_mesh(mesh: &Mesh, around: usize, f: &Frustum) -> Vec<DVec2> {
        mesh.positions
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let phi = TAU * (k % (around + 1)) as f64 / around as f64;
                f.develop(phi, p.z, p.truncate().length())
            })
            .collect()
    }

    const WIDENING: [(f64, f64); 2] = [(0.0, 10.0), (20.0, 15.0)];
    const NARROWING: [(f64, f64); 2] = [(0.0, 15.0), (20.0, 10.0)];
    const CYLINDER: [(f64, f64); 2] = [(0.0, 10.0), (20.0, 10.0)];
    const ANNULUS: [(f64, f64); 2] = [(5.0, 2.0), (5.0, 10.0)];
    const DISC: [(f64, f64); 2] = [(5.0, 0.0), (5.0, 10.0)];
    const SHAPES: [[(f64, f64); 2]; 5] = [WIDENING, NARROWING, CYLINDER, ANNULUS, DISC];

    fn fit_shape(shape: [(f64, f64); 2], around: usize, kind: FitKind) -> (Mesh, Frustum) {
        let mesh = pot(&shape, around, 8);
        let f = fit(&mesh, shape[0].0, shape[1].0, kind, false).expect("has area");
        (mesh, f)
    }

    #[test]
    fn fit_recovers_exact_frustums_cylinder_and_rings() {
        for shape in SHAPES {
            for kind in [FitKind::Lsq, FitKind::Ends] {
                let (_, f) = fit_shape(shape, 96, kind);
                let (b, t) = (DVec2::from(shape[0]), DVec2::from(shape[1]));
                assert_near2(f.bottom, b, 1e-9 * 20.0);
                assert_near2(f.top, t, 1e-9 * 20.0);
                assert!(f.top.x >= f.bottom.x);
            }
        }
        let (_, f) = fit_shape(CYLINDER, 96, FitKind::Lsq);
        assert!(f.is_cylinder(CYLINDER_SLOPE_TOL));
        assert_eq!(f.sector_angle(), 0.0);
        let (_, f) = fit_shape(ANNULUS, 96, FitKind::Lsq);
        assert_eq!(f.bottom.x, f.top.x, "exactly flat");
    }

    #[test]
    fn combined_moments_fit_as_the_joined_mesh() {
        // A curved profile far from the origin (no cancellation allowed), cut into pieces
        // whose moments are combined: the same fit as the whole, to rounding, for both fits
        // and both extents (steep and flat lines).
        let shapes: [&[(f64, f64)]; 2] = [
            &[
                (1000.0, 10.0),
                (1005.0, 14.0),
                (1012.0, 11.0),
                (1020.0, 8.0),
            ],
            &[(1000.0, 2.0), (1000.5, 6.0), (1001.0, 12.0)],
        ];
        for shape in shapes {
            let mesh = pot(shape, 48, 6);
            let (h0, h1) = (shape[0].0, shape[shape.len() - 1].0);
            let mid = 0.5 * (h0 + h1);
            let pieces =
                crate::segment::planes::cut_by_planes(&mesh, &[mid - 0.1 * (h1 - h0), mid]);
            let joined = Mesh::join(&pieces.iter().collect::<Vec<_>>());
            let terms: Vec<Vec<TriTerms>> = pieces.iter().map(TriTerms::of_mesh).collect();
            let sums = terms
                .iter()
                .map(|t| MomentSums::of_tris(t.iter().copied()))
                .fold(MomentSums::default(), |a, s| a.combine(&s));
            let points = |f: &mut dyn FnMut(DVec2)| {
                terms
                    .iter()
                    .flatten()
                    .flat_map(|t| t.hr())
                    .for_each(&mut *f);
            };
            for kind in [FitKind::Lsq, FitKind::Ends] {
                for cylinder in [false, true] {
                    let want = fit(&joined, h0, h1, kind, cylinder).expect("area");
                    let got = fit_sums(&sums, &points, h0, h1, kind, cylinder).expect("area");
                    assert_near2(got.bottom, want.bottom, 1e-12 * 1000.0);
                    assert_near2(got.top, want.top, 1e-12 * 1000.0);
                }
            }
            let labels: Vec<u32> = terms
                .iter()
                .enumerate()
                .flat_map(|(k, t)| std::iter::repeat_n(k as u32, t.len()))
                .collect();
            let all: Vec<TriTerms> = terms.iter().flatten().copied().collect();
            let each = MomentSums::of_labelled(&all, &labels, terms.len());
            for (e, t) in each.iter().zip(&terms) {
                assert_eq!(*e, MomentSums::of_tris(t.iter().copied()));
            }
        }
        assert!(MomentSums::of_tris(std::iter::empty()).moments().is_none());
    }

    #[test]
    fn cylinder_baseline_is_the_area_weighted_mean_radius() {
        // r linear 10 → 15 over h, area ∝ r: r̄ = ∫r² / ∫r = (2/3)(r0² + r0r1 + r1²)/(r0 + r1).
        let mesh = pot(&WIDENING, 64, 4);
        let f = fit(&mesh, 0.0, 20.0, FitKind::Lsq, true).expect("area");
        let expected = 2.0 / 3.0 * (100.0 + 150.0 + 225.0) / 25.0;
        assert_near(f.bottom.y, expected, 1e-9 * expected);
        assert_near(f.top.y, expected, 1e-9 * expected);
        assert_eq!((f.bottom.x, f.top.x), (0.0, 20.0));
    }

    #[test]
    fn no_area_no_frustum() {
        assert_eq!(fit(&Mesh::default(), 0.0, 1.0, FitKind::Lsq, false), None);
        let mut m = pot(&CYLINDER, 8, 1);
        for t in &mut m.triangles {
            t[2] = t[1]; // every triangle collapsed
        }
        assert_eq!(fit(&m, 0.0, 20.0, FitKind::Ends, false), None);
        assert_eq!(fit(&m, 0.0, 20.0, FitKind::Lsq, true), None);
    }

    #[test]
    fn developed_vertices_are_exact_along_generators_and_arcs() {
        let n = 96;
        for shape in SHAPES {
            let (mesh, f) = fit_shape(shape, n, FitKind::Lsq);
            let plane = develop_mesh(&mesh, n, &f);
            let row = n + 1;
            let rings = mesh.positions.len() / row;
            for i in 0..rings {
                for j in 0..=n {
                    let k = i * row + j;
                    // Along the generator: plane distance = 3D distance (the ruling is straight).
                    if i + 1 < rings {
                        let d3 = (mesh.positions[k + row] - mesh.positions[k]).length();
                        let d2 = (plane[k + row] - plane[k]).length();
                        assert_near(d2, d3, 1e-12 * 20.0);
                    }
                    // Along the arc: arc length ρ·Δψ = r·Δφ.
                    let r = mesh.positions[k].truncate().length();
                    if j < n && r > 0.0 {
                        let arc = r * TAU / n as f64;
                        let got = match f.outline() {
                            Outline::Sector { apex, .. } => {
                                let (a, b) = (plane[k] - apex, plane[k + 1] - apex);
                                a.length() * a.angle_to(b).abs()
                            }
                            Outline::Rect { .. } => {
                                assert_eq!(plane[k].y, plane[k + 1].y);
                                plane[k + 1].x - plane[k].x
                            }
                        };
                        assert_near(got, arc, 1e-12 * 20.0);
                    }
                }
            }
        }
    }

    #[test]
    fn developed_fine_meshes_have_unit_stretch_and_no_flips() {
        // Facets are chords: plane chord 2ρ sin(x sin α) vs 3D chord 2r sin x (x = π/n), so the
        // stretch differs from 1 by ≈ x² cos²α / 6 (3.9e-7 at n = 2048).
        let n = 2048;
        for shape in SHAPES {
            let (mesh, f) = fit_shape(shape, n, FitKind::Lsq);
            let plane = develop_mesh(&mesh, n, &f);
            let d = distortion(&mesh.positions, &plane, &mesh.triangles);
            eprintln!("{shape:?}: {d:?}");
            assert_near(d.l2, 1.0, 1e-6);
            assert_near(d.linf, 1.0, 1e-6);
            assert!(d.area_error < 1e-6 && d.angle_error_deg < 1e-4);
            assert_eq!(d.flipped, 0);
        }
    }

    #[test]
    fn development_is_not_mirrored() {
        // revolve's triangles are counter-clockwise seen from outside; they stay so in the plane.
        let n = 64;
        let mut cases: Vec<(Mesh, Frustum)> = SHAPES
            .iter()
            .map(|&shape| fit_shape(shape, n, FitKind::Lsq))
            .collect();
        // Rings facing up (a rim's top, a floor seen from above): reversed winding.
        for shape in [ANNULUS, DISC] {
            let mut mesh = pot(&shape, n, 8);
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
            let f = fit(&mesh, 5.0, 5.0, FitKind::Lsq, false).expect("area");
            assert_near2(f.bottom, DVec2::from(shape[1]), 1e-9);
            assert_near2(f.top, DVec2::from(shape[0]), 1e-9);
            assert!(matches!(
                f.outline(),
                Outline::Sector {
                    apex_above: true,
                    ..
                }
            ));
            cases.push((mesh, f));
        }
        for (mesh, f) in cases {
            let shape = (f.bottom, f.top);
            let plane = develop_mesh(&mesh, n, &f);
            for t in &mesh.triangles {
                let [a, b, c] = t.map(|i| plane[i as usize]);
                let area = 0.5 * (b - a).perp_dot(c - a);
                let area3 = 0.5 * {
                    let [p, q, s] = t.map(|i| mesh.positions[i as usize]);
                    (q - p).cross(s - p).length()
                };
                if area3 > 1e-9 {
                    assert!(area > 0.0, "{shape:?}: triangle {t:?} area {area}");
                }
            }
            // Increasing φ → increasing X on the bottom and top circles.
            let (h, r) = (f.bottom.x, f.bottom.y.max(1.0));
            assert!(f.develop(PI + 0.1, h, r).x > f.develop(PI - 0.1, h, r).x);
            assert_near(f.develop(PI, f.top.x, f.top.y).x, 0.0, 1e-12);
        }
    }

    #[test]
    fn outline_carries_the_developed_end_circles() {
        let m = 360;
        for shape in SHAPES {
            let (_, f) = fit_shape(shape, 32, FitKind::Lsq);
            let outline = f.outline();
            // The bottom arc's midpoint lands at (0, h0).
            assert_near2(
                f.develop(PI, f.bottom.x, f.bottom.y),
                DVec2::new(0.0, f.bottom.x),
                1e-12,
            );
            for end in [f.bottom, f.top] {
                for k in 0..=m {
                    let phi = TAU * k as f64 / m as f64;
                    let p = f.develop(phi, end.x, end.y);
                    match outline {
                        Outline::Sector {
                            apex,
                            rho_min,
                            rho_max,
                            theta,
                            apex_above,
                        } => {
                            assert_near(theta, f.sector_angle(), 0.0);
                            let v = p - apex;
                            let on_arc = (v.length() - rho_min)
                                .abs()
                                .min((v.length() - rho_max).abs());
                            assert!(on_arc < 1e-12 * 20.0, "{shape:?} {p}");
                            if v.length() > 1e-9 {
                                // Polar angle from the vertical (down when apex_above).
                                let down = if apex_above { -1.0 } else { 1.0 };
                                let ang = v.x.atan2(down * v.y);
                                assert_near(ang, (phi - PI) * theta / TAU, 1e-12);
                            }
                        }
                        Outline::Rect { min, max } => {
                            assert!(p.y == min.y || p.y == max.y);
                            assert!(p.x >= min.x - 1e-12 && p.x <= max.x + 1e-12);
                            if k == 0 || k == m {
                                assert_near(p.x.abs(), max.x, 1e-12);
                            }
                        }
                    }
                }
            }
        }
        // Orientation and values of the sectors.
        let f = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(20.0, 15.0),
        };
        let Outline::Sector {
            apex,
            rho_min,
            rho_max,
            theta,
            apex_above,
        } = f.outline()
        else {
            panic!("a cone")
        };
        // s = 1/4: apex at h = −40, sin α = 1/√17, ρ = r·√17.
        let sin_a = 1.0 / 17f64.sqrt();
        assert!(!apex_above);
        assert_near(rho_min, 10.0 / sin_a, 1e-12);
        assert_near(rho_max, 15.0 / sin_a, 1e-12);
        assert_near(theta, TAU * sin_a, 1e-15);
        assert_near2(apex, DVec2::new(0.0, -10.0 / sin_a), 1e-12);
        let g = Frustum {
            bottom: f.top,
            top: DVec2::new(40.0, 10.0),
        };
        assert!(matches!(
            g.outline(),
            Outline::Sector {
                apex_above: true,
                ..
            }
        ));
    }

    #[test]
    fn flat_disc_develops_into_a_full_disc() {
        let f = Frustum {
            bottom: DVec2::new(5.0, 0.0),
            top: DVec2::new(5.0, 10.0),
        };
        assert_near(f.sector_angle(), TAU, 1e-15);
        let Outline::Sector {
            apex,
            rho_min,
            rho_max,
            theta,
            ..
        } = f.outline()
        else {
            panic!("a disc is a sector")
        };
        assert_eq!((rho_min, rho_max), (0.0, 10.0));
        assert_near(theta, TAU, 1e-15);
        for (phi, r) in [(0.3, 1.0), (2.0, 7.5), (5.9, 10.0)] {
            let p = f.develop(phi, 5.0, r);
            assert_near((p - apex).length(), r, 1e-12);
            assert_near(
                (p - apex).angle_to(f.develop(0.0, 5.0, 10.0) - apex).abs(),
                phi.min(TAU - phi),
                1e-12,
            );
        }
    }

    /// Max distance between the developments of `f` and of its cylinder, over a grid of points
    /// of the generator and slightly off it.
    fn gap_to_cylinder(f: &Frustum) -> f64 {
        let cyl = |phi: f64, h: f64| {
            let r_mean = 0.5 * (f.bottom.y + f.top.y);
            DVec2::new(r_mean * (phi - PI), h)
        };
        let mut worst: f64 = 0.0;
        for i in 0..=20 {
            for k in 0..=36 {
                let u = i as f64 / 20.0;
                let phi = TAU * k as f64 / 36.0;
                let p = f.bottom.lerp(f.top, u);
                worst = worst.max((f.develop(phi, p.x, p.y) - cyl(phi, p.x)).length());
            }
        }
        worst
    }

    /// The prepared development is `develop_with` bit for bit, on cones either way up,
    /// cylinders, flat rings, a point past the apex and tolerances that make a slight cone a
    /// cylinder.
    #[test]
    fn development_is_develop_with() {
        let mut rng = crate::mesh::synth::SplitMix(11);
        let mut frusta: Vec<Frustum> = SHAPES
            .iter()
            .map(|s| Frustum {
                bottom: DVec2::from(s[0]),
                top: DVec2::from(s[1]),
            })
            .collect();
        frusta.push(Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(20.0, 10.0 + 1e-10),
        });
        frusta.push(Frustum {
            bottom: DVec2::new(3.0, 4.0),
            top: DVec2::new(-1.0, 9.0),
        });
        let mut cones = 0;
        for f in &frusta {
            for tol in [0.0, CYLINDER_SLOPE_TOL, 1e-3] {
                let d = f.development(tol);
                cones += d.cone.is_some() as usize;
                for _ in 0..200 {
                    let phi = TAU * rng.uniform();
                    let (h, r) = (40.0 * rng.uniform() - 10.0, 30.0 * rng.uniform());
                    let (a, b) = (d.develop(phi, h, r), f.develop_with(phi, h, r, tol));
                    assert_eq!(a.x.to_bits(), b.x.to_bits());
                    assert_eq!(a.y.to_bits(), b.y.to_bits());
                }
            }
        }
        assert!(cones > 0 && cones < 3 * frusta.len());
    }

    #[test]
    fn cone_map_converges_to_the_cylinder_map() {
        // Pot 20 tall, radius 10: size 20.
        let size = 20.0;
        let cone = |s: f64| Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(20.0, 10.0 + 20.0 * s),
        };
        let g6 = gap_to_cylinder(&cone(1e-6));
        let g7 = gap_to_cylinder(&cone(1e-7));
        let g8 = gap_to_cylinder(&cone(1e-8));
        eprintln!(
            "gap/size: s=1e-6 {:.3e}, 1e-7 {:.3e}, 1e-8 {:.3e}",
            g6 / size,
            g7 / size,
            g8 / size
        );
        // The gap is O(s·size): mostly the bottom arc's sagitta r·s·π²/2 at the seam.
        assert!(g6 < 5.0 * 1e-6 * size, "gap {g6}");
        assert!(g7 < 1e-6 * size, "gap {g7}");
        // Linear in s: no cancellation blow-up as the apex recedes.
        assert_near(g6 / g8, 100.0, 1.0);
        // Across the branch switch the map does not jump.
        let above = cone(CYLINDER_SLOPE_TOL * 1.01);
        let below = cone(CYLINDER_SLOPE_TOL * 0.99);
        assert!(!above.is_cylinder(CYLINDER_SLOPE_TOL) && below.is_cylinder(CYLINDER_SLOPE_TOL));
        assert!(gap_to_cylinder(&above) < 1e-8 * size);
        // A narrowing cone converges too.
        let narrowing = Frustum {
            bottom: DVec2::new(0.0, 10.0),
            top: DVec2::new(20.0, 10.0 - 20e-6),
        };
        assert!(gap_to_cylinder(&narrowing) < 5.0 * 1e-6 * size);
    }

    #[test]
    fn lsq_beats_ends_on_a_curved_profile() {
        // r = 10 + 0.02 h², h in 0..20: not developable.
        let profile: Vec<(f64, f64)> = (0..=10)
            .map(|i| {
                let h = 2.0 * i as f64;
                (h, 10.0 + 0.02 * h * h)
            })
            .collect();
        let n = 256;
        let mesh = pot(&profile, n, 4);
        let mut l2 = Vec::new();
        for kind in [FitKind::Ends, FitKind::Lsq] {
            let f = fit(&mesh, 0.0, 20.0, kind, false).expect("area");
            let plane = develop_mesh(&mesh, n, &f);
            let d = distortion(&mesh.positions, &plane, &mesh.triangles);
            eprintln!("{kind:?}: {f:?} {d:?}");
            assert_eq!(d.flipped, 0);
            l2.push(d.l2);
        }
        assert!(l2[1] < l2[0], "lsq {} vs ends {}", l2[1], l2[0]);
    }

    #[test]
    fn extent_turns_continuously_from_steep_to_flat() {
        // Straight profiles from 5° to 89° above horizontal; the asked [h0, h1] overhangs the
        // vertices by 0.5 so the two extents (heights vs projections) differ.
        let mut prev: Option<Frustum> = None;
        let mut worst: f64 = 0.0;
        for step in 0..=336 {
            let beta = (5.0 + 0.25 * step as f64).to_radians();
            let (a, b) = ((0.0, 5.0), (10.0 * beta.sin(), 5.0 + 10.0 * beta.cos()));
            let mesh = pot(&[a, b], 24, 2);
            let (h0, h1) = (a.0 - 0.5, b.0 + 0.5);
            let f = fit(&mesh, h0, h1, FitKind::Lsq, false).expect("area");
            // The ends stay on the profile line.
            for p in [f.bottom, f.top] {
                let off = (p - DVec2::from(a)).perp_dot(DVec2::new(beta.sin(), beta.cos()));
                assert!(off.abs() < 1e-9, "{beta}: {p}");
            }
            if beta.to_degrees() >= FLAT_DEG_HI {
                assert_eq!((f.bottom.x, f.top.x), (h0, h1));
            }
            if beta.to_degrees() <= FLAT_DEG_LO {
                assert_near2(f.bottom, DVec2::from(a), 1e-9);
                assert_near2(f.top, DVec2::from(b), 1e-9);
            }
            if let Some(p) = prev {
                worst = worst
                    .max((f.bottom - p.bottom).length())
                    .max((f.top - p.top).length());
            }
            prev = Some(f);
        }
        // A 0.25° turn moves a point 10 away by 0.044; the blend adds at most a few times that.
        eprintln!("largest end step per 0.25°: {worst:.4}");
        assert!(worst < 0.15, "jump {worst}");
    }

    #[test]
    fn a_cone_closing_inside_the_range_stops_at_its_apex() {
        // r = 10 − h on 0..10, asked over 0..12: the top end is the apex (10, 0), not h = 12.
        let mesh = pot(&[(0.0, 10.0), (10.0, 0.0)], 64, 4);
        let f = fit(&mesh, 0.0, 12.0, FitKind::Lsq, false).expect("area");
        assert_near2(f.bottom, DVec2::new(0.0, 10.0), 1e-9);
        assert_near2(f.top, DVec2::new(10.0, 0.0), 1e-9);
        assert!(f.top.y >= 0.0);
    }

    #[test]
    fn generator_is_clamped_at_the_apex() {
        // A dish: the fitted line meets r = 0 inside the extent of the projections.
        let mesh = pot(&[(0.0, 0.0), (0.3, 5.0), (2.0, 10.0)], 64, 4);
        let f = fit(&mesh, 0.0, 2.0, FitKind::Lsq, false).expect("area");
        assert!(f.bottom.y >= 0.0 && f.top.y >= 0.0, "{f:?}");
        assert!(f.top.x >= f.bottom.x);
        let Outline::Sector { rho_min, .. } = f.outline() else {
            panic!("a cone")
        };
        assert!(rho_min >= 0.0);
    }
}
