//! Stage 2: the rotational symmetry axis, and the aligned frame built on it.
//!
//! OWNER: axis helper. Replace this header with the method's documentation.

use crate::mesh::Mesh;
use glam::DVec3;

/// The right-handed frame of METHOD.md: axis `a` (pointing to the mouth) through `origin`,
/// seam direction `u ⊥ a`, `w = a × u`. Local coordinates are `(x, y, z) = ((P−c)·u, (P−c)·w,
/// (P−c)·a)`: z is the height `h`, and the azimuth is `φ = atan2(y, x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub origin: DVec3,
    pub axis: DVec3,
    pub u: DVec3,
    pub w: DVec3,
}

impl Frame {
    /// A frame on axis `(origin, axis)` whose seam direction `u` is the input's +z projected
    /// off the axis (the paper's vertical cut), or +x when the axis is along z, rotated by
    /// `seam_rad` about the axis.
    pub fn new(origin: DVec3, axis: DVec3, seam_rad: f64) -> Frame {
        let a = axis.normalize();
        let mut u0 = DVec3::Z - a * a.z;
        if u0.length() < 1e-6 {
            u0 = DVec3::X - a * a.x;
        }
        let u0 = u0.normalize();
        let w0 = a.cross(u0);
        let (s, c) = seam_rad.sin_cos();
        let u = u0 * c + w0 * s;
        Frame {
            origin,
            axis: a,
            u,
            w: a.cross(u),
        }
    }

    /// Input coordinates → local `(x, y, h)`.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        let d = p - self.origin;
        DVec3::new(d.dot(self.u), d.dot(self.w), d.dot(self.axis))
    }

    /// Local `(x, y, h)` → input coordinates.
    pub fn to_world(&self, l: DVec3) -> DVec3 {
        self.origin + self.u * l.x + self.w * l.y + self.axis * l.z
    }
}

/// The result of axis estimation, in input coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisEstimate {
    /// A point on the axis.
    pub origin: DVec3,
    /// Unit direction, pointing from the foot to the mouth by the documented rule.
    pub direction: DVec3,
    /// Rotational-symmetry residual: RMS radial deviation from the per-height mean radius,
    /// over the mean radius (0 for an exact surface of revolution).
    pub residual: f64,
    /// Human-readable notes (which end was taken as the mouth and why, warnings).
    pub notes: Vec<String>,
}

/// Tunables of the axis estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisParams {
    /// Number of height slices used by the radius-spread objective.
    pub slices: usize,
    /// Stop refining when the direction changes by less than this (radians).
    pub angle_tol: f64,
}

impl Default for AxisParams {
    fn default() -> Self {
        AxisParams {
            slices: 64,
            angle_tol: 1e-6,
        }
    }
}

/// Estimates the symmetry axis of `mesh` from its geometry alone. `None` when the mesh has no
/// area.
pub fn estimate_axis(mesh: &Mesh, params: &AxisParams) -> Option<AxisEstimate> {
    let _ = (mesh, params);
    unimplemented!("axis helper")
}
