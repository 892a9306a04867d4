//! The command line: `potroll unroll`, `potroll curve`, `potroll sample`, `potroll tui`
//! (and `potroll MODEL`, short for `potroll tui MODEL`).

use crate::export::export;
use crate::io::atomic::write_all_atomic;
use crate::io::obj_out::{mtl, textured_obj};
use crate::io::{list_objects, load_model_objects_within, preflight, select_object};
use crate::params::{
    DistortionMap, FitKind, Orientation, Paper, Params, SegmentMode, Side, SurfaceModel, Units,
};
use crate::pipeline::{Timings, prepare, segment, unroll_all};
use crate::synth::{SampleKind, sample};
use crate::{Error, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Unroll the decorations painted on 3D pottery into a flat, publishable drawing.
#[derive(Parser, Debug)]
#[command(
    name = "potroll",
    version,
    about,
    long_about = None,
    args_conflicts_with_subcommands = true,
    arg_required_else_help = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Open MODEL in the interactive TUI (short for `potroll tui MODEL`).
    #[arg(id = "model_file", value_name = "MODEL")]
    pub model: Option<PathBuf>,
    #[command(
        flatten,
        next_help_heading = "Options of `potroll MODEL` (see `potroll tui --help`)"
    )]
    pub tui: TuiArgs,
}

