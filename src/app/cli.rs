//! The command line: `potroll unroll`, `potroll curve`, `potroll sample`, `potroll tui`
//! (and `potroll MODEL`, short for `potroll tui MODEL`).

use crate::app::flags::{OPTIONS, flag, hint_words};
use clap::{Args, Parser, Subcommand, ValueEnum};
use potroll::io::output::atomic::write_all_atomic;
use potroll::io::output::export::export_worded;
use potroll::io::output::obj_out::{mtl, textured_obj};
use potroll::io::{
    list_objects, load_model_objects_within, preflight, roles_and_ranking, select_objects,
};
use potroll::mesh::synth::{SampleKind, SampleSize, sample_sized};
use potroll::params::{
    DistortionMap, Field, FitKind, Ink, Orientation, Paper, Params, SegmentMode, Side,
    SurfaceModel, Units,
};
use potroll::pipeline::{Timings, prepare, segment, unroll_all};
use potroll::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The words of the segmentation, as the CLI, the TUI, the JSON report and the sheet use them
/// (the end of `--help`).
pub const WORDS: &str = "\
Words: the crossings are the heights where the gradient curve crosses ε (Eq. 1); they divide
the pot into strips. Merging (Eq. 6, --merge, the TUI) joins strips into the fragments drawn,
numbered from the bottom (0) on the sheet, in the TUI and in the JSON report; the cuts are the
crossings left between fragments. rim ø is the mouth's diameter, max ø the widest.";

/// What `potroll` alone prints (on stderr, exit 2): the commands most runs need, and where
/// the rest is.
pub const SHORT_USAGE: &str = "\
Unroll the decorations painted on 3D pottery into a flat, publishable drawing.

Usage:
  potroll unroll MODEL [-o DIR]   unroll a model into a sheet (SVG, PNG preview, JSON report)
  potroll tui MODEL               tune the cuts in the terminal (or just: potroll MODEL)
  potroll sample vase             write a sample pot to try them on

potroll --help for all commands and options
";

