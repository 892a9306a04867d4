//! The decoration rasters' PNG encoding (what the SVG embeds) at each compression and filter
//! setting of `image`'s encoder: CPU time of one thread and size, summed over the model's
//! fragments, with a check that every setting decodes to the same pixels.
//! `cargo run --release --example png_settings -- MODEL [RUNS]`.
use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use potroll::pipeline::{bake_all, bake_px_size};
use potroll::util::measure::{cpu_ns, median};

fn main() -> anyhow::Result<()> {
    let (model, runs, params) = potroll::util::measure::example_args();
    let (prep, _, unrolled) = potroll::util::measure::unrolled_model(&model, &params)?;
    let px = bake_px_size(&prep, &unrolled, &params, &mut Vec::new());
    let baked = bake_all(&unrolled, px);
    let mp: f64 = baked
        .iter()
        .map(|b| b.width as f64 * b.height as f64 / 1e6)
        .sum();
    println!(
        "{} triangles, {} rasters, {mp:.2} MP; {runs} runs, CPU ms (median), bytes",
        prep.mesh.triangles.len(),
        baked.len()
    );
    let compressions = [
        ("fast", CompressionType::Fast),
        ("level 1", CompressionType::Level(1)),
        ("level 3", CompressionType::Level(3)),
        ("default", CompressionType::Default),
    ];
    let filters = [
        ("adaptive", FilterType::Adaptive),
        ("sub", FilterType::Sub),
        ("up", FilterType::Up),
        ("paeth", FilterType::Paeth),
    ];
    for (cname, c) in compressions {
        for (fname, f) in filters {
            let mut times = Vec::new();
            let mut bytes = 0;
            for _ in 0..runs {
                bytes = 0;
                let mut pngs = Vec::new();
                let t = cpu_ns();
                for b in &baked {
                    let mut png = Vec::new();
                    PngEncoder::new_with_quality(&mut png, c, f).write_image(
                        &b.rgba,
                        b.width,
                        b.height,
                        image::ExtendedColorType::Rgba8,
                    )?;
                    pngs.push(png);
                }
                times.push((cpu_ns() - t) as f64 / 1e6);
                for (png, b) in pngs.iter().zip(&baked) {
                    bytes += png.len();
                    anyhow::ensure!(
                        image::load_from_memory(png)?.to_rgba8().as_raw() == &b.rgba,
                        "{cname} {fname}: other pixels"
                    );
                }
            }
            println!(
                "{cname:>8} {fname:>9} {:9.1} ms {:>11} B",
                median(times),
                bytes
            );
        }
    }
    Ok(())
}
