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
pub mod fidelity;
pub mod frustum;
pub mod handles;
pub mod hashing;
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

    /// A binary glTF (GLB) of the JSON document `doc` and the buffer `bin`: the 12-byte
    /// header, then the JSON chunk padded with spaces and the BIN chunk padded with zeros to
    /// 4 bytes.
    pub fn glb(doc: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
        let mut js = doc.to_string().into_bytes();
        while !js.len().is_multiple_of(4) {
            js.push(b' ');
        }
        let mut bin = bin.to_vec();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + js.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }
}
