//! Stage 3: four orthographic side views of the aligned pot (software rasteriser).
//!
//! OWNER: views/curve helper. Replace this header with the method's documentation.

use crate::mesh::Mesh;

/// One orthographic side view: colour, luminance and the silhouette mask.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// Azimuth of the viewing direction's camera position (0, 90, 180, 270 degrees).
    pub azimuth_deg: f64,
    pub width: u32,
    pub height: u32,
    /// RGBA8, row 0 at the TOP of the image (highest h).
    pub rgba: Vec<u8>,
    /// True where a pot triangle covers the pixel.
    pub mask: Vec<bool>,
}

/// The four views plus the mapping from image rows to heights.
#[derive(Clone, Debug, PartialEq)]
pub struct SideViews {
    pub views: Vec<View>,
    /// Height `h` (local z) of the centre of image row `height-1` (the bottom row).
    pub h_bottom: f64,
    /// Model units per pixel (same horizontally and vertically).
    pub px_size: f64,
}

impl SideViews {
    /// Height at the centre of image row `row` (row 0 = top).
    pub fn row_height(&self, row: usize) -> f64 {
        let h = self.views.first().map_or(0, |v| v.height as usize);
        self.h_bottom + (h - 1 - row) as f64 * self.px_size
    }
}

/// Renders the aligned mesh (local coordinates, z up) from azimuths 0°, 90°, 180°, 270°,
/// z-buffered and coloured by [`Mesh::color_at`]; `view_px` is the image height in pixels.
pub fn render_side_views(aligned: &Mesh, view_px: u32) -> SideViews {
    let _ = (aligned, view_px);
    unimplemented!("views helper")
}
