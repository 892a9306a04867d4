//! Session files: every change made in the TUI, saved beside the model as TOML, so reopening
//! restores it exactly and `potroll unroll MODEL --session FILE` reproduces the TUI's export.

use crate::io::atomic::write_atomic;
use crate::params::Params;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a session file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// The potroll version that wrote it.
    pub potroll: String,
    /// The model's file name, for the reader (not used to find the model).
    pub model: String,
    pub params: Params,
}

impl Session {
    /// A session of `params` for `model`.
    pub fn new(model: &Path, params: Params) -> Session {
        Session {
            potroll: env!("CARGO_PKG_VERSION").into(),
            model: model
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            params,
        }
    }
}

/// The default session file of `model`: `STEM.potroll.toml` beside it.
pub fn default_path(model: &Path) -> PathBuf {
    let stem = model
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    model.with_file_name(format!("{stem}.potroll.toml"))
}

/// Reads a session file.
pub fn load(path: &Path) -> Result<Session> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    toml::from_str(&text).map_err(|e| Error::BadModel {
        path: path.to_path_buf(),
        message: format!(
            "not a potroll session file: {}",
            e.message().lines().next().unwrap_or("")
        ),
    })
}

/// The TOML text of `session`.
pub fn to_toml(session: &Session) -> Result<String> {
    toml::to_string(session).map_err(|e| Error::Output {
        path: PathBuf::from("session"),
        message: e.to_string(),
    })
}

/// Writes `session` to `path` atomically.
pub fn save(path: &Path, session: &Session) -> Result<()> {
    write_atomic(path, to_toml(session)?.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{FitKind, Side, SurfaceModel, Units};

    #[test]
    fn a_session_round_trips_exactly() {
        let params = Params {
            flip: true,
            threshold: Some(0.123456789),
            side: Side::Inner,
            fit: FitKind::Ends,
            model: SurfaceModel::PiecewiseCylinder,
            seam_deg: -37.5,
            plain: Some(0.2),
            merges: vec![(2, 3), (0, 1)],
            disabled_cuts: vec![12.5, 88.25],
            kept_cuts: vec![40.0],
            units: Some(Units::Cm),
            dpi: Some(150.0),
            sheet: crate::params::Orientation::Portrait,
            paper: crate::params::Paper::A3,
            pdf: true,
            date: Some("2026-12-13".into()),
            ..Params::default()
        };
        let s = Session::new(Path::new("/a/vase.obj"), params);
        let text = to_toml(&s).unwrap();
        let back: Session = toml::from_str(&text).unwrap();
        assert_eq!(back, s);
        // Defaults (None) survive too.
        let d = Session::new(Path::new("x.glb"), Params::default());
        let back: Session = toml::from_str(&to_toml(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        assert_eq!(
            default_path(Path::new("/a/vase.obj")),
            Path::new("/a/vase.potroll.toml")
        );
    }

    #[test]
    fn a_broken_session_names_the_file() {
        let dir = std::env::temp_dir().join(format!("potroll-session-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.potroll.toml");
        std::fs::write(&p, "params = 3\n").unwrap();
        let e = load(&p).unwrap_err().to_string();
        assert!(
            e.contains("bad.potroll.toml") && e.contains("session"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
