//! Rendering: a pure function of [`crate::app::tui::app::App`] (plus the theme and a spinner
//! tick), so it is tested with ratatui's `TestBackend`.
//!
//! Height runs up the screen in the curve, the pot and the table alike: the curve and the
//! pot share the same rows and the same height bounds, so a cut is one horizontal line across
//! both. Every message goes to the bottom line.

use crate::app::tui::app::{Action, App};
use crate::app::tui::graphics::{Encoded, GraphicsMode};
use crate::app::tui::keys;
use crate::app::tui::preview::HalfBlocks;
use crate::app::tui::theme::Theme;
use potroll::params::{SegmentMode, SurfaceModel};
use potroll::pipeline::RESIDUAL_WARNING;
use potroll::segment::fidelity::choose::PLAIN_FRACTION;
use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Line as CanvasLine, Points};
use ratatui::widgets::{
    Axis, Block, Borders, Cell, Chart, Clear, Dataset, GraphType, Paragraph, Row, Table, Wrap,
};

/// Below this size the layout does not fit: a message says so instead.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;
/// From this size on the table shows every column and the preview has room.
pub const WIDE_WIDTH: u16 = 100;
pub const WIDE_HEIGHT: u16 = 28;

/// Spinner frames for the header while background work runs.
const SPINNER: [&str; 10] = ["⠋", "⠙", "⠹", "⠸", "⠼", "⠴", "⠦", "⠧", "⠇", "⠏"];

/// Where each part of the screen goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Areas {
    pub header: Rect,
    pub curve: Rect,
    pub pot: Rect,
    pub table: Rect,
    /// The preview panel (with its border), when there is room and it is on.
    pub preview: Option<Rect>,
    pub keys: Rect,
    pub message: Rect,
    /// All columns of the table (else #, height and L2 only).
    pub wide: bool,
}

/// The layout of a `area`-sized screen showing `segments` rows in the table, `None` when the
/// screen is smaller than [`MIN_WIDTH`] × [`MIN_HEIGHT`].
pub fn areas(area: Rect, segments: usize, show_preview: bool) -> Option<Areas> {
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        return None;
    }
    let [header, body, keys, message] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(area);
    let wide = area.width >= WIDE_WIDTH && area.height >= WIDE_HEIGHT;
    let w = area.width;
    let (curve_w, pot_w) = if wide {
        ((w * 27 / 100).clamp(30, 48), (w * 16 / 100).clamp(20, 30))
    } else {
        (w * 3 / 8, w / 4)
    };
    let [curve, pot, right] = Layout::horizontal([
        Constraint::Length(curve_w),
        Constraint::Length(pot_w),
        Constraint::Min(0),
    ])
    .areas(body);
    let (table, preview) = if wide && show_preview {
        // Table rows + header + borders, at most half the body; the preview takes the rest.
        let table_h = (segments as u16 + 3).clamp(5, body.height / 2);
        let [t, p] =
            Layout::vertical([Constraint::Length(table_h), Constraint::Min(0)]).areas(right);
        (t, (p.height >= 4).then_some(p))
    } else {
        (right, None)
    };
    Some(Areas {
        header,
        curve,
        pot,
        table,
        preview,
        keys,
        message,
        wide,
    })
}

/// The preview's inner area (cells) on a `screen`-sized terminal, `None` when not shown. The
/// runtime renders the preview at this size × (1, 2) pixels.
pub fn preview_area(screen: Rect, app: &App) -> Option<Rect> {
    let a = areas(screen, app.seg.segments.len(), app.show_preview)?;
    a.preview.map(|p| Block::bordered().inner(p))
}

/// The terminal image to show over the preview's inner area `inner`: the encoded one of the
/// current preview when a graphics mode is on, it was made for this mode and exactly these
/// cells, and no help covers it. `None`: the preview is drawn in half blocks.
pub fn graphic_for(app: &App, inner: Rect) -> Option<&Encoded> {
    if app.graphics == GraphicsMode::Blocks || app.show_help {
        return None;
    }
    let e = app.preview.as_ref()?.graphics.as_ref()?;
    (e.mode == app.graphics && (e.cols, e.rows) == (inner.width, inner.height)).then_some(e)
}

/// The image the terminal should show after drawing `app` on a `screen`-sized terminal:
/// (preview generation, cells, image), `None` for none (see [`graphic_for`]). The view
/// leaves those cells to it (`skip`), the runtime writes it.
pub fn graphic_shown(screen: Rect, app: &App) -> Option<(u64, Rect, &Encoded)> {
    let inner = preview_area(screen, app)?;
    let e = graphic_for(app, inner)?;
    Some((app.preview.as_ref()?.generation, inner, e))
}

