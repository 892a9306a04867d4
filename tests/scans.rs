//! The real scans of `../shared/data` through the whole program (skipped, with a printed
//! reason, when the folder is absent). Each freezes what potroll gives today, with tolerances.

mod common;

use common::{potroll, shared, temp_dir};
use serde_json::Value;
use std::path::Path;

/// Runs `potroll unroll MODEL -o DIR EXTRA…` and returns (report, stderr).
fn unroll(model: &Path, dir: &Path, extra: &[&str]) -> (Value, String) {
    let mut args = vec![
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = potroll(&args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{}: {stderr}", model.display());
    let stem = model.file_stem().unwrap().to_str().unwrap();
    let json = std::fs::read_to_string(dir.join(format!("{stem}.potroll.json"))).unwrap();
    (serde_json::from_str(&json).unwrap(), stderr)
}

fn l2(r: &Value) -> f64 {
    r["distortion"]["whole"]["l2"].as_f64().unwrap()
}

fn cut_heights(r: &Value) -> Vec<f64> {
    r["cuts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["height"].as_f64().unwrap())
        .collect()
}

#[test]
fn dragon_jar_gives_its_four_fragments_at_the_recorded_heights() {
    let Some(model) = shared("cma-jar-dragon-1986-85/dragon.glb") else {
        return;
    };
    let dir = temp_dir("scan-dragon");
    let (r, _) = unroll(&model, &dir, &["-q", "--segment", "paper"]);
    let height = r["segments"].as_array().unwrap().last().unwrap()["top"]
        .as_f64()
        .unwrap();
    let cuts = cut_heights(&r);
    eprintln!(
        "dragon: ε {:.3}, {} raw cuts, cuts {cuts:?} of height {height:.4} m, L2 {:.4}",
        r["threshold"],
        r["raw_cuts"].as_array().unwrap().len(),
        l2(&r)
    );
    // Recorded on potroll's own run with the paper's rule (automatic ε 0.318, 8 raw cuts,
    // Eq. 6 merging): the foot band, the lotus-petal band's edges and the shoulder.
    assert!((height - 0.3985).abs() < 0.002, "height {height}");
    let recorded = [0.1327, 0.1749, 0.3440];
    assert_eq!(r["segments"].as_array().unwrap().len(), 4);
    assert_eq!(cuts.len(), recorded.len(), "{cuts:?}");
    for (got, want) in cuts.iter().zip(recorded) {
        assert!((got - want).abs() < 0.01 * height, "cut {got} vs {want}");
    }
    assert_eq!(r["raw_cuts"].as_array().unwrap().len(), 8);
    assert!(r["handles"].as_array().unwrap().is_empty(), "no handles");
    assert_eq!(r["decoration_found"], true);
    assert!(l2(&r) < 1.03, "L2 {}", l2(&r));
}

#[test]
fn potpourri_vessel_loses_its_handles_and_tilted_facets_and_unrolls_sensibly() {
    let Some(model) = shared("malopolska-vessel-potpourri/vessel_for_potpourri.glb") else {
        return;
    };
    let dir = temp_dir("scan-potpourri");
    let (r, stderr) = unroll(&model, &dir, &[]);
    let handles = r["handles"].as_array().unwrap();
    eprintln!(
        "potpourri: L2 {:.4}, {} fragments, {} handles",
        l2(&r),
        r["segments"].as_array().unwrap().len(),
        handles.len()
    );
    for h in handles {
        eprintln!("  {h}");
    }
    assert!(stderr.contains("left out of the rollout"), "{stderr}");
    // The two moulded side handles, opposite each other, on the upper body (the model is
    // 273 mm tall in its file's units).
    let side: Vec<&Value> = handles
        .iter()
        .filter(|h| h["height_range"][1].as_f64().unwrap() > 150.0)
        .collect();
    assert_eq!(side.len(), 2, "{handles:?}");
    let mid = |h: &Value| {
        let a = &h["angle_range_deg"];
        0.5 * (a[0].as_f64().unwrap() + a[1].as_f64().unwrap())
    };
    let apart = (mid(side[0]) - mid(side[1])).rem_euclid(360.0);
    assert!((apart - 180.0).abs() < 15.0, "handles {apart}° apart");
    // Before: L2 221 (handles and collapsed shoulder facets unrolled).
    assert!(l2(&r) < 1.2, "L2 {}", l2(&r));
    let tilted: u64 = r["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["tilted"]["triangles"].as_u64().unwrap())
        .sum();
    assert!(tilted > 0);
    // Each switch alone is what keeps the figure sane: with both off it is the old one.
    let (old, _) = unroll(
        &model,
        &dir,
        &[
            "-q",
            "--keep-handles",
            "--max-tilt",
            "90",
            "--segment",
            "paper",
        ],
    );
    eprintln!(
        "potpourri with --keep-handles --max-tilt 90: L2 {:.2}",
        l2(&old)
    );
    assert!(old["handles"].as_array().unwrap().is_empty());
    assert!(l2(&old) > 50.0, "L2 {}", l2(&old));
}

#[test]
fn teapot_without_spout_and_handle_unrolls_with_less_stretch() {
    let Some(model) = shared("polyhaven-tea-set-01/tea_set_01_1k.gltf") else {
        return;
    };
    let dir = temp_dir("scan-teapot");
    let paper = ["--segment", "paper"];
    // The teapot alone (the default adds its lid to the axis fit).
    let teapot = ["--object", "tea_set_01_teapot_01"];
    let (kept, _) = unroll(
        &model,
        &dir,
        &[
            "-q",
            "--keep-handles",
            "--max-tilt",
            "90",
            paper[0],
            paper[1],
            teapot[0],
            teapot[1],
        ],
    );
    let (handles_only, _) = unroll(
        &model,
        &dir,
        &[
            "-q",
            "--max-tilt",
            "90",
            paper[0],
            paper[1],
            teapot[0],
            teapot[1],
        ],
    );
    let (r, _) = unroll(&model, &dir, &["-q", teapot[0], teapot[1]]);
    eprintln!(
        "teapot L2: kept {:.4}, handles removed {:.4}, and tilted facets {:.4}",
        l2(&kept),
        l2(&handles_only),
        l2(&r)
    );
    let handles = r["handles"].as_array().unwrap();
    // The spout and the handle, on opposite sides.
    assert_eq!(handles.len(), 2, "{handles:?}");
    assert!(l2(&kept) > 5.0);
    assert!(l2(&handles_only) < 0.2 * l2(&kept));
    assert!(l2(&r) < 1.2, "L2 {}", l2(&r));
}

#[test]
fn plain_bowl_says_no_decoration_and_still_writes_a_rollout() {
    let Some(model) = shared("rl-evo-bowl/evo_bowl.gltf") else {
        return;
    };
    let dir = temp_dir("scan-bowl");
    let (r, stderr) = unroll(&model, &dir, &[]);
    let line = stderr
        .lines()
        .find(|l| l.contains("no decoration found"))
        .unwrap_or_else(|| panic!("no warning in {stderr}"));
    assert!(line.starts_with("potroll: warning:"), "{line}");
    assert_eq!(r["decoration_found"], false);
    assert!(
        r["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("no decoration found"))
    );
    // No decoration: every cut is free, so the fidelity mode cuts where the stretch asks.
    assert!(!r["segments"].as_array().unwrap().is_empty());
    for ext in ["potroll.svg", "potroll.png", "potroll.obj"] {
        assert!(dir.join(format!("evo_bowl.{ext}")).is_file(), "{ext}");
    }
    assert!(l2(&r) < 1.01, "L2 {}", l2(&r));
}

#[test]
fn the_cuts_for_fidelity_stretch_no_more_than_the_papers_and_fold_nothing_more() {
    // The scans whose figures the paper's rule gave before the cuts for fidelity (the dragon
    // jar aside: there the fidelity keeps its dragon frieze whole, at 1.0143 against 1.0116,
    // see `dragon_jar_keeps_its_dragon_frieze_in_one_fragment` in tests/fidelity.rs).
    let cases = [
        ("polyhaven-tea-set-01/tea_set_01_1k.gltf", None),
        (
            "polyhaven-tea-set-01/tea_set_01_1k.gltf",
            Some("tea_set_01_cup_small_01"),
        ),
        (
            "polyhaven-tea-set-01/tea_set_01_1k.gltf",
            Some("tea_set_01_sugar_cup_01"),
        ),
        ("malopolska-vessel-potpourri/vessel_for_potpourri.glb", None),
        ("rl-evo-bowl/evo_bowl.gltf", None),
    ];
    for (file, object) in cases {
        let Some(model) = shared(file) else {
            return;
        };
        let dir = temp_dir("scan-no-regression");
        let mut args = vec!["-q"];
        if let Some(o) = object {
            args.extend(["--object", o]);
        }
        let (fidelity, _) = unroll(&model, &dir, &args);
        args.extend(["--segment", "paper"]);
        let (paper, _) = unroll(&model, &dir, &args);
        let flipped = |r: &Value| r["distortion"]["whole"]["flipped"].as_u64().unwrap();
        eprintln!(
            "{file} {object:?}: L2 fidelity {:.4} ({} fragments, {} flipped), paper {:.4} ({}, {})",
            l2(&fidelity),
            fidelity["segments"].as_array().unwrap().len(),
            flipped(&fidelity),
            l2(&paper),
            paper["segments"].as_array().unwrap().len(),
            flipped(&paper),
        );
        assert!(
            l2(&fidelity) <= l2(&paper) + 1e-4,
            "{file} {object:?}: {} against {}",
            l2(&fidelity),
            l2(&paper)
        );
        assert!(flipped(&fidelity) <= flipped(&paper), "{file} {object:?}");
    }
}

/// The symmetry residual is the body's: the potpourri vessel and the teapot, whose handles are
/// found and left out, are no longer "not rotationally symmetric" (before: 14.9 % and 11.5 %,
/// the whole models' figures, still in `symmetry_residual_with_handles`).
#[test]
fn potpourri_and_teapot_are_symmetric_once_their_handles_are_out() {
    for (rel, was) in [
        (
            "malopolska-vessel-potpourri/vessel_for_potpourri.glb",
            0.1495,
        ),
        ("polyhaven-tea-set-01/tea_set_01_1k.gltf", 0.1150),
    ] {
        let Some(model) = shared(rel) else {
            return;
        };
        let dir = temp_dir("scan-body-symmetry");
        // The teapot alone (the default adds its lid to the axis fit).
        let extra: &[&str] = if rel.contains("tea_set") {
            &["--object", "tea_set_01_teapot_01"]
        } else {
            &[]
        };
        let (r, stderr) = unroll(&model, &dir, extra);
        let body = r["symmetry_residual"].as_f64().unwrap();
        let whole = r["symmetry_residual_with_handles"].as_f64().unwrap();
        eprintln!("{rel}: residual of the body {body:.4}, with the handles {whole:.4}");
        assert!((whole - was).abs() < 0.002, "{rel}: {whole}");
        assert!(body < 0.05, "{rel}: {body}");
        assert!(
            !stderr.contains("rotationally symmetric"),
            "{rel}: {stderr}"
        );
    }
}

/// The bowl as an OBJ (collision mesh; metres, though its header says centimetres) carries no
/// unit: 0.061 units tall, it is guessed to be in metres, and drawn at the glTF's size.
#[test]
fn the_bowls_obj_is_guessed_in_metres_and_drawn_as_its_gltf() {
    let (Some(obj), Some(gltf)) = (
        shared("rl-evo-bowl/evo_bowl_col.obj"),
        shared("rl-evo-bowl/evo_bowl.gltf"),
    ) else {
        return;
    };
    let dir = temp_dir("scan-bowl-units");
    let (from_obj, stderr) = unroll(&obj, &dir.join("obj"), &[]);
    let (from_gltf, _) = unroll(&gltf, &dir.join("gltf"), &["-q"]);
    assert_eq!(from_obj["units"], "m");
    assert_eq!(from_obj["units_source"], "guessed");
    assert_eq!(from_gltf["units_source"], "format");
    assert!(
        stderr.contains("units: metres, guessed from the height 0.0613"),
        "{stderr}"
    );
    let top = |r: &Value| {
        r["segments"].as_array().unwrap().last().unwrap()["top"]
            .as_f64()
            .unwrap()
    };
    for k in ["rim_diameter", "max_diameter"] {
        let (a, b) = (
            from_obj[k].as_f64().unwrap(),
            from_gltf[k].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 0.01 * b, "{k}: {a} vs {b}");
    }
    assert!((top(&from_obj) - top(&from_gltf)).abs() < 0.01 * top(&from_gltf));
}

#[test]
fn the_tea_sets_plates_and_saucers_nest_their_rings() {
    let Some(model) = shared("polyhaven-tea-set-01/tea_set_01_1k.gltf") else {
        return;
    };
    let dir = temp_dir("scan-tea-plates");
    let out = dir.join("each");
    let run = potroll(&[
        "unroll",
        model.to_str().unwrap(),
        "--each-vessel",
        "-q",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // Stacked in one column the rollouts were 2.2 (round plate and saucers) and 5.1 (square
    // plate) times the widest diameter tall; nested, a ring's hole holds the one inside.
    for (vessel, most) in [
        ("tea_set_01_plate_large_circular_03", 1.5),
        ("tea_set_01_saucer_circular_03", 1.8),
        ("tea_set_01_saucer_circular_04", 1.8),
        ("tea_set_01_plate_large_square_01", 4.5),
    ] {
        let json = std::fs::read(out.join(vessel).join("tea_set_01_1k.potroll.json")).unwrap();
        let r: Value = serde_json::from_slice(&json).unwrap();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for f in r["layout"]["fragments"].as_array().unwrap() {
            lo = lo.min(f["min_mm"][1].as_f64().unwrap());
            hi = hi.max(f["max_mm"][1].as_f64().unwrap());
        }
        let diameter_mm = 1000.0 * r["max_diameter"].as_f64().unwrap();
        eprintln!(
            "{vessel}: rollout {:.0} mm tall, {:.2} × max ø {diameter_mm:.0} mm",
            hi - lo,
            (hi - lo) / diameter_mm
        );
        assert!(hi - lo <= most * diameter_mm, "{vessel}: {} mm", hi - lo);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
