//! The one error type of the library, and its one warning type.

use crate::params::Units;
use std::path::PathBuf;

/// Everything that can go wrong in potroll's core and I/O.
///
/// Every message names the file (when there is one) and what is wrong, in one line.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written (missing, permission, disk full, …); the reason
    /// is phrased by [`io_message`].
    #[error("{path}: {}", io_message(source))]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A model file exists but its content is not a valid model of the format its extension says.
    #[error("{path}: {message}")]
    BadModel { path: PathBuf, message: String },
    /// The model's extension is not one potroll reads.
    #[error("{path}: unsupported model format (expected .obj, .gltf, .glb or .ply)")]
    UnsupportedFormat { path: PathBuf },
    /// The mesh holds nothing potroll can unroll (no triangles, no area, no height, …).
    #[error("{path}: {message}")]
    Degenerate { path: PathBuf, message: String },
    /// An image (texture) could not be decoded or encoded.
    #[error("{path}: {message}")]
    Image { path: PathBuf, message: String },
    /// A parameter of the run ([`crate::params::Params`]) is outside the range where it makes
    /// sense.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
    /// An argument of a call is not one that makes sense (slices of different lengths, a
    /// scale of 0, …): `name` says which.
    #[error("invalid parameter {name}: {message}")]
    Argument { name: &'static str, message: String },
    /// The input would need more memory than the limit allows (estimated from its size and
    /// header before loading; see `io::memory`).
    #[error(
        "{path}: would need about {} of memory (estimated from its size and header), more than the memory limit of {}; raise the limit or decimate the mesh",
        crate::io::input::memory::human(*need),
        crate::io::input::memory::human(*limit)
    )]
    TooLarge {
        path: PathBuf,
        need: u64,
        limit: u64,
    },
    /// An output would be written over a file the run read (the model, its material library,
    /// a buffer or a texture): refused before anything is written.
    #[error(
        "{path}: is {}; potroll never writes over its input (choose another output folder)",
        if path == input { "a file this run reads".to_string() } else { format!("the same file as {}, which this run reads", input.display()) }
    )]
    OverwritesInput { path: PathBuf, input: PathBuf },
    /// The model is a pipe, a device or a socket, not a regular file: it could not be sized for
    /// the memory check, read in pieces, nor have its side files (MTL, textures) beside it.
    #[error("{path}: {what}, not a model file; save it to a .obj, .gltf, .glb or .ply file first")]
    NotRegularFile { path: PathBuf, what: &'static str },
    /// The output folder is not a folder (a regular file, say).
    #[error("{path}: is not a folder; give an output folder")]
    NotAFolder { path: PathBuf },
    /// Some models of a collection failed (each was reported as it failed; the summary lists
    /// them).
    #[error("{failed} of {total} models failed (see {})", summary.display())]
    CollectionFailed {
        failed: usize,
        total: usize,
        summary: PathBuf,
    },
    /// Writing an output (SVG, PNG, JSON, OBJ) failed for a reason other than I/O.
    #[error("{path}: {message}")]
    Output { path: PathBuf, message: String },
}

impl Error {
    /// Shorthand for an [`Error::Io`] on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// Shorthand for an [`Error::BadModel`] on `path`.
    pub fn bad_model(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::BadModel {
            path: path.into(),
            message: message.into(),
        }
    }
}

/// The reason of an I/O error as every message of potroll words it: lower-case and without
/// the OS's error number ("no such file", not "No such file or directory (os error 2)").
pub fn io_message(e: &std::io::Error) -> String {
    use std::io::ErrorKind as K;
    let known = match e.kind() {
        K::NotFound => "no such file",
        K::PermissionDenied => "permission denied",
        K::AlreadyExists => "already exists",
        K::IsADirectory => "is a folder",
        K::NotADirectory => "a part of the path is not a folder",
        K::StorageFull => "no space left on the device",
        K::ReadOnlyFilesystem => "read-only file system",
        K::QuotaExceeded => "disk quota exceeded",
        K::FileTooLarge => "file too large",
        K::DirectoryNotEmpty => "folder not empty",
        K::InvalidFilename => "file name too long or invalid",
        K::UnexpectedEof => "ends too early",
        _ => "",
    };
    if !known.is_empty() {
        return known.into();
    }
    // Anything else: the OS's text, without its number, starting lower-case.
    let text = e.to_string();
    let text = match text.rfind(" (os error ") {
        Some(i) if text.ends_with(')') => &text[..i],
        _ => &text,
    };
    let mut chars = text.chars();
    match chars.next() {
        // An acronym ("IO", "EOF") keeps its case.
        Some(c) if !chars.clone().next().is_some_and(char::is_uppercase) => {
            c.to_lowercase().chain(chars).collect()
        }
        _ => text.to_string(),
    }
}

