//! The PNG preview: the SVG rasterised by resvg.
//!
//! OWNER: drawing/svg helper.

use crate::Result;

/// Rasterises `svg` to PNG bytes `width_px` wide (height by aspect ratio).
pub fn svg_to_png(svg: &str, width_px: u32) -> Result<Vec<u8>> {
    let _ = (svg, width_px);
    unimplemented!("png helper")
}
