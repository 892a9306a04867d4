//! The distortion of a rollout after Sander et al. 2001 (L2 and L∞ stretch), plus area and
//! angle errors.
//!
//! For a triangle with plane corners `p_i = (s_i, t_i)` and space corners `q_i`, the affine map
//! plane → 3D has Jacobian columns (Sander et al., Eq. 3)
//!
//! ```text
//! Ss = ∂q/∂s = (q0 (t1 − t2) + q1 (t2 − t0) + q2 (t0 − t1)) / 2A
//! St = ∂q/∂t = (q0 (s2 − s1) + q1 (s0 − s2) + q2 (s1 − s0)) / 2A
//! ```
//!
//! with `A` the signed plane area. From `a = Ss·Ss`, `b = Ss·St`, `c = St·St` the singular
//! values are `Γ, γ = √((a + c ± √((a − c)² + 4b²)) / 2)`, the triangle's L2 stretch is
//! `√((a + c) / 2)` and its L∞ stretch is `Γ`.
//!
//! Before measuring, the plane map is scaled uniformly so that its total (unsigned) area equals
//! the total 3D area: a plane scaled by `k` (`k² = ΣA_space / ΣA_plane`) divides the Jacobian
//! by `k`, i.e. `a, b, c` by `k²`. So a uniform scale of an isometry measures as 1.
//!
//! Degenerate triangles — a corner index out of range, a non-finite coordinate, or an area that
//! is zero to rounding (below `DEGENERATE_REL` times the squared longest edge, in 3D or in the
//! plane) — carry no meaningful Jacobian and are skipped in every figure.
//!
//! The per-triangle measurements (the costly part) run in parallel for large meshes; the
//! sums over them are sequential, so the figures do not depend on the thread count.

use glam::{DVec2, DVec3};
use rayon::prelude::*;
use serde::Serialize;

/// From this many triangles on, they are measured in parallel.
const PAR_MIN: usize = 8192;

/// A triangle whose doubled area is below this times its squared longest edge (i.e. whose
/// smallest angle is below ~1e-12 rad) counts as degenerate. Relative, so independent of units.
pub const DEGENERATE_REL: f64 = 1e-12;

/// Distortion of a piecewise-linear map from the plane to 3D.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
pub struct Distortion {
    /// Area-weighted L2 stretch (1 for an isometry), after scaling the plane to equal area.
    pub l2: f64,
    /// Maximum L∞ stretch over triangles.
    pub linf: f64,
    /// Area-weighted mean of |log(A2/A3)|.
    pub area_error: f64,
    /// Area-weighted mean corner-angle error in degrees.
    pub angle_error_deg: f64,
    /// Triangles whose orientation in the plane disagrees with the majority (folds).
    pub flipped: usize,
}

/// What [`summarize`] needs of one triangle: its 3D area and `ln(|A2| / A3)` (0 for a
/// degenerate triangle, which then weighs nothing).
#[derive(Clone, Copy, Debug, Default)]
struct AreaLog {
    area3: f64,
    log_ratio: f64,
}

/// The sums of a set of measured triangles that the figures are made of; sets combine by
/// adding (and taking the larger maximum).
#[derive(Clone, Copy, Debug, Default)]
struct Sums {
    /// Measurable triangles.
    count: usize,
    /// `Σ A3`, `Σ |A2|`, `Σ A3·sign(A2)`.
    area3: f64,
    area2: f64,
    majority: f64,
    /// `Σ A3·(a + c)/2` of the unscaled Jacobians.
    l2: f64,
    /// `max Γ²` of the unscaled Jacobians.
    big2: f64,
    /// `Σ A3·(mean corner-angle error)`.
    angle: f64,
    /// Triangles with `A2 > 0` and `A2 < 0`.
    positive: usize,
    negative: usize,
}

impl Sums {
    fn add(&mut self, o: &Sums) {
        self.count += o.count;
        self.area3 += o.area3;
        self.area2 += o.area2;
        self.majority += o.majority;
        self.l2 += o.l2;
        self.big2 = self.big2.max(o.big2);
        self.angle += o.angle;
        self.positive += o.positive;
        self.negative += o.negative;
    }
}

/// The measurements of a map's triangles (opaque: see [`measure_all`]).
#[derive(Clone, Debug, Default)]
pub struct Measured {
    /// One entry per triangle (degenerate ones with zero weight); None when the area error
    /// was not measured (see [`measure_all_with`]).
    tris: Option<Vec<AreaLog>>,
    sums: Sums,
}

