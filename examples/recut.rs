//! The re-cut alone (`segment` + `unroll_all_with`, what the TUI redoes after an ε change) on
//! the sample vase scaled to about N triangles, repeated for a profiler:
//! `cargo run --release --example recut -- [N] [RUNS] [angles]` (default 101,200 triangles,
//! 40 runs, without the corner-angle error). Prints the CPU time (all threads) and wall time
//! per re-cut, and a checksum of the output (fragment count, triangles, L2) to compare builds.
use potroll::bench::cpu_ns;
use potroll::params::Params;
use potroll::synth;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let target: f64 = args
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(101_200.0);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(40);
    let angles = args.next().is_some_and(|a| a == "angles");
    let params = Params::default();
    let loaded = synth::scaled_vase(target);
    let prep = potroll::pipeline::prepare("vase", loaded, &params).expect("prepare");
    let (c0, w0) = (cpu_ns(), Instant::now());
    let mut last = None;
    for _ in 0..runs {
        let seg = potroll::pipeline::segment(&prep, &params).expect("segment");
        let un = potroll::pipeline::unroll_all_with(&prep, &seg, &params, angles);
        last = Some((seg, un));
    }
    let (cpu, wall) = (cpu_ns() - c0, w0.elapsed());
    println!(
        "{} triangles, wall {}: re-cut{} {:.2} ms CPU, {:.2} ms wall (mean of {runs})",
        prep.mesh.triangles.len(),
        prep.wall.triangles.len(),
        if angles { "" } else { " L2" },
        cpu as f64 / (runs as f64 * 1e6),
        wall.as_secs_f64() * 1e3 / runs as f64
    );
    if let Some((seg, un)) = last {
        let tris: usize = un.fragments.iter().map(|f| f.mesh.triangles.len()).sum();
        let verts: usize = un.fragments.iter().map(|f| f.mesh.positions.len()).sum();
        println!(
            "cuts {:?}, fragments {}, triangles {tris}, vertices {verts}, L2 {:.17}, Linf {:.17}, area {:.17}",
            seg.cuts,
            un.fragments.len(),
            un.distortion.l2,
            un.distortion.linf,
            un.distortion.area_error
        );
    }
}