/// Unroll the decorations painted on 3D pottery into a flat, publishable drawing.
#[derive(Parser, Debug)]
#[command(
    name = "potroll",
    version,
    about,
    long_about = None,
    args_conflicts_with_subcommands = true,
    arg_required_else_help = true,
    after_help = WORDS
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
    /// Session file, saved after every change and restored on start [default: one per model
    /// in the user's state folder, $XDG_STATE_HOME/potroll/sessions or
    /// ~/.local/state/potroll/sessions; an export also writes STEM.potroll.toml beside its
    /// files].
    #[arg(long, value_name = "FILE")]
    pub session: Option<PathBuf>,
    /// Export folder (created if missing) [default: beside the model]; the export writes
    /// STEM.potroll.{svg,png,json,obj} and STEM.potroll.toml there.
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Colour theme: dark, light, high-contrast, or the path of a theme file (NO_COLOR set:
    /// no colours).
    #[arg(long, value_name = "NAME|PATH")]
    pub theme: Option<String>,
    /// How the preview is drawn: kitty or sixel graphics where the terminal answers the
    /// query (auto; half blocks inside tmux or when it does not answer), one of them forced,
    /// or half blocks only (`g` cycles at run time).
    #[arg(long, value_enum, value_name = "MODE", default_value_t = crate::app::tui::graphics::GraphicsChoice::Auto)]
    pub graphics: crate::app::tui::graphics::GraphicsChoice,
    #[command(flatten)]
    pub opts: PipelineOpts,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Unroll a textured model (OBJ+MTL, glTF/GLB, PLY) into STEM.potroll.svg (the sheet),
    /// STEM.potroll.png (its preview), STEM.potroll.json (the report) and STEM.potroll.obj (the
    /// flattened mesh). Several models or folders: each into OUT/STEM/, in parallel, with
    /// OUT/potroll-summary.csv.
    #[command(after_help = WORDS)]
    Unroll {
        /// The model file; or several, or folders of them (a collection).
        #[arg(value_name = "MODEL", required = true, num_args = 1..)]
        paths: Vec<PathBuf>,
        /// Output folder (created if missing) [default: beside the model; for a collection,
        /// potroll-out in the current folder]. Nothing the run reads is ever written over.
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
        /// List the objects of the file (name, triangles, share of the area, which vessel
        /// each belongs to or why it is left out) and exit.
        #[arg(long)]
        list_objects: bool,
        /// Unroll every vessel of a multi-object file (a tea set) into its own folder
        /// `OUT/NAME/`, with a summary.
        #[arg(long, conflicts_with = "object")]
        each_vessel: bool,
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
    #[command(after_help = WORDS)]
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
        /// Paint the texture at W × H texels instead of the sample's own size (1024 wide),
        /// e.g. 4096x2048 for a photoscan's.
        #[arg(long, value_name = "WxH", value_parser = parse_texture_size)]
        texture: Option<(u32, u32)>,
        /// Add grain to the texture, like a photo's sensor noise: each texel's grey level
        /// moves by up to ±LEVELS (of 255), the same on every run.
        #[arg(long, value_name = "LEVELS", default_value_t = 0)]
        grain: u8,
    },
    /// Time `potroll unroll` stage by stage on synthetic vases of given sizes (the paper's
    /// six, 500k and 2 M triangles by default), with peak memory and the 1- to 2-thread
    /// speed-up; prints a table.
    Bench {
        /// Cases, comma separated: a triangle count N, with a texture size N@WxH and a grain
        /// N@WxH~G as `potroll sample` makes them
        /// [default: 1248,1140,1984,3072,1824,87599,87599@2048x1024,300000@4096x2048~16,500000,2000000].
        #[arg(long, value_name = "N[@WxH[~G]],...", value_delimiter = ',')]
        sizes: Vec<crate::app::bench::Case>,
        /// Threads of the timed runs.
        #[arg(long, value_name = "T", default_value_t = 2)]
        threads: usize,
        /// Skip the 1-thread runs (no speed-up column).
        #[arg(long)]
        no_speedup: bool,
        /// Internal: run one size in this process and print its line.
        #[arg(long, value_name = "CASE", hide = true)]
        child: Option<crate::app::bench::Case>,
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

/// The options shared by every command that runs the pipeline. Their defaults are those of
/// [`Params::default`], their value enums the library's own.
#[derive(Args, Debug, Clone)]
pub struct PipelineOpts {
    /// Turn the pot upside down (when the mouth rule picked the wrong end).
    #[arg(long)]
    pub flip: bool,
    /// Side-view height in pixels (one curve value per row).
    #[arg(long, value_name = "PX", default_value_t = Params::default().view_px, value_parser = clap::value_parser!(u32).range(16..=16384))]
    pub view_px: u32,
    /// ε of Eq. 1 in 0..1 of the normalised gradient curve [default: automatic].
    #[arg(long, value_name = "EPS")]
    pub threshold: Option<f64>,
    /// How the cuts are chosen: for fidelity (every frieze whole and apart, the stretch
    /// bounded, nothing folded) or by the paper's rule (Eq. 1 cuts, Eq. 6 merging).
    #[arg(long, value_enum, value_name = "MODE", default_value_t = Params::default().segment)]
    pub segment: SegmentMode,
    /// Fidelity: the largest L2 stretch of a fragment.
    #[arg(long, value_name = "L2", default_value_t = Params::default().max_stretch)]
    pub max_stretch: f64,
    /// Drop crossings closer together (or to the foot or rim) than this, in percent of the
    /// pot's height: the thinnest strip.
    #[arg(long, value_name = "PCT", default_value_t = Params::default().min_band_pct)]
    pub min_band: f64,
    /// Running median over the gradient curve before thresholding, percent of the height
    /// (0 = none).
    #[arg(long, value_name = "PCT", default_value_t = Params::default().smooth_pct)]
    pub smooth: f64,
    /// Which wall to unroll.
    #[arg(long, value_enum, default_value_t = Params::default().side)]
    pub side: Side,
    /// Frustum fit: the radii at the fragment's ends (the paper) or least squares.
    #[arg(long, value_enum, default_value_t = Params::default().fit)]
    pub fit: FitKind,
    /// Surface model (the paper's Figure 10 baselines).
    #[arg(long, value_enum, default_value_t = Params::default().model)]
    pub model: SurfaceModel,
    /// Seam azimuth in degrees about the axis, from the input's +z direction.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = Params::default().seam_deg,
        allow_negative_numbers = true
    )]
    pub seam_deg: f64,
    /// Eq. 6: merge strips whose mean gradient is below this (0..1) into a neighbour
    /// [default: ε].
    #[arg(long, value_name = "G")]
    pub plain: Option<f64>,
    /// Merge two neighbouring fragments, numbered as the sheet and the TUI's list number them
    /// without --merge (bottom = 0), e.g. `--merge 2,3`; repeatable, all in that one
    /// numbering (`--merge 1,2 --merge 2,3` joins three).
    #[arg(long, value_name = "A,B", value_parser = parse_pair)]
    pub merge: Vec<(usize, usize)>,
    /// Do not merge plain strips into their neighbours automatically (Eq. 6).
    #[arg(long)]
    pub no_auto_merge: bool,
    /// Gap between laid-out fragments, mm on the drawing.
    #[arg(long, value_name = "MM", default_value_t = Params::default().gap_mm)]
    pub gap: f64,
    /// Length unit of the model's coordinates; auto = metres for glTF (its specification)
    /// unless implausibly large, else millimetres.
    #[arg(long, value_name = "UNITS", default_value = "auto", value_parser = units_parser())]
    pub units: UnitsOrAuto,
    /// Drawing scale, `1:N` (or just N).
    // Written as the scale is read (a test checks it is `Params::default().scale`).
    #[arg(long, value_name = "1:N", default_value = "1:1", value_parser = parse_scale)]
    pub scale: f64,
    /// Bake resolution in dpi on the drawing [default: the texture's density, at most 300].
    #[arg(long, value_name = "N")]
    pub dpi: Option<f64>,
    /// Width of the PNG preview in pixels.
    #[arg(long, value_name = "PX", default_value_t = Params::default().preview_px, value_parser = clap::value_parser!(u32).range(16..=20000))]
    pub preview_px: u32,
    /// An object of a multi-object file to unroll (a glTF node or OBJ `o`/`g` name, see
    /// `unroll --list-objects`); repeat it for a union, or `all` for every object [default:
    /// the vessel found among the objects, stands, boxes and label cards left out].
    #[arg(long, value_name = "NAME")]
    pub object: Vec<String>,
    /// Unroll handles, spouts and lugs with the body instead of leaving them out.
    #[arg(long)]
    pub keep_handles: bool,
    /// Leave out facets tilted more than DEG from their band's frustum (they would collapse
    /// onto slivers); 90 keeps every facet.
    #[arg(long, value_name = "DEG", default_value_t = Params::default().max_tilt_deg)]
    pub max_tilt: f64,
    /// Sheet layout: the profile left of the rollout (landscape) or above it (portrait).
    #[arg(long, value_enum, default_value_t = Params::default().sheet)]
    pub sheet: Orientation,
    /// Paper: fit (sized to the content), A4 or A3 (the largest standard scale not above
    /// --scale at which the sheet fits: 1:1, 1:2, 1:2.5, 1:3, 1:4, 1:5, 1:10).
    #[arg(long, value_enum, value_name = "PAPER", ignore_case = true, default_value_t = Params::default().paper)]
    pub paper: Paper,
    /// Also write the sheet as STEM.potroll.pdf.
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
    /// Line art: which luminance class is the ink: `dark` (dark paint on clay; black gloss
    /// round reserved figures) or `light` (white slip or light paint on dark clay).
    #[arg(long, value_enum, value_name = "CLASS", default_value_t = Ink::Dark)]
    pub ink: Ink,
    /// Line art: smoothing and simplification tolerance, mm on the drawing.
    #[arg(long, value_name = "MM", default_value_t = Params::default().line_tol_mm)]
    pub line_tol: f64,
    /// Add a `distortion` layer colouring every triangle by its area ratio or L2 stretch.
    #[arg(long, value_enum, value_name = "WHAT")]
    pub distortion: Option<DistortionMap>,
    /// Write each fragment's L2 / L∞ stretch in its middle.
    #[arg(long)]
    pub annotate: bool,
    /// Refuse a model that would need more memory than this (estimated from its size and
    /// header before loading): bytes, or with a suffix k, M, G (binary: 1G = 1024³ bytes).
    #[arg(long, value_name = "SIZE", default_value = "4G", value_parser = potroll::io::input::memory::parse_size)]
    pub max_memory: u64,
}

