//! The TUI's state and its update function (pure: no terminal, no threads, no I/O except
//! through the returned [`Effect`]s, so it is tested without a terminal).
//!
//! # Semantics of the edits
//!
//! Every edit goes through [`update`]: the current [`Params`] are pushed on the undo stack (the
//! redo stack is cleared), the edit is applied to `params`, the cheap stages are recomputed
//! ([`App::recompute`]) and `update` returns `[SaveSession, RenderPreview]` (the preview only
//! when it is shown), so the session file always holds the state on screen. An edit that
//! changes nothing (ε already at 1, `[` on the bottom segment, …) only sets `message`; an edit
//! whose recomputation fails is rolled back and the error goes to `message`.
//!
//! - **ε** starts from the automatic value (`seg.threshold` while `params.threshold` is
//!   `None`); `+`/`-` move it by [`EPS_STEP`], the fine keys by [`EPS_FINE_STEP`], clamped to
//!   0..1, and set `params.threshold`.
//! - **Merges** are raw Eq. 1 cuts switched off *by height* (`params.disabled_cuts`), not by
//!   index, so they survive changes of ε (a listed height matches a raw cut within
//!   [`potroll::params::CUT_MATCH_FRAC`] of the pot's height). `[` merges the selection with
//!   the segment below (its bottom cut goes), `]` with the one above (its top cut goes), `m`
//!   with the neighbour Eq. 6 chooses (nearer mean radius `(r_bottom + r_top) / 2` of the
//!   fitted frustums). Every raw cut inside the two segments is switched off, not only the one
//!   between them: otherwise the automatic merge could hand a plain gap of one to the other
//!   and the cut would only move. A height switched off is removed from `kept_cuts`.
//! - **Split** (`x`): the raw cuts strictly inside the selected segment are switched on again
//!   (removed from `disabled_cuts`) and added to `kept_cuts`, and so are the selection's own
//!   bottom and top cuts, so the automatic merge neither merges the parts back nor hands a
//!   plain end piece to the neighbour: the selection splits into exactly its raw parts.
//! - **Toggle** (`t`) acts on the first raw cut above the selected segment's bottom: when it
//!   is the selection's top (active) it is switched off, as `]` does; when it lies inside a
//!   merged selection the selection is split there only (that cut and the selection's bounds
//!   kept, its other inner cuts switched off) and the part below it is selected, so pressing
//!   `t` twice gives the same segmentation.
//! - **Auto** (`a`) switches Eq. 6 on or off (`params.auto_merge`).
//! - **Seam** `<`/`>`: ∓[`SEAM_STEP_DEG`], wrapped to 0..360°. **Model** `v`: frustum →
//!   cylinder → piecewise cylinder.
//! - **Flip** (`f`): `params.flip` is inverted and every height in `disabled_cuts` and
//!   `kept_cuts` mirrored (`h → H − h`, `H` the pot's height) so the same physical cuts stay
//!   switched; the runtime re-prepares the model off the UI thread ([`Effect::Reprepare`]) and
//!   hands the result to [`App::prepared`]. Until then the other edits and export wait (a
//!   height read from the old orientation would land on the wrong cut); undo, redo and flip
//!   still work.
//! - Index merges (`params.merges`, from `--merge`) name fragments as the list shows them
//!   without them ([`crate::pipeline::segment`]); they are turned into the heights they
//!   switch off ([`Segmentation::merged_off`]) at the first edit, so that they too survive ε
//!   changes and whatever else renumbers the fragments.
//! - The selection follows the edited part of the pot: after a merge the merged segment,
//!   after an ε change or a split the segment holding the old selection's middle.
//! - **Quit** with unexported changes asks once (`confirm_quit`); any other key cancels the
//!   question. Ctrl-c always quits.
//! - **Graphics** (`g`) cycles the preview's drawing through `graphics_modes` (half blocks,
//!   and Kitty / Sixel where the terminal offers them); it is not an edit (no undo, no
//!   session), only a new preview generation.

use crate::app::tui::graphics::{GraphicsMode, next_mode};
use potroll::params::{
    CUT_MATCH_FRAC, Params, SegmentMode, Stage, SurfaceModel, Units, cut_listed,
};
use potroll::pipeline::{Prepared, SegmentInfo, Segmentation, Unrolled};
use potroll::segment::merge::eq6_neighbour;
use potroll::segment::threshold::auto_threshold;
use std::path::PathBuf;
use std::sync::Arc;

/// Coarse ε step (`+`/`-`), in units of the normalised curve.
pub const EPS_STEP: f64 = 0.02;
/// Fine ε step (Shift+↑/↓, `K`/`J`).
pub const EPS_FINE_STEP: f64 = 0.005;
/// Seam rotation per key press, degrees.
pub const SEAM_STEP_DEG: f64 = 15.0;
/// `busy` text while the flipped model is prepared.
pub const REPREPARE_BUSY: &str = "re-preparing the flipped model…";

/// Everything the user can do, one variant per key binding (see [`crate::app::tui::keys`]).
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
    /// Switch how the cuts are chosen: for fidelity, or by the paper's rule.
    CycleSegment,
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
    /// Cycle the preview's drawing: half blocks / Kitty / Sixel (those available).
    CycleGraphics,
    /// Write the sheet (SVG, PNG, optional PDF), the report and the OBJ.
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
    /// What `unrolled` leaves for the next re-cut to reuse.
    pub reuse: potroll::pipeline::Reuse,
    /// Selected segment index (bottom = 0).
    pub selected: usize,
    pub undo: Vec<Params>,
    pub redo: Vec<Params>,
    /// The parameters of the last export; at start, those the TUI opened with (nothing to
    /// lose yet). Quitting asks first when `params` differ from them.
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
    pub preview: Option<crate::app::tui::preview::PreviewImage>,
    /// How the preview is drawn, one of `graphics_modes`.
    pub graphics: GraphicsMode,
    /// The drawings the terminal offers (half blocks always; Kitty / Sixel when detected or
    /// asked for), in the order `g` cycles through them.
    pub graphics_modes: Vec<GraphicsMode>,
    /// A cell's size in pixels (width, height), for the terminal images.
    pub cell_px: (u16, u16),
    /// Why only half blocks are offered, when detection says (shown when `g` has nothing to
    /// cycle to).
    pub graphics_note: Option<String>,
    /// The parameters `prep` was prepared with. While one of their [`Stage::Prepare`] fields
    /// differs from `params` (in the TUI only `flip` can) a re-prepare is pending
    /// ([`App::reprepare_pending`]) and `seg` shows the old orientation.
    pub prep_params: Params,
    /// Height (in the new orientation) whose segment is selected once the re-prepared model
    /// arrives.
    pub focus_after_prepare: Option<f64>,
    /// The pot's rim ø, max ø and height as the sheet prints them (of `prep`).
    pub dimensions: [String; 3],
}

