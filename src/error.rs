//! The one error type of the library.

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
}