/// [`Params::units`]: `None` is automatic. An alias, so that clap takes it for a value (the
/// value of `--units auto`), not for an optional argument.
pub type UnitsOrAuto = Option<Units>;

/// `--units`: `auto` (the value `None`) or one of [`Units`].
fn units_parser() -> impl clap::builder::TypedValueParser<Value = Option<Units>> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    let values = std::iter::once(PossibleValue::new("auto")).chain(
        Units::value_variants()
            .iter()
            .filter_map(ValueEnum::to_possible_value),
    );
    PossibleValuesParser::new(values).map(|s| Units::from_str(&s, false).ok())
}

fn parse_date(s: &str) -> std::result::Result<String, String> {
    potroll::io::output::export::check_date(s).map(|()| s.to_string())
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
    /// The parameters these options ask for, checked for range ([`Params::validate`]).
    pub fn params(&self) -> Result<Params> {
        let params = self.unchecked_params();
        params.validate()?;
        Ok(params)
    }

    /// The parameters these options ask for, as given.
    fn unchecked_params(&self) -> Params {
        Params {
            flip: self.flip,
            view_px: self.view_px,
            threshold: self.threshold,
            min_band_pct: self.min_band,
            segment: self.segment,
            max_stretch: self.max_stretch,
            smooth_pct: self.smooth,
            side: self.side,
            fit: self.fit,
            model: self.model,
            seam_deg: self.seam_deg,
            plain: self.plain,
            auto_merge: !self.no_auto_merge,
            merges: self.merge.clone(),
            gap_mm: self.gap,
            units: self.units,
            scale: self.scale,
            dpi: self.dpi,
            preview_px: self.preview_px,
            objects: self.object.clone(),
            keep_handles: self.keep_handles,
            max_tilt_deg: self.max_tilt,
            sheet: self.sheet,
            paper: self.paper,
            pdf: self.pdf,
            date: self.date.clone(),
            linework: !self.no_linework,
            ink_threshold: self.ink_threshold,
            ink: self.ink,
            line_tol_mm: self.line_tol,
            distortion_map: self.distortion,
            annotate: self.annotate,
            ..Params::default()
        }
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
            Error::Param(_) | Error::Argument { .. } => Failure::Usage(e),
            e => Failure::Input(e),
        }
    }
}

