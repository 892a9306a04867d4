//! Stage 2: the rotational symmetry axis, and the aligned frame built on it.
//!
//! [`estimate_axis`] finds the axis of a pot from its geometry alone, in four steps, all on
//! area-weighted surface samples (every triangle's centroid, or a deterministic stratified
//! subsample of at most 50 000 points on larger meshes):
//!
//! 1. **Starts.** The area-weighted covariance of the samples has eigenvalues
//!    `λ0 ≤ λ1 ≤ λ2`; for a surface of revolution the axis is the eigenvector whose
//!    eigenvalue is the distinct one (tall pots: `λ2`, wide bowls: `λ0`). Pots whose
//!    proportions make the three nearly equal are common, so all three eigenvectors (through
//!    the centroid) are tried, together with the closed-form axis of the normal lines
//!    (every normal of a surface of revolution meets its axis, a linear condition; see
//!    `normals.rs`).
//! 2. **Refinement** (`spread.rs`): direction (2 dof) and position (2 dof) minimise the
//!    robust spread of the radius within height slices, each slice fitted by a straight
//!    profile line, by Levenberg–Marquardt with Huber then Tukey reweighting, so handles and
//!    relief get no weight. Each start is refined briefly on a ≤ 4 000-point subset; the one
//!    with the smallest robust spread is refined on all samples until a step moves the
//!    direction by less than [`AxisParams::angle_tol`] radians (and the line by less than
//!    `angle_tol` × the pot's size), or for at most 60 iterations.
//! 3. **Mouth rule** (`mouth.rs`): `direction` points from the foot to the mouth. At each end
//!    (the last 10 % of the height), the area of near-horizontal facets (`|n·a| > 0.7`)
//!    within 0.8 of the end's wall radius of the axis is compared with the area of that disc.
//!    An end covered at least 50 % is *closed*: a flat base (or the inside bottom) is there.
//!    If exactly one end is closed, it is the foot. Otherwise (both open, e.g. a sherd or a
//!    scan without a base, or both closed, e.g. a lidded jar) the tie-breaker is the input's
//!    up: +Y (glTF's up) or +Z, whichever the axis is closer to. This needs no topology, so
//!    unwelded texture seams do not matter. The reason is written to `notes`.
//! 4. **Residual and origin.** `residual` is the area-weighted RMS deviation of the radius
//!    from the per-slice profile over the mean radius, with weights `area · n_r²` (`n_r` the
//!    radial part of the normal), so flat bases and rims, whose radius does not follow the
//!    height, do not count; each slice's profile is a fitted straight line rather than a
//!    constant so that a sloping wall has zero residual: it is 0 (to rounding) on an exact
//!    surface of revolution whatever the slice count. Above 5 % a warning is added to
//!    `notes`. The origin is the point of the axis at the lowest projection of the mesh on
//!    `direction`, so heights start at 0 at the foot.

use crate::mesh::Mesh;
use glam::DVec3;

/// The right-handed frame of METHOD.md: axis `a` (pointing to the mouth) through `origin`,
/// seam direction `u ⊥ a`, `w = a × u`. Local coordinates are `(x, y, z) = ((P−c)·u, (P−c)·w,
/// (P−c)·a)`: z is the height `h`, and the azimuth is `φ = atan2(y, x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// A point of the axis (the frame's origin `c`), input coordinates.
    pub origin: DVec3,
    /// The axis `a`, a unit vector pointing to the mouth.
    pub axis: DVec3,
    /// The seam direction `u`, a unit vector perpendicular to `a` (azimuth 0).
    pub u: DVec3,
    /// `w = a × u`, completing the right-handed frame (azimuth 90°).
    pub w: DVec3,
}

