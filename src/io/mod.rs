//! I/O at the edges: model loaders in, drawing writers out. Nothing else touches files.

pub mod atomic;
pub mod gltf;
pub mod obj;
pub mod obj_out;
pub mod ply;
pub mod png;
pub mod svg;
pub mod texture;
pub mod validate;

use crate::mesh::Mesh;
use crate::{Error, Result};
use std::path::Path;

/// A loaded model: the mesh in input coordinates plus non-fatal warnings
/// (missing textures, ignored maps, …).
#[derive(Clone, Debug, Default)]
pub struct Loaded {
    pub mesh: Mesh,
    pub warnings: Vec<String>,
    /// The length unit the format itself defines, if any (glTF: metres).
    pub units: Option<crate::params::Units>,
}

/// Loads an OBJ (+MTL), glTF/GLB or PLY model, by extension (case-insensitive).
pub fn load_model(path: &Path) -> Result<Loaded> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if path.is_dir() {
        return Err(Error::bad_model(path, "is a folder, not a model file"));
    }
    match ext.as_deref() {
        Some("obj") => obj::load(path),
        Some("gltf") | Some("glb") => gltf::load(path),
        Some("ply") => ply::load(path),
        _ => Err(Error::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}