/// The one-line message of `e` on the command line: the library's, with the option a
/// parameter error or a limit comes from named by its flag.
pub fn describe(e: &Error) -> String {
    match e {
        Error::Param(p) => format!("invalid parameter {}: {}", flag(p.field), p.message),
        Error::TooLarge { path, need, limit } => format!(
            "{}: would need about {} of memory (estimated from its size and header), more than the --max-memory limit of {}; raise --max-memory or decimate the mesh",
            path.display(),
            potroll::io::input::memory::human(*need),
            potroll::io::input::memory::human(*limit)
        ),
        Error::OverwritesInput { .. } | Error::NotAFolder { .. } => {
            let text = e.to_string();
            match text.strip_suffix(')') {
                Some(open) => format!("{open} with -o)"),
                None => format!("{text} with -o"),
            }
        }
        e => e.to_string(),
    }
}

/// Runs a parsed command line; `matches` tells which options were given explicitly.
/// What to say of `word`, given where a command or a model was expected and neither: with
/// the command it is nearest to, when one is a typo away (at most two letters changed).
pub fn not_a_command(word: &str) -> String {
    let mut message =
        format!("{word:?} is neither a command nor a model file (.obj, .gltf, .glb, .ply)");
    if let Some(name) = nearest_command(word) {
        message.push_str(&format!("; did you mean `potroll {name}`?"));
    }
    message
}

/// The command `word` is a typo of (edit distance at most 2, and less than its length).
pub fn nearest_command(word: &str) -> Option<String> {
    let names: Vec<String> = <Cli as clap::CommandFactory>::command()
        .get_subcommands()
        .filter(|c| !c.is_hide_set())
        .map(|c| c.get_name().to_string())
        .collect();
    names
        .into_iter()
        .map(|n| (edit_distance(word, &n), n))
        .filter(|(d, n)| *d <= 2 && *d < n.len().min(word.chars().count()))
        .min()
        .map(|(_, n)| n)
}

/// Levenshtein distance over characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (prev + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

