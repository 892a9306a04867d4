//! The fidelity segmentation (the default) and the paper's rule (`--segment paper`): the
//! paper's cuts exactly as they were before the fidelity mode, and the fidelity mode's targets
//! on synthetic pots whose ink is known exactly (the figures of `examples/fidelity.rs`).

mod common;

use common::{potroll_ok, root, shared, temp_dir};
use glam::DVec3;
use potroll::mesh::pots::{
    Build, Pot, all_over_vase, banded_vase, depth_in_ink, friezes_whole_and_apart, stemmed_krater,
};
use potroll::params::{Params, SegmentMode};
use potroll::pipeline::{prepare, segment, unroll_all};
use serde_json::Value;
use std::path::Path;

/// Runs `potroll unroll MODEL -o DIR -q EXTRA…` and returns the report.
fn report(model: &Path, dir: &Path, extra: &[&str]) -> Value {
    serde_json::from_str(&report_text(model, dir, extra)).unwrap()
}

/// [`report`]'s text.
fn report_text(model: &Path, dir: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "unroll",
        model.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "-q",
        "--no-linework",
    ];
    args.extend_from_slice(extra);
    potroll_ok(&args, &model.display().to_string());
    let json = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "json"))
        .expect("a JSON report");
    std::fs::read_to_string(json).unwrap()
}

/// The numbers of the report's array `key` as written (serde_json writes the shortest text
/// that reads back as the same f64, as Rust's `Display` does, so equal texts are equal bits;
/// reading them back with serde_json's default parser may be an ulp off).
fn numbers_as_written(text: &str, key: &str) -> Vec<String> {
    let start = text.find(&format!("\"{key}\":")).expect(key) + key.len() + 3;
    let open = start + text[start..].find('[').unwrap() + 1;
    let close = open + text[open..].find(']').unwrap();
    text[open..close]
        .split(',')
        .map(|t| t.trim().to_string())
        .filter(|t| !t.is_empty())
        .collect()
}

fn heights(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_f64().or_else(|| c["height"].as_f64()).unwrap())
        .collect()
}

/// The raw and final cuts the paper's rule gave before the fidelity mode existed (potroll at
/// 3730496, default options), bit for bit.
const PAPER: [(&str, &[f64], &[f64]); 4] = [
    (
        "vase",
        &[
            13.973872188152804,
            40.158894984042064,
            62.00690473688353,
            102.01480595882717,
            127.94973641655574,
            155.95184707759273,
        ],
        &[40.158894984042064, 127.94973641655574],
    ),
    (
        "bowl",
        &[
            9.946672402082875,
            22.058426427878114,
            31.99941339058387,
            49.95621297052966,
        ],
        &[22.058426427878114],
    ),
    (
        "beaker",
        &[
            12.055260578663052,
            41.86997753639286,
            62.05913244276376,
            97.9831635860703,
        ],
        &[62.05913244276376],
    ),
    (
        "cone",
        &[
            15.025248890283523,
            49.90120076175895,
            71.87164298742125,
            105.07670070595972,
        ],
        &[49.90120076175895],
    ),
];

#[test]
fn segment_paper_gives_the_papers_cuts_exactly_as_before() {
    for (name, raw, cuts) in PAPER {
        let dir = temp_dir(&format!("paper-{name}"));
        let model = root().join(format!("samples/{name}.obj"));
        let text = report_text(&model, &dir, &["--segment", "paper"]);
        let r: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(r["segment_mode"], "paper");
        assert!(r.get("relaxed").is_none());
        let written = |v: &[f64]| v.iter().map(|c| format!("{c}")).collect::<Vec<_>>();
        assert_eq!(
            numbers_as_written(&text, "raw_cuts"),
            written(raw),
            "{name}"
        );
        let got = heights(&r, "cuts");
        assert_eq!(got.len(), cuts.len(), "{name}");
        for (g, w) in got.iter().zip(cuts) {
            assert!((g - w).abs() <= 1e-12 * w.abs(), "{name}: {g} vs {w}");
        }
        // The final cuts are raw cuts: the same bits.
        for w in written(cuts) {
            assert!(
                numbers_as_written(&text, "raw_cuts").contains(&w),
                "{name}: {w}"
            );
        }
    }
    let Some(dragon) = shared("cma-jar-dragon-1986-85/dragon.glb") else {
        return;
    };
    let dir = temp_dir("paper-dragon");
    let text = report_text(&dragon, &dir, &["--segment", "paper"]);
    let raw = numbers_as_written(&text, "raw_cuts");
    assert_eq!(raw.len(), 8);
    for c in [
        "0.13269185561016061",
        "0.1748902936231113",
        "0.3440476304244109",
    ] {
        assert!(raw.contains(&c.to_string()), "{c} not in {raw:?}");
    }
    let r: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(heights(&r, "cuts").len(), 3);
}

#[test]
fn fidelity_is_the_default_and_reports_the_curve_at_each_cut() {
    let dir = temp_dir("fidelity-vase");
    let r = report(&root().join("samples/vase.obj"), &dir, &[]);
    assert_eq!(r["segment_mode"], "fidelity");
    assert_eq!(r["relaxed"], "none");
    let cuts = r["cuts"].as_array().unwrap();
    assert!(cuts.len() >= 2);
    // Every cut in plain clay: the curve is 0 there; the paper's are at ε.
    for c in cuts {
        assert!(c["curve_value"].as_f64().unwrap() < 0.01, "{c}");
    }
    let frags = r["distortion"]["fragments"].as_array().unwrap();
    assert_eq!(frags.len(), cuts.len() + 1);
    for f in frags {
        assert_eq!(f["flipped"], 0);
        assert!(f["l2"].as_f64().unwrap() < 1.005, "{f}");
    }
    assert!(r["distortion"]["whole"]["l2"].as_f64().unwrap() < 1.001);
    let paper = report(
        &root().join("samples/vase.obj"),
        &temp_dir("fidelity-vase-paper"),
        &["--segment", "paper"],
    );
    for c in paper["cuts"].as_array().unwrap() {
        assert!(
            (c["curve_value"].as_f64().unwrap() - paper["threshold"].as_f64().unwrap()).abs()
                < 0.01
        );
    }
}

