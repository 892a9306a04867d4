//! OBJ + MTL loading (tobj, triangulated; `map_Kd` textures relative to the MTL).
//!
//! OWNER: io helper.

use super::Loaded;
use crate::Result;
use std::path::Path;

/// Loads an OBJ file.
pub fn load(path: &Path) -> Result<Loaded> {
    let _ = path;
    unimplemented!("io helper")
}