pub fn run(cli: Cli, matches: &clap::ArgMatches) -> std::result::Result<(), Failure> {
    let Some(command) = cli.command else {
        let Some(model) = cli.model else {
            return Err(Failure::Usage(Error::Argument {
                name: "MODEL",
                message: "give a model file or a command (see potroll --help)".into(),
            }));
        };
        // `potroll frobnicate` is a mistyped command, not a missing model.
        let model_ext = model.extension().and_then(|e| e.to_str()).is_some_and(|e| {
            ["obj", "gltf", "glb", "ply"].contains(&e.to_ascii_lowercase().as_str())
        });
        if !model_ext && !model.exists() {
            return Err(Failure::Usage(Error::Argument {
                name: "MODEL",
                message: not_a_command(&model.display().to_string()),
            }));
        }
        return tui_cmd(model, cli.tui, given_fields(matches));
    };
    match command {
        Command::Tui { path, args } => {
            let given = matches
                .subcommand_matches("tui")
                .map(given_fields)
                .unwrap_or_default();
            tui_cmd(path, args, given)?;
        }
        Command::Unroll {
            paths,
            out,
            opts,
            session,
            quiet,
            list_objects: list,
            each_vessel,
        } => {
            let collection = crate::app::collection::is_collection(&paths);
            for (asked, name) in [(list, "--list-objects"), (each_vessel, "--each-vessel")] {
                if collection && asked {
                    return Err(Failure::Usage(Error::Argument {
                        name,
                        message: "give one model file".into(),
                    }));
                }
            }
            let model = paths.first().cloned().unwrap_or_default();
            if list {
                let (loaded, objects) = load_model_objects_within(&model, opts.max_memory)?;
                let (table, ranking) = objects_table(&loaded, &objects);
                print!("{table}");
                if !quiet {
                    for line in ranking {
                        eprintln!("potroll: {line}");
                    }
                }
                return Ok(());
            }
            let cli_params = opts.params()?;
            let saved = match session {
                Some(file) => Some(crate::app::session::load(&file)?.params),
                None => None,
            };
            let given = matches
                .subcommand_matches("unroll")
                .map(given_fields)
                .unwrap_or_default();
            let params = crate::app::session::merge(saved, &cli_params, &given);
            if collection {
                let root =
                    out.unwrap_or_else(|| PathBuf::from(crate::app::collection::DEFAULT_OUT));
                let max_memory = opts.max_memory;
                crate::app::collection::run(&paths, &root, &params, quiet, |m, dir, p| {
                    unroll_cmd(m, dir, p, max_memory, true)
                })?;
                return Ok(());
            }
            let dir = out.unwrap_or_else(|| beside(&model));
            if each_vessel {
                each_vessel_cmd(&model, &dir, &params, opts.max_memory, quiet)?;
                return Ok(());
            }
            unroll_cmd(&model, &dir, &params, opts.max_memory, quiet)?;
        }
        Command::Curve { path: model, opts } => {
            let params = opts.params()?;
            let (loaded, objects) = load_model_objects_within(&model, opts.max_memory)?;
            let (mut loaded, note) = select_objects(loaded, &objects, &params.objects, &model)?;
            if let Some(note) = note {
                eprintln!("potroll: {note}");
                loaded.warnings.push(note);
            }
            let prep = prepare(&model, loaded, &params)?;
            let mut csv = String::from("row,height,value\n");
            let curve = prep.curves(prep.curve_mode).1;
            for (i, (h, v)) in curve.heights.iter().zip(&curve.values).enumerate() {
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
                println!("{}", crate::app::bench::child(n, threads)?);
            } else {
                let sizes = if sizes.is_empty() {
                    crate::app::bench::DEFAULT_SIZES
                        .iter()
                        .map(|c| c.parse())
                        .collect::<std::result::Result<Vec<_>, String>>()
                        .map_err(|message| Error::Output {
                            path: PathBuf::from("potroll bench"),
                            message,
                        })?
                } else {
                    sizes
                };
                let exe = crate::app::bench::current_exe()?;
                print!(
                    "{}",
                    crate::app::bench::bench(&exe, &sizes, threads, !no_speedup)?
                );
            }
        }
        Command::Sample {
            kind,
            out,
            triangles,
            texture,
            grain,
        } => {
            let size = SampleSize {
                triangles,
                texture,
                grain,
            };
            let kinds: Vec<SampleKind> = match kind {
                SampleArg::Vase => vec![SampleKind::Vase],
                SampleArg::Bowl => vec![SampleKind::Bowl],
                SampleArg::Beaker => vec![SampleKind::Beaker],
                SampleArg::Cone => vec![SampleKind::Cone],
                SampleArg::All => SampleKind::ALL.to_vec(),
            };
            std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
            for k in kinds {
                for p in write_sample_sized(k, &out, size)? {
                    println!("{}", p.display());
                }
            }
        }
    }
    Ok(())
}

