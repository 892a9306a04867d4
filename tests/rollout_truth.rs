//! The rollout is true to the wall it stands for (issue 22): the side views of the cuts for
//! fidelity see only the wall being unrolled (a hole in the scan adds nothing), and every
//! fragment's outline is covered by the surface it bounds, to within a pixel of the bake.

use glam::{DVec2, DVec3};
use potroll::develop::outline::Outline;
use potroll::io::Loaded;
use potroll::mesh::Mesh;
use potroll::mesh::synth::{PotSpec, SampleKind, SplitMix, revolve, sample, sample_spec};
use potroll::params::{Params, SegmentMode};
use potroll::pipeline::{Prepared, bake_all, prepare, segment, unroll_all};

fn prepared(mesh: Mesh, params: &Params) -> Prepared {
    prepare(
        "synthetic",
        Loaded {
            mesh,
            warnings: vec![],
            units: None,
            sources: vec![],
            ..Default::default()
        },
        params,
    )
    .expect("prepare")
}

/// The sample vase with a wall 3 mm thick, as a scan has it: an inner wall (the profile 3 mm
/// nearer the axis, from a 3 mm floor up to the mouth, facing the axis) of dark, unpainted
/// clay, as the inside of a scanned pot comes out.
fn thick_vase() -> Mesh {
    let (outer, _) = sample(SampleKind::Vase);
    let (spec, _, _) = sample_spec(SampleKind::Vase);
    let profile: Vec<DVec2> = spec
        .profile
        .iter()
        .map(|p| DVec2::new(p.x.max(3.0), p.y - 3.0))
        .collect();
    let mut inner = revolve(
        &PotSpec {
            profile,
            base: false,
            texture_size: (4, 4),
            ..spec
        },
        &|_, _| [45, 35, 30],
    );
    for t in &mut inner.triangles {
        t.swap(1, 2);
    }
    Mesh::join(&[&outer, &inner])
}

/// `mesh` without half the triangles (chosen at random) whose centroid lies in heights `h` and
/// azimuths `phi` (radians, about +z from +x): a ragged hole through the wall, both its faces,
/// as a scan leaves where the scanner saw too little.
fn with_hole(mesh: &Mesh, h: (f64, f64), phi: (f64, f64)) -> Mesh {
    mesh.filter_triangles(|t| {
        if SplitMix(t as u64).next_u64().is_multiple_of(2) {
            return true;
        }
        let c = mesh.triangles[t]
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .sum::<DVec3>()
            / 3.0;
        let a = c.y.atan2(c.x);
        !((h.0..h.1).contains(&c.z) && (phi.0..phi.1).contains(&a))
    })
}

/// The largest value of the curve `mode` reads at heights within `h`.
fn curve_max(prep: &Prepared, mode: SegmentMode, h: (f64, f64)) -> f64 {
    let curve = prep.curves(mode).1;
    curve
        .heights
        .iter()
        .zip(&curve.values)
        .filter(|(z, _)| (h.0..=h.1).contains(*z))
        .map(|(_, v)| *v)
        .fold(0.0, f64::max)
}

