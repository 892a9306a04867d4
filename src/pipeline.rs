//! The pipeline, end to end, as the CLI and the TUI both drive it.
//!
//! [`prepare`] runs the expensive stages once per model (axis, side views, gradient curve);
//! [`segment`] and [`unroll_all`] are cheap and re-run on every change of ε, merges, seam or
//! surface model; [`bake_all`] and [`draw`] make the drawing.
//!
//! # The re-cut
//!
//! [`segment`] never builds the raw pieces (between consecutive Eq. 1 cuts): Eq. 6's refits
//! and the final cut come from one pass over [`Prepared::wall_terms`] (see
//! [`crate::segment::recut`]). Tilted facets are tested in parallel and a piece is copied only
//! when some are dropped.
//!
//! [`unroll_all`] splits each piece at the seam in one pass per triangle, develops it and
//! measures it: the distortion sums are reduced while measuring, in fixed chunks in parallel,
//! and only the 3D area and log area ratio of each triangle are kept for the area error of
//! the fragment and of the whole.

use crate::analysis::axis::{AxisEstimate, AxisParams, Frame, estimate_axis};
use crate::analysis::curve::{GradientCurve, gradient_curve_of_rows};
use crate::analysis::handles::{HandleParams, Handles, detect_handles_welded};
use crate::analysis::views::render_side_gradients;
use crate::develop::distortion::{Distortion, Measured, summarize_parts};
use crate::develop::frustum::{Frustum, MomentSums, TriTerms, fit_sums};
use crate::develop::layout::layout;
use crate::develop::seam::KnownAzimuths;
use crate::develop::unroll::{Fragment, KnownTriangles, unroll_measured_known};
use crate::drawing::overlay::{OverlayParams, add_overlays_traced, trace_all};
use crate::drawing::{Drawing, SheetParams, build_drawing};
use crate::io::Loaded;
use crate::mesh::Mesh;
use crate::params::{
    CUT_MATCH_FRAC, Params, SegmentMode, Side, SurfaceModel, Units, UnitsSource, cut_listed,
    resolve_units,
};
use crate::params::{Field, ParamError};
use crate::raster::bake::{Baked, bake, texel_size};
use crate::segment::merge::{Group, auto_merge, merge_pair, singletons};
use crate::segment::planes::{cut_core, default_tolerance, select_side};
use crate::segment::recut::{
    ChunkTerms, RawPass, chunk_terms, piece_meshes, piece_sums, visit_pieces, wall_tri_terms,
};
use crate::segment::threshold::{auto_threshold, find_cuts, smooth_curve};
use crate::{Error, Result, Warning};
use glam::DVec2;
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// Facets whose normal is within this angle (degrees) of the axis are caps (foot underside,
/// rim top, bowl floor) and are not part of either wall.
pub const CAP_ANGLE_DEG: f64 = 10.0;

/// A mesh thinner than this fraction of its extent is flat (see `shape`).
pub const FLAT_REL: f64 = 1e-6;

/// Principal moments closer than this fraction make a mesh isotropic (see `shape`).
pub const ISOTROPIC_REL: f64 = 0.05;

/// Residual above which the pot is reported as not rotationally symmetric.
pub const RESIDUAL_WARNING: f64 = 0.05;

/// Wall-clock time of each stage, in milliseconds, in the order they ran.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings(pub Vec<(&'static str, f64)>);

impl Timings {
    /// Runs `f`, recording its duration under `stage`.
    pub fn time<T>(&mut self, stage: &'static str, f: impl FnOnce() -> T) -> T {
        let (out, ms) = timed(f);
        self.0.push((stage, ms));
        out
    }
}

