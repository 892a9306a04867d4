//! The terminal runtime: raw mode and the alternate screen, restored on every exit path
//! (quit, error, panic — also in a rayon worker — and SIGTERM); the event loop; background
//! jobs reporting back by channel.
//!
//! OWNER: tui-view helper.

use std::path::PathBuf;

/// Options of `potroll tui`.
#[derive(Clone, Debug)]
pub struct TuiOptions {
    pub model: PathBuf,
    /// Session file [default: MODEL's stem + .potroll.toml beside it].
    pub session: Option<PathBuf>,
    /// Export folder [default: beside the model].
    pub out_dir: Option<PathBuf>,
    /// Theme name (themes/NAME.toml, built in) or a path to a theme file.
    pub theme: Option<String>,
    /// Initial parameters (from the command line) used when there is no session file yet.
    pub params: crate::params::Params,
}

/// Runs the TUI until the user quits.
pub fn run(options: TuiOptions) -> crate::Result<()> {
    let _ = options;
    unimplemented!("tui-view helper")
}
