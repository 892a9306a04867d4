//! Stage 8: unroll one segment onto its frustum's development.

use crate::distortion::{Distortion, KnownAreas, Measured, measure_all_known, summarize};
use crate::frustum::Frustum;
use crate::mesh::Mesh;
use crate::outline::Outline;
use crate::seam::{KnownAzimuths, split_at_seam_known};
use crate::segment::default_tolerance;
use glam::DVec2;
use rayon::prelude::*;

/// Vertices per job of the development (in parallel for large fragments).
const DEVELOP_MIN: usize = 8192;

/// One unrolled segment: its seam-split mesh and the plane position of every vertex.
#[derive(Clone, Debug)]
pub struct Fragment {
    /// Index of the segment (bottom = 0).
    pub index: usize,
    pub frustum: Frustum,
    /// Local coordinates; vertices on the seam are duplicated.
    pub mesh: Mesh,
    /// Plane position (model units, before layout) of each vertex of `mesh`.
    pub plane: Vec<DVec2>,
    pub outline: Outline,
    pub distortion: Distortion,
}

/// Splits `segment` at the seam and develops it onto `frustum`. The development reads
/// correctly as seen from outside the pot; `inside` mirrors it (X → −X) so that a wall seen
/// from inside — a bowl's painted interior — reads correctly too. The outline is symmetric
/// about X = 0, so it is the same either way.
pub fn unroll(
    index: usize,
    segment: &Mesh,
    frustum: &Frustum,
    seam_rad: f64,
    inside: bool,
) -> Fragment {
    unroll_measured(index, segment, frustum, seam_rad, inside).0
}

/// [`unroll`], also returning the distortion measurements of the fragment's triangles, so
/// that the distortion of several fragments together can be summed without measuring again
/// ([`crate::distortion::summarize`] of their concatenation).
pub fn unroll_measured(
    index: usize,
    segment: &Mesh,
    frustum: &Frustum,
    seam_rad: f64,
    inside: bool,
) -> (Fragment, Measured) {
    unroll_measured_known(index, segment, frustum, seam_rad, inside, true, None, None)
}

/// [`unroll_measured`], measuring the corner-angle error only when `angles` (see
/// [`crate::distortion::measure_all_with`]; without it `angle_error_deg` is NaN), with the
/// natural azimuths of the vertices `known` has (see [`crate::seam::split_at_seam_known`]):
/// the same fragment bit for bit as without them, fewer `atan2`s; and with the 3D areas of
/// the triangles `areas` has (its `origin` one per triangle of `segment`, see
/// [`crate::distortion::KnownAreas`]): the same measurements bit for bit, fewer products.
#[allow(clippy::too_many_arguments)]
pub fn unroll_measured_known(
    index: usize,
    segment: &Mesh,
    frustum: &Frustum,
    seam_rad: f64,
    inside: bool,
    angles: bool,
    known: Option<KnownAzimuths>,
    areas: Option<KnownAreas>,
) -> (Fragment, Measured) {
    let split = split_at_seam_known(segment, seam_rad, default_tolerance(segment), known);
    let plane: Vec<DVec2> = split
        .mesh
        .positions
        .par_iter()
        .with_min_len(DEVELOP_MIN)
        .zip(&split.phi)
        .map(|(p, &phi)| {
            let q = frustum.develop(phi, p.z, p.truncate().length());
            if inside { DVec2::new(-q.x, q.y) } else { q }
        })
        .collect();
    // The seam split's triangles that are the segment's, traced back to `areas`' mesh.
    let areas = areas.filter(|a| a.origin.len() == segment.triangles.len());
    let origin: Vec<u32> = match areas {
        Some(a) => split
            .origin
            .iter()
            .map(|&t| a.origin.get(t as usize).copied().unwrap_or(u32::MAX))
            .collect(),
        None => Vec::new(),
    };
    let known_areas = areas.map(|a| KnownAreas {
        origin: &origin,
        area3: a.area3,
    });
    let measured = measure_all_known(
        &split.mesh.positions,
        &plane,
        &split.mesh.triangles,
        angles,
        known_areas,
    );
    let distortion = summarize(&measured);
    let fragment = Fragment {
        index,
        frustum: *frustum,
        outline: frustum.outline(),
        mesh: split.mesh,
        plane,
        distortion,
    };
    (fragment, measured)
}