/// A model made ready for segmentation: aligned on its axis, with its gradient curve.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Where the model came from (for messages).
    pub path: PathBuf,
    /// Every file the model was read from ([`Loaded::sources`]): no output may replace one.
    pub sources: Vec<PathBuf>,
    /// The mesh in input coordinates.
    pub mesh: Mesh,
    /// The axis, pointing to the mouth (after `--flip`), origin at the foot. Its `residual`
    /// is the body's (see [`Prepared::body`]): handles left out do not count.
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
    pub units_guess: Option<String>,
    /// The wall selected for `side`.
    pub side: Side,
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
    pub warnings: Vec<Warning>,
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
    let height = aligned.positions.iter().map(|p| p.z).fold(0.0f64, f64::max);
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
    let without_handles = (handles.count() > 0).then(|| {
        warnings.push(crate::analysis::handles::summary(
            &handles,
            aligned.triangles.len(),
        ));
        aligned.filter_triangles(|t| !handles.is_flagged(t))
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
            "symmetry residual {:.1}% without the parts left out as handles ({:.1}% with them)",
            100.0 * axis.residual,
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

/// `f()` and its wall time, ms: for a stage run beside another, whose time is pushed after.
pub(crate) fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let start = Instant::now();
    let out = f();
    (out, ms_since(start))
}

/// Milliseconds since `start`.
fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// The axis turned upside down (`--flip`).
fn flipped(mut axis: AxisEstimate) -> AxisEstimate {
    axis.direction = -axis.direction;
    axis.notes.push("flipped on request (--flip)".into());
    axis
}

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

/// One segment after cutting and merging.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SegmentInfo {
    /// Bottom = 0.
    pub index: usize,
    /// Height range, model units from the foot.
    pub bottom: f64,
    pub top: f64,
    pub frustum: Frustum,
    /// Mean of the gradient curve over the segment's heights (0..1).
    pub mean_gradient: f64,
    /// The raw segments (between consecutive Eq. 1 cuts) merged into this one.
    pub merged_from: Vec<usize>,
    /// Facets left out for standing across the frustum (`params.max_tilt_deg`).
    pub tilted: crate::segment::facets::Tilted,
}

/// The segmentation of a prepared model for one set of parameters.
///
/// The words every front end uses for it: the *crossings* (`raw_cuts`) are where Eq. 1 finds
/// the curve crossing ε; they divide the pot into *strips* (bottom = 0, the `merged_from` of
/// a segment); merging joins strips into the *fragments* drawn (`segments`, bottom = 0), and
/// the crossings left between fragments are the *cuts*.
#[derive(Clone, Debug)]
pub struct Segmentation {
    /// ε used (given or automatic).
    pub threshold: f64,
    /// How the cuts were chosen (the paper's rule for the cylinder models).
    pub mode: SegmentMode,
    /// Fidelity: which constraints the cuts had to drop (`None` in the paper's mode).
    pub relaxed: Option<crate::segment::fidelity::Relaxed>,
    /// The crossings: every Eq. 1 cut, before merging (heights, model units); with the
    /// fidelity mode, also every cut it chose (the cuts a merge or a split by hand can switch).
    pub raw_cuts: Vec<f64>,
    /// The cuts: the crossings that remain after merging, between the fragments.
    pub cuts: Vec<f64>,
    /// One per fragment, bottom first.
    pub segments: Vec<SegmentInfo>,
    /// The crossings `params.merges` switched off
    /// (see [`crate::segment::merge::merged_crossings`]).
    pub merged_off: Vec<f64>,
    /// The wall's piece of each segment (local coordinates).
    pub pieces: Vec<Mesh>,
    /// Per piece, the vertex of [`Prepared::wall`] each of its vertices is (an index past the
    /// wall's vertices for one a cut made); empty for all when the wall was not
    /// `Prepared::wall` (another side).
    pub sources: Vec<Vec<u32>>,
    /// Per piece, the triangle of [`Prepared::wall`] each of its triangles is (`u32::MAX`
    /// for a piece of a triangle a cut split); empty for all when the wall was not
    /// `Prepared::wall`.
    pub origins: Vec<Vec<u32>>,
}