/// A non-fatal finding of a load or a run: the model is used anyway, in the way the message
/// says. [`Display`](std::fmt::Display) gives the one line the command line prints after
/// "warning: ", the TUI shows on its message line and the report keeps in `warnings`.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// A texture larger than the loader's limit was scaled down to `to` (width, height) px;
    /// `source` names it.
    TextureDownscaled {
        source: String,
        width: u32,
        height: u32,
        to: (u32, u32),
    },
    /// glTF: a primitive of points or lines was skipped; `mode` is glTF's name of its mode.
    NotTriangles { mode: String },
    /// glTF: a primitive without a POSITION attribute was skipped.
    NoPositions,
    /// glTF: the triangle list's index count is not a multiple of 3; the `count` indices left
    /// over are ignored.
    TrailingIndices { count: usize },
    /// glTF: a textured primitive lacks the texture-coordinate set its material names.
    NoTexcoordSet { set: u32 },
    /// glTF: a material's base-colour image (`image`, its index) could not be decoded
    /// (`reason`); the material's base colour is used.
    BaseColourImage {
        material: String,
        image: usize,
        reason: String,
    },
    /// A side file (material library, buffer, texture) was read from outside the model's
    /// folder: it is part of the drawing too.
    OutsideFolder { file: PathBuf, folder: PathBuf },
    /// OBJ: only `coloured` of the `vertices` carry a colour, so none is used.
    PartialVertexColours { coloured: u64, vertices: u64 },
    /// OBJ: a `mtllib` names a file that is not next to the model.
    MaterialLibraryNotFound { name: String },
    /// OBJ: a material library was found but could not be read (`reason`, as
    /// [`io_message`] words it).
    MaterialLibraryUnreadable { file: PathBuf, reason: String },
    /// OBJ: a material's texture `name` is not in its folder `dir`; the material's colour is
    /// used.
    TextureNotFound {
        material: String,
        name: String,
        dir: PathBuf,
    },
    /// OBJ: a material's texture could not be read or decoded (`reason`); the material's
    /// colour is used.
    TextureUnreadable { material: String, reason: String },
    /// OBJ: a map potroll does not use (`key`: bump, normal, …) names a missing file.
    UnusedMapMissing {
        material: String,
        key: String,
        name: String,
    },
    /// OBJ: the faces of a textured material have no texture coordinates.
    NoFaceTexcoords,
    /// PLY: a texture named in the header could not be read or decoded (`reason`); vertex
    /// colours or grey are used.
    PlyTextureUnreadable { reason: String },
    /// PLY: `count` faces with fewer than 3 vertices were ignored.
    ShortFaces { count: usize },
    /// PLY: a face's `texnumber` names no texture, so every face uses the first.
    TexnumberOutOfRange,
    /// PLY: a texture is named but the vertices have no texture coordinates.
    NoVertexTexcoords,
    /// The file holds `objects` objects and none was asked for: the largest by area, `name`
    /// (`share` of the whole area, 0–1), is unrolled.
    LargestObject {
        objects: usize,
        name: String,
        share: f64,
    },
    /// The format's unit (`format`) would make the model `metres` tall: `taking` is used
    /// instead.
    FormatUnitsImplausible {
        format: Units,
        metres: f64,
        taking: Units,
    },
    /// No unit makes the model a pot's height (`lo_mm` mm to `hi_m` m); `taking` is the
    /// nearest, which makes it `height_mm` tall.
    NoPlausibleUnits {
        lo_mm: f64,
        hi_m: f64,
        taking: Units,
        height_mm: f64,
    },
    /// The model's inertia is the same about every axis: the axis was chosen by the fit of
    /// the surface alone.
    Isotropic,
    /// The mesh has `open_edges` open edges away from its rim and foot.
    Holes { open_edges: usize },
    /// `parts` handles or spouts (`flagged` of the `triangles`) are left out of the rollout.
    Handles {
        parts: usize,
        flagged: usize,
        triangles: usize,
    },
    /// The model is not rotationally symmetric: `residual` is the symmetry residual as a
    /// fraction of the mean radius, measured `without_handles` when handles were left out.
    NotSymmetric {
        residual: f64,
        without_handles: bool,
    },
    /// The side views show no decoration: `uncoloured` when the model has neither a texture
    /// nor vertex colours (otherwise its colours do not change).
    NoDecoration { uncoloured: bool },
    /// The rasters would exceed the pixel budget: they are baked at `dpi` instead, under
    /// `megapixels`.
    BakeResolutionCapped { dpi: f64, megapixels: f64 },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::params::units_name;
        match self {
            Warning::TextureDownscaled {
                source,
                width,
                height,
                to,
            } => write!(
                f,
                "texture {source} is {width}×{height} px; downscaled to {}×{}",
                to.0, to.1
            ),
            Warning::NotTriangles { mode } => {
                write!(f, "skipped a primitive of {mode} (not triangles)")
            }
            Warning::NoPositions => f.write_str("skipped a primitive without POSITION"),
            Warning::TrailingIndices { count } => {
                write!(
                    f,
                    "{count} trailing indices do not form a triangle; ignored"
                )
            }
            Warning::NoTexcoordSet { set } => write!(
                f,
                "textured primitive has no TEXCOORD_{set}; its texture is not used"
            ),
            Warning::BaseColourImage {
                material,
                image,
                reason,
            } => write!(
                f,
                "material {material}: base-colour image {image}: {reason}; using the base colour"
            ),
            Warning::OutsideFolder { file, folder } => write!(
                f,
                "{} was read from outside the model's folder {}: it is part of the drawing too",
                file.display(),
                folder.display()
            ),
            Warning::PartialVertexColours { coloured, vertices } => write!(
                f,
                "only {coloured} of {vertices} vertices have colours; vertex colours ignored"
            ),
            Warning::MaterialLibraryNotFound { name } => write!(
                f,
                "material library {name} not found next to the OBJ; using vertex colours or grey"
            ),
            Warning::MaterialLibraryUnreadable { file, reason } => write!(
                f,
                "material library {} could not be read: {reason}",
                file.display()
            ),
            Warning::TextureNotFound {
                material,
                name,
                dir,
            } => write!(
                f,
                "material {material}: texture {name} not found in {}; using its colour instead",
                dir.display()
            ),
            Warning::TextureUnreadable { material, reason } => {
                write!(f, "material {material}: {reason}; using its colour instead")
            }
            Warning::UnusedMapMissing {
                material,
                key,
                name,
            } => write!(
                f,
                "material {material}: {key} file {name} is missing (not used anyway)"
            ),
            Warning::NoFaceTexcoords => {
                f.write_str("a textured material's faces have no texture coordinates")
            }
            Warning::PlyTextureUnreadable { reason } => {
                write!(f, "{reason}; using vertex colours or grey")
            }
            Warning::ShortFaces { count } => {
                write!(f, "{count} faces with fewer than 3 vertices ignored")
            }
            Warning::TexnumberOutOfRange => {
                f.write_str("texnumber out of range; every face uses the first texture")
            }
            Warning::NoVertexTexcoords => {
                f.write_str("a texture is named but the vertices have no texture coordinates")
            }
            Warning::LargestObject {
                objects,
                name,
                share,
            } => write!(
                f,
                "{objects} objects in the file: unrolling the largest, \"{name}\" ({:.0} % of the \
                 area); --object NAME picks another, --list-objects lists them",
                share * 100.0
            ),
            Warning::FormatUnitsImplausible {
                format,
                metres,
                taking,
            } => write!(
                f,
                "the format says {}, but the model would be {metres:.0} m tall: taking {} (set \
                 --units)",
                units_name(*format),
                units_name(*taking)
            ),
            Warning::NoPlausibleUnits {
                lo_mm,
                hi_m,
                taking,
                height_mm,
            } => write!(
                f,
                "no unit makes the model {lo_mm:.0} mm to {hi_m:.0} m tall: taking {}, which \
                 makes it {} mm (set --units mm, cm or m)",
                units_name(*taking),
                crate::params::sig3(*height_mm)
            ),
            Warning::Isotropic => f.write_str(
                "the model's inertia is the same about every axis (a sphere? a cube?): any axis \
                 is right by inertia alone, so the one its surface fits best was taken",
            ),
            Warning::Holes { open_edges } => write!(
                f,
                "the mesh has holes ({open_edges} open edges away from its rim and foot): they \
                 stay gaps in the rollout"
            ),
            Warning::Handles {
                parts,
                flagged,
                triangles,
            } => write!(
                f,
                "{parts} part{} standing off the surface of revolution (handles, spouts; \
                 {flagged} of {triangles} triangles) left out of the rollout (--keep-handles \
                 keeps them)",
                if *parts == 1 { "" } else { "s" }
            ),
            Warning::NotSymmetric {
                residual,
                without_handles,
            } => write!(
                f,
                "the model is not rotationally symmetric (residual {:.1} % of the mean \
                 radius{}): the rollout will be approximate",
                residual * 100.0,
                if *without_handles {
                    ", without the handles"
                } else {
                    ""
                }
            ),
            Warning::NoDecoration { uncoloured } => write!(
                f,
                "no decoration found ({}): the rollout is a plain one, outlines only",
                if *uncoloured {
                    "the model has no texture and no vertex colours"
                } else {
                    "its colours do not change across the side views"
                }
            ),
            Warning::BakeResolutionCapped { dpi, megapixels } => write!(
                f,
                "baking at {dpi:.0} dpi instead, to stay under {megapixels} megapixels"
            ),
        }
    }
}

