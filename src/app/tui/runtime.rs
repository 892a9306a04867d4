//! The terminal runtime: raw mode and the alternate screen, restored on every exit path
//! (quit, error, panic — also in a rayon worker — and SIGTERM); the event loop; background
//! jobs reporting back by channel.
//!
//! Threads: the UI thread owns the terminal and the [`App`]; loading and preparing the model,
//! rendering the preview and exporting run on their own threads and send a `Msg` back. A
//! panic on another thread is caught there and shown on the message line; only a panic on
//! the UI thread ends the TUI (after restoring the terminal).

use crate::app::flags::hint_words;
use crate::app::session::{self, Session};
use crate::app::tui::app::{Action, App, Effect, update};
use crate::app::tui::graphics::{
    self, Detection, GraphicsChoice, GraphicsMode, LateReplies, Placement, late_window,
    parse_replies, query_terminal, query_timeout, reply_gap, should_query,
};
use crate::app::tui::keys;
use crate::app::tui::preview::GraphicsJob;
use crate::app::tui::preview::{self, PreviewImage, PreviewJob, panic_message};
use crate::app::tui::theme::{Theme, no_color_env};
use crate::app::tui::view;
use crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use crossterm::{cursor, execute, terminal};
use potroll::io::output::export::{Outputs, export_worded};
use potroll::io::{Loaded, load_model_objects, select_objects};
use potroll::pipeline::{Prepared, Timings, prepare};
use potroll::{Error, Result};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use ratatui::layout::Rect;
use std::io::Stdout;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Sender};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::{self, ThreadId};
use std::time::{Duration, Instant};

/// Options of `potroll tui`.
#[derive(Clone, Debug)]
pub struct TuiOptions {
    pub model: PathBuf,
    /// The session file the TUI autosaves to.
    pub session_path: PathBuf,
    /// Export folder.
    pub out_dir: PathBuf,
    /// Theme name (themes/NAME.toml, built in) or a path to a theme file.
    pub theme: Option<String>,
    /// The parameters to start from: a restored session merged with the command line
    /// (`session::merge`).
    pub params: potroll::params::Params,
    /// Whether `params` came from a restored session.
    pub restored: bool,
    /// How the preview may be drawn (`--graphics`).
    pub graphics: GraphicsChoice,
}

/// How often the loop wakes without input (spinner, signals, finished jobs).
const TICK: Duration = Duration::from_millis(100);

/// What the background threads report.
enum Msg {
    /// The loader moved on to another stage.
    Stage(&'static str),
    /// The model was loaded (kept for re-preparing after a flip).
    Loaded(Arc<Loaded>),
    /// `prepare` finished (first time, or after a flip).
    Prepared(std::result::Result<Box<Prepared>, String>),
    Preview(u64, std::result::Result<PreviewImage, String>),
    Exported(std::result::Result<(Outputs, Vec<potroll::Warning>), String>),
}

/// Runs the TUI until the user quits.
///
/// Everything that can fail before the screen is taken over is checked first (theme, model
/// file present; the caller restored the session), so those errors print as for any other
/// command.
pub fn run(options: TuiOptions) -> Result<()> {
    let theme = Theme::load(options.theme.as_deref(), no_color_env())?;
    let model = options.model.clone();
    if !model.is_file() {
        return Err(if model.is_dir() {
            Error::bad_model(&model, "is a folder, not a model file")
        } else {
            Error::io(
                &model,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            )
        });
    }
    let out_dir = options.out_dir.clone();
    let session_path = options.session_path.clone();
    let (params, restored) = (options.params.clone(), options.restored);

    let quit_signal = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
        signal_hook::consts::SIGINT,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&quit_signal))
            .map_err(|e| Error::io("signal handler", e))?;
    }
    spawn_signal_watchdog(Arc::clone(&quit_signal));
    // Background panics are reported by the job, not printed over the screen. Building the
    // global pool fails harmlessly when it already exists.
    let _ = rayon::ThreadPoolBuilder::new()
        .panic_handler(|p| record_background_panic(panic_message(&p)))
        .build_global();
    install_panic_hook();
    let mut guard = TerminalGuard::enter()?;
    // Asked in raw mode before the loop reads keys; whatever a terminal that does not
    // understand the query printed is cleared with the screen.
    let (detection, late_replies) = detect(options.graphics);
    let query_end = Instant::now();
    guard
        .terminal
        .clear()
        .map_err(|e| Error::io("terminal", e))?;
    let result = event_loop(
        &mut guard.terminal,
        &theme,
        Setup {
            model,
            session_path,
            out_dir,
            params,
            restored,
            detection,
            late_replies,
            query_end,
        },
        &quit_signal,
    );
    drop(guard);
    // An export still writing when the TUI ends (a quit, a signal) leaves no temporary behind:
    // the process is about to exit, and the registry stays locked until it does.
    potroll::io::output::atomic::remove_live_temporaries();
    // Back to the default hook: the terminal is ours no more.
    let _ = std::panic::take_hook();
    result
}

