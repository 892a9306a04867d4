//! Writing a run's four outputs (SVG, PNG, JSON, OBJ) together, atomically. Shared by the
//! CLI and the TUI.

use crate::io::atomic::write_all_atomic;
use crate::io::obj_out::unrolled_obj;
use crate::io::png::svg_to_png;
use crate::io::svg::to_svg;
use crate::params::Params;
use crate::pipeline::{Prepared, Segmentation, Timings, Unrolled, bake_all, bake_px_size, draw};
use crate::{Error, Result, report};
use glam::DVec2;
use std::path::{Path, PathBuf};

/// The files one export writes.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    pub svg: PathBuf,
    pub png: PathBuf,
    pub json: PathBuf,
    pub obj: PathBuf,
}

impl Outputs {
    /// The four paths for model stem `name` in `dir`.
    pub fn new(dir: &Path, name: &str) -> Outputs {
        Outputs {
            svg: dir.join(format!("{name}.svg")),
            png: dir.join(format!("{name}.png")),
            json: dir.join(format!("{name}.json")),
            obj: dir.join(format!("{name}.unrolled.obj")),
        }
    }

    /// All four, in the order they are listed to the user.
    pub fn all(&self) -> [&PathBuf; 4] {
        [&self.svg, &self.png, &self.json, &self.obj]
    }
}

/// Bakes, draws and writes the four outputs for `name` into `dir`; `timings` holds the
/// segmentation and unroll timings of this run (added to the report). Returns the paths and
/// any warnings raised on the way.
pub fn export(
    prep: &Prepared,
    seg: &Segmentation,
    unrolled: &Unrolled,
    params: &Params,
    dir: &Path,
    name: &str,
    mut timings: Timings,
) -> Result<(Outputs, Vec<String>)> {
    if !dir.is_dir() {
        return Err(Error::Output {
            path: dir.to_path_buf(),
            message: "output folder does not exist".into(),
        });
    }
    let mut warnings = Vec::new();
    let px = bake_px_size(prep, unrolled, params, &mut warnings);
    let baked = timings.time("bake", || bake_all(unrolled, px));
    let title = format!(
        "{} · 1:{} · ε {:.3}",
        prep.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        params.scale,
        seg.threshold
    );
    let drawing = timings.time("drawing", || draw(prep, unrolled, &baked, params, &title))?;
    let svg = timings.time("svg", || to_svg(&drawing));
    let png = timings.time("png", || svg_to_png(&svg, params.preview_px.max(16)))?;
    let obj = timings.time("obj", || unrolled_obj(prep, unrolled));
    let out = Outputs::new(dir, name);
    let mut all_warnings = prep.warnings.clone();
    all_warnings.extend(warnings.iter().cloned());
    let mut rep = report::build(
        prep,
        seg,
        unrolled,
        params,
        DVec2::new(drawing.width_mm, drawing.height_mm),
        &timings,
    );
    rep.warnings = all_warnings;
    let json = serde_json::to_string_pretty(&rep).map_err(|e| Error::Output {
        path: out.json.clone(),
        message: e.to_string(),
    })?;
    write_all_atomic(&[
        (out.svg.clone(), svg.into_bytes()),
        (out.png.clone(), png),
        (out.json.clone(), json.into_bytes()),
        (out.obj.clone(), obj.into_bytes()),
    ])?;
    Ok((out, warnings))
}
