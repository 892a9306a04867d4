//! The line art against the true ink on generated scans (`potroll::mesh::scanlook`): the
//! lamp's shadow side, occlusion at foot and lip, stains, worn glaze, specks of temper,
//! mottled clay, grain and blur, each seeded; dark paint, three colours, and white slip on
//! dark clay. `examples/ink_iou` prints the table.

use potroll::mesh::scanlook::{ScanLook, ScanPot, scan_pot};
use potroll::params::Params;
use potroll::pipeline::inkcheck::ink_check;

#[test]
fn the_ink_of_generated_scans_matches_the_truth() {
    for pot in ScanPot::ALL {
        let looks: [(&str, ScanLook, f64); 3] = [
            ("clean", ScanLook::default(), 0.999),
            ("moderate", ScanLook::moderate(7), 0.97),
            ("deep shadow", ScanLook::deep_shadow(7), 0.97),
        ];
        for (name, look, least) in looks {
            let (mesh, mask) = scan_pot(pot, &look);
            let params = pot.params();
            let c = ink_check(mesh, &mask, &params, false).expect("pipeline");
            let iou = c.score.iou();
            eprintln!(
                "{} {name}: IoU {iou:.4}, {} loops ({} true)",
                pot.name(),
                c.loops,
                c.true_loops
            );
            assert!(iou >= least, "{} {name}: IoU {iou}", pot.name());
            assert!(
                c.loops <= 2 * c.true_loops,
                "{} {name}: {} loops for {} true",
                pot.name(),
                c.loops,
                c.true_loops
            );
            assert_eq!(c.missed_fragments, 0, "{} {name}", pot.name());
            assert!(c.score.compared > 1_000_000, "{}", c.score.compared);
            // The polychrome pot's red and green are inks of their own, outlined.
            if pot == ScanPot::Polychrome {
                for ink in ["colour red", "colour green"] {
                    assert!(c.inks.contains(ink), "{name}: {:?}", c.inks);
                }
            } else if pot != ScanPot::Slip {
                // One dark paint: no second colour (the slip, worn toward the clay, may
                // show one).
                assert!(
                    !c.inks.iter().any(|i| i.starts_with("colour")),
                    "{:?}",
                    c.inks
                );
            }
        }
    }
}

/// The check can fail: a threshold given for the lit side takes the deep shadow side for ink.
#[test]
fn a_fixed_threshold_takes_the_shadow_for_ink() {
    let (mesh, mask) = scan_pot(ScanPot::Friezes, &ScanLook::deep_shadow(7));
    let params = Params {
        ink_threshold: Some(0.45),
        ..Params::default()
    };
    let c = ink_check(mesh, &mask, &params, false).expect("pipeline");
    assert!(c.score.iou() < 0.9, "{}", c.score.iou());
}
