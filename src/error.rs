//! The one error type of the library, and its one warning type.

use crate::params::{Field, Units};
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
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A model file exists but its content is not a valid model of the format its extension says.
    #[error("{path}: {message}")]
    BadModel {
        /// The model file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// The model's extension is not one potroll reads.
    #[error("{path}: unsupported model format (expected .obj, .gltf, .glb or .ply)")]
    UnsupportedFormat {
        /// The model file.
        path: PathBuf,
    },
    /// The mesh holds nothing potroll can unroll (no triangles, no area, no height, …).
    #[error("{path}: {message}")]
    Degenerate {
        /// The model file.
        path: PathBuf,
        /// What the mesh lacks.
        message: String,
    },
    /// An image (texture) could not be decoded or encoded.
    #[error("{path}: {message}")]
    Image {
        /// The image, or the model holding it.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A parameter of the run ([`crate::params::Params`]) is outside the range where it makes
    /// sense.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
    /// An argument of a call is not one that makes sense (slices of different lengths, a
    /// scale of 0, …): `name` says which.
    #[error("invalid parameter {name}: {message}")]
    Argument {
        /// The argument's name.
        name: &'static str,
        /// Why its value makes no sense.
        message: String,
    },
    /// The input would need more memory than the limit allows (estimated from its size and
    /// header before loading; see `io::memory`).
    #[error(
        "{path}: would need about {} of memory (estimated from its size and header), more than the memory limit of {}; raise the limit or decimate the mesh",
        crate::io::input::memory::human(*need),
        crate::io::input::memory::human(*limit)
    )]
    TooLarge {
        /// The input.
        path: PathBuf,
        /// The memory it would need, bytes.
        need: u64,
        /// The limit, bytes.
        limit: u64,
    },
    /// An output would be written over a file the run read (the model, its material library,
    /// a buffer or a texture): refused before anything is written.
    #[error(
        "{path}: is {}; potroll never writes over its input (choose another output folder)",
        if path == input { "a file this run reads".to_string() } else { format!("the same file as {}, which this run reads", input.display()) }
    )]
    OverwritesInput {
        /// The output that would be written.
        path: PathBuf,
        /// The input it is.
        input: PathBuf,
    },
    /// The model is a pipe, a device or a socket, not a regular file: it could not be sized for
    /// the memory check, read in pieces, nor have its side files (MTL, textures) beside it.
    #[error("{path}: {what}, not a model file; save it to a .obj, .gltf, .glb or .ply file first")]
    NotRegularFile {
        /// The model's path.
        path: PathBuf,
        /// What it is ("a pipe", "a device", …).
        what: &'static str,
    },
    /// The output folder is not a folder (a regular file, say).
    #[error("{path}: is not a folder; give an output folder")]
    NotAFolder {
        /// The path given as the output folder.
        path: PathBuf,
    },
    /// Some models of a collection failed (each was reported as it failed; the summary lists
    /// them).
    #[error("{failed} of {total} models failed (see {})", summary.display())]
    CollectionFailed {
        /// Models that failed.
        failed: usize,
        /// Models in the collection.
        total: usize,
        /// The summary file that lists them.
        summary: PathBuf,
    },
    /// Writing an output (SVG, PNG, JSON, OBJ) failed for a reason other than I/O.
    #[error("{path}: {message}")]
    Output {
        /// The output.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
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
/// says. [`Display`](std::fmt::Display) gives it as one line, with its [`Hint`] (if any) in the
/// library's words; [`Warning::worded`] gives the same line with the hint in a front end's
/// words (the command line prints that after "warning: ", the TUI shows it on its message line
/// and the report it writes keeps it in `warnings`).
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// A texture larger than the loader's limit was scaled down.
    TextureDownscaled {
        /// The texture's name (its file, or where in the model it is).
        source: String,
        /// Its width as stored, px.
        width: u32,
        /// Its height as stored, px.
        height: u32,
        /// Its size after scaling, (width, height) px.
        to: (u32, u32),
    },
    /// glTF: a primitive of points or lines was skipped.
    NotTriangles {
        /// glTF's name of the primitive's mode.
        mode: String,
    },
    /// glTF: a primitive without a POSITION attribute was skipped.
    NoPositions,
    /// glTF: the triangle list's index count is not a multiple of 3; the indices left over
    /// are ignored.
    TrailingIndices {
        /// How many are left over (1 or 2).
        count: usize,
    },
    /// glTF: a textured primitive lacks the texture-coordinate set its material names.
    NoTexcoordSet {
        /// The set's number (`TEXCOORD_n`).
        set: u32,
    },
    /// glTF: a material's base-colour image could not be decoded; the material's base colour
    /// is used.
    BaseColourImage {
        /// The material's name.
        material: String,
        /// The image's index in the file.
        image: usize,
        /// Why it could not be decoded.
        reason: String,
    },
    /// A side file (material library, buffer, texture) was read from outside the model's
    /// folder: it is part of the drawing too.
    OutsideFolder {
        /// The side file, resolved.
        file: PathBuf,
        /// The model's folder, resolved.
        folder: PathBuf,
    },
    /// OBJ: only some vertices carry a colour, so none is used.
    PartialVertexColours {
        /// Vertices with a colour.
        coloured: u64,
        /// All vertices.
        vertices: u64,
    },
    /// OBJ: a `mtllib` names a file that is not next to the model.
    MaterialLibraryNotFound {
        /// The file name as the OBJ gives it.
        name: String,
    },
    /// OBJ: a material library was found but could not be read.
    MaterialLibraryUnreadable {
        /// The library's file.
        file: PathBuf,
        /// Why, as [`io_message`] words it.
        reason: String,
    },
    /// OBJ: a material's texture is not in its folder; the material's colour is used.
    TextureNotFound {
        /// The material's name.
        material: String,
        /// The texture's file name as the MTL gives it.
        name: String,
        /// The folder it was looked for in.
        dir: PathBuf,
    },
    /// OBJ: a material's texture could not be read or decoded; the material's colour is used.
    TextureUnreadable {
        /// The material's name.
        material: String,
        /// Why, naming the texture.
        reason: String,
    },
    /// OBJ: a map potroll does not use names a missing file.
    UnusedMapMissing {
        /// The material's name.
        material: String,
        /// The map's MTL key (`map_Bump`, `bump`, `map_Ks`, …).
        key: String,
        /// The file name as the MTL gives it.
        name: String,
    },
    /// OBJ: the faces of a textured material have no texture coordinates.
    NoFaceTexcoords,
    /// PLY: a texture named in the header could not be read or decoded; vertex colours or
    /// grey are used.
    PlyTextureUnreadable {
        /// Why, naming the texture.
        reason: String,
    },
    /// PLY: faces with fewer than 3 vertices were ignored.
    ShortFaces {
        /// How many.
        count: usize,
    },
    /// PLY: a face's `texnumber` names no texture, so every face uses the first.
    TexnumberOutOfRange,
    /// PLY: a texture is named but the vertices have no texture coordinates.
    NoVertexTexcoords,
    /// The file holds several objects and none was asked for: the largest by area is
    /// unrolled.
    LargestObject {
        /// How many objects the file holds.
        objects: usize,
        /// The name of the one unrolled.
        name: String,
        /// Its share of the whole area, 0–1.
        share: f64,
    },
    /// The file holds several objects and none was asked for: the vessel found among them
    /// is unrolled (see `analysis::assembly`).
    VesselChosen {
        /// How many objects the file holds.
        objects: usize,
        /// The objects of the vessel's body.
        body: Vec<String>,
        /// Its lids (drawn on the profile, not unrolled).
        lids: Vec<String>,
        /// The objects left out, each with the reason.
        left_out: Vec<(String, String)>,
    },
    /// The format's unit would make the model taller than a pot can be: another is taken.
    FormatUnitsImplausible {
        /// The unit the format defines.
        format: Units,
        /// The model's height in it, m.
        metres: f64,
        /// The unit taken instead.
        taking: Units,
    },
    /// No unit makes the model a pot's height: the nearest is taken.
    NoPlausibleUnits {
        /// The lowest height of a pot, mm.
        lo_mm: f64,
        /// The greatest height of a pot, m.
        hi_m: f64,
        /// The unit taken.
        taking: Units,
        /// The model's height in it, mm.
        height_mm: f64,
    },
    /// The model's inertia is the same about every axis: the axis was chosen by the fit of
    /// the surface alone.
    Isotropic,
    /// The mesh has open edges away from its rim and foot: they stay gaps in the rollout.
    Holes {
        /// How many open edges.
        open_edges: usize,
    },
    /// Handles or spouts are left out of the rollout.
    Handles {
        /// How many parts were left out.
        parts: usize,
        /// Their triangles.
        flagged: usize,
        /// The mesh's triangles.
        triangles: usize,
    },
    /// The model is not rotationally symmetric: the rollout is approximate.
    NotSymmetric {
        /// The symmetry residual, a fraction of the mean radius.
        residual: f64,
        /// Measured with the handles left out.
        without_handles: bool,
    },
    /// The side views show no decoration: the rollout is a plain one.
    NoDecoration {
        /// The model has neither a texture nor vertex colours (otherwise its colours do not
        /// change across the views).
        uncoloured: bool,
    },
    /// The rasters would exceed the pixel budget: they are baked coarser.
    BakeResolutionCapped {
        /// The resolution baked at, dots per inch of the drawing.
        dpi: f64,
        /// The budget, megapixels.
        megapixels: f64,
    },
}

