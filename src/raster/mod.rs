//! The rollout's pixels: [`bake`] rasterises each fragment's decoration into its outline and
//! [`linework`] traces the baked ink into vector line art; `paint` holds what both rasterisers
//! (the bake and the side views) share: the pixel coverage rule and the texel map of a
//! textured triangle.

pub mod bake;
pub mod linework;
pub(crate) mod paint;