/// Draws the whole screen for `app`. `tick` advances the busy spinner.
pub fn view(frame: &mut Frame, app: &App, theme: &Theme, tick: usize) {
    let screen = frame.area();
    frame.render_widget(Block::default().style(theme.base()), screen);
    let Some(a) = areas(screen, app.seg.segments.len(), app.show_preview) else {
        too_small(frame, theme);
        return;
    };
    header(frame, a.header, app, theme, tick);
    curve(frame, a.curve, app, theme);
    pot(frame, a.pot, app, theme);
    table(frame, a.table, app, theme, a.wide);
    if let Some(p) = a.preview {
        preview(frame, p, app, theme);
    }
    key_bar(frame, a.keys, theme, a.wide && app.show_preview);
    message(frame, a.message, &app.message, theme);
    if app.show_help {
        help(frame, screen, theme);
    }
}

/// The screen before the model is ready: its name, what is running, how to quit.
pub fn view_loading(
    frame: &mut Frame,
    file: &str,
    stage: &str,
    last_message: &str,
    theme: &Theme,
    tick: usize,
) {
    let screen = frame.area();
    frame.render_widget(Block::default().style(theme.base()), screen);
    if screen.width < MIN_WIDTH || screen.height < MIN_HEIGHT {
        too_small(frame, theme);
        return;
    }
    let [head, body, keys, msg] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(0),
        Constraint::Length(1),
        Constraint::Length(1),
    ])
    .areas(screen);
    let spin = SPINNER[tick % SPINNER.len()];
    frame.render_widget(
        Paragraph::new(Line::from(vec![
            Span::styled(" potroll ", theme.selected_text()),
            Span::raw(format!(" {file}  ")),
            Span::styled(format!("{spin} {stage}…"), theme.fg(theme.curve)),
        ])),
        head,
    );
    let block = Block::bordered()
        .title(" potroll ")
        .border_style(theme.dim_style());
    let inner = block.inner(body);
    frame.render_widget(block, body);
    let mid = Rect {
        y: inner.y + inner.height / 2,
        height: 1.min(inner.height),
        ..inner
    };
    frame.render_widget(
        Paragraph::new(format!("{spin} {stage} {file}…")).alignment(Alignment::Center),
        mid,
    );
    frame.render_widget(
        Paragraph::new(Line::from(vec![
            Span::styled(" q", theme.selected_text()),
            Span::styled(" quit", theme.dim_style()),
        ])),
        keys,
    );
    message(frame, msg, last_message, theme);
}

/// The message shown instead of the layout on a too small terminal.
fn too_small(frame: &mut Frame, theme: &Theme) {
    let area = frame.area();
    let text = vec![
        Line::styled("potroll needs a bigger terminal", theme.warning_style()),
        Line::raw(format!(
            "this one is {}×{}; at least {MIN_WIDTH}×{MIN_HEIGHT} is needed",
            area.width, area.height
        )),
        Line::styled("enlarge the window, or press q to quit", theme.dim_style()),
    ];
    let y = area.y + area.height.saturating_sub(text.len() as u16) / 2;
    let r = Rect {
        y,
        height: area.height.min(text.len() as u16 + 1),
        ..area
    };
    frame.render_widget(
        Paragraph::new(text)
            .alignment(Alignment::Center)
            .wrap(Wrap { trim: true }),
        r,
    );
}

/// Thousands separated by commas.
fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn model_name(m: SurfaceModel) -> &'static str {
    match m {
        SurfaceModel::Frustum => "frustum",
        SurfaceModel::Cylinder => "cylinder",
        SurfaceModel::PiecewiseCylinder => "piecewise cylinder",
    }
}