/// The parameters whose options `m` got from the command line itself (not defaults).
fn given_fields(m: &clap::ArgMatches) -> Vec<Field> {
    m.ids()
        .filter(|id| m.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine))
        .filter_map(|id| {
            OPTIONS
                .iter()
                .find(|(_, option)| *option == id.as_str())
                .map(|(field, _)| *field)
        })
        .collect()
}

/// `potroll tui MODEL` (and `potroll MODEL`): the session is restored and merged with the
/// command line here, so the TUI starts from final parameters.
fn tui_cmd(model: PathBuf, args: TuiArgs, given: Vec<Field>) -> std::result::Result<(), Failure> {
    let cli_params = args.opts.params()?;
    let out_dir = args.out.unwrap_or_else(|| beside(&model));
    let (session_path, restore_from) =
        crate::app::session::tui_paths(&model, args.session.as_deref(), &out_dir);
    let saved = match restore_from {
        Some(file) => Some(crate::app::session::load(&file)?.params),
        None => None,
    };
    let restored = saved.is_some();
    let params = crate::app::session::merge(saved, &cli_params, &given);
    // Whatever can be told of the model without parsing it is told before the screen is
    // taken (the TUI itself checks first its theme, then a missing model or a folder).
    if model.exists() {
        preflight(&model, args.opts.max_memory)?;
    }
    crate::app::tui::run(crate::app::tui::TuiOptions {
        model,
        session_path,
        out_dir,
        theme: args.theme,
        params,
        restored,
        graphics: args.graphics,
    })?;
    Ok(())
}