/// What the event loop starts from.
struct Setup {
    model: PathBuf,
    session_path: PathBuf,
    out_dir: PathBuf,
    params: potroll::params::Params,
    restored: bool,
    /// The preview drawings the terminal offers.
    detection: Detection,
    /// Keeps replies to the graphics query that come after the wait from the key handler.
    late_replies: LateReplies,
    /// When the graphics query ended (the filter's clock).
    query_end: Instant,
}

/// Asks the terminal which graphics it draws (unless `choice` or tmux rule it out) and
/// decides the preview modes; see [`graphics::decide`]. With them, the filter for replies
/// that come too late: open only when the terminal was asked and did not answer in time.
fn detect(choice: GraphicsChoice) -> (Detection, LateReplies) {
    let set = |k: &str| std::env::var_os(k).is_some_and(|v| !v.is_empty());
    let tmux = set("TMUX");
    let ssh = set("SSH_TTY") || set("SSH_CONNECTION");
    let asked = should_query(choice, tmux);
    let replies = asked
        .then(|| query_terminal(query_timeout(ssh)))
        .flatten()
        .map(|bytes| parse_replies(&bytes));
    let late = if asked && replies.is_none() {
        LateReplies::new(late_window(ssh), reply_gap(ssh))
    } else {
        LateReplies::closed()
    };
    let detection = graphics::decide(choice, tmux, replies.as_ref(), window_cell_px());
    (detection, late)
}

/// A cell's size in pixels from the tty's window size, when it reports pixels.
fn window_cell_px() -> Option<(u16, u16)> {
    let w = terminal::window_size().ok()?;
    if w.columns == 0 || w.rows == 0 {
        return None;
    }
    let cell = (w.width / w.columns, w.height / w.rows);
    (cell.0 > 0 && cell.1 > 0).then_some(cell)
}

