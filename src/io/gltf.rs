//! glTF 2.0 (.gltf, .glb) loading: embedded and external images, base-colour texture, node transforms, primitives merged in world space.
//!
//! OWNER: io helper.

use super::Loaded;
use crate::Result;
use std::path::Path;

/// Loads a .gltf or .glb file.
pub fn load(path: &Path) -> Result<Loaded> {
    let _ = path;
    unimplemented!("io helper")
}
