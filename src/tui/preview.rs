//! The layout preview: the SVG rasterised by resvg (off the UI thread) and drawn with
//! half-block cells (works in any terminal over ssh); Sixel / Kitty graphics as an option.
//!
//! OWNER: tui-view helper.

/// A rendered preview, RGBA8, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewImage {
    pub generation: u64,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}