impl Measured {
    /// The majority's orientation in the plane (`1.0` counter-clockwise, `-1.0` clockwise),
    /// weighted by 3D area: a triangle of the other one is `flipped`.
    pub fn orientation(&self) -> f64 {
        if self.sums.majority >= 0.0 { 1.0 } else { -1.0 }
    }
}

/// Triangles per job of the measurements: fixed, so that the sums (combined in order) do
/// not depend on the thread count.
const CHUNK: usize = 4096;

/// Distortion of the map taking `plane[i]` to `space[i]` over `triangles`.
///
/// * `l2 = √(Σ A3·L2² / Σ A3)` (3D areas `A3`), after the equal-area scaling;
/// * `linf = max Γ` over triangles, after the same scaling;
/// * `area_error` = `A3`-weighted mean of `|ln(A2'/A3)|` with `A2'` the scaled plane area;
/// * `angle_error_deg` = `A3`-weighted mean over triangles of the mean absolute difference of
///   the three corner angles (plane vs 3D), degrees;
/// * `flipped` = triangles whose plane orientation (sign of the signed area) disagrees with the
///   majority, the majority being weighted by 3D area.
///
/// Degenerate triangles are skipped (see the module docs). With no measurable triangle at all
/// every figure is 0 (`Distortion::default()`).
pub fn distortion(space: &[DVec3], plane: &[DVec2], triangles: &[[u32; 3]]) -> Distortion {
    summarize(&measure_all(space, plane, triangles))
}

/// The measurements of a map (see [`distortion`]). Several maps' measurements
/// [`summarize_parts`]-ed together give the distortion of the maps taken together, as
/// [`distortion`] on the joined arrays gives it (to rounding).
pub fn measure_all(space: &[DVec3], plane: &[DVec2], triangles: &[[u32; 3]]) -> Measured {
    measure_all_with(space, plane, triangles, true)
}

/// [`measure_all`], measuring the corner-angle error and the area error only when `angles`
/// (the one takes two `atan2` per triangle, the costliest part, the other a `ln` per triangle
/// and 16 bytes a triangle kept until the summary). Without them, `angle_error_deg` and
/// `area_error` of the [`summarize`]d figures are NaN ("not measured"); every other figure is
/// the same bit for bit.
///
/// Everything but the area error is reduced to sums here, per chunk of `CHUNK` triangles
/// (in parallel for large maps) combined in order; the area error needs the equal-area scale
/// of the whole map (or maps), so `A3` and `ln(|A2|/A3)` are kept per triangle:
/// `|ln(A2'/A3)| = |ln(|A2|/A3) − ln(ΣA2/ΣA3)|`.
pub fn measure_all_with(
    space: &[DVec3],
    plane: &[DVec2],
    triangles: &[[u32; 3]],
    angles: bool,
) -> Measured {
    measure_all_known(space, plane, triangles, angles, None)
}

/// The 3D side of `measure` for every triangle of `mesh`: its area `A3` when it is
/// measurable in 3D (corners in range and finite, `2 A3 > DEGENERATE_REL × longest²`), NaN
/// when not; computed as `measure` computes them (the same bits). In parallel for large
/// meshes.
pub fn space_areas(space: &[DVec3], triangles: &[[u32; 3]]) -> Vec<f64> {
    let one = |t: &[u32; 3]| space_area(space, t).unwrap_or(f64::NAN);
    if triangles.len() >= PAR_MIN {
        triangles.par_iter().with_min_len(CHUNK).map(one).collect()
    } else {
        triangles.iter().map(one).collect()
    }
}

/// Triangles whose 3D side is known before measuring: triangle `t` is triangle `origin[t]`
/// of a mesh whose [`space_areas`] are `area3`, with the same corners in the same order
/// (`origin[t] ≥ area3.len()`, e.g. `u32::MAX`, for one that mesh does not have); or, when
/// `through` is not empty, triangle `through[origin[t]]` of it (two maps composed, e.g. a
/// seam split's and a cut's, without a list of the composition). Used only when `origin` has
/// one entry per triangle.
#[derive(Clone, Copy, Debug)]
pub struct KnownAreas<'a> {
    /// Per triangle, the triangle of the known mesh (or of `through`) it is.
    pub origin: &'a [u32],
    /// Empty, or a second map: `through[origin[t]]` is the known mesh's triangle.
    pub through: &'a [u32],
    /// The 3D area of every triangle of the known mesh ([`space_areas`]).
    pub area3: &'a [f64],
}

