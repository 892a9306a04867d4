//! I/O at the edges: model loaders in ([`input`]), the drawing's writers out ([`output`]).
//! Nothing else touches files.

#[doc(hidden)]
pub mod fuzzing;
pub mod input;
pub mod output;

pub use input::{
    ALL, LeftOut, Loaded, Object, ObjectInfo, ObjectsUsed, list_objects, load_model,
    load_model_bytes, load_model_objects, load_model_objects_within, object_roles, preflight,
    roles_and_ranking, select_objects, vessels,
};

/// The name a model's outputs and objects take: its file stem, or `model` when the path has
/// none.
pub fn model_stem(path: &std::path::Path) -> String {
    path.file_stem()
        .map_or_else(|| "model".into(), |s| s.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn the_stem_or_model() {
        assert_eq!(
            model_stem(Path::new("/a/b/vase.potroll.obj")),
            "vase.potroll"
        );
        assert_eq!(model_stem(Path::new("pot")), "pot");
        assert_eq!(model_stem(Path::new("/")), "model");
        assert_eq!(model_stem(Path::new("")), "model");
    }
}
