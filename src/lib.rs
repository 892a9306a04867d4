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
// The façade (this root, `pipeline`, `params`, `error` and `io`) documents every public item;
// the stage modules document their items where a reader needs it, not yet each field.
#![warn(missing_docs)]

#[allow(missing_docs)]
pub mod analysis;
#[allow(missing_docs)]
pub mod develop;
#[allow(missing_docs)]
pub mod drawing;
pub mod error;
pub mod io;
#[allow(missing_docs)]
pub mod mesh;
pub mod params;
pub mod pipeline;
#[allow(missing_docs)]
pub mod raster;
#[allow(missing_docs)]
pub mod segment;
#[allow(missing_docs)]
pub mod util;

pub use error::{Error, Result, Warning};