impl Segmentation {
    /// The counts in the words of the CLI and the TUI: "6 crossings, 2 cuts, 3 fragments" by
    /// the paper's rule, "2 cuts for fidelity, 3 fragments" when the fidelity mode chose the
    /// cuts (its cuts need not be crossings, so crossings are not counted).
    pub fn summary(&self) -> String {
        let count = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
        match self.mode {
            SegmentMode::Paper => format!(
                "{}, {}, {}",
                count(self.raw_cuts.len(), "crossing"),
                count(self.cuts.len(), "cut"),
                count(self.segments.len(), "fragment")
            ),
            SegmentMode::Fidelity => format!(
                "{} for fidelity, {}",
                count(self.cuts.len(), "cut"),
                count(self.segments.len(), "fragment")
            ),
        }
    }
}

/// Wall triangles per [`crate::segment::facets::TiltRange`] of [`Prepared::wall_tilt_ranges`].
pub const TILT_RUN: usize = 256;

/// Cuts (Eq. 1), merges (by hand, then Eq. 6) and fits the frustums.
///
/// The index merges (`params.merges`, `--merge A,B`) name fragments as the same parameters
/// without them number them. By the paper's rule that segmentation is made first, the pairs
/// become the crossings they switch off ([`crate::segment::merge::merged_crossings`]) and the
/// segmentation is made again with those switched off as by hand. The fidelity mode joins
/// its fragments as they are ([`crate::segment::merge::merge_numbered`]): switching the cut
/// between two off would let its path choose other cuts, not join the two.
///
/// The wall is cut once, by the planes that remain after merging: Eq. 6's refits of runs of
/// raw segments need only the raw pieces' moments, summed from [`Prepared::wall_terms`]
/// without building the raw pieces (see the module docs). The fits equal those of the
/// pieces' meshes to rounding (the same sums in another order).
pub fn segment(prep: &Prepared, params: &Params) -> Result<Segmentation> {
    if params.merges.is_empty() || mode_of(params) == SegmentMode::Fidelity {
        return segment_once(prep, params);
    }
    let mut unmerged = Params {
        merges: Vec::new(),
        ..params.clone()
    };
    let reference = segment_once(prep, &unmerged)?;
    let fragments: Vec<(f64, f64)> = reference
        .segments
        .iter()
        .map(|s| (s.bottom, s.top))
        .collect();
    let off = crate::segment::merge::merged_crossings(
        &fragments,
        &reference.raw_cuts,
        &params.merges,
        CUT_MATCH_FRAC * prep.height,
    )?;
    drop(reference);
    unmerged.disabled_cuts.extend(&off);
    let mut seg = segment_once(prep, &unmerged)?;
    seg.merged_off = off;
    Ok(seg)
}

/// How the cuts are chosen for `params`: the fidelity mode is for frustums only.
fn mode_of(params: &Params) -> SegmentMode {
    match params.model {
        SurfaceModel::Frustum => params.segment,
        _ => SegmentMode::Paper,
    }
}

