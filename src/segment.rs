//! Stage 6: cut the aligned mesh by horizontal planes (the paper's Figure 6) and pick a wall.
//!
//! OWNER: segment helper.

use crate::mesh::Mesh;
use crate::params::Side;

/// Keeps the triangles of the wall `side`: for `Side::Outer` those whose normal points away
/// from the axis (positive radial component), for `Side::Inner` those facing it. Triangles
/// whose normal is (nearly) parallel to the axis — a flat base, a rim — are kept for `Outer`
/// when they face down (the foot) … (document the rule).
/// Input in local coordinates (z = height).
pub fn select_side(aligned: &Mesh, side: Side) -> Mesh {
    let _ = (aligned, side);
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
