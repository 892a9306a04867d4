//! Stage 7: fitting a conical frustum to a segment, and its exact development (Eqs. 2–5).
//!
//! OWNER: frustum helper.

use crate::mesh::Mesh;
use crate::outline::Outline;
use crate::params::FitKind;
use glam::DVec2;
use serde::Serialize;

/// A conical frustum given by its generator segment in the `(h, r)` half-plane:
/// from `bottom = (h, r)` to `top = (h, r)` with `top.x >= bottom.x`. Covers cylinders
/// (equal r), cones narrowing either way, and flat rings/discs (equal h).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Frustum {
    pub bottom: DVec2,
    pub top: DVec2,
}

/// Fits the frustum of `segment` (local coordinates) over heights `[h0, h1]`.
/// `cylinder` forces equal radii (the Figure 10 baselines). `None` when the segment has no area.
pub fn fit(segment: &Mesh, h0: f64, h1: f64, kind: FitKind, cylinder: bool) -> Option<Frustum> {
    let _ = (segment, h0, h1, kind, cylinder);
    unimplemented!("frustum helper")
}

impl Frustum {
    /// Developed plane position (model units) of a point at azimuth `phi` (from the seam,
    /// 0..2π), height `h` and radius `r`. φ = π maps to X = 0; the midpoint of the bottom arc
    /// lands at Y = bottom.x. Not mirrored as seen from outside the pot.
    pub fn develop(&self, phi: f64, h: f64, r: f64) -> DVec2 {
        let _ = (phi, h, r);
        unimplemented!("frustum helper")
    }

    /// The developed outline of the frustum band.
    pub fn outline(&self) -> Outline {
        unimplemented!("frustum helper")
    }

    /// Angle of the developed sector in radians (2π·sin α; 0 for a cylinder).
    pub fn sector_angle(&self) -> f64 {
        unimplemented!("frustum helper")
    }
}