/// [`segment`] in one pass: the index merges (`params.merges`) apply in the fidelity mode
/// only, to its fragments; by the paper's rule they are ignored here.
fn segment_once(prep: &Prepared, params: &Params) -> Result<Segmentation> {
    let (recomputed, recomputed_terms);
    let own_wall = params.side == prep.side;
    let (wall, wall_terms) = if own_wall {
        (&prep.wall, &prep.wall_terms[..])
    } else {
        recomputed = select_side(prep.body(), params.side, CAP_ANGLE_DEG);
        recomputed_terms = wall_tri_terms(&recomputed);
        (&recomputed, &recomputed_terms[..])
    };
    if let Some(t) = params.threshold.filter(|t| !(0.0..=1.0).contains(t)) {
        return Err(ParamError::new(Field::Threshold, format!("{t} is outside 0..1")).into());
    }
    let threshold = params
        .threshold
        .unwrap_or_else(|| auto_threshold(&prep.curve));
    let raw_cuts = match params.model {
        SurfaceModel::Cylinder => Vec::new(),
        _ => find_cuts(
            &prep.curve,
            threshold,
            params.min_band_pct / 100.0 * prep.height,
        ),
    };
    // The fidelity mode chooses the cuts (frustums only); the raw cuts are then its cuts and
    // Eq. 1's together, each of its fragments a run of them.
    let mode = mode_of(params);
    let choice = (mode == SegmentMode::Fidelity).then(|| {
        let recomputed_inputs;
        let inputs = if own_wall {
            &prep.fidelity
        } else {
            recomputed_inputs =
                crate::segment::fidelity::choose::Inputs::of(wall, &prep.curve, prep.height);
            &recomputed_inputs
        };
        let mm = prep.units.mm_per_unit();
        crate::segment::fidelity::choose::choose(
            inputs,
            &prep.curve,
            threshold,
            params,
            prep.height,
            mm,
        )
    });
    let (raw_cuts, fidelity_groups) = match &choice {
        Some(c) => {
            let (raw, groups) =
                crate::segment::fidelity::choose::raw_groups(&c.cuts, &raw_cuts, prep.height);
            (raw, Some(groups))
        }
        None => (raw_cuts, None),
    };
    let bounds = |cuts: &[f64], k: usize| {
        let bottom = if k == 0 { 0.0 } else { cuts[k - 1] };
        let top = cuts.get(k).copied().unwrap_or(prep.height);
        (bottom, top)
    };
    let cylinder = params.model != SurfaceModel::Frustum;
    let tol = if own_wall {
        prep.wall_tolerance
    } else {
        default_tolerance(wall)
    };
    let has_mat = wall.tri_material.len() == wall.triangles.len();
    let mut groups = match fidelity_groups {
        Some(g) => g,
        None => {
            let mut groups = singletons(raw_cuts.len() + 1);
            for k in (0..raw_cuts.len()).rev() {
                if cut_listed(&params.disabled_cuts, raw_cuts[k], prep.height) {
                    merge_pair(&mut groups, k, k + 1)?;
                }
            }
            groups
        }
    };
    let mut merged_off = Vec::new();
    if mode == SegmentMode::Fidelity && !params.merges.is_empty() {
        let before = groups.clone();
        let gone = crate::segment::merge::merge_numbered(&mut groups, &params.merges)?;
        merged_off = gone
            .iter()
            .map(|&k| raw_cuts[*before[k + 1].start() - 1])
            .collect();
    }
    // Per raw piece, computed once: the moments every Eq. 6 refit of a run of pieces combines.
    let mut raw_pass = None;
    if params.auto_merge && groups.len() > 1 && mode == SegmentMode::Paper {
        let chunks = own_wall.then_some(&prep.wall_chunks[..]);
        let raw = RawPass::new(wall, wall_terms, chunks, &raw_cuts, tol);
        let raw_sums = raw.sums(wall_terms);
        let raw_gradient: Vec<f64> = (0..raw_sums.len())
            .map(|k| {
                let (bottom, top) = bounds(&raw_cuts, k);
                prep.curve.mean_over(bottom, top)
            })
            .collect();
        let plain = params.plain.unwrap_or(threshold);
        let protected: Vec<bool> = raw_cuts
            .iter()
            .map(|&h| cut_listed(&params.kept_cuts, h, prep.height))
            .collect();
        auto_merge(
            &mut groups,
            plain,
            &raw_gradient,
            &protected,
            |g: &Group| {
                let (bottom, _) = bounds(&raw_cuts, *g.start());
                let (_, top) = bounds(&raw_cuts, *g.end());
                let sums = raw_sums[g.clone()]
                    .iter()
                    .fold(MomentSums::default(), |acc, s| acc.combine(s));
                let points = |f: &mut dyn FnMut(DVec2)| raw.visit(g.clone(), wall_terms, f);
                fit_sums(&sums, &points, bottom, top, params.fit, cylinder)
                    .map_or(0.0, |f| 0.5 * (f.bottom.y + f.top.y))
            },
        );
        raw_pass = Some(raw);
    }
    let cuts: Vec<f64> = groups
        .iter()
        .skip(1)
        .map(|g| raw_cuts[*g.start() - 1])
        .collect();
    let cut = match &raw_pass {
        Some(raw) => raw.final_cut(wall, &cuts, &groups),
        None => cut_core(wall, &cuts, tol),
    };
    let sums = match &raw_pass {
        Some(raw) => raw.final_sums(&cut, &cuts, &groups, wall_terms),
        None => piece_sums(&cut, wall_terms),
    };
    drop(raw_pass);
    // Fit every final piece (in parallel).
    let fits: Vec<Option<Frustum>> = (0..cut.pieces.len())
        .into_par_iter()
        .map(|k| {
            let (bottom, top) = bounds(&cuts, k);
            let points = |f: &mut dyn FnMut(DVec2)| visit_pieces(&cut, k..=k, wall_terms, f);
            fit_sums(&sums[k], &points, bottom, top, params.fit, cylinder)
        })
        .collect();
    // The fidelity mode's frustums of least stretch, where it has them for these cuts (the
    // paper's own fit, `--fit ends`, stands as asked).
    let fits: Vec<Option<Frustum>> = match &choice {
        Some(c) if c.cuts == cuts && params.fit == crate::params::FitKind::Lsq => fits
            .into_iter()
            .zip(c.frusta.iter().chain(std::iter::repeat(&None)))
            .map(|(f, best)| f.map(|lsq| best.unwrap_or(lsq)))
            .collect(),
        _ => fits,
    };
    let pieces = piece_meshes(cut, has_mat);
    // Leave out the tilted facets of every fitted piece (in parallel, in order).
    type Kept = (
        usize,
        Frustum,
        Mesh,
        Vec<u32>,
        Vec<u32>,
        crate::segment::facets::Tilted,
    );
    let kept: Vec<Kept> = pieces
        .into_par_iter()
        .zip(fits)
        .enumerate()
        .filter_map(|(k, ((piece, used, origin), frustum))| {
            let frustum = frustum?;
            let known = own_wall.then_some(crate::segment::facets::KnownTilt {
                origin: &origin,
                terms: &prep.wall_tilt,
                ranges: &prep.wall_tilt_ranges,
                run: TILT_RUN,
            });
            let facing = choice.as_ref().map(|c| c.facing);
            let (piece, tilted, kept) = crate::segment::facets::drop_tilted_facing(
                piece,
                &frustum,
                params.max_tilt_deg,
                known,
                facing,
            );
            let (used, origin) = match kept {
                _ if !own_wall => (Vec::new(), Vec::new()),
                None => (used, origin),
                // Vertex v of the kept piece is vertex verts[v] of the cut piece, triangle t
                // is triangle tris[t].
                Some((verts, tris)) => (
                    verts
                        .iter()
                        .map(|&v| used.get(v as usize).copied().unwrap_or(u32::MAX))
                        .collect(),
                    tris.iter()
                        .map(|&t| origin.get(t as usize).copied().unwrap_or(u32::MAX))
                        .collect(),
                ),
            };
            Some((k, frustum, piece, used, origin, tilted))
        })
        .collect();
    let mut segments = Vec::with_capacity(kept.len());
    let mut pieces = Vec::with_capacity(kept.len());
    let mut sources = Vec::with_capacity(kept.len());
    let mut origins = Vec::with_capacity(kept.len());
    for (k, frustum, piece, used, origin, tilted) in kept {
        let (bottom, top) = bounds(&cuts, k);
        segments.push(SegmentInfo {
            index: segments.len(),
            bottom,
            top,
            frustum,
            mean_gradient: prep.curve.mean_over(bottom, top),
            merged_from: groups[k].clone().collect(),
            tilted,
        });
        pieces.push(piece);
        sources.push(used);
        origins.push(origin);
    }
    if segments.is_empty() {
        return Err(Error::Degenerate {
            path: prep.path.clone(),
            message: "no fragment has any surface to unroll".into(),
        });
    }
    Ok(Segmentation {
        threshold,
        mode,
        relaxed: choice.map(|c| c.relaxed),
        raw_cuts,
        cuts,
        segments,
        merged_off,
        pieces,
        sources,
        origins,
    })
}

