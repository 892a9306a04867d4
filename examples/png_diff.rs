//! Compares two PNGs pixel by pixel (for before/after checks of the preview):
//! `cargo run --release --example png_diff -- A.png B.png` prints the size, the mean |Δ| per
//! channel (RGBA, 0..255), the largest |Δ| and how many pixels differ.
fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(a), Some(b)) = (args.get(1), args.get(2)) else {
        anyhow::bail!("usage: png_diff A.png B.png");
    };
    let a = image::open(a)?.to_rgba8();
    let b = image::open(b)?.to_rgba8();
    if a.dimensions() != b.dimensions() {
        anyhow::bail!("sizes differ: {:?} vs {:?}", a.dimensions(), b.dimensions());
    }
    let (mut sum, mut max, mut differ) = ([0u64; 4], 0u8, 0usize);
    let verbose = std::env::var_os("PNG_DIFF_ROWS").is_some();
    for (i, (p, q)) in a.pixels().zip(b.pixels()).enumerate() {
        if verbose && (0..4).any(|k| p[k].abs_diff(q[k]) > 8) {
            println!(
                "row {} col {}",
                i / a.width() as usize,
                i % a.width() as usize
            );
        }
        let mut any = false;
        for k in 0..4 {
            let d = p[k].abs_diff(q[k]);
            sum[k] += d as u64;
            max = max.max(d);
            any |= d > 0;
        }
        differ += any as usize;
    }
    let n = (a.width() as f64 * a.height() as f64).max(1.0);
    let mean = sum.map(|s| s as f64 / n);
    println!(
        "{}x{} mean|d| RGBA {:.5} {:.5} {:.5} {:.5} max {max} pixels differing {differ}",
        a.width(),
        a.height(),
        mean[0],
        mean[1],
        mean[2],
        mean[3]
    );
    Ok(())
}
