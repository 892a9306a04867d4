//! Atomic file writes: a temporary file in the same folder, then a rename.

use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically: either the whole new content is there afterwards or
/// the old file (if any) is untouched. The temporary file is removed on failure.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_path(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Writes several files so that they appear together: every temporary file is written
/// first (on any failure all of them are removed and no target is touched), then each is
/// renamed over its target.
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, bytes) in files {
        staged.push(stage(path, &[bytes])?);
    }
    commit(staged)
}

/// A file written to its temporary name and synced, not yet renamed over its target
/// ([`stage`]); dropped without [`commit`], the temporary file is removed.
#[derive(Debug)]
pub struct Staged {
    tmp: PathBuf,
    path: PathBuf,
    renamed: bool,
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.renamed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes the concatenation of `parts` to the temporary name of `path` and syncs it; the
/// target is not touched until [`commit`]. Lets a group's files be written as each is ready
/// (and big ones without first joining their parts) while still appearing together.
pub fn stage(path: &Path, parts: &[&[u8]]) -> Result<Staged> {
    let staged = Staged {
        tmp: temp_path(path),
        path: path.to_path_buf(),
        renamed: false,
    };
    let result = (|| {
        let mut f = std::fs::File::create(&staged.tmp)?;
        for part in parts {
            f.write_all(part)?;
        }
        f.sync_all()
    })();
    // On failure `staged` is dropped here, removing what was written.
    result.map_err(|e| Error::io(path, e))?;
    Ok(staged)
}

/// Renames every staged file over its target, in order. On a failure the files not yet
/// renamed are removed (the ones before stay renamed, as with [`write_all_atomic`]).
pub fn commit(staged: Vec<Staged>) -> Result<()> {
    for mut s in staged {
        std::fs::rename(&s.tmp, &s.path).map_err(|e| Error::io(&s.path, e))?;
        s.renamed = true;
    }
    Ok(())
}

/// The temporary name used for `path`: hidden, in the same folder, unique to this process.
fn temp_path(path: &Path) -> PathBuf {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_and_replaces() {
        let dir = std::env::temp_dir().join(format!("potroll-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_group_write_touches_no_target() {
        let dir = std::env::temp_dir().join(format!("potroll-atomic-all-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.svg");
        std::fs::write(&good, b"old").unwrap();
        let files = vec![
            (good.clone(), b"new".to_vec()),
            (dir.join("missing-folder/x.png"), b"x".to_vec()),
        ];
        assert!(write_all_atomic(&files).is_err());
        assert_eq!(std::fs::read(&good).unwrap(), b"old");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["good.svg".to_string()]);
        write_all_atomic(&files[..1]).unwrap();
        assert_eq!(std::fs::read(&good).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn staged_parts_appear_only_on_commit_and_vanish_when_dropped() {
        let dir = std::env::temp_dir().join(format!("potroll-atomic-stage-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.obj");
        let s = stage(&a, &[b"one ", b"two"]).unwrap();
        assert!(!a.exists());
        commit(vec![s]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"one two");
        // Staged but dropped: the target keeps its old content, no temporary file is left.
        drop(stage(&a, &[b"three"]).unwrap());
        assert_eq!(std::fs::read(&a).unwrap(), b"one two");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["a.obj".to_string()]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failure_names_the_file_and_leaves_nothing() {
        let p = Path::new("/nonexistent-dir-potroll/x.svg");
        let e = write_atomic(p, b"x").unwrap_err().to_string();
        assert!(e.contains("/nonexistent-dir-potroll/x.svg"), "{e}");
    }
}