fn file_name(app: &App) -> String {
    app.model_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The header line: pieces in order, the least important dropped first when they do not fit.
fn header(frame: &mut Frame, area: Rect, app: &App, theme: &Theme, tick: usize) {
    let residual = app.prep.axis.residual * 100.0;
    let axis_ok = app.prep.axis.residual <= RESIDUAL_WARNING;
    let eps = format!(
        "ε {:.3}{}",
        app.epsilon(),
        if app.params.threshold.is_none() {
            " auto"
        } else {
            ""
        }
    );
    let n = app.seg.segments.len();
    // (priority: higher is dropped first, span)
    let mut pieces: Vec<(u8, Span)> = vec![
        (0, Span::styled(" potroll", theme.selected_text())),
        (0, Span::raw(file_name(app))),
        (
            3,
            Span::raw(format!("{} tris", thousands(app.prep.mesh.triangles.len()))),
        ),
        (
            1,
            if axis_ok {
                Span::raw(format!("axis ok (residual {residual:.1} %)"))
            } else {
                Span::styled(
                    format!("axis ⚠ (residual {residual:.1} %)"),
                    theme.warning_style(),
                )
            },
        ),
        (0, Span::styled(eps, theme.fg(theme.threshold))),
        (2, Span::raw(model_name(app.params.model))),
        (
            1,
            Span::raw(match app.seg.mode {
                SegmentMode::Fidelity => "cuts: fidelity",
                SegmentMode::Paper => "cuts: paper",
            }),
        ),
        (
            0,
            Span::raw(format!("{n} fragment{}", if n == 1 { "" } else { "s" })),
        ),
    ];
    if app.unexported() {
        pieces.push((2, Span::styled("● unexported", theme.dim_style())));
    }
    if let Some(busy) = &app.busy {
        pieces.push((
            1,
            Span::styled(
                format!("{} {busy}", SPINNER[tick % SPINNER.len()]),
                theme.fg(theme.curve),
            ),
        ));
    }
    pieces.push((4, Span::styled("? help", theme.dim_style())));
    let width = |p: &[(u8, Span)]| p.iter().map(|(_, s)| s.width() + 2).sum::<usize>();
    while width(&pieces) > area.width as usize {
        let Some(worst) = pieces
            .iter()
            .enumerate()
            .filter(|(_, (prio, _))| *prio > 0)
            .max_by_key(|(i, (prio, _))| (*prio, *i))
            .map(|(i, _)| i)
        else {
            break;
        };
        pieces.remove(worst);
    }
    let mut spans = Vec::new();
    for (i, (_, s)) in pieces.into_iter().enumerate() {
        if i > 0 {
            spans.push(Span::raw("  "));
        }
        spans.push(s);
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// Millimetres per model unit (heights and radii are shown in mm).
fn mm(app: &App) -> f64 {
    app.prep.units.mm_per_unit()
}

/// The rows (cells) of the plotting area inside a bordered panel: the chart keeps its last
/// two rows for the value axis and its labels, and the pot panel keeps the same two free so
/// that both plot heights over exactly the same rows.
fn plot_rows(inner: Rect) -> u16 {
    inner.height.saturating_sub(2)
}

/// The gradient curve resampled to `rows` dots, bottom first: the maximum of the curve over
/// each dot's height range (so that a thin peak is never lost), with the dot's mid height.
fn curve_dots(app: &App, rows: usize) -> Vec<(f64, f64)> {
    let h = app.prep.height;
    let c = app.prep.curves(app.seg.mode).1;
    let mut max = vec![f64::NAN; rows.max(1)];
    for (&z, &v) in c.heights.iter().zip(&c.values) {
        let k = ((z / h * rows as f64) as usize).min(rows.max(1) - 1);
        max[k] = if max[k].is_nan() { v } else { max[k].max(v) };
    }
    fill_gaps(&mut max);
    max.iter()
        .enumerate()
        .map(|(k, &v)| ((k as f64 + 0.5) / rows as f64 * h, v.max(0.0)))
        .collect()
}

/// Replaces NaN entries by linear interpolation between their neighbours (0 when none).
fn fill_gaps(v: &mut [f64]) {
    let known: Vec<usize> = (0..v.len()).filter(|&i| !v[i].is_nan()).collect();
    if known.is_empty() {
        v.iter_mut().for_each(|x| *x = 0.0);
        return;
    }
    for i in 0..v.len() {
        if !v[i].is_nan() {
            continue;
        }
        let after = known.partition_point(|&k| k < i);
        v[i] = match (after.checked_sub(1).map(|j| known[j]), known.get(after)) {
            (Some(a), Some(&b)) => v[a] + (v[b] - v[a]) * (i - a) as f64 / (b - a) as f64,
            (Some(a), None) => v[a],
            (None, Some(&b)) => v[b],
            (None, None) => 0.0,
        };
    }
}

/// Index of the segment holding height `z` (model units).
fn segment_at(app: &App, z: f64) -> Option<usize> {
    app.seg
        .segments
        .iter()
        .position(|s| z >= s.bottom && z <= s.top)
}

/// The gradient curve, upright: height up, value to the right, ε a vertical line, each cut a
/// horizontal line; the area under the curve shaded per segment.
fn curve(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let title = if app.seg.mode == SegmentMode::Fidelity {
        " gradient curve · mm · • ε/2 "
    } else {
        " gradient curve · mm "
    };
    let block = Block::bordered()
        .title(title)
        .border_style(theme.dim_style());
    let inner = block.inner(area);
    let to_mm = mm(app);
    let top = app.prep.height * to_mm;
    let labels_w = format!("{top:.0}").len() as u16 + 1;
    let graph_w = inner.width.saturating_sub(labels_w) as usize;
    let rows = plot_rows(inner) as usize * 4;
    let dots = curve_dots(app, rows);
    let dx = 1.0 / (2.0 * graph_w.max(1) as f64);
    // Fill: horizontal runs of dots from 0 to the curve, per segment.
    let mut fills: Vec<Vec<(f64, f64)>> = vec![Vec::new(); app.seg.segments.len()];
    for &(z, v) in &dots {
        let Some(s) = segment_at(app, z) else {
            continue;
        };
        if theme.mono && s != app.selected {
            continue;
        }
        let mut x = dx / 2.0;
        while x < v {
            fills[s].push((x, z * to_mm));
            x += dx;
        }
    }
    let line: Vec<(f64, f64)> = dots.iter().map(|&(z, v)| (v, z * to_mm)).collect();
    let eps = app.epsilon();
    let eps_line = [(eps, 0.0), (eps, top)];
    // With the cuts for fidelity, rows above this are decoration (a cut there slices it).
    let fidelity = app.seg.mode == SegmentMode::Fidelity;
    let deco = PLAIN_FRACTION * eps;
    let deco_line = [(deco, 0.0), (deco, top)];
    let cut_lines: Vec<[(f64, f64); 2]> = app
        .seg
        .cuts
        .iter()
        .map(|&c| [(0.0, c * to_mm), (1.0, c * to_mm)])
        .collect();
    let mut datasets = Vec::new();
    for (s, pts) in fills.iter().enumerate() {
        datasets.push(
            Dataset::default()
                .marker(if theme.mono {
                    Marker::Dot
                } else {
                    Marker::Braille
                })
                .graph_type(GraphType::Scatter)
                .style(theme.fg(theme.segment(s, s == app.selected)))
                .data(pts),
        );
    }
    datasets.push(
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(theme.fg(theme.curve))
            .data(&line),
    );
    for c in &cut_lines {
        datasets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(theme.fg(theme.cuts))
                .data(c),
        );
    }
    if fidelity {
        datasets.push(
            Dataset::default()
                .marker(Marker::Dot)
                .graph_type(GraphType::Line)
                .style(theme.dim_style())
                .data(&deco_line),
        );
    }
    datasets.push(
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(theme.fg(theme.threshold))
            .data(&eps_line),
    );
    let chart = Chart::new(datasets)
        .block(block)
        .x_axis(
            Axis::default()
                .bounds([0.0, 1.0])
                .style(theme.dim_style())
                .labels(["0", "0.5", "1"]),
        )
        .y_axis(
            Axis::default()
                .bounds([0.0, top])
                .style(theme.dim_style())
                .labels([
                    "0".to_string(),
                    format!("{:.0}", top / 2.0),
                    format!("{top:.0}"),
                ]),
        );
    frame.render_widget(chart, area);
}

/// The pot's profile: per height bin the widest wall vertex, mirrored; segments shaded
/// alternately, cuts across, the segment numbers on the right.
fn pot(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = Block::bordered()
        .title(" pot ")
        .border_style(theme.dim_style());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let plot = Rect {
        height: plot_rows(inner),
        ..inner
    };
    if plot.height == 0 || plot.width < 4 {
        return;
    }
    let to_mm = mm(app);
    let h = app.prep.height;
    let top = h * to_mm;
    let bins = plot.height as usize * 4;
    let mut radius = vec![f64::NAN; bins];
    for p in &app.prep.wall.positions {
        if !(0.0..=h).contains(&p.z) {
            continue;
        }
        let k = ((p.z / h * bins as f64) as usize).min(bins - 1);
        let r = p.x.hypot(p.y);
        radius[k] = if radius[k].is_nan() {
            r
        } else {
            radius[k].max(r)
        };
    }
    fill_gaps(&mut radius);
    let r_max = radius.iter().cloned().fold(0.0f64, f64::max) * to_mm;
    // Square dots where the pot fits (a braille dot is about as wide as it is tall); the
    // label column on the right is kept free.
    let dots_w = (plot.width.saturating_sub(4)) as f64 * 2.0;
    let half_w = (top * dots_w / bins as f64 / 2.0)
        .max(r_max * 1.05)
        .max(1e-9);
    let x_right = half_w * plot.width as f64 / (plot.width as f64 - 4.0);
    let dx = 2.0 * x_right / (plot.width as f64 * 2.0);
    let z_of = |k: usize| (k as f64 + 0.5) / bins as f64 * h;
    let selected = app.selected;
    let canvas = Canvas::default()
        .marker(Marker::Braille)
        .x_bounds([-half_w, 2.0 * x_right - half_w])
        .y_bounds([0.0, top])
        .paint(|ctx| {
            // Fill per segment.
            let mut fills: Vec<Vec<(f64, f64)>> = vec![Vec::new(); app.seg.segments.len()];
            for (k, &r) in radius.iter().enumerate() {
                let z = z_of(k);
                let Some(s) = segment_at(app, z) else {
                    continue;
                };
                if theme.mono && s != selected {
                    continue;
                }
                let r = r * to_mm;
                let mut x = -r + dx / 2.0;
                while x < r {
                    fills[s].push((x, z * to_mm));
                    x += dx;
                }
            }
            for (s, pts) in fills.iter().enumerate() {
                ctx.draw(&Points {
                    coords: pts,
                    color: theme.segment(s, s == selected),
                });
            }
            ctx.layer();
            // The profile, both sides.
            for k in 1..bins {
                for side in [-1.0, 1.0] {
                    ctx.draw(&CanvasLine {
                        x1: side * radius[k - 1] * to_mm,
                        y1: z_of(k - 1) * to_mm,
                        x2: side * radius[k] * to_mm,
                        y2: z_of(k) * to_mm,
                        color: if theme.mono { Color::Reset } else { theme.text },
                    });
                }
            }
            ctx.layer();
            for &c in &app.seg.cuts {
                ctx.draw(&CanvasLine {
                    x1: -half_w,
                    y1: c * to_mm,
                    x2: half_w,
                    y2: c * to_mm,
                    color: theme.cuts,
                });
            }
            ctx.layer();
            for s in &app.seg.segments {
                let label = if s.index == selected {
                    Span::styled(format!("◀{}", s.index), theme.selected_text())
                } else {
                    Span::styled(format!(" {}", s.index), theme.dim_style())
                };
                ctx.print(half_w + dx, 0.5 * (s.bottom + s.top) * to_mm, label);
            }
        });
    frame.render_widget(canvas, plot);
    // The rim ø and max ø, in the sheet's words and figures.
    let dimensions = Rect {
        y: plot.bottom(),
        height: inner.bottom().saturating_sub(plot.bottom()).min(2),
        ..inner
    };
    frame.render_widget(
        Paragraph::new(vec![
            Line::raw(app.dimensions[0].as_str()),
            Line::raw(app.dimensions[1].as_str()),
        ])
        .style(theme.dim_style())
        .alignment(Alignment::Center),
        dimensions,
    );
}

/// `a` to `b` (mm) right-aligned in columns of `w`.
fn range(a: f64, b: f64, w: usize) -> String {
    format!("{a:>w$.0}–{b:<w$.0}")
}

/// The segments, top first (height runs up the screen).
fn table(frame: &mut Frame, area: Rect, app: &App, theme: &Theme, wide: bool) {
    let to_mm = mm(app);
    let block = Block::bordered()
        .title(format!(
            " fragments · L2 {:.3} ",
            app.unrolled.distortion.l2
        ))
        .border_style(theme.dim_style());
    let inner = block.inner(area);
    let digits = format!("{:.0}", app.prep.height * to_mm).len();
    let header_cells: Vec<&str> = if wide {
        vec!["#", "height mm", "r bottom/top mm", "grad", "L2", "strips"]
    } else {
        vec!["#", "height mm", "L2"]
    };
    let header = Row::new(header_cells).style(theme.dim_style().add_modifier(Modifier::BOLD));
    let n = app.seg.segments.len();
    let visible = (inner.height as usize).saturating_sub(1).max(1);
    // Scroll so that the selection is visible; rows run top segment first.
    let pos = n.saturating_sub(1 + app.selected);
    let offset = pos
        .saturating_sub(visible - 1)
        .min(n.saturating_sub(visible));
    let rows: Vec<Row> = app
        .seg
        .segments
        .iter()
        .rev()
        .skip(offset)
        .take(visible)
        .map(|s| {
            let sel = s.index == app.selected;
            let l2 = app
                .unrolled
                .fragments
                .get(s.index)
                .map_or("–".to_string(), |f| format!("{:.3}", f.distortion.l2));
            let index = Cell::from(Line::from(vec![
                Span::raw(if sel { "▶" } else { " " }),
                Span::styled(
                    format!("{}", s.index),
                    if sel {
                        Style::default()
                    } else {
                        theme.fg(theme.segment(s.index, false))
                    },
                ),
            ]));
            let height = range(s.bottom * to_mm, s.top * to_mm, digits);
            let mut cells = vec![index, Cell::from(height)];
            if wide {
                let merged = match (s.merged_from.first(), s.merged_from.last()) {
                    (Some(a), Some(b)) if a != b => format!("{a}–{b}"),
                    _ => String::new(),
                };
                cells.push(Cell::from(format!(
                    "{:>6.1} / {:<6.1}",
                    s.frustum.bottom.y * to_mm,
                    s.frustum.top.y * to_mm
                )));
                cells.push(Cell::from(format!("{:.2}", s.mean_gradient)));
                cells.push(Cell::from(l2));
                cells.push(Cell::from(merged));
            } else {
                cells.push(Cell::from(l2));
            }
            let row = Row::new(cells);
            if sel {
                row.style(theme.selected_row())
            } else {
                row
            }
        })
        .collect();
    let hw = (2 * digits + 1) as u16;
    let widths: Vec<Constraint> = if wide {
        vec![
            Constraint::Length(4),
            Constraint::Length(hw.max(9)),
            Constraint::Length(15),
            Constraint::Length(5),
            Constraint::Length(6),
            Constraint::Min(6),
        ]
    } else {
        vec![
            Constraint::Length(4),
            Constraint::Length(hw.max(9)),
            Constraint::Min(5),
        ]
    };
    frame.render_widget(
        Table::new(rows, widths)
            .header(header)
            .block(block)
            .column_spacing(1),
        area,
    );
}

fn preview(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = Block::bordered()
        .title(" preview ")
        .border_style(theme.dim_style());
    let inner = block.inner(area);
    frame.render_widget(block, area);
    if graphic_for(app, inner).is_some() {
        // The terminal image goes here after the draw: ratatui leaves these cells alone.
        let buf = frame.buffer_mut();
        for y in inner.top()..inner.bottom() {
            for x in inner.left()..inner.right() {
                buf[(x, y)].set_symbol(" ").set_skip(true);
            }
        }
        return;
    }
    match &app.preview {
        Some(img) => frame.render_widget(
            HalfBlocks {
                image: img,
                mono: theme.mono,
            },
            inner,
        ),
        None => {
            let mid = Rect {
                y: inner.y + inner.height / 2,
                height: 1.min(inner.height),
                ..inner
            };
            frame.render_widget(
                Paragraph::new("rendering the layout…")
                    .style(theme.dim_style())
                    .alignment(Alignment::Center),
                mid,
            );
        }
    }
}

/// The first key bound to `action`, as the help lists it.
fn key_of(action: Action) -> Option<&'static str> {
    keys::binding_of(action).and_then(|b| b.keys.split('/').find(|k| !k.is_empty()))
}

/// The key bar: the most used keys, looked up in the key table so they never disagree.
fn key_bar(frame: &mut Frame, area: Rect, theme: &Theme, preview_shown: bool) {
    use Action::*;
    let mut hints: Vec<(&[Action], &str)> = vec![
        (&[SelectUp, SelectDown], "select"),
        (&[EpsUp, EpsDown], "ε"),
        (&[MergeEq6], "merge"),
        (&[MergeBelow, MergeAbove], "below/above"),
        (&[Split], "split"),
        (&[AutoMerge], "auto"),
        (&[CycleSegment], "cuts"),
        (&[ToggleCut], "cut"),
        (&[SeamLeft, SeamRight], "seam"),
        (&[CycleModel], "model"),
        (&[Export], "export"),
        (&[Undo], "undo"),
    ];
    if preview_shown {
        hints.push((&[TogglePreview], "preview"));
    }
    let tail: Vec<(&[Action], &str)> = vec![(&[Help], "help"), (&[Quit], "quit")];
    let item = |(acts, label): &(&[Action], &str)| -> Option<(String, String)> {
        let ks: Option<Vec<&str>> = acts.iter().map(|a| key_of(*a)).collect();
        Some((ks?.join("/"), label.to_string()))
    };
    let tail: Vec<_> = tail.iter().filter_map(item).collect();
    let w = |v: &[(String, String)]| {
        v.iter()
            .map(|(k, l)| k.chars().count() + l.chars().count() + 3)
            .sum::<usize>()
    };
    let budget = (area.width as usize).saturating_sub(w(&tail) + 1);
    let mut shown = Vec::new();
    for it in hints.iter().filter_map(item) {
        if w(&shown) + w(std::slice::from_ref(&it)) > budget {
            break;
        }
        shown.push(it);
    }
    shown.extend(tail);
    let mut spans = vec![Span::raw(" ")];
    for (k, l) in shown {
        spans.push(Span::styled(k, theme.selected_text()));
        spans.push(Span::styled(format!(" {l}  "), theme.dim_style()));
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// The message line (errors and warnings stand out).
fn message(frame: &mut Frame, area: Rect, text: &str, theme: &Theme) {
    let lower = text.to_lowercase();
    let style =
        if lower.starts_with("error") || lower.starts_with("warning") || lower.contains("failed") {
            theme.warning_style()
        } else {
            theme.base()
        };
    let width = area.width.saturating_sub(1) as usize;
    let shown: String = if text.chars().count() > width {
        let mut s: String = text.chars().take(width.saturating_sub(1)).collect();
        s.push('…');
        s
    } else {
        text.to_string()
    };
    frame.render_widget(
        Paragraph::new(Line::from(vec![Span::raw(" "), Span::styled(shown, style)])),
        area,
    );
}

/// The key help, from the one key table, over the middle of the screen.
fn help(frame: &mut Frame, screen: Rect, theme: &Theme) {
    let items: Vec<(&str, &str)> = keys::help_rows().collect();
    let key_w = items
        .iter()
        .map(|(k, _)| k.chars().count())
        .max()
        .unwrap_or(0);
    let text_w = items
        .iter()
        .map(|(_, h)| h.chars().count())
        .max()
        .unwrap_or(0);
    let col_w = key_w + 2 + text_w;
    let max_rows = screen.height.saturating_sub(4).max(1) as usize;
    let cols = items.len().div_ceil(max_rows).max(1);
    let rows = items.len().div_ceil(cols);
    let width = ((col_w + 3) * cols + 3).min(screen.width as usize) as u16;
    let height = (rows + 2).min(screen.height as usize) as u16;
    let area = Rect {
        x: screen.x + (screen.width - width) / 2,
        y: screen.y + (screen.height - height) / 2,
        width,
        height,
    };
    let block = Block::default()
        .borders(Borders::ALL)
        .title(" keys · ? to close ")
        .border_style(theme.fg(theme.selection))
        .style(theme.base());
    let mut lines = Vec::new();
    for r in 0..rows {
        let mut spans = Vec::new();
        for c in 0..cols {
            if let Some((k, h)) = items.get(c * rows + r) {
                spans.push(Span::styled(
                    format!(" {k:<key_w$}  "),
                    theme.selected_text(),
                ));
                spans.push(Span::raw(format!("{h:<text_w$} ")));
            }
        }
        lines.push(Line::from(spans));
    }
    frame.render_widget(Clear, area);
    frame.render_widget(Paragraph::new(lines).block(block), area);
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;

    /// The vase sample in a fresh App (relative paths only, so snapshots hold no absolute
    /// path), cut by the paper's rule (the snapshots' segments).
    fn vase_app() -> App {
        crate::app::tui::testkit::vase_app()
    }

    fn render(app: &App, theme: &Theme, w: u16, h: u16) -> Terminal<TestBackend> {
        let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
        t.draw(|f| view(f, app, theme, 0)).unwrap();
        t
    }

    /// The buffer's text, one line per row, trailing blanks trimmed.
    fn text(t: &Terminal<TestBackend>) -> String {
        let buf = t.backend().buffer();
        let mut out = String::new();
        for y in 0..buf.area.height {
            let mut line = String::new();
            for x in 0..buf.area.width {
                line.push_str(buf[(x, y)].symbol());
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }

    fn dark() -> Theme {
        Theme::built_in("dark").unwrap()
    }

    #[test]
    fn layout_folds_the_preview_away_at_80x24() {
        let small = areas(Rect::new(0, 0, 80, 24), 5, true).unwrap();
        assert!(!small.wide && small.preview.is_none());
        assert_eq!(
            small.curve.height, small.pot.height,
            "curve and pot share rows"
        );
        let big = areas(Rect::new(0, 0, 160, 48), 5, true).unwrap();
        assert!(big.wide && big.preview.is_some());
        assert_eq!((big.curve.y, big.curve.height), (big.pot.y, big.pot.height));
        assert!(
            areas(Rect::new(0, 0, 160, 48), 5, false)
                .unwrap()
                .preview
                .is_none()
        );
        assert!(areas(Rect::new(0, 0, 59, 24), 5, true).is_none());
        assert!(areas(Rect::new(0, 0, 80, 15), 5, true).is_none());
    }

    #[test]
    fn snapshot_80x24() {
        let app = vase_app();
        let t = render(&app, &dark(), 80, 24);
        insta::assert_snapshot!("main_80x24", text(&t));
    }

    #[test]
    fn snapshot_160x48_with_selection_and_preview() {
        let mut app = vase_app();
        app.selected = 1;
        app.message = "exported out/vase.potroll.svg · vase.potroll.png · vase.potroll.json · vase.potroll.obj".into();
        app.busy = Some("rendering preview".into());
        // A flat two-tone image stands in for the rendered layout.
        app.preview = Some(crate::app::tui::preview::PreviewImage {
            generation: 0,
            width: 40,
            height: 12,
            rgba: (0..40 * 12)
                .flat_map(|i| {
                    if i % 40 < 20 {
                        [0, 0, 0, 255]
                    } else {
                        [255; 4]
                    }
                })
                .collect(),
            graphics: None,
        });
        let t = render(&app, &dark(), 160, 48);
        insta::assert_snapshot!("main_160x48", text(&t));
    }

    #[test]
    fn a_terminal_image_leaves_its_cells_to_the_terminal() {
        use crate::app::tui::graphics::{Encoded, GraphicsMode};
        let mut app = vase_app();
        let screen = Rect::new(0, 0, 160, 48);
        let inner = preview_area(screen, &app).unwrap();
        let encoded = |mode, cols, rows| Encoded {
            mode,
            cols,
            rows,
            bytes: b"img".to_vec(),
        };
        app.preview = Some(crate::app::tui::preview::PreviewImage {
            generation: 4,
            width: inner.width as u32,
            height: 2 * inner.height as u32,
            rgba: vec![0; 4 * inner.width as usize * 2 * inner.height as usize],
            graphics: Some(encoded(GraphicsMode::Kitty, inner.width, inner.height)),
        });
        let skipped = |app: &App| {
            let mut t = Terminal::new(TestBackend::new(160, 48)).unwrap();
            // The frame as drawn (the backend never receives skipped cells).
            let buf = t.draw(|f| view(f, app, &dark(), 0)).unwrap().buffer.clone();
            let all = (inner.top()..inner.bottom())
                .all(|y| (inner.left()..inner.right()).all(|x| buf[(x, y)].skip));
            let none_outside = buf
                .content()
                .iter()
                .enumerate()
                .filter(|(_, c)| c.skip)
                .all(|(i, _)| inner.contains(buf.pos_of(i).into()));
            (all, none_outside)
        };
        // Half blocks: the image is ignored, no cell is skipped.
        assert_eq!(graphic_shown(screen, &app), None);
        assert!(!skipped(&app).0);
        // Kitty on, image made for these cells: exactly the preview's cells are skipped.
        app.graphics = GraphicsMode::Kitty;
        let (g, rect, e) = graphic_shown(screen, &app).unwrap();
        assert_eq!((g, rect, e.bytes.as_slice()), (4, inner, &b"img"[..]));
        assert_eq!(skipped(&app), (true, true));
        // The help covers it; another mode or another size is not shown.
        app.show_help = true;
        assert_eq!(graphic_shown(screen, &app), None);
        assert!(!skipped(&app).0);
        app.show_help = false;
        app.graphics = GraphicsMode::Sixel;
        assert_eq!(graphic_shown(screen, &app), None);
        app.graphics = GraphicsMode::Kitty;
        if let Some(p) = app.preview.as_mut() {
            p.graphics = Some(encoded(GraphicsMode::Kitty, inner.width - 1, inner.height));
        }
        assert_eq!(graphic_shown(screen, &app), None);
        assert!(!skipped(&app).0);
    }

    #[test]
    fn with_the_cuts_for_fidelity_the_header_and_the_curve_say_what_epsilon_means() {
        let mut params = crate::app::tui::testkit::vase_params();
        params.segment = SegmentMode::Fidelity;
        let prep = crate::app::tui::testkit::prepared_vase("vase.obj", &params);
        let app = crate::app::tui::testkit::app_of(std::sync::Arc::new(prep), params);
        let s = text(&render(&app, &dark(), 160, 48));
        assert!(s.contains("cuts: fidelity"), "{s}");
        assert!(s.contains("gradient curve · mm · • ε/2"), "{s}");
        let paper = text(&render(&vase_app(), &dark(), 160, 48));
        assert!(paper.contains("cuts: paper") && !paper.contains("ε/2"));
    }

    #[test]
    fn snapshot_help_overlay() {
        let mut app = vase_app();
        app.show_help = true;
        let t = render(&app, &dark(), 80, 24);
        let s = text(&t);
        for b in keys::BINDINGS {
            assert!(s.contains(b.help), "the help lists {:?}", b.help);
        }
        insta::assert_snapshot!("help_80x24", s);
    }

    #[test]
    fn a_too_small_terminal_gets_a_message() {
        let app = vase_app();
        let t = render(&app, &dark(), 50, 12);
        let s = text(&t);
        assert!(s.contains("bigger terminal") && s.contains("50×12"), "{s}");
        insta::assert_snapshot!("too_small_50x12", s);
    }

    #[test]
    fn cuts_cross_curve_and_pot_on_the_same_row() {
        let app = vase_app();
        assert!(!app.seg.cuts.is_empty());
        let t = render(&app, &dark(), 80, 24);
        let buf = t.backend().buffer();
        let a = areas(buf.area, app.seg.segments.len(), true).unwrap();
        let theme = dark();
        // Rows where a cut-coloured cell appears, in the curve panel and in the pot panel.
        let rows_with = |r: Rect| -> Vec<u16> {
            (r.y..r.bottom())
                .filter(|&y| (r.x..r.right()).any(|x| buf[(x, y)].fg == theme.cuts))
                .collect()
        };
        let (c, p) = (rows_with(a.curve), rows_with(a.pot));
        assert_eq!(c.len(), app.seg.cuts.len(), "one row per cut: {c:?}");
        assert_eq!(c, p);
    }

    #[test]
    fn the_selection_is_highlighted_in_curve_pot_and_table() {
        let mut app = vase_app();
        app.selected = 2;
        let theme = dark();
        let t = render(&app, &theme, 160, 48);
        let buf = t.backend().buffer();
        let a = areas(buf.area, app.seg.segments.len(), true).unwrap();
        let has = |r: Rect, f: &dyn Fn(&ratatui::buffer::Cell) -> bool| {
            (r.y..r.bottom()).any(|y| (r.x..r.right()).any(|x| f(&buf[(x, y)])))
        };
        assert!(has(a.curve, &|c| c.fg == theme.selection && c.symbol() != " "));
        assert!(has(a.pot, &|c| c.fg == theme.selection && c.symbol() != " "));
        assert!(has(a.table, &|c| c.bg == theme.selection_bg
            && c.symbol() == "▶"));
        // No colours at all under NO_COLOR, the table row in reverse video.
        let mono = Theme::no_color();
        let t = render(&app, &mono, 160, 48);
        let buf = t.backend().buffer();
        let mut reversed = false;
        for y in 0..48 {
            for x in 0..160 {
                let c = &buf[(x, y)];
                assert!(c.fg == Color::Reset && c.bg == Color::Reset, "{x},{y}");
                reversed |= c.modifier.contains(Modifier::REVERSED) && c.symbol() == "▶";
            }
        }
        assert!(reversed);
    }

    #[test]
    fn the_loading_screen_names_the_file_and_the_stage() {
        let mut t = Terminal::new(TestBackend::new(80, 24)).unwrap();
        t.draw(|f| view_loading(f, "vase.obj", "rendering views", "", &dark(), 3))
            .unwrap();
        let s = text(&t);
        assert!(s.contains("⠸ rendering views vase.obj…"), "{s}");
    }

    #[test]
    fn thousands_and_gaps() {
        assert_eq!(thousands(87600), "87,600");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1234567), "1,234,567");
        let mut v = [f64::NAN, 1.0, f64::NAN, 3.0, f64::NAN];
        fill_gaps(&mut v);
        assert_eq!(v, [1.0, 1.0, 2.0, 3.0, 3.0]);
    }
}
