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

use crate::develop::distortion::{Distortion, Measured, summarize_parts};
use crate::develop::layout::layout;
use crate::develop::seam::KnownAzimuths;
use crate::develop::unroll::{Fragment, KnownTriangles, unroll_measured_known};
use crate::drawing::overlay::{OverlayParams, add_overlays_traced, trace_all};
use crate::drawing::{Drawing, SheetParams, build_drawing};
use crate::mesh::Mesh;
use crate::params::{Params, SegmentMode, Side, SurfaceModel};
use crate::raster::bake::{Baked, bake, texel_size};
use crate::segment::planes::select_side;
use crate::{Result, Warning};
use glam::DVec2;
use rayon::prelude::*;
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

pub mod inkcheck;
mod prepared;
mod segmentation;

pub use prepared::{Prepared, WallAzimuths, prepare, seam_rad};
pub use segmentation::{SegmentInfo, Segmentation, TILT_RUN, segment};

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

/// mm on the drawing per model unit.
pub fn mm_per_unit(prep: &Prepared, params: &Params) -> f64 {
    prep.units.mm_per_unit() / params.scale.max(f64::MIN_POSITIVE)
}

/// The unrolled, laid-out fragments.
#[derive(Clone, Debug, Default)]
pub struct Unrolled {
    /// One per segment of the segmentation, bottom first: its piece split at the seam,
    /// developed and measured.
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
    unroll_all_reusing(prep, seg, params, angles, None, &mut Reuse::default())
}

/// What a rollout leaves for the next re-cut to reuse ([`unroll_all_reusing`]): each
/// fragment's measurements, and what the rollout was made with.
#[derive(Clone, Debug, Default)]
pub struct Reuse {
    measured: Vec<Measured>,
    /// The seam's bits, the inner wall, the arc-length development, the angles measured.
    made_with: Option<(u64, bool, bool, bool)>,
}

/// [`unroll_all_with`], reusing the fragments of `previous` (the last rollout, moved in, and
/// the segmentation it was made from; `reuse` is what that rollout left, and is replaced by
/// what this one leaves) for every segment whose piece is the same mesh (the same vertices,
/// attributes, triangles and materials) on the same frustum, made with the same seam, wall,
/// development and measurements: a fragment is a function of those alone, so the rollout is
/// the same bit for bit as without `previous` (tested), and a re-cut that moves one cut
/// develops only the two fragments beside it.
pub fn unroll_all_reusing(
    prep: &Prepared,
    seg: &Segmentation,
    params: &Params,
    angles: bool,
    previous: Option<(&Segmentation, Unrolled)>,
    reuse: &mut Reuse,
) -> Unrolled {
    let inside = params.side == Side::Inner;
    let arc = params.segment == SegmentMode::Fidelity && params.model == SurfaceModel::Frustum;
    let seam = seam_rad(params);
    let made_with = Some((seam.to_bits(), inside, arc, angles));
    // The previous fragments that may serve, each with its measurements and its piece.
    let mut pool: Vec<Option<(Fragment, Measured, &Mesh)>> = match previous {
        Some((old, unrolled))
            if reuse.made_with == made_with
                && reuse.measured.len() == unrolled.fragments.len()
                && old.pieces.len() == unrolled.fragments.len() =>
        {
            unrolled
                .fragments
                .into_iter()
                .zip(std::mem::take(&mut reuse.measured))
                .zip(&old.pieces)
                .map(|((f, m), piece)| Some((f, m, piece)))
                .collect()
        }
        _ => Vec::new(),
    };
    let mut kept: Vec<Option<(Fragment, Measured)>> = seg
        .segments
        .iter()
        .zip(&seg.pieces)
        .map(|(s, piece)| {
            let j = pool.iter().position(|e| {
                e.as_ref()
                    .is_some_and(|(f, _, p)| f.frustum == s.frustum && same_mesh(p, piece))
            })?;
            let (mut fragment, measured, _) = pool[j].take()?;
            fragment.index = s.index;
            Some((fragment, measured))
        })
        .collect();
    // The wall's azimuths serve when they are about this seam.
    let azimuths = &prep.wall_azimuths;
    let cached = azimuths.seam_rad.to_bits() == seam.to_bits()
        && azimuths.phi.len() == prep.wall.positions.len();
    let fresh: Vec<usize> = (0..seg.segments.len())
        .filter(|&k| kept[k].is_none())
        .collect();
    let developed: Vec<(usize, (Fragment, Measured))> = fresh
        .par_iter()
        .map(|&k| {
            let (s, piece) = (&seg.segments[k], &seg.pieces[k]);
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
            let made = unroll_measured_known(
                s.index, piece, &s.frustum, seam, inside, arc, angles, known, tris,
            );
            (k, made)
        })
        .collect();
    // The fragments not reused are freed only now, so that no new one is allocated where
    // an old one was (a caller may tell the reused ones by their buffers' addresses).
    drop(pool);
    for (k, made) in developed {
        kept[k] = Some(made);
    }
    let (fragments, measured): (Vec<Fragment>, Vec<Measured>) = kept.into_iter().flatten().unzip();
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
    *reuse = Reuse {
        measured,
        made_with,
    };
    Unrolled {
        fragments,
        offsets,
        distortion,
    }
}