/// Writes `bytes` to the terminal (nothing when empty).
fn write_terminal(bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    if bytes.is_empty() {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    out.write_all(bytes)
        .and_then(|()| out.flush())
        .map_err(|e| Error::io("terminal", e))
}

/// A Kitty image is on the screen (so that leaving deletes it).
static KITTY_SHOWN: AtomicBool = AtomicBool::new(false);

/// The jobs in flight (for the spinner and to refuse a second export).
#[derive(Default)]
struct Jobs {
    preparing: bool,
    preview: bool,
    exporting: bool,
}

impl Jobs {
    fn busy(&self) -> Option<String> {
        if self.preparing {
            Some("re-preparing the model".into())
        } else if self.exporting {
            Some("exporting".into())
        } else if self.preview {
            Some("rendering preview".into())
        } else {
            None
        }
    }
}

type Term = Terminal<CrosstermBackend<Stdout>>;

fn event_loop(
    terminal: &mut Term,
    theme: &Theme,
    setup: Setup,
    quit_signal: &AtomicBool,
) -> Result<()> {
    let (tx, rx) = mpsc::channel::<Msg>();
    let file = setup
        .model
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    spawn_loader(setup.model.clone(), setup.params.clone(), tx.clone());
    let (preview_tx, preview_rx) = mpsc::channel::<PreviewJob>();
    {
        let tx = tx.clone();
        thread::Builder::new()
            .name("potroll-preview".into())
            .spawn(move || {
                preview::worker(preview_rx, |generation, result| {
                    let _ = tx.send(Msg::Preview(generation, result));
                });
            })
            .map_err(|e| Error::io("preview thread", e))?;
    }
    let mut app: Option<App> = None;
    let mut loaded: Option<Arc<Loaded>> = None;
    let mut stage: &'static str = "loading";
    let mut loading_message = String::new();
    let mut jobs = Jobs::default();
    // The last preview asked for: (generation, width, height), to ask again on a resize only.
    let mut asked: Option<(u64, u32, u32)> = None;
    let mut tick = 0usize;
    let mut dirty = true;
    let mut placement = Placement::default();
    let mut late_replies = setup.late_replies;
    loop {
        if quit_signal.load(Ordering::Relaxed) {
            return Ok(());
        }
        if let Some(a) = app.as_mut() {
            a.busy = jobs.busy();
        }
        if dirty || jobs.busy().is_some() || app.is_none() {
            terminal
                .draw(|f| match &app {
                    Some(a) => view::view(f, a, theme, tick),
                    None => view::view_loading(f, &file, stage, &loading_message, theme, tick),
                })
                .map_err(|e| Error::io("terminal", e))?;
            dirty = false;
            let screen = screen(terminal);
            let want = app.as_ref().and_then(|a| view::graphic_shown(screen, a));
            write_terminal(&placement.update(want))?;
            KITTY_SHOWN.store(placement.kitty_shown(), Ordering::Relaxed);
        }
        // Held keys of a possible late reply shorten the wait: they go on when it runs out.
        let wait = late_replies
            .wait(setup.query_end.elapsed())
            .map_or(TICK, |w| w.min(TICK));
        let mut keys_in = Vec::new();
        if event::poll(wait).map_err(|e| Error::io("terminal", e))? {
            dirty = true;
            match event::read().map_err(|e| Error::io("terminal", e))? {
                Event::Key(k) if k.kind != KeyEventKind::Release => {
                    keys_in = late_replies.key(k, setup.query_end.elapsed());
                }
                Event::Resize(..) => {
                    // Ratatui clears the screen on the next draw: the image goes too.
                    write_terminal(&placement.forget())?;
                    KITTY_SHOWN.store(false, Ordering::Relaxed);
                    if let Some(a) = app.as_mut() {
                        if let Some(cell) = window_cell_px() {
                            a.cell_px = cell;
                        }
                        ask_preview(a, &preview_tx, &mut jobs, &mut asked, screen(terminal));
                    }
                }
                _ => {}
            }
        }
        keys_in.extend(late_replies.flush(setup.query_end.elapsed()));
        dirty |= !keys_in.is_empty();
        for k in keys_in {
            let ctrl_c =
                k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL);
            if ctrl_c {
                return Ok(());
            }
            let Some(a) = app.as_mut() else {
                if matches!(k.code, KeyCode::Char('q') | KeyCode::Esc) {
                    return Ok(());
                }
                continue;
            };
            let Some(action) = keys::action_for(&k) else {
                continue;
            };
            if action == Action::ForceQuit {
                return Ok(());
            }
            for effect in update(a, action) {
                let ctx = Ctx {
                    tx: &tx,
                    preview_tx: &preview_tx,
                    loaded: loaded.as_ref(),
                    jobs: &mut jobs,
                    asked: &mut asked,
                    screen: screen(terminal),
                };
                if run_effect(effect, a, ctx) {
                    return Ok(());
                }
            }
            if a.should_quit {
                return Ok(());
            }
        }
        while let Ok(msg) = rx.try_recv() {
            dirty = true;
            match msg {
                Msg::Stage(s) => stage = s,
                Msg::Loaded(l) => loaded = Some(l),
                Msg::Prepared(Err(e)) => {
                    if app.is_none() {
                        // The loader's errors already name the model: do not name it twice.
                        let named = format!("{}: ", setup.model.display());
                        let message = e.strip_prefix(&named).map_or(e.clone(), str::to_string);
                        return Err(Error::Degenerate {
                            path: setup.model.clone(),
                            message,
                        });
                    }
                    jobs.preparing = false;
                    if let Some(a) = app.as_mut() {
                        a.message = format!("error: {e}");
                    }
                }
                Msg::Prepared(Ok(prep)) => {
                    let prep = Arc::new(*prep);
                    match app.as_mut() {
                        Some(a) => {
                            jobs.preparing = false;
                            a.prepared(prep);
                            ask_preview(a, &preview_tx, &mut jobs, &mut asked, screen(terminal));
                        }
                        None => {
                            let mut a = App::new(
                                setup.model.clone(),
                                setup.session_path.clone(),
                                setup.out_dir.clone(),
                                Arc::clone(&prep),
                                setup.params.clone(),
                            )?;
                            a.graphics = setup.detection.initial;
                            a.graphics_modes = setup.detection.modes.clone();
                            a.cell_px = setup.detection.cell_px;
                            a.graphics_note = setup.detection.note.clone();
                            a.message = first_message(
                                &a,
                                &prep,
                                setup.restored,
                                setup.detection.warning.as_deref(),
                            );
                            ask_preview(
                                &mut a,
                                &preview_tx,
                                &mut jobs,
                                &mut asked,
                                screen(terminal),
                            );
                            app = Some(a);
                        }
                    }
                }
                Msg::Preview(generation, result) => {
                    let Some(a) = app.as_mut() else { continue };
                    // The newest job asked for is done: nothing is pending any more (even
                    // when its result is stale because the preview was hidden meanwhile).
                    if asked.is_none_or(|(g, _, _)| generation >= g) {
                        jobs.preview = false;
                    }
                    if generation < a.preview_generation {
                        continue;
                    }
                    match result {
                        Ok(img) => a.preview = Some(img),
                        Err(e) => a.message = format!("error: preview failed: {e}"),
                    }
                }
                Msg::Exported(result) => {
                    jobs.exporting = false;
                    let Some(a) = app.as_mut() else { continue };
                    match result {
                        Ok((outputs, warnings)) => {
                            a.exported_to(&outputs);
                            for w in warnings {
                                a.message
                                    .push_str(&format!(" · warning: {}", w.worded(hint_words)));
                            }
                        }
                        Err(e) => a.message = format!("error: export failed: {e}"),
                    }
                }
            }
        }
        if app.is_none() {
            loading_message = take_background_panic().unwrap_or(loading_message);
        }
        tick = tick.wrapping_add(1);
    }
}