/// mm on the drawing per model unit.
pub fn mm_per_unit(prep: &Prepared, params: &Params) -> f64 {
    prep.units.mm_per_unit() / params.scale.max(f64::MIN_POSITIVE)
}

/// The unrolled, laid-out fragments.
#[derive(Clone, Debug)]
pub struct Unrolled {
    pub fragments: Vec<Fragment>,
    /// Offset of each fragment's plane coordinates (model units).
    pub offsets: Vec<DVec2>,
    /// Distortion of the whole rollout.
    pub distortion: Distortion,
}

/// Unrolls every segment onto its frustum (seam at `params.seam_deg`) and lays them out.
/// The inner wall is mirrored so that it reads as seen from inside.
pub fn unroll_all(prep: &Prepared, seg: &Segmentation, params: &Params) -> Unrolled {
    unroll_all_with(prep, seg, params, true)
}

/// [`unroll_all`], measuring the distortion's corner-angle and area errors only when `angles`:
/// without them (two `atan2` and a `ln` a triangle, over half the cost of the distortion, the
/// costliest part of a re-cut) every `angle_error_deg` and `area_error` is NaN and everything
/// else is the same bit for bit. For interactive re-cuts that show the L2 stretch; a report
/// wants [`unroll_all`].
pub fn unroll_all_with(
    prep: &Prepared,
    seg: &Segmentation,
    params: &Params,
    angles: bool,
) -> Unrolled {
    let inside = params.side == Side::Inner;
    let seam = seam_rad(params);
    // The wall's azimuths serve when they are about this seam.
    let azimuths = &prep.wall_azimuths;
    let cached = azimuths.seam_rad.to_bits() == seam.to_bits()
        && azimuths.phi.len() == prep.wall.positions.len();
    let (fragments, measured): (Vec<Fragment>, Vec<Measured>) = seg
        .segments
        .par_iter()
        .zip(&seg.pieces)
        .enumerate()
        .map(|(k, (s, piece))| {
            let known = seg
                .sources
                .get(k)
                .filter(|_| cached)
                .map(|sources| KnownAzimuths {
                    sources,
                    phi: &azimuths.phi,
                });
            let tris = seg.origins.get(k).map(|origin| KnownTriangles {
                origin,
                area3: &prep.wall_area3,
                clear: if cached { &azimuths.clear } else { &[] },
                clear_tol: azimuths.clear_tol,
            });
            unroll_measured_known(
                s.index, piece, &s.frustum, seam, inside, angles, known, tris,
            )
        })
        .unzip();
    let outlines: Vec<_> = fragments.iter().map(|f| f.outline).collect();
    let per_mm = 1.0 / mm_per_unit(prep, params);
    let offsets = layout(
        &outlines,
        params.gap_mm * per_mm,
        params.tolerance_mm * per_mm,
    );
    // All fragments taken together: their measurements, concatenated in order.
    let parts: Vec<&Measured> = measured.iter().collect();
    let distortion = summarize_parts(&parts);
    Unrolled {
        fragments,
        offsets,
        distortion,
    }
}

