//! Writing a run's outputs (SVG, PNG, JSON, OBJ, and the PDF on request) together,
//! atomically. Shared by the CLI and the TUI.
//!
//! The SVG is the publication sheet ([`crate::drawing::sheet`]): the profile and the rollout
//! at one scale, a scale bar and a title block (file, scale, date, ε). On A4/A3 the scale is
//! the largest of [`STANDARD_SCALES`] not above `params.scale` at which the sheet fits.

use crate::analysis::profile::Profile;
use crate::drawing::sheet::{
    DrawnProfile, ProfileMarks, STANDARD_SCALES, SheetLayout, compose, draw_profile, fits,
    paper_size,
};
use crate::drawing::{Drawing, format_number};
use crate::error::HintWords;
use crate::io::output::atomic::{commit, stage};
use crate::io::output::obj_out::unrolled_obj_parts;
use crate::io::output::pdf::svg_to_pdf;
use crate::io::output::png::drawing_to_png;
use crate::io::output::report::{self, Diameters};
use crate::io::output::svg::{to_svg, to_svg_outlined};
use crate::params::{Field, ParamError};
use crate::params::{Paper, Params};
use crate::pipeline::{
    Prepared, Segmentation, Timings, Unrolled, bake_all, bake_px_size, draw, mm_per_unit, relayout,
    timed,
};
use crate::{Error, Result, Warning};
use glam::DVec2;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Margin around the sheet's content, mm.
pub const SHEET_MARGIN_MM: f64 = 10.0;

/// The tag every output file carries between the model's stem and its extension
/// (`vase.obj` → `vase.potroll.svg`): no exporter writes such names, so an output can never
/// take the name of the model's own texture, material library or buffer.
pub const OUTPUT_TAG: &str = "potroll";

/// The files one export writes.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// The drawing sheet, SVG.
    pub svg: PathBuf,
    /// The sheet rendered, PNG.
    pub png: PathBuf,
    /// The report, JSON.
    pub json: PathBuf,
    /// The unrolled fragments as a flat mesh, OBJ.
    pub obj: PathBuf,
    /// The sheet as PDF (`--pdf`).
    pub pdf: Option<PathBuf>,
}

impl Outputs {
    /// The four paths for model stem `name` in `dir` (no PDF): `NAME.potroll.svg`, `.png`,
    /// `.json` and `.obj`.
    pub fn new(dir: &Path, name: &str) -> Outputs {
        let file = |ext: &str| dir.join(format!("{name}.{OUTPUT_TAG}.{ext}"));
        Outputs {
            svg: file("svg"),
            png: file("png"),
            json: file("json"),
            obj: file("obj"),
            pdf: None,
        }
    }

    /// [`Outputs::new`], with `NAME.potroll.pdf` when `pdf`.
    pub fn planned(dir: &Path, name: &str, pdf: bool) -> Outputs {
        let mut out = Outputs::new(dir, name);
        if pdf {
            out.pdf = Some(dir.join(format!("{name}.{OUTPUT_TAG}.pdf")));
        }
        out
    }

    /// All of them, in the order they are listed to the user.
    pub fn all(&self) -> Vec<&PathBuf> {
        let mut v = vec![&self.svg, &self.png, &self.json, &self.obj];
        v.extend(self.pdf.as_ref());
        v
    }
}

/// Bakes, draws and writes the four outputs for `name` into `dir`; `timings` holds the
/// segmentation and unroll timings of this run (added to the report). Returns the paths and
/// any warnings raised on the way. The report words the warnings' hints in the library's
/// words ([`export_worded`] takes a front end's).
pub fn export(
    prep: &Prepared,
    seg: &Segmentation,
    unrolled: &Unrolled,
    params: &Params,
    dir: &Path,
    name: &str,
    timings: Timings,
) -> Result<(Outputs, Vec<Warning>)> {
    let words: HintWords = |h| h.to_string();
    export_worded(prep, seg, unrolled, params, dir, name, timings, words)
}

