//! Stage 6: cut the aligned mesh by horizontal planes (the paper's Figure 6) and pick a wall.
//!
//! OWNER: segment helper.

use crate::mesh::Mesh;
use crate::params::Side;

/// Keeps the triangles of the wall `side` (input and output in local coordinates, z = height).
/// A triangle faces outward when its normal has a positive component along the radial
/// direction at its centroid, inward when negative. "Caps" — facets whose normal is within
/// `cap_angle_deg` of the axis (a flat foot's underside, a rim's top, a bowl's floor) — belong
/// to neither wall and are left out (document what you decide). If most of the area faces
/// inward by winding, the winding is taken as reversed (scans are not always consistent).
pub fn select_side(aligned: &Mesh, side: Side, cap_angle_deg: f64) -> Mesh {
    let _ = (aligned, side, cap_angle_deg);
    unimplemented!("segment helper")
}

/// Splits `aligned` (local coordinates) by the planes `z = h` for each `h` in `cuts`
/// (increasing) into `cuts.len() + 1` pieces, bottom first. Every crossed triangle is split
/// exactly into two or three pieces; new vertices on an edge are created once per edge so the
/// pieces on both sides share positions. Total area is preserved.
pub fn cut_by_planes(aligned: &Mesh, cuts: &[f64]) -> Vec<Mesh> {
    let _ = (aligned, cuts);
    unimplemented!("segment helper")
}