impl Frame {
    /// A frame on axis `(origin, axis)` whose seam direction `u` is the input's +z projected
    /// off the axis (the paper's vertical cut), or +x when the axis is along z, rotated by
    /// `seam_rad` about the axis.
    pub fn new(origin: DVec3, axis: DVec3, seam_rad: f64) -> Frame {
        let a = axis.normalize();
        let mut u0 = DVec3::Z - a * a.z;
        if u0.length() < 1e-6 {
            u0 = DVec3::X - a * a.x;
        }
        let u0 = u0.normalize();
        let w0 = a.cross(u0);
        let (s, c) = seam_rad.sin_cos();
        let u = u0 * c + w0 * s;
        Frame {
            origin,
            axis: a,
            u,
            w: a.cross(u),
        }
    }

    /// Input coordinates → local `(x, y, h)`.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(d.dot(self.u), d.dot(self.w), d.dot(self.axis))
    }

    /// Local `(x, y, h)` → input coordinates.
    pub fn to_world(&self, l: DVec3) -> DVec3 {
        self.origin + self.u * l.x + self.w * l.y + self.axis * l.z
    }
}

/// The result of axis estimation, in input coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisEstimate {
    /// A point on the axis.
    pub origin: DVec3,
    /// Unit direction, pointing from the foot to the mouth by the documented rule.
    pub direction: DVec3,
    /// Rotational-symmetry residual: RMS radial deviation from the per-height mean radius,
    /// over the mean radius (0 for an exact surface of revolution).
    pub residual: f64,
    /// Human-readable notes (which end was taken as the mouth and why, warnings).
    pub notes: Vec<String>,
}

/// Tunables of the axis estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisParams {
    /// Number of height slices used by the radius-spread objective.
    pub slices: usize,
    /// Stop refining when the direction changes by less than this (radians).
    pub angle_tol: f64,
}

impl Default for AxisParams {
    fn default() -> Self {
        AxisParams {
            slices: 64,
            angle_tol: 1e-6,
        }
    }
}

pub(crate) mod linalg;
mod mouth;
mod normals;
mod sample;
mod spread;

/// Most samples the fit uses; larger meshes are subsampled by area.
const MAX_SAMPLES: usize = 50_000;
/// Samples of the quick refinement that picks the best start.
const COARSE_SAMPLES: usize = 4_000;
/// Iterations of the quick refinement.
const COARSE_ITERS: usize = 12;
/// Iteration bound of the final refinement.
const MAX_ITERS: usize = 60;
/// Above this symmetry residual a warning is added to the notes.
const RESIDUAL_WARN: f64 = 0.05;
/// An object whose spread across its thinnest direction is under this share of the spread
/// along its widest is flat ([`estimate_axis`] keeps the axis near the thin direction).
const FLAT_THINNESS: f64 = 0.15;
/// Cosine of the widest angle (30°) between a flat object's axis and its thin direction.
const FLAT_AXIS_COS: f64 = 0.866_025_403_784_438_6;

/// A line `c + t·a` (`a` unit) in input coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Line {
    c: DVec3,
    a: DVec3,
}

impl Line {
    /// Distance from `p` to the line.
    #[cfg(test)]
    fn distance_to(&self, p: DVec3) -> f64 {
        let d = p - self.c;
        (d - self.a * d.dot(self.a)).length()
    }

    /// The same line with `c` moved to the mean `h_sum / n` of `n` heights (measured from
    /// `c`); unchanged without heights.
    fn recentred(self, h_sum: f64, n: usize) -> Line {
        if n == 0 {
            return self;
        }
        let mean = h_sum / n as f64;
        Line {
            c: self.c + self.a * mean,
            a: self.a,
        }
    }
}

/// The symmetry residual of `mesh` about the line through `origin` along the unit
/// `direction` (input coordinates of `mesh`), measured as [`estimate_axis`] measures
/// [`AxisEstimate::residual`] (same sampling, `params.slices` height slices): the residual of
/// another mesh about an axis already found, e.g. of the body left once the handles are out.
/// `None` when the mesh has no area or the direction is not finite.
pub fn residual_about(
    mesh: &Mesh,
    origin: DVec3,
    direction: DVec3,
    params: &AxisParams,
) -> Option<f64> {
    residual_by(mesh, origin, direction, params, spread::symmetry_residual)
}