/// The message shown once the model is ready; `graphics_warning`: a forced protocol the
/// terminal refused ([`Detection::warning`]).
fn first_message(
    app: &App,
    prep: &Prepared,
    restored: bool,
    graphics_warning: Option<&str>,
) -> String {
    let mut parts = Vec::new();
    if restored {
        parts.push(format!(
            "session restored from {}",
            app.session_path.display()
        ));
    }
    parts.extend(graphics_warning.map(str::to_string));
    // A unit guessed from the height (OBJ, PLY): said once, as the command line says it.
    parts.extend(
        prep.units_guess
            .as_ref()
            .map(|g| g.worded(hint_words).to_string()),
    );
    for w in &prep.warnings {
        parts.push(format!("warning: {}", w.worded(hint_words)));
    }
    if parts.is_empty() {
        parts.push("ready: ↑↓ select, +/- move ε, e export, ? help".into());
    }
    parts.join(" · ")
}

fn screen(terminal: &Term) -> Rect {
    terminal
        .size()
        .map(|s| Rect::new(0, 0, s.width, s.height))
        .unwrap_or_default()
}

/// What an effect needs besides the app.
struct Ctx<'a> {
    tx: &'a Sender<Msg>,
    preview_tx: &'a Sender<PreviewJob>,
    loaded: Option<&'a Arc<Loaded>>,
    jobs: &'a mut Jobs,
    asked: &'a mut Option<(u64, u32, u32)>,
    screen: Rect,
}