/// The folder `model` is in (`.` for a bare file name): where outputs go by default.
fn beside(model: &Path) -> PathBuf {
    model
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// `potroll unroll`: the whole pipeline with progress on stderr.
pub fn unroll_cmd(
    model: &Path,
    dir: &Path,
    params: &Params,
    max_memory: u64,
    quiet: bool,
) -> Result<crate::app::collection::ModelSummary> {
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
    // The output place is checked before any work: a folder (or nothing yet), and no output
    // over the model itself.
    if dir.exists() && !dir.is_dir() {
        return Err(Error::NotAFolder {
            path: dir.to_path_buf(),
        });
    }
    let planned = potroll::io::output::export::Outputs::planned(dir, &name, params.pdf);
    potroll::io::output::export::check_not_inputs(&planned.all(), &[model.to_path_buf()])?;
    // What can be told without reading the model (missing, a folder, a pipe, too large) is
    // its one error line, before any progress.
    preflight(model, max_memory)?;
    say(&format!("loading {}", model.display()));
    let mut load_timing = Timings::default();
    let (loaded, objects) =
        load_timing.time("load", || load_model_objects_within(model, max_memory))?;
    // … nor over any side file it was read with (material library, buffers, textures).
    potroll::io::output::export::check_not_inputs(&planned.all(), &loaded.sources)?;
    let (mut loaded, note) = select_objects(loaded, &objects, &params.objects, model)?;
    // The note travels with the load warnings: printed here, kept in the report.
    loaded.warnings.extend(note);
    for w in &loaded.warnings {
        say(&format!("warning: {}", w.worded(hint_words)));
    }
    say(&format!(
        "{} triangles; estimating the axis, rendering 4 side views at {} px",
        loaded.mesh.triangles.len(),
        params.view_px
    ));
    let n_load_warnings = loaded.warnings.len();
    let mut prep = prepare(model, loaded, params)?;
    prep.timings.0.splice(0..0, load_timing.0);
    if let Some(guess) = &prep.units_guess {
        say(&guess.worded(hint_words).to_string());
    }
    for w in prep.warnings.iter().skip(n_load_warnings) {
        say(&format!("warning: {}", w.worded(hint_words)));
    }
    let mut timings = Timings::default();
    let seg = timings.time("segment", || segment(&prep, params))?;
    let unrolled = timings.time("unroll", || unroll_all(&prep, &seg, params));
    say(&format!(
        "ε {:.3}: {}; baking and writing",
        seg.threshold,
        seg.summary()
    ));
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
    let at_axis = unrolled
        .fragments
        .iter()
        .map(|f| f.at_axis.triangles)
        .sum::<usize>();
    if at_axis > 0 {
        say(&format!(
            "{at_axis} {} on the axis that would fold in {} fragment's development left out",
            if at_axis == 1 { "facet" } else { "facets" },
            if at_axis == 1 { "its" } else { "their" },
        ));
    }
    let (outputs, warnings) = export_worded(
        &prep, &seg, &unrolled, params, dir, &name, timings, hint_words,
    )?;
    for w in &warnings {
        say(&format!("warning: {}", w.worded(hint_words)));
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
    Ok(crate::app::collection::ModelSummary {
        fragments: unrolled.fragments.len(),
        threshold: seg.threshold,
        l2: unrolled.distortion.l2,
    })
}

/// `unroll --each-vessel`: every vessel of the file (as `io::vessels` finds them) unrolled
/// into `root/NAME/` as a collection is, with its progress and summary.
fn each_vessel_cmd(
    model: &Path,
    root: &Path,
    params: &Params,
    max_memory: u64,
    quiet: bool,
) -> Result<()> {
    preflight(model, max_memory)?;
    let (loaded, objects) = load_model_objects_within(model, max_memory)?;
    let found = potroll::io::vessels(&loaded.mesh, &objects);
    if found.is_empty() {
        return Err(Error::Degenerate {
            path: model.to_path_buf(),
            message: "no vessels to unroll one by one: the file has a single object, or \
                      nothing round"
                .into(),
        });
    }
    let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let jobs: Vec<crate::app::collection::Job> = found
        .into_iter()
        .map(|(name, parts)| {
            let folder = crate::app::collection::folder_name(&name);
            let k = seen.entry(folder.clone()).or_insert(0);
            *k += 1;
            let folder = if *k == 1 {
                folder
            } else {
                format!("{folder}-{k}")
            };
            crate::app::collection::Job {
                label: PathBuf::from(format!("{} ({name})", model.display())),
                model: model.to_path_buf(),
                dir: root.join(folder),
                params: Params {
                    objects: parts,
                    ..params.clone()
                },
            }
        })
        .collect();
    if !quiet {
        eprintln!(
            "potroll: {} vessels in {}: unrolling each into {}",
            jobs.len(),
            model.display(),
            root.display()
        );
    }
    crate::app::collection::run_jobs(&jobs, root, quiet, |m, dir, p| {
        unroll_cmd(m, dir, p, max_memory, true)
    })?;
    Ok(())
}

/// `unroll --list-objects`: one line per object, `NAME<TAB>N triangles<TAB>S %<TAB>ROLE` (S the
/// share of the surface area), in file order; and the lines saying why the vessels are in
/// their order (for stderr, see [`roles_and_ranking`]).
pub fn objects_table(
    loaded: &potroll::io::Loaded,
    objects: &[potroll::io::Object],
) -> (String, Vec<String>) {
    let (roles, ranking) = roles_and_ranking(&loaded.mesh, objects);
    let table = list_objects(&loaded.mesh, objects)
        .iter()
        .zip(roles)
        .map(|(o, role)| {
            format!(
                "{}\t{} triangles\t{:.1} %\t{role}\n",
                o.name,
                o.triangles,
                o.share * 100.0
            )
        })
        .collect();
    (table, ranking)
}

/// A texture size `WxH` (or `W×H`), each 1..=16384 texels.
pub fn parse_texture_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("expected a texture size like 4096x2048, got {s:?}");
    let (w, h) = s.split_once(['x', 'X', '×']).ok_or_else(bad)?;
    let side = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|n| (1..=16_384).contains(n))
            .ok_or_else(bad)
    };
    Ok((side(w)?, side(h)?))
}

