//! The outline of a developed fragment (annular sector or rectangle) and its geometry:
//! sampling as a polygon, bounds, containment.
//!
//! OWNER: layout/bake helper.

use glam::DVec2;
use serde::Serialize;

/// The outline of a developed frustum in the plane (model units, before layout).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Outline {
    /// Annular sector centred on `apex`, radii `rho_min..rho_max`, spanning `theta` radians
    /// symmetric about the vertical through the apex; the band lies below the apex when
    /// `apex_above` (narrowing upward), above it otherwise.
    Sector {
        apex: DVec2,
        rho_min: f64,
        rho_max: f64,
        theta: f64,
        apex_above: bool,
    },
    /// Axis-aligned rectangle (a cylinder's development).
    Rect { min: DVec2, max: DVec2 },
}

impl Outline {
    /// A closed polygon (counter-clockwise, no repeated end point) within `tol` of the outline.
    pub fn polygon(&self, tol: f64) -> Vec<DVec2> {
        let _ = tol;
        unimplemented!("layout helper")
    }

    /// Bounding box `(min, max)`.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        unimplemented!("layout helper")
    }

    /// Is `p` inside (or on) the outline?
    pub fn contains(&self, p: DVec2) -> bool {
        let _ = p;
        unimplemented!("layout helper")
    }

    /// The outline moved by `offset`.
    pub fn translated(&self, offset: DVec2) -> Outline {
        let _ = offset;
        unimplemented!("layout helper")
    }
}