/// Whether two pieces are the same mesh: vertices and attributes bit for bit (`0.0` is not
/// `-0.0`), the same triangles and the very same materials.
fn same_mesh(a: &Mesh, b: &Mesh) -> bool {
    fn bits<const N: usize, T: Copy, B: PartialEq>(
        a: &[T],
        b: &[T],
        of: impl Fn(T) -> [B; N],
    ) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(&x, &y)| of(x) == of(y))
    }
    a.triangles.len() == b.triangles.len()
        && std::sync::Arc::ptr_eq(&a.materials, &b.materials)
        && a.triangles == b.triangles
        && a.tri_material == b.tri_material
        && bits(&a.positions, &b.positions, |p| {
            p.to_array().map(f64::to_bits)
        })
        && bits(&a.uvs, &b.uvs, |p| p.to_array().map(f64::to_bits))
        && bits(&a.colors, &b.colors, |c| c.map(f32::to_bits))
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
    let tol = params.tolerance_mm / mm_per_unit(prep, params);
    let lid_profile = |lid: &Mesh| {
        let p = crate::analysis::profile::profile(
            &select_side(lid, Side::Outer, CAP_ANGLE_DEG),
            &select_side(lid, Side::Inner, CAP_ANGLE_DEG),
            PROFILE_ROWS,
            tol,
            MIN_INNER_SHARE,
        );
        (p.outer.len() >= 2).then(|| Box::new(p))
    };
    let lids = &prep.objects.lid_triangles;
    // A lid modelled in the vessel's own mesh (a piece of its own resting on the mouth,
    // [`crate::analysis::lid`]): the vessel's walls without it, and it in elevation.
    if lids.is_empty()
        && let Some(flags) = crate::analysis::lid::lid_triangles(prep.body())
    {
        let vessel = prep.body().filter_triangles(|t| !flags[t]);
        let lid = prep.body().filter_triangles(|t| flags[t]);
        let (outer, inner) = (
            select_side(&vessel, Side::Outer, CAP_ANGLE_DEG),
            select_side(&vessel, Side::Inner, CAP_ANGLE_DEG),
        );
        let mut drawn =
            crate::analysis::profile::profile(&outer, &inner, PROFILE_ROWS, tol, MIN_INNER_SHARE);
        drawn.lid = lid_profile(&lid);
        return drawn;
    }
    // A lid found as an object of its own is left out of the vessel's walls (as it is of the
    // rollout) and drawn as a profile of its own.
    let other_wall = match &prep.without_handles {
        Some(body) if !lids.is_empty() => select_side(body, other, CAP_ANGLE_DEG),
        _ => select_side(&prep.aligned, other, CAP_ANGLE_DEG),
    };
    let (outer, inner) = match prep.side {
        Side::Outer => (&prep.wall, &other_wall),
        Side::Inner => (&other_wall, &prep.wall),
    };
    let mut drawn =
        crate::analysis::profile::profile(outer, inner, PROFILE_ROWS, tol, MIN_INNER_SHARE);
    if !lids.is_empty() {
        let lid = prep
            .aligned
            .filter_triangles(|t| lids.iter().any(|r| r.contains(&t)));
        drawn.lid = lid_profile(&lid);
    }
    drawn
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
