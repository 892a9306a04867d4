//! `potroll bench`: the whole of `potroll unroll` timed stage by stage on synthetic vases of
//! given triangle counts, with the peak memory and the speed-up from one to two threads.
//!
//! Each (size, thread count) runs in a child process (`potroll bench --child N --threads T`)
//! so that its peak resident memory (`VmHWM` of `/proc/self/status`) is its own. A child
//! generates the banded sample vase at `N` triangles ([`potroll::mesh::synth::with_triangles`]),
//! writes it as OBJ + MTL + PNG into a temporary folder (not timed), then runs exactly what
//! `potroll unroll` runs, timed: load, axis, views, curve, cuts, segmentation, fits,
//! development, layout, bake, drawing, the four files written. Then it times re-cutting (what
//! the TUI redoes after an ε change: [`potroll::pipeline::segment`] and
//! [`potroll::pipeline::unroll_all`], no bake), the median of a few runs, with and without the
//! distortion's corner-angle and area errors. Last it times the in-memory pipeline alone:
//! the model loaded again (not timed), then prepare, segment, unroll and bake with nothing
//! else running and nothing written (the median of [`IN_MEMORY_RUNS`] runs up to 200k
//! triangles, one above). It prints one line that the parent parses.
//!
//! Wall-clock figures on a shared machine depend on its load: the table's header gives the
//! load average when the run started.

use potroll::io::output::export::export;
use potroll::io::{load_model_objects, select_objects};
use potroll::mesh::synth::{SampleKind, SampleSize};
use potroll::params::Params;
use potroll::pipeline::{Timings, prepare, segment, unroll_all, unroll_all_with};
use potroll::util::measure::{cpu_ns, median, peak_rss_mib};
use potroll::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The cases `potroll bench` runs by default: the paper's six sizes, 87.6k triangles with a
/// 2048 × 1024 texture, 300k with a grainy 4096 × 2048 one (a museum photoscan's size), then
/// 500k and 2 M triangles.
pub const DEFAULT_SIZES: [&str; 10] = [
    "1248",
    "1140",
    "1984",
    "3072",
    "1824",
    "87599",
    "87599@2048x1024",
    "300000@4096x2048~16",
    "500000",
    "2000000",
];

/// One bench case: the vase's triangle count, texture size and grain, written `N`,
/// `N@WxH` or `N@WxH~G` (`potroll sample vase --triangles N --texture WxH --grain G`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Case {
    pub triangles: usize,
    /// `None`: the sample's own texture (1024²).
    pub texture: Option<(u32, u32)>,
    pub grain: u8,
}

impl std::str::FromStr for Case {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Case, String> {
        let bad = || format!("expected N, N@WxH or N@WxH~G (e.g. 300000@4096x2048~16), got {s:?}");
        let (n, rest) = s.split_once('@').map_or((s, None), |(n, r)| (n, Some(r)));
        let triangles = n.trim().parse().map_err(|_| bad())?;
        let (texture, grain) = match rest {
            None => (None, 0),
            Some(r) => {
                let (size, grain) = r.split_once('~').map_or((r, None), |(t, g)| (t, Some(g)));
                let grain = grain.map_or(Ok(0), |g| g.trim().parse().map_err(|_| bad()))?;
                (
                    Some(crate::app::cli::parse_texture_size(size).map_err(|_| bad())?),
                    grain,
                )
            }
        };
        Ok(Case {
            triangles,
            texture,
            grain,
        })
    }
}

impl std::fmt::Display for Case {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}", self.triangles)?;
        if let Some((w, h)) = self.texture {
            write!(f, "@{w}x{h}")?;
            if self.grain > 0 {
                write!(f, "~{}", self.grain)?;
            }
        }
        Ok(())
    }
}

impl Case {
    /// The texture as the table shows it: `2048×1024`, `4096×2048 grain 16`, or `1024²`.
    fn texture_label(&self) -> String {
        match self.texture {
            None => "1024²".into(),
            Some((w, h)) if self.grain > 0 => format!("{w}×{h} g{}", self.grain),
            Some((w, h)) => format!("{w}×{h}"),
        }
    }
}

/// Re-cuts timed per run (the median is reported).
const RECUT_RUNS: usize = 5;

/// Runs of the in-memory pipeline alone per size up to 200k triangles (the median is
/// reported; one run above).
const IN_MEMORY_RUNS: usize = 5;

