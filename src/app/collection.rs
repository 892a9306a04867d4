//! `potroll unroll A.obj B.glb DIR/ …`: a collection of models, unrolled in parallel.
//!
//! The arguments are expanded in order: a file is one model, a folder gives its model files
//! (`.obj`, `.gltf`, `.glb`, `.ply`, not recursing), sorted by name. Model `STEM.ext` writes its
//! four files into `OUT/STEM/` (`OUT` = `-o DIR`, default `potroll-out` in the current
//! folder); a stem met twice
//! gets `OUT/STEM-2/`, and so on, in the order of the arguments. A model that fails is
//! reported and skipped; the others go on. At the end `OUT/potroll-summary.csv` (file,
//! fragments, ε, L2 stretch, seconds, status) is written atomically, one row per model in
//! argument order. Progress: a bar on a terminal, one plain line per finished model otherwise.
//!
//! A single model file keeps the plain `potroll unroll MODEL` behaviour (outputs beside it or
//! in `-o DIR`, no subfolder, no summary).

use potroll::io::output::atomic::write_all_atomic;
use potroll::params::Params;
use potroll::{Error, Result};
use rayon::prelude::*;
use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The extensions of the files a folder contributes.
pub const MODEL_EXTENSIONS: [&str; 4] = ["obj", "gltf", "glb", "ply"];

/// The output folder of a collection when `-o` is not given (in the current folder).
pub const DEFAULT_OUT: &str = "potroll-out";

/// Name of the summary written into the output folder.
pub const SUMMARY_FILE: &str = "potroll-summary.csv";

/// What one successful unroll reports for the summary.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSummary {
    pub fragments: usize,
    /// ε used.
    pub threshold: f64,
    /// Whole-rollout L2 stretch.
    pub l2: f64,
}

/// One row of the summary.
#[derive(Clone, Debug)]
pub struct Row {
    pub file: PathBuf,
    pub seconds: f64,
    /// The figures, or the one-line error.
    pub outcome: std::result::Result<ModelSummary, String>,
}

/// Is this a collection (several arguments, or a folder) rather than one model file?
pub fn is_collection(paths: &[PathBuf]) -> bool {
    paths.len() > 1 || paths.iter().any(|p| p.is_dir())
}

/// The model files the arguments name: files as given, folders expanded (model extensions
/// only, sorted by name, not recursing).
pub fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| Error::io(p, e))?
                .flatten()
                .map(|e| e.path())
                .filter(|f| f.is_file() && has_model_extension(f))
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(Error::bad_model(
                    p,
                    "a folder with no model files (.obj, .gltf, .glb, .ply)",
                ));
            }
            out.extend(files);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Does `path` end in one of [`MODEL_EXTENSIONS`] (any case)?
fn has_model_extension(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MODEL_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// The output folder of each model: `out/STEM`, `out/STEM-2`, … for repeated stems.
pub fn output_dirs(models: &[PathBuf], out: &Path) -> Vec<PathBuf> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    models
        .iter()
        .map(|m| {
            let stem = potroll::io::model_stem(m);
            let n = seen.entry(stem.clone()).or_insert(0);
            *n += 1;
            if *n == 1 {
                out.join(&stem)
            } else {
                out.join(format!("{stem}-{n}"))
            }
        })
        .collect()
}

/// A CSV field: quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The summary CSV of `rows` (header first; empty figures for a failed model).
pub fn summary_csv(rows: &[Row]) -> String {
    let mut s = String::from("file,fragments,epsilon,l2_stretch,seconds,status\n");
    for r in rows {
        let file = csv_field(&r.file.display().to_string());
        match &r.outcome {
            Ok(m) => s.push_str(&format!(
                "{file},{},{:.4},{:.4},{:.3},ok\n",
                m.fragments, m.threshold, m.l2, r.seconds
            )),
            Err(e) => s.push_str(&format!(
                "{file},,,,{:.3},{}\n",
                r.seconds,
                csv_field(&format!("error: {e}"))
            )),
        }
    }
    s
}

/// Progress of a collection: an indicatif bar on a terminal, plain lines otherwise.
enum Progress {
    Bar(indicatif::ProgressBar),
    Lines {
        total: usize,
        done: std::sync::atomic::AtomicUsize,
    },
    Quiet,
}

impl Progress {
    fn new(total: usize, quiet: bool) -> Progress {
        if quiet {
            Progress::Quiet
        } else if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total as u64);
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed} {msg}")
            {
                bar.set_style(style);
            }
            Progress::Bar(bar)
        } else {
            Progress::Lines {
                total,
                done: std::sync::atomic::AtomicUsize::new(0),
            }
        }
    }

    fn finished(&self, row: &Row) {
        let what = match &row.outcome {
            Ok(m) => format!(
                "{}: {} fragments, L2 {:.4}, {:.2} s",
                row.file.display(),
                m.fragments,
                m.l2,
                row.seconds
            ),
            Err(e) => format!("{}: failed: {e}", row.file.display()),
        };
        match self {
            Progress::Bar(bar) => {
                if row.outcome.is_err() {
                    bar.println(format!("potroll: {what}"));
                }
                bar.inc(1);
                bar.set_message(what);
            }
            Progress::Lines { total, done } => {
                let k = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
                eprintln!("potroll: [{k}/{total}] {what}");
            }
            Progress::Quiet => {
                if let Err(e) = &row.outcome {
                    eprintln!("potroll: {}: failed: {e}", row.file.display());
                }
            }
        }
    }

    fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}

