//! Reading the pot: the stages that run once per model, before any cut.
//!
//! [`axis`] finds the symmetry axis and stands the pot upright, [`shape`] tells odd shapes
//! apart, [`handles`] finds what stands off the surface of revolution, [`views`] renders the
//! four side views, [`curve`] turns them into the gradient curve (its row kernel in [`sobel`]), and [`profile`] measures the
//! wall's radius along the height (the section drawn on the sheet).

pub mod assembly;
pub mod axis;
pub mod curve;
pub mod handles;
pub mod lid;
pub mod profile;
pub mod shape;
pub mod sobel;
pub mod views;
