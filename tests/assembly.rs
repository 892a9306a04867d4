//! The vessel, whole: a vase published as a museum scan publishes it (three interleaved
//! objects, each with an atlas page of its own layout, on a box plinth of larger area, a
//! label card beside it) unrolls as the unsplit vase does, as OBJ and as glTF with one node
//! per part, upright and tilted; nothing of the plinth or the card reaches an output.

mod common;

use base64::Engine;
use common::{potroll, temp_dir};
use glam::DVec3;
use potroll::mesh::Mesh;
use potroll::mesh::scene::{SceneSpec, museum_scene};
use potroll::mesh::synth::transform;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::ops::Range;
use std::path::{Path, PathBuf};

type Objects = Vec<(String, Range<usize>)>;

/// A file name for a material's texture.
fn texture_file(k: usize) -> String {
    format!("page-{k}.png")
}

/// The PNG bytes of material `k`'s texture, if it has one.
fn texture_png(mesh: &Mesh, k: usize) -> Option<Vec<u8>> {
    let t = mesh.materials[k].texture.as_ref()?;
    let img = image::RgbaImage::from_raw(t.width, t.height, t.rgba.clone()).unwrap();
    let mut png = Vec::new();
    image::DynamicImage::ImageRgba8(img)
        .to_rgb8()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    Some(png)
}

/// Writes the scene as DIR/NAME.obj with one `o` per object, an MTL with a material per
/// atlas page (plain colour for the plinth) and the pages as PNG.
fn write_obj(dir: &Path, name: &str, mesh: &Mesh, objects: &Objects) -> PathBuf {
    let mut obj = format!("mtllib {name}.mtl\n");
    for p in &mesh.positions {
        let _ = writeln!(obj, "v {:.5} {:.5} {:.5}", p.x, p.y, p.z);
    }
    for uv in &mesh.uvs {
        let _ = writeln!(obj, "vt {:.6} {:.6}", uv.x, 1.0 - uv.y);
    }
    for (oname, r) in objects {
        let m = mesh.tri_material[r.start];
        let _ = writeln!(obj, "o {oname}\nusemtl m{m}");
        for t in r.clone() {
            let [a, b, c] = mesh.triangles[t].map(|v| v + 1);
            let _ = writeln!(obj, "f {a}/{a} {b}/{b} {c}/{c}");
        }
    }
    let mut mtl = String::new();
    for (k, m) in mesh.materials.iter().enumerate() {
        let [r, g, b, _] = m.base_color;
        let _ = writeln!(mtl, "newmtl m{k}\nKd {r} {g} {b}");
        if let Some(png) = texture_png(mesh, k) {
            std::fs::write(dir.join(texture_file(k)), png).unwrap();
            let _ = writeln!(mtl, "map_Kd {}", texture_file(k));
        }
    }
    std::fs::write(dir.join(format!("{name}.mtl")), mtl).unwrap();
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, obj).unwrap();
    path
}