/// What one mode does to one synthetic pot: whole L2, L∞, flipped, the deepest cut into ink
/// (mm), and whether every frieze is whole and every two neighbours apart.
fn figures(pot: &Pot, b: &Build, mode: SegmentMode) -> (f64, f64, usize, f64, (bool, bool)) {
    let loaded = potroll::io::Loaded {
        mesh: pot.mesh(b),
        ..Default::default()
    };
    let params = Params {
        segment: mode,
        ..Params::default()
    };
    let prep = prepare(pot.name, loaded, &params).unwrap();
    let seg = segment(&prep, &params).unwrap();
    let un = unroll_all(&prep, &seg, &params);
    let axis = glam::DMat3::from_axis_angle(DVec3::X, b.tilt) * DVec3::Z;
    let cuts: Vec<f64> = if prep.axis.direction.dot(axis) < 0.0 {
        seg.cuts.iter().rev().map(|c| prep.height - c).collect()
    } else {
        seg.cuts.clone()
    };
    let depth = cuts
        .iter()
        .map(|&c| depth_in_ink(c, &pot.ink))
        .fold(0.0, f64::max);
    let d = un.distortion;
    (
        d.l2,
        d.linf,
        d.flipped,
        depth,
        friezes_whole_and_apart(&cuts, &pot.ink),
    )
}

fn build() -> Build {
    Build {
        rings: 320,
        around: 150,
        ..Build::default()
    }
}

#[test]
fn banded_pots_keep_every_frieze_whole_and_apart_within_the_bound() {
    let pot = banded_vase();
    let b = build();
    let variants = [
        ("clean", b),
        (
            "tilted, offset",
            Build {
                tilt: 0.35,
                offset: DVec3::new(40.0, -25.0, 60.0),
                ..b
            },
        ),
        ("noisy", Build { noise: 0.15, ..b }),
        ("irregular", Build { jitter: 0.4, ..b }),
        (
            "all of these",
            Build {
                tilt: 0.35,
                offset: DVec3::new(40.0, -25.0, 60.0),
                noise: 0.15,
                jitter: 0.4,
                seed: 7,
                ..b
            },
        ),
    ];
    for (name, b) in variants {
        let (l2, _, flipped, depth, (whole, apart)) = figures(&pot, &b, SegmentMode::Fidelity);
        eprintln!("banded vase, {name}: L2 {l2:.4}, {flipped} flipped, depth {depth:.2} mm");
        assert!(l2 <= 1.005, "{name}: L2 {l2}");
        assert_eq!(flipped, 0, "{name}");
        assert!(depth <= 1.5, "{name}: a cut {depth} mm into ink");
        assert!(whole && apart, "{name}: whole {whole}, apart {apart}");
    }
    // The paper's rule drops the thin dotted frieze (its crossings cluster within
    // --min-band): it shares a fragment with a neighbour.
    let (_, _, _, _, (_, apart)) = figures(&pot, &b, SegmentMode::Paper);
    assert!(!apart);
}

#[test]
fn a_pot_painted_all_over_on_a_curved_profile_is_cut_within_the_bound() {
    let pot = all_over_vase();
    let (l2, linf, flipped, _, _) = figures(&pot, &build(), SegmentMode::Fidelity);
    eprintln!("painted all over: L2 {l2:.4}, L∞ {linf:.3}");
    assert!(
        l2 <= 1.01 && linf <= 1.5 && flipped == 0,
        "{l2} {linf} {flipped}"
    );
    let (paper, ..) = figures(&pot, &build(), SegmentMode::Paper);
    assert!(paper > 1.02, "{paper}");
}

#[test]
fn a_stemmed_krater_never_folds() {
    let pot = stemmed_krater();
    let (l2, _, flipped, depth, (whole, apart)) = figures(&pot, &build(), SegmentMode::Fidelity);
    eprintln!("stemmed krater: L2 {l2:.4}");
    assert_eq!(flipped, 0);
    assert!(
        l2 <= 1.005 && depth <= 1.5 && whole && apart,
        "{l2} {depth}"
    );
    // The paper's rule puts the stem and the bowl's underside on one frustum, which folds.
    let (_, _, paper_flipped, ..) = figures(&pot, &build(), SegmentMode::Paper);
    assert!(paper_flipped > 1000, "{paper_flipped}");
}

#[test]
fn dragon_jar_keeps_its_dragon_frieze_in_one_fragment() {
    let Some(model) = shared("cma-jar-dragon-1986-85/dragon.glb") else {
        return;
    };
    let dir = temp_dir("fidelity-dragon");
    let r = report(&model, &dir, &[]);
    let cuts = heights(&r, "cuts");
    let l2 = r["distortion"]["whole"]["l2"].as_f64().unwrap();
    eprintln!("dragon jar: cuts {cuts:?}, L2 {l2:.4}");
    // The dragons and their clouds span about 0.145–0.345 m.
    assert!(!cuts.iter().any(|&c| c > 0.15 && c < 0.34), "{cuts:?}");
    assert_eq!(r["distortion"]["whole"]["flipped"], 0);
    // The frieze's band turns 48°: developed by arc length (1.006; 1.014 on its best frustum).
    assert!(l2 <= 1.01, "L2 {l2}");
}
