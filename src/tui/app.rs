//! The TUI's state and its update function (pure: no terminal, no threads, no I/O except
//! through the returned [`Effect`]s, so it is tested without a terminal).
//!
//! OWNER: tui-logic helper.

use crate::params::Params;
use crate::pipeline::{Prepared, Segmentation, Unrolled};
use std::path::PathBuf;
use std::sync::Arc;

/// Everything the user can do, one variant per key binding (see [`crate::tui::keys`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    SelectUp,
    SelectDown,
    /// Raise / lower ε by a coarse step.
    EpsUp,
    EpsDown,
    /// Raise / lower ε by a fine step.
    EpsUpFine,
    EpsDownFine,
    /// Merge the selected segment with the neighbour Eq. 6 chooses.
    MergeEq6,
    /// Merge with the segment below / above.
    MergeBelow,
    MergeAbove,
    /// Split a merged segment into its raw parts again.
    Split,
    /// Run (toggle) the automatic less-textured merging.
    AutoMerge,
    /// Toggle the cut above the selection off or on.
    ToggleCut,
    /// Rotate the seam left / right.
    SeamLeft,
    SeamRight,
    /// Cycle frustum / cylinder / piecewise-cylinder.
    CycleModel,
    /// Turn the pot upside down (re-prepares the model).
    Flip,
    /// Show / hide the preview.
    TogglePreview,
    /// Write the four files.
    Export,
    Undo,
    Redo,
    /// Show / hide the key help.
    Help,
    /// Quit (asks first when there are unexported changes).
    Quit,
    /// Ctrl-c: quit now.
    ForceQuit,
}

/// What the runtime must do after an update (the only way `update` reaches the world).
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Save the session file (after every change).
    SaveSession,
    /// Re-run `prepare` (flip) off the UI thread, then [`App::prepared`].
    Reprepare,
    /// Render the preview of the current state off the UI thread (stale ones are dropped).
    RenderPreview {
        generation: u64,
    },
    /// Write the four outputs of the current state.
    Export,
    Quit,
}

/// The TUI's whole state.
pub struct App {
    pub model_path: PathBuf,
    pub session_path: PathBuf,
    pub out_dir: PathBuf,
    pub prep: Arc<Prepared>,
    pub params: Params,
    /// The segmentation and rollout of `params` (recomputed synchronously on each change:
    /// they are cheap; the expensive stages live in `prep`).
    pub seg: Segmentation,
    pub unrolled: Unrolled,
    /// Selected segment index (bottom = 0).
    pub selected: usize,
    pub undo: Vec<Params>,
    pub redo: Vec<Params>,
    /// The parameters of the last export (None: never exported).
    pub exported: Option<Params>,
    /// The last message for the status bar.
    pub message: String,
    pub show_help: bool,
    pub show_preview: bool,
    /// Quit was asked with unexported changes: the next `Quit` quits.
    pub confirm_quit: bool,
    pub should_quit: bool,
    /// A background job (re-prepare, preview) is running: show a spinner.
    pub busy: Option<String>,
    /// Generation of the preview wanted; results of older generations are dropped.
    pub preview_generation: u64,
    /// The last preview received: RGBA pixels with their size.
    pub preview: Option<crate::tui::preview::PreviewImage>,
}

impl App {
    /// A fresh state for `prep` with `params` (e.g. restored from the session file).
    pub fn new(
        model_path: PathBuf,
        session_path: PathBuf,
        out_dir: PathBuf,
        prep: Arc<Prepared>,
        params: Params,
    ) -> crate::Result<App> {
        let seg = crate::pipeline::segment(&prep, &params)?;
        let unrolled = crate::pipeline::unroll_all(&prep, &seg, &params);
        Ok(App {
            model_path,
            session_path,
            out_dir,
            prep,
            params,
            seg,
            unrolled,
            selected: 0,
            undo: Vec::new(),
            redo: Vec::new(),
            exported: None,
            message: String::new(),
            show_help: false,
            show_preview: true,
            confirm_quit: false,
            should_quit: false,
            busy: None,
            preview_generation: 0,
            preview: None,
        })
    }

