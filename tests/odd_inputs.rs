//! Odd but valid inputs, generated here and written to temporary files: each gets a clear
//! answer from the binary — exit 0 with a rollout and a note, or exit 1 with one line saying
//! why — and never a panic.

mod common;

use common::{potroll, temp_dir};
use glam::{DVec2, DVec3};
use potroll::io::output::obj_out::{mtl, textured_obj};
use potroll::mesh::Mesh;
use potroll::mesh::synth::{PotSpec, SampleKind, revolve, sample, transform};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

/// Writes `mesh` as an untextured OBJ.
fn plain_obj(dir: &Path, name: &str, mesh: &Mesh) -> PathBuf {
    let mut s = String::new();
    for p in &mesh.positions {
        s.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for t in &mesh.triangles {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, s).unwrap();
    path
}

/// Writes `mesh` (with texture coordinates) as NAME.obj + NAME.mtl + NAME.png, the texture
/// being `texture` (RGB8, `w × h`).
fn textured(dir: &Path, name: &str, mesh: &Mesh, texture: (u32, u32, Vec<u8>)) -> PathBuf {
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, textured_obj(mesh, &format!("{name}.mtl"), name)).unwrap();
    std::fs::write(
        dir.join(format!("{name}.mtl")),
        mtl(name, &format!("{name}.png")),
    )
    .unwrap();
    let (w, h, rgb) = texture;
    image::RgbImage::from_raw(w, h, rgb)
        .unwrap()
        .save(dir.join(format!("{name}.png")))
        .unwrap();
    path
}

/// The sample vase's own texture as RGB8.
fn vase_texture(mesh: &Mesh) -> (u32, u32, Vec<u8>) {
    let t = mesh.materials[0].texture.as_ref().unwrap();
    let rgb = t.rgba.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    (t.width, t.height, rgb)
}