/// `measure` of `mesh`'s surface samples about the line through `origin` along `direction`
/// in `params.slices` slices, when finite.
fn residual_by(
    mesh: &Mesh,
    origin: DVec3,
    direction: DVec3,
    params: &AxisParams,
    measure: fn(&[sample::Sample], &Line, usize) -> f64,
) -> Option<f64> {
    let a = direction.try_normalize()?;
    let samples = sample::sample_surface(mesh, MAX_SAMPLES);
    if samples.is_empty() || !origin.is_finite() {
        return None;
    }
    let r = measure(&samples, &Line { c: origin, a }, params.slices.max(1));
    r.is_finite().then_some(r)
}

/// A robust symmetry residual of `mesh` about the line through `origin` along `direction`
/// (sampled as [`residual_about`]): the median-based scale of the radius's deviation from
/// each height slice's profile line, over the mean radius, after one Tukey reweighting of
/// the lines; handles, spouts and relief covering less than half of each slice do not raise
/// it, a lopsided or square body does. 0 on an exact surface of revolution. `None` as for
/// [`residual_about`].
pub fn robust_residual_about(
    mesh: &Mesh,
    origin: DVec3,
    direction: DVec3,
    params: &AxisParams,
) -> Option<f64> {
    residual_by(mesh, origin, direction, params, spread::robust_residual)
}