impl KnownAreas<'_> {
    /// The known 3D area of triangle `t` (NaN: not measurable), if known.
    #[inline]
    fn of(&self, t: usize) -> Option<f64> {
        let mut o = *self.origin.get(t)?;
        if !self.through.is_empty() {
            o = *self.through.get(o as usize)?;
        }
        self.area3.get(o as usize).copied()
    }
}

/// [`measure_all_with`], reading the 3D area and 3D degeneracy of the triangles `known` has
/// from it instead of computing them: the same measurements bit for bit.
pub fn measure_all_known(
    space: &[DVec3],
    plane: &[DVec2],
    triangles: &[[u32; 3]],
    angles: bool,
    known: Option<KnownAreas>,
) -> Measured {
    let known = known.filter(|k| k.origin.len() == triangles.len());
    // Without the area error there is nothing to keep per triangle: the chunks write into
    // an empty slice each.
    let mut tris = vec![AreaLog::default(); if angles { triangles.len() } else { 0 }];
    let job = |(c, (out, tri)): (usize, (&mut [AreaLog], &[[u32; 3]]))| {
        let mut sums = Sums::default();
        for (i, t) in tri.iter().enumerate() {
            let area3 = known.and_then(|k| k.of(c * CHUNK + i));
            if let Some(m) = measure_known(space, plane, t, angles, area3) {
                let [a, b, c] = m.abc;
                sums.count += 1;
                sums.area3 += m.area3;
                sums.area2 += m.area2.abs();
                sums.majority += m.area3 * m.area2.signum();
                sums.l2 += m.area3 * (a + c) / 2.0;
                sums.big2 = sums
                    .big2
                    .max((a + c + ((a - c) * (a - c) + 4.0 * b * b).sqrt()) / 2.0);
                sums.angle += m.area3 * m.angle_err;
                if m.area2 > 0.0 {
                    sums.positive += 1;
                } else {
                    sums.negative += 1;
                }
                if let Some(o) = out.get_mut(i) {
                    *o = AreaLog {
                        area3: m.area3,
                        log_ratio: (m.area2.abs() / m.area3).ln(),
                    };
                }
            }
        }
        sums
    };
    let outs = |tris| chunk_outs(tris, triangles.len());
    let chunk_sums: Vec<Sums> = if triangles.len() >= PAR_MIN {
        outs(&mut tris)
            .into_par_iter()
            .zip(triangles.par_chunks(CHUNK))
            .enumerate()
            .map(job)
            .collect()
    } else {
        outs(&mut tris)
            .into_iter()
            .zip(triangles.chunks(CHUNK))
            .enumerate()
            .map(job)
            .collect()
    };
    let mut sums = Sums::default();
    for c in &chunk_sums {
        sums.add(c);
    }
    Measured {
        tris: angles.then_some(tris),
        sums,
    }
}

/// The [`CHUNK`]s of `tris` for a map of `n` triangles: one per chunk of its triangles, an
/// empty one when `tris` is empty (the area error not measured).
fn chunk_outs(tris: &mut [AreaLog], n: usize) -> Vec<&mut [AreaLog]> {
    let mut v: Vec<&mut [AreaLog]> = tris.chunks_mut(CHUNK).collect();
    v.resize_with(n.div_ceil(CHUNK), || &mut []);
    v
}

/// The distortion figures of measured triangles (see [`distortion`]).
pub fn summarize(measured: &Measured) -> Distortion {
    summarize_parts(&[measured])
}

/// [`summarize`] of several maps taken together (in order), without concatenating them.
pub fn summarize_parts(parts: &[&Measured]) -> Distortion {
    let mut sums = Sums::default();
    for p in parts {
        sums.add(&p.sums);
    }
    if sums.count == 0 || sums.area3 <= 0.0 || sums.area2 <= 0.0 {
        return Distortion::default();
    }
    // The plane scaled by k (k² = ΣA3/ΣA2) divides the Jacobian by k: a, b, c are multiplied
    // by 1/k² = `inv_k2` and the plane areas divided by it.
    let inv_k2 = sums.area2 / sums.area3;
    let log_k2 = inv_k2.ln();
    let area_job = |tris: &[AreaLog]| -> f64 {
        tris.iter()
            .map(|t| t.area3 * (t.log_ratio - log_k2).abs())
            .sum()
    };
    let mut area_acc = 0.0;
    for p in parts {
        let Some(tris) = &p.tris else {
            // Not measured in one part: not measured.
            area_acc = f64::NAN;
            continue;
        };
        let chunks: Vec<f64> = if tris.len() >= PAR_MIN {
            tris.par_chunks(CHUNK).map(area_job).collect()
        } else {
            tris.chunks(CHUNK).map(area_job).collect()
        };
        area_acc += chunks.iter().sum::<f64>();
    }
    let flipped = if sums.majority >= 0.0 {
        sums.negative
    } else {
        sums.positive
    };
    Distortion {
        l2: (inv_k2 * sums.l2 / sums.area3).sqrt(),
        linf: (inv_k2 * sums.big2).sqrt(),
        area_error: area_acc / sums.area3,
        angle_error_deg: (sums.angle / sums.area3).to_degrees(),
        flipped,
    }
}

