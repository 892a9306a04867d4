//! The SVG writer: a [`crate::drawing::Drawing`] to an SVG document (layers for Inkscape).
//!
//! OWNER: drawing/svg helper.

use crate::drawing::Drawing;

/// The SVG document for `drawing`, as a string.
pub fn to_svg(drawing: &Drawing) -> String {
    let _ = drawing;
    unimplemented!("svg helper")
}
