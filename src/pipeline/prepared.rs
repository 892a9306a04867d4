//! The expensive stages, once per model: the axis, the walls, the side views and the gradient
//! curve ([`prepare`]).

use super::{
    CAP_ANGLE_DEG, FLAT_REL, ISOTROPIC_REL, RESIDUAL_WARNING, TILT_RUN, Timings, ms_since, timed,
};
use crate::analysis::axis::{AxisEstimate, AxisParams, Frame, estimate_axis};
use crate::analysis::curve::{GradientCurve, gradient_curve_of_rows};
use crate::analysis::handles::{HandleParams, Handles, detect_handles_welded};
use crate::analysis::views::render_side_gradients;
use crate::develop::frustum::TriTerms;
use crate::io::Loaded;
use crate::mesh::Mesh;
use crate::params::{Params, Side, Units, UnitsSource, resolve_units};
use crate::segment::planes::{default_tolerance, select_side};
use crate::segment::recut::{ChunkTerms, chunk_terms, wall_tri_terms};
use crate::segment::threshold::smooth_curve;
use crate::{Error, Result, Warning};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// A model made ready for segmentation: aligned on its axis, with its gradient curve.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Where the model came from (for messages).
    pub path: PathBuf,
    /// Every file the model was read from ([`Loaded::sources`]): no output may replace one.
    pub sources: Vec<PathBuf>,
    /// Which objects of the file were used and which left out ([`Loaded::objects`]).
    pub objects: crate::io::ObjectsUsed,
    /// The mesh in input coordinates.
    pub mesh: Mesh,
    /// The axis, pointing to the mouth (turned by `params.flip`), origin at the foot. Its
    /// `residual` is the body's (see [`Prepared::body`]): handles left out do not count.
    pub axis: AxisEstimate,
    /// The frame of the axis with the seam at the input's +z (the paper's vertical cut).
    pub frame: Frame,
    /// The mesh in local coordinates of `frame` (z = height from the foot).
    pub aligned: Mesh,
    /// The symmetry residual of the whole model, handles included, when handles were left
    /// out (then `axis.residual` is the body's, measured without them); `None` otherwise.
    pub residual_with_handles: Option<f64>,
    /// The handles found on `aligned` (none with `params.keep_handles`).
    pub handles: Handles,
    /// `aligned` without the handles, `None` when there are none (then the body is
    /// `aligned` itself, not a copy): see [`Prepared::body`].
    pub without_handles: Option<Mesh>,
    /// The pot's height in model units.
    pub height: f64,
    /// The model's length unit (asked for, the format's, or guessed: see [`resolve_units`]).
    pub units: Units,
    /// Where `units` came from.
    pub units_source: UnitsSource,
    /// When `units` was guessed, the line that says so (printed on stderr, not a warning).
    pub units_guess: Option<crate::params::UnitsGuess>,
    /// The side whose wall is `wall` (`params.side` when prepared).
    pub side: Side,
    /// The wall selected for `side` (local coordinates, caps left out).
    pub wall: Mesh,
    /// [`default_tolerance`] of `wall`, computed once.
    pub wall_tolerance: f64,
    /// The fit terms of every triangle of `wall`, computed once: a re-cut sums them for the
    /// triangles no plane crosses.
    pub wall_terms: Vec<TriTerms>,
    /// Per chunk of `SUM_CHUNK` triangles of `wall_terms`, its height range and moments,
    /// computed once: a re-cut takes a chunk that no raw plane comes near as it is.
    pub wall_chunks: Vec<ChunkTerms>,
    /// The natural azimuth of every vertex of `wall` about the seam of `params.seam_deg`,
    /// computed once: a re-cut's seam split reads them instead of taking their `atan2`.
    pub wall_azimuths: WallAzimuths,
    /// The 3D area of every triangle of `wall` as the distortion measure takes it (NaN when
    /// degenerate), computed once: a re-cut's measurements read them for the triangles no
    /// cut splits.
    pub wall_area3: Vec<f64>,
    /// The tilt terms of every triangle of `wall`, computed once: a re-cut's tilt test reads
    /// them for the triangles no cut splits.
    pub wall_tilt: Vec<crate::segment::facets::TiltTerms>,
    /// The [`crate::segment::facets::TiltRange`] of every run of [`TILT_RUN`] triangles of
    /// `wall_tilt`: a re-cut's tilt test passes a run at once when its frustum keeps it all.
    pub wall_tilt_ranges: Vec<crate::segment::facets::TiltRange>,
    /// The gradient curve as the paper sums it.
    pub raw_curve: GradientCurve,
    /// `raw_curve` after the running median of `params.smooth_pct`: the curve ε is applied to.
    pub curve: GradientCurve,
    /// What the fidelity segmentation reads of `wall` over the rows of `curve`, computed once.
    pub fidelity: crate::segment::fidelity::choose::Inputs,
    /// The load's warnings, then those of preparing.
    pub warnings: Vec<Warning>,
    /// The time of each stage run so far.
    pub timings: Timings,
}

