//! Reading models: OBJ (+MTL), glTF/GLB and PLY, their textures and objects, checked and
//! estimated for memory before they are read whole.

pub mod gltf;
pub mod memory;
pub mod obj;
mod obj_par;
pub mod objects;
pub mod ply;
pub mod texture;
pub mod validate;

use crate::mesh::Mesh;
use crate::{Error, Result};
use std::path::Path;

pub use objects::{
    ALL, LeftOut, ObjectInfo, ObjectsUsed, list_objects, object_roles, roles_and_ranking,
    select_objects, vessels,
};

/// A loaded model: the mesh in input coordinates plus non-fatal warnings
/// (missing textures, ignored maps, …).
#[derive(Clone, Debug, Default)]
pub struct Loaded {
    /// Every object of the file merged into one mesh, in input coordinates.
    pub mesh: Mesh,
    /// What the loader passed over or worked around, in the order met.
    pub warnings: Vec<crate::Warning>,
    /// The length unit the format itself defines, if any (glTF: metres).
    pub units: Option<crate::params::Units>,
    /// Every file the loader read: the model, then its side files (MTL libraries, external
    /// buffers, textures) in the order met, each once. No output may be written over them.
    pub sources: Vec<std::path::PathBuf>,
    /// Which objects of the file the mesh holds and which were left out
    /// ([`select_objects`]); empty straight from the loader.
    pub objects: ObjectsUsed,
}

/// One named object of a model file: the triangles `mesh.triangles[triangles]` of the
/// [`Loaded`] mesh it came with ([`load_model_objects`]). A file's objects are listed in file
/// order, each a contiguous run of triangles, with unique names (glTF nodes with a mesh, OBJ
/// `o`/`g` models, a PLY file as a whole). An empty list means one object: the whole mesh.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Object {
    /// The object's name, unique in the file.
    pub name: String,
    /// Its triangles: indices into the mesh's `triangles`.
    pub triangles: std::ops::Range<usize>,
}

/// Loads an OBJ (+MTL), glTF/GLB or PLY model, by extension (case-insensitive).
/// Every object of the file is in the mesh; see [`load_model_objects`] to tell them apart.
pub fn load_model(path: &Path) -> Result<Loaded> {
    load_model_objects(path).map(|(loaded, _)| loaded)
}

/// [`load_model`], plus the objects of the file (empty ones dropped, names made unique);
/// [`select_objects`] keeps some of them.
/// Refuses a model that would need more than [`memory::DEFAULT_MAX_MEMORY`].
pub fn load_model_objects(path: &Path) -> Result<(Loaded, Vec<Object>)> {
    load_model_objects_within(path, memory::DEFAULT_MAX_MEMORY)
}

/// [`load_model_objects`], refusing ([`Error::TooLarge`]) before reading it whole a model
/// whose estimated memory ([`memory::estimate`]) exceeds `max_memory` bytes.
pub fn load_model_objects_within(path: &Path, max_memory: u64) -> Result<(Loaded, Vec<Object>)> {
    preflight(path, max_memory)?;
    let load = format_of(path)?;
    // OBJ text is read by pieces as it is parsed (see `obj::load_objects`).
    let is_obj = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    let (loaded, mut objects) = if is_obj {
        obj::load_objects(path)?
    } else {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        load(path, &bytes)?
    };
    objects::tidy(&mut objects);
    Ok((with_model_source(path, loaded), objects))
}

/// The checks that need no parsing: `path` is a file (not a folder, not missing) of a
/// format potroll reads, within `max_memory` bytes by its estimate. Cheap enough to run
/// before the TUI takes over the terminal.
pub fn preflight(path: &Path, max_memory: u64) -> Result<()> {
    check_model_file(path)?;
    format_of(path)?;
    memory::check(path, max_memory)
}

/// `path` names a regular file: not missing, not a folder, and not a pipe, device or socket.
/// Those are refused rather than read: opening a pipe nobody writes to waits for ever, and
/// `<(gunzip -c pot.obj.gz)` has no extension to tell the format by, no size for the memory
/// check and no folder for the MTL and textures. Looks at the file's metadata only.
pub fn check_model_file(path: &Path) -> Result<()> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::bad_model(path, "is a folder, not a model file"));
    }
    if meta.is_file() {
        return Ok(());
    }
    Err(Error::NotRegularFile {
        path: path.to_path_buf(),
        what: not_regular(&meta.file_type()),
    })
}

/// What a file that is neither a regular file nor a folder is, in a few words.
#[cfg(unix)]
fn not_regular(t: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_fifo() {
        "a pipe"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else {
        "a special file"
    }
}

#[cfg(not(unix))]
fn not_regular(_: &std::fs::FileType) -> &'static str {
    "a special file"
}

/// The loader of a model format, by extension.
type LoadFn = fn(&Path, &[u8]) -> Result<(Loaded, Vec<Object>)>;

fn format_of(path: &Path) -> Result<LoadFn> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("obj") => Ok(obj::from_bytes),
        Some("gltf") | Some("glb") => Ok(gltf::from_bytes),
        Some("ply") => Ok(ply::from_bytes),
        _ => Err(Error::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Loads a model from its content `bytes`, by the extension of `path` (which also names the
/// file in messages and gives the folder side files such as textures are looked up in).
/// The objects are tidied as by [`load_model_objects`]. This is the entry point of the
/// fuzz targets.
pub fn load_model_bytes(path: &Path, bytes: &[u8]) -> Result<(Loaded, Vec<Object>)> {
    let (loaded, mut objects) = format_of(path)?(path, bytes)?;
    objects::tidy(&mut objects);
    Ok((with_model_source(path, loaded), objects))
}

/// `loaded` with the model file itself first among its sources, every source by its
/// resolved path (absolute, links and `..` resolved, when the file system says so), and a
/// warning naming each side file read from outside the model's folder (and its subfolders):
/// whoever publishes the drawing should know what went into it.
fn with_model_source(path: &Path, mut loaded: Loaded) -> Loaded {
    let resolved = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let model = resolved(path);
    let mut sources = vec![model.clone()];
    for s in loaded.sources.iter().map(|s| resolved(s)) {
        if !sources.contains(&s) {
            sources.push(s);
        }
    }
    if let Some(folder) = model.parent() {
        for s in sources.iter().skip(1).filter(|s| !s.starts_with(folder)) {
            loaded.warnings.push(crate::Warning::OutsideFolder {
                file: s.clone(),
                folder: folder.to_path_buf(),
            });
        }
    }
    loaded.sources = sources;
    loaded
}
