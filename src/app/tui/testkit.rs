//! The TUI's unit-test fixture: the vase sample prepared and opened in an [`App`] with
//! relative paths only (so snapshots hold no absolute path).

use crate::app::tui::app::App;
use potroll::mesh::synth::{SampleKind, sample};
use potroll::params::Params;
use potroll::pipeline::{Prepared, prepare};
use std::sync::Arc;

/// The parameters the fixtures open the vase with: the defaults at 256 px side views.
pub(crate) fn vase_params() -> Params {
    Params {
        view_px: 256,
        segment: potroll::params::SegmentMode::Paper,
        ..Params::default()
    }
}

/// The vase sample, loaded and prepared as if read from `path`.
pub(crate) fn prepared_vase(path: &str, params: &Params) -> Prepared {
    let (mesh, _) = sample(SampleKind::Vase);
    let loaded = potroll::io::Loaded {
        mesh,
        ..Default::default()
    };
    prepare(path, loaded, params).unwrap()
}

/// `prep` open in a fresh App as `vase.obj`, its session `vase.potroll.toml`, its outputs in `.`.
pub(crate) fn app_of(prep: Arc<Prepared>, params: Params) -> App {
    App::new(
        "vase.obj".into(),
        "vase.potroll.toml".into(),
        ".".into(),
        prep,
        params,
    )
    .unwrap()
}

/// The vase sample in a fresh App, with [`vase_params`].
pub(crate) fn vase_app() -> App {
    let params = vase_params();
    app_of(Arc::new(prepared_vase("vase.obj", &params)), params)
}