/// [`export`], with the report's warnings worded by `words` (the front end's names for the
/// parameters their hints name, as it prints the warnings).
#[allow(clippy::too_many_arguments)]
pub fn export_worded(
    prep: &Prepared,
    seg: &Segmentation,
    unrolled: &Unrolled,
    params: &Params,
    dir: &Path,
    name: &str,
    mut timings: Timings,
    words: HintWords,
) -> Result<(Outputs, Vec<Warning>)> {
    if !dir.is_dir() {
        return Err(Error::Output {
            path: dir.to_path_buf(),
            message: "output folder does not exist".into(),
        });
    }
    let mut warnings = Vec::new();
    let date = match &params.date {
        Some(d) => {
            check_date(d).map_err(|message| ParamError::new(Field::Date, message))?;
            d.clone()
        }
        None => today_utc(),
    };
    let file = prep
        .path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let given = params;
    let marks = ProfileMarks {
        cuts: seg.cuts.clone(),
        segments: seg
            .segments
            .iter()
            .map(|s| (s.index, s.bottom, s.top))
            .collect(),
        real_mm_per_unit: prep.units.mm_per_unit(),
    };
    let sheet_of = |p: &Params| SheetLayout {
        orientation: p.sheet,
        paper: p.paper,
        margin_mm: SHEET_MARGIN_MM,
        title_rows: vec![
            ("file".into(), file.clone()),
            ("scale".into(), format!("1:{}", format_number(p.scale))),
            ("date".into(), date.clone()),
            ("ε".into(), format!("{:.3}", seg.threshold)),
        ],
    };
    // On a fixed paper the profile is needed to choose the scale; on `fit` it is made
    // beside the bake.
    let early_profile = (params.paper != Paper::Fit)
        .then(|| timings.time("profile", || crate::pipeline::profile(prep, params)));
    let (params, unrolled) = timings.time("scale", || match &early_profile {
        Some(profile) => choose_scale(prep, unrolled, params, profile, &marks, &sheet_of),
        None => Ok((Cow::Borrowed(params), Cow::Borrowed(unrolled))),
    })?;
    let (params, unrolled) = (params.as_ref(), unrolled.as_ref());
    let px = bake_px_size(prep, unrolled, params, &mut warnings);
    let out = Outputs::planned(dir, name, params.pdf);
    check_not_inputs(&out.all(), &prep.sources)?;
    crate::io::output::atomic::sweep_dead_temporaries(dir);
    let title = format!(
        "{file} · 1:{} · ε {:.3}",
        format_number(params.scale),
        seg.threshold
    );
    // The OBJ (formatted in parallel chunks, then written to its temporary file, the biggest
    // write) is made beside everything else: bake → drawing → the SVG beside the PNG preview
    // (painted from the drawing, two strips) and the PDF. Every file is staged (written and synced under its temporary name) as
    // soon as it is ready, on a plain thread of its own: waiting on the disk, it holds
    // neither a core nor a rayon worker, so the sheet's stages keep both. All are renamed
    // together at the end.
    let out_ref = &out;
    let (obj_side, sheet_side) = std::thread::scope(|io| {
        let (obj_side, sheet_side) = rayon::join(
            || {
                let (parts, ms) = timed(|| unrolled_obj_parts(prep, unrolled));
                let writer = io.spawn(move || {
                    let bytes: Vec<&[u8]> = parts.iter().map(|p| p.as_bytes()).collect();
                    stage(&out_ref.obj, &bytes)
                });
                (writer, ms)
            },
            || -> Result<_> {
                let (profile, baked) = match early_profile {
                    Some(profile) => (profile, timings.time("bake", || bake_all(unrolled, px))),
                    None => {
                        let ((profile, profile_ms), (baked, bake_ms)) = rayon::join(
                            || timed(|| crate::pipeline::profile(prep, given)),
                            || timed(|| bake_all(unrolled, px)),
                        );
                        timings.0.push(("profile", profile_ms));
                        timings.0.push(("bake", bake_ms));
                        (profile, baked)
                    }
                };
                let (drawing, drawing_ms) = timed(|| -> Result<Drawing> {
                    let rollout = draw(prep, unrolled, &baked, params, &title)?;
                    let drawn = profile_block(&profile, &marks, prep, params);
                    compose(rollout, drawn, &sheet_of(params)).ok_or_else(|| no_fit(params))
                });
                timings.0.push(("drawing", drawing_ms));
                let drawing = drawing?;
                // The preview is painted straight from the drawing and the baked rasters
                // (the pixels resvg gives for the outlined SVG), beside the SVG's text and
                // its writing, and the PDF (rendered from the outlined SVG: the file's
                // texts are words, the PDF's stroked glyphs).
                let (svg_staged, ((png, png_ms), (pdf, pdf_ms))) = std::thread::scope(|w| {
                    let (svg_writer, rendered) = rayon::join(
                        || {
                            let svg = timings.time("svg", || to_svg(&drawing));
                            w.spawn(move || stage(&out_ref.svg, &[svg.as_bytes()]))
                        },
                        || {
                            rayon::join(
                                || {
                                    timed(|| {
                                        drawing_to_png(&drawing, &baked, params.preview_px.max(16))
                                    })
                                },
                                || {
                                    params
                                        .pdf
                                        .then(|| timed(|| svg_to_pdf(&to_svg_outlined(&drawing))))
                                        .unzip()
                                },
                            )
                        },
                    );
                    (joined(svg_writer), rendered)
                });
                drop(baked);
                timings.0.push(("png", png_ms));
                let png = png?;
                let png_writer = io.spawn(move || stage(&out_ref.png, &[&png]));
                let pdf_staged = match (pdf, pdf_ms, &out.pdf) {
                    (Some(pdf), Some(ms), Some(path)) => {
                        timings.0.push(("pdf", ms));
                        Some(stage(path, &[&pdf?])?)
                    }
                    _ => None,
                };
                let diameters = Diameters {
                    rim: 2.0 * profile.rim_radius(),
                    max: 2.0 * profile.max_radius(),
                };
                Ok((drawing, diameters, svg_staged?, png_writer, pdf_staged))
            },
        );
        let (obj_writer, obj_ms) = obj_side;
        timings.0.push(("obj", obj_ms));
        // The report is written while the PNG and the OBJ may still be syncing. Every
        // writer is joined, also on an error (a staged file dropped unrenamed removes
        // itself).
        let rest = sheet_side.and_then(|(drawing, diameters, svg, png_writer, pdf)| {
            let sheet = (&drawing, diameters);
            let json = report_json(
                prep,
                seg,
                unrolled,
                params,
                (&warnings, words),
                sheet,
                &timings,
            )
            .map_err(|message| Error::Output {
                path: out_ref.json.clone(),
                message,
            });
            let json_staged = json.and_then(|json| stage(&out_ref.json, &[json.as_bytes()]));
            let png_staged = joined(png_writer);
            Ok((svg, png_staged?, json_staged?, pdf))
        });
        (joined(obj_writer), rest)
    });
    let (svg_staged, png_staged, json_staged, pdf_staged) = sheet_side?;
    let obj_staged = obj_side?;
    let mut staged = vec![svg_staged, png_staged, json_staged, obj_staged];
    staged.extend(pdf_staged);
    commit(staged)?;
    Ok((out, warnings))
}