/// One unroll of a collection: a model, the folder it writes into and its parameters.
#[derive(Clone, Debug)]
pub struct Job {
    /// What the progress and the summary call it (the model file, or the file and a vessel).
    pub label: PathBuf,
    pub model: PathBuf,
    pub dir: PathBuf,
    pub params: Params,
}

/// Unrolls every model of `paths` (expanded by [`expand`]) into its folder under `out`, in
/// parallel, and writes the summary. `unroll(model, dir)` runs one model. Returns the rows;
/// an error (after the summary is written) when any model failed.
pub fn run(
    paths: &[PathBuf],
    out: &Path,
    params: &Params,
    quiet: bool,
    unroll: impl Fn(&Path, &Path, &Params) -> Result<ModelSummary> + Sync,
) -> Result<Vec<Row>> {
    let models = expand(paths)?;
    let dirs = output_dirs(&models, out);
    let jobs: Vec<Job> = models
        .into_iter()
        .zip(dirs)
        .map(|(model, dir)| Job {
            label: model.clone(),
            model,
            dir,
            params: params.clone(),
        })
        .collect();
    run_jobs(&jobs, out, quiet, unroll)
}

/// Runs `jobs` in parallel (each into its own folder under `out`), with progress, and
/// writes the summary into `out`; as [`run`] does.
pub fn run_jobs(
    jobs: &[Job],
    out: &Path,
    quiet: bool,
    unroll: impl Fn(&Path, &Path, &Params) -> Result<ModelSummary> + Sync,
) -> Result<Vec<Row>> {
    if out.exists() && !out.is_dir() {
        return Err(Error::NotAFolder {
            path: out.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    potroll::io::output::atomic::sweep_dead_temporaries(out);
    let progress = Progress::new(jobs.len(), quiet);
    let rows: Vec<Row> = jobs
        .par_iter()
        .map(|job| {
            let start = Instant::now();
            let dir = &job.dir;
            // `unroll` makes the model's folder when it writes; a model that failed leaves
            // none behind (only an empty folder is removed).
            let outcome = unroll(&job.model, dir, &job.params).map_err(|e| {
                let _ = std::fs::remove_dir(dir);
                crate::app::cli::describe(&e)
            });
            let row = Row {
                file: job.label.clone(),
                seconds: start.elapsed().as_secs_f64(),
                outcome,
            };
            progress.finished(&row);
            row
        })
        .collect();
    progress.finish();
    let summary = out.join(SUMMARY_FILE);
    write_all_atomic(&[(summary.clone(), summary_csv(&rows).into_bytes())])?;
    let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
    if !quiet {
        eprintln!(
            "potroll: {} of {} models unrolled; wrote {}",
            rows.len() - failed,
            rows.len(),
            summary.display()
        );
    }
    if failed > 0 {
        return Err(Error::CollectionFailed {
            failed,
            total: rows.len(),
            summary,
        });
    }
    Ok(rows)
}

/// A vessel's name as a folder name: characters other than letters, digits, `-`, `_` and
/// `.` become `_` (and a name that is empty or only dots becomes `vessel`).
pub fn folder_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.chars().all(|c| c == '.') {
        "vessel".into()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_stems_get_numbered_folders() {
        let models: Vec<PathBuf> = ["a/x.obj", "b/x.glb", "y.ply", "c/x.obj"]
            .iter()
            .map(PathBuf::from)
            .collect();
        let dirs = output_dirs(&models, Path::new("out"));
        let names: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
        assert_eq!(names, ["out/x", "out/x-2", "out/y", "out/x-3"]);
    }

    #[test]
    fn the_summary_quotes_what_needs_it_and_leaves_failed_figures_empty() {
        let rows = vec![
            Row {
                file: "a.obj".into(),
                seconds: 1.25,
                outcome: Ok(ModelSummary {
                    fragments: 3,
                    threshold: 0.125,
                    l2: 1.005,
                }),
            },
            Row {
                file: "b,c.ply".into(),
                seconds: 0.5,
                outcome: Err("b,c.ply: not a \"PLY\" file".into()),
            },
        ];
        let csv = summary_csv(&rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "file,fragments,epsilon,l2_stretch,seconds,status");
        assert_eq!(lines[1], "a.obj,3,0.1250,1.0050,1.250,ok");
        assert_eq!(
            lines[2],
            "\"b,c.ply\",,,,0.500,\"error: b,c.ply: not a \"\"PLY\"\" file\""
        );
    }

    #[test]
    fn a_folder_expands_to_its_model_files_sorted() {
        let dir = std::env::temp_dir().join(format!("potroll-expand-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        for f in ["b.OBJ", "a.glb", "notes.txt", "c.ply"] {
            std::fs::write(dir.join(f), "").unwrap();
        }
        let got = expand(&[dir.clone(), PathBuf::from("z.obj")]).unwrap();
        let names: Vec<String> = got
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["a.glb", "b.OBJ", "c.ply", "z.obj"]);
        assert!(is_collection(std::slice::from_ref(&dir)));
        assert!(!is_collection(&[PathBuf::from("z.obj")]));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
