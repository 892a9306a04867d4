//! The vessel at its real size: the unit of a model whose format has none (OBJ, PLY) guessed
//! from its height, said on stderr and in the report; and the report's list of the files read.

mod common;

use common::{potroll, temp_dir};
use potroll::io::output::obj_out::{mtl, textured_obj};
use potroll::mesh::Mesh;
use potroll::mesh::synth::{SampleKind, sample};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// `mesh` scaled by `scale` and rounded to the 4 decimals the OBJ writer keeps: scaled again
/// by a power of ten, it is written exactly too, so two files in two units hold the same pot.
fn rounded(mesh: &Mesh, scale: f64) -> Mesh {
    mesh.map_positions(|p| (p * scale * 1e4).round() / 1e4)
}

/// Writes `mesh` (textured, its own texture) as DIR/NAME.obj + NAME.mtl + `texture` (a path
/// relative to DIR, folders made), scaled by `scale`.
fn write_obj(dir: &Path, name: &str, mesh: &Mesh, scale: f64, texture: &str) -> PathBuf {
    let scaled = mesh.map_positions(|p| p * scale);
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, textured_obj(&scaled, &format!("{name}.mtl"), name)).unwrap();
    std::fs::write(dir.join(format!("{name}.mtl")), mtl(name, texture)).unwrap();
    let t = mesh.materials[0].texture.as_ref().unwrap();
    let rgb = t.rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let png = dir.join(texture);
    std::fs::create_dir_all(png.parent().unwrap()).unwrap();
    image::RgbImage::from_raw(t.width, t.height, rgb)
        .unwrap()
        .save(png)
        .unwrap();
    path
}

