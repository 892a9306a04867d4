//! Stage 11: rasterise each fragment's decoration into its 2D outline.
//!
//! OWNER: layout/bake/drawing helper.

use crate::unroll::Fragment;
use glam::DVec2;

/// A baked fragment raster: RGBA8, row 0 at the top (highest Y), transparent outside.
#[derive(Clone, Debug, PartialEq)]
pub struct Baked {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// Plane position (model units, before layout) of the image's top-left corner.
    pub top_left: DVec2,
    /// Model units per pixel.
    pub px_size: f64,
}

/// Bakes `fragment` at `px_size` model units per pixel: every pixel centre inside a triangle
/// of the fragment (and inside its outline) gets the surface colour there (bilinear texture
/// sampling through [`crate::mesh::Mesh::color_at`]); pixels outside are transparent.
pub fn bake(fragment: &Fragment, px_size: f64) -> Baked {
    let _ = (fragment, px_size);
    unimplemented!("bake helper")
}

/// The texture's own density on the pot: model units per texel, area-weighted median over
/// the triangles of `fragments` (None when there is no texture).
pub fn texel_size(fragments: &[Fragment]) -> Option<f64> {
    let _ = fragments;
    unimplemented!("bake helper")
}
