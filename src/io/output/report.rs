//! The JSON report of a run: what was found and how faithful the rollout is.
//!
//! Lengths are in model units (`units` says which) unless the key says `_mm` (mm on the
//! drawing); angles in radians unless the key says `_deg`. The schema is documented in
//! `README.md`.

use crate::develop::distortion::Distortion;
use crate::develop::outline::Outline;
use crate::params::Params;
use crate::pipeline::{Prepared, Segmentation, Timings, Unrolled, mm_per_unit};
use glam::{DVec2, DVec3};
use serde::Serialize;

/// The report's top level; the README documents each key.
#[derive(Serialize)]
pub struct Report {
    /// The version of potroll that wrote it.
    pub potroll_version: &'static str,
    /// The model file, as given.
    pub model: String,
    /// Every file read for the model (the model first, then its MTL libraries, buffers and
    /// textures), by its resolved path.
    pub sources: Vec<String>,
    /// The objects of the file used and left out, with why; absent for a single object.
    #[serde(skip_serializing_if = "crate::io::ObjectsUsed::is_empty")]
    pub objects: crate::io::ObjectsUsed,
    /// The model's length unit.
    pub units: crate::params::Units,
    /// Where `units` came from: "given" (`--units`), "format" (glTF's metres) or "guessed"
    /// (from the height: see [`crate::params::guess_units`]).
    pub units_source: crate::params::UnitsSource,
    /// The drawing's scale, as printed ("1:2").
    pub scale: String,
    /// Every parameter of the run.
    pub params: Params,
    /// The model's triangles.
    pub triangles: usize,
    /// The symmetry axis and the seam.
    pub axis: AxisReport,
    /// The symmetry residual of the body that is unrolled (handles left out).
    pub symmetry_residual: f64,
    /// The residual of the whole model, handles included; absent when none were left out.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub symmetry_residual_with_handles: Option<f64>,
    /// The parts left out of the rollout as handles (empty with `--keep-handles`).
    pub handles: Vec<crate::analysis::handles::Handle>,
    /// Did the views show any decoration (any gradient in the curve)? `false` for a plain
    /// pot: the rollout is then only the outlines.
    pub decoration_found: bool,
    /// The pot's diameters as the sheet prints them (`rim ø`, `max ø`), model units.
    pub rim_diameter: f64,
    /// The pot's widest diameter (`max ø`), model units.
    pub max_diameter: f64,
    /// The ε used, given or automatic.
    pub threshold: f64,
    /// How the cuts were chosen: "fidelity" or "paper".
    pub segment_mode: crate::params::SegmentMode,
    /// Fidelity: which constraints the cuts had to drop ("none", "bound", "separation",
    /// "folding"); absent in the paper's mode.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relaxed: Option<crate::segment::fidelity::Relaxed>,
    /// The gradient curve, one per view row, bottom first.
    pub curve: Vec<CurveRow>,
    /// The crossings: every height where the curve crosses ε (Eq. 1), before merging.
    pub crossings: Vec<f64>,
    /// The crossings under their first name, kept for the readers of earlier reports.
    pub raw_cuts: Vec<f64>,
    /// The cuts: the crossings left after merging, between the fragments.
    pub cuts: Vec<CutReport>,
    /// One per fragment (the key is older than the word), bottom = 0.
    pub segments: Vec<SegmentReport>,
    /// Where the fragments lie on the drawing.
    pub layout: LayoutReport,
    /// How far the rollout stretches the surface.
    pub distortion: DistortionReport,
    /// The load's and the run's warnings, each as its message (in the words of the front end
    /// that exported, see [`crate::Warning::worded`]).
    pub warnings: Vec<String>,
    /// Milliseconds per stage, in the order they ran.
    pub timings_ms: serde_json::Map<String, serde_json::Value>,
}

/// The report's `axis`.
#[derive(Serialize)]
pub struct AxisReport {
    /// A point on the axis at the foot (height 0), input coordinates.
    pub origin: DVec3,
    /// Unit direction toward the mouth, input coordinates.
    pub direction: DVec3,
    /// Seam direction (azimuth 0 before `--seam-deg`), input coordinates.
    pub seam_direction: DVec3,
    /// How the axis and its mouth were chosen.
    pub notes: Vec<String>,
}

