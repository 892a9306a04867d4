//! Whole-program behaviour: run the binary, read its files.

mod common;
use common::*;
use std::path::Path;

fn check_outputs(dir: &Path, name: &str) -> serde_json::Value {
    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    let tree = resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default())
        .expect("the SVG parses with usvg");
    assert!(tree.size().width() > 10.0 && tree.size().height() > 10.0);
    let png = image::open(dir.join(format!("{name}.png")))
        .expect("the PNG decodes")
        .to_rgba8();
    let non_white = png
        .pixels()
        .filter(|p| p.0[0] < 250 || p.0[1] < 250 || p.0[2] < 250)
        .count();
    assert!(
        non_white > 1000,
        "the preview shows something ({non_white} non-white pixels)"
    );
    let obj = std::fs::read_to_string(dir.join(format!("{name}.unrolled.obj"))).unwrap();
    assert!(obj.lines().any(|l| l.starts_with("v ")));
    assert!(obj.lines().any(|l| l.starts_with("vt ")));
    assert!(obj.lines().any(|l| l.starts_with("f ")));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap())
            .unwrap();
    for key in [
        "axis",
        "symmetry_residual",
        "threshold",
        "curve",
        "cuts",
        "segments",
        "layout",
        "distortion",
        "timings_ms",
    ] {
        assert!(json.get(key).is_some(), "report has {key}");
    }
    json
}

#[test]
fn unroll_a_sample_writes_the_four_outputs() {
    let dir = temp_dir("unroll-vase");
    let model = root().join("samples/vase.obj");
    let out = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--view-px",
        "512",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        names(&dir),
        ["vase.json", "vase.png", "vase.svg", "vase.unrolled.obj"]
    );
    let json = check_outputs(&dir, "vase");
    let segments = json["segments"].as_array().unwrap();
    assert!(segments.len() >= 3, "{} segments", segments.len());
    let l2 = json["distortion"]["whole"]["l2"].as_f64().unwrap();
    assert!(l2 > 0.99 && l2 < 1.1, "L2 {l2}");
}

#[test]
fn missing_file_is_one_line_exit_1_and_no_output() {
    let dir = temp_dir("missing");
    let out = potroll(&["unroll", "/no/such/pot.obj", "-o", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.starts_with("potroll: loading"))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("/no/such/pot.obj"), "{err}");
    assert!(names(&dir).is_empty());
}

#[test]
fn garbage_model_fails_cleanly_and_keeps_the_earlier_good_output() {
    let dir = temp_dir("garbage");
    let model = dir.join("pot.obj");
    for f in ["vase.obj", "vase.mtl", "vase.png"] {
        let to = dir.join(f.replace("vase.obj", "pot.obj"));
        std::fs::copy(root().join("samples").join(f), to).unwrap();
    }
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let args = [
        "unroll",
        model.to_str().unwrap(),
        "-o",
        out_dir.to_str().unwrap(),
        "--view-px",
        "256",
        "-q",
    ];
    let ok = potroll(&args);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let before: Vec<Vec<u8>> = names(&out_dir)
        .iter()
        .map(|n| std::fs::read(out_dir.join(n)).unwrap())
        .collect();
    std::fs::write(&model, b"v 0 0 0\nv 1 0 nan\nf 1 2 7\n").unwrap();
    let bad = potroll(&args);
    assert_eq!(
        bad.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("pot.obj"), "{err}");
    let after: Vec<Vec<u8>> = names(&out_dir)
        .iter()
        .map(|n| std::fs::read(out_dir.join(n)).unwrap())
        .collect();
    assert_eq!(before, after, "the earlier outputs are untouched");
}

