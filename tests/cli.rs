//! Whole-program behaviour: run the binary, read its files.

mod common;
use common::*;
use std::path::Path;

fn check_outputs(dir: &Path, name: &str) -> serde_json::Value {
    let svg = std::fs::read_to_string(dir.join(format!("{name}.potroll.svg"))).unwrap();
    let tree = resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default())
        .expect("the SVG parses with usvg");
    assert!(tree.size().width() > 10.0 && tree.size().height() > 10.0);
    let png = image::open(dir.join(format!("{name}.potroll.png")))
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
    let obj = std::fs::read_to_string(dir.join(format!("{name}.potroll.obj"))).unwrap();
    assert!(obj.lines().any(|l| l.starts_with("v ")));
    assert!(obj.lines().any(|l| l.starts_with("vt ")));
    assert!(obj.lines().any(|l| l.starts_with("f ")));
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("{name}.potroll.json"))).unwrap(),
    )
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
        [
            "vase.potroll.json",
            "vase.potroll.obj",
            "vase.potroll.png",
            "vase.potroll.svg"
        ]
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
    // Not quiet: the file is checked before any progress line.
    let out = potroll(&["unroll", "/no/such/pot.obj", "-o", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err, "potroll: error: /no/such/pot.obj: no such file\n",
        "one line, worded as every I/O error"
    );
    assert!(names(&dir).is_empty());
    // The TUI says it in the same words.
    let out = potroll(&["tui", "/no/such/pot.obj"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "potroll: error: /no/such/pot.obj: no such file\n"
    );
}

#[test]
fn potroll_alone_prints_a_short_usage() {
    let out = potroll(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let usage = String::from_utf8_lossy(&out.stderr);
    let lines = usage.lines().count();
    assert!(lines <= 12, "{lines} lines: {usage}");
    for command in [
        "potroll unroll MODEL",
        "potroll tui MODEL",
        "potroll sample",
    ] {
        assert!(usage.contains(command), "{usage} lacks {command}");
    }
    assert!(usage.contains("potroll --help for all"), "{usage}");
    // `--help` itself is the whole help, on stdout, exit 0.
    let help = potroll(&["--help"]);
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).lines().count() > 20);
}

#[test]
fn a_mistyped_command_is_named_with_the_command_it_is_nearest_to() {
    for (args, suggestion) in [
        (
            &["unrol", "pot.obj"][..],
            Some("did you mean `potroll unroll`?"),
        ),
        (&["unrol"][..], Some("did you mean `potroll unroll`?")),
        (
            &["smaple", "vase"][..],
            Some("did you mean `potroll sample`?"),
        ),
        (&["frobnicate"][..], None),
    ] {
        let out = potroll(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains(&format!(
                "{:?} is neither a command nor a model file",
                args[0]
            )),
            "{args:?}: {err}"
        );
        match suggestion {
            Some(s) => assert!(err.contains(s), "{args:?}: {err}"),
            None => assert!(!err.contains("did you mean"), "{args:?}: {err}"),
        }
    }
}