/// Runs one effect; true when the TUI must end.
fn run_effect(effect: Effect, app: &mut App, ctx: Ctx) -> bool {
    match effect {
        Effect::Quit => return true,
        Effect::SaveSession => {
            let s = Session::new(&app.model_path, app.params.clone());
            if let Err(e) = session::save(&app.session_path, &s) {
                app.message = format!("error: session not saved: {e}");
            }
        }
        Effect::RenderPreview { .. } => {
            ask_preview(app, ctx.preview_tx, ctx.jobs, ctx.asked, ctx.screen);
        }
        Effect::Reprepare => {
            let Some(loaded) = ctx.loaded.cloned() else {
                app.message = "error: the model is not loaded yet".into();
                return false;
            };
            ctx.jobs.preparing = true;
            let (tx, path, params) = (ctx.tx.clone(), app.model_path.clone(), app.params.clone());
            spawn("potroll-prepare", move || {
                let r = caught(|| {
                    prepare(&path, (*loaded).clone(), &params)
                        .map(Box::new)
                        .map_err(|e| e.to_string())
                });
                let _ = tx.send(Msg::Prepared(r));
            });
        }
        Effect::Export => {
            if ctx.jobs.exporting {
                app.message = "an export is already running".into();
                return false;
            }
            ctx.jobs.exporting = true;
            let tx = ctx.tx.clone();
            let (prep, seg, params, dir) = (
                Arc::clone(&app.prep),
                app.seg.clone(),
                app.params.clone(),
                app.out_dir.clone(),
            );
            let name = app
                .model_path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "model".into());
            let model = app.model_path.clone();
            spawn("potroll-export", move || {
                let r = caught(|| {
                    // The screen's rollout has no corner-angle or area errors; the report wants
                    // them: developed again, measured in full (what `potroll unroll` does).
                    let unrolled = potroll::pipeline::unroll_all(&prep, &seg, &params);
                    std::fs::create_dir_all(&dir)
                        .map_err(|e| Error::io(&dir, e))
                        .and_then(|()| {
                            export_worded(
                                &prep,
                                &seg,
                                &unrolled,
                                &params,
                                &dir,
                                &name,
                                Timings::default(),
                                hint_words,
                            )
                        })
                        .and_then(|done| {
                            // The session beside the export reproduces it with
                            // `potroll unroll MODEL --session FILE`.
                            let file = session::exported_path(&dir, &model);
                            potroll::io::output::export::check_not_inputs(&[&file], &prep.sources)?;
                            session::save(&file, &Session::new(&model, params.clone()))?;
                            Ok(done)
                        })
                        .map_err(|e| e.to_string())
                });
                let _ = tx.send(Msg::Exported(r));
            });
        }
    }
    false
}

/// Asks the preview worker for the current state at the preview's size (nothing when the
/// preview is hidden or this exact one was asked for already).
fn ask_preview(
    app: &mut App,
    tx: &Sender<PreviewJob>,
    jobs: &mut Jobs,
    asked: &mut Option<(u64, u32, u32)>,
    screen: Rect,
) {
    let Some(area) = view::preview_area(screen, app) else {
        return;
    };
    let (w, h) = (area.width as u32, 2 * area.height as u32);
    if w == 0 || h == 0 || *asked == Some((app.preview_generation, w, h)) {
        return;
    }
    *asked = Some((app.preview_generation, w, h));
    jobs.preview = true;
    preview::request(
        tx,
        PreviewJob {
            generation: app.preview_generation,
            prep: Arc::clone(&app.prep),
            unrolled: app.unrolled.clone(),
            params: app.params.clone(),
            width: w,
            height: h,
            graphics: (app.graphics != GraphicsMode::Blocks).then_some(GraphicsJob {
                mode: app.graphics,
                cols: area.width,
                rows: area.height,
                cell_px: app.cell_px,
            }),
        },
    );
}

