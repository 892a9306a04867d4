//! potroll: unroll the decorations painted on 3D pottery into a flat, publishable drawing.
//!
//! The library is a pipeline of pure stages over plain data, grouped by what they do:
//!
//! ```text
//! io::input → analysis (axis, views, curve) → segment (cuts, planes, merge)
//!           → develop (frustum, seam, unroll, layout) → raster (bake, line art)
//!           → drawing (sheet) → io::output (SVG, PNG, PDF, OBJ, JSON)
//! ```
//!
//! [`pipeline`] strings the stages together; the command line and the terminal UI (the
//! `potroll` binary) both drive it.
#![forbid(unsafe_code)]

pub mod analysis;
pub mod develop;
pub mod drawing;
pub mod error;
pub mod io;
pub mod mesh;
pub mod params;
pub mod pipeline;
pub mod raster;
pub mod segment;
pub mod util;

pub use error::{Error, Result, Warning};
