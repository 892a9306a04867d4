//! Per-stage benchmarks (divan) on the synthetic banded vase at the paper's six sizes and
//! 500k triangles; 2 M triangles too when `POTROLL_BENCH_2M` is set (it takes a while).
//! `cargo bench --bench stages` (`cargo test` does not build or run these).
//!
//! Each size's pot is generated and prepared once (outside the timings) and shared by the
//! stages after it: `prepare` (axis, side views, gradient curve, wall), `segment` (cuts,
//! Eq. 6 merging, fits), `unroll` (seam split, development, distortion, layout), `recut`
//! (segment + unroll, what the TUI redoes after an ε change), `bake` (the fragments'
//! rasters at the default resolution).
use potroll::io::Loaded;
use potroll::mesh::synth::{SampleKind, sample_with_triangles};
use potroll::params::Params;
use potroll::pipeline::{Prepared, bake_all, bake_px_size, prepare, segment, unroll_all};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

fn main() {
    divan::main();
}

/// The paper's six sizes and 500k (and 2 M with `POTROLL_BENCH_2M`).
fn sizes() -> Vec<usize> {
    let mut v = vec![1_248, 1_140, 1_984, 3_072, 1_824, 87_599, 500_000];
    if std::env::var_os("POTROLL_BENCH_2M").is_some() {
        v.push(2_000_000);
    }
    v
}

fn loaded(n: usize) -> Loaded {
    Loaded {
        mesh: sample_with_triangles(SampleKind::Vase, n).0,
        warnings: vec![],
        units: None,
        sources: vec![],
        ..Loaded::default()
    }
}

/// The prepared vase of about `n` triangles, made once.
fn prepared(n: usize) -> Arc<Prepared> {
    static CACHE: OnceLock<Mutex<HashMap<usize, Arc<Prepared>>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    let mut map = cache
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    map.entry(n)
        .or_insert_with(|| {
            Arc::new(prepare("vase", loaded(n), &Params::default()).expect("the vase prepares"))
        })
        .clone()
}

#[divan::bench(args = sizes(), sample_count = 5)]
fn prepare_stage(bencher: divan::Bencher, n: usize) {
    bencher
        .with_inputs(|| loaded(n))
        .bench_values(|l| prepare("vase", l, &Params::default()).expect("prepares"));
}

#[divan::bench(args = sizes(), sample_count = 10)]
fn segment_stage(bencher: divan::Bencher, n: usize) {
    let prep = prepared(n);
    let params = Params::default();
    bencher.bench(|| segment(&prep, &params).expect("segments"));
}

#[divan::bench(args = sizes(), sample_count = 10)]
fn unroll_stage(bencher: divan::Bencher, n: usize) {
    let prep = prepared(n);
    let params = Params::default();
    let seg = segment(&prep, &params).expect("segments");
    bencher.bench(|| unroll_all(&prep, &seg, &params));
}

#[divan::bench(args = sizes(), sample_count = 10)]
fn recut(bencher: divan::Bencher, n: usize) {
    let prep = prepared(n);
    let params = Params::default();
    bencher.bench(|| {
        let seg = segment(&prep, &params).expect("segments");
        unroll_all(&prep, &seg, &params)
    });
}

#[divan::bench(args = sizes(), sample_count = 5)]
fn bake_stage(bencher: divan::Bencher, n: usize) {
    let prep = prepared(n);
    let params = Params::default();
    let seg = segment(&prep, &params).expect("segments");
    let unrolled = unroll_all(&prep, &seg, &params);
    let px = bake_px_size(&prep, &unrolled, &params, &mut Vec::new());
    bencher.bench(|| bake_all(&unrolled, px));
}
