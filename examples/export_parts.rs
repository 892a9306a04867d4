//! The export's pieces timed one by one (CPU time of the whole process, so run it with
//! `RAYON_NUM_THREADS=1` for single-core cost): bake, luminance, shading flattening, line
//! art, raster PNG encoding, SVG text, PNG preview, OBJ text.
//! `cargo run --release --example export_parts -- MODEL [RUNS]`.
use potroll::drawing::overlay::MIN_INK_CONTRAST;
use potroll::pipeline::{bake_all, bake_px_size};
use potroll::raster::linework::{
    TraceParams, flatten_radius, flatten_shading, luminance_field, trace,
};
use potroll::util::measure::{cpu_ns, median};
use std::collections::BTreeMap;

fn main() -> anyhow::Result<()> {
    let (model, runs, params) = potroll::util::measure::example_args();
    let (prep, _, unrolled) = potroll::util::measure::unrolled_model(&model, &params)?;
    let px = bake_px_size(&prep, &unrolled, &params, &mut Vec::new());
    let mut t: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let mut time = |name: &'static str, f: &mut dyn FnMut()| {
        let c0 = cpu_ns();
        f();
        t.entry(name)
            .or_default()
            .push((cpu_ns() - c0) as f64 / 1e6);
    };
    let tp = TraceParams {
        threshold: None,
        min_contrast: MIN_INK_CONTRAST,
        tol: 0.1,
        min_area: 0.0,
        light: false,
    };
    for _ in 0..runs {
        let mut baked = Vec::new();
        time("bake", &mut || baked = bake_all(&unrolled, px));
        let mut ys = Vec::new();
        time("lw.luminance", &mut || {
            ys = baked.iter().map(luminance_field).collect();
        });
        time("lw.flatten", &mut || {
            for (y, b) in ys.iter().zip(&baked) {
                let (w, h) = (b.width as usize, b.height as usize);
                std::hint::black_box(flatten_shading(y, w, h, flatten_radius(w, h)));
            }
        });
        time("lw.trace (all)", &mut || {
            for b in &baked {
                std::hint::black_box(trace(b, &tp));
            }
        });
        let title = "t".to_string();
        let mut drawing = None;
        time("draw (rollout)", &mut || {
            drawing = Some(potroll::pipeline::draw(
                &prep, &unrolled, &baked, &params, &title,
            ));
        });
        let Some(Ok(drawing)) = drawing else {
            anyhow::bail!("draw failed");
        };
        let mut svg = String::new();
        time("svg", &mut || {
            svg = potroll::io::output::svg::to_svg(&drawing);
        });
        time("png preview", &mut || {
            let _ = std::hint::black_box(potroll::io::output::png::svg_to_png(
                &svg,
                params.preview_px,
            ));
        });
        let mut fast = Vec::new();
        time("fast pngs", &mut || {
            fast = baked
                .iter()
                .map(|b| {
                    potroll::io::output::png::fast_decoding_png(&b.rgba, b.width, b.height)
                        .map(std::sync::Arc::new)
                })
                .collect::<Result<Vec<_>, _>>()
                .unwrap_or_default();
        });
        let subs: Vec<potroll::io::output::png::Substitute> = drawing
            .fragments
            .iter()
            .zip(&fast)
            .map(|(f, fast)| potroll::io::output::png::Substitute {
                embedded: &f.png,
                fast: fast.clone(),
            })
            .collect();
        time("png preview sub", &mut || {
            let _ = std::hint::black_box(potroll::io::output::png::svg_to_png_with(
                &svg,
                params.preview_px,
                &subs,
            ));
        });
        time("painted preview", &mut || {
            let _ = std::hint::black_box(potroll::io::output::png::drawing_to_png(
                &drawing,
                &baked,
                params.preview_px,
            ));
        });
        let mut painter = None;
        time("painter (setup)", &mut || {
            painter = potroll::io::output::preview::SheetPainter::new(&drawing, &baked);
        });
        if let Some(painter) = &painter {
            let size = painter.size();
            let s = params.preview_px as f32 / size.width();
            let h = (size.height() * s).round() as u32;
            let mut pixmap = None;
            time("painter (paint)", &mut || {
                let mut p = tiny_skia::Pixmap::new(params.preview_px, h.max(1)).expect("pixmap");
                p.fill(tiny_skia::Color::WHITE);
                painter.paint(
                    tiny_skia::Transform::from_scale(s, s),
                    potroll::io::output::preview::Resampling::Bilinear,
                    &mut p.as_mut(),
                );
                pixmap = Some(p);
            });
            if let Some(p) = pixmap {
                time("preview encode", &mut || {
                    let mut png = Vec::new();
                    use image::ImageEncoder;
                    image::codecs::png::PngEncoder::new_with_quality(
                        &mut png,
                        image::codecs::png::CompressionType::Fast,
                        image::codecs::png::FilterType::Adaptive,
                    )
                    .write_image(
                        p.data(),
                        p.width(),
                        p.height(),
                        image::ExtendedColorType::Rgba8,
                    )
                    .expect("png");
                    std::hint::black_box(png);
                });
            }
        }
        time("obj text", &mut || {
            std::hint::black_box(potroll::io::output::obj_out::unrolled_obj_parts(
                &prep, &unrolled,
            ));
        });
    }
    println!(
        "{} triangles, {runs} runs, CPU ms (medians)",
        prep.mesh.triangles.len()
    );
    for (k, v) in t {
        println!("{k:>16} {:9.1}", median(v));
    }
    Ok(())
}