/// One row of the report's `curve`.
#[derive(Serialize)]
pub struct CurveRow {
    /// The row's height along the axis.
    pub height: f64,
    /// The curve ε is applied to (after the running median).
    pub value: f64,
    /// The paper's raw sum, normalised.
    pub raw: f64,
}

/// One of the report's `cuts`.
#[derive(Serialize)]
pub struct CutReport {
    /// Height along the axis from `axis.origin`.
    pub height: f64,
    /// A point on the cutting plane (on the axis), input coordinates.
    pub point: DVec3,
    /// The plane's unit normal (= axis direction), input coordinates.
    pub normal: DVec3,
    /// The gradient curve's value at the cut (0..1): how much decoration it slices.
    pub curve_value: f64,
}

/// One of the report's `segments`: a fragment.
#[derive(Serialize)]
pub struct SegmentReport {
    /// Bottom = 0.
    pub index: usize,
    /// The height of its bottom along the axis.
    pub bottom: f64,
    /// The height of its top.
    pub top: f64,
    /// Its frustum's radius at the bottom.
    pub r_bottom: f64,
    /// Its frustum's radius at the top.
    pub r_top: f64,
    /// "lsq", "ends", or "cylinder" (the cylinder and piecewise-cylinder models).
    pub fit: String,
    /// Angle of the developed sector, radians (0 for a rectangle).
    pub sector_angle: f64,
    /// How it was developed: `{"kind": "frustum"}` (Eqs. 2–5), or
    /// `{"kind": "arc-length", "a": …, "b": …}` (by arc length along its meridian, the radius
    /// fitted as `a + b·s`; the cuts for fidelity take it where it is truer).
    pub development: crate::develop::unroll::Developed,
    /// Mean of the gradient curve over its heights (0..1).
    pub mean_gradient: f64,
    /// The strips (between consecutive crossings, bottom = 0) the fragment is made of.
    pub merged_from: Vec<usize>,
    /// The triangles of its piece of the wall (tilted facets left out).
    pub triangles: usize,
    /// Facets left out for standing across the frustum (`--max-tilt`).
    pub tilted: crate::segment::facets::Tilted,
    /// Facets on the axis left out for folding in the development (the cuts for fidelity).
    pub at_axis: crate::segment::facets::Tilted,
}

/// The report's `layout`.
#[derive(Serialize)]
pub struct LayoutReport {
    /// The laid-out fragments' width, mm on the drawing.
    pub width_mm: f64,
    /// Their height, mm on the drawing.
    pub height_mm: f64,
    /// Where each fragment was placed.
    pub fragments: Vec<PlacementReport>,
}

/// One fragment of the report's `layout`.
#[derive(Serialize)]
pub struct PlacementReport {
    /// The fragment's index (bottom = 0).
    pub index: usize,
    /// Offset applied to the fragment's developed coordinates, mm on the drawing (y up).
    pub offset_mm: DVec2,
    /// Bounding box of the placed outline, mm on the drawing (y up, origin at the bottom
    /// fragment's bottom-centre before layout).
    pub min_mm: DVec2,
    /// The other corner of that box.
    pub max_mm: DVec2,
}

/// The report's `distortion`.
#[derive(Serialize)]
pub struct DistortionReport {
    /// Of the whole rollout.
    pub whole: Distortion,
    /// Of each fragment, bottom first.
    pub fragments: Vec<Distortion>,
}

/// The pot's outer diameters, model units: at the mouth (`rim ø`) and the widest (`max ø`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diameters {
    /// At the mouth.
    pub rim: f64,
    /// The widest.
    pub max: f64,
}