/// What the user can set to act on a warning (or on the guessed unit): a front end words it
/// with its own name for the parameter, [`Hint::field`] (the command line: its option);
/// [`Display`](std::fmt::Display) words it with the parameter's name in
/// [`crate::params::Params`]. Each wording starts with its separator ("; " or " (").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hint {
    /// Another object than the one taken can be asked for by name.
    OtherObject,
    /// Other objects than the vessel's can be asked for by name.
    OtherObjects,
    /// The unit can be set.
    SetUnits,
    /// The unit can be set, to millimetres, centimetres or metres.
    SetUnitsTo,
    /// The unit was guessed: it can be set.
    UnitsGuessed,
    /// The handles can be kept in the rollout.
    KeepHandles,
}

impl Hint {
    /// The parameter the hint is about.
    pub fn field(self) -> Field {
        match self {
            Hint::OtherObject | Hint::OtherObjects => Field::Object,
            Hint::SetUnits | Hint::SetUnitsTo | Hint::UnitsGuessed => Field::Units,
            Hint::KeepHandles => Field::KeepHandles,
        }
    }
}

impl std::fmt::Display for Hint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = self.field().name();
        match self {
            Hint::OtherObject => write!(f, "; parameter {name} picks another"),
            Hint::OtherObjects => write!(f, "; parameter {name} picks others"),
            Hint::SetUnits => write!(f, " (set parameter {name})"),
            Hint::SetUnitsTo => write!(f, " (set parameter {name} to mm, cm or m)"),
            Hint::UnitsGuessed => write!(f, " (parameter {name} sets them)"),
            Hint::KeepHandles => write!(f, " (parameter {name} keeps them)"),
        }
    }
}

