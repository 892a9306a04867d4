//! The fuzz corpus as a smoke test: every file kept under `fuzz/corpus/<target>/` goes
//! through the same entry point as its fuzz target (`potroll::io::fuzzing`), and none may
//! panic. CI runs this, not the fuzzer (see `fuzz/README.md`).

use std::path::PathBuf;

fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} is empty", dir.display());
    files
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

#[test]
fn loader_corpora_never_panic() {
    for (target, ext) in [("obj", "obj"), ("ply", "ply"), ("gltf", "glb")] {
        let files = corpus(target);
        let loaded = files
            .iter()
            .filter(|(_, b)| potroll::io::fuzzing::load(ext, b))
            .count();
        // The hand-made seeds load; most of what the fuzzer kept does not.
        assert!(loaded > 0, "{target}: no corpus file loads");
    }
}

#[test]
fn pipeline_corpus_never_panics() {
    let files = corpus("pipeline");
    let through = files
        .iter()
        .filter(|(_, b)| potroll::io::fuzzing::pipeline(b))
        .count();
    assert!(through > 0, "no pipeline corpus file goes through");
}