/// Writes the scene as DIR/NAME.gltf (buffers and images embedded as data URIs, positions
/// in metres): one node per object, translated to the object's centre with its vertices
/// relative to it, so the loader must apply the node transforms.
fn write_gltf(dir: &Path, name: &str, mesh: &Mesh, objects: &Objects) -> PathBuf {
    let b64 = |bytes: &[u8]| base64::engine::general_purpose::STANDARD.encode(bytes);
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes, mut nodes) = (vec![], vec![], vec![], vec![]);
    let mut view = |bin: &mut Vec<u8>, bytes: Vec<u8>, target: u32| {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let v = json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len(), "target": target});
        bin.extend(bytes);
        views.push(v);
        views.len() - 1
    };
    for (oname, r) in objects {
        let sub = mesh.filter_triangles(|t| r.contains(&t));
        let m = mesh.tri_material[r.start];
        let (lo, hi) = sub
            .positions
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), p| {
                (l.min(*p), h.max(*p))
            });
        let centre = (lo + hi) * 0.5;
        let local: Vec<[f32; 3]> = sub
            .positions
            .iter()
            .map(|p| ((*p - centre) * 0.001).as_vec3().to_array())
            .collect();
        let (mut pmin, mut pmax) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in &local {
            for i in 0..3 {
                pmin[i] = pmin[i].min(p[i]);
                pmax[i] = pmax[i].max(p[i]);
            }
        }
        let pos_bytes: Vec<u8> = local
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let uv_bytes: Vec<u8> = sub
            .uvs
            .iter()
            .flat_map(|uv| [uv.x as f32, uv.y as f32])
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let idx_bytes: Vec<u8> = sub
            .triangles
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let pv = view(&mut bin, pos_bytes, 34962);
        let uvv = view(&mut bin, uv_bytes, 34962);
        let iv = view(&mut bin, idx_bytes, 34963);
        let a0 = accessors.len();
        accessors.push(json!({"bufferView": pv, "componentType": 5126, "count": local.len(), "type": "VEC3", "min": pmin, "max": pmax}));
        accessors.push(json!({"bufferView": uvv, "componentType": 5126, "count": sub.uvs.len(), "type": "VEC2"}));
        accessors.push(json!({"bufferView": iv, "componentType": 5125, "count": sub.triangles.len() * 3, "type": "SCALAR"}));
        meshes.push(json!({"name": oname, "primitives": [{"attributes": {"POSITION": a0, "TEXCOORD_0": a0 + 1}, "indices": a0 + 2, "material": m}]}));
        let c = centre * 0.001;
        nodes
            .push(json!({"name": oname, "mesh": meshes.len() - 1, "translation": [c.x, c.y, c.z]}));
    }
    let (mut images, mut textures, mut materials) = (vec![], vec![], vec![]);
    for (k, m) in mesh.materials.iter().enumerate() {
        let mut pbr = json!({"baseColorFactor": m.base_color, "metallicFactor": 0.0});
        if let Some(png) = texture_png(mesh, k) {
            images.push(json!({"uri": format!("data:image/png;base64,{}", b64(&png))}));
            textures.push(json!({"source": images.len() - 1}));
            pbr["baseColorTexture"] = json!({"index": textures.len() - 1});
        }
        materials.push(json!({"name": m.name, "pbrMetallicRoughness": pbr}));
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&bin))}],
        "images": images,
        "textures": textures,
        "materials": materials,
    });
    let path = dir.join(format!("{name}.gltf"));
    std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
    path
}

/// `potroll unroll MODEL -o DIR/out-STEM EXTRA…`: the report, stderr and the output folder.
fn unroll(model: &Path, extra: &[&str]) -> (Value, String, PathBuf) {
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
    assert!(out.status.success(), "{stderr}");
    let json = std::fs::read(out_dir.join(format!("{stem}.potroll.json"))).unwrap();
    (serde_json::from_slice(&json).unwrap(), stderr, out_dir)
}

