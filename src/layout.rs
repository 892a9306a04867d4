//! Stage 10: place the fragments bottom-up without overlaps, centred on one vertical axis.
//!
//! OWNER: layout/bake/drawing helper.

use crate::outline::Outline;
use glam::DVec2;

/// Offsets (model units) to add to each fragment's plane coordinates, bottom fragment first.
/// The bottom fragment stays where it is horizontally centred at X = 0; each one above starts
/// touching the one below at the midpoint of their shared arc and moves up until its outline
/// intersects no placed outline, then `gap` further. `tol` bounds the sampling of outlines.
pub fn layout(outlines: &[Outline], gap: f64, tol: f64) -> Vec<DVec2> {
    let _ = (outlines, gap, tol);
    unimplemented!("layout helper")
}