/// Largest total baked raster, in pixels, before the resolution is lowered.
pub const MAX_BAKE_PIXELS: f64 = 64e6;

/// The bake resolution in model units per pixel: `--dpi` when given, else the texture's own
/// density on the pot capped at 300 dpi (100 dpi without a texture); lowered (with a warning)
/// when the rasters would exceed [`MAX_BAKE_PIXELS`].
pub fn bake_px_size(
    prep: &Prepared,
    unrolled: &Unrolled,
    params: &Params,
    warnings: &mut Vec<Warning>,
) -> f64 {
    let mm = mm_per_unit(prep, params);
    let at_dpi = |dpi: f64| 25.4 / dpi / mm;
    let mut px = match params.dpi {
        Some(dpi) => at_dpi(dpi),
        None => match texel_size(&unrolled.fragments) {
            Some(t) => t.max(at_dpi(300.0)),
            None => at_dpi(100.0),
        },
    };
    let area: f64 = unrolled
        .fragments
        .iter()
        .map(|f| {
            let (lo, hi) = f.outline.bounds();
            (hi - lo).x * (hi - lo).y
        })
        .sum();
    let pixels = area / (px * px);
    if pixels > MAX_BAKE_PIXELS {
        px *= (pixels / MAX_BAKE_PIXELS).sqrt();
        warnings.push(Warning::BakeResolutionCapped {
            dpi: 25.4 / (px * mm),
            megapixels: MAX_BAKE_PIXELS / 1e6,
        });
    }
    px
}