/// `potroll unroll MODEL -o DIR/out-NAME EXTRA…`: the report and stderr.
fn unroll(model: &Path, extra: &[&str]) -> (Value, String) {
    let stem = model.file_stem().unwrap().to_str().unwrap();
    let out_dir = model.parent().unwrap().join(format!("out-{stem}"));
    let mut args = vec![
        "unroll",
        model.to_str().unwrap(),
        "-o",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = potroll(&args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let json = std::fs::read_to_string(out_dir.join(format!("{stem}.potroll.json"))).unwrap();
    (serde_json::from_str(&json).unwrap(), stderr)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// The layout's figures in mm on the drawing: the sheet, then every placement's corners.
fn layout_mm(r: &Value) -> Vec<f64> {
    let l = &r["layout"];
    let mut v = vec![f(&l["width_mm"]), f(&l["height_mm"])];
    for p in l["fragments"].as_array().unwrap() {
        for k in ["min_mm", "max_mm"] {
            v.extend(p[k].as_array().unwrap().iter().map(f));
        }
    }
    v
}

fn assert_same_layout(a: &Value, b: &Value, what: &str) {
    let (la, lb) = (layout_mm(a), layout_mm(b));
    assert_eq!(la.len(), lb.len(), "{what}: {la:?} vs {lb:?}");
    let scale = la.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (x, y) in la.iter().zip(&lb) {
        assert!(
            (x - y).abs() <= 1e-6 * scale,
            "{what}: {x} vs {y} ({la:?} vs {lb:?})"
        );
    }
}

fn warned(r: &Value, needle: &str) -> bool {
    r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains(needle))
}

/// The sample vase written in metres (× 0.001) is drawn at its real size with no option, as
/// the same pot written in mm, and a 5 cm copy written in cm (5 units: only centimetres make
/// that a pot) as that copy in mm; the guess is said on stderr and recorded in the report;
/// `--units` still decides.
#[test]
fn an_obj_in_metres_or_centimetres_is_drawn_at_its_real_size() {
    let dir = temp_dir("units-real-size");
    let (vase, _) = sample(SampleKind::Vase);
    let in_m = rounded(&vase, 0.001);
    let mm = write_obj(&dir, "vase_mm", &in_m, 1000.0, "vase.png");
    let m = write_obj(&dir, "vase_m", &in_m, 1.0, "vase.png");
    let (r_mm, e_mm) = unroll(&mm, &[]);
    let (r_m, e_m) = unroll(&m, &[]);
    assert_eq!(r_mm["units"], "mm");
    assert_eq!(r_mm["units_source"], "guessed");
    assert!(
        e_mm.contains("units: millimetres, guessed from the height 180"),
        "{e_mm}"
    );
    assert_eq!(r_m["units"], "m");
    assert_eq!(r_m["units_source"], "guessed");
    assert!(
        e_m.contains("units: metres, guessed from the height 0.18 (use --units to set them)"),
        "{e_m}"
    );
    assert_eq!(
        e_m.lines().filter(|l| l.contains("units:")).count(),
        1,
        "{e_m}"
    );
    assert!(!warned(&r_m, "mm tall"), "{:?}", r_m["warnings"]);
    let svg = |model: &Path| {
        let stem = model.file_stem().unwrap().to_str().unwrap();
        let out = model.parent().unwrap().join(format!("out-{stem}"));
        std::fs::read_to_string(out.join(format!("{stem}.potroll.svg"))).unwrap()
    };
    assert!(svg(&m).contains(">H 180 mm<"), "the profile's height");
    assert_same_layout(&r_mm, &r_m, "metres");
    // Asked for: given, and no guess said.
    let (r_given, e_given) = unroll(&m, &["--units", "m"]);
    assert_eq!(r_given["units_source"], "given");
    assert!(!e_given.contains("guessed"), "{e_given}");
    assert_same_layout(&r_mm, &r_given, "--units m");
    // A 5 cm vase: in mm (50 units) and in cm (5 units).
    let in_cm = rounded(&vase, 5.0 / 180.0);
    let small_mm = write_obj(&dir, "small_mm", &in_cm, 10.0, "vase.png");
    let small_cm = write_obj(&dir, "small_cm", &in_cm, 1.0, "vase.png");
    let (r_smm, _) = unroll(&small_mm, &[]);
    let (r_scm, e_scm) = unroll(&small_cm, &[]);
    assert_eq!(r_smm["units"], "mm");
    assert_eq!(r_scm["units"], "cm");
    assert_eq!(r_scm["units_source"], "guessed");
    assert!(
        e_scm.contains("units: centimetres, guessed from the height 5"),
        "{e_scm}"
    );
    assert_same_layout(&r_smm, &r_scm, "centimetres");
    assert!(svg(&small_cm).contains(">H 50 mm<"), "the profile's height");
}

/// The report lists every file read by its resolved path, the model first; a texture read
/// from outside the model's folder is named in a warning, one in a subfolder is not.
#[test]
fn the_report_lists_the_files_read_and_names_a_texture_from_elsewhere() {
    let dir = temp_dir("units-sources");
    let (vase, _) = sample(SampleKind::Vase);
    let inside = dir.join("inside");
    std::fs::create_dir_all(&inside).unwrap();
    let model = write_obj(&inside, "vase", &vase, 1.0, "textures/vase.png");
    let (r, stderr) = unroll(&model, &[]);
    let canon = |p: PathBuf| std::fs::canonicalize(p).unwrap().display().to_string();
    let want = vec![
        canon(model.clone()),
        canon(inside.join("vase.mtl")),
        canon(inside.join("textures/vase.png")),
    ];
    let got: Vec<String> = r["sources"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect();
    assert_eq!(got, want);
    assert!(!warned(&r, "outside the model's folder"), "{stderr}");
    // The texture one folder up, beside the model's folder.
    let apart = dir.join("apart");
    std::fs::create_dir_all(&apart).unwrap();
    let model = write_obj(&apart, "vase", &vase, 1.0, "../shared-textures/vase.png");
    let (r, stderr) = unroll(&model, &[]);
    let texture = canon(dir.join("shared-textures/vase.png"));
    assert_eq!(r["sources"][2].as_str().unwrap(), texture);
    assert!(!texture.contains(".."));
    let line = format!("warning: {texture} was read from outside the model's folder");
    assert!(stderr.contains(&line), "{stderr}");
    assert!(warned(&r, &texture), "{:?}", r["warnings"]);
    assert_eq!(
        stderr.matches("outside the model's folder").count(),
        1,
        "{stderr}"
    );
}