/// `potroll unroll MODEL -o DIR/out EXTRA…`
fn run(model: &Path, extra: &[&str]) -> (Output, String) {
    let out_dir = model.parent().unwrap().join("out");
    let mut args = vec![
        "unroll",
        model.to_str().unwrap(),
        "-o",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = potroll(&args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out, stderr)
}

/// Exit 0, the four outputs, and the report.
fn succeeds(model: &Path, extra: &[&str]) -> (Value, String) {
    let (out, stderr) = run(model, extra);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let dir = model.parent().unwrap().join("out");
    let stem = model.file_stem().unwrap().to_str().unwrap();
    for ext in ["potroll.svg", "potroll.png", "potroll.obj"] {
        assert!(
            dir.join(format!("{stem}.{ext}")).is_file(),
            "{ext}: {stderr}"
        );
    }
    let json = std::fs::read_to_string(dir.join(format!("{stem}.potroll.json"))).unwrap();
    (serde_json::from_str(&json).unwrap(), stderr)
}

/// Exit 1 with exactly one line on stderr (run with -q), naming the file; nothing written.
fn fails_with_one_line(model: &Path) -> String {
    let (out, stderr) = run(model, &["-q"]);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(lines[0].contains(model.to_str().unwrap()), "{stderr}");
    assert!(!model.parent().unwrap().join("out").exists());
    lines[0].to_string()
}

fn warned(r: &Value, needle: &str) -> bool {
    r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains(needle))
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.normalize()
        .dot(b.normalize())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

fn direction(r: &Value) -> DVec3 {
    let d = &r["axis"]["direction"];
    DVec3::new(
        d[0].as_f64().unwrap(),
        d[1].as_f64().unwrap(),
        d[2].as_f64().unwrap(),
    )
}

#[test]
fn a_single_triangle_is_flat_with_no_height() {
    let dir = temp_dir("odd-triangle");
    let m = Mesh {
        positions: vec![
            DVec3::ZERO,
            DVec3::new(30.0, 0.0, 0.0),
            DVec3::new(0.0, 20.0, 5.0),
        ],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    let line = fails_with_one_line(&plain_obj(&dir, "triangle", &m));
    assert!(
        line.contains("flat (1 triangle in one plane): no height to unroll"),
        "{line}"
    );
}

#[test]
fn a_flat_plate_has_no_height_to_unroll() {
    let dir = temp_dir("odd-plate");
    // A disc of 64 triangles in the plane y = 2 (a plate modelled with no thickness).
    let mut m = Mesh {
        positions: vec![DVec3::new(0.0, 2.0, 0.0)],
        ..Mesh::default()
    };
    for k in 0..64 {
        let a = std::f64::consts::TAU * k as f64 / 64.0;
        m.positions
            .push(DVec3::new(80.0 * a.cos(), 2.0, 80.0 * a.sin()));
        m.triangles.push([0, 1 + k, 1 + (k + 1) % 64]);
    }
    let line = fails_with_one_line(&plain_obj(&dir, "plate", &m));
    assert!(line.contains("no height to unroll"), "{line}");
}

#[test]
fn a_cube_unrolls_with_a_note_that_no_axis_stands_out() {
    let dir = temp_dir("odd-cube");
    let p: Vec<DVec3> = (0..8)
        .map(|k| DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, (k >> 2) as f64) * 40.0)
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    let m = Mesh {
        positions: p,
        triangles,
        ..Mesh::default()
    };
    let (r, stderr) = succeeds(&plain_obj(&dir, "cube", &m), &[]);
    assert!(
        stderr.contains("inertia is the same about every axis"),
        "{stderr}"
    );
    assert!(warned(&r, "any axis is right"));
    // A cube's face normals are symmetry axes; the estimate takes one of them.
    let d = direction(&r);
    let best = [DVec3::X, DVec3::Y, DVec3::Z]
        .iter()
        .map(|a| angle_deg(d, *a).min(180.0 - angle_deg(d, *a)))
        .fold(f64::INFINITY, f64::min);
    eprintln!("cube axis {d:?}: {best:.3}° from a face normal");
}

#[test]
fn a_sphere_unrolls_and_says_any_axis_is_right() {
    let dir = temp_dir("odd-sphere");
    let profile = (0..=48)
        .map(|k| {
            let t = std::f64::consts::PI * k as f64 / 48.0;
            DVec2::new(-50.0 * t.cos(), 50.0 * t.sin())
        })
        .collect();
    let spec = PotSpec {
        profile,
        around: 96,
        rings_per_span: 1,
        base: false,
        texture_size: (256, 128),
    };
    let stripes = |phi: f64, _h: f64| {
        if (phi * 6.0).sin() > 0.0 {
            [40, 30, 20]
        } else {
            [220, 200, 180]
        }
    };
    let m = revolve(&spec, &stripes);
    let tex = vase_texture(&m);
    let (r, stderr) = succeeds(&textured(&dir, "sphere", &m, tex), &[]);
    assert!(stderr.contains("a sphere?"), "{stderr}");
    assert!(warned(&r, "any axis is right"));
    assert!(!r["segments"].as_array().unwrap().is_empty());
}

#[test]
fn a_one_texel_texture_is_a_plain_pot() {
    let dir = temp_dir("odd-texel");
    let (m, _) = sample(SampleKind::Vase);
    let (r, stderr) = succeeds(
        &textured(&dir, "vase", &m, (1, 1, vec![200, 150, 100])),
        &[],
    );
    assert!(stderr.contains("no decoration found"), "{stderr}");
    assert_eq!(r["decoration_found"], false);
    // Nothing to slice: the cuts for fidelity go only where the stretch asks for them...
    for cut in r["cuts"].as_array().unwrap() {
        assert_eq!(cut["curve_value"].as_f64().unwrap(), 0.0, "{cut}");
    }
    for f in r["distortion"]["fragments"].as_array().unwrap() {
        assert!(f["l2"].as_f64().unwrap() <= 1.005, "{f}");
        assert_eq!(f["flipped"], 0, "{f}");
    }
    // ... and the paper's rule, with no crossing, leaves the pot whole.
    let (paper, _) = succeeds(&dir.join("vase.obj"), &["--segment", "paper"]);
    assert_eq!(paper["segments"].as_array().unwrap().len(), 1);
}

#[test]
fn a_mesh_with_holes_unrolls_and_says_so() {
    let dir = temp_dir("odd-holes");
    let (m, _) = sample(SampleKind::Vase);
    let n = m.triangles.len();
    // Two holes: every third triangle of one stretch, a whole run of another.
    let holed = m.filter_triangles(|t| {
        !((2000..2600).contains(&t) && t % 3 == 0 || (5000..5300).contains(&t))
    });
    assert!(holed.triangles.len() < n);
    let tex = vase_texture(&m);
    let (r, stderr) = succeeds(&textured(&dir, "vase", &holed, tex), &[]);
    assert!(stderr.contains("the mesh has holes"), "{stderr}");
    assert!(warned(&r, "gaps in the rollout"));
    assert!(angle_deg(direction(&r), DVec3::Z) < 0.1);
    assert!(r["distortion"]["whole"]["l2"].as_f64().unwrap() < 1.05);
}

#[test]
fn only_the_outer_wall_unrolls_like_the_whole_pot() {
    let dir = temp_dir("odd-wall");
    let (m, _) = sample(SampleKind::Vase);
    let wall_only = m.filter_triangles(|t| t < m.triangles.len() - 96);
    let tex = vase_texture(&m);
    let (whole, _) = succeeds(&textured(&dir, "whole", &m, tex.clone()), &[]);
    let (r, stderr) = succeeds(&textured(&dir, "vase", &wall_only, tex), &[]);
    assert!(!stderr.contains("holes"), "{stderr}");
    // No base to tell the foot: the tie-break (the input's +z) still points to the mouth.
    assert!(
        angle_deg(direction(&r), DVec3::Z) < 0.1,
        "{:?}",
        direction(&r)
    );
    assert_eq!(
        r["segments"].as_array().unwrap().len(),
        whole["segments"].as_array().unwrap().len()
    );
    assert!(r["distortion"]["whole"]["l2"].as_f64().unwrap() < 1.05);
}

#[test]
fn a_pot_lying_on_its_side_is_stood_up() {
    let dir = temp_dir("odd-side");
    let (m, _) = sample(SampleKind::Vase);
    // Lying along +x, the foot at the origin side.
    let lying = transform(
        &m,
        DVec3::Y,
        std::f64::consts::FRAC_PI_2,
        DVec3::new(7.0, 3.0, -5.0),
    );
    let tex = vase_texture(&m);
    let (upright, _) = succeeds(&textured(&dir, "upright", &m, tex.clone()), &[]);
    let (r, _) = succeeds(&textured(&dir, "vase", &lying, tex), &[]);
    let err = angle_deg(direction(&r), DVec3::X);
    eprintln!("lying pot: axis {err:.4}° from the truth");
    assert!(err < 0.1, "axis {:?}", direction(&r));
    let n = |v: &Value| v["segments"].as_array().unwrap().len();
    assert_eq!(n(&r), n(&upright));
    let w = |v: &Value| v["layout"]["width_mm"].as_f64().unwrap();
    assert!((w(&r) - w(&upright)).abs() < 0.01 * w(&upright));
}

#[test]
fn metres_and_millimetres_give_the_same_drawing_with_units() {
    let dir = temp_dir("odd-units");
    let (m, _) = sample(SampleKind::Vase);
    let metres = m.map_positions(|p| p * 1e-3);
    let tex = vase_texture(&m);
    let (mm, _) = succeeds(&textured(&dir, "mm", &m, tex.clone()), &[]);
    let model = textured(&dir, "metres", &metres, tex);
    // OBJ has no unit: 0.18 units tall, it is guessed to be in metres (only they make it a
    // pot), and the guess is said.
    let (auto, stderr) = succeeds(&model, &[]);
    assert!(stderr.contains("units: metres, guessed"), "{stderr}");
    assert_eq!(auto["units"], "m");
    let (r, stderr) = succeeds(&model, &["--units", "m"]);
    assert!(!stderr.contains("--units"), "{stderr}");
    assert_eq!(r["units"], "m");
    // Millimetres asked for: the tiny drawing the guess avoids.
    let (tiny, _) = succeeds(&model, &["--units", "mm"]);
    assert_eq!(tiny["units"], "mm");
    let w = |v: &Value| v["layout"]["width_mm"].as_f64().unwrap();
    let h = |v: &Value| v["layout"]["height_mm"].as_f64().unwrap();
    eprintln!(
        "width: mm {:.3}, metres {:.3}, auto {:.3}, as mm {:.3}",
        w(&mm),
        w(&r),
        w(&auto),
        w(&tiny)
    );
    for v in [&r, &auto] {
        assert!((w(v) - w(&mm)).abs() < 1e-3 * w(&mm));
        assert!((h(v) - h(&mm)).abs() < 1e-3 * h(&mm));
    }
    assert!(w(&tiny) < 0.2 * w(&mm));
}
