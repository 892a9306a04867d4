//! Compressed glTF as people download it: the beaker sample written as plain GLB and then
//! by the glTF Transform CLI with Draco, meshopt, quantisation, WebP and unlit (see
//! `tests/data/make.sh`). Each must load to the same pot as the OBJ sample.

use glam::{DVec2, DVec3};
use potroll::io::load_model;
use potroll::mesh::Mesh;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn bounds(m: &Mesh) -> (DVec3, DVec3) {
    m.positions.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

fn area(m: &Mesh) -> f64 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            (b - a).cross(c - a).length() / 2.0
        })
        .sum()
}

/// The mean texture coordinate, a check that the coordinates (and their v flip) survived.
fn mean_uv(m: &Mesh) -> DVec2 {
    m.uvs.iter().copied().sum::<DVec2>() / m.uvs.len() as f64
}

#[test]
fn every_compressed_variant_loads_as_the_obj_sample() {
    let obj = load_model(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/beaker.obj"))
        .expect("sample");
    let (lo, hi) = bounds(&obj.mesh);
    let want_area = area(&obj.mesh);
    let png = image::open(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("samples/beaker.png"))
        .expect("sample png");
    for (name, tol) in [
        ("beaker.glb", 1e-4),
        ("beaker.draco.glb", 0.02),
        ("beaker.meshopt.glb", 0.01),
        ("beaker.quantize.glb", 0.01),
        ("beaker.webp.glb", 1e-4),
        ("beaker.unlit.glb", 1e-4),
    ] {
        let l = load_model(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let m = &l.mesh;
        assert_eq!(m.triangles.len(), obj.mesh.triangles.len(), "{name}");
        let (a, b) = bounds(m);
        // The OBJ sample is in millimetres; so is the GLB written from it.
        assert!(
            (a - lo).abs().max_element() < tol * 70.0 && (b - hi).abs().max_element() < tol * 70.0,
            "{name}: bounds {a} {b} vs {lo} {hi}"
        );
        assert!((area(m) / want_area - 1.0).abs() < tol, "{name}: area");
        assert_eq!(m.uvs.len(), m.positions.len(), "{name}: uvs");
        assert!(
            (mean_uv(m) - mean_uv(&obj.mesh)).length() < 0.01,
            "{name}: mean uv {} vs {}",
            mean_uv(m),
            mean_uv(&obj.mesh)
        );
        let tex = m.materials[0]
            .texture
            .as_ref()
            .unwrap_or_else(|| panic!("{name}: no texture: {:?}", l.warnings));
        assert_eq!(
            (tex.width, tex.height),
            (png.width(), png.height()),
            "{name}"
        );
    }
}

#[test]
fn an_unreadable_draco_stream_is_one_line_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("potroll-draco-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut bytes = std::fs::read(data("beaker.draco.glb")).unwrap();
    // Zero the Draco stream (the last buffer view, after the PNG).
    let n = bytes.len();
    for b in &mut bytes[n - 4000..n - 100] {
        *b = 0;
    }
    let p = dir.join("broken.draco.glb");
    std::fs::write(&p, &bytes).unwrap();
    let e = load_model(&p).unwrap_err().to_string();
    assert!(
        e.contains("broken.draco.glb") && e.contains("Draco") && !e.contains('\n'),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