/// Loads and prepares the model off the UI thread.
fn spawn_loader(model: PathBuf, params: potroll::params::Params, tx: Sender<Msg>) {
    spawn("potroll-load", move || {
        let r = caught(|| {
            let (loaded, objects) = load_model_objects(&model).map_err(|e| e.to_string())?;
            let (mut loaded, note) = select_objects(loaded, &objects, &params.objects, &model)
                .map_err(|e| e.to_string())?;
            // Shown on the message line with the other warnings once the model is ready.
            loaded.warnings.extend(note);
            let loaded = Arc::new(loaded);
            let _ = tx.send(Msg::Loaded(Arc::clone(&loaded)));
            let _ = tx.send(Msg::Stage("rendering side views of"));
            prepare(&model, (*loaded).clone(), &params)
                .map(Box::new)
                .map_err(|e| e.to_string())
        });
        let _ = tx.send(Msg::Prepared(r));
    });
}

/// Spawns a named background thread (a failure to spawn is reported as a panic would be).
fn spawn(name: &str, f: impl FnOnce() + Send + 'static) {
    if let Err(e) = thread::Builder::new().name(name.into()).spawn(f) {
        record_background_panic(format!("cannot start the {name} thread: {e}"));
    }
}

/// Runs `f`, turning a panic into an error message.
fn caught<T>(f: impl FnOnce() -> std::result::Result<T, String>) -> std::result::Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .unwrap_or_else(|p| Err(panic_message(&p)))
}

/// The thread that owns the terminal: a panic there restores it before printing.
static UI_THREAD: OnceLock<ThreadId> = OnceLock::new();
/// The last panic message of a background thread (shown, not printed over the screen).
static BACKGROUND_PANIC: Mutex<Option<String>> = Mutex::new(None);

fn record_background_panic(message: String) {
    if let Ok(mut slot) = BACKGROUND_PANIC.lock() {
        *slot = Some(message);
    }
}

fn take_background_panic() -> Option<String> {
    BACKGROUND_PANIC.lock().ok().and_then(|mut s| s.take())
}

/// A panic on the UI thread restores the terminal, then prints as usual; a panic elsewhere
/// (a job, a rayon worker) is only recorded: the job catches it and reports an error, and
/// if it reaches the UI thread through rayon, the [`TerminalGuard`] restores the terminal as
/// it unwinds.
fn install_panic_hook() {
    let _ = UI_THREAD.set(thread::current().id());
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if UI_THREAD.get() == Some(&thread::current().id()) {
            restore_terminal();
            default(info);
        } else {
            let text = info
                .payload()
                .downcast_ref::<&str>()
                .map(ToString::to_string)
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            let at = info
                .location()
                .map(|l| format!(" at {}:{}", l.file(), l.line()))
                .unwrap_or_default();
            record_background_panic(format!("internal error: {text}{at}"));
        }
    }));
}

/// Leaves raw mode and the alternate screen and shows the cursor (harmless when repeated).
/// How long the event loop has to notice a quit signal before the watchdog ends the process.
const SIGNAL_GRACE: Duration = Duration::from_secs(2);

/// Ends the process when a quit signal is not honoured in time. When the terminal itself
/// goes away (SIGHUP from a closed ssh session or a killed tmux), reading it can spin inside
/// crossterm without returning to the loop; without this the TUI would live on, burning a
/// core. The session file is already saved after every change, so nothing is lost.
fn spawn_signal_watchdog(quit_signal: Arc<AtomicBool>) {
    let _ = thread::Builder::new()
        .name("potroll-signal-watchdog".into())
        .spawn(move || {
            while !quit_signal.load(Ordering::Relaxed) {
                thread::sleep(TICK);
            }
            thread::sleep(SIGNAL_GRACE);
            restore_terminal();
            std::process::exit(1);
        });
}

