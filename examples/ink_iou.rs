//! The line art's ink against the truth on generated scans: `cargo run --release --example
//! ink_iou [SEEDS]` prints, for each pot and look (clean, moderate, deep shadow; SEEDS seeds
//! each, default 3), the intersection over union of the traced and the true ink (edges
//! excluded, `potroll::pipeline::inkcheck`) and the traced and true loop counts. With
//! `INK_PICTURES=1` each fragment's comparison is written to `/tmp/ink-POT-LOOK-SEED-K.png`
//! (both black, traced only red, true only blue, left out grey).

use potroll::mesh::scanlook::{ScanLook, ScanPot, scan_pot};
use potroll::pipeline::inkcheck::ink_check;

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    println!("| pot | look | seed | IoU | loops | true loops | missed fragments | inks |");
    println!("|---|---|---:|---:|---:|---:|---:|---|");
    for pot in ScanPot::ALL {
        for name in ScanLook::NAMES {
            let n = if name == "clean" { 1 } else { seeds };
            let first: u64 = std::env::var("SEED0")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(1);
            for seed in first..first + n {
                let Some(look) = ScanLook::by_name(name, seed) else {
                    continue;
                };
                let (mesh, mask) = scan_pot(pot, &look);
                let pictures = std::env::var_os("INK_PICTURES").is_some();
                let params = pot.params();
                match ink_check(mesh, &mask, &params, pictures) {
                    Ok(c) => {
                        for (k, (w, h, rgba)) in c.pictures.iter().enumerate() {
                            let path = format!(
                                "/tmp/ink-{}-{}-{seed}-{k}.png",
                                pot.name(),
                                name.replace(' ', "-")
                            );
                            if let Some(img) = image::RgbaImage::from_raw(*w, *h, rgba.clone()) {
                                let _ = img.save(&path);
                            }
                        }
                        println!(
                            "| {} | {name} | {seed} | {:.4} | {} | {} | {} | {} |",
                            pot.name(),
                            c.score.iou(),
                            c.loops,
                            c.true_loops,
                            c.missed_fragments,
                            c.inks.iter().cloned().collect::<Vec<_>>().join(", ")
                        );
                    }
                    Err(e) => println!("| {} | {name} | {seed} | error: {e} | | | | |", pot.name()),
                }
            }
        }
    }
}