impl App {
    /// A fresh state for `prep` with `params` (e.g. restored from the session file); `prep`
    /// must have been prepared with `params`.
    pub fn new(
        model_path: PathBuf,
        session_path: PathBuf,
        out_dir: PathBuf,
        prep: Arc<Prepared>,
        params: Params,
    ) -> potroll::Result<App> {
        let seg = potroll::pipeline::segment(&prep, &params)?;
        let mut reuse = potroll::pipeline::Reuse::default();
        let unrolled =
            potroll::pipeline::unroll_all_reusing(&prep, &seg, &params, false, None, &mut reuse);
        let prep_params = params.clone();
        // Nothing to lose yet: the state as opened counts as exported.
        let opened = Some(params.clone());
        let dimensions = dimensions(&prep, &params);
        Ok(App {
            model_path,
            session_path,
            out_dir,
            prep,
            params,
            seg,
            unrolled,
            reuse,
            selected: 0,
            undo: Vec::new(),
            redo: Vec::new(),
            exported: opened,
            message: String::new(),
            show_help: false,
            show_preview: true,
            confirm_quit: false,
            should_quit: false,
            busy: None,
            preview_generation: 0,
            preview: None,
            graphics: GraphicsMode::Blocks,
            graphics_modes: vec![GraphicsMode::Blocks],
            cell_px: crate::app::tui::graphics::FALLBACK_CELL_PX,
            graphics_note: None,
            prep_params,
            focus_after_prepare: None,
            dimensions,
        })
    }

    /// Recomputes the segmentation and rollout of `self.params` (cheap stages only). On an
    /// error (e.g. a merge that no longer applies) the previous state is kept and the error
    /// returned. The distortion is measured without the corner-angle and area errors (the
    /// screen shows the L2 stretch; the export measures them too).
    pub fn recompute(&mut self) -> potroll::Result<()> {
        let seg = potroll::pipeline::segment(&self.prep, &self.params)?;
        // The fragments of the segments the re-cut left as they were are reused, not developed
        // again (the same rollout bit for bit).
        let last = std::mem::take(&mut self.unrolled);
        self.unrolled = potroll::pipeline::unroll_all_reusing(
            &self.prep,
            &seg,
            &self.params,
            false,
            Some((&self.seg, last)),
            &mut self.reuse,
        );
        self.seg = seg;
        self.selected = self.selected.min(self.seg.segments.len().saturating_sub(1));
        Ok(())
    }

    /// Are there changes since the last export?
    pub fn unexported(&self) -> bool {
        self.exported.as_ref() != Some(&self.params)
    }

    /// The effective ε: the one asked for, else the automatic one.
    pub fn epsilon(&self) -> f64 {
        self.params.threshold.unwrap_or(self.seg.threshold)
    }

    /// The selected segment (`None` only if there are no segments).
    pub fn selected_segment(&self) -> Option<&SegmentInfo> {
        self.seg.segments.get(self.selected)
    }

    /// Is a re-prepare (after a flip) still awaited? Then `seg` and `unrolled` show the old
    /// orientation, and edits other than undo, redo and flip wait.
    pub fn reprepare_pending(&self) -> bool {
        Params::fields_of(Stage::Prepare).any(|f| self.params.differs(&self.prep_params, f))
    }

    /// Installs a re-prepared model (after [`Effect::Reprepare`]) and recomputes. A model of
    /// the wrong orientation (a stale job: the flip was undone meanwhile) is dropped. Returns
    /// the effects to run next (the preview of the new state, when shown).
    pub fn prepared(&mut self, prep: Arc<Prepared>) -> Vec<Effect> {
        let reversed = prep.axis.direction.dot(self.prep.axis.direction) < 0.0;
        let its_flip = self.prep_params.flip != reversed;
        if its_flip != self.params.flip {
            return Vec::new();
        }
        let old = std::mem::replace(&mut self.prep, prep);
        let its_params = Params {
            flip: its_flip,
            ..self.prep_params.clone()
        };
        let old_params = std::mem::replace(&mut self.prep_params, its_params);
        if self.busy.as_deref() == Some(REPREPARE_BUSY) {
            self.busy = None;
        }
        if let Err(e) = self.recompute() {
            self.prep = old;
            self.prep_params = old_params;
            self.message = format!("the flipped model cannot be segmented: {e}");
            return Vec::new();
        }
        if let Some(h) = self.focus_after_prepare.take() {
            self.select_at(h);
        }
        self.dimensions = dimensions(&self.prep, &self.params);
        self.message = format!("flipped: {}", self.summary());
        self.preview_effects()
    }

    /// Records a finished export of the current parameters and lists the files written.
    pub fn exported_to(&mut self, outputs: &potroll::io::output::export::Outputs) {
        self.exported = Some(self.params.clone());
        self.confirm_quit = false;
        let all = outputs.all();
        let dir = all[0].parent();
        let same_dir = all.iter().all(|p| p.parent() == dir);
        let names: Vec<String> = all
            .iter()
            .enumerate()
            .map(|(k, p)| match p.file_name() {
                Some(name) if same_dir && k > 0 => name.to_string_lossy().into_owned(),
                _ => p.display().to_string(),
            })
            .collect();
        self.message = format!("exported {}", names.join(" · "));
    }

    /// The pot's height tolerance for matching cut heights.
    fn tolerance(&self) -> f64 {
        CUT_MATCH_FRAC * self.prep.height
    }

    /// Selects the segment holding height `h` (the nearest one when none does).
    fn select_at(&mut self, h: f64) {
        let distance = |s: &SegmentInfo| {
            if h < s.bottom {
                s.bottom - h
            } else if h > s.top {
                h - s.top
            } else {
                0.0
            }
        };
        if let Some((k, _)) = self
            .seg
            .segments
            .iter()
            .enumerate()
            .min_by(|a, b| distance(a.1).total_cmp(&distance(b.1)))
        {
            self.selected = k;
        }
    }

    /// The middle height of the selected segment.
    fn selection_middle(&self) -> Option<f64> {
        self.selected_segment().map(|s| 0.5 * (s.bottom + s.top))
    }

    /// "6 crossings, 2 cuts, 3 fragments" ([`Segmentation::summary`], as the CLI says it).
    fn summary(&self) -> String {
        self.seg.summary()
    }

    /// A new preview generation, and its effect when the preview is shown.
    fn preview_effects(&mut self) -> Vec<Effect> {
        self.preview_generation += 1;
        if self.show_preview {
            vec![Effect::RenderPreview {
                generation: self.preview_generation,
            }]
        } else {
            Vec::new()
        }
    }