fn restore_terminal() {
    if KITTY_SHOWN.swap(false, Ordering::Relaxed) {
        let _ = write_terminal(&graphics::kitty_delete());
    }
    let _ = terminal::disable_raw_mode();
    let _ = execute!(
        std::io::stdout(),
        terminal::LeaveAlternateScreen,
        cursor::Show
    );
}

/// Owns the terminal while the TUI runs; dropping it (also while unwinding) restores it.
struct TerminalGuard {
    terminal: Term,
}

impl TerminalGuard {
    fn enter() -> Result<TerminalGuard> {
        let err = |e| Error::io("terminal", e);
        terminal::enable_raw_mode().map_err(err)?;
        if let Err(e) = execute!(
            std::io::stdout(),
            terminal::EnterAlternateScreen,
            cursor::Hide
        ) {
            restore_terminal();
            return Err(err(e));
        }
        match Terminal::new(CrosstermBackend::new(std::io::stdout())) {
            Ok(terminal) => Ok(TerminalGuard { terminal }),
            Err(e) => {
                restore_terminal();
                Err(err(e))
            }
        }
    }
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        restore_terminal();
        if thread::panicking()
            && let Some(m) = take_background_panic()
        {
            eprintln!("potroll: {m}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn busy_names_the_most_important_job() {
        let mut j = Jobs::default();
        assert_eq!(j.busy(), None);
        j.preview = true;
        assert_eq!(j.busy().as_deref(), Some("rendering preview"));
        j.exporting = true;
        assert_eq!(j.busy().as_deref(), Some("exporting"));
        j.preparing = true;
        assert_eq!(j.busy().as_deref(), Some("re-preparing the model"));
    }

    #[test]
    fn caught_turns_a_panic_into_an_error() {
        let r: std::result::Result<(), String> = caught(|| panic!("boom"));
        assert_eq!(r, Err("internal error: boom".into()));
        assert_eq!(caught(|| Ok::<_, String>(3)), Ok(3));
    }

    #[test]
    fn the_first_message_lists_warnings() {
        // Built without a terminal: only the text is checked.
        let (mesh, _) = potroll::mesh::synth::sample(potroll::mesh::synth::SampleKind::Beaker);
        let params = potroll::params::Params {
            view_px: 64,
            ..Default::default()
        };
        let loaded = Loaded {
            mesh,
            warnings: vec![potroll::Warning::TexnumberOutOfRange],
            units: None,
            sources: vec![],
            ..Default::default()
        };
        let prep = prepare("b.obj", loaded, &params).unwrap();
        let app = App::new(
            "b.obj".into(),
            "b.potroll.toml".into(),
            ".".into(),
            Arc::new(prep.clone()),
            params.clone(),
        )
        .unwrap();
        let m = first_message(&app, &prep, true, None);
        assert!(m.starts_with("session restored from b.potroll.toml"), "{m}");
        assert!(m.contains("warning: texnumber out of range"), "{m}");
        // A refused forced protocol is said too, before the model's warnings.
        let refused = "sixel forced but the terminal says it has no sixel graphics: half blocks";
        let m = first_message(&app, &prep, false, Some(refused));
        assert!(
            m.starts_with(refused) && m.contains("warning: texnumber out of range"),
            "{m}"
        );
        // OBJ carries no unit: the guess is said, as on the command line (here millimetres,
        // the beaker being 110 units tall)...
        assert!(
            m.contains("units: millimetres, guessed from the height 110"),
            "{m}"
        );
        // ... and in metres (0.11 units tall).
        let (mut mesh, _) = potroll::mesh::synth::sample(potroll::mesh::synth::SampleKind::Beaker);
        for p in &mut mesh.positions {
            *p *= 0.001;
        }
        let loaded = Loaded {
            mesh,
            ..Default::default()
        };
        let prep = prepare("b.obj", loaded, &params).unwrap();
        let m = first_message(&app, &prep, false, None);
        assert!(m.contains("units: metres, guessed from the height"), "{m}");
    }
}
