//! Developing the bands onto the plane.
//!
//! [`frustum`] fits a conical frustum to a band and develops it exactly (Eqs. 2–5), [`seam`]
//! splits a band along the seam, [`unroll`] maps its triangles onto the development,
//! [`outline`] is the developed fragment's exact outline, [`distortion`] measures how true the
//! rollout is, and [`layout`] places the fragments without overlaps.

pub mod arc;
pub mod distortion;
pub mod frustum;
pub mod layout;
pub mod outline;
pub mod seam;
pub mod unroll;