/// The stretch of one triangle at true scale (no equal-area scaling: the drawing claims
/// 1:1, so a plane drawn too big or too small should show).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleStretch {
    /// Plane area over 3D area, `|A2| / A3` (1 = area kept, > 1 = drawn too big).
    pub area_ratio: f64,
    /// Sander's L2 stretch `√((a + c)/2)` of the plane → 3D map (1 = isometry, > 1 = the
    /// surface is longer than its drawing on average).
    pub l2: f64,
    /// Sander's L∞ stretch `Γ` (largest singular value).
    pub linf: f64,
}

/// The [`TriangleStretch`] of triangle `tri` of the map `plane[i] → space[i]`, or `None` when
/// it is degenerate (see the module docs).
pub fn triangle_stretch(
    space: &[DVec3],
    plane: &[DVec2],
    tri: &[u32; 3],
) -> Option<TriangleStretch> {
    let m = measure(space, plane, tri, false)?;
    let [a, b, c] = m.abc;
    Some(TriangleStretch {
        area_ratio: m.area2.abs() / m.area3,
        l2: ((a + c) / 2.0).sqrt(),
        linf: ((a + c + ((a - c) * (a - c) + 4.0 * b * b).sqrt()) / 2.0).sqrt(),
    })
}

/// One measurable triangle.
#[derive(Clone, Copy, Debug)]
struct Tri {
    /// 3D area.
    area3: f64,
    /// Signed plane area (positive = counter-clockwise).
    area2: f64,
    /// `a, b, c` of the unscaled plane → 3D Jacobian.
    abc: [f64; 3],
    /// Mean absolute corner-angle difference, radians (scale invariant).
    angle_err: f64,
}

/// The Jacobian and areas of one triangle, or `None` when it is degenerate.
/// The corner-angle error is NaN unless `angles`.
#[inline]
fn measure(space: &[DVec3], plane: &[DVec2], tri: &[u32; 3], angles: bool) -> Option<Tri> {
    measure_known(space, plane, tri, angles, None)
}

/// The 3D area of triangle `tri` of `space` when it is measurable in 3D (see the module
/// docs), as [`measure`] takes it.
#[inline]
fn space_area(space: &[DVec3], tri: &[u32; 3]) -> Option<f64> {
    let idx = tri.map(|i| i as usize);
    if idx.iter().any(|&i| i >= space.len()) {
        return None;
    }
    let q = idx.map(|i| space[i]);
    if !q.iter().all(|v| v.is_finite()) {
        return None;
    }
    let area3 = 0.5 * (q[1] - q[0]).cross(q[2] - q[0]).length();
    let longest3 = (0..3)
        .map(|i| (q[(i + 1) % 3] - q[i]).length_squared())
        .fold(0.0, f64::max);
    // Written so that NaN counts as degenerate.
    (2.0 * area3 > DEGENERATE_REL * longest3).then_some(area3)
}

