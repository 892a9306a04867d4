//! Cutting the pot into bands: where to cut and how.
//!
//! [`threshold`] finds the cut heights on the gradient curve (Eq. 1) and the automatic ε;
//! [`fidelity`] chooses them instead by the decoration and the geometry together (the
//! default); [`merge`] merges neighbouring segments by hand or by Eq. 6; [`planes`] cuts the aligned
//! mesh by horizontal planes and picks the wall; [`facets`] finds the facets a band's frustum
//! cannot carry; [`recut`] sums the raw pieces' moments for Eq. 6 and cuts the wall once at
//! the final cuts; `split` splits triangles along a scalar field's zero set (shared with the
//! seam).

pub mod facets;
pub mod fidelity;
pub mod merge;
pub mod planes;
pub mod recut;
pub(crate) mod split;
pub mod threshold;