    /// Recomputes the segmentation and rollout of `self.params` (cheap stages only). On an
    /// error (e.g. a merge that no longer applies) the previous state is kept and the error
    /// returned.
    pub fn recompute(&mut self) -> crate::Result<()> {
        let seg = crate::pipeline::segment(&self.prep, &self.params)?;
        self.unrolled = crate::pipeline::unroll_all(&self.prep, &seg, &self.params);
        self.seg = seg;
        self.selected = self.selected.min(self.seg.segments.len().saturating_sub(1));
        Ok(())
    }

    /// Are there changes since the last export?
    pub fn unexported(&self) -> bool {
        self.exported.as_ref() != Some(&self.params)
    }
}

// TEMPORARY STUB (tuiview): replaced by the tuilogic branch
// A minimal `update` and the `App` methods the runtime and the view call, so that this branch
// compiles and its tests run; the tuilogic branch provides the real ones.
impl App {
    /// ε in use (given or automatic).
    pub fn epsilon(&self) -> f64 {
        self.seg.threshold
    }

    /// A re-prepared model (after a flip) replaces the old one.
    pub fn prepared(&mut self, prep: Arc<Prepared>) {
        self.prep = prep;
        if let Err(e) = self.recompute() {
            self.message = format!("error: {e}");
        }
        self.preview_generation += 1;
    }

    /// An export finished: remember its parameters and list the files.
    pub fn exported_to(&mut self, outputs: &crate::export::Outputs) {
        self.exported = Some(self.params.clone());
        let names: Vec<String> = outputs
            .all()
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        self.message = format!("exported {}", names.join(" · "));
    }
}

/// Applies `action` to `app` (stub: enough for the view and runtime tests).
pub fn update(app: &mut App, action: Action) -> Vec<Effect> {
    let changed = |app: &mut App, before: Params| {
        if let Err(e) = app.recompute() {
            app.params = before;
            app.message = format!("error: {e}");
            return Vec::new();
        }
        app.undo.push(before);
        app.preview_generation += 1;
        vec![
            Effect::SaveSession,
            Effect::RenderPreview {
                generation: app.preview_generation,
            },
        ]
    };
    let before = app.params.clone();
    match action {
        Action::SelectUp => {
            app.selected = (app.selected + 1).min(app.seg.segments.len().saturating_sub(1));
            Vec::new()
        }
        Action::SelectDown => {
            app.selected = app.selected.saturating_sub(1);
            Vec::new()
        }
        Action::EpsUp | Action::EpsDown | Action::EpsUpFine | Action::EpsDownFine => {
            let step = match action {
                Action::EpsUp => 0.05,
                Action::EpsDown => -0.05,
                Action::EpsUpFine => 0.01,
                _ => -0.01,
            };
            app.params.threshold = Some((app.epsilon() + step).clamp(0.0, 1.0));
            changed(app, before)
        }
        Action::MergeAbove | Action::MergeBelow => {
            let s = app.selected;
            let pair = if action == Action::MergeAbove {
                (s, s + 1)
            } else {
                (s.saturating_sub(1), s)
            };
            if pair.0 == pair.1 || pair.1 >= app.seg.segments.len() {
                app.message = "nothing to merge with".into();
                return Vec::new();
            }
            app.params.merges.push(pair);
            changed(app, before)
        }
        Action::TogglePreview => {
            app.show_preview = !app.show_preview;
            app.preview_generation += 1;
            vec![Effect::RenderPreview {
                generation: app.preview_generation,
            }]
        }
        Action::Help => {
            app.show_help = !app.show_help;
            Vec::new()
        }
        Action::Export => vec![Effect::Export],
        Action::Flip => {
            app.params.flip = !app.params.flip;
            vec![Effect::SaveSession, Effect::Reprepare]
        }
        Action::Quit if app.unexported() && !app.confirm_quit => {
            app.confirm_quit = true;
            app.message = "unexported changes: q again to quit, e to export".into();
            Vec::new()
        }
        Action::Quit | Action::ForceQuit => {
            app.should_quit = true;
            vec![Effect::Quit]
        }
        _ => Vec::new(),
    }
}
// END TEMPORARY STUB (tuiview)