/// A message followed by its [`Hint`] in the words of `words` (see [`Warning::worded`]).
fn with_hint(
    f: &mut std::fmt::Formatter<'_>,
    message: impl std::fmt::Display,
    hint: Option<Hint>,
    words: HintWords,
) -> std::fmt::Result {
    write!(f, "{message}")?;
    match hint {
        Some(h) => f.write_str(&words(h)),
        None => Ok(()),
    }
}

/// How a front end words a [`Hint`] (the library's own words: `Hint::to_string`).
pub type HintWords = fn(Hint) -> String;

/// A warning or a guessed unit with its hint in a front end's words ([`Warning::worded`]).
pub struct Worded<'a, T> {
    what: &'a T,
    words: HintWords,
}

impl std::fmt::Display for Worded<'_, Warning> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        with_hint(f, Finding(self.what), self.what.hint(), self.words)
    }
}

impl std::fmt::Display for Worded<'_, crate::params::UnitsGuess> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        with_hint(f, self.what.finding(), Some(Hint::UnitsGuessed), self.words)
    }
}

impl Warning {
    /// What the user can set to act on this warning, if anything.
    pub fn hint(&self) -> Option<Hint> {
        match self {
            Warning::LargestObject { .. } => Some(Hint::OtherObject),
            Warning::VesselChosen { .. } => Some(Hint::OtherObjects),
            Warning::FormatUnitsImplausible { .. } => Some(Hint::SetUnits),
            Warning::NoPlausibleUnits { .. } => Some(Hint::SetUnitsTo),
            Warning::Handles { .. } => Some(Hint::KeepHandles),
            _ => None,
        }
    }

    /// The warning's line with its hint in the words of `words` (a front end naming the
    /// parameter its own way); `Display` is `worded(|h| h.to_string())`.
    pub fn worded(&self, words: HintWords) -> Worded<'_, Warning> {
        Worded { what: self, words }
    }
}