/// Estimates the symmetry axis of `mesh` from its geometry alone (see the module doc for the
/// method and the mouth rule). `None` when the mesh has no area (no triangles, or all
/// degenerate) or the fit is degenerate.
pub fn estimate_axis(mesh: &Mesh, params: &AxisParams) -> Option<AxisEstimate> {
    use rayon::prelude::*;
    let samples = sample::sample_surface(mesh, MAX_SAMPLES);
    // The moments and the normal lines' axis are independent passes: side by side.
    let (moments, normal_line) = rayon::join(
        || sample::moments(&samples),
        || normals::axis_from_normals(&samples),
    );
    let (mean, cov) = moments?;
    let (vals, vecs) = linalg::sym_eigen3(cov);
    let size = 2.0 * (3.0 * vals[2].max(0.0)).sqrt();
    if size.is_nan() || size <= 0.0 || !size.is_finite() {
        return None;
    }
    let slices = params.slices.max(1);
    let tall = vals[2] - vals[1] >= vals[1] - vals[0];
    let mut notes = vec![format!(
        "PCA eigenvalues {:.4e}, {:.4e}, {:.4e}: the {} is the most distinct ({} pot)",
        vals[0],
        vals[1],
        vals[2],
        if tall { "largest" } else { "smallest" },
        if tall { "tall" } else { "wide" }
    )];
    let pca = |k: usize| Line {
        c: mean,
        a: vecs[k],
    };
    let mut starts = vec![
        (
            pca(if tall { 2 } else { 0 }),
            "PCA (most distinct eigenvector)",
        ),
        (pca(1), "PCA (middle eigenvector)"),
        (pca(if tall { 0 } else { 2 }), "PCA (other eigenvector)"),
    ];
    if let Some(line) = normal_line {
        starts.push((line, "normal lines"));
    }
    let stride = samples.len().div_ceil(COARSE_SAMPLES).max(1);
    let coarse: Vec<sample::Sample> = samples.iter().step_by(stride).copied().collect();
    let coarse_slices = slices.min((coarse.len() / 64).max(4));
    // The starts are refined in parallel, each start's passes in sequence (on 4,000 samples
    // a pass is two chunks: handing them to the pool cost more than it saved), then compared
    // in order (the first of equals wins; the passes give the same bits either way).
    let refined: Vec<spread::Refined> = starts
        .par_iter()
        .map(|(line, _)| {
            spread::refine(
                &coarse,
                *line,
                coarse_slices,
                spread::Stop {
                    angle_tol: 1e-4,
                    size,
                    max_iter: COARSE_ITERS,
                },
                true,
                false,
            )
        })
        .collect();
    // A flat object (a plate, a saucer) is a surface of revolution about its thin direction
    // only: about an axis in its plane a thin slab also spreads little, and a square plate's
    // best spread can lie there. Its starts that end far from the thin direction are not
    // taken when one ends near it.
    let thin = vecs[0];
    let flat = !tall && (vals[0].max(0.0) / vals[2]).sqrt() < FLAT_THINNESS;
    let near_thin = |r: &spread::Refined| r.line.a.dot(thin).abs() >= FLAT_AXIS_COS;
    let flat = flat && refined.iter().any(near_thin);
    if flat {
        notes.push(format!(
            "flat (thickness under {FLAT_THINNESS} of the width): the axis is sought near its \
             thin direction"
        ));
    }
    let mut best: Option<(spread::Refined, &str)> = None;
    for (r, (_, name)) in refined.into_iter().zip(&starts) {
        let scale = |r: &spread::Refined| r.scale.unwrap_or(f64::INFINITY);
        if flat && !near_thin(&r) {
            continue;
        }
        if best.as_ref().is_none_or(|(b, _)| scale(&r) < scale(b)) {
            best = Some((r, name));
        }
    }
    let (start, start_name) = best?;
    let fit = spread::refine(
        &samples,
        start.line,
        slices,
        spread::Stop {
            angle_tol: params.angle_tol,
            size,
            max_iter: MAX_ITERS,
        },
        false,
        true,
    );
    if !fit.line.a.is_finite() || !fit.line.c.is_finite() {
        return None;
    }
    notes.push(format!(
        "start: {start_name}; refined on {} samples of {} triangles in {} iterations ({})",
        samples.len(),
        mesh.triangles.len(),
        fit.iterations,
        if fit.converged {
            "converged".to_string()
        } else {
            format!("stopped before the {:.1e} rad tolerance", params.angle_tol)
        }
    ));
    let c = fit.line.c;
    let n_pos = mesh.positions.len();
    // The mouth rule, and beside it the mesh's extent along the fitted line: the foot is its
    // low end if the direction stays, else minus its high end (the heights along `−a` are the
    // exact negations of those along `a`).
    let ((direction, mouth_note), (low, high)) = rayon::join(
        || mouth::orient(&samples, &fit.line),
        || {
            mesh.triangles
                .par_iter()
                .flat_map_iter(|t| t.iter().copied())
                .filter(|&v| (v as usize) < n_pos)
                .map(|v| (mesh.positions[v as usize] - c).dot(fit.line.a))
                .filter(|h| h.is_finite())
                .fold(
                    || (f64::INFINITY, f64::NEG_INFINITY),
                    |(l, h), x| (l.min(x), h.max(x)),
                )
                .reduce(
                    || (f64::INFINITY, f64::NEG_INFINITY),
                    |(l0, h0), (l1, h1)| (l0.min(l1), h0.max(h1)),
                )
        },
    );
    notes.push(mouth_note);
    let foot = if direction == fit.line.a { low } else { -high };
    if !foot.is_finite() {
        return None;
    }
    let line = Line { c, a: direction };
    let residual = spread::symmetry_residual(&samples, &line, slices);
    if residual > RESIDUAL_WARN {
        notes.push(format!(
            "warning: symmetry residual {:.1}% (> {:.0}%): not a clean surface of revolution \
             (handles, relief, damage or a wrong axis)",
            100.0 * residual,
            100.0 * RESIDUAL_WARN
        ));
    }
    Some(AxisEstimate {
        origin: c + direction * foot,
        direction,
        residual,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::synth::{PotSpec, add_noise, revolve, transform};
    use glam::{DMat3, DVec2};

    fn spec(profile: &[(f64, f64)], base: bool) -> PotSpec {
        PotSpec {
            profile: profile.iter().map(|&(h, r)| DVec2::new(h, r)).collect(),
            around: 96,
            rings_per_span: 10,
            base,
            texture_size: (4, 4),
        }
    }

    const VASE: &[(f64, f64)] = &[
        (0.0, 30.0),
        (20.0, 45.0),
        (60.0, 55.0),
        (100.0, 35.0),
        (120.0, 40.0),
    ];
    const BOWL: &[(f64, f64)] = &[
        (0.0, 30.0),
        (8.0, 50.0),
        (20.0, 68.0),
        (35.0, 80.0),
        (45.0, 85.0),
    ];
    const CYLINDER: &[(f64, f64)] = &[(0.0, 40.0), (90.0, 40.0)];

    /// A named profile `(h, r)` and its height.
    type Shape = (&'static str, &'static [(f64, f64)], f64);

    fn shapes() -> [Shape; 3] {
        [
            ("vase", VASE, 120.0),
            ("bowl", BOWL, 45.0),
            ("cylinder", CYLINDER, 90.0),
        ]
    }

    /// (tilt in degrees, horizontal rotation axis)
    fn tilts() -> [(f64, DVec3); 4] {
        [
            (0.0, DVec3::X),
            (10.0, DVec3::X),
            (20.0, DVec3::new(1.0, 1.0, 0.0)),
            (30.0, DVec3::new(-0.4, 1.0, 0.0)),
        ]
    }

    const OFFSET: DVec3 = DVec3::new(37.0, -12.0, 80.0);

    /// A torus loop (a mug handle) of `24 × 12 × 2` triangles standing in the xz-plane,
    /// its centre `out` beyond the wall radius `r_wall` at height `h`.
    fn with_handle(mut m: Mesh, r_wall: f64, h: f64, big: f64, small: f64) -> Mesh {
        let centre = DVec3::new(r_wall + 0.5 * big, 0.0, h);
        let (nu, nv) = (24u32, 12u32);
        let base = m.positions.len() as u32;
        for i in 0..nu {
            let u = std::f64::consts::TAU * i as f64 / nu as f64;
            for j in 0..nv {
                let v = std::f64::consts::TAU * j as f64 / nv as f64;
                let rho = big + small * v.cos();
                m.positions
                    .push(centre + DVec3::new(rho * u.cos(), small * v.sin(), rho * u.sin()));
                m.uvs.push(DVec2::ZERO);
            }
        }
        for i in 0..nu {
            for j in 0..nv {
                let id = |a: u32, b: u32| base + (a % nu) * nv + (b % nv);
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
                m.triangles.push([a, b, d]);
                m.triangles.push([a, d, c]);
            }
        }
        m
    }

    struct Errors {
        angle_deg: f64,
        /// Largest distance of the true axis (over the height range) to the estimated line,
        /// over the height.
        line_rel: f64,
        mouth_ok: bool,
    }

    fn errors(est: &AxisEstimate, rot: DMat3, height: f64) -> Errors {
        let truth = rot * DVec3::Z;
        let line = Line {
            c: est.origin,
            a: est.direction,
        };
        let ends = [OFFSET, OFFSET + truth * height];
        Errors {
            angle_deg: est.direction.dot(truth).abs().min(1.0).acos().to_degrees(),
            line_rel: ends
                .map(|p| line.distance_to(p))
                .iter()
                .fold(0.0f64, |a, &b| a.max(b))
                / height,
            mouth_ok: est.direction.dot(truth) > 0.0,
        }
    }

    /// Runs every shape × tilt through `make` (local mesh → input mesh) and checks the limits.
    fn sweep(label: &str, make: &dyn Fn(Mesh, f64, f64) -> Mesh, max_deg: f64, max_rel: f64) {
        let mut worst = (0.0f64, 0.0f64);
        for (name, profile, height) in shapes() {
            let local = revolve(&spec(profile, true), &|_, _| [0, 0, 0]);
            let r_mid = profile.iter().map(|p| p.1).fold(0.0, f64::max);
            let local = make(local, height, r_mid);
            for (deg, axis) in tilts() {
                let angle = deg.to_radians();
                let m = transform(&local, axis, angle, OFFSET);
                let rot = DMat3::from_axis_angle(axis.normalize(), angle);
                let Some(est) = estimate_axis(&m, &AxisParams::default()) else {
                    panic!("{label} {name} {deg}°: no estimate");
                };
                let e = errors(&est, rot, height);
                eprintln!(
                    "{label:>8} {name:>8} tilt {deg:>4.0}°: direction {:.2e}°, line {:.2e} of \
                     height, residual {:.2e}, mouth {}",
                    e.angle_deg,
                    e.line_rel,
                    est.residual,
                    if e.mouth_ok { "ok" } else { "WRONG" }
                );
                assert!(e.mouth_ok, "{label} {name} {deg}°: {:?}", est.notes);
                assert!(
                    est.notes.iter().any(|n| n.contains("closed by a base")),
                    "{label} {name} {deg}°: {:?}",
                    est.notes
                );
                assert!(
                    e.angle_deg < max_deg,
                    "{label} {name} {deg}°: {:?}",
                    est.notes
                );
                assert!(
                    e.line_rel < max_rel,
                    "{label} {name} {deg}°: {:?}",
                    est.notes
                );
                worst = (worst.0.max(e.angle_deg), worst.1.max(e.line_rel));
            }
        }
        eprintln!(
            "{label}: worst direction {:.2e}°, worst line {:.2e}",
            worst.0, worst.1
        );
    }

    #[test]
    fn exact_pots_give_the_exact_axis_and_zero_residual() {
        sweep("exact", &|m, _, _| m, 1e-4, 1e-6);
        for (name, profile, _) in shapes() {
            let m = transform(
                &revolve(&spec(profile, true), &|_, _| [0, 0, 0]),
                DVec3::X,
                0.3,
                OFFSET,
            );
            let est = estimate_axis(&m, &AxisParams::default());
            let res = est.map_or(f64::INFINITY, |e| e.residual);
            assert!(res < 1e-3, "{name}: residual {res}");
        }
    }

    #[test]
    fn noisy_scans_stay_within_a_fraction_of_a_degree() {
        sweep(
            "noisy",
            &|m, height, _| add_noise(&m, 0.002 * height, 11),
            0.3,
            0.003,
        );
    }

    #[test]
    fn a_handle_does_not_throw_the_axis_off() {
        sweep(
            "handle",
            &|m, height, r_max| {
                let m = with_handle(m, r_max, 0.55 * height, 0.15 * height, 0.03 * height);
                add_noise(&m, 0.002 * height, 5)
            },
            0.3,
            0.003,
        );
    }

    #[test]
    fn residual_grows_with_a_handle_and_warns_on_a_bad_pot() {
        let local = revolve(&spec(VASE, true), &|_, _| [0, 0, 0]);
        let exact = estimate_axis(&local, &AxisParams::default());
        let handled = estimate_axis(
            &with_handle(local.clone(), 55.0, 66.0, 18.0, 4.0),
            &AxisParams::default(),
        );
        let (Some(exact), Some(handled)) = (exact, handled) else {
            panic!("no estimate");
        };
        eprintln!(
            "residual exact {:.2e}, with handle {:.2e}",
            exact.residual, handled.residual
        );
        assert!(exact.residual < 1e-3);
        assert!(handled.residual > 10.0 * exact.residual && handled.residual > 1e-3);
        // A lumpy pot (radius modulated by 20 % around) must be flagged.
        let lumpy = local.map_positions(|p| {
            let phi = p.y.atan2(p.x);
            DVec3::new(p.x, p.y, 0.0) * (1.0 + 0.2 * (3.0 * phi).cos()) + DVec3::Z * p.z
        });
        let lumpy = estimate_axis(&lumpy, &AxisParams::default());
        let Some(lumpy) = lumpy else {
            panic!("no estimate");
        };
        eprintln!("residual lumpy {:.2e}", lumpy.residual);
        assert!(lumpy.residual > RESIDUAL_WARN);
        assert!(lumpy.notes.iter().any(|n| n.starts_with("warning")));
    }

    #[test]
    fn the_robust_residual_ignores_a_handle_but_not_a_lumpy_body() {
        let local = revolve(&spec(VASE, true), &|_, _| [0, 0, 0]);
        let handled = with_handle(local.clone(), 55.0, 66.0, 18.0, 4.0);
        let lumpy = local.map_positions(|p| {
            let phi = p.y.atan2(p.x);
            DVec3::new(p.x, p.y, 0.0) * (1.0 + 0.1 * (3.0 * phi).cos()) + DVec3::Z * p.z
        });
        let about = |m: &Mesh| {
            let e = estimate_axis(m, &AxisParams::default()).expect("an axis");
            let robust = robust_residual_about(m, e.origin, e.direction, &AxisParams::default());
            (e.residual, robust.expect("a residual"))
        };
        let (exact, exact_robust) = about(&local);
        let (handle, handle_robust) = about(&handled);
        let (lump, lump_robust) = about(&lumpy);
        eprintln!(
            "residual / robust: exact {exact:.2e} / {exact_robust:.2e}, handle {handle:.2e} / \
             {handle_robust:.2e}, lumpy {lump:.2e} / {lump_robust:.2e}"
        );
        assert!(exact_robust < 1e-3);
        // The handle raises the plain residual tenfold, the robust one stays near the exact.
        assert!(handle > 1e-3 && handle_robust < 1e-3 && handle_robust < 0.2 * handle);
        // Lopsided all round: both see it.
        assert!(lump_robust > 0.03 && lump > 0.03);
    }

    #[test]
    fn an_upside_down_pot_is_turned_by_its_base() {
        for (name, profile, height) in shapes() {
            let local = revolve(&spec(profile, true), &|_, _| [0, 0, 0]);
            let axis = DVec3::new(1.0, 0.3, 0.0);
            let angle = 160f64.to_radians();
            let m = transform(&local, axis, angle, OFFSET);
            let rot = DMat3::from_axis_angle(axis.normalize(), angle);
            let Some(est) = estimate_axis(&m, &AxisParams::default()) else {
                panic!("no estimate");
            };
            let e = errors(&est, rot, height);
            assert!(e.mouth_ok, "{name}: {:?}", est.notes);
            assert!(est.notes.iter().any(|n| n.contains("closed by a base")));
            // The origin is the centre of the base, heights start there.
            assert!((est.origin - OFFSET).length() < 1e-6 * height, "{name}");
        }
    }

    #[test]
    fn open_pots_use_the_input_up_as_tie_breaker() {
        let local = revolve(&spec(VASE, false), &|_, _| [0, 0, 0]);
        // Z-up input tilted 20°, and a Y-up (glTF) input tilted 15°.
        for (axis, angle, up) in [
            (DVec3::new(1.0, 1.0, 0.0), 20f64.to_radians(), DVec3::Z),
            (DVec3::X, -75f64.to_radians(), DVec3::Y),
        ] {
            let m = transform(&local, axis, angle, OFFSET);
            let Some(est) = estimate_axis(&m, &AxisParams::default()) else {
                panic!("no estimate");
            };
            let truth = DMat3::from_axis_angle(axis.normalize(), angle) * DVec3::Z;
            assert!(truth.dot(up) > 0.5);
            assert!(est.direction.dot(truth) > 0.999_999, "{:?}", est.notes);
            assert!(
                est.notes.iter().any(|n| n.contains("tie-break")),
                "{:?}",
                est.notes
            );
        }
    }

    #[test]
    fn large_meshes_are_subsampled_and_stay_exact() {
        let mut s = spec(VASE, true);
        s.around = 360;
        s.rings_per_span = 40; // 115 200 side triangles
        let m = transform(&revolve(&s, &|_, _| [0, 0, 0]), DVec3::Y, 0.2, OFFSET);
        let Some(est) = estimate_axis(&m, &AxisParams::default()) else {
            panic!("no estimate");
        };
        let e = errors(&est, DMat3::from_axis_angle(DVec3::Y, 0.2), 120.0);
        eprintln!(
            "subsampled: direction {:.2e}°, line {:.2e}, residual {:.2e}",
            e.angle_deg, e.line_rel, est.residual
        );
        assert!(est.notes.iter().any(|n| n.contains("50000 samples")));
        assert!(e.mouth_ok && e.angle_deg < 1e-3 && e.line_rel < 1e-5);
        assert!(est.residual < 1e-3);
    }

    #[test]
    fn no_area_gives_none() {
        assert!(estimate_axis(&Mesh::default(), &AxisParams::default()).is_none());
        let flat = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0],
            triangles: vec![[0, 1, 2], [0, 0, 1]],
            ..Mesh::default()
        };
        assert!(estimate_axis(&flat, &AxisParams::default()).is_none());
    }
}