/// The options of the TUI besides the model.
#[derive(Args, Debug, Clone)]
pub struct TuiArgs {
    /// Session file, saved after every change and restored on start [default: MODEL's stem +
    /// .potroll.toml beside it].
    #[arg(long, value_name = "FILE")]
    pub session: Option<PathBuf>,
    /// Export folder (created if missing) [default: beside the model].
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Colour theme: dark, light, high-contrast, or the path of a theme file (NO_COLOR set:
    /// no colours).
    #[arg(long, value_name = "NAME|PATH")]
    pub theme: Option<String>,
    /// How the preview is drawn: kitty or sixel graphics where the terminal answers the
    /// query (auto; half blocks inside tmux or when it does not answer), one of them forced,
    /// or half blocks only (`g` cycles at run time).
    #[arg(long, value_enum, value_name = "MODE", default_value_t = crate::tui::graphics::GraphicsChoice::Auto)]
    pub graphics: crate::tui::graphics::GraphicsChoice,
    #[command(flatten)]
    pub opts: PipelineOpts,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Unroll a textured model (OBJ+MTL, glTF/GLB, PLY) into NAME.svg, NAME.png, NAME.json and
    /// NAME.unrolled.obj. Several models or folders: each into OUT/STEM/, in parallel, with
    /// OUT/potroll-summary.csv.
    Unroll {
        /// The model file; or several, or folders of them (a collection).
        #[arg(value_name = "MODEL", required = true, num_args = 1..)]
        paths: Vec<PathBuf>,
        /// Output folder (created if missing) [default: beside the model; for a collection,
        /// the current folder].
        #[arg(short, long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        opts: PipelineOpts,
        /// Take every parameter from a session file the TUI saved (options given on the
        /// command line still win), reproducing its export.
        #[arg(long, value_name = "FILE")]
        session: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(short, long)]
        quiet: bool,
        /// List the objects of the file (name, triangles, share of the area) and exit.
        #[arg(long)]
        list_objects: bool,
    },
    /// Print the gradient curve as CSV (row, height, value), bottom row first.
    Curve {
        /// The model file.
        #[arg(value_name = "MODEL")]
        path: PathBuf,
        #[command(flatten)]
        opts: PipelineOpts,
    },
    /// Tune the cuts interactively in the terminal, preview the layout and export (the
    /// command-line options give the starting parameters when there is no session file yet).
    Tui {
        /// The model file.
        #[arg(value_name = "MODEL")]
        path: PathBuf,
        #[command(flatten)]
        args: TuiArgs,
    },
    /// Write a synthetic sample pot (OBJ + MTL + PNG) made by potroll's own generator.
    Sample {
        /// Which pot.
        kind: SampleArg,
        /// Output folder (created if missing).
        #[arg(short, long, value_name = "DIR", default_value = ".")]
        out: PathBuf,
        /// Build the pot with about N triangles (finer or coarser rings, same geometry and
        /// bands) instead of the sample's own mesh.
        #[arg(long, value_name = "N")]
        triangles: Option<usize>,
    },
    /// Time `potroll unroll` stage by stage on synthetic vases of given sizes (the paper's
    /// six, 500k and 2 M triangles by default), with peak memory and the 1- to 2-thread
    /// speed-up; prints a table.
    Bench {
        /// Triangle counts, comma separated [default: 1248,1140,1984,3072,1824,87599,500000,2000000].
        #[arg(long, value_name = "N,N,...", value_delimiter = ',')]
        sizes: Vec<usize>,
        /// Threads of the timed runs.
        #[arg(long, value_name = "T", default_value_t = 2)]
        threads: usize,
        /// Skip the 1-thread runs (no speed-up column).
        #[arg(long)]
        no_speedup: bool,
        /// Internal: run one size in this process and print its line.
        #[arg(long, value_name = "N", hide = true)]
        child: Option<usize>,
    },
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum SampleArg {
    /// Three patterned bands between plain gaps and border lines.
    Vase,
    /// A bowl wider at the top.
    Bowl,
    /// A cylindrical beaker.
    Beaker,
    /// A cone narrowing upward.
    Cone,
    /// All four.
    All,
}

/// The options shared by every command that runs the pipeline.
#[derive(Args, Debug, Clone)]
pub struct PipelineOpts {
    /// Turn the pot upside down (when the mouth rule picked the wrong end).
    #[arg(long)]
    pub flip: bool,
    /// Side-view height in pixels (one curve value per row).
    #[arg(long, value_name = "PX", default_value_t = 1024, value_parser = clap::value_parser!(u32).range(16..=16384))]
    pub view_px: u32,
    /// ε of Eq. 1 in 0..1 of the normalised gradient curve [default: automatic].
    #[arg(long, value_name = "EPS")]
    pub threshold: Option<f64>,
    /// How the cuts are chosen: for fidelity (every frieze whole and apart, the stretch
    /// bounded, nothing folded) or by the paper's rule (Eq. 1 cuts, Eq. 6 merging).
    #[arg(long, value_enum, value_name = "MODE", default_value_t = SegmentArg::Fidelity)]
    pub segment: SegmentArg,
    /// Fidelity: the largest L2 stretch of a fragment.
    #[arg(long, value_name = "L2", default_value_t = 1.005)]
    pub max_stretch: f64,
    /// Drop cuts closer together than this, in percent of the pot's height.
    #[arg(long, value_name = "PCT", default_value_t = 2.0)]
    pub min_band: f64,
    /// Running median over the gradient curve before thresholding, percent of the height
    /// (0 = none).
    #[arg(long, value_name = "PCT", default_value_t = 1.0)]
    pub smooth: f64,
    /// Which wall to unroll.
    #[arg(long, value_enum, default_value_t = SideArg::Outer)]
    pub side: SideArg,
    /// Frustum fit: the radii at the segment's ends (the paper) or least squares.
    #[arg(long, value_enum, default_value_t = FitArg::Lsq)]
    pub fit: FitArg,
    /// Surface model (the paper's Figure 10 baselines).
    #[arg(long, value_enum, default_value_t = ModelArg::Frustum)]
    pub model: ModelArg,
    /// Seam azimuth in degrees about the axis, from the input's +z direction.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub seam_deg: f64,
    /// Eq. 6: merge segments whose mean gradient is below this (0..1) [default: ε].
    #[arg(long, value_name = "G")]
    pub plain: Option<f64>,
    /// Merge two neighbouring segments by index (bottom = 0), e.g. `--merge 2,3`; repeatable,
    /// applied in order before the automatic merge.
    #[arg(long, value_name = "A,B", value_parser = parse_pair)]
    pub merge: Vec<(usize, usize)>,
    /// Do not merge less-textured segments automatically (Eq. 6).
    #[arg(long)]
    pub no_auto_merge: bool,
    /// Gap between laid-out fragments, mm on the drawing.
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    pub gap: f64,
    /// Length unit of the model's coordinates; auto = metres for glTF (its specification)
    /// unless implausibly large, else millimetres.
    #[arg(long, value_enum, default_value_t = UnitsArg::Auto)]
    pub units: UnitsArg,
    /// Drawing scale, `1:N` (or just N).
    #[arg(long, value_name = "1:N", default_value = "1:1", value_parser = parse_scale)]
    pub scale: f64,
    /// Bake resolution in dpi on the drawing [default: the texture's density, at most 300].
    #[arg(long, value_name = "N")]
    pub dpi: Option<f64>,
    /// Width of the PNG preview in pixels.
    #[arg(long, value_name = "PX", default_value_t = 1200, value_parser = clap::value_parser!(u32).range(16..=20000))]
    pub preview_px: u32,
    /// The object of a multi-object file to unroll (a glTF node or OBJ `o`/`g` name, see
    /// `unroll --list-objects`) [default: the largest by surface area].
    #[arg(long, value_name = "NAME")]
    pub object: Option<String>,
    /// Unroll handles, spouts and lugs with the body instead of leaving them out.
    #[arg(long)]
    pub keep_handles: bool,
    /// Leave out facets tilted more than DEG from their band's frustum (they would collapse
    /// onto slivers); 90 keeps every facet.
    #[arg(long, value_name = "DEG", default_value_t = 75.0)]
    pub max_tilt: f64,
    /// Sheet layout: the profile left of the rollout (landscape) or above it (portrait).
    #[arg(long, value_enum, default_value_t = SheetArg::Landscape)]
    pub sheet: SheetArg,
    /// Paper: fit (sized to the content), A4 or A3 (the largest standard scale not above
    /// --scale at which the sheet fits: 1:1, 1:2, 1:2.5, 1:3, 1:4, 1:5, 1:10).
    #[arg(long, value_name = "PAPER", default_value = "fit", value_parser = parse_paper)]
    pub paper: Paper,
    /// Also write the sheet as NAME.pdf.
    #[arg(long)]
    pub pdf: bool,
    /// Date in the title block, YYYY-MM-DD [default: today, UTC].
    #[arg(long, value_name = "YYYY-MM-DD", value_parser = parse_date)]
    pub date: Option<String>,
    /// Do not trace the decoration into vector line art (the `linework` layer).
    #[arg(long)]
    pub no_linework: bool,
    /// Line art: ink is luminance below this, 0..1 [default: Otsu's threshold per fragment].
    #[arg(long, value_name = "Y")]
    pub ink_threshold: Option<f64>,
    /// Line art: smoothing and simplification tolerance, mm on the drawing.
    #[arg(long, value_name = "MM", default_value_t = 0.1)]
    pub line_tol: f64,
    /// Add a `distortion` layer colouring every triangle by its area ratio or L2 stretch.
    #[arg(long, value_enum, value_name = "WHAT")]
    pub distortion: Option<DistortionArg>,
    /// Write each fragment's L2 / L∞ stretch under its number.
    #[arg(long)]
    pub annotate: bool,
    /// Refuse a model that would need more memory than this (estimated from its size and
    /// header before loading): bytes, or with a suffix k, M, G (binary: 1G = 1024³ bytes).
    #[arg(long, value_name = "SIZE", default_value = "4G", value_parser = crate::io::memory::parse_size)]
    pub max_memory: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SheetArg {
    Landscape,
    Portrait,
}

fn parse_paper(s: &str) -> std::result::Result<Paper, String> {
    match s.to_ascii_lowercase().as_str() {
        "fit" => Ok(Paper::Fit),
        "a4" => Ok(Paper::A4),
        "a3" => Ok(Paper::A3),
        _ => Err(format!("expected fit, A4 or A3, got {s:?}")),
    }
}

fn parse_date(s: &str) -> std::result::Result<String, String> {
    crate::export::check_date(s).map(|()| s.to_string())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DistortionArg {
    /// Plane area over 3D area.
    Area,
    /// Sander's L2 stretch.
    L2,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SegmentArg {
    Fidelity,
    Paper,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SideArg {
    Outer,
    Inner,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FitArg {
    Ends,
    Lsq,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    Frustum,
    Cylinder,
    PiecewiseCylinder,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    Auto,
    Mm,
    Cm,
    M,
}

fn parse_pair(s: &str) -> std::result::Result<(usize, usize), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected two segment indices like 2,3, got {s:?}"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("{t:?} is not a segment index"))
    };
    Ok((p(a)?, p(b)?))
}

fn parse_scale(s: &str) -> std::result::Result<f64, String> {
    let n = s.strip_prefix("1:").unwrap_or(s);
    match n.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a scale like 1:5, got {s:?}")),
    }
}

impl PipelineOpts {
    /// The parameters these options ask for, checked for range.
    pub fn params(&self) -> Result<Params> {
        let bad = |name, message: String| Err(Error::Param { name, message });
        if let Some(t) = self.threshold.filter(|t| !(0.0..=1.0).contains(t)) {
            return bad("--threshold", format!("{t} is outside 0..1"));
        }
        if !(0.0..50.0).contains(&self.min_band) {
            return bad(
                "--min-band",
                format!("{} is outside 0..50 %", self.min_band),
            );
        }
        if !(self.max_stretch >= 1.0 && self.max_stretch <= 10.0) {
            return bad(
                "--max-stretch",
                format!("{} is outside 1..10", self.max_stretch),
            );
        }
        if !(0.0..=20.0).contains(&self.smooth) {
            return bad("--smooth", format!("{} is outside 0..20 %", self.smooth));
        }
        if let Some(p) = self.plain.filter(|p| !(0.0..=1.0).contains(p)) {
            return bad("--plain", format!("{p} is outside 0..1"));
        }
        if !(0.0..=1000.0).contains(&self.gap) {
            return bad("--gap", format!("{} mm is outside 0..1000", self.gap));
        }
        if !self.seam_deg.is_finite() {
            return bad("--seam-deg", "must be a finite angle".into());
        }
        if !(0.0..=90.0).contains(&self.max_tilt) {
            return bad(
                "--max-tilt",
                format!("{} is outside 0..90 degrees", self.max_tilt),
            );
        }
        if let Some(d) = self.dpi.filter(|d| !(1.0..=2400.0).contains(d)) {
            return bad("--dpi", format!("{d} is outside 1..2400"));
        }
        if let Some(t) = self.ink_threshold.filter(|t| !(0.0..=1.0).contains(t)) {
            return bad("--ink-threshold", format!("{t} is outside 0..1"));
        }
        if !(self.line_tol > 0.0 && self.line_tol <= 10.0) {
            return bad(
                "--line-tol",
                format!(
                    "{} mm is outside 0..10 (and must be above 0)",
                    self.line_tol
                ),
            );
        }
        Ok(Params {
            flip: self.flip,
            view_px: self.view_px,
            threshold: self.threshold,
            min_band_pct: self.min_band,
            segment: match self.segment {
                SegmentArg::Fidelity => SegmentMode::Fidelity,
                SegmentArg::Paper => SegmentMode::Paper,
            },
            max_stretch: self.max_stretch,
            smooth_pct: self.smooth,
            side: match self.side {
                SideArg::Outer => Side::Outer,
                SideArg::Inner => Side::Inner,
            },
            fit: match self.fit {
                FitArg::Ends => FitKind::Ends,
                FitArg::Lsq => FitKind::Lsq,
            },
            model: match self.model {
                ModelArg::Frustum => SurfaceModel::Frustum,
                ModelArg::Cylinder => SurfaceModel::Cylinder,
                ModelArg::PiecewiseCylinder => SurfaceModel::PiecewiseCylinder,
            },
            seam_deg: self.seam_deg,
            plain: self.plain,
            auto_merge: !self.no_auto_merge,
            merges: self.merge.clone(),
            gap_mm: self.gap,
            units: match self.units {
                UnitsArg::Auto => None,
                UnitsArg::Mm => Some(Units::Mm),
                UnitsArg::Cm => Some(Units::Cm),
                UnitsArg::M => Some(Units::M),
            },
            scale: self.scale,
            dpi: self.dpi,
            preview_px: self.preview_px,
            object: self.object.clone(),
            keep_handles: self.keep_handles,
            max_tilt_deg: self.max_tilt,
            sheet: match self.sheet {
                SheetArg::Landscape => Orientation::Landscape,
                SheetArg::Portrait => Orientation::Portrait,
            },
            paper: self.paper,
            pdf: self.pdf,
            date: self.date.clone(),
            linework: !self.no_linework,
            ink_threshold: self.ink_threshold,
            line_tol_mm: self.line_tol,
            distortion_map: self.distortion.map(|d| match d {
                DistortionArg::Area => DistortionMap::Area,
                DistortionArg::L2 => DistortionMap::L2,
            }),
            annotate: self.annotate,
            ..Params::default()
        })
    }
}

/// What a command ended with, for the exit code.
#[derive(Debug)]
pub enum Failure {
    /// Bad input (exit 1).
    Input(Error),
    /// Bad usage (exit 2).
    Usage(Error),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        match e {
            Error::Param { .. } => Failure::Usage(e),
            e => Failure::Input(e),
        }
    }
}

/// Runs a parsed command line; `matches` tells which options were given explicitly.
pub fn run(cli: Cli, matches: &clap::ArgMatches) -> std::result::Result<(), Failure> {
    let Some(command) = cli.command else {
        let Some(model) = cli.model else {
            return Err(Failure::Usage(Error::Param {
                name: "MODEL",
                message: "give a model file or a command (see potroll --help)".into(),
            }));
        };
        // `potroll frobnicate` is a mistyped command, not a missing model.
        let model_ext = model.extension().and_then(|e| e.to_str()).is_some_and(|e| {
            ["obj", "gltf", "glb", "ply"].contains(&e.to_ascii_lowercase().as_str())
        });
        if !model_ext && !model.exists() {
            return Err(Failure::Usage(Error::Param {
                name: "MODEL",
                message: format!(
                    "{:?} is neither a command nor a model file (.obj, .gltf, .glb, .ply)",
                    model.display().to_string()
                ),
            }));
        }
        return tui_cmd(model, cli.tui, explicit_ids(matches));
    };
    match command {
        Command::Tui { path, args } => {
            let explicit = matches
                .subcommand_matches("tui")
                .map(explicit_ids)
                .unwrap_or_default();
            tui_cmd(path, args, explicit)?
        }
        Command::Unroll {
            paths,
            out,
            opts,
            session,
            quiet,
            list_objects: list,
        } => {
            let collection = crate::collection::is_collection(&paths);
            if collection && list {
                return Err(Failure::Usage(Error::Param {
                    name: "--list-objects",
                    message: "give one model file".into(),
                }));
            }
            let model = paths.first().cloned().unwrap_or_default();
            if list {
                let (loaded, objects) = load_model_objects_within(&model, opts.max_memory)?;
                print!("{}", objects_table(&loaded, &objects));
                return Ok(());
            }
            let mut params = opts.params()?;
            if let Some(file) = session {
                let explicit = |id: &str| {
                    matches.subcommand_matches("unroll").is_some_and(|m| {
                        m.value_source(id) == Some(clap::parser::ValueSource::CommandLine)
                    })
                };
                params = overlay(crate::session::load(&file)?.params, params, explicit);
            }
            if collection {
                let root = out.unwrap_or_else(|| PathBuf::from("."));
                let max_memory = opts.max_memory;
                crate::collection::run(&paths, &root, &params, quiet, |m, dir, p| {
                    unroll_cmd(m, dir, p, max_memory, true)
                })?;
                return Ok(());
            }
            let dir = out.unwrap_or_else(|| {
                model
                    .parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
            });
            unroll_cmd(&model, &dir, &params, opts.max_memory, quiet)?;
        }
        Command::Curve { path: model, opts } => {
            let params = opts.params()?;
            let (loaded, objects) = load_model_objects_within(&model, opts.max_memory)?;
            let (mut loaded, note) =
                select_object(loaded, &objects, params.object.as_deref(), &model)?;
            if let Some(note) = note {
                eprintln!("potroll: {note}");
                loaded.warnings.push(note);
            }
            let prep = prepare(&model, loaded, &params)?;
            let mut csv = String::from("row,height,value\n");
            for (i, (h, v)) in prep
                .curve
                .heights
                .iter()
                .zip(&prep.curve.values)
                .enumerate()
            {
                csv.push_str(&format!("{i},{h:.4},{v:.6}\n"));
            }
            print!("{csv}");
        }
        Command::Bench {
            sizes,
            threads,
            no_speedup,
            child,
        } => {
            if let Some(n) = child {
                println!("{}", crate::bench::child(n, threads)?);
            } else {
                let sizes = if sizes.is_empty() {
                    crate::bench::DEFAULT_SIZES.to_vec()
                } else {
                    sizes
                };
                let exe = crate::bench::current_exe()?;
                print!(
                    "{}",
                    crate::bench::bench(&exe, &sizes, threads, !no_speedup)?
                );
            }
        }
        Command::Sample {
            kind,
            out,
            triangles,
        } => {
            let kinds: Vec<SampleKind> = match kind {
                SampleArg::Vase => vec![SampleKind::Vase],
                SampleArg::Bowl => vec![SampleKind::Bowl],
                SampleArg::Beaker => vec![SampleKind::Beaker],
                SampleArg::Cone => vec![SampleKind::Cone],
                SampleArg::All => SampleKind::ALL.to_vec(),
            };
            std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
            for k in kinds {
                for p in write_sample_sized(k, &out, triangles)? {
                    println!("{}", p.display());
                }
            }
        }
    }
    Ok(())
}

/// `potroll tui MODEL` (and `potroll MODEL`).
/// The ids of the options `m` got from the command line itself (not defaults).
fn explicit_ids(m: &clap::ArgMatches) -> Vec<String> {
    m.ids()
        .filter(|id| m.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine))
        .map(|id| id.as_str().to_string())
        .collect()
}

fn tui_cmd(
    model: PathBuf,
    args: TuiArgs,
    explicit: Vec<String>,
) -> std::result::Result<(), Failure> {
    let params = args.opts.params()?;
    // Whatever can be told of the model without parsing it is told before the screen is
    // taken (the TUI itself checks first its theme, then a missing model or a folder).
    if model.is_file() {
        preflight(&model, args.opts.max_memory)?;
    }
    crate::tui::run(crate::tui::TuiOptions {
        model,
        session: args.session,
        out_dir: args.out,
        theme: args.theme,
        params,
        explicit,
        graphics: args.graphics,
    })?;
    Ok(())
}

/// The parameters of a session, with those given explicitly on the command line
/// (`explicit(option id)`) taken from `cli` instead.
pub fn overlay(session: Params, cli: Params, explicit: impl Fn(&str) -> bool) -> Params {
    let mut p = session;
    macro_rules! take {
        ($($id:literal => $field:ident),* $(,)?) => {
            $(if explicit($id) { p.$field = cli.$field.clone(); })*
        };
    }
    take!(
        "flip" => flip, "view_px" => view_px, "threshold" => threshold,
        "min_band" => min_band_pct, "smooth" => smooth_pct, "side" => side, "fit" => fit,
        "model" => model, "seam_deg" => seam_deg, "plain" => plain, "gap" => gap_mm,
        "units" => units, "scale" => scale, "dpi" => dpi, "preview_px" => preview_px,
        "object" => object, "max_tilt" => max_tilt_deg, "sheet" => sheet, "paper" => paper,
        "pdf" => pdf, "date" => date, "ink_threshold" => ink_threshold, "line_tol" => line_tol_mm,
        "distortion" => distortion_map, "annotate" => annotate, "segment" => segment,
        "max_stretch" => max_stretch,
    );
    if explicit("no_linework") {
        p.linework = cli.linework;
    }
    if explicit("merge") {
        p.merges = cli.merges.clone();
    }
    if explicit("keep_handles") {
        p.keep_handles = cli.keep_handles;
    }
    if explicit("no_auto_merge") {
        p.auto_merge = cli.auto_merge;
    }
    p
}

/// `potroll unroll`: the whole pipeline with progress on stderr.
pub fn unroll_cmd(
    model: &Path,
    dir: &Path,
    params: &Params,
    max_memory: u64,
    quiet: bool,
) -> Result<crate::collection::ModelSummary> {
    let say = |msg: &str| {
        if !quiet {
            eprintln!("potroll: {msg}");
        }
    };
    let start = Instant::now();
    let name = model
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    say(&format!("loading {}", model.display()));
    let mut load_timing = Timings::default();
    let (loaded, objects) =
        load_timing.time("load", || load_model_objects_within(model, max_memory))?;
    let (mut loaded, note) = select_object(loaded, &objects, params.object.as_deref(), model)?;
    // The note travels with the load warnings: printed here, kept in the report.
    loaded.warnings.extend(note);
    for w in &loaded.warnings {
        say(&format!("warning: {w}"));
    }
    say(&format!(
        "{} triangles; estimating the axis, rendering 4 side views at {} px",
        loaded.mesh.triangles.len(),
        params.view_px
    ));
    let n_load_warnings = loaded.warnings.len();
    let mut prep = prepare(model, loaded, params)?;
    prep.timings.0.splice(0..0, load_timing.0);
    for w in prep.warnings.iter().skip(n_load_warnings) {
        say(&format!("warning: {w}"));
    }
    let mut timings = Timings::default();
    let seg = timings.time("segment", || segment(&prep, params))?;
    let unrolled = timings.time("unroll", || unroll_all(&prep, &seg, params));
    say(&match seg.mode {
        SegmentMode::Paper => format!(
            "ε {:.3}: {} cuts, {} fragments after merging; baking and writing",
            seg.threshold,
            seg.raw_cuts.len(),
            seg.segments.len()
        ),
        SegmentMode::Fidelity => format!(
            "ε {:.3}: {} cuts for fidelity, {} fragments; baking and writing",
            seg.threshold,
            seg.cuts.len(),
            seg.segments.len()
        ),
    });
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let tilted = seg
        .segments
        .iter()
        .map(|s| s.tilted.triangles)
        .sum::<usize>();
    if tilted > 0 {
        say(&format!(
            "{tilted} facets tilted more than {}° from their band's frustum left out (--max-tilt)",
            params.max_tilt_deg
        ));
    }
    let (outputs, warnings) = export(&prep, &seg, &unrolled, params, dir, &name, timings)?;
    for w in &warnings {
        say(&format!("warning: {w}"));
    }
    for p in outputs.all() {
        say(&format!("wrote {}", p.display()));
    }
    say(&format!(
        "done in {:.2} s: L2 stretch {:.4}, symmetry residual {:.2} %",
        start.elapsed().as_secs_f64(),
        unrolled.distortion.l2,
        prep.axis.residual * 100.0
    ));
    Ok(crate::collection::ModelSummary {
        fragments: unrolled.fragments.len(),
        threshold: seg.threshold,
        l2: unrolled.distortion.l2,
    })
}

/// `unroll --list-objects`: one line per object, `NAME<TAB>N triangles<TAB>S %` (S the
/// share of the surface area), in file order.
pub fn objects_table(loaded: &crate::io::Loaded, objects: &[crate::io::Object]) -> String {
    list_objects(&loaded.mesh, objects)
        .iter()
        .map(|o| {
            format!(
                "{}\t{} triangles\t{:.1} %\n",
                o.name,
                o.triangles,
                o.share * 100.0
            )
        })
        .collect()
}

/// Writes sample `kind` as NAME.obj, NAME.mtl and NAME.png into `dir`.
pub fn write_sample(kind: SampleKind, dir: &Path) -> Result<Vec<PathBuf>> {
    write_sample_sized(kind, dir, None)
}

/// [`write_sample`], with about `triangles` triangles when given
/// ([`crate::synth::sample_with_triangles`]).
pub fn write_sample_sized(
    kind: SampleKind,
    dir: &Path,
    triangles: Option<usize>,
) -> Result<Vec<PathBuf>> {
    let (mesh, _) = match triangles {
        Some(n) => crate::synth::sample_with_triangles(kind, n),
        None => sample(kind),
    };
    let name = kind.name();
    let tex = mesh
        .materials
        .first()
        .and_then(|m| m.texture.clone())
        .ok_or_else(|| Error::Output {
            path: dir.join(name),
            message: "sample has no texture".into(),
        })?;
    let png_path = dir.join(format!("{name}.png"));
    let img =
        image::RgbaImage::from_raw(tex.width, tex.height, tex.rgba.clone()).ok_or_else(|| {
            Error::Output {
                path: png_path.clone(),
                message: "texture buffer has the wrong size".into(),
            }
        })?;
    let rgb = image::DynamicImage::ImageRgba8(img).to_rgb8();
    let mut png = Vec::new();
    rgb.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| Error::Image {
            path: png_path.clone(),
            message: e.to_string(),
        })?;
    let files = vec![
        (
            dir.join(format!("{name}.obj")),
            textured_obj(&mesh, &format!("{name}.mtl"), name).into_bytes(),
        ),
        (
            dir.join(format!("{name}.mtl")),
            mtl(name, &format!("{name}.png")).into_bytes(),
        ),
        (png_path, png),
    ];
    write_all_atomic(&files)?;
    Ok(files.into_iter().map(|(p, _)| p).collect())
}
