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
//! `potroll` binary) both drive it. The whole run, as `potroll unroll` makes it:
//!
//! ```
//! use potroll::params::Params;
//! use potroll::{io, pipeline};
//! # fn main() -> potroll::Result<()> {
//! let model = std::path::Path::new("samples/vase.obj");
//! let params = Params::default();
//! // Load; of a file with several objects, keep the vessel's (here there is one).
//! let (loaded, objects) = io::load_model_objects(model)?;
//! let (loaded, _note) = io::select_objects(loaded, &objects, &params.objects, model)?;
//! // The axis, the side views and the gradient curve: once per model.
//! let prep = pipeline::prepare(model, loaded, &params)?;
//! // The cuts, then the fragments developed and laid out.
//! let seg = pipeline::segment(&prep, &params)?;
//! let unrolled = pipeline::unroll_all(&prep, &seg, &params);
//! assert_eq!(unrolled.fragments.len(), seg.segments.len());
//! assert!(unrolled.distortion.l2 < 1.01);
//! // The drawing and the files: SVG, PNG preview, JSON report, flattened OBJ.
//! let dir = std::env::temp_dir().join(format!("potroll-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).map_err(|e| potroll::Error::io(&dir, e))?;
//! let timings = pipeline::Timings::default();
//! let (outputs, _warnings) =
//!     io::output::export::export(&prep, &seg, &unrolled, &params, &dir, "vase", timings)?;
//! assert!(outputs.all().iter().all(|p| p.exists()));
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok(())
//! # }
//! ```
#![forbid(unsafe_code)]
// Every public item is documented, the stage modules' too.
#![warn(missing_docs)]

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