/// Bakes every fragment at `px_size` model units per pixel.
pub fn bake_all(unrolled: &Unrolled, px_size: f64) -> Vec<Baked> {
    unrolled
        .fragments
        .par_iter()
        .map(|f| bake(f, px_size))
        .collect()
}

/// The drawing of the laid-out, baked fragments.
pub fn draw(
    prep: &Prepared,
    unrolled: &Unrolled,
    baked: &[Baked],
    params: &Params,
    title: &str,
) -> Result<Drawing> {
    let outlines: Vec<_> = unrolled.fragments.iter().map(|f| f.outline).collect();
    let overlays = OverlayParams::from_params(params, mm_per_unit(prep, params));
    // The line art does not need the layout: traced while the rasters are PNG-encoded.
    let (drawing, traced) = rayon::join(
        || {
            build_drawing(
                &unrolled.fragments,
                &outlines,
                &unrolled.offsets,
                baked,
                &SheetParams {
                    mm_per_unit: mm_per_unit(prep, params),
                    scale: params.scale,
                    margin_mm: 10.0,
                    title: title.to_string(),
                },
            )
        },
        || trace_all(baked, &overlays),
    );
    let mut drawing = drawing?;
    add_overlays_traced(&mut drawing, &unrolled.fragments, baked, &overlays, traced)?;
    Ok(drawing)
}

/// Rows the profile is sliced at (over the pot's height).
pub const PROFILE_ROWS: usize = 512;

/// An inner wall smaller than this share of the outer wall's area is taken for scan debris,
/// not a wall: the profile then has no section.
pub const MIN_INNER_SHARE: f64 = 0.05;

/// The pot's profile (outer wall, and the inner one when the mesh has it), simplified to
/// `params.tolerance_mm` on the drawing.
pub fn profile(prep: &Prepared, params: &Params) -> crate::analysis::profile::Profile {
    let other = match prep.side {
        Side::Outer => Side::Inner,
        Side::Inner => Side::Outer,
    };
    let other_wall = select_side(&prep.aligned, other, CAP_ANGLE_DEG);
    let (outer, inner) = match prep.side {
        Side::Outer => (&prep.wall, &other_wall),
        Side::Inner => (&other_wall, &prep.wall),
    };
    let tol = params.tolerance_mm / mm_per_unit(prep, params);
    crate::analysis::profile::profile(outer, inner, PROFILE_ROWS, tol, MIN_INNER_SHARE)
}

/// The layout offsets of `unrolled`'s fragments for the gap and tolerance of `params` (which
/// are in mm on the drawing, so they change with the scale).
pub fn relayout(prep: &Prepared, unrolled: &Unrolled, params: &Params) -> Vec<DVec2> {
    let outlines: Vec<_> = unrolled.fragments.iter().map(|f| f.outline).collect();
    let per_mm = 1.0 / mm_per_unit(prep, params);
    layout(
        &outlines,
        params.gap_mm * per_mm,
        params.tolerance_mm * per_mm,
    )
}
