//! The fidelity segmentation against the paper's rule, on synthetic pots whose ink is known
//! exactly and on the shared scans when present: `cargo run --release --example fidelity`.
//! Prints, per pot and mode, the whole rollout's L2 and L∞ stretch, the largest fragment L2,
//! the flipped triangles, the fragments, the deepest cut into a frieze's ink (mm) and whether
//! every frieze is whole and every two neighbouring ones apart.
use glam::DVec3;
use potroll::mesh::pots::{
    Build, Pot, all_over_vase, banded_vase, depth_in_ink, friezes_whole_and_apart, stemmed_krater,
};
use potroll::params::{Params, SegmentMode};
use potroll::pipeline::{Prepared, prepare, segment, unroll_all};
use std::path::Path;

/// One run's figures.
struct Row {
    l2: f64,
    linf: f64,
    worst: f64,
    flipped: usize,
    fragments: usize,
    depth: Option<f64>,
    whole_apart: Option<(bool, bool)>,
    relaxed: String,
    /// The cuts and the curve's value there.
    cuts: Vec<(f64, f64)>,
}

fn run(prep: &Prepared, mode: SegmentMode, ink: Option<(&[(f64, f64)], bool)>) -> Row {
    let ink = ink.filter(|(ink, _)| !ink.is_empty());
    let params = Params {
        segment: mode,
        ..Params::default()
    };
    let seg = segment(prep, &params).expect("segment");
    let un = unroll_all(prep, &seg, &params);
    // Heights on the pot: the estimated axis may point the other way.
    let cuts: Vec<f64> = match ink {
        Some((_, true)) => seg.cuts.iter().rev().map(|c| prep.height - c).collect(),
        _ => seg.cuts.clone(),
    };
    let worst = un
        .fragments
        .iter()
        .map(|f| f.distortion.l2)
        .fold(0.0, f64::max);
    Row {
        l2: un.distortion.l2,
        linf: un.distortion.linf,
        worst,
        flipped: un.distortion.flipped,
        fragments: un.fragments.len(),
        depth: ink.map(|(ink, _)| {
            cuts.iter()
                .map(|&c| depth_in_ink(c, ink))
                .fold(0.0, f64::max)
        }),
        whole_apart: ink.map(|(ink, _)| friezes_whole_and_apart(&cuts, ink)),
        relaxed: seg
            .relaxed
            .map_or("–".into(), |r| format!("{r:?}").to_lowercase()),
        cuts: cuts
            .iter()
            .zip(&seg.cuts)
            .map(|(&c, &h)| {
                (
                    c,
                    potroll::segment::fidelity::choose::curve_at(prep.curves(seg.mode).1, h),
                )
            })
            .collect(),
    }
}

fn print(name: &str, mode: &str, r: &Row) {
    let yn = |b: bool| if b { "yes" } else { "NO" };
    println!(
        "| {name} | {mode} | {:.4} | {:.3} | {:.4} | {} | {} | {} | {} | {} | {} | {} |",
        r.l2,
        r.linf,
        r.worst,
        r.flipped,
        r.fragments,
        r.depth
            .map_or_else(|| "–".to_string(), |d| format!("{d:.2}")),
        r.whole_apart.map_or("–", |(w, _)| yn(w)),
        r.whole_apart.map_or("–", |(_, a)| yn(a)),
        r.relaxed,
        r.cuts
            .iter()
            .map(|(c, g)| format!("{c:.4} ({g:.2})"))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

fn synthetic(pot: &Pot, variant: &str, b: &Build) {
    let mesh = pot.mesh(b);
    let loaded = potroll::io::Loaded {
        mesh,
        ..Default::default()
    };
    let prep = prepare(pot.name, loaded, &Params::default()).expect("prepare");
    // The pot's true axis after the tilt.
    let axis = glam::DMat3::from_axis_angle(DVec3::X, b.tilt) * DVec3::Z;
    let flipped = prep.axis.direction.dot(axis) < 0.0;
    let name = format!(
        "{} ({variant}, {} triangles)",
        pot.name,
        prep.mesh.triangles.len()
    );
    for (mode, label) in [
        (SegmentMode::Fidelity, "fidelity"),
        (SegmentMode::Paper, "paper"),
    ] {
        let r = run(&prep, mode, Some((&pot.ink, flipped)));
        print(&name, label, &r);
    }
}

fn main() {
    println!(
        "| pot | mode | L2 | L∞ | worst fragment L2 | flipped | fragments | deepest cut into ink, mm | friezes whole | neighbours apart | relaxed | cuts (curve there) |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---|---|---|---|");
    let plain = Build {
        rings: 320,
        around: 150,
        ..Build::default()
    };
    let banded = banded_vase();
    synthetic(&banded, "clean", &plain);
    synthetic(
        &banded,
        "tilted, offset",
        &Build {
            tilt: 0.35,
            offset: DVec3::new(40.0, -25.0, 60.0),
            ..plain
        },
    );
    synthetic(
        &banded,
        "noisy 0.15 mm",
        &Build {
            noise: 0.15,
            ..plain
        },
    );
    synthetic(
        &banded,
        "irregular triangles",
        &Build {
            jitter: 0.4,
            ..plain
        },
    );
    synthetic(
        &banded,
        "all of these",
        &Build {
            tilt: 0.35,
            offset: DVec3::new(40.0, -25.0, 60.0),
            noise: 0.15,
            jitter: 0.4,
            seed: 7,
            ..plain
        },
    );
    let all = all_over_vase();
    synthetic(&all, "clean", &plain);
    synthetic(
        &all,
        "noisy, irregular",
        &Build {
            noise: 0.1,
            jitter: 0.4,
            ..plain
        },
    );
    synthetic(&stemmed_krater(), "clean", &plain);
    synthetic(
        &stemmed_krater(),
        "tilted, irregular",
        &Build {
            tilt: 0.2,
            jitter: 0.4,
            ..plain
        },
    );
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let scans = [
        ("dragon jar", "cma-jar-dragon-1986-85/dragon.glb", None),
        (
            "potpourri vessel",
            "malopolska-vessel-potpourri/vessel_for_potpourri.glb",
            None,
        ),
        (
            "tea set: cup",
            "polyhaven-tea-set-01/tea_set_01_1k.gltf",
            Some("tea_set_01_cup_small_01"),
        ),
        (
            "tea set: sugar cup",
            "polyhaven-tea-set-01/tea_set_01_1k.gltf",
            Some("tea_set_01_sugar_cup_01"),
        ),
        (
            "tea set: teapot",
            "polyhaven-tea-set-01/tea_set_01_1k.gltf",
            Some("tea_set_01_teapot_01"),
        ),
    ];
    for (name, rel, object) in scans {
        let path = shared.join(rel);
        if !path.exists() {
            eprintln!("skipped {name}: {} is not present", path.display());
            continue;
        }
        let (loaded, objects) = potroll::io::load_model_objects(&path).expect("load");
        let (loaded, _) = potroll::io::select_objects(
            loaded,
            &objects,
            &object.map(|o| vec![o.to_string()]).unwrap_or_default(),
            &path,
        )
        .expect("object");
        let prep = prepare(&path, loaded, &Params::default()).expect("prepare");
        for (mode, label) in [
            (SegmentMode::Fidelity, "fidelity"),
            (SegmentMode::Paper, "paper"),
        ] {
            print(name, label, &run(&prep, mode, None));
        }
    }
}
