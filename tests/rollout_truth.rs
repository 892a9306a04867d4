//! The rollout is true to the wall it stands for (issue 22): every fragment's outline is
//! covered by the surface it bounds, to within a pixel of the bake.

use glam::DVec2;
use potroll::develop::outline::Outline;
use potroll::io::Loaded;
use potroll::mesh::Mesh;
use potroll::mesh::synth::{SampleKind, sample};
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