/// The cut heights, fragment count and whole-rollout L2 of a report.
fn figures(r: &Value) -> (Vec<f64>, usize, f64) {
    let cuts = r["cuts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["height"].as_f64().unwrap())
        .collect();
    let fragments = r["segments"].as_array().unwrap().len();
    (
        cuts,
        fragments,
        r["distortion"]["whole"]["l2"].as_f64().unwrap(),
    )
}

/// The figures of the unsplit vase, written as the scene is (same writer, same rounding).
fn unsplit(dir: &Path) -> (Vec<f64>, usize, f64, u64) {
    let (mesh, objects) = museum_scene(&SceneSpec {
        parts: 1,
        plinth: false,
        card: false,
        lid: false,
        jar: false,
    });
    let model = write_obj(dir, "unsplit", &mesh, &objects);
    let (r, _, _) = unroll(&model, &[]);
    let (c, f, l2) = figures(&r);
    (c, f, l2, r["triangles"].as_u64().unwrap())
}

/// The report's `objects.used`: the names of the objects unrolled.
fn used(r: &Value) -> Vec<&str> {
    r["objects"]["used"]
        .as_array()
        .expect("objects.used in the report")
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect()
}

/// Checks a scene's run against the unsplit vase's: the vase's three parts used, the plinth
/// and the card left out with their reasons, and the same cuts, fragments and L2.
fn check_scene(name: &str, r: &Value, stderr: &str, base: &(Vec<f64>, usize, f64, u64)) {
    let used = used(r);
    assert_eq!(
        used,
        ["vase part 1", "vase part 2", "vase part 3"],
        "{name}"
    );
    let left: Vec<(String, String)> = r["objects"]["left_out"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            (
                v["name"].as_str().unwrap().to_string(),
                v["reason"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(left.len(), 2, "{name}: {left:?}");
    assert!(
        left[0].0 == "plinth" && left[0].1.contains("box-like"),
        "{name}: {left:?}"
    );
    assert!(
        left[1].0 == "label card" && left[1].1.contains("flat"),
        "{name}: {left:?}"
    );
    assert!(
        stderr.contains("left out") && stderr.contains("\"plinth\""),
        "{stderr}"
    );
    // Nothing of the plinth or the card: the vase's triangles only.
    assert_eq!(r["triangles"].as_u64().unwrap(), base.3, "{name}");
    let (cuts, fragments, l2) = figures(r);
    // Heights in mm: the OBJ is in mm (guessed), the glTF in metres (its format's).
    let mm = match r["units"].as_str() {
        Some("mm") => 1.0,
        Some("m") => 1000.0,
        other => panic!("{name}: units {other:?}"),
    };
    let cuts: Vec<f64> = cuts.iter().map(|c| c * mm).collect();
    assert_eq!(fragments, base.1, "{name}: fragments");
    assert_eq!(
        cuts.len(),
        base.0.len(),
        "{name}: cuts {cuts:?} vs {:?}",
        base.0
    );
    for (a, b) in cuts.iter().zip(&base.0) {
        assert!((a - b).abs() <= 0.2, "{name}: cut {a} vs {b}");
    }
    assert!((l2 - base.2).abs() <= 1e-3, "{name}: L2 {l2} vs {}", base.2);
}

#[test]
fn a_vase_in_three_atlas_parts_on_a_plinth_unrolls_as_the_unsplit_vase() {
    let dir = temp_dir("assembly-obj");
    let base = unsplit(&dir);
    let (mesh, objects) = museum_scene(&SceneSpec::default());
    let model = write_obj(&dir, "scene", &mesh, &objects);
    let (r, stderr, out) = unroll(&model, &[]);
    check_scene("obj", &r, &stderr, &base);
    // The flattened mesh holds nothing outside the vase's rollout: as many triangles as the
    // unsplit vase's (its cuts are the same).
    let count = |dir: &Path, stem: &str| {
        std::fs::read_to_string(dir.join(format!("{stem}.potroll.obj")))
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("f "))
            .count()
    };
    let flat = count(&out, "scene");
    let flat_unsplit = count(&dir.join("out-unsplit"), "unsplit");
    assert!(
        flat.abs_diff(flat_unsplit) * 200 <= flat_unsplit,
        "{flat} vs {flat_unsplit}"
    );
    // Each part's atlas page is sampled where its coordinates point: the sheet's pixels are
    // the unsplit vase's (a part read from another page would take colours from elsewhere
    // on the pot, mirrored or upside down).
    let png = |dir: &Path, stem: &str| {
        image::open(dir.join(format!("{stem}.potroll.png")))
            .unwrap()
            .to_rgb8()
    };
    let (a, b) = (png(&out, "scene"), png(&dir.join("out-unsplit"), "unsplit"));
    // The sheets may differ by a pixel in size and place (the layout's rounding): compared
    // by the mean colour of 8 × 8 blocks over the part both cover, from the top left.
    assert!(a.width().abs_diff(b.width()) <= 1 && a.height().abs_diff(b.height()) <= 1);
    let (w, h) = (a.width().min(b.width()) / 8, a.height().min(b.height()) / 8);
    let block = |img: &image::RgbImage, bx: u32, by: u32| {
        let mut sum = [0u32; 3];
        for y in by * 8..by * 8 + 8 {
            for x in bx * 8..bx * 8 + 8 {
                for (s, v) in sum.iter_mut().zip(img.get_pixel(x, y).0) {
                    *s += u32::from(v);
                }
            }
        }
        sum.map(|s| s / 64)
    };
    let mut differ = 0usize;
    for by in 0..h {
        for bx in 0..w {
            let (p, q) = (block(&a, bx, by), block(&b, bx, by));
            if p.iter().zip(q).any(|(u, v)| u.abs_diff(v) > 40) {
                differ += 1;
            }
        }
    }
    let share = differ as f64 / (w * h) as f64;
    eprintln!(
        "sheet blocks differing from the unsplit vase's: {:.4} %",
        share * 100.0
    );
    assert!(
        share < 0.002,
        "{:.4} % of the sheet's blocks differ",
        share * 100.0
    );
    // --list-objects shows the grouping.
    let list = potroll(&["unroll", model.to_str().unwrap(), "--list-objects"]);
    let list = String::from_utf8_lossy(&list.stdout).into_owned();
    let lines: Vec<&str> = list.lines().collect();
    assert_eq!(lines.len(), 5, "{list}");
    assert!(
        lines[..3]
            .iter()
            .all(|l| l.ends_with("vessel 1 (default): body")),
        "{list}"
    );
    assert!(
        lines[3].starts_with("plinth\t") && lines[3].contains("box-like"),
        "{list}"
    );
    assert!(
        lines[4].starts_with("label card\t") && lines[4].contains("flat"),
        "{list}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_larger_plain_jar_beside_the_scene_is_left_out_for_the_decorated_vase() {
    let dir = temp_dir("assembly-jar");
    let base = unsplit(&dir);
    let (mesh, objects) = museum_scene(&SceneSpec {
        jar: true,
        ..SceneSpec::default()
    });
    let area = |name: &str| -> f64 {
        let r = &objects.iter().find(|(n, _)| n == name).unwrap().1;
        r.clone().map(|t| mesh.triangle_area(t)).sum()
    };
    let vase: f64 = (1..=3).map(|k| area(&format!("vase part {k}"))).sum();
    // The jar is the largest round object: the old rule (largest area) took it.
    assert!(
        area("plain jar") > 1.5 * vase,
        "jar {} vase {vase}",
        area("plain jar")
    );
    let model = write_obj(&dir, "jar-scene", &mesh, &objects);
    let (r, stderr, _) = unroll(&model, &[]);
    assert_eq!(
        used(&r),
        ["vase part 1", "vase part 2", "vase part 3"],
        "{stderr}"
    );
    let left = r["objects"]["left_out"].to_string();
    assert!(
        left.contains("plain jar") && left.contains("another vessel"),
        "{left}"
    );
    let (cuts, fragments, l2) = figures(&r);
    assert_eq!(fragments, base.1);
    assert_eq!(cuts.len(), base.0.len(), "{cuts:?} vs {:?}", base.0);
    for (a, b) in cuts.iter().zip(&base.0) {
        assert!((a - b).abs() <= 0.2, "cut {a} vs {b}");
    }
    assert!((l2 - base.2).abs() <= 1e-3, "L2 {l2} vs {}", base.2);
    assert_eq!(r["triangles"].as_u64().unwrap(), base.3);
    // --list-objects says why: the vase is decorated, the jar plain.
    let list = potroll(&["unroll", model.to_str().unwrap(), "--list-objects"]);
    let out = String::from_utf8_lossy(&list.stdout).into_owned();
    let why = String::from_utf8_lossy(&list.stderr).into_owned();
    assert!(
        out.lines()
            .find(|l| l.starts_with("plain jar\t"))
            .is_some_and(|l| l.ends_with("vessel 2: body")),
        "{out}"
    );
    let line = |v: &str| why.lines().find(|l| l.contains(v)).unwrap_or_default();
    assert!(
        line("vessel 1 (default): vase part").contains(" decorated")
            && line("vessel 2: plain jar").contains(" plain"),
        "{why}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_same_scene_tilted_and_as_gltf_nodes_unrolls_the_same() {
    let dir = temp_dir("assembly-tilt");
    let base = unsplit(&dir);
    let (mesh, objects) = museum_scene(&SceneSpec::default());
    let tilted = transform(
        &mesh,
        DVec3::new(1.0, 2.0, 0.5).normalize(),
        0.6,
        DVec3::new(120.0, -40.0, 35.0),
    );
    let model = write_obj(&dir, "tilted", &tilted, &objects);
    let (r, stderr, _) = unroll(&model, &[]);
    check_scene("tilted obj", &r, &stderr, &base);
    assert_eq!(r["units"].as_str(), Some("mm"));
    let model = write_gltf(&dir, "nodes", &tilted, &objects);
    let (r, stderr, _) = unroll(&model, &[]);
    check_scene("tilted gltf", &r, &stderr, &base);
    assert_eq!(r["units_source"].as_str(), Some("format"));
    if !std::thread::panicking() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn object_may_be_repeated_or_all() {
    let dir = temp_dir("assembly-names");
    let (mesh, objects) = museum_scene(&SceneSpec::default());
    let model = write_obj(&dir, "scene", &mesh, &objects);
    // Two of the three parts: a union of those, the rest left out as not asked for.
    let (r, stderr, _) = unroll(
        &model,
        &["--object", "vase part 1", "--object", "vase part 3"],
    );
    assert!(!stderr.contains("objects in the file"), "{stderr}");
    let used = used(&r);
    assert_eq!(used, ["vase part 1", "vase part 3"]);
    let tris: u64 = [0usize, 2].iter().map(|&k| objects[k].1.len() as u64).sum();
    assert_eq!(r["triangles"].as_u64().unwrap(), tris);
    // The report says why the others are left out, naming the parameter, not the option
    // (it said "not asked for (--object)" while the library named the command line's options).
    let left = r["objects"]["left_out"].as_array().unwrap();
    assert!(!left.is_empty());
    for l in left {
        assert_eq!(l["reason"], "not asked for (parameter object)", "{l}");
    }
    // `all`: every object.
    let (r, _, _) = unroll(&model, &["--object", "all"]);
    assert_eq!(
        r["triangles"].as_u64().unwrap(),
        mesh.triangles.len() as u64
    );
    assert_eq!(r["objects"]["used"].as_array().unwrap().len(), 5);
    // A name the file does not have: one line naming the file.
    let bad = potroll(&["unroll", model.to_str().unwrap(), "--object", "lid", "-q"]);
    assert!(!bad.status.success());
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(msg.trim_end().lines().count(), 1, "{msg}");
    assert!(
        msg.contains("scene.obj") && msg.contains("\"lid\""),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lid_is_found_left_out_of_the_rollout_and_drawn_on_the_profile() {
    let dir = temp_dir("assembly-lid");
    let base = unsplit(&dir);
    let (mesh, objects) = museum_scene(&SceneSpec {
        parts: 1,
        plinth: false,
        card: false,
        lid: true,
        jar: false,
    });
    let model = write_obj(&dir, "lidded", &mesh, &objects);
    let (r, stderr, out) = unroll(&model, &[]);
    assert!(stderr.contains("without its lid \"lid\""), "{stderr}");
    let used = used(&r);
    assert_eq!(used, ["vase part 1", "lid"]);
    // The rollout is the vase's: its cuts and fragments, its rim.
    let (cuts, fragments, l2) = figures(&r);
    assert_eq!(fragments, base.1);
    for (a, b) in cuts.iter().zip(&base.0) {
        assert!((a - b).abs() <= 0.2, "cut {a} vs {b}");
    }
    assert!((l2 - base.2).abs() <= 1e-3, "L2 {l2} vs {}", base.2);
    // rim ø is the vase's mouth (2 × 37 mm), not the knob's.
    assert!(
        (r["rim_diameter"].as_f64().unwrap() - 74.0).abs() < 0.5,
        "{}",
        r["rim_diameter"]
    );
    // The profile draws the lid in elevation, above the rim, reaching the knob's top.
    let svg = std::fs::read_to_string(out.join("lidded.potroll.svg")).unwrap();
    for id in ["profile-lid-left", "profile-lid-right"] {
        assert!(svg.contains(&format!("id=\"{id}\"")), "{id} missing");
    }
    let path_ys = |id: &str| -> Vec<f64> {
        let at = svg.find(&format!("id=\"{id}\"")).unwrap();
        let start = svg[..at].rfind("<path").unwrap();
        let d0 = svg[start..].find(" d=\"").unwrap() + start + 4;
        let d1 = svg[d0..].find('"').unwrap() + d0;
        svg[d0..d1]
            .split(['M', 'L'])
            .filter_map(|p| p.split_whitespace().nth(1).and_then(|y| y.parse().ok()))
            .collect()
    };
    let lid_top = path_ys("profile-lid-right")
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let body_top = path_ys("profile-silhouette")
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    // y grows downward; the knob's top is 21 mm above the rim at 1:1.
    assert!(
        (body_top - lid_top - 21.0).abs() < 1.0,
        "lid top {lid_top}, body top {body_top}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn each_vessel_unrolls_every_vessel_into_its_own_folder() {
    let dir = temp_dir("assembly-each");
    let (one, _) = museum_scene(&SceneSpec {
        parts: 1,
        plinth: false,
        card: false,
        lid: true,
        jar: false,
    });
    // Two lidded vases side by side: the second moved 400 mm along x.
    let moved = one.map_positions(|p| p + DVec3::new(400.0, 0.0, 0.0));
    let mut mesh = one.clone();
    let base = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&moved.positions);
    mesh.uvs.extend_from_slice(&moved.uvs);
    mesh.triangles
        .extend(moved.triangles.iter().map(|t| t.map(|v| v + base)));
    mesh.tri_material.extend_from_slice(&moved.tri_material);
    let n = one.triangles.len();
    let lid_at = museum_scene(&SceneSpec {
        parts: 1,
        plinth: false,
        card: false,
        lid: false,
        jar: false,
    })
    .0
    .triangles
    .len();
    let objects: Objects = vec![
        ("left vase".into(), 0..lid_at),
        ("left lid".into(), lid_at..n),
        ("right vase".into(), n..n + lid_at),
        ("right lid".into(), n + lid_at..2 * n),
    ];
    let model = write_obj(&dir, "pair", &mesh, &objects);
    let out = dir.join("each");
    let run = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "--each-vessel",
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("2 vessels in"), "{stderr}");
    let summary = std::fs::read_to_string(out.join("potroll-summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 3, "{summary}");
    assert!(
        summary.lines().skip(1).all(|l| l.ends_with(",ok")),
        "{summary}"
    );
    for (folder, lid, other) in [
        ("left_vase", "left lid", "right vase"),
        ("right_vase", "right lid", "left vase"),
    ] {
        let json = std::fs::read(out.join(folder).join("pair.potroll.json")).unwrap();
        let r: Value = serde_json::from_slice(&json).unwrap();
        let used = r["objects"]["used"].to_string();
        assert!(used.contains(lid), "{folder}: {used}");
        let left_out = r["objects"]["left_out"].to_string();
        assert!(
            left_out.contains(other) && left_out.contains("another vessel"),
            "{left_out}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