/// [`measure`], with the triangle's [`space_area`] given (`Some(NaN)`: not measurable in
/// 3D) or computed (`None`).
#[inline]
fn measure_known(
    space: &[DVec3],
    plane: &[DVec2],
    tri: &[u32; 3],
    angles: bool,
    area3: Option<f64>,
) -> Option<Tri> {
    let idx = tri.map(|i| i as usize);
    if idx.iter().any(|&i| i >= space.len() || i >= plane.len()) {
        return None;
    }
    let p = idx.map(|i| plane[i]);
    if !p.iter().all(|v| v.is_finite()) {
        return None;
    }
    let area3 = match area3 {
        Some(a) => a,
        None => space_area(space, tri)?,
    };
    if area3.is_nan() {
        return None;
    }
    let q = idx.map(|i| space[i]);
    let area2 = 0.5 * (p[1] - p[0]).perp_dot(p[2] - p[0]);
    let longest2 = (0..3)
        .map(|i| (p[(i + 1) % 3] - p[i]).length_squared())
        .fold(0.0, f64::max);
    // Written so that NaN counts as degenerate.
    let measurable = 2.0 * area2.abs() > DEGENERATE_REL * longest2;
    if !measurable {
        return None;
    }
    let two_a = 2.0 * area2;
    let ss =
        (q[0] * (p[1].y - p[2].y) + q[1] * (p[2].y - p[0].y) + q[2] * (p[0].y - p[1].y)) / two_a;
    let st =
        (q[0] * (p[2].x - p[1].x) + q[1] * (p[0].x - p[2].x) + q[2] * (p[1].x - p[0].x)) / two_a;
    // Signed corner-angle differences (3D − plane) at corners 0 and 1, each from one atan2
    // of the rotation between the two corner directions; the three angles of a triangle sum
    // to π in both, so the difference at corner 2 is minus their sum.
    // The sines' factors are the doubled areas, the same at every corner.
    let angle_err = if angles {
        let (s3, s2) = (2.0 * area3, two_a.abs());
        let (y0, x0) = sine_cosine_terms(
            s3,
            (q[1] - q[0]).dot(q[2] - q[0]),
            s2,
            (p[1] - p[0]).dot(p[2] - p[0]),
        );
        let (y1, x1) = sine_cosine_terms(
            s3,
            (q[2] - q[1]).dot(q[0] - q[1]),
            s2,
            (p[2] - p[1]).dot(p[0] - p[1]),
        );
        let [d0, d1] = small_atan2_pair([y0, y1], [x0, x1]);
        (d0.abs() + d1.abs() + (d0 + d1).abs()) / 3.0
    } else {
        f64::NAN
    };
    Some(Tri {
        area3,
        area2,
        abc: [ss.dot(ss), ss.dot(st), st.dot(st)],
        angle_err,
    })
}

/// `θ3 − θ2` (radians, in `(−π, π]`) for the 3D angle `θ3` between `u` and `v` and the
/// unsigned plane angle `θ2` between `s` and `t`, both in `[0, π]`: with `(c, σ)` the cosine
/// and sine of each angle, `θ3 − θ2 = atan2(σ3 c2 − c3 σ2, c3 c2 + σ3 σ2)`. Only one `atan2`
/// and no `acos` (which is ill-conditioned near 0 and π). The vectors are non-zero (the
/// triangle is not degenerate).
#[cfg(test)]
fn angle_difference(u: DVec3, v: DVec3, s: DVec2, t: DVec2) -> f64 {
    let (c3, s3) = (u.dot(v), u.cross(v).length());
    let (c2, s2) = (s.dot(t), s.perp_dot(t).abs());
    sine_cosine_difference(s3, c3, s2, c2)
}

/// `θ3 − θ2` of [`angle_difference`] from each angle's sine and cosine (see
/// [`sine_cosine_terms`]).
#[cfg(test)]
fn sine_cosine_difference(s3: f64, c3: f64, s2: f64, c2: f64) -> f64 {
    let (y, x) = sine_cosine_terms(s3, c3, s2, c2);
    small_atan2(y, x)
}

/// The `(y, x)` whose `atan2` is the angle difference `θ3 − θ2 = atan2(σ3 c2 − c3 σ2,
/// c3 c2 + σ3 σ2)` from each angle's sine `σ` and cosine `c`, each pair scaled by any
/// positive factor (which `atan2` ignores): at a triangle's corner, the doubled area and the
/// dot product of its two edges.
#[inline]
fn sine_cosine_terms(s3: f64, c3: f64, s2: f64, c2: f64) -> (f64, f64) {
    (s3 * c2 - c3 * s2, c3 * c2 + s3 * s2)
}

/// `atan2(y, x)`, by its Taylor series `z − z³/3 + z⁵/5 − …` (`z = y/x`) through `z¹⁵`
/// when `x > 0` and `|z| ≤ 1/16` — a good development's angle errors, where the first
/// omitted term is below `z·2⁻⁶⁴` — and by the library's `atan2` otherwise.
#[inline]
fn small_atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 && 16.0 * y.abs() <= x {
        let z = y / x;
        let z2 = z * z;
        let mut p = -1.0 / 15.0;
        for k in [13.0, -11.0, 9.0, -7.0, 5.0, -3.0] {
            p = 1.0 / k + z2 * p;
        }
        z + z * z2 * p
    } else {
        y.atan2(x)
    }
}