    /// Makes `params` current: recomputes, or asks for a re-prepare when its orientation
    /// differs from `prep`'s. `focus` (a height of the segmentation on screen) is selected
    /// afterwards. On a failed recomputation the old parameters are restored and the error
    /// returned.
    fn install(&mut self, params: Params, focus: Option<f64>) -> Result<Vec<Effect>, String> {
        let old = std::mem::replace(&mut self.params, params);
        if self.reprepare_pending() {
            self.busy = Some(REPREPARE_BUSY.to_string());
            // `focus` is a height of the orientation on screen; the new model is upside down.
            self.focus_after_prepare = focus.map(|h| self.prep.height - h);
            self.preview_generation += 1;
            return Ok(vec![Effect::SaveSession, Effect::Reprepare]);
        }
        if self.busy.as_deref() == Some(REPREPARE_BUSY) {
            self.busy = None;
        }
        self.focus_after_prepare = None;
        if let Err(e) = self.recompute() {
            self.params = old;
            return Err(e.to_string());
        }
        if let Some(h) = focus {
            self.select_at(h);
        }
        let mut effects = vec![Effect::SaveSession];
        effects.extend(self.preview_effects());
        Ok(effects)
    }
}

/// A planned edit: the new parameters, what to say, and the height to select afterwards.
struct Plan {
    params: Params,
    message: String,
    focus: Option<f64>,
}

/// Applies `action` to `app` and returns what the runtime must do (see the module doc).
pub fn update(app: &mut App, action: Action) -> Vec<Effect> {
    if action != Action::Quit {
        app.confirm_quit = false;
    }
    let last = app.seg.segments.len().saturating_sub(1);
    match action {
        Action::SelectUp => {
            app.selected = (app.selected + 1).min(last);
            Vec::new()
        }
        Action::SelectDown => {
            app.selected = app.selected.saturating_sub(1).min(last);
            Vec::new()
        }
        Action::Help => {
            app.show_help = !app.show_help;
            Vec::new()
        }
        Action::TogglePreview => {
            app.show_preview = !app.show_preview;
            let stale = app
                .preview
                .as_ref()
                .is_none_or(|p| p.generation != app.preview_generation);
            if app.show_preview && stale && !app.reprepare_pending() {
                vec![Effect::RenderPreview {
                    generation: app.preview_generation,
                }]
            } else {
                Vec::new()
            }
        }
        Action::CycleGraphics => {
            let next = next_mode(&app.graphics_modes, app.graphics);
            if next == app.graphics {
                app.message = app.graphics_note.clone().unwrap_or_else(|| {
                    "the preview can only use half blocks here (the terminal offered no \
                     graphics; --graphics kitty|sixel forces one)"
                        .into()
                });
                return Vec::new();
            }
            app.graphics = next;
            app.message = format!("preview: {}", next.name());
            // A new generation: the image for the new drawing is asked for (when shown).
            if app.reprepare_pending() {
                Vec::new()
            } else {
                app.preview_effects()
            }
        }
        Action::Export => {
            if app.reprepare_pending() {
                app.message = format!("wait: {REPREPARE_BUSY}");
                Vec::new()
            } else {
                app.message = "exporting…".into();
                vec![Effect::Export]
            }
        }
        Action::Quit => {
            if app.unexported() && !app.confirm_quit {
                app.confirm_quit = true;
                app.message = "unexported changes: press q again to quit, e to export".into();
                Vec::new()
            } else {
                app.should_quit = true;
                vec![Effect::Quit]
            }
        }
        Action::ForceQuit => {
            app.should_quit = true;
            vec![Effect::Quit]
        }
        Action::Undo => step_history(app, true),
        Action::Redo => step_history(app, false),
        _ => {
            if app.reprepare_pending() && action != Action::Flip {
                app.message = format!("wait: {REPREPARE_BUSY}");
                return Vec::new();
            }
            match plan(app, action) {
                Err(message) => {
                    app.message = message;
                    Vec::new()
                }
                Ok(plan) if plan.params == app.params => {
                    app.message = plan.message;
                    Vec::new()
                }
                Ok(plan) => {
                    let old = app.params.clone();
                    match app.install(plan.params, plan.focus) {
                        Ok(effects) => {
                            app.undo.push(old);
                            app.redo.clear();
                            app.message = if app.reprepare_pending() {
                                plan.message
                            } else {
                                format!("{}: {}", plan.message, app.summary())
                            };
                            effects
                        }
                        Err(e) => {
                            app.message = e;
                            Vec::new()
                        }
                    }
                }
            }
        }
    }
}

/// Undo (`back`) or redo: swaps the current parameters with the top of one stack.
fn step_history(app: &mut App, back: bool) -> Vec<Effect> {
    let (from, word) = if back {
        (&mut app.undo, "undo")
    } else {
        (&mut app.redo, "redo")
    };
    let Some(params) = from.pop() else {
        app.message = format!("nothing to {word}");
        return Vec::new();
    };
    let focus = app.selection_middle();
    let current = app.params.clone();
    match app.install(params.clone(), focus) {
        Ok(effects) => {
            if back {
                app.redo.push(current);
            } else {
                app.undo.push(current);
            }
            app.message = if app.reprepare_pending() {
                format!("{word}: {REPREPARE_BUSY}")
            } else {
                format!("{word}: {}", app.summary())
            };
            effects
        }
        Err(e) => {
            if back {
                app.undo.push(params);
            } else {
                app.redo.push(params);
            }
            app.message = e;
            Vec::new()
        }
    }
}

/// The unit name of the pot's heights.
/// How the status line and the header name a segmentation mode.
pub(crate) fn segment_mode_name(mode: SegmentMode) -> &'static str {
    match mode {
        SegmentMode::Fidelity => "for fidelity",
        SegmentMode::Paper => "the paper's rule",
    }
}

fn unit_name(units: Units) -> &'static str {
    match units {
        Units::Mm => "mm",
        Units::Cm => "cm",
        Units::M => "m",
    }
}

/// Removes every height of `list` within `tol` of `h`.
fn unlist(list: &mut Vec<f64>, h: f64, tol: f64) {
    list.retain(|c| (c - h).abs() > tol);
}

/// The dimensions of `prep` as the sheet prints them: from the same profile, in the same
/// words ([`potroll::drawing::sheet::dimension_texts`]).
fn dimensions(prep: &Prepared, params: &Params) -> [String; 3] {
    let profile = potroll::pipeline::profile(prep, params);
    potroll::drawing::sheet::dimension_texts(&profile, prep.units.mm_per_unit())
}