/// In the JSON report a warning is its message.
impl serde::Serialize for Warning {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Error as IoError;

    #[test]
    fn io_errors_read_the_same_everywhere() {
        let missing = std::fs::read("/no/such/pot.obj").unwrap_err();
        assert_eq!(io_message(&missing), "no such file");
        assert_eq!(
            Error::io("/no/such/pot.obj", missing).to_string(),
            "/no/such/pot.obj: no such file"
        );
        // EBADF on Linux: "Bad file descriptor (os error 9)".
        let text = io_message(&IoError::from_raw_os_error(9));
        assert!(!text.contains("os error"), "{text}");
        assert!(text.starts_with(|c: char| !c.is_uppercase()), "{text}");
        assert_eq!(
            io_message(&IoError::other("Something odd")),
            "something odd"
        );
        assert_eq!(io_message(&IoError::other("IO failed")), "IO failed");
    }

    #[test]
    fn warnings_read_as_one_line_each() {
        let said = |w: Warning| w.to_string();
        assert_eq!(
            said(Warning::Handles {
                parts: 1,
                flagged: 20,
                triangles: 300
            }),
            "1 part standing off the surface of revolution (handles, spouts; 20 of 300 \
             triangles) left out of the rollout (--keep-handles keeps them)"
        );
        assert!(
            said(Warning::Handles {
                parts: 2,
                flagged: 20,
                triangles: 300
            })
            .starts_with("2 parts standing off")
        );
        assert_eq!(
            said(Warning::NotSymmetric {
                residual: 0.0834,
                without_handles: true
            }),
            "the model is not rotationally symmetric (residual 8.3 % of the mean radius, \
             without the handles): the rollout will be approximate"
        );
        assert_eq!(
            said(Warning::FormatUnitsImplausible {
                format: Units::M,
                metres: 273.4,
                taking: Units::Mm
            }),
            "the format says metres, but the model would be 273 m tall: taking millimetres \
             (set --units)"
        );
        assert_eq!(
            said(Warning::NoPlausibleUnits {
                lo_mm: 10.0,
                hi_m: 2.0,
                taking: Units::Cm,
                height_mm: 4.4e5
            }),
            "no unit makes the model 10 mm to 2 m tall: taking centimetres, which makes it \
             440000 mm (set --units mm, cm or m)"
        );
        assert_eq!(
            said(Warning::LargestObject {
                objects: 3,
                name: "big".into(),
                share: 0.8
            }),
            "3 objects in the file: unrolling the largest, \"big\" (80 % of the area); \
             --object NAME picks another, --list-objects lists them"
        );
        assert_eq!(
            said(Warning::BakeResolutionCapped {
                dpi: 212.4,
                megapixels: 64.0
            }),
            "baking at 212 dpi instead, to stay under 64 megapixels"
        );
        // The report keeps each as its message.
        assert_eq!(
            serde_json::to_string(&[Warning::NoPositions]).unwrap(),
            "[\"skipped a primitive without POSITION\"]"
        );
    }
}
