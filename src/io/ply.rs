//! PLY loading (ascii and binary, vertex colours).
//!
//! OWNER: io helper.

use super::Loaded;
use crate::Result;
use std::path::Path;

/// Loads a PLY file.
pub fn load(path: &Path) -> Result<Loaded> {
    let _ = path;
    unimplemented!("io helper")
}
