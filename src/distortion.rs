//! The distortion of a rollout after Sander et al. 2001 (L2 and L∞ stretch), plus area and
//! angle errors.
//!
//! OWNER: frustum helper.

use glam::{DVec2, DVec3};
use serde::Serialize;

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

/// Distortion of the map taking `plane[i]` to `space[i]` over `triangles`.
pub fn distortion(space: &[DVec3], plane: &[DVec2], triangles: &[[u32; 3]]) -> Distortion {
    let _ = (space, plane, triangles);
    unimplemented!("frustum helper")
}