/// [`small_atan2`] of two pairs (the same values, bit for bit): when both take the series,
/// in step, which the compiler can do two at a time.
#[inline]
fn small_atan2_pair(y: [f64; 2], x: [f64; 2]) -> [f64; 2] {
    let series = |i: usize| x[i] > 0.0 && 16.0 * y[i].abs() <= x[i];
    if !(series(0) && series(1)) {
        return [small_atan2(y[0], x[0]), small_atan2(y[1], x[1])];
    }
    let z = [y[0] / x[0], y[1] / x[1]];
    let z2 = [z[0] * z[0], z[1] * z[1]];
    let mut p = [-1.0 / 15.0; 2];
    for k in [13.0, -11.0, 9.0, -7.0, 5.0, -3.0] {
        p = [1.0 / k + z2[0] * p[0], 1.0 / k + z2[1] * p[1]];
    }
    [z[0] + z[0] * z2[0] * p[0], z[1] + z[1] * z2[1] * p[1]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_near(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    /// A 2D grid of `n × n` quads (two triangles each, counter-clockwise) over the unit square.
    fn grid(n: u32) -> (Vec<DVec2>, Vec<[u32; 3]>) {
        let mut pts = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                pts.push(DVec2::new(j as f64 / n as f64, i as f64 / n as f64));
            }
        }
        let row = n + 1;
        let mut tris = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let a = i * row + j;
                tris.push([a, a + 1, a + row + 1]);
                tris.push([a, a + row + 1, a + row]);
            }
        }
        (pts, tris)
    }

    /// Embeds plane points in 3D by a rotation (an isometry) so the test is not trivially planar.
    fn embed(p: &[DVec2], f: impl Fn(DVec2) -> DVec2) -> Vec<DVec3> {
        let rot = glam::DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        p.iter()
            .map(|&v| {
                let w = f(v);
                rot * DVec3::new(w.x, w.y, 0.0) + DVec3::new(5.0, -3.0, 2.0)
            })
            .collect()
    }

    #[test]
    fn isometry_measures_one() {
        let (plane, tris) = grid(6);
        let space = embed(&plane, |v| v);
        let d = distortion(&space, &plane, &tris);
        assert_near(d.l2, 1.0, 1e-12);
        assert_near(d.linf, 1.0, 1e-12);
        assert_near(d.area_error, 0.0, 1e-12);
        assert_near(d.angle_error_deg, 0.0, 1e-9);
        assert_eq!(d.flipped, 0);
    }

    #[test]
    fn uniform_scale_is_normalised_away() {
        let (plane, tris) = grid(5);
        let space = embed(&plane, |v| v);
        let doubled: Vec<DVec2> = plane.iter().map(|p| *p * 2.0).collect();
        let d = distortion(&space, &doubled, &tris);
        assert_near(d.l2, 1.0, 1e-12);
        assert_near(d.linf, 1.0, 1e-12);
        assert_near(d.area_error, 0.0, 1e-12);
        assert_near(d.angle_error_deg, 0.0, 1e-9);
    }

    #[test]
    fn shear_gives_the_analytic_stretch() {
        // 3D = (s + λt, t): Ss = (1, 0), St = (λ, 1); a = 1, b = λ, c = 1 + λ²; det 1.
        let lambda = 0.6;
        let (plane, tris) = grid(4);
        let space = embed(&plane, |v| DVec2::new(v.x + lambda * v.y, v.y));
        let d = distortion(&space, &plane, &tris);
        let (a, b, c) = (1.0, lambda, 1.0 + lambda * lambda);
        let l2 = ((a + c) / 2.0f64).sqrt();
        let linf = ((a + c + ((a - c) * (a - c) + 4.0 * b * b).sqrt()) / 2.0f64).sqrt();
        assert_near(d.l2, l2, 1e-12);
        assert_near(d.linf, linf, 1e-12);
        assert_near(d.area_error, 0.0, 1e-12);
        assert!(d.angle_error_deg > 1.0, "a shear changes angles");
        assert_eq!(d.flipped, 0);
    }

    /// Without the angles the corner-angle and area errors are NaN (also for maps summed
    /// together when one part lacks them) and every other figure is the same bit for bit.
    #[test]
    fn the_stretch_alone_is_the_full_measure_less_two_errors() {
        let (plane, tris) = grid(90);
        let space = embed(&plane, |v| DVec2::new(v.x * (1.0 + 0.3 * v.y), 0.7 * v.y));
        assert!(tris.len() >= PAR_MIN);
        let (full, stretch) = (
            measure_all_with(&space, &plane, &tris, true),
            measure_all_with(&space, &plane, &tris, false),
        );
        let (f, s) = (summarize(&full), summarize(&stretch));
        assert!(f.area_error > 1e-3 && f.angle_error_deg > 1e-3, "{f:?}");
        assert!(s.area_error.is_nan() && s.angle_error_deg.is_nan(), "{s:?}");
        let rest = |d: &Distortion| (d.l2.to_bits(), d.linf.to_bits(), d.flipped);
        assert_eq!(rest(&s), rest(&f));
        let mixed = summarize_parts(&[&full, &stretch]);
        let both = summarize_parts(&[&full, &full]);
        assert!(mixed.area_error.is_nan());
        assert_eq!(rest(&mixed), rest(&both));
        // Small maps (measured in one thread) too.
        let (few_plane, few) = grid(6);
        let few_space = embed(&few_plane, |v| {
            DVec2::new(v.x * (1.0 + 0.3 * v.y), 0.5 * v.y)
        });
        let s = summarize(&measure_all_with(&few_space, &few_plane, &few, false));
        let f = summarize(&measure_all_with(&few_space, &few_plane, &few, true));
        assert!(s.area_error.is_nan() && f.area_error > 1e-3, "{f:?}");
        assert_eq!(rest(&s), rest(&f));
    }

    /// Known 3D areas (all, some, or from a mesh in another order) give the same
    /// measurements bit for bit, degenerate and out-of-range triangles included.
    #[test]
    fn known_areas_measure_the_same_bits() {
        let (plane, mut tris) = grid(90);
        let mut space = embed(&plane, |v| DVec2::new(v.x + 0.3 * v.y * v.y, 0.7 * v.y));
        // A degenerate triangle, a non-finite corner and an index out of range.
        tris.push([0, 0, 1]);
        space[5].z = f64::NAN;
        tris.push([0, 1, space.len() as u32]);
        assert!(tris.len() >= PAR_MIN);
        let bits = |m: &Measured| format!("{:?} {:?}", summarize(m), m.sums);
        let want = bits(&measure_all_with(&space, &plane, &tris, true));
        let area3 = space_areas(&space, &tris);
        assert!(area3.iter().any(|a| a.is_nan()));
        // Every triangle known; every other one; known through a reversed list.
        let all: Vec<u32> = (0..tris.len() as u32).collect();
        let some: Vec<u32> = all
            .iter()
            .map(|&t| if t % 2 == 0 { t } else { u32::MAX })
            .collect();
        let reversed_area3: Vec<f64> = area3.iter().rev().copied().collect();
        let n = tris.len() as u32;
        let through_reversed: Vec<u32> = all.iter().map(|&t| n - 1 - t).collect();
        for (origin, area3) in [
            (&all, &area3),
            (&some, &area3),
            (&through_reversed, &reversed_area3),
        ] {
            let known = KnownAreas {
                origin,
                through: &[],
                area3,
            };
            let got = measure_all_known(&space, &plane, &tris, true, Some(known));
            assert_eq!(bits(&got), want);
        }
        // Through a second map: reversed twice.
        let known = KnownAreas {
            origin: &through_reversed,
            through: &through_reversed,
            area3: &area3,
        };
        let got = measure_all_known(&space, &plane, &tris, true, Some(known));
        assert_eq!(bits(&got), want);
    }

    #[test]
    fn anisotropic_and_uneven_maps() {
        // 3D = (2s, t/2): area preserved, singular values 2 and 1/2.
        let (plane, tris) = grid(4);
        let space = embed(&plane, |v| DVec2::new(2.0 * v.x, 0.5 * v.y));
        let d = distortion(&space, &plane, &tris);
        assert_near(d.linf, 2.0, 1e-12);
        assert_near(d.l2, ((4.0 + 0.25) / 2.0f64).sqrt(), 1e-12);
        assert_near(d.area_error, 0.0, 1e-12);
        // Left half stretched ×3 in x, right half unchanged: 3D area 2, plane area 1, so the
        // scaled plane areas are 2·A2 against A3 = 3·A2 (left) or A2 (right).
        let space = embed(&plane, |v| {
            DVec2::new(if v.x <= 0.5 { 3.0 * v.x } else { 1.0 + v.x }, v.y)
        });
        let d = distortion(&space, &plane, &tris);
        let expected = (1.5 * 1.5f64.ln() + 0.5 * 2.0f64.ln()) / 2.0;
        assert_near(d.area_error, expected, 1e-12);
        assert_eq!(d.flipped, 0);
    }

    #[test]
    fn a_flipped_triangle_is_counted_and_degenerates_skipped() {
        let (mut plane, mut tris) = grid(4);
        let space = embed(&plane, |v| v);
        let mut space2 = space.clone();
        // Replace one triangle by a mirrored copy in the plane (still an isometry, a reflection).
        let base = plane.len() as u32;
        for v in tris[5] {
            space2.push(space[v as usize]);
            let p = plane[v as usize];
            plane.push(DVec2::new(p.x, -p.y));
        }
        tris[5] = [base, base + 1, base + 2];
        // A degenerate triangle (repeated vertex) and one with an index out of range.
        tris.push([0, 0, 1]);
        tris.push([0, 1, 9999]);
        let d = distortion(&space2, &plane, &tris);
        assert_eq!(d.flipped, 1);
        assert_near(d.l2, 1.0, 1e-12);
        assert_near(d.linf, 1.0, 1e-12);
        assert_near(d.angle_error_deg, 0.0, 1e-9);
    }

    #[test]
    fn angle_difference_matches_the_corner_angles() {
        let mut rng = crate::mesh::synth::SplitMix(7);
        for _ in 0..200 {
            let mut r = || rng.uniform() * 2.0 - 1.0;
            let (u, v) = (DVec3::new(r(), r(), r()), DVec3::new(r(), r(), r()));
            let (s, t) = (DVec2::new(r(), r()), DVec2::new(r(), r()));
            let expected = u.angle_between(v) - s.angle_to(t).abs();
            assert_near(angle_difference(u, v, s, t), expected, 1e-9);
        }
    }

    #[test]
    fn small_atan2_is_atan2() {
        let mut rng = crate::mesh::synth::SplitMix(11);
        for _ in 0..2000 {
            let x = rng.uniform() * 3.0;
            let y = (rng.uniform() * 2.0 - 1.0) * x * 0.1;
            let (got, want) = (small_atan2(y, x), y.atan2(x));
            assert!(
                (got - want).abs() <= 2.0 * f64::EPSILON * want.abs(),
                "{y}/{x}"
            );
        }
        for (y, x) in [
            (1.0, -1.0),
            (-2.0, 0.0),
            (0.0, 0.0),
            (f64::NAN, 1.0),
            (1.0, 1.0),
        ] {
            let (got, want) = (small_atan2(y, x), y.atan2(x));
            assert!(got == want || (got.is_nan() && want.is_nan()), "{y}/{x}");
        }
    }

    /// The pair is each one's [`small_atan2`] bit for bit: both by the series, one, neither
    /// (signs, zeros, NaN, the series' edge `16|y| = x`).
    #[test]
    fn small_atan2_pair_is_small_atan2_of_each() {
        let mut rng = crate::mesh::synth::SplitMix(5);
        let mut cases: Vec<(f64, f64)> = (0..4000)
            .map(|_| {
                let x = rng.uniform() * 3.0 - 0.3;
                (x, (rng.uniform() * 2.0 - 1.0) * x.abs() * 0.12)
            })
            .collect();
        cases.extend([
            (1.0, 1.0 / 16.0),
            (1.0, -1.0 / 16.0),
            (0.0, 0.0),
            (1.0, f64::NAN),
        ]);
        let mut both = 0;
        for (a, b) in cases.iter().zip(cases.iter().rev()) {
            let got = small_atan2_pair([a.1, b.1], [a.0, b.0]);
            let want = [small_atan2(a.1, a.0), small_atan2(b.1, b.0)];
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{a:?} {b:?}");
            both += (16.0 * a.1.abs() <= a.0 && 16.0 * b.1.abs() <= b.0) as usize;
        }
        assert!(both > 100 && both < cases.len() - 100, "{both}");
    }

    #[test]
    fn triangle_stretch_is_at_true_scale() {
        // 3D = (1.2 s, t): area ratio 1/1.2, Γ = 1.2, L2 = √((1.44 + 1)/2).
        let plane = [DVec2::ZERO, DVec2::X, DVec2::Y];
        let space = embed(&plane, |v| DVec2::new(1.2 * v.x, v.y));
        let t = triangle_stretch(&space, &plane, &[0, 1, 2]).expect("measurable");
        assert_near(t.area_ratio, 1.0 / 1.2, 1e-12);
        assert_near(t.linf, 1.2, 1e-12);
        assert_near(t.l2, ((1.44 + 1.0) / 2.0f64).sqrt(), 1e-12);
        assert_eq!(triangle_stretch(&space, &plane, &[0, 0, 1]), None);
    }

    #[test]
    fn nothing_measurable_gives_zeros() {
        let d = distortion(&[DVec3::ZERO; 3], &[DVec2::ZERO; 3], &[[0, 1, 2]]);
        assert_eq!(d, Distortion::default());
        assert_eq!(distortion(&[], &[], &[]), Distortion::default());
    }
}