/// Refuses to write any of `outputs` over one of `sources` (the files the run read: the
/// model, its material libraries, buffers and textures), whatever path names them (links,
/// `..`): [`Error::OverwritesInput`]. Outputs that do not exist yet are never inputs.
pub fn check_not_inputs<P: AsRef<Path>>(outputs: &[P], sources: &[PathBuf]) -> Result<()> {
    for out in outputs {
        let out = out.as_ref();
        let Ok(meta) = std::fs::metadata(out) else {
            continue;
        };
        if let Some(input) = sources.iter().find(|s| same_file(&meta, out, s)) {
            return Err(Error::OverwritesInput {
                path: out.to_path_buf(),
                input: input.clone(),
            });
        }
    }
    Ok(())
}

/// Are `a` (whose metadata is `a_meta`) and `b` the same file?
fn same_file(a_meta: &std::fs::Metadata, a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = a;
        std::fs::metadata(b).is_ok_and(|m| m.dev() == a_meta.dev() && m.ino() == a_meta.ino())
    }
    #[cfg(not(unix))]
    {
        let _ = a_meta;
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

/// The JSON report of the run (the mesh's and the export's warnings together), with the
/// sheet's size and the diameters it prints.
fn report_json(
    prep: &Prepared,
    seg: &Segmentation,
    unrolled: &Unrolled,
    params: &Params,
    (warnings, words): (&[Warning], HintWords),
    (drawing, diameters): (&Drawing, Diameters),
    timings: &Timings,
) -> std::result::Result<String, String> {
    let mut rep = report::build(
        prep,
        seg,
        unrolled,
        params,
        DVec2::new(drawing.width_mm, drawing.height_mm),
        diameters,
        timings,
    );
    rep.warnings = prep
        .warnings
        .iter()
        .chain(warnings)
        .map(|w| w.worded(words).to_string())
        .collect();
    serde_json::to_string_pretty(&rep).map_err(|e| e.to_string())
}

/// What a staging thread gave; a panic there is carried on in this thread.
fn joined<T>(writer: std::thread::ScopedJoinHandle<'_, T>) -> T {
    writer
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// The profile drawn at the scale of `params`, its block at the origin.
fn profile_block(
    profile: &Profile,
    marks: &ProfileMarks,
    prep: &Prepared,
    params: &Params,
) -> Option<(DrawnProfile, DVec2)> {
    draw_profile(profile, marks, mm_per_unit(prep, params), DVec2::ZERO)
}

fn no_fit(params: &Params) -> Error {
    let (w, h) = paper_size(params.paper, params.sheet).map_or((0.0, 0.0), |s| (s.x, s.y));
    Error::from(ParamError::new(
        Field::Paper,
        format!(
            "the sheet does not fit {:?} {} ({w} × {h} mm) even at 1:{}; try paper A3, the other sheet orientation or paper fit",
            params.paper,
            format!("{:?}", params.sheet).to_lowercase(),
            format_number(STANDARD_SCALES[STANDARD_SCALES.len() - 1].max(params.scale)),
        ),
    ))
}

/// The parameters (and layout) to draw with: `params` as given for [`Paper::Fit`]; on a
/// fixed paper, the largest standard scale not above `params.scale` at which the sheet fits
/// (the layout redone at that scale, since its gap is in mm on the drawing). The fitting test
/// builds the drawing without rasters (their size does not change the sheet's).
fn choose_scale<'a>(
    prep: &Prepared,
    unrolled: &'a Unrolled,
    params: &'a Params,
    profile: &Profile,
    marks: &ProfileMarks,
    sheet_of: &dyn Fn(&Params) -> SheetLayout,
) -> Result<(Cow<'a, Params>, Cow<'a, Unrolled>)> {
    if params.paper == Paper::Fit {
        return Ok((Cow::Borrowed(params), Cow::Borrowed(unrolled)));
    }
    let empty: Vec<crate::raster::bake::Baked> = unrolled
        .fragments
        .iter()
        .map(|_| crate::raster::bake::Baked {
            width: 0,
            height: 0,
            rgba: Vec::new(),
            top_left: DVec2::ZERO,
            px_size: 1.0,
        })
        .collect();
    for n in STANDARD_SCALES
        .into_iter()
        .filter(|&n| n >= params.scale * (1.0 - 1e-9))
    {
        let p = Params {
            scale: n,
            ..params.clone()
        };
        let offsets = relayout(prep, unrolled, &p);
        let candidate = Unrolled {
            offsets,
            ..unrolled.clone()
        };
        let rollout = draw(prep, &candidate, &empty, &p, "")?;
        let size = profile_block(profile, marks, prep, &p).map_or(DVec2::ZERO, |b| b.1);
        if fits(&rollout, size, &sheet_of(&p)) {
            return Ok((Cow::Owned(p), Cow::Owned(candidate)));
        }
    }
    Err(no_fit(params))
}

/// Checks a `YYYY-MM-DD` date (Gregorian calendar, years 1..9999).
pub fn check_date(s: &str) -> std::result::Result<(), String> {
    let bad = || format!("expected a date like 2026-03-31, got {s:?}");
    let parts: Vec<&str> = s.split('-').collect();
    let [y, m, d] = parts.as_slice() else {
        return Err(bad());
    };
    if y.len() != 4 || m.len() != 2 || d.len() != 2 {
        return Err(bad());
    }
    let num = |t: &str| t.parse::<u32>().map_err(|_| bad());
    let (y, m, d) = (num(y)?, num(m)?, num(d)?);
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let days = match m {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return Err(bad()),
    };
    if y == 0 || d == 0 || d > days {
        return Err(bad());
    }
    Ok(())
}

/// The civil date (proleptic Gregorian) of day `days` since 1970-01-01, as `YYYY-MM-DD`
/// (H. Hinnant's days-to-civil algorithm).
pub fn date_of_days(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// Today's date in UTC (reads the clock).
pub fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    date_of_days((secs / 86_400) as i64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Loaded;
    use crate::mesh::synth::{PotSpec, revolve};
    use crate::params::{Orientation, SurfaceModel};
    use crate::pipeline::{prepare, segment, unroll_all};

    /// A thick-walled beaker: outer wall r 40 with a base, inner wall r 35 from 5 up.
    fn thick_beaker() -> crate::mesh::Mesh {
        let paint = |phi: f64, h: f64| {
            if ((phi * 6.0).sin() > 0.0) == (h % 20.0 < 10.0) {
                [40, 20, 10]
            } else {
                [220, 180, 140]
            }
        };
        let outer = revolve(
            &PotSpec {
                profile: vec![DVec2::new(0.0, 40.0), DVec2::new(100.0, 40.0)],
                around: 96,
                rings_per_span: 20,
                base: true,
                texture_size: (256, 256),
            },
            &paint,
        );
        let mut inner = revolve(
            &PotSpec {
                profile: vec![DVec2::new(5.0, 35.0), DVec2::new(100.0, 35.0)],
                around: 96,
                rings_per_span: 20,
                base: false,
                texture_size: (4, 4),
            },
            &|_, _| [200, 200, 200],
        );
        for t in &mut inner.triangles {
            t.swap(1, 2);
        }
        crate::mesh::Mesh::join(&[&outer, &inner])
    }

    /// What the TUI's export writes (it calls [`export`] with its parameters): the sheet
    /// with a filled section for a two-walled pot, and the PDF when asked.
    #[test]
    fn export_writes_the_sheet_and_the_pdf() {
        let params = Params {
            view_px: 256,
            model: SurfaceModel::Cylinder,
            sheet: Orientation::Portrait,
            paper: Paper::A4,
            pdf: true,
            date: Some("2026-05-04".into()),
            preview_px: 300,
            ..Params::default()
        };
        let loaded = Loaded {
            mesh: thick_beaker(),
            warnings: vec![],
            units: None,
            sources: vec![],
            ..Default::default()
        };
        let prep = prepare("beaker.obj", loaded, &params).expect("prepare");
        let seg = segment(&prep, &params).expect("segment");
        let unrolled = unroll_all(&prep, &seg, &params);
        let dir = std::env::temp_dir().join(format!("potroll-export-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let (out, _) = export(
            &prep,
            &seg,
            &unrolled,
            &params,
            &dir,
            "beaker",
            Timings::default(),
        )
        .expect("export");
        let pdf_path = out.pdf.clone().expect("pdf listed");
        assert_eq!(out.all().len(), 5);
        let pdf = std::fs::read(&pdf_path).expect("pdf written");
        assert!(pdf.starts_with(b"%PDF-"));
        let svg = std::fs::read_to_string(&out.svg).expect("svg written");
        assert!(svg.contains("width=\"210mm\" ") || svg.contains("width=\"210mm\""));
        assert!(svg.contains("height=\"297mm\""));
        // The section is a filled polygon: wall and base cut through the axis.
        let at = svg.find("id=\"profile-section\"").expect("section");
        let start = svg[..at].rfind('<').expect("tag");
        let tag = &svg[start..at + svg[at..].find('>').expect("end")];
        assert!(tag.contains("fill=\"#000000\""), "{tag}");
        assert!(tag.contains(" Z\""), "closed: {tag}");
        assert!(svg.contains("<title>rim ø 80 mm</title>"));
        assert!(svg.contains("<title>2026-05-04</title>"));
        // A bad date is refused before anything is written.
        let bad = Params {
            date: Some("2026-02-30".into()),
            ..params.clone()
        };
        let dir2 = dir.join("bad");
        std::fs::create_dir_all(&dir2).expect("dir");
        let e = export(
            &prep,
            &seg,
            &unrolled,
            &bad,
            &dir2,
            "beaker",
            Timings::default(),
        );
        assert!(matches!(
            e,
            Err(Error::Param(ParamError {
                field: Field::Date,
                ..
            }))
        ));
        assert_eq!(std::fs::read_dir(&dir2).expect("dir").count(), 0);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The PNG preview painted straight from the sheet (profile, title block, line art,
    /// and the distortion map and annotations when asked for) is resvg's rendering of the
    /// outlined SVG, byte for byte, at widths that shrink and that enlarge the rasters.
    #[test]
    fn the_painted_preview_is_the_rendered_svg() {
        use crate::io::output::png::{drawing_to_png, svg_to_png};
        for (paper, map, annotate) in [
            (Paper::Fit, None, false),
            (Paper::Fit, Some(crate::params::DistortionMap::L2), true),
        ] {
            let params = Params {
                view_px: 256,
                model: SurfaceModel::Cylinder,
                paper,
                distortion_map: map,
                annotate,
                date: Some("2026-05-04".into()),
                ..Params::default()
            };
            let loaded = Loaded {
                mesh: thick_beaker(),
                ..Default::default()
            };
            let prep = prepare("beaker.obj", loaded, &params).expect("prepare");
            let seg = segment(&prep, &params).expect("segment");
            let unrolled = unroll_all(&prep, &seg, &params);
            let baked = bake_all(
                &unrolled,
                bake_px_size(&prep, &unrolled, &params, &mut Vec::new()),
            );
            let rollout = draw(&prep, &unrolled, &baked, &params, "beaker").expect("draw");
            assert!(rollout.fragments.iter().any(|f| f.overlay.traced));
            let marks = ProfileMarks {
                cuts: seg.cuts.clone(),
                segments: seg
                    .segments
                    .iter()
                    .map(|s| (s.index, s.bottom, s.top))
                    .collect(),
                real_mm_per_unit: prep.units.mm_per_unit(),
            };
            let profile = crate::pipeline::profile(&prep, &params);
            let sheet = SheetLayout {
                orientation: params.sheet,
                paper: params.paper,
                margin_mm: SHEET_MARGIN_MM,
                title_rows: vec![("file".into(), "beaker.obj".into())],
            };
            let drawing = compose(
                rollout,
                profile_block(&profile, &marks, &prep, &params),
                &sheet,
            )
            .expect("fits");
            assert!(drawing.profile.is_some() && drawing.title_block.is_some());
            let mut drawing = drawing;
            if map.is_some() {
                // Inks of several names, and outlined colours, in the line art's layer.
                for (k, f) in drawing.fragments.iter_mut().enumerate() {
                    let loops: Vec<Vec<DVec2>> =
                        f.overlay.linework.iter().take(20).cloned().collect();
                    if k % 2 == 0 {
                        f.overlay.ink = Some(("blue".into(), [20, 40, 200]));
                    }
                    f.overlay.colours.push(("red".into(), [200, 30, 30], loops));
                }
                assert!(
                    drawing
                        .fragments
                        .iter()
                        .any(|f| !f.overlay.colours[0].2.is_empty())
                );
            }
            let svg = to_svg_outlined(&drawing);
            for width in [64, 300, 1200, 3000] {
                let painted = drawing_to_png(&drawing, &baked, width).expect("painted");
                let rendered = svg_to_png(&svg, width).expect("rendered");
                if painted != rendered {
                    let decode = |png: &[u8]| {
                        image::load_from_memory(png)
                            .expect("decodes")
                            .to_rgba8()
                            .into_raw()
                    };
                    let (a, b) = (decode(&painted), decode(&rendered));
                    let differing = a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p != q).count();
                    let worst = a.iter().zip(&b).map(|(p, q)| p.abs_diff(*q)).max();
                    panic!(
                        "{paper:?} {map:?} at {width} px: {differing} of {} pixels differ, by up to {worst:?}",
                        a.len() / 4
                    );
                }
            }
        }
    }

    #[test]
    fn dates_are_checked_and_computed() {
        assert_eq!(date_of_days(0), "1970-01-01");
        assert_eq!(date_of_days(59), "1970-03-01");
        assert_eq!(date_of_days(11_016), "2000-02-29");
        assert_eq!(date_of_days(20_000), "2024-10-04");
        assert_eq!(date_of_days(-1), "1969-12-31");
        for ok in ["2026-12-13", "2000-02-29", "1999-12-31"] {
            assert!(check_date(ok).is_ok(), "{ok}");
        }
        for bad in [
            "2026-13-01",
            "1900-02-29",
            "2026-4-01",
            "2026-04-31",
            "today",
            "0000-01-01",
        ] {
            assert!(check_date(bad).is_err(), "{bad}");
        }
        assert!(check_date(&today_utc()).is_ok());
    }
}