/// Adds `h` to `list` unless a height within `tol` is there already.
fn enlist(list: &mut Vec<f64>, h: f64, height: f64) {
    if !cut_listed(list, h, height) {
        list.push(h);
    }
}

/// Switches the raw cut at `h` off (merging the segments on either side).
fn disable(params: &mut Params, h: f64, height: f64) {
    unlist(&mut params.kept_cuts, h, CUT_MATCH_FRAC * height);
    enlist(&mut params.disabled_cuts, h, height);
}

/// Switches the raw cut at `h` on and protects it from the automatic merge.
fn enable(params: &mut Params, h: f64, height: f64) {
    unlist(&mut params.disabled_cuts, h, CUT_MATCH_FRAC * height);
    enlist(&mut params.kept_cuts, h, height);
}

/// Turns the index merges of `params` into the crossings they switch off in `seg` (the
/// segmentation of `params`, see [`crate::pipeline::segment`]), so that they survive
/// changes of ε.
fn absorb_index_merges(params: &mut Params, seg: &Segmentation, height: f64) {
    if params.merges.is_empty() {
        return;
    }
    for &h in &seg.merged_off {
        enlist(&mut params.disabled_cuts, h, height);
    }
    params.merges.clear();
}

/// The edit `action` makes to the current state, or why it makes none.
fn plan(app: &App, action: Action) -> Result<Plan, String> {
    let height = app.prep.height;
    let tol = app.tolerance();
    let unit = unit_name(app.prep.units);
    let mut params = app.params.clone();
    let middle = app.selection_middle();
    let segments = &app.seg.segments;
    let i = app.selected.min(segments.len().saturating_sub(1));
    let selection = segments.get(i).ok_or("there is no fragment")?;
    let eps = |step: f64| -> Result<Plan, String> {
        let old = app.epsilon();
        let new = (old + step).clamp(0.0, 1.0);
        if new == old {
            return Err(format!(
                "ε is already at {}",
                if step > 0.0 {
                    "its maximum 1"
                } else {
                    "its minimum 0"
                }
            ));
        }
        let mut params = app.params.clone();
        absorb_index_merges(&mut params, &app.seg, height);
        params.threshold = Some(new);
        Ok(Plan {
            params,
            message: format!(
                "ε {new:.3} (automatic {:.3})",
                auto_threshold(app.prep.curves(app.seg.mode).1)
            ),
            focus: middle,
        })
    };
    // The raw cuts strictly between heights `lo` and `hi`.
    let inside = |lo: f64, hi: f64| -> Vec<f64> {
        app.seg
            .raw_cuts
            .iter()
            .copied()
            .filter(|&h| h > lo + tol && h < hi - tol)
            .collect()
    };
    // Keeps the active cuts bounding `s` from the automatic merge, so that a plain piece at
    // an end of `s` is not absorbed by the neighbour across it.
    let protect = |params: &mut Params, s: &SegmentInfo| {
        for h in [s.bottom, s.top] {
            if cut_listed(&app.seg.cuts, h, height) {
                unlist(&mut params.disabled_cuts, h, tol);
                enlist(&mut params.kept_cuts, h, height);
            }
        }
    };
    // Merges segments `lo` and `lo + 1`: every raw cut inside them is switched off, so the
    // two become one whatever the automatic merge would do with their plain pieces.
    let merge_up = |mut params: Params, lo: usize, what: &str| -> Result<Plan, String> {
        let (Some(a), Some(b)) = (segments.get(lo), segments.get(lo + 1)) else {
            return Err("no such neighbour to merge with".into());
        };
        for h in inside(a.bottom, b.top) {
            disable(&mut params, h, height);
        }
        Ok(Plan {
            params,
            message: format!("{what}: cut at {:.1} {unit} switched off", a.top),
            focus: Some(0.5 * (a.bottom + b.top)),
        })
    };
    let merge_below = |params: Params, what: &str| -> Result<Plan, String> {
        match i.checked_sub(1) {
            Some(lo) => merge_up(params, lo, what),
            None => Err("the bottom fragment has no fragment below to merge with".into()),
        }
    };
    let merge_above = |params: Params, what: &str| -> Result<Plan, String> {
        if i + 1 < segments.len() {
            merge_up(params, i, what)
        } else {
            Err("the top fragment has no fragment above to merge with".into())
        }
    };
    // Every edit may renumber the fragments the index merges name (ε, Eq. 6 on or off, the
    // surface model's fits), so they become heights first.
    absorb_index_merges(&mut params, &app.seg, height);
    match action {
        Action::EpsUp => eps(EPS_STEP),
        Action::EpsDown => eps(-EPS_STEP),
        Action::EpsUpFine => eps(EPS_FINE_STEP),
        Action::EpsDownFine => eps(-EPS_FINE_STEP),
        Action::MergeBelow => merge_below(params, "merged with the fragment below"),
        Action::MergeAbove => merge_above(params, "merged with the fragment above"),
        Action::MergeEq6 => {
            let radii: Vec<f64> = segments
                .iter()
                .map(|s| 0.5 * (s.frustum.bottom.y + s.frustum.top.y))
                .collect();
            match eq6_neighbour(&radii, i) {
                None => Err("a single fragment has no neighbour to merge with".into()),
                Some(j) if j < i => merge_below(
                    params,
                    &format!(
                        "Eq. 6: merged with the fragment below (mean radius {:.1} vs {:.1} {unit})",
                        radii[j], radii[i]
                    ),
                ),
                Some(j) => merge_above(
                    params,
                    &format!(
                        "Eq. 6: merged with the fragment above (mean radius {:.1} vs {:.1} {unit})",
                        radii[j], radii[i]
                    ),
                ),
            }
        }
        Action::Split => {
            let cuts = inside(selection.bottom, selection.top);
            if cuts.is_empty() {
                return Err(format!(
                    "fragment {i} is not merged: there is nothing to split"
                ));
            }
            for &h in &cuts {
                enable(&mut params, h, height);
            }
            protect(&mut params, selection);
            Ok(Plan {
                params,
                message: format!(
                    "fragment {i} split at {} crossing{}",
                    cuts.len(),
                    if cuts.len() == 1 { "" } else { "s" }
                ),
                focus: middle,
            })
        }
        Action::ToggleCut => {
            let Some(&h) = app
                .seg
                .raw_cuts
                .iter()
                .find(|&&h| h > selection.bottom + tol)
            else {
                return Err(format!("there is no crossing above fragment {i}'s bottom"));
            };
            if h >= selection.top - tol {
                // The selection's top: merge with the segment above.
                let plan = merge_above(params, "toggled")?;
                return Ok(Plan {
                    message: format!("cut at {h:.1} {unit} switched off"),
                    ..plan
                });
            }
            // Inside a merged selection: split it at `h` only; both parts keep the rest.
            for c in inside(selection.bottom, selection.top) {
                if c == h {
                    enable(&mut params, c, height);
                } else {
                    disable(&mut params, c, height);
                }
            }
            protect(&mut params, selection);
            Ok(Plan {
                params,
                message: format!("cut at {h:.1} {unit} switched on"),
                focus: Some(0.5 * (selection.bottom + h)),
            })
        }
        Action::AutoMerge => {
            params.auto_merge = !params.auto_merge;
            let state = if params.auto_merge { "on" } else { "off" };
            let note = match (params.segment, params.model) {
                (SegmentMode::Fidelity, SurfaceModel::Frustum) => {
                    " (Eq. 6 merges with the paper's cuts only: s switches)"
                }
                _ => "",
            };
            Ok(Plan {
                params,
                message: format!("automatic merging {state}{note}"),
                focus: middle,
            })
        }
        Action::CycleSegment => {
            params.segment = match params.segment {
                SegmentMode::Fidelity => SegmentMode::Paper,
                SegmentMode::Paper => SegmentMode::Fidelity,
            };
            Ok(Plan {
                message: format!("cuts: {}", segment_mode_name(params.segment)),
                params,
                focus: middle,
            })
        }
        Action::SeamLeft | Action::SeamRight => {
            let step = if action == Action::SeamLeft {
                -SEAM_STEP_DEG
            } else {
                SEAM_STEP_DEG
            };
            params.seam_deg = (params.seam_deg + step).rem_euclid(360.0);
            Ok(Plan {
                message: format!("seam at {:.0}°", params.seam_deg),
                params,
                focus: middle,
            })
        }
        Action::CycleModel => {
            params.model = match params.model {
                SurfaceModel::Frustum => SurfaceModel::Cylinder,
                SurfaceModel::Cylinder => SurfaceModel::PiecewiseCylinder,
                SurfaceModel::PiecewiseCylinder => SurfaceModel::Frustum,
            };
            let name = match params.model {
                SurfaceModel::Frustum => "frustum",
                SurfaceModel::Cylinder => "cylinder",
                SurfaceModel::PiecewiseCylinder => "piecewise cylinder",
            };
            Ok(Plan {
                params,
                message: format!("model: {name}"),
                focus: middle,
            })
        }
        Action::Flip => {
            params.flip = !params.flip;
            for h in params
                .disabled_cuts
                .iter_mut()
                .chain(params.kept_cuts.iter_mut())
            {
                *h = height - *h;
            }
            Ok(Plan {
                params,
                message: format!("flipping: {REPREPARE_BUSY}"),
                focus: middle,
            })
        }
        // Handled in `update`.
        Action::SelectUp
        | Action::SelectDown
        | Action::TogglePreview
        | Action::CycleGraphics
        | Action::Export
        | Action::Undo
        | Action::Redo
        | Action::Help
        | Action::Quit
        | Action::ForceQuit => Err(String::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use potroll::segment::threshold::find_cuts;
    use std::sync::OnceLock;

    /// The paper's rule: these tests follow its Eq. 1 cuts and Eq. 6 merges.
    fn params() -> Params {
        crate::app::tui::testkit::vase_params()
    }

    /// The vase prepared once per orientation.
    fn prep(flip: bool) -> Arc<Prepared> {
        static UP: OnceLock<Arc<Prepared>> = OnceLock::new();
        static DOWN: OnceLock<Arc<Prepared>> = OnceLock::new();
        let cell = if flip { &DOWN } else { &UP };
        cell.get_or_init(|| {
            let p = Params { flip, ..params() };
            Arc::new(crate::app::tui::testkit::prepared_vase("vase", &p))
        })
        .clone()
    }

    fn app_with(params: Params) -> App {
        crate::app::tui::testkit::app_of(prep(params.flip), params)
    }

    fn fresh() -> App {
        app_with(params())
    }

    /// The cut heights and merged raw segments of a segmentation.
    fn shape(seg: &Segmentation) -> (Vec<f64>, Vec<Vec<usize>>) {
        (
            seg.cuts.clone(),
            seg.segments.iter().map(|s| s.merged_from.clone()).collect(),
        )
    }

    fn min_band(app: &App) -> f64 {
        app.params.min_band_pct / 100.0 * app.prep.height
    }

    #[test]
    fn eps_steps_move_from_the_automatic_value_and_match_eq1() {
        let mut app = fresh();
        let auto = app.seg.threshold;
        assert_eq!(app.epsilon(), auto);
        let effects = update(&mut app, Action::EpsUp);
        assert_eq!(
            effects,
            vec![Effect::SaveSession, Effect::RenderPreview { generation: 1 }]
        );
        assert_eq!(app.params.threshold, Some(auto + EPS_STEP));
        assert_eq!(app.epsilon(), auto + EPS_STEP);
        assert!(app.message.contains(&format!("ε {:.3}", auto + EPS_STEP)));
        assert!(
            app.message
                .contains(&format!("{} cuts", app.seg.cuts.len()))
        );
        update(&mut app, Action::EpsDownFine);
        assert_eq!(app.epsilon(), auto + EPS_STEP - EPS_FINE_STEP);
        update(&mut app, Action::EpsUpFine);
        update(&mut app, Action::EpsDown);
        assert!((app.epsilon() - auto).abs() < 1e-12);
        // Walk ε up and down: raw cuts are exactly Eq. 1's, fewer as ε rises on this pot.
        let mut app = app_with(Params {
            threshold: Some(0.06),
            ..params()
        });
        let mb = min_band(&app);
        for (action, rising) in [
            (Action::EpsUp, true),
            (Action::EpsUpFine, true),
            (Action::EpsDown, false),
            (Action::EpsDownFine, false),
        ] {
            for _ in 0..6 {
                let before = app.seg.raw_cuts.len();
                update(&mut app, action);
                let eps = app.epsilon();
                assert_eq!(
                    app.seg.raw_cuts,
                    find_cuts(app.prep.curves(app.seg.mode).1, eps, mb)
                );
                let after = app.seg.raw_cuts.len();
                if rising {
                    assert!(after <= before, "ε {eps}: {before} → {after}");
                } else {
                    assert!(after >= before, "ε {eps}: {before} → {after}");
                }
            }
        }
        assert_eq!(app.undo.len(), 24);
    }

    #[test]
    fn eps_above_the_curve_leaves_one_segment_and_stops_at_one() {
        let mut app = app_with(Params {
            threshold: Some(0.9),
            ..params()
        });
        for _ in 0..10 {
            update(&mut app, Action::EpsUp);
        }
        assert_eq!(app.epsilon(), 1.0);
        assert!(app.seg.raw_cuts.is_empty());
        assert_eq!(app.seg.segments.len(), 1);
        let undo = app.undo.len();
        assert_eq!(undo, 5, "0.9 → 1 in five steps, then no more changes");
        assert!(update(&mut app, Action::EpsUp).is_empty());
        assert!(app.message.contains("maximum"), "{}", app.message);
        assert_eq!(app.undo.len(), undo);
    }

    #[test]
    fn merges_switch_a_cut_off_by_height_and_keep_the_selection() {
        let mut app = app_with(Params {
            auto_merge: false,
            ..params()
        });
        let n = app.seg.segments.len();
        assert_eq!(n, app.seg.raw_cuts.len() + 1);
        assert!(n >= 4, "{n}");
        app.selected = 2;
        let top = app.seg.segments[2].top;
        update(&mut app, Action::MergeAbove);
        assert_eq!(app.params.disabled_cuts, vec![top]);
        assert_eq!(app.seg.segments.len(), n - 1);
        assert_eq!(app.selected, 2);
        assert_eq!(app.seg.segments[2].merged_from, vec![2, 3]);
        assert!(app.message.contains("switched off"), "{}", app.message);
        // `[` merges with the segment below: selection moves onto the merged one.
        update(&mut app, Action::MergeBelow);
        assert_eq!(app.seg.segments.len(), n - 2);
        assert_eq!(app.selected, 1);
        assert_eq!(app.seg.segments[1].merged_from, vec![1, 2, 3]);
        // The merge survives an ε change that moves the cuts a little.
        update(&mut app, Action::EpsDownFine);
        assert_eq!(app.seg.segments.len(), n - 2);
        assert_eq!(app.seg.segments[1].merged_from, vec![1, 2, 3]);
        // Split restores the raw segments and keeps the cuts.
        update(&mut app, Action::Split);
        assert_eq!(app.seg.segments.len(), n);
        assert!(app.params.disabled_cuts.is_empty());
        // The two inner cuts and the two bounding the split segment.
        assert_eq!(app.params.kept_cuts.len(), 4);
        assert!(
            app.message.contains("split at 2 crossings"),
            "{}",
            app.message
        );
        // Nothing to split now.
        let undo = app.undo.len();
        assert!(update(&mut app, Action::Split).is_empty());
        assert!(app.message.contains("nothing to split"), "{}", app.message);
        assert_eq!(app.undo.len(), undo);
    }

    #[test]
    fn merge_at_the_ends_only_says_why() {
        let mut app = fresh();
        let before = app.params.clone();
        app.selected = 0;
        assert!(update(&mut app, Action::MergeBelow).is_empty());
        assert!(app.message.contains("bottom fragment"), "{}", app.message);
        app.selected = app.seg.segments.len() - 1;
        assert!(update(&mut app, Action::MergeAbove).is_empty());
        assert!(app.message.contains("top fragment"), "{}", app.message);
        assert_eq!(app.params, before);
        assert!(app.undo.is_empty());
    }

    #[test]
    fn eq6_merge_goes_to_the_nearer_mean_radius_with_auto_merge_on() {
        let mut app = fresh();
        let n = app.seg.segments.len();
        assert!(n >= 3, "{n}");
        let radii: Vec<f64> = app
            .seg
            .segments
            .iter()
            .map(|s| 0.5 * (s.frustum.bottom.y + s.frustum.top.y))
            .collect();
        app.selected = 1;
        let j = eq6_neighbour(&radii, 1).unwrap();
        let (lo, hi) = (1.min(j), 1.max(j));
        let covers: Vec<usize> = app.seg.segments[lo]
            .merged_from
            .iter()
            .chain(&app.seg.segments[hi].merged_from)
            .copied()
            .collect();
        let (bottom, top) = (app.seg.segments[lo].bottom, app.seg.segments[hi].top);
        let inner: Vec<f64> = app
            .seg
            .raw_cuts
            .iter()
            .copied()
            .filter(|&h| h > bottom && h < top)
            .collect();
        assert!(inner.contains(&app.seg.segments[lo].top));
        update(&mut app, Action::MergeEq6);
        assert_eq!(app.params.disabled_cuts, inner);
        assert_eq!(app.seg.segments.len(), n - 1);
        assert_eq!(app.selected, lo);
        assert_eq!(app.seg.segments[lo].merged_from, covers);
        assert!(app.message.starts_with("Eq. 6"), "{}", app.message);
    }

    #[test]
    fn split_of_an_auto_merged_segment_protects_its_cuts() {
        let mut app = fresh();
        let n = app.seg.segments.len();
        let s = app.seg.segments[0].clone();
        assert!(s.merged_from.len() >= 2, "{:?}", s.merged_from);
        update(&mut app, Action::Split);
        assert_eq!(app.seg.segments.len(), n + s.merged_from.len() - 1);
        for (k, raw) in s.merged_from.iter().enumerate() {
            assert_eq!(app.seg.segments[k].merged_from, vec![*raw]);
        }
        // The inner cuts, and the top one (the bottom is the foot).
        assert_eq!(app.params.kept_cuts.len(), s.merged_from.len());
        assert_eq!(app.params.kept_cuts.last(), Some(&s.top));
    }

    #[test]
    fn toggling_a_cut_twice_gives_the_same_segmentation() {
        for auto_merge in [true, false] {
            let base = app_with(Params {
                auto_merge,
                ..params()
            });
            for k in 0..base.seg.segments.len() {
                let mut app = app_with(base.params.clone());
                app.selected = k;
                let start = shape(&app.seg);
                update(&mut app, Action::ToggleCut);
                if app.undo.is_empty() {
                    // The top segment of a pot with no cut inside it.
                    assert!(app.message.contains("no crossing above"), "{}", app.message);
                    continue;
                }
                assert_ne!(shape(&app.seg), start, "{auto_merge} {k}");
                update(&mut app, Action::ToggleCut);
                assert_eq!(shape(&app.seg), start, "{auto_merge} {k}: {}", app.message);
                assert_eq!(app.selected, k);
            }
        }
        // Inside a merged segment `t` switches its lowest inner cut on.
        let mut app = fresh();
        let s = app.seg.segments[0].clone();
        let inner = app.seg.raw_cuts[0];
        assert!(inner < s.top);
        update(&mut app, Action::ToggleCut);
        assert!(app.message.contains("switched on"), "{}", app.message);
        assert_eq!(app.seg.segments[0].top, inner);
        assert_eq!(app.params.kept_cuts, vec![inner, s.top]);
    }

    #[test]
    fn undo_and_redo_restore_exact_params_and_segmentation() {
        let mut app = fresh();
        let start = (app.params.clone(), shape(&app.seg));
        let actions = [
            Action::EpsDown,
            Action::MergeAbove,
            Action::SeamRight,
            Action::CycleModel,
            Action::AutoMerge,
            Action::Split,
        ];
        for a in actions {
            update(&mut app, a);
        }
        let end = (app.params.clone(), shape(&app.seg));
        assert_ne!(end.0, start.0);
        let n = app.undo.len();
        assert!(n >= 5, "{n}");
        for _ in 0..n {
            let effects = update(&mut app, Action::Undo);
            assert_eq!(effects[0], Effect::SaveSession);
        }
        assert_eq!((app.params.clone(), shape(&app.seg)), start);
        assert!(update(&mut app, Action::Undo).is_empty());
        assert!(app.message.contains("nothing to undo"));
        for _ in 0..n {
            update(&mut app, Action::Redo);
        }
        assert_eq!((app.params.clone(), shape(&app.seg)), end);
        // A new edit after an undo clears the redo stack.
        update(&mut app, Action::Undo);
        assert_eq!(app.redo.len(), 1);
        update(&mut app, Action::SeamLeft);
        assert!(app.redo.is_empty());
    }

    #[test]
    fn seam_model_and_auto_cycle() {
        let mut app = fresh();
        update(&mut app, Action::SeamLeft);
        assert_eq!(app.params.seam_deg, 345.0);
        update(&mut app, Action::SeamRight);
        update(&mut app, Action::SeamRight);
        assert_eq!(app.params.seam_deg, 15.0);
        assert!(app.message.contains("15°"));
        update(&mut app, Action::CycleModel);
        assert_eq!(app.params.model, SurfaceModel::Cylinder);
        assert_eq!(app.seg.segments.len(), 1);
        update(&mut app, Action::CycleModel);
        assert_eq!(app.params.model, SurfaceModel::PiecewiseCylinder);
        update(&mut app, Action::CycleModel);
        assert_eq!(app.params.model, SurfaceModel::Frustum);
        let merged = app.seg.segments.len();
        update(&mut app, Action::AutoMerge);
        assert!(!app.params.auto_merge);
        assert!(app.message.contains("off"));
        assert_eq!(app.seg.segments.len(), app.seg.raw_cuts.len() + 1);
        assert!(app.seg.segments.len() > merged);
        update(&mut app, Action::AutoMerge);
        assert_eq!(app.seg.segments.len(), merged);
    }

    #[test]
    fn s_switches_the_cuts_between_the_papers_rule_and_fidelity() {
        let mut app = fresh();
        assert_eq!(app.params.segment, SegmentMode::Paper);
        let paper = (app.seg.cuts.clone(), app.seg.segments.len());
        let effects = update(&mut app, Action::CycleSegment);
        assert_eq!(effects[0], Effect::SaveSession);
        assert_eq!(app.params.segment, SegmentMode::Fidelity);
        assert_eq!(app.seg.mode, SegmentMode::Fidelity);
        assert!(app.message.contains("for fidelity"), "{}", app.message);
        // The vase's cuts for fidelity are not the paper's (a different count of fragments),
        // and every fragment keeps the bound.
        assert_ne!((app.seg.cuts.clone(), app.seg.segments.len()), paper);
        for f in &app.unrolled.fragments {
            let d = f.distortion;
            assert!(d.l2 <= app.params.max_stretch + 1e-9, "{}", d.l2);
            assert_eq!(d.flipped, 0);
        }
        // Eq. 6 does nothing in this mode, and says so.
        update(&mut app, Action::AutoMerge);
        assert!(app.message.contains("paper's cuts only"), "{}", app.message);
        update(&mut app, Action::AutoMerge);
        update(&mut app, Action::CycleSegment);
        assert!(app.message.contains("paper's rule"), "{}", app.message);
        assert_eq!((app.seg.cuts.clone(), app.seg.segments.len()), paper);
        // Undo goes back to fidelity.
        update(&mut app, Action::Undo);
        assert_eq!(app.params.segment, SegmentMode::Fidelity);
    }

    #[test]
    fn index_merges_become_heights_at_the_first_edit() {
        let mut app = app_with(Params {
            auto_merge: false,
            merges: vec![(0, 1)],
            ..params()
        });
        let n = app.seg.segments.len();
        let cut = app.seg.raw_cuts[0];
        update(&mut app, Action::EpsDownFine);
        assert!(app.params.merges.is_empty());
        assert_eq!(app.params.disabled_cuts, vec![cut]);
        assert_eq!(app.seg.segments.len(), n);
        assert_eq!(app.seg.segments[0].merged_from, vec![0, 1]);
        // With the automatic merge on, a pair names fragments as the list shows them without
        // it (as `--merge` does), and the heights it becomes give the same fragments.
        let plain = fresh();
        let merged = |k: usize| plain.seg.segments[k].merged_from.clone();
        let mut app = app_with(Params {
            merges: vec![(1, 2)],
            ..params()
        });
        assert_eq!(app.seg.segments.len(), plain.seg.segments.len() - 1);
        assert_eq!(app.seg.segments[0].merged_from, merged(0));
        assert_eq!(
            app.seg.segments[1].merged_from,
            [merged(1), merged(2)].concat()
        );
        let (shown, off) = (shape(&app.seg), app.seg.merged_off.clone());
        assert!(!off.is_empty());
        app.selected = 1;
        update(&mut app, Action::SeamRight);
        assert!(app.params.merges.is_empty());
        assert_eq!(app.params.disabled_cuts, off);
        assert_eq!(shape(&app.seg), shown);
    }

    #[test]
    fn flip_mirrors_the_toggled_cuts_and_waits_for_the_model() {
        let mut app = app_with(Params {
            auto_merge: false,
            ..params()
        });
        let height = app.prep.height;
        let n = app.seg.segments.len();
        app.selected = 1;
        update(&mut app, Action::MergeAbove);
        let off = app.params.disabled_cuts[0];
        let effects = update(&mut app, Action::Flip);
        assert_eq!(effects, vec![Effect::SaveSession, Effect::Reprepare]);
        assert!(app.params.flip && app.reprepare_pending());
        assert_eq!(app.params.disabled_cuts, vec![height - off]);
        assert_eq!(app.busy.as_deref(), Some(REPREPARE_BUSY));
        // Edits and export wait; a stale model is dropped.
        assert!(update(&mut app, Action::MergeBelow).is_empty());
        assert!(update(&mut app, Action::Export).is_empty());
        assert!(app.message.starts_with("wait"));
        assert!(app.prepared(prep(false)).is_empty());
        assert!(app.reprepare_pending());
        let effects = app.prepared(prep(true));
        assert!(!app.reprepare_pending());
        assert_eq!(app.busy, None);
        assert!(matches!(effects[..], [Effect::RenderPreview { .. }]));
        // The same physical cut is off: one segment fewer, the mirrored pair merged,
        // and the selection follows it.
        assert_eq!(app.seg.segments.len(), n - 1);
        let tol = CUT_MATCH_FRAC * height;
        assert!(
            !app.seg
                .cuts
                .iter()
                .any(|c| (c - (height - off)).abs() <= tol)
        );
        let sel = app.selected_segment().unwrap();
        assert!(sel.bottom < height - off && height - off < sel.top);
        assert_eq!(sel.merged_from.len(), 2);
        // Undo of the flip re-prepares again; flipping back mirrors the heights back.
        assert_eq!(
            update(&mut app, Action::Undo),
            vec![Effect::SaveSession, Effect::Reprepare]
        );
        assert_eq!(app.params.disabled_cuts, vec![off]);
        app.prepared(prep(false));
        assert_eq!(app.seg.segments.len(), n - 1);
        assert_eq!(app.selected, 1);
    }

    #[test]
    fn flipping_back_before_the_model_arrives_cancels_the_re_prepare() {
        let mut app = fresh();
        app.selected = 1;
        update(&mut app, Action::MergeAbove);
        let before = (app.params.clone(), shape(&app.seg));
        update(&mut app, Action::Flip);
        let effects = update(&mut app, Action::Flip);
        assert!(!app.reprepare_pending());
        assert_eq!(app.busy, None);
        assert_eq!(effects[0], Effect::SaveSession);
        assert!(!effects.contains(&Effect::Reprepare));
        assert!(!app.params.flip);
        let tol = CUT_MATCH_FRAC * app.prep.height;
        for (a, b) in app.params.disabled_cuts.iter().zip(&before.0.disabled_cuts) {
            assert!((a - b).abs() < tol * 1e-6);
        }
        assert_eq!(shape(&app.seg), before.1);
        assert_eq!(app.selected, 1);
        // The first job's model arrives late: dropped.
        assert!(app.prepared(prep(true)).is_empty());
        assert!(Arc::ptr_eq(&app.prep, &prep(false)));
    }

    #[test]
    fn quit_asks_once_when_unexported() {
        let mut app = fresh();
        // Nothing changed since opening: quits at once.
        assert!(!app.unexported());
        assert_eq!(update(&mut app, Action::Quit), vec![Effect::Quit]);
        let mut app = fresh();
        update(&mut app, Action::EpsUp);
        assert!(app.unexported());
        assert!(update(&mut app, Action::Quit).is_empty());
        assert!(app.confirm_quit && !app.should_quit);
        assert!(app.message.contains("press q again"));
        // Another key cancels the question.
        update(&mut app, Action::SelectUp);
        assert!(!app.confirm_quit);
        assert!(update(&mut app, Action::Quit).is_empty());
        assert_eq!(update(&mut app, Action::Quit), vec![Effect::Quit]);
        assert!(app.should_quit);
        // Exported: quits at once.
        let mut app = fresh();
        assert_eq!(update(&mut app, Action::Export), vec![Effect::Export]);
        let out = potroll::io::output::export::Outputs::new(std::path::Path::new("out"), "vase");
        app.exported_to(&out);
        assert!(!app.unexported());
        assert_eq!(
            app.message,
            "exported out/vase.potroll.svg · vase.potroll.png · vase.potroll.json · vase.potroll.obj"
        );
        assert_eq!(update(&mut app, Action::Quit), vec![Effect::Quit]);
        // Ctrl-c always quits, and a change after export asks again.
        let mut app = fresh();
        assert_eq!(update(&mut app, Action::ForceQuit), vec![Effect::Quit]);
        let mut app = fresh();
        app.exported_to(&out);
        update(&mut app, Action::SeamRight);
        assert!(update(&mut app, Action::Quit).is_empty());
    }

    #[test]
    fn g_cycles_the_preview_drawings_the_terminal_offers() {
        use crate::app::tui::graphics::GraphicsMode as M;
        let mut app = fresh();
        // Half blocks only: `g` says why and changes nothing.
        let g0 = app.preview_generation;
        assert!(update(&mut app, Action::CycleGraphics).is_empty());
        assert_eq!((app.graphics, app.preview_generation), (M::Blocks, g0));
        assert!(app.message.contains("half blocks"), "{}", app.message);
        app.graphics_modes = vec![M::Blocks, M::Kitty, M::Sixel];
        let mut seen = Vec::new();
        for _ in 0..3 {
            let effects = update(&mut app, Action::CycleGraphics);
            seen.push(app.graphics);
            assert_eq!(
                effects,
                vec![Effect::RenderPreview {
                    generation: app.preview_generation
                }]
            );
            assert!(app.message.contains(app.graphics.name()));
        }
        assert_eq!(seen, [M::Kitty, M::Sixel, M::Blocks]);
        assert_eq!(app.preview_generation, g0 + 3);
        // Not an edit: nothing to undo or save, nothing unexported.
        assert!(app.undo.is_empty() && !app.unexported());
        // Hidden preview: the mode changes, nothing is rendered.
        update(&mut app, Action::TogglePreview);
        assert!(update(&mut app, Action::CycleGraphics).is_empty());
        assert_eq!(app.graphics, M::Kitty);
    }

    #[test]
    fn selection_help_and_preview() {
        let mut app = fresh();
        let n = app.seg.segments.len();
        for _ in 0..n + 2 {
            assert!(update(&mut app, Action::SelectUp).is_empty());
        }
        assert_eq!(app.selected, n - 1);
        for _ in 0..n + 2 {
            update(&mut app, Action::SelectDown);
        }
        assert_eq!(app.selected, 0);
        update(&mut app, Action::Help);
        assert!(app.show_help);
        update(&mut app, Action::Help);
        assert!(!app.show_help);
        // Hidden preview: changes save but render nothing; showing it renders the latest.
        update(&mut app, Action::TogglePreview);
        assert!(!app.show_preview);
        assert_eq!(
            update(&mut app, Action::SeamRight),
            vec![Effect::SaveSession]
        );
        assert_eq!(
            update(&mut app, Action::TogglePreview),
            vec![Effect::RenderPreview { generation: 1 }]
        );
        assert_eq!(
            update(&mut app, Action::SeamRight),
            vec![Effect::SaveSession, Effect::RenderPreview { generation: 2 }]
        );
    }
}
