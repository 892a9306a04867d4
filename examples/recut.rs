//! The re-cut alone (`segment` + `unroll_all_with`, what the TUI redoes after an ε change) on
//! the sample vase scaled to about N triangles, repeated for a profiler:
//! `cargo run --release --example recut -- [N] [RUNS] [angles|paper|keys]...` (default 101,200
//! triangles, 40 runs, without the corner-angle and area errors, the default cuts for
//! fidelity; `paper` takes the paper's rule; `keys` also times a sequence of the TUI's keys
//! re-cut as the TUI does, reusing the fragments a key leaves as they were). Prints the CPU time (all threads) and wall time
//! per re-cut (and of its segmentation and unroll apart), and a checksum of the output (fragment count, triangles, L2) to compare builds.
use potroll::mesh::synth;
use potroll::params::Params;
use potroll::util::measure::cpu_ns;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let target: f64 = args
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(101_200.0);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(40);
    let rest: Vec<String> = args.collect();
    let angles = rest.iter().any(|a| a == "angles");
    let params = Params {
        segment: if rest.iter().any(|a| a == "paper") {
            potroll::params::SegmentMode::Paper
        } else {
            potroll::params::SegmentMode::Fidelity
        },
        ..Params::default()
    };
    let loaded = synth::scaled_vase(target);
    let prep = potroll::pipeline::prepare("vase", loaded, &params).expect("prepare");
    let (c0, w0) = (cpu_ns(), Instant::now());
    let mut last = None;
    // CPU ns and wall s of the segmentation alone, summed over the runs.
    let (mut seg_cpu, mut seg_wall) = (0u64, 0.0f64);
    // The fastest re-cut's wall time (less sensitive to a busy host than the mean).
    let mut best = f64::INFINITY;
    for _ in 0..runs {
        let (c1, w1) = (cpu_ns(), Instant::now());
        let seg = potroll::pipeline::segment(&prep, &params).expect("segment");
        seg_cpu += cpu_ns() - c1;
        seg_wall += w1.elapsed().as_secs_f64();
        let un = potroll::pipeline::unroll_all_with(&prep, &seg, &params, angles);
        best = best.min(w1.elapsed().as_secs_f64());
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
    let per = |ns: f64| ns / (runs.max(1) as f64 * 1e6);
    println!(
        "  segment {:.2} ms CPU, {:.2} ms wall; unroll {:.2} ms CPU, {:.2} ms wall; fastest re-cut {:.2} ms wall",
        per(seg_cpu as f64),
        per(seg_wall * 1e9),
        per((cpu - seg_cpu) as f64),
        per((wall.as_secs_f64() - seg_wall) * 1e9),
        best * 1e3
    );
    // Keys as the TUI takes them: ε up and down by its step (0.02), then a cut switched off
    // and on again, each re-cut reusing the last rollout's fragments where its segments stay.
    if rest.iter().any(|a| a == "keys") {
        let base_seg = potroll::pipeline::segment(&prep, &params).expect("segment");
        let eps = base_seg.threshold;
        let mut keys = Vec::new();
        for k in 0..runs {
            let mut p = params.clone();
            match k % 4 {
                0 => p.threshold = Some(eps + 0.02),
                1 | 3 => p.threshold = Some(eps),
                _ => {
                    // As the TUI holds it after the ε keys: the threshold set, and a cut off.
                    p.threshold = Some(eps);
                    p.disabled_cuts = base_seg.cuts.last().copied().into_iter().collect();
                }
            }
            keys.push(p);
        }
        let mut reuse = potroll::pipeline::Reuse::default();
        let mut seg = base_seg.clone();
        let mut un =
            potroll::pipeline::unroll_all_reusing(&prep, &seg, &params, angles, None, &mut reuse);
        let (c0, w0) = (cpu_ns(), Instant::now());
        let mut best = f64::INFINITY;
        for p in &keys {
            let w1 = Instant::now();
            let next = potroll::pipeline::segment(&prep, p).expect("segment");
            un = potroll::pipeline::unroll_all_reusing(
                &prep,
                &next,
                p,
                angles,
                Some((&seg, un)),
                &mut reuse,
            );
            seg = next;
            best = best.min(w1.elapsed().as_secs_f64());
        }
        println!(
            "keys (ε ± 0.02, a cut off and on), reusing fragments: {:.2} ms CPU, {:.2} ms wall \
             a key (mean of {runs}), fastest {:.2} ms",
            per((cpu_ns() - c0) as f64),
            w0.elapsed().as_secs_f64() * 1e3 / runs as f64,
            best * 1e3
        );
    }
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
