//! Splitting a segment along the seam half-plane so that no triangle spans it.
//!
//! OWNER: segment helper.

use crate::mesh::Mesh;

/// A segment split at the seam, with one azimuth per vertex.
#[derive(Clone, Debug)]
pub struct SeamSplit {
    /// Local coordinates (z = height). Vertices on the seam are duplicated: one copy for the
    /// triangles on the φ≈0 side, one for the φ≈2π side.
    pub mesh: Mesh,
    /// Azimuth of each vertex measured from the seam, in `[0, 2π]`; within one triangle the
    /// spread is below π.
    pub phi: Vec<f64>,
}

/// Splits every triangle of `segment` (local coordinates) that straddles the half-plane at
/// azimuth `seam_rad` (measured from local +x toward +y), and assigns each vertex its azimuth
/// from the seam. Vertices on the axis (r ≈ 0) take the azimuth of the opposite edge midpoint.
pub fn split_at_seam(segment: &Mesh, seam_rad: f64) -> SeamSplit {
    let _ = (segment, seam_rad);
    unimplemented!("segment helper")
}