#[test]
fn a_missing_kind_of_sample_lists_the_kinds() {
    let out = potroll(&["sample"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("KIND is one of vase, bowl, beaker, cone, all"),
        "{err}"
    );
}

#[test]
fn a_clap_tip_is_a_sentence_of_its_own() {
    let out = potroll(&["unroll", "x.obj", "--side", "outr"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("[possible values: outer, inner]; tip: a similar value exists: 'outer'"),
        "{err}"
    );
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
fn sample_command_paints_the_texture_at_the_asked_size_with_grain() {
    let dir = temp_dir("sample-sized");
    let sized = |sub: &str, extra: &[&str]| {
        let d = dir.join(sub);
        let mut args = vec!["sample", "beaker", "-o", d.to_str().unwrap()];
        args.extend_from_slice(extra);
        potroll_ok(&args, sub);
        image::open(d.join("beaker.png")).unwrap().to_rgb8()
    };
    let clean = sized("clean", &["--texture", "300x200"]);
    assert_eq!(clean.dimensions(), (300, 200));
    let grainy = sized("grainy", &["--texture", "300x200", "--grain", "10"]);
    let again = sized("again", &["--texture", "300x200", "--grain", "10"]);
    assert_eq!(grainy, again, "the same grain on every run");
    let diff: Vec<i16> = grainy
        .pixels()
        .zip(clean.pixels())
        .map(|(a, b)| i16::from(a[0]) - i16::from(b[0]))
        .collect();
    assert!(diff.iter().all(|d| d.abs() <= 10));
    assert!(diff.iter().filter(|d| **d != 0).count() > diff.len() * 9 / 10);
    // The mesh is the sample's own unless --triangles is given.
    assert_eq!(
        std::fs::read(dir.join("clean/beaker.obj")).unwrap(),
        std::fs::read(root().join("samples/beaker.obj")).unwrap()
    );
    let bad = potroll(&[
        "sample",
        "beaker",
        "-o",
        dir.to_str().unwrap(),
        "--texture",
        "300",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("4096x2048"));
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
        assert_eq!(r.len(), 4, "{r:?}");
        assert!(r[1].ends_with(" triangles"), "{r:?}");
        total += r[2].trim_end_matches(" %").parse::<f64>().unwrap();
    }
    assert!(
        (total - 100.0).abs() < 0.1 * rows.len() as f64,
        "shares sum to {total}"
    );
    // The grouping: the teapot and its lid are the default vessel, the sugar cup has its
    // lid, and every other object is a vessel of its own (eight in all).
    let role = |name: &str| {
        rows.iter()
            .find(|r| r[0] == name)
            .map(|r| r[3])
            .unwrap_or_else(|| panic!("{name} missing: {text}"))
    };
    assert_eq!(role("tea_set_01_teapot_01"), "vessel 1 (default): body");
    assert_eq!(role("tea_set_01_teapot_01_lid"), "vessel 1 (default): lid");
    let sugar = role("tea_set_01_sugar_cup_01");
    assert!(sugar.ends_with(": body"), "{text}");
    assert_eq!(
        role("tea_set_01_sugar_cup_01_lid"),
        sugar.replace("body", "lid")
    );
    let mut vessels: Vec<&str> = rows
        .iter()
        .map(|r| r[3].split(':').next().unwrap())
        .collect();
    vessels.sort_unstable();
    vessels.dedup();
    assert_eq!(vessels.len(), 8, "{text}");
}

#[test]
fn tea_set_unrolls_its_teapot_with_its_lid_and_object_picks_another() {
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
    // No --object: the teapot, the largest vessel, with its lid (found, left out of the
    // rollout); its spout and handle are left out (the residual is its body's), and it is
    // one vessel of a sensible size (not one "pot" through the whole set).
    let (json, err) = run(&[]);
    assert!(
        err.contains(
            "10 objects in the file: unrolling the vessel \"tea_set_01_teapot_01\" without its \
             lid \"tea_set_01_teapot_01_lid\""
        ),
        "{err}"
    );
    assert_eq!(
        json["objects"]["used"],
        serde_json::json!(["tea_set_01_teapot_01", "tea_set_01_teapot_01_lid"])
    );
    assert_eq!(json["objects"]["left_out"].as_array().unwrap().len(), 8);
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
    assert!(
        !out_dir.join("broken").exists(),
        "no folder for the model that failed"
    );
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
    assert!(
        out2.join("beaker/beaker.potroll.svg").exists()
            && out2.join("cone/cone.potroll.svg").exists()
    );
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
        std::fs::read_to_string(dir.join("cone.potroll.svg")).unwrap()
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

/// Copies sample `name`'s OBJ, MTL and texture into `dir`.
fn copy_sample(name: &str, dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    for ext in ["obj", "mtl", "png"] {
        let f = format!("{name}.{ext}");
        std::fs::copy(root().join("samples").join(&f), dir.join(&f)).unwrap();
    }
}

#[test]
fn unroll_beside_the_model_never_replaces_its_texture_or_any_input() {
    // The samples' layout: vase.obj, vase.mtl and the texture vase.png, named after the model.
    let dir = temp_dir("beside");
    copy_sample("vase", &dir);
    let texture = std::fs::read(dir.join("vase.png")).unwrap();
    let (obj, mtl) = (
        std::fs::read(dir.join("vase.obj")).unwrap(),
        std::fs::read(dir.join("vase.mtl")).unwrap(),
    );
    for _ in 0..2 {
        let out = potroll(&[
            "unroll",
            dir.join("vase.obj").to_str().unwrap(),
            "-q",
            "--pdf",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert_eq!(std::fs::read(dir.join("vase.png")).unwrap(), texture);
    assert_eq!(std::fs::read(dir.join("vase.obj")).unwrap(), obj);
    assert_eq!(std::fs::read(dir.join("vase.mtl")).unwrap(), mtl);
    assert_eq!(
        names(&dir),
        [
            "vase.mtl",
            "vase.obj",
            "vase.png",
            "vase.potroll.json",
            "vase.potroll.obj",
            "vase.potroll.pdf",
            "vase.potroll.png",
            "vase.potroll.svg",
        ]
    );
    check_outputs(&dir, "vase");
}

#[test]
fn an_input_with_an_outputs_name_is_refused_before_any_work_and_left_alone() {
    // A texture that happens to carry an output's name (and an MTL that is one, by a link).
    let dir = temp_dir("input-named-like-output");
    copy_sample("vase", &dir);
    let mtl = std::fs::read_to_string(dir.join("vase.mtl")).unwrap();
    std::fs::write(
        dir.join("vase.mtl"),
        mtl.replace("vase.png", "vase.potroll.png"),
    )
    .unwrap();
    std::fs::rename(dir.join("vase.png"), dir.join("vase.potroll.png")).unwrap();
    let texture = std::fs::read(dir.join("vase.potroll.png")).unwrap();
    let before = names(&dir);
    let out = potroll(&["unroll", dir.join("vase.obj").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let error: Vec<&str> = err.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(error.len(), 1, "{err}");
    assert!(
        error[0].contains("vase.potroll.png") && error[0].contains("never writes over"),
        "{err}"
    );
    assert!(!err.contains("baking"), "refused before the work: {err}");
    assert_eq!(names(&dir), before);
    assert_eq!(
        std::fs::read(dir.join("vase.potroll.png")).unwrap(),
        texture
    );

    // The model itself as an output (a model named like the flattened mesh, unrolled into
    // its own folder).
    let dir = temp_dir("model-named-like-output");
    copy_sample("vase", &dir);
    std::fs::rename(dir.join("vase.obj"), dir.join("x.potroll.obj")).unwrap();
    let sub = dir.join("x.potroll.obj");
    let model = std::fs::read(&sub).unwrap();
    // `x.potroll.obj` has the stem `x.potroll`: its outputs are `x.potroll.potroll.*`, no clash…
    let ok = potroll(&["unroll", sub.to_str().unwrap(), "-q", "--view-px", "256"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_eq!(std::fs::read(&sub).unwrap(), model);
    // … while a hard link to the texture under an output's name is still the texture.
    let dir = temp_dir("linked-texture");
    copy_sample("vase", &dir);
    std::fs::hard_link(dir.join("vase.png"), dir.join("vase.potroll.png")).unwrap();
    let out = potroll(&["unroll", dir.join("vase.obj").to_str().unwrap(), "-q"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("vase.png"));
    assert_eq!(std::fs::read(dir.join("vase.png")).unwrap(), texture);
}

#[test]
fn an_output_folder_that_is_a_file_is_refused_before_any_work() {
    let dir = temp_dir("out-is-file");
    let file = dir.join("notes.txt");
    std::fs::write(&file, "mine").unwrap();
    let model = root().join("samples/vase.obj");
    let out = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "-o",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.lines().count(),
        1,
        "one line, before any progress: {err}"
    );
    assert!(
        err.contains("notes.txt") && err.contains("not a folder"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}

#[test]
fn a_collection_writes_into_potroll_out_by_default_and_leaves_no_folder_for_a_failure() {
    let dir = temp_dir("collection-default");
    let models = dir.join("models");
    copy_sample("cone", &models);
    std::fs::write(models.join("broken.ply"), "ply\nformat nonsense\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_potroll"))
        .args([
            "unroll",
            "models",
            "--view-px",
            "256",
            "--preview-px",
            "300",
            "-q",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.contains("1 of 2 models failed") && last.contains("potroll-summary.csv"),
        "{err}"
    );
    assert!(
        !last.starts_with("potroll: error: potroll-out/potroll-summary.csv:"),
        "{err}"
    );
    assert_eq!(names(&dir), ["models", "potroll-out"]);
    assert_eq!(
        names(&dir.join("potroll-out")),
        ["cone", "potroll-summary.csv"]
    );
    check_outputs(&dir.join("potroll-out/cone"), "cone");
}

#[test]
fn a_dead_runs_temporaries_are_swept_by_the_next_run_into_the_folder() {
    if !Path::new("/proc/self").exists() {
        potroll::util::test_support::skip("no /proc: the sweep cannot tell which runs are alive");
        return;
    }
    let dir = temp_dir("sweep");
    // Left by a run killed outright (a PID above the kernel's maximum is never alive), and
    // a file of someone else's that merely looks temporary.
    let dead = dir.join(".vase.potroll.obj.potroll-99999999.tmp");
    let foreign = dir.join(".vase.obj.99999999.tmp");
    std::fs::write(&dead, vec![0u8; 1000]).unwrap();
    std::fs::write(&foreign, b"keep").unwrap();
    unroll_ok(&root().join("samples/cone.obj"), &dir, "256", &[]);
    assert!(!dead.exists(), "the dead run's temporary is swept");
    assert!(foreign.exists(), "other files are left alone");
}

#[cfg(unix)]
#[test]
fn a_run_stopped_by_sigterm_while_writing_leaves_no_temporary() {
    use std::time::{Duration, Instant};
    let dir = temp_dir("sigterm");
    let made = potroll(&[
        "sample",
        "vase",
        "-o",
        dir.join("model").to_str().unwrap(),
        "--triangles",
        "400000",
    ]);
    assert!(made.status.success());
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let has_tmp = |d: &Path| names(d).iter().any(|n| n.ends_with(".tmp"));
    // Stopped as soon as a temporary appears (polled); a few tries, since the machine may
    // finish a run between two polls.
    for _ in 0..5 {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_potroll"))
            .args([
                "unroll",
                dir.join("model/vase.obj").to_str().unwrap(),
                "-q",
                "-o",
            ])
            .arg(&out_dir)
            .spawn()
            .unwrap();
        let start = Instant::now();
        let mut seen = false;
        while start.elapsed() < Duration::from_secs(60) {
            if has_tmp(&out_dir) {
                seen = true;
                break;
            }
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        if !seen {
            let _ = child.wait();
            for n in names(&out_dir) {
                let _ = std::fs::remove_file(out_dir.join(n));
            }
            continue;
        }
        let killed = std::process::Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert!(!has_tmp(&out_dir), "{status:?}: {:?}", names(&out_dir));
        if status.code() == Some(143) {
            return;
        }
    }
    potroll::util::test_support::skip("no run was caught while writing its temporaries");
}

/// One vocabulary: the progress line counts crossings (by the paper's rule), cuts and
/// fragments as the report lists them, the report gives the sheet's rim ø and max ø, and
/// `--merge A,B` counts the fragments the sheet numbers, in either segmentation mode.
#[test]
fn the_words_agree_and_merge_counts_fragments() {
    let model = root().join("samples/vase.obj");
    for mode in ["paper", "fidelity"] {
        let dir = temp_dir(&format!("words-{mode}"));
        let run = |extra: &[&str]| {
            let mut args = vec![
                "unroll",
                model.to_str().unwrap(),
                "-o",
                dir.to_str().unwrap(),
                "--view-px",
                "512",
                "--segment",
                mode,
            ];
            args.extend_from_slice(extra);
            potroll(&args)
        };
        let report = || -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(dir.join("vase.potroll.json")).unwrap())
                .unwrap()
        };
        let out = run(&[]);
        assert!(out.status.success(), "{mode}");
        let err = String::from_utf8_lossy(&out.stderr);
        let r = report();
        let len = |key: &str| r[key].as_array().unwrap().len();
        let (crossings, cuts, fragments) = (len("crossings"), len("cuts"), len("segments"));
        assert_eq!(r["crossings"], r["raw_cuts"]);
        assert!(
            crossings > cuts && fragments == cuts + 1 && fragments >= 3,
            "{mode}"
        );
        let line = match mode {
            "paper" => format!("{crossings} crossings, {cuts} cuts, {fragments} fragments"),
            _ => format!("{cuts} cuts for fidelity, {fragments} fragments"),
        };
        assert!(err.contains(&line), "{err} lacks {line:?}");
        // The vase: rim ø 74 mm, widest 124 mm (samples/vase.obj is in mm).
        let (rim, max) = (
            r["rim_diameter"].as_f64().unwrap(),
            r["max_diameter"].as_f64().unwrap(),
        );
        assert!(
            (rim - 74.0).abs() < 0.5 && (max - 124.0).abs() < 1.0,
            "{rim} {max}"
        );
        let svg = std::fs::read_to_string(dir.join("vase.potroll.svg")).unwrap();
        for text in ["rim ø 74 mm", "max ø 124 mm"] {
            assert!(svg.contains(&format!("<title>{text}</title>")), "{text}");
        }
        let strips = |r: &serde_json::Value, k: usize| r["segments"][k]["merged_from"].clone();
        let before = r.clone();

        // Fragments 1 and 2 as the sheet numbers them (each made of several strips) become
        // one: the strips of both.
        let out = run(&["--merge", "2,1", "-q"]);
        assert!(out.status.success(), "{mode}");
        let r = report();
        assert_eq!(r["segments"].as_array().unwrap().len(), fragments - 1);
        assert_eq!(strips(&r, 0), strips(&before, 0), "{mode}");
        let joined: Vec<serde_json::Value> = [strips(&before, 1), strips(&before, 2)]
            .iter()
            .flat_map(|s| s.as_array().unwrap().clone())
            .collect();
        assert_eq!(strips(&r, 1), serde_json::Value::Array(joined), "{mode}");
        assert_eq!(r["cuts"].as_array().unwrap().len(), cuts - 1);

        // Pairs name neighbours among the fragments the sheet shows.
        let out = run(&["--merge", "0,2", "-q"]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        let want = format!(
            "--merge: fragments 0 and 2 are not neighbours among the {fragments} fragments"
        );
        assert!(err.contains(&want) && err.lines().count() == 1, "{err}");
    }
}