/// The stage columns of the table, each the sum of the report's stages listed. `export` is
/// the export's wall time (bake, drawing, the four files made and written: the OBJ is made
/// beside the rest, so its stages overlap); `bake` and `png` are parts of it, shown alone.
/// Stages `prepare` runs beside another (shape beside the axis, holes beside the handles,
/// side beside the views) are inside that one's time and not added again.
const COLUMNS: [(&str, &[&str]); 9] = [
    ("load", &["load"]),
    ("axis", &["axis", "align"]),
    ("handles", &["weld", "handles"]),
    ("views", &["views", "curve"]),
    ("segment", &["segment"]),
    ("unroll", &["unroll"]),
    ("export", &["export"]),
    ("bake", &["bake"]),
    ("png", &["png"]),
];

/// One measured run.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub triangles: usize,
    /// The texture of the case ([`Case::texture_label`]).
    pub texture: String,
    pub threads: usize,
    /// Milliseconds per stage, in the order they ran (the report's `timings_ms` plus
    /// `export`: the export's wall time, bake to the four files written).
    pub stages: Vec<(String, f64)>,
    /// Wall time of the whole unroll, load to files written, ms.
    pub total_ms: f64,
    /// CPU time of all threads over the same span, ms (0 when unknown): on a loaded machine
    /// it shows the work the wall time hides.
    pub cpu_ms: f64,
    /// The in-memory pipeline alone, ms: from the loaded mesh to the laid-out fragments
    /// (axis, views, curve, cuts, segmentation, fits, development, layout) and their bake,
    /// run by itself after the timed unroll (in which the bake shares the cores with the
    /// OBJ's formatting and the profile): no file read or written, no drawing.
    pub in_memory_ms: f64,
    /// Median re-cut (segment + unroll_all), ms.
    pub recut_ms: f64,
    /// The same without the corner-angle and area errors ([`unroll_all_with`]), ms.
    pub recut_l2_ms: f64,
    /// Peak resident memory of the process, MiB (0 when unknown).
    pub peak_rss_mib: f64,
}

impl Run {
    /// The sum of the stages in `names`, ms.
    fn stage_sum(&self, names: &[&str]) -> f64 {
        self.stages
            .iter()
            .filter(|(s, _)| names.contains(&s.as_str()))
            .map(|(_, ms)| ms)
            .sum()
    }

    /// The line a child prints.
    pub fn to_line(&self) -> String {
        let stages: Vec<String> = self
            .stages
            .iter()
            .map(|(s, ms)| format!("{s}={ms:.3}"))
            .collect();
        format!(
            "potroll-bench\t{}\t{}\t{}\t{:.3}\t{:.3}\t{:.3}\t{:.3}\t{:.3}\t{:.1}\t{}",
            self.triangles,
            self.texture,
            self.threads,
            self.total_ms,
            self.in_memory_ms,
            self.cpu_ms,
            self.recut_ms,
            self.recut_l2_ms,
            self.peak_rss_mib,
            stages.join(",")
        )
    }

    /// Parses [`Run::to_line`].
    pub fn from_line(line: &str) -> Option<Run> {
        let f: Vec<&str> = line.trim_end().split('\t').collect();
        if f.len() != 11 || f[0] != "potroll-bench" {
            return None;
        }
        let stages = f[10]
            .split(',')
            .filter(|s| !s.is_empty())
            .map(|kv| {
                let (k, v) = kv.split_once('=')?;
                Some((k.to_string(), v.parse().ok()?))
            })
            .collect::<Option<Vec<_>>>()?;
        Some(Run {
            triangles: f[1].parse().ok()?,
            texture: f[2].to_string(),
            threads: f[3].parse().ok()?,
            total_ms: f[4].parse().ok()?,
            in_memory_ms: f[5].parse().ok()?,
            cpu_ms: f[6].parse().ok()?,
            recut_ms: f[7].parse().ok()?,
            recut_l2_ms: f[8].parse().ok()?,
            peak_rss_mib: f[9].parse().ok()?,
            stages,
        })
    }
}

/// The in-memory pipeline on `model` (of `n` triangles) alone, ms: loaded (not timed), then
/// prepared, segmented, unrolled and baked as `potroll unroll` does; the median of
/// [`IN_MEMORY_RUNS`] runs up to 200k triangles, one run above.
fn in_memory_alone(model: &Path, params: &Params, n: usize) -> Result<f64> {
    let runs = if n <= 200_000 { IN_MEMORY_RUNS } else { 1 };
    let mut times = Vec::with_capacity(runs);
    for _ in 0..runs {
        let (loaded, objects) = load_model_objects(model)?;
        let (loaded, _) = select_objects(loaded, &objects, &[], model)?;
        let start = Instant::now();
        let prep = prepare(model, loaded, params)?;
        let seg = segment(&prep, params)?;
        let unrolled = unroll_all(&prep, &seg, params);
        let px = potroll::pipeline::bake_px_size(&prep, &unrolled, params, &mut Vec::new());
        let baked = potroll::pipeline::bake_all(&unrolled, px);
        times.push(start.elapsed().as_secs_f64() * 1e3);
        drop((baked, unrolled, seg, prep));
    }
    Ok(median(times))
}

