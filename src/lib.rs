//! potroll: unroll the decorations painted on 3D pottery into a flat, publishable drawing.
//!
//! The library is a pipeline of pure stages over plain data (see `README.md`):
//!
//! ```text
//! Mesh → axis → views → curve → cuts(ε) → segment → frustum → unroll → layout → bake → drawing
//! ```
//!
//! I/O lives in [`io`]; the CLI and the TUI both drive [`pipeline`].
#![forbid(unsafe_code)]

pub mod axis;
pub mod bake;
pub mod bench;
pub mod cli;
pub mod collection;
pub mod curve;
pub mod cuts;
pub mod distortion;
pub mod distortion_map;
pub mod drawing;
pub mod error;
pub mod export;
pub mod facets;
pub mod frustum;
pub mod handles;
pub mod io;
pub mod layout;
pub mod linework;
pub mod merge;
pub mod mesh;
pub mod outline;
pub mod overlay;
pub mod params;
pub mod pipeline;
pub mod profile;
pub mod report;

pub mod rounding;
pub mod seam;
pub mod segment;
pub mod session;
pub mod shape;
pub(crate) mod split;
pub mod synth;
pub mod tui;
pub mod unroll;
pub mod views;

pub use error::{Error, Result};

/// Support for the test suites (not part of the API).
#[doc(hidden)]
pub mod test_support {
    use std::io::Write;

    /// Says why a test is skipped, on the real standard error so that `cargo test` shows it
    /// even though it captures what tests print.
    pub fn skip(reason: &str) {
        let _ = writeln!(std::io::stderr(), "skipped: {reason}");
    }
}