impl Prepared {
    /// `aligned` without the handles: what the views, the curve and the walls are made of.
    pub fn body(&self) -> &Mesh {
        self.without_handles.as_ref().unwrap_or(&self.aligned)
    }
}

/// The natural azimuths ([`crate::develop::seam::natural_azimuths`]) of a wall's vertices about one
/// seam.
#[derive(Clone, Debug, Default)]
pub struct WallAzimuths {
    /// The seam they are measured from (radians, as [`seam_rad`] gives it).
    pub seam_rad: f64,
    /// One per wall vertex, in `[0, 2π)`.
    pub phi: Vec<f64>,
    /// One per wall triangle: left alone by a seam split at `seam_rad` with a tolerance up
    /// to `clear_tol` ([`crate::develop::seam::clear_triangles`]).
    pub clear: Vec<bool>,
    /// The largest seam-split tolerance `clear` holds for (model units).
    pub clear_tol: f64,
}

/// The seam of `params` in radians, in `[0, 2π)`.
pub fn seam_rad(params: &Params) -> f64 {
    params
        .seam_deg
        .to_radians()
        .rem_euclid(std::f64::consts::TAU)
}

/// Aligns `loaded` on its axis and computes the gradient curve (the expensive stages).
/// Uses `params.flip`, `params.view_px` and `params.side`.
pub fn prepare(path: impl Into<PathBuf>, loaded: Loaded, params: &Params) -> Result<Prepared> {
    let path = path.into();
    let mut timings = Timings::default();
    let Loaded {
        mesh,
        mut warnings,
        units: format_units,
        sources,
        objects,
    } = loaded;
    if mesh.triangles.is_empty() {
        return Err(Error::Degenerate {
            path,
            message: "the model has no triangles".into(),
        });
    }
    // The shape test (flat? isotropic?) runs beside the axis estimate; "axis" is the wall
    // time of both, "shape" the test's own.
    let axis_start = Instant::now();
    let ((shape, shape_ms), axis) = rayon::join(
        || timed(|| crate::analysis::shape::classify(&mesh, FLAT_REL, ISOTROPIC_REL)),
        || estimate_axis(&mesh, &AxisParams::default()),
    );
    timings.0.push(("axis", ms_since(axis_start)));
    timings.0.push(("shape", shape_ms));
    match shape {
        crate::analysis::shape::Shape::Flat => {
            let n = mesh.triangles.len();
            return Err(Error::Degenerate {
                path,
                message: format!(
                    "the model is flat ({n} triangle{} in one plane): no height to unroll",
                    if n == 1 { "" } else { "s" }
                ),
            });
        }
        crate::analysis::shape::Shape::Isotropic => warnings.push(Warning::Isotropic),
        _ => {}
    }
    let axis = axis.ok_or_else(|| Error::Degenerate {
        path: path.clone(),
        message: "the model has no surface area, so it has no axis".into(),
    })?;
    let axis = if params.flip { flipped(axis) } else { axis };
    let mut axis = foot_origin(&mesh, axis);
    let frame = Frame::new(axis.origin, axis.direction, 0.0);
    let aligned = timings.time("align", || {
        let mut aligned = mesh.clone();
        aligned
            .positions
            .par_iter_mut()
            .for_each(|p| *p = frame.to_local(*p));
        aligned
    });
    // The height is the vessel's: a lid found as an object of its own (which is not
    // unrolled) does not raise it.
    let height = if objects.lid_triangles.is_empty() {
        aligned.positions.iter().map(|p| p.z).fold(0.0f64, f64::max)
    } else {
        let lids = &objects.lid_triangles;
        (0..aligned.triangles.len())
            .filter(|t| !lids.iter().any(|r| r.contains(t)))
            .flat_map(|t| aligned.corners(t))
            .map(|p| p.z)
            .fold(0.0f64, f64::max)
    };
    if height <= 0.0 || !height.is_finite() {
        return Err(Error::Degenerate {
            path,
            message: "the model has no height along its axis".into(),
        });
    }
    let resolved = resolve_units(params.units, format_units, height);
    warnings.extend(resolved.warning);
    // One welding by position serves the hole count and the handle detection, which run side
    // by side: "handles" is the wall time of both, "holes" the count's own.
    let handle_params = HandleParams::default();
    let weld = timings.time("weld", || {
        crate::analysis::handles::weld_vertices(&aligned, handle_params.weld_frac)
    });
    let handles_start = Instant::now();
    let ((holes, holes_ms), handles) = rayon::join(
        || timed(|| crate::analysis::shape::interior_boundary_edges_welded(&aligned, &weld, 0.02)),
        || {
            if params.keep_handles {
                Handles::default()
            } else {
                detect_handles_welded(&aligned, &handle_params, Some(&weld))
            }
        },
    );
    timings.0.push(("handles", ms_since(handles_start)));
    timings.0.push(("holes", holes_ms));
    if holes > 0 {
        warnings.push(Warning::Holes { open_edges: holes });
    }
    // A lid (an object of its own on the vessel's axis) is left out of the body like a
    // handle: the views, the curve and the rollout are the vessel's; the profile draws it.
    let lids = objects.lid_triangles.clone();
    let in_lid = |t: usize| lids.iter().any(|r| r.contains(&t));
    let without_handles = (handles.count() > 0 || !lids.is_empty()).then(|| {
        if handles.count() > 0 {
            warnings.push(crate::analysis::handles::summary(
                &handles,
                aligned.triangles.len(),
            ));
        }
        aligned.filter_triangles(|t| !handles.is_flagged(t) && !in_lid(t))
    });
    let body = without_handles.as_ref().unwrap_or(&aligned);
    // The symmetry that matters is the body's, the part that is unrolled: with the handles
    // left out it is measured again, about the same axis (the aligned frame's z).
    let residual_with_handles = without_handles.as_ref().map(|body| {
        let whole = axis.residual;
        let about = crate::analysis::axis::residual_about(
            body,
            glam::DVec3::ZERO,
            glam::DVec3::Z,
            &AxisParams::default(),
        );
        axis.residual = about.unwrap_or(whole);
        axis.notes.push(format!(
            "symmetry residual {:.1}% without the parts left out as {} ({:.1}% with them)",
            100.0 * axis.residual,
            match (handles.count() > 0, lids.is_empty()) {
                (true, true) => "handles",
                (true, false) => "handles and lids",
                _ => "lids",
            },
            100.0 * whole
        ));
        whole
    });
    if axis.residual > RESIDUAL_WARNING {
        warnings.push(Warning::NotSymmetric {
            residual: axis.residual,
            without_handles: residual_with_handles.is_some(),
        });
    }
    // The wall is selected beside the side views (both read only the body): "views" is the
    // wall time of both, "side" the selection's own. The views are shaded straight into the
    // curve's row sums (no image is kept); "curve" is their sum over the views.
    let views_start = Instant::now();
    let (views, (walls, side_ms)) = rayon::join(
        || render_side_gradients(body, params.view_px.max(16)),
        || {
            timed(|| {
                let wall = select_side(body, params.side, CAP_ANGLE_DEG);
                let terms = wall_tri_terms(&wall);
                let seam = seam_rad(params);
                // Twice the wall's tolerance: at least that of any piece (a piece's bounding
                // box is within the wall's), which the seam split checks.
                let wall_tol = default_tolerance(&wall);
                let clear_tol = 2.0 * wall_tol;
                let azimuths = WallAzimuths {
                    seam_rad: seam,
                    phi: crate::develop::seam::natural_azimuths(&wall.positions, seam),
                    clear: crate::develop::seam::clear_triangles(&wall, seam, clear_tol),
                    clear_tol,
                };
                let area3 =
                    crate::develop::distortion::space_areas(&wall.positions, &wall.triangles);
                let tilt = crate::segment::facets::TiltTerms::of_mesh(&wall);
                let tilt_ranges = crate::segment::facets::TiltRange::of_runs(&tilt, TILT_RUN);
                let chunks = chunk_terms(&terms);
                let samples =
                    crate::segment::fidelity::rows::wall_samples(&wall.positions, &wall.triangles);
                (
                    (wall, wall_tol),
                    terms,
                    chunks,
                    azimuths,
                    area3,
                    (tilt, tilt_ranges, samples),
                )
            })
        },
    );
    let (
        (wall, wall_tolerance),
        wall_terms,
        wall_chunks,
        wall_azimuths,
        wall_area3,
        (wall_tilt, wall_tilt_ranges, wall_samples),
    ) = walls;
    timings.0.push(("views", ms_since(views_start)));
    timings.0.push(("side", side_ms));
    let raw_curve = timings.time("curve", || gradient_curve_of_rows(&views));
    if raw_curve.raw_max <= 0.0 {
        warnings.push(Warning::NoDecoration {
            uncoloured: !mesh.has_texture() && mesh.colors.is_empty(),
        });
    }
    let curve = smooth_curve(&raw_curve, params.smooth_pct.max(0.0) / 100.0 * height);
    let fidelity = timings.time("rows", || {
        crate::segment::fidelity::choose::Inputs::of_samples(wall_samples, &curve, height)
    });
    if wall.triangles.is_empty() {
        return Err(Error::Degenerate {
            path,
            message: format!("the model has no {:?} wall to unroll", params.side).to_lowercase(),
        });
    }
    Ok(Prepared {
        path,
        sources,
        objects,
        mesh,
        axis,
        frame,
        aligned,
        residual_with_handles,
        handles,
        without_handles,
        height,
        units: resolved.units,
        units_source: resolved.source,
        units_guess: resolved.guess,
        side: params.side,
        wall,
        wall_tolerance,
        wall_terms,
        wall_chunks,
        wall_azimuths,
        wall_area3,
        wall_tilt,
        wall_tilt_ranges,
        raw_curve,
        curve,
        fidelity,
        warnings,
        timings,
    })
}

/// The axis turned upside down ([`Params::flip`]).
fn flipped(mut axis: AxisEstimate) -> AxisEstimate {
    axis.direction = -axis.direction;
    axis.notes.push(FLIPPED_NOTE.into());
    axis
}

/// The axis's note when [`Params::flip`] turned it.
pub const FLIPPED_NOTE: &str = "flipped on request (parameter flip)";

/// The same axis with its origin moved along it to the mesh's lowest point.
fn foot_origin(mesh: &Mesh, mut axis: AxisEstimate) -> AxisEstimate {
    let low = mesh
        .positions
        .iter()
        .map(|p| (*p - axis.origin).dot(axis.direction))
        .fold(f64::INFINITY, f64::min);
    if low.is_finite() {
        axis.origin += axis.direction * low;
    }
    axis
}