/// Runs one case in this process (on the current rayon pool), in `dir` (which must exist):
/// writes the vase there, unrolls it as `potroll unroll` does at default settings, re-cuts.
pub fn run_one(case: Case, threads: usize, dir: &Path) -> Result<Run> {
    let size = SampleSize {
        triangles: Some(case.triangles),
        texture: case.texture,
        grain: case.grain,
    };
    let model = crate::app::cli::write_sample_sized(SampleKind::Vase, dir, size)?
        .into_iter()
        .find(|p| p.extension().is_some_and(|e| e == "obj"))
        .ok_or_else(|| Error::Output {
            path: dir.to_path_buf(),
            message: "the sample has no OBJ".into(),
        })?;
    let params = Params::default();
    let (start, cpu_start) = (Instant::now(), cpu_ns());
    let mut load = Timings::default();
    let (loaded, objects) = load.time("load", || load_model_objects(&model))?;
    let (loaded, _) = select_objects(loaded, &objects, &[], &model)?;
    let n = loaded.mesh.triangles.len();
    let mut prep = prepare(&model, loaded, &params)?;
    prep.timings.0.splice(0..0, load.0);
    let mut timings = Timings::default();
    let seg = timings.time("segment", || segment(&prep, &params))?;
    let unrolled = timings.time("unroll", || unroll_all(&prep, &seg, &params));
    let out = dir.join("out");
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let before_export = start.elapsed();
    let (outputs, _) = export(&prep, &seg, &unrolled, &params, &out, "vase", timings)?;
    let total = start.elapsed();
    let cpu_ms = cpu_ns().saturating_sub(cpu_start) as f64 / 1e6;
    // The stage times as the report gives them, plus the rest of the export (writing).
    let json = std::fs::read_to_string(&outputs.json).map_err(|e| Error::io(&outputs.json, e))?;
    let report: serde_json::Value = serde_json::from_str(&json).map_err(|e| Error::Output {
        path: outputs.json.clone(),
        message: e.to_string(),
    })?;
    let mut stages: Vec<(String, f64)> = report["timings_ms"]
        .as_object()
        .map(|m| {
            m.iter()
                .filter_map(|(k, v)| Some((k.clone(), v.as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    let export_ms = (total - before_export).as_secs_f64() * 1e3;
    stages.push(("export".into(), export_ms));
    let recut = |angles: bool| -> Result<f64> {
        let mut times = Vec::new();
        for _ in 0..RECUT_RUNS {
            let t = Instant::now();
            let seg = segment(&prep, &params)?;
            let un = unroll_all_with(&prep, &seg, &params, angles);
            times.push(t.elapsed().as_secs_f64() * 1e3);
            drop(un);
        }
        Ok(median(times))
    };
    let recut_ms = recut(true)?;
    let recut_l2_ms = recut(false)?;
    drop((prep, seg, unrolled));
    let in_memory_ms = in_memory_alone(&model, &params, n)?;
    Ok(Run {
        triangles: n,
        texture: case.texture_label(),
        threads,
        stages,
        total_ms: total.as_secs_f64() * 1e3,
        in_memory_ms,
        cpu_ms,
        recut_ms,
        recut_l2_ms,
        peak_rss_mib: peak_rss_mib().unwrap_or(0.0),
    })
}

/// The child's side of `potroll bench`: runs `case` on a pool of `threads` threads in a
/// fresh temporary folder (removed afterwards) and returns the line to print.
pub fn child(case: Case, threads: usize) -> Result<String> {
    let dir = std::env::temp_dir().join(format!(
        "potroll-bench-{}-{}-{threads}",
        std::process::id(),
        case.triangles
    ));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::Output {
            path: dir.clone(),
            message: format!("cannot start {threads} threads: {e}"),
        })?;
    let run = pool.install(|| run_one(case, threads, &dir));
    let _ = std::fs::remove_dir_all(&dir);
    Ok(run?.to_line())
}

/// Runs `exe bench --child CASE --threads T` and parses its line.
fn spawn(exe: &Path, case: Case, threads: usize) -> Result<Run> {
    let out = std::process::Command::new(exe)
        .args([
            "bench",
            "--child",
            &case.to_string(),
            "--threads",
            &threads.to_string(),
        ])
        .output()
        .map_err(|e| Error::io(exe, e))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    stdout
        .lines()
        .find_map(Run::from_line)
        .ok_or_else(|| Error::Output {
            path: exe.to_path_buf(),
            message: format!(
                "benchmark child for {case} failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ),
        })
}

/// The table of runs: one row per size, the 2-thread run's figures and the 1- to 2-thread
/// speed-up of the total (when both ran).
pub fn table(runs: &[(Run, Option<Run>)], load_average: &str) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "potroll bench: synthetic banded vase, default settings; ms (wall, CPU = all threads); \
         load average at start {load_average}\n"
    ));
    let mut head = format!("{:>10} {:>15}", "triangles", "texture");
    for (name, _) in COLUMNS {
        head.push_str(&format!(" {name:>8}"));
    }
    head.push_str(&format!(
        " {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:>8} {:>8}\n",
        "total", "in-memory", "CPU", "ns/tri", "re-cut", "re-cut L2", "RSS MiB", "1→2 thr"
    ));
    s.push_str(&head);
    for (two, one) in runs {
        let mut row = format!("{:>10} {:>15}", two.triangles, two.texture);
        for (_, stages) in COLUMNS {
            row.push_str(&format!(" {:>8.1}", two.stage_sum(stages)));
        }
        let speedup = one.as_ref().map_or("–".to_string(), |o| {
            format!("{:.2}×", o.total_ms / two.total_ms)
        });
        row.push_str(&format!(
            " {:>9.1} {:>9.1} {:>9.1} {:>9.0} {:>8.1} {:>9.1} {:>8.0} {:>8}\n",
            two.total_ms,
            two.in_memory_ms,
            two.cpu_ms,
            two.total_ms * 1e6 / two.triangles.max(1) as f64,
            two.recut_ms,
            two.recut_l2_ms,
            two.peak_rss_mib,
            speedup
        ));
        s.push_str(&row);
    }
    s
}

/// `potroll bench`: every case in `sizes`, with `threads` threads (and 1, for the speed-up,
/// unless `threads` is 1 or `speedup` is off), each in a child process of `exe`.
pub fn bench(exe: &Path, sizes: &[Case], threads: usize, speedup: bool) -> Result<String> {
    let load_average = std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into());
    let mut runs = Vec::new();
    for &case in sizes {
        let two = spawn(exe, case, threads)?;
        let one = if speedup && threads > 1 {
            Some(spawn(exe, case, 1)?)
        } else {
            None
        };
        eprintln!(
            "potroll: {} triangles, texture {}: {:.0} ms, re-cut {:.1} ms, {:.0} MiB",
            two.triangles, two.texture, two.total_ms, two.recut_ms, two.peak_rss_mib
        );
        runs.push((two, one));
    }
    Ok(table(&runs, &load_average))
}

/// Where the running executable is (for the children).
pub fn current_exe() -> Result<PathBuf> {
    std::env::current_exe().map_err(|e| Error::io(Path::new("potroll"), e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_parse_and_print_back() {
        for text in DEFAULT_SIZES {
            let case: Case = text.parse().unwrap();
            assert_eq!(case.to_string(), text);
        }
        let case: Case = "300000@4096x2048~16".parse().unwrap();
        assert_eq!(
            case,
            Case {
                triangles: 300_000,
                texture: Some((4096, 2048)),
                grain: 16
            }
        );
        assert_eq!(case.texture_label(), "4096×2048 g16");
        for bad in ["", "x", "100@", "100@4096", "100@0x10", "100@64x64~300"] {
            assert!(bad.parse::<Case>().is_err(), "{bad}");
        }
    }

    #[test]
    fn a_run_line_round_trips_and_the_table_sums_columns() {
        let run = Run {
            triangles: 1248,
            texture: "4096×2048 g16".into(),
            threads: 2,
            stages: vec![
                ("load".into(), 1.5),
                ("axis".into(), 2.0),
                ("align".into(), 0.25),
                ("png".into(), 3.0),
            ],
            total_ms: 10.0,
            in_memory_ms: 4.0,
            cpu_ms: 12.0,
            recut_ms: 0.5,
            recut_l2_ms: 0.25,
            peak_rss_mib: 42.0,
        };
        assert_eq!(Run::from_line(&run.to_line()), Some(run.clone()));
        assert_eq!(Run::from_line("something else"), None);
        assert_eq!(run.stage_sum(&["axis", "align"]), 2.25);
        let one = Run {
            threads: 1,
            total_ms: 15.0,
            ..run.clone()
        };
        let t = table(&[(run, Some(one))], "0.00 0.00 0.00");
        let row = t.lines().nth(2).unwrap();
        assert!(row.trim_start().starts_with("1248"), "{row}");
        assert!(row.contains(" 4096×2048 g16 "), "{row}");
        assert!(row.contains("1.50×"), "{row}");
        assert!(row.contains("      4.0 "), "in-memory column: {row}");
        assert!(
            row.contains(" 2.2 ") || row.contains(" 2.3 "),
            "axis column: {row}"
        );
    }
}
