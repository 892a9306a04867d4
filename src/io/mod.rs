//! I/O at the edges: model loaders in, drawing writers out. Nothing else touches files.

pub mod atomic;
pub mod gltf;
pub mod obj;
pub mod obj_out;
pub mod objects;
pub mod pdf;
pub mod ply;
pub mod png;
pub mod svg;
pub mod texture;
pub mod validate;

use crate::mesh::Mesh;
use crate::{Error, Result};
use std::path::Path;

pub use objects::{ObjectInfo, list_objects, select_object};

/// A loaded model: the mesh in input coordinates plus non-fatal warnings
/// (missing textures, ignored maps, …).
#[derive(Clone, Debug, Default)]
pub struct Loaded {
    pub mesh: Mesh,
    pub warnings: Vec<String>,
    /// The length unit the format itself defines, if any (glTF: metres).
    pub units: Option<crate::params::Units>,
}

/// One named object of a model file: the triangles `mesh.triangles[triangles]` of the
/// [`Loaded`] mesh it came with ([`load_model_objects`]). A file's objects are listed in file
/// order, each a contiguous run of triangles, with unique names (glTF nodes with a mesh, OBJ
/// `o`/`g` models, a PLY file as a whole). An empty list means one object: the whole mesh.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Object {
    pub name: String,
    pub triangles: std::ops::Range<usize>,
}

/// Loads an OBJ (+MTL), glTF/GLB or PLY model, by extension (case-insensitive).
/// Every object of the file is in the mesh; see [`load_model_objects`] to tell them apart.
pub fn load_model(path: &Path) -> Result<Loaded> {
    load_model_objects(path).map(|(loaded, _)| loaded)
}

/// [`load_model`], plus the objects of the file (empty ones dropped, names made unique);
/// [`select_object`] keeps one of them.
pub fn load_model_objects(path: &Path) -> Result<(Loaded, Vec<Object>)> {
    let (loaded, mut objects) = load_any(path)?;
    objects::tidy(&mut objects);
    Ok((loaded, objects))
}

fn load_any(path: &Path) -> Result<(Loaded, Vec<Object>)> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if path.is_dir() {
        return Err(Error::bad_model(path, "is a folder, not a model file"));
    }
    match ext.as_deref() {
        Some("obj") => obj::load_objects(path),
        Some("gltf") | Some("glb") => gltf::load_objects(path),
        Some("ply") => ply::load_objects(path),
        _ => Err(Error::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}