impl crate::params::UnitsGuess {
    /// The line with its hint ([`Hint::UnitsGuessed`]) in the words of `words`.
    pub fn worded(&self, words: HintWords) -> Worded<'_, Self> {
        Worded { what: self, words }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.worded(|h| h.to_string()))
    }
}

/// A warning's line without its hint.
struct Finding<'a>(&'a Warning);

impl std::fmt::Display for Finding<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::params::units_name;
        match self.0 {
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
                 area)",
                share * 100.0
            ),
            Warning::VesselChosen {
                objects,
                body,
                lids,
                left_out,
            } => {
                let quoted =
                    |names: &[String]| names.iter().map(|n| format!("\"{n}\"")).collect::<Vec<_>>();
                write!(
                    f,
                    "{objects} objects in the file: unrolling the vessel {}",
                    quoted(body).join(" + ")
                )?;
                if !lids.is_empty() {
                    write!(
                        f,
                        " without its lid {} (drawn on the profile, left out of the rollout)",
                        quoted(lids).join(" + ")
                    )?;
                }
                if left_out.len() > 4 {
                    // Counted by reason, in the order met.
                    let mut counts: Vec<(&str, usize)> = Vec::new();
                    for (_, r) in left_out {
                        match counts.iter_mut().find(|(k, _)| k == r) {
                            Some((_, c)) => *c += 1,
                            None => counts.push((r, 1)),
                        }
                    }
                    let counts: Vec<String> =
                        counts.iter().map(|(r, c)| format!("{c} × {r}")).collect();
                    write!(
                        f,
                        "; left out {} objects ({})",
                        left_out.len(),
                        counts.join(", ")
                    )?;
                } else if !left_out.is_empty() {
                    let named: Vec<String> = left_out
                        .iter()
                        .map(|(n, r)| format!("\"{n}\" ({r})"))
                        .collect();
                    write!(f, "; left out {}", named.join(", "))?;
                }
                Ok(())
            }
            Warning::FormatUnitsImplausible {
                format,
                metres,
                taking,
            } => write!(
                f,
                "the format says {}, but the model would be {metres:.0} m tall: taking {}",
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
                 makes it {} mm",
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
                 {flagged} of {triangles} triangles) left out of the rollout",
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
             triangles) left out of the rollout (parameter keep_handles keeps them)"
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
             (set parameter units)"
        );
        assert_eq!(
            said(Warning::NoPlausibleUnits {
                lo_mm: 10.0,
                hi_m: 2.0,
                taking: Units::Cm,
                height_mm: 4.4e5
            }),
            "no unit makes the model 10 mm to 2 m tall: taking centimetres, which makes it \
             440000 mm (set parameter units to mm, cm or m)"
        );
        assert_eq!(
            said(Warning::LargestObject {
                objects: 3,
                name: "big".into(),
                share: 0.8
            }),
            "3 objects in the file: unrolling the largest, \"big\" (80 % of the area); \
             parameter object picks another"
        );
        // A front end words the hint its own way, after the same finding.
        let handles = Warning::Handles {
            parts: 1,
            flagged: 20,
            triangles: 300,
        };
        assert_eq!(handles.hint(), Some(Hint::KeepHandles));
        assert_eq!(
            handles.worded(|h| format!(" [{}]", h.field())).to_string(),
            "1 part standing off the surface of revolution (handles, spouts; 20 of 300 \
             triangles) left out of the rollout [keep_handles]"
        );
        assert_eq!(Warning::Isotropic.hint(), None);
        assert_eq!(
            said(Warning::BakeResolutionCapped {
                dpi: 212.4,
                megapixels: 64.0
            }),
            "baking at 212 dpi instead, to stay under 64 megapixels"
        );
        // The library's words name no option of the command line.
        let every_hint = [
            Hint::OtherObject,
            Hint::OtherObjects,
            Hint::SetUnits,
            Hint::SetUnitsTo,
            Hint::UnitsGuessed,
            Hint::KeepHandles,
        ];
        for h in every_hint {
            let said = h.to_string();
            assert!(!said.contains("--"), "{said}");
            assert!(said.contains(h.field().name()), "{said}");
        }
        // The report keeps each as its message.
        assert_eq!(
            serde_json::to_string(&[Warning::NoPositions]).unwrap(),
            "[\"skipped a primitive without POSITION\"]"
        );
    }
}
