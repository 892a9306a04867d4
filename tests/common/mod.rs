//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A real scan from `../shared/data`, or `None` (with a printed reason) when absent.
pub fn shared(rel: &str) -> Option<PathBuf> {
    let p = root().join("../shared/data").join(rel);
    if p.exists() {
        Some(p)
    } else {
        potroll::util::test_support::skip(&format!(
            "{} is not present (the real scans live in ../shared/data)",
            p.display()
        ));
        None
    }
}

/// A fresh, empty temporary folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("potroll-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the potroll binary with `args`.
pub fn potroll(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_potroll"))
        .args(args)
        .output()
        .expect("run potroll")
}

/// Runs the potroll binary with `args` and asserts it succeeded (its stderr, with `context`,
/// in the failure).
pub fn potroll_ok(args: &[&str], context: &str) -> Output {
    let out = potroll(args);
    assert!(
        out.status.success(),
        "{context}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `potroll unroll MODEL -o DIR --view-px VIEW_PX -q EXTRA…` and asserts it succeeded.
pub fn unroll_ok(model: &Path, dir: &Path, view_px: &str, extra: &[&str]) {
    let mut args = vec![
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--view-px",
        view_px,
        "-q",
    ];
    args.extend_from_slice(extra);
    potroll_ok(&args, &format!("{extra:?}"));
}

/// The file names in `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