/// Writes sample `kind` as NAME.obj, NAME.mtl and NAME.png into `dir`, varied by `size`
/// ([`potroll::mesh::synth::sample_sized`]).
pub fn write_sample_sized(kind: SampleKind, dir: &Path, size: SampleSize) -> Result<Vec<PathBuf>> {
    let (mesh, _) = sample_sized(kind, size);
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, Parser};

    /// The pipeline options of a parsed command line.
    fn opts_of(args: &[&str]) -> PipelineOpts {
        let cli = Cli::try_parse_from(args).unwrap();
        match cli.command {
            Some(Command::Unroll { opts, .. } | Command::Curve { opts, .. }) => opts,
            Some(Command::Tui { args, .. }) => args.opts,
            None => cli.tui.opts,
            Some(other) => panic!("no pipeline options in {other:?}"),
        }
    }

    #[test]
    fn the_command_lines_defaults_are_the_parameters_defaults() {
        Cli::command().debug_assert();
        for args in [
            &["potroll", "unroll", "m.obj"][..],
            &["potroll", "curve", "m.obj"],
            &["potroll", "tui", "m.obj"],
            &["potroll", "m.obj"],
        ] {
            assert_eq!(
                opts_of(args).params().unwrap(),
                Params::default(),
                "{args:?}"
            );
        }
    }

    #[test]
    fn every_option_of_a_parameter_is_an_argument_and_errors_name_it() {
        let command = Cli::command();
        let unroll = command.find_subcommand("unroll").unwrap();
        for (field, id) in OPTIONS {
            let arg = unroll
                .get_arguments()
                .find(|a| a.get_id() == *id)
                .unwrap_or_else(|| panic!("no option {id} for {field}"));
            assert_eq!(
                arg.get_long().map(|l| format!("--{l}")),
                Some(flag(*field)),
                "{field}"
            );
        }
        let e = Error::from(potroll::params::ParamError::new(
            Field::MinBandPct,
            "60 is outside 0..50 %",
        ));
        assert_eq!(
            describe(&e),
            "invalid parameter --min-band: 60 is outside 0..50 %"
        );
        let e = opts_of(&["potroll", "unroll", "m.obj", "--max-tilt", "95"])
            .params()
            .unwrap_err();
        assert!(
            describe(&e).starts_with("invalid parameter --max-tilt: "),
            "{}",
            describe(&e)
        );
        assert!(matches!(Failure::from(e), Failure::Usage(_)));
        assert_eq!(flag(Field::KeptCuts), "kept_cuts");
        let e = Error::NotAFolder { path: "x".into() };
        assert_eq!(
            describe(&e),
            "x: is not a folder; give an output folder with -o"
        );
    }

    #[test]
    fn options_given_on_the_command_line_win_over_the_session() {
        let args = [
            "potroll",
            "unroll",
            "m.obj",
            "--min-band",
            "3",
            "--no-linework",
            "--side",
            "outer",
        ];
        let matches = Cli::command().try_get_matches_from(args).unwrap();
        let mut given = given_fields(matches.subcommand_matches("unroll").unwrap());
        given.sort_by_key(|f| f.name());
        assert_eq!(given, [Field::Linework, Field::MinBandPct, Field::Side]);
        let saved = Params {
            min_band_pct: 7.0,
            side: Side::Inner,
            threshold: Some(0.4),
            ..Params::default()
        };
        let cli = opts_of(&args).params().unwrap();
        let merged = crate::app::session::merge(Some(saved), &cli, &given);
        assert_eq!(
            (
                merged.min_band_pct,
                merged.side,
                merged.linework,
                merged.threshold
            ),
            (3.0, Side::Outer, false, Some(0.4))
        );
        // The bare `potroll MODEL` form counts its options too.
        let matches = Cli::command()
            .try_get_matches_from(["potroll", "m.obj", "--threshold", "0.2"])
            .unwrap();
        assert_eq!(given_fields(&matches), [Field::Threshold]);
    }

    #[test]
    fn value_enums_are_the_librarys() {
        let p = opts_of(&[
            "potroll",
            "unroll",
            "m.obj",
            "--side",
            "inner",
            "--fit",
            "ends",
            "--model",
            "piecewise-cylinder",
            "--units",
            "cm",
            "--sheet",
            "portrait",
            "--paper",
            "A4",
            "--distortion",
            "l2",
        ])
        .params()
        .unwrap();
        assert_eq!(
            (
                p.side,
                p.fit,
                p.model,
                p.units,
                p.sheet,
                p.paper,
                p.distortion_map
            ),
            (
                Side::Inner,
                FitKind::Ends,
                SurfaceModel::PiecewiseCylinder,
                Some(Units::Cm),
                Orientation::Portrait,
                Paper::A4,
                Some(DistortionMap::L2)
            )
        );
        let auto = opts_of(&["potroll", "unroll", "m.obj", "--units", "auto"]);
        assert_eq!(auto.params().unwrap().units, None);
        assert!(Cli::try_parse_from(["potroll", "unroll", "m.obj", "--units", "km"]).is_err());
    }
}
