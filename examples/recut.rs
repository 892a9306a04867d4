//! Times the cheap stages (re-cutting after an ε change) on a ~100k-triangle vase:
//! `cargo run --release --example recut`.
use potroll::params::Params;
use potroll::synth::{self, SampleKind};
use std::time::Instant;

fn main() {
    let (mut spec, bands, borders) = synth::sample_spec(SampleKind::Vase);
    spec.around = 400;
    spec.rings_per_span = 18;
    let paint = synth::band_painter(bands, borders);
    let mesh = synth::revolve(&spec, &paint);
    let params = Params::default();
    let loaded = potroll::io::Loaded {
        mesh,
        warnings: vec![],
        units: None,
    };
    let prep = potroll::pipeline::prepare("vase-100k", loaded, &params).expect("prepare");
    println!("{} triangles", prep.mesh.triangles.len());
    for _ in 0..20 {
        let t = Instant::now();
        let seg = potroll::pipeline::segment(&prep, &params).expect("segment");
        let t_seg = t.elapsed();
        let un = potroll::pipeline::unroll_all(&prep, &seg, &params);
        println!(
            "segment {:.1} ms, unroll {:.1} ms, {} fragments",
            t_seg.as_secs_f64() * 1e3,
            (t.elapsed() - t_seg).as_secs_f64() * 1e3,
            un.fragments.len()
        );
    }
}