/// Checks on the real models in `../shared/data` (skipped when absent).
#[cfg(test)]
mod real_tests {
    use super::*;
    use std::path::Path;

    fn data(rel: &str) -> Option<std::path::PathBuf> {
        let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data")).join(rel);
        if p.exists() {
            Some(p)
        } else {
            crate::util::test_support::skip(&format!("{} is absent", p.display()));
            None
        }
    }

    /// The model as potroll's own loaders read it.
    fn load(path: &Path) -> Option<Mesh> {
        crate::io::load_model(path).ok().map(|l| l.mesh)
    }

    fn report(name: &str, est: &AxisEstimate) {
        eprintln!(
            "{name}: direction {:.5?}, origin {:.4?}, residual {:.2e}",
            est.direction, est.origin, est.residual
        );
        for n in &est.notes {
            eprintln!("  {n}");
        }
    }

    #[test]
    fn real_bowl_obj() {
        let Some(p) = data("rl-evo-bowl/evo_bowl_col.obj") else {
            return;
        };
        let Some(m) = load(&p) else {
            panic!("cannot read {}", p.display());
        };
        let Some(est) = estimate_axis(&m, &AxisParams::default()) else {
            panic!("no estimate");
        };
        report("evo bowl", &est);
        // A Z-up product model standing on its foot, modelled as a surface of revolution.
        assert!(est.direction.dot(DVec3::Z) > 0.5f64.to_radians().cos());
        assert!(est.residual < RESIDUAL_WARN);
    }

    #[test]
    fn real_glb_models() {
        for rel in [
            "cma-jar-dragon-1986-85/dragon.glb",
            "malopolska-vessel-potpourri/vessel_for_potpourri.glb",
        ] {
            let Some(p) = data(rel) else {
                continue;
            };
            let Some(m) = load(&p) else {
                panic!("cannot read {}", p.display());
            };
            let Some(est) = estimate_axis(&m, &AxisParams::default()) else {
                panic!("no estimate");
            };
            report(rel, &est);
            // Both museum scans stand upright in their scene (glTF's +Y up).
            assert!(
                est.direction.dot(DVec3::Y) > 2f64.to_radians().cos(),
                "{rel}"
            );
            if rel.starts_with("cma") {
                // A plain jar: the base decides, and it is nearly rotational.
                assert!(est.notes.iter().any(|n| n.contains("closed by a base")));
                assert!(est.residual < RESIDUAL_WARN);
            } else {
                // Handles, relief and a lid: flagged.
                assert!(est.notes.iter().any(|n| n.starts_with("warning")));
            }
        }
    }
}