/// A ragged hole in the plain clay between the lozenges and the checkers (h 112–122 mm, a
/// sixth of the way round, facing the 0° view) lets that view see the far wall's dark inside.
/// The cuts for fidelity see only the wall being unrolled: the curve there stays that of plain
/// clay and the cuts are those of the whole pot. The paper's rule renders every face, as the
/// paper does, so its curve shows the hole (and its cuts are those it always made).
#[test]
fn a_hole_in_the_wall_adds_no_gradient_and_no_cut_for_fidelity() {
    let whole = thick_vase();
    let holed = with_hole(&whole, (112.0, 122.0), (-0.5, 0.5));
    assert!(holed.triangles.len() < whole.triangles.len());
    let plain = (108.0, 126.0);
    let params = Params::default();
    assert_eq!(params.segment, SegmentMode::Fidelity);
    let (a, b) = (
        prepared(whole.clone(), &params),
        prepared(holed.clone(), &params),
    );
    let (sa, sb) = (segment(&a, &params).unwrap(), segment(&b, &params).unwrap());
    let fidelity = SegmentMode::Fidelity;
    let (ca, cb) = (
        curve_max(&a, fidelity, plain),
        curve_max(&b, fidelity, plain),
    );
    eprintln!(
        "fidelity: curve over the plain zone {ca:.4} whole, {cb:.4} holed; \
         cuts whole {:?}, holed {:?}",
        sa.cuts, sb.cuts
    );
    assert!(
        cb <= ca + 0.01,
        "the hole raises the curve over the plain zone from {ca:.4} to {cb:.4}"
    );
    assert_eq!(
        sa.cuts.len(),
        sb.cuts.len(),
        "{:?} vs {:?}",
        sa.cuts,
        sb.cuts
    );
    for (x, y) in sa.cuts.iter().zip(&sb.cuts) {
        assert!((x - y).abs() < 0.5, "{:?} vs {:?}", sa.cuts, sb.cuts);
    }
    // The paper's views see through the hole (its curve is the one it always read).
    let paper = SegmentMode::Paper;
    let (pa, pb) = (curve_max(&a, paper, plain), curve_max(&b, paper, plain));
    eprintln!("paper: curve over the plain zone {pa:.4} whole, {pb:.4} holed");
    assert!(
        pb > pa + 0.05,
        "the paper's views see the hole: {pa:.4} → {pb:.4}"
    );
}

/// How far `p` lies inside `outline` (model units; negative outside).
fn depth_inside(outline: &Outline, p: DVec2) -> f64 {
    match *outline {
        Outline::Rect { min, max } => (p.x - min.x)
            .min(max.x - p.x)
            .min(p.y - min.y)
            .min(max.y - p.y),
        Outline::Sector {
            apex,
            rho_min,
            rho_max,
            theta,
            apex_above,
        } => {
            let d = p - apex;
            let rho = d.length();
            // ψ' from the vertical through the apex, toward +X.
            let psi = if apex_above {
                d.x.atan2(-d.y)
            } else {
                d.x.atan2(d.y)
            };
            let margin = 0.5 * theta - psi.abs();
            let side = if margin >= std::f64::consts::FRAC_PI_2 {
                f64::INFINITY
            } else {
                rho * margin.sin()
            };
            (rho - rho_min).min(rho_max - rho).min(side)
        }
    }
}

/// Every sample pot in both segmentations: every bake pixel whose centre lies inside its
/// fragment's outline by more than a pixel is painted (covered by the developed surface).
#[test]
fn every_outline_is_covered_by_its_surface() {
    let px = 0.1;
    let mut failures = Vec::new();
    for kind in SampleKind::ALL {
        for mode in [SegmentMode::Fidelity, SegmentMode::Paper] {
            let params = Params {
                segment: mode,
                ..Params::default()
            };
            let prep = prepared(sample(kind).0, &params);
            let seg = segment(&prep, &params).unwrap();
            let unrolled = unroll_all(&prep, &seg, &params);
            for (f, b) in unrolled.fragments.iter().zip(bake_all(&unrolled, px)) {
                let (mut inside, mut bare, mut deepest) = (0usize, 0usize, 0.0f64);
                for row in 0..b.height {
                    for col in 0..b.width {
                        let depth = depth_inside(&f.outline, b.pixel_centre(col, row));
                        if depth <= px {
                            continue;
                        }
                        inside += 1;
                        if b.pixel(col, row).is_some_and(|p| p[3] == 0) {
                            bare += 1;
                            deepest = deepest.max(depth);
                        }
                    }
                }
                eprintln!(
                    "{kind:?} {mode:?} fragment {}: {bare} of {inside} pixels inside the \
                     outline bare, the deepest {deepest:.3} mm in",
                    f.index
                );
                assert!(inside > 0);
                if bare > 0 {
                    failures.push(format!(
                        "{kind:?} {mode:?} fragment {}: {bare} bare pixels, {deepest:.3} mm deep",
                        f.index
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