#[test]
fn folders_and_unknown_formats_are_refused() {
    let dir = temp_dir("refused");
    let out = potroll(&["unroll", dir.to_str().unwrap(), "-q"]);
    assert_eq!(out.status.code(), Some(1));
    let txt = dir.join("pot.txt");
    std::fs::write(&txt, "hello").unwrap();
    let out = potroll(&["unroll", txt.to_str().unwrap(), "-q"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pot.txt"));
}

#[test]
fn bad_usage_exits_2() {
    let model = root().join("samples/vase.obj");
    for args in [
        vec!["unroll", model.to_str().unwrap(), "--threshold", "1.5"],
        vec!["unroll", model.to_str().unwrap(), "--scale", "1:0"],
        vec!["unroll", model.to_str().unwrap(), "--merge", "2"],
        vec!["unroll", model.to_str().unwrap(), "--ink-threshold", "1.5"],
        vec!["unroll", model.to_str().unwrap(), "--line-tol", "0"],
        vec!["unroll", model.to_str().unwrap(), "--distortion", "angle"],
        vec!["frobnicate"],
    ] {
        let out = potroll(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn curve_prints_one_csv_row_per_view_row() {
    let model = root().join("samples/beaker.obj");
    let out = potroll(&["curve", model.to_str().unwrap(), "--view-px", "200"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("row,height,value"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(
        rows.len() >= 150 && rows.len() <= 200,
        "{} rows",
        rows.len()
    );
    assert!(
        rows.windows(2).all(|w| w[1][1] > w[0][1]),
        "heights increase"
    );
    let max = rows.iter().map(|r| r[2]).fold(0.0, f64::max);
    assert!((max - 1.0).abs() < 1e-9, "normalised to a maximum of 1");
}

#[test]
fn sample_command_writes_obj_mtl_png() {
    let dir = temp_dir("sample");
    let out = potroll(&["sample", "cone", "-o", dir.to_str().unwrap()]);
    assert!(out.status.success());
    assert_eq!(names(&dir), ["cone.mtl", "cone.obj", "cone.png"]);
    // The committed samples are exactly what the generator makes.
    for f in ["cone.obj", "cone.mtl", "cone.png"] {
        assert_eq!(
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(root().join("samples").join(f)).unwrap(),
            "samples/{f} is what `potroll sample` writes"
        );
    }
}

#[test]
fn dragon_jar_unrolls_into_at_least_three_fragments() {
    let Some(model) = shared("cma-jar-dragon-1986-85/dragon.glb") else {
        return;
    };
    let dir = temp_dir("dragon");
    let out = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = check_outputs(&dir, "dragon");
    let n = json["segments"].as_array().unwrap().len();
    eprintln!("dragon: {n} fragments, threshold {}", json["threshold"]);
    assert!(n >= 3, "{n} fragments");
}

#[test]
fn every_surface_model_and_fit_runs_and_cylinder_is_one_piece() {
    let model = root().join("samples/cone.obj");
    for (args, pieces) in [
        (&["--model", "frustum", "--fit", "ends"][..], None),
        (&["--model", "piecewise-cylinder"][..], None),
        (&["--model", "cylinder"][..], Some(1)),
        (
            &[
                "--seam-deg",
                "-45",
                "--no-auto-merge",
                "--scale",
                "1:2",
                "--dpi",
                "72",
            ][..],
            None,
        ),
    ] {
        let dir = temp_dir(&format!("model-{}", args.join("").replace([':', '-'], "")));
        unroll_ok(&model, &dir, "300", args);
        let json = check_outputs(&dir, "cone");
        let n = json["segments"].as_array().unwrap().len();
        if let Some(p) = pieces {
            assert_eq!(n, p, "{args:?}");
        } else {
            assert!(n >= 2, "{args:?}: {n} segments");
        }
    }
}

#[test]
fn a_pot_without_an_inner_wall_says_so_for_side_inner() {
    let dir = temp_dir("inner");
    let model = root().join("samples/beaker.obj");
    let out = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "-q",
        "--side",
        "inner",
        "--view-px",
        "200",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("beaker.obj") && err.contains("inner wall"),
        "{err}"
    );
    assert!(names(&dir).is_empty());
}

#[test]
fn help_lists_every_option_with_its_default() {
    let out = potroll(&["unroll", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout);
    for opt in [
        "--out",
        "--flip",
        "--view-px",
        "--threshold",
        "--min-band",
        "--smooth",
        "--side",
        "--fit",
        "--model",
        "--seam-deg",
        "--plain",
        "--merge",
        "--no-auto-merge",
        "--gap",
        "--units",
        "--scale",
        "--dpi",
        "--preview-px",
        "--session",
        "--quiet",
        "--object",
        "--list-objects",
        "--no-linework",
        "--ink-threshold",
        "--line-tol",
        "--distortion",
        "--annotate",
        "--segment",
        "--max-stretch",
    ] {
        assert!(help.contains(opt), "--help lacks {opt}");
    }
    for default in [
        "[default: 1024]",
        "[default: 2]",
        "[default: lsq]",
        "[default: frustum]",
        "[default: 1:1]",
        "[default: auto]",
        "[default: fidelity]",
    ] {
        assert!(help.contains(default), "--help lacks {default}");
    }
}

const TEA_SET: &str = "polyhaven-tea-set-01/tea_set_01_1k.gltf";

#[test]
fn list_objects_prints_one_line_per_object_and_unrolls_nothing() {
    let Some(model) = shared(TEA_SET) else {
        return;
    };
    let out = potroll(&["unroll", model.to_str().unwrap(), "--list-objects"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    eprint!("{text}");
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split('\t').collect()).collect();
    assert!(rows.len() >= 5, "{text}");
    let mut total = 0.0;
    for r in &rows {
        assert_eq!(r.len(), 3, "{r:?}");
        assert!(r[1].ends_with(" triangles"), "{r:?}");
        total += r[2].trim_end_matches(" %").parse::<f64>().unwrap();
    }
    assert!(
        (total - 100.0).abs() < 0.1 * rows.len() as f64,
        "shares sum to {total}"
    );
    assert!(rows.iter().any(|r| r[0].contains("teapot")), "{text}");
}

#[test]
fn tea_set_unrolls_its_largest_object_and_object_picks_another() {
    let Some(model) = shared(TEA_SET) else {
        return;
    };
    let dir = temp_dir("tea-set");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "unroll",
            model.to_str().unwrap(),
            "-o",
            dir.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = potroll(&args);
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        (check_outputs(&dir, "tea_set_01_1k"), err)
    };
    let figures = |json: &serde_json::Value| {
        (
            json["symmetry_residual"].as_f64().unwrap(),
            json["layout"]["width_mm"].as_f64().unwrap(),
            json["layout"]["fragments"].as_array().unwrap().len(),
            json["distortion"]["whole"]["l2"].as_f64().unwrap(),
        )
    };
    // No --object: the teapot, the largest by area; its spout and handle keep the residual
    // well above a plain pot's, but it is one vessel of a sensible size (not one "pot"
    // through the whole set).
    let (json, err) = run(&[]);
    assert!(
        err.contains("10 objects in the file: unrolling the largest, \"tea_set_01_teapot_01\""),
        "{err}"
    );
    assert!(
        json["warnings"]
            .to_string()
            .contains("tea_set_01_teapot_01")
    );
    let (residual, width, n, l2) = figures(&json);
    eprintln!("teapot: residual {residual:.4}, width {width:.0} mm, {n} fragments, L2 {l2:.3}");
    assert!(residual < 0.2, "residual {residual}");
    assert!(width > 100.0 && width < 1000.0, "width {width} mm");
    // A cup: symmetric but for its handle.
    let (json, err) = run(&["--object", "tea_set_01_cup_small_01"]);
    assert!(!err.contains("objects in the file"), "{err}");
    let (residual, width, n, l2) = figures(&json);
    eprintln!("cup: residual {residual:.4}, width {width:.0} mm, {n} fragments, L2 {l2:.3}");
    assert!(residual < 0.05, "residual {residual}");
    assert!(width > 100.0 && width < 1000.0, "width {width} mm");
    assert_eq!(json["triangles"].as_u64(), Some(4156));
}

#[test]
fn unknown_object_is_one_line_naming_the_file() {
    let Some(model) = shared(TEA_SET) else {
        return;
    };
    let dir = temp_dir("tea-set-unknown");
    let out = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--object",
        "mug",
    ]);
    assert!(matches!(out.status.code(), Some(1 | 2)), "{:?}", out.status);
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.starts_with("potroll: loading"))
        .collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].contains("tea_set_01_1k.gltf"), "{err}");
    assert!(
        lines[0].contains("\"mug\"") && lines[0].contains("tea_set_01_teapot_01"),
        "{err}"
    );
    assert!(names(&dir).is_empty());
    // the curve command takes it too
    let out = potroll(&["curve", model.to_str().unwrap(), "--object", "mug"]);
    assert!(matches!(out.status.code(), Some(1 | 2)), "{:?}", out.status);
}

#[test]
fn a_folder_collection_unrolls_the_good_models_skips_the_broken_one_and_sums_up() {
    let dir = temp_dir("collection");
    let models = dir.join("models");
    std::fs::create_dir_all(&models).unwrap();
    for f in [
        "beaker.obj",
        "beaker.mtl",
        "beaker.png",
        "cone.obj",
        "cone.mtl",
        "cone.png",
    ] {
        std::fs::copy(root().join("samples").join(f), models.join(f)).unwrap();
    }
    std::fs::write(models.join("broken.ply"), "ply\nformat nonsense\n").unwrap();
    let out_dir = dir.join("out");
    let out = potroll(&[
        "unroll",
        models.to_str().unwrap(),
        "-o",
        out_dir.to_str().unwrap(),
        "--view-px",
        "256",
        "--preview-px",
        "300",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("broken.ply"), "{stderr}");
    check_outputs(&out_dir.join("beaker"), "beaker");
    check_outputs(&out_dir.join("cone"), "cone");
    assert!(!out_dir.join("broken").join("broken.json").exists());
    let csv = std::fs::read_to_string(out_dir.join("potroll-summary.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4, "{csv}");
    assert_eq!(lines[0], "file,fragments,epsilon,l2_stretch,seconds,status");
    assert!(
        lines[1].contains("beaker.obj") && lines[1].ends_with(",ok"),
        "{csv}"
    );
    assert!(
        lines[2].contains("broken.ply") && lines[2].contains("error:"),
        "{csv}"
    );
    assert!(
        lines[3].contains("cone.obj") && lines[3].ends_with(",ok"),
        "{csv}"
    );
    // The fragment counts agree with the reports.
    let report = check_outputs(&out_dir.join("cone"), "cone");
    let fragments = report["segments"].as_array().unwrap().len();
    assert!(lines[3].contains(&format!(",{fragments},")), "{csv}");
    // Two model files given one by one: the same layout, exit 0.
    let out2 = dir.join("out2");
    let status = potroll(&[
        "unroll",
        models.join("beaker.obj").to_str().unwrap(),
        models.join("cone.obj").to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
        "--view-px",
        "256",
        "--preview-px",
        "300",
        "-q",
    ]);
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert!(out2.join("beaker/beaker.svg").exists() && out2.join("cone/cone.svg").exists());
}

/// The value of attribute `name` of the element whose `id` is `id`.
fn attr_of(svg: &str, id: &str, name: &str) -> Option<String> {
    let at = svg.find(&format!(" id=\"{id}\""))?;
    let start = svg[..at].rfind('<')?;
    let end = at + svg[at..].find('>')?;
    let tag = &svg[start..end];
    let key = format!(" {name}=\"");
    let v = tag.find(&key)? + key.len();
    Some(tag[v..v + tag[v..].find('"')?].to_string())
}

/// Is `name` a top-level Inkscape layer of `svg`?
fn has_layer(svg: &str, name: &str) -> bool {
    attr_of(svg, name, "inkscape:groupmode").as_deref() == Some("layer")
        && attr_of(svg, name, "inkscape:label").as_deref() == Some(name)
}

#[test]
fn cone_gets_line_art_a_neutral_distortion_map_and_annotations() {
    let dir = temp_dir("linework-cone");
    let model = root().join("samples/cone.obj");
    let run = |extra: &[&str]| {
        unroll_ok(&model, &dir, "512", extra);
        std::fs::read_to_string(dir.join("cone.svg")).unwrap()
    };
    let svg = run(&["--distortion", "area", "--annotate"]);
    let json = check_outputs(&dir, "cone");
    for layer in ["decoration", "distortion", "linework", "outlines", "labels"] {
        assert!(has_layer(&svg, layer), "layer {layer}");
    }
    let fragments = json["distortion"]["fragments"].as_array().unwrap();
    assert!(fragments.len() >= 2);
    for (k, d) in fragments.iter().enumerate() {
        // Line art: an even-odd filled path clipped by the fragment's outline, with its
        // automatic ink threshold between the sample's ink and clay luminances.
        let id = format!("linework-{k}");
        assert_eq!(attr_of(&svg, &id, "fill-rule").as_deref(), Some("evenodd"));
        assert_eq!(
            attr_of(&svg, &id, "clip-path"),
            Some(format!("url(#clip-{k})"))
        );
        let label = attr_of(&svg, &id, "inkscape:label").unwrap();
        let t: f64 = label
            .rsplit(' ')
            .next()
            .and_then(|s| s.trim_end_matches(')').parse().ok())
            .unwrap_or_else(|| panic!("{label}"));
        assert!(t > 0.15 && t < 0.69, "{label}");
        // The annotation prints the report's figures.
        let (l2, linf) = (d["l2"].as_f64().unwrap(), d["linf"].as_f64().unwrap());
        assert_eq!(
            attr_of(&svg, &format!("annotation-{k}"), "inkscape:label"),
            Some(format!("L2 {l2:.4} / L∞ {linf:.4}"))
        );
    }
    // An exact cone: every triangle in the neutral class; the legend is there.
    let needle = "inkscape:label=\"class ";
    let classes: Vec<&str> = svg
        .match_indices(needle)
        .map(|(at, _)| {
            let rest = &svg[at + needle.len()..];
            &rest[..rest.find('"').unwrap()]
        })
        .collect();
    assert!(
        !classes.is_empty() && classes.iter().all(|c| *c == "0"),
        "{classes:?}"
    );
    assert!(attr_of(&svg, "distortion-legend", "inkscape:label").is_some());
    assert!(svg.contains("<title>A2/A3</title>"));

    // No options: line art only. A given ink threshold below every colour: no ink at all.
    let plain = run(&[]);
    assert!(has_layer(&plain, "linework") && !has_layer(&plain, "distortion"));
    assert!(!plain.contains("annotation-"));
    let none = run(&["--ink-threshold", "0.01"]);
    assert!(has_layer(&none, "linework") && !none.contains("id=\"linework-0\""));
    let half = run(&["--ink-threshold", "0.5", "--distortion", "l2"]);
    assert!(
        attr_of(&half, "linework-0", "inkscape:label")
            .unwrap()
            .ends_with("luminance 0.5)")
    );
    assert!(half.contains("<title>L2</title>"));
    let off = run(&["--no-linework"]);
    assert!(!has_layer(&off, "linework"));
}