/// Assembles the report.
pub fn build(
    prep: &Prepared,
    seg: &Segmentation,
    unrolled: &Unrolled,
    params: &Params,
    sheet_size_mm: DVec2,
    diameters: Diameters,
    timings: &Timings,
) -> Report {
    let mm = mm_per_unit(prep, params);
    // The curve the segmentation read (of the near wall alone for the cuts for fidelity).
    let (raw, smoothed) = prep.curves(seg.mode);
    let fit_name = match params.model {
        crate::params::SurfaceModel::Frustum => match params.fit {
            crate::params::FitKind::Lsq => "lsq",
            crate::params::FitKind::Ends => "ends",
        },
        _ => "cylinder",
    };
    let mut timings_ms = serde_json::Map::new();
    for (stage, ms) in prep.timings.0.iter().chain(&timings.0) {
        let v = timings_ms
            .get(*stage)
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)
            + ms;
        timings_ms.insert(stage.to_string(), serde_json::json!(round3(v)));
    }
    Report {
        potroll_version: env!("CARGO_PKG_VERSION"),
        model: prep.path.display().to_string(),
        sources: prep
            .sources
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
        objects: prep.objects.clone(),
        units: prep.units,
        units_source: prep.units_source,
        scale: format!("1:{}", params.scale),
        params: params.clone(),
        triangles: prep.mesh.triangles.len(),
        axis: AxisReport {
            origin: prep.axis.origin,
            direction: prep.axis.direction,
            seam_direction: prep.frame.u,
            notes: prep.axis.notes.clone(),
        },
        symmetry_residual: prep.axis.residual,
        symmetry_residual_with_handles: prep.residual_with_handles,
        handles: prep.handles.handles.clone(),
        decoration_found: raw.raw_max > 0.0,
        rim_diameter: diameters.rim,
        max_diameter: diameters.max,
        threshold: seg.threshold,
        segment_mode: seg.mode,
        relaxed: seg.relaxed,
        curve: smoothed
            .heights
            .iter()
            .zip(&smoothed.values)
            .zip(&raw.values)
            .map(|((&height, &value), &raw)| CurveRow { height, value, raw })
            .collect(),
        crossings: seg.raw_cuts.clone(),
        raw_cuts: seg.raw_cuts.clone(),
        cuts: seg
            .cuts
            .iter()
            .map(|&h| CutReport {
                height: h,
                point: prep.frame.to_world(DVec3::new(0.0, 0.0, h)),
                normal: prep.frame.axis,
                curve_value: crate::segment::fidelity::choose::curve_at(smoothed, h),
            })
            .collect(),
        segments: seg
            .segments
            .iter()
            .zip(&seg.pieces)
            .zip(&unrolled.fragments)
            .map(|((s, piece), fragment)| SegmentReport {
                index: s.index,
                bottom: s.bottom,
                top: s.top,
                r_bottom: s.frustum.bottom.y,
                r_top: s.frustum.top.y,
                fit: fit_name.into(),
                sector_angle: match fragment.outline {
                    Outline::Sector { theta, .. } => theta,
                    Outline::Rect { .. } => 0.0,
                },
                development: fragment.map,
                mean_gradient: s.mean_gradient,
                merged_from: s.merged_from.clone(),
                triangles: piece.triangles.len(),
                tilted: s.tilted,
                at_axis: fragment.at_axis,
            })
            .collect(),
        layout: LayoutReport {
            width_mm: sheet_size_mm.x,
            height_mm: sheet_size_mm.y,
            fragments: unrolled
                .fragments
                .iter()
                .zip(&unrolled.offsets)
                .map(|(f, off)| {
                    let (lo, hi) = f.outline.bounds();
                    PlacementReport {
                        index: f.index,
                        offset_mm: *off * mm,
                        min_mm: (lo + *off) * mm,
                        max_mm: (hi + *off) * mm,
                    }
                })
                .collect(),
        },
        distortion: DistortionReport {
            whole: unrolled.distortion,
            fragments: unrolled.fragments.iter().map(|f| f.distortion).collect(),
        },
        warnings: prep.warnings.iter().map(ToString::to_string).collect(),
        timings_ms,
    }
}

fn round3(v: f64) -> f64 {
    (v * 1e3).round() / 1e3
}
