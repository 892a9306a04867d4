//! The PNG preview: the SVG rasterised by resvg.

use crate::{Error, Result};
use resvg::tiny_skia::{Color, Pixmap, Transform};
use resvg::usvg;
use std::path::PathBuf;
use std::sync::Arc;

/// An embedded raster's stand-in for the preview: `embedded` is the PNG as written into the
/// SVG, `fast` the same pixels as a PNG that decodes faster ([`fast_decoding_png`]). resvg
/// decodes every raster image at every render (once per strip), and inflating and
/// un-filtering the compact PNGs is a sizeable share of the preview; a lossless PNG of the
/// same pixels decodes to the same pixmap, so the preview is the same bit for bit.
#[derive(Clone, Debug)]
pub struct Substitute<'a> {
    pub embedded: &'a [u8],
    pub fast: Arc<Vec<u8>>,
}

/// `rgba` (`width × height` straight-alpha RGBA8) as a PNG made to decode fast: no
/// filtering, stored (uncompressed) deflate blocks. Several times larger than the SVG's
/// rasters; only handed to resvg for the preview, never written.
pub fn fast_decoding_png(
    rgba: &[u8],
    width: u32,
    height: u32,
) -> std::result::Result<Vec<u8>, String> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut png = Vec::with_capacity(rgba.len() + rgba.len() / 8192 * 8 + 1024);
    PngEncoder::new_with_quality(
        &mut png,
        CompressionType::Uncompressed,
        FilterType::NoFilter,
    )
    .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
    .map_err(|e| e.to_string())?;
    Ok(png)
}

/// Rasterises `svg` to PNG bytes `width_px` wide (height by aspect ratio, at least 1 px) on a
/// white background. Images must be embedded (data URIs): no resources directory is set.
/// Embedded rasters are resampled bilinearly when all are drawn smaller than their own size
/// (the usual case: the bake is finer than the preview), else bicubically (resvg's default)
/// — see [`downscaled_only`]; `image-rendering` set on an element wins either way.
///
/// Errors: [`Error::Output`] when the SVG does not parse, has no area, the requested size is
/// zero or too large for a pixmap, or PNG encoding fails.
pub fn svg_to_png(svg: &str, width_px: u32) -> Result<Vec<u8>> {
    svg_to_png_with(svg, width_px, &[])
}

/// [`svg_to_png`], an embedded PNG equal to some `substitutes[i].embedded` being decoded
/// from `substitutes[i].fast` instead (the same pixels: the same preview, sooner).
pub fn svg_to_png_with(svg: &str, width_px: u32, substitutes: &[Substitute]) -> Result<Vec<u8>> {
    let err = |message: String| Error::Output {
        path: PathBuf::from("PNG preview"),
        message,
    };
    if width_px == 0 {
        return Err(err("the preview width must be at least 1 pixel".into()));
    }
    // Parsed for bilinear resampling of the embedded rasters first; parsed again for
    // resvg's bicubic default when some raster would be enlarged (see `downscaled_only`).
    let parse = |mode| {
        let default = usvg::ImageHrefResolver::default_data_resolver();
        let resolve_data: usvg::ImageHrefDataResolverFn = Box::new(
            move |mime: &str, data: Arc<Vec<u8>>, opts: &usvg::Options| match substitutes
                .iter()
                .find(|s| s.embedded == data.as_slice())
            {
                Some(s) => Some(usvg::ImageKind::PNG(Arc::clone(&s.fast))),
                None => default(mime, data, opts),
            },
        );
        let opts = usvg::Options {
            image_rendering: mode,
            image_href_resolver: usvg::ImageHrefResolver {
                resolve_data,
                ..usvg::ImageHrefResolver::default()
            },
            ..usvg::Options::default()
        };
        usvg::Tree::from_str(svg, &opts)
            .map_err(|e| err(format!("the SVG could not be parsed: {e}")))
    };
    let mut tree = parse(usvg::ImageRendering::Smooth)?;
    let size = tree.size();
    let (w, h) = (size.width() as f64, size.height() as f64);
    if !(w > 0.0 && h > 0.0) {
        return Err(err(format!("the SVG has no area ({w}×{h})")));
    }
    let scale = width_px as f64 / w;
    if !downscaled_only(tree.root(), scale as f32) {
        tree = parse(usvg::ImageRendering::OptimizeQuality)?;
    }
    let height_f = (h * scale).round().max(1.0);
    if height_f > u32::MAX as f64 {
        return Err(err(format!(
            "a {width_px} px wide preview would be too tall"
        )));
    }
    let height_px = height_f as u32;
    let no_pixmap = || {
        err(format!(
            "cannot allocate a {width_px}×{height_px} pixel preview"
        ))
    };
    let transform =
        Transform::from_scale((width_px as f64 / w) as f32, (height_px as f64 / h) as f32);
    // Two strips (top and bottom half) rendered at once, each on its own pixmap with the
    // sheet moved up by the strip's first row, then copied into place. Each strip runs
    // OVERLAP rows past the cut (not copied): anti-aliasing and clip masks at a pixmap's
    // edge differ from those inside it.
    const OVERLAP: u32 = 8;
    let split = if height_px > 4 * OVERLAP {
        height_px / 2
    } else {
        0
    };
    let strip = |y0: u32, rows: u32| -> Option<Pixmap> {
        let mut part = Pixmap::new(width_px, rows)?;
        part.fill(Color::WHITE);
        let moved = transform.post_translate(0.0, -(y0 as f32));
        resvg::render(&tree, moved, &mut part.as_mut());
        Some(part)
    };
    let pixmap = if split == 0 {
        strip(0, height_px).ok_or_else(no_pixmap)?
    } else {
        let mut pixmap = Pixmap::new(width_px, height_px).ok_or_else(no_pixmap)?;
        let (top, bottom) = rayon::join(
            || strip(0, split + OVERLAP),
            || strip(split - OVERLAP, height_px - split + OVERLAP),
        );
        let (top, bottom) = (top.ok_or_else(no_pixmap)?, bottom.ok_or_else(no_pixmap)?);
        let cut = split as usize * width_px as usize * 4;
        let skip = OVERLAP as usize * width_px as usize * 4;
        pixmap.data_mut()[..cut].copy_from_slice(&top.data()[..cut]);
        pixmap.data_mut()[cut..].copy_from_slice(&bottom.data()[skip..]);
        pixmap
    };
    encode_opaque(&pixmap).map_err(|e| err(format!("PNG encoding failed: {e}")))
}

/// Is every raster image under `group` drawn at most at its own size in both directions,
/// at `scale` preview pixels per user unit? Then bilinear resampling (`image-rendering:
/// smooth`) gives what bicubic does up to rounding-level differences (no detail is
/// invented between texels when shrinking) at about a third less render time; an enlarged
/// raster keeps resvg's bicubic filter.
fn downscaled_only(group: &usvg::Group, scale: f32) -> bool {
    group.children().iter().all(|node| match node {
        usvg::Node::Group(g) => downscaled_only(g, scale),
        usvg::Node::Image(image) => {
            let t = image.abs_transform();
            let (sx, sy) = (t.sx.hypot(t.ky) * scale, t.kx.hypot(t.sy) * scale);
            let (bbox, size) = (image.bounding_box(), image.size());
            bbox.width() * sx <= size.width() && bbox.height() * sy <= size.height()
        }
        _ => true,
    })
}

/// `pixmap` as PNG (RGBA8) with fast deflate settings (the `png` crate's `Fast`: fdeflate,
/// adaptive filtering; about 8× faster than its default `Balanced` for a preview some 20 %
/// larger). On the white background every pixel is opaque, so the premultiplied pixels are
/// the straight ones; a pixmap with any transparency is demultiplied by tiny-skia first.
fn encode_opaque(pixmap: &Pixmap) -> std::result::Result<Vec<u8>, String> {
    use image::ImageEncoder;
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let data = pixmap.data();
    let straight;
    let rgba: &[u8] = if data.chunks_exact(4).all(|p| p[3] == 255) {
        data
    } else {
        straight = pixmap.clone().take_demultiplied();
        &straight
    };
    let mut png = Vec::new();
    PngEncoder::new_with_quality(&mut png, CompressionType::Fast, FilterType::Adaptive)
        .write_image(
            rgba,
            pixmap.width(),
            pixmap.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| e.to_string())?;
    Ok(png)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drawing::tests::{covering, fragment, sheet};
    use crate::drawing::{Drawing, build_drawing};
    use crate::io::svg::to_svg;
    use crate::outline::Outline;
    use glam::DVec2;

    /// A 100°-wide band below its apex, decorated in opaque pure red (bounding box covered),
    /// on a 1:1 sheet.
    fn red_band() -> (Drawing, Outline) {
        let band = Outline::Sector {
            apex: DVec2::new(0.0, 120.0),
            rho_min: 50.0,
            rho_max: 100.0,
            theta: 100f64.to_radians(),
            apex_above: true,
        };
        let h = 50f64.to_radians();
        let lo = DVec2::new(-100.0 * h.sin(), 20.0);
        let hi = DVec2::new(100.0 * h.sin(), 120.0 - 50.0 * h.cos());
        let baked = covering(lo, hi, 1.0, [255, 0, 0, 255]);
        let d = build_drawing(
            &[fragment(0, band)],
            &[band],
            &[DVec2::ZERO],
            &[baked],
            &sheet(1.0, 1.0),
        )
        .expect("drawing");
        (d, band)
    }

    #[test]
    fn preview_shows_the_clipped_decoration_on_white() {
        let (d, _) = red_band();
        let width_px = 400;
        let png = svg_to_png(&to_svg(&d), width_px).expect("png");
        let img = image::load_from_memory(&png).expect("decodes").to_rgba8();
        assert_eq!(img.width(), width_px);
        let expect_h = (d.height_mm / d.width_mm * width_px as f64).round() as u32;
        assert_eq!(img.height(), expect_h);
        let px_per_mm = width_px as f64 / d.width_mm;
        let at = |x_mm: f64, y_mm: f64| {
            *img.get_pixel((x_mm * px_per_mm) as u32, (y_mm * px_per_mm) as u32)
        };
        // Sheet: content's top-left at the 10 mm margin; apex at (10 + 100·sin50°, 10 − 26.2).
        let h = 50f64.to_radians();
        let top = 120.0 - 50.0 * h.cos();
        let apex = DVec2::new(10.0 + 100.0 * h.sin(), 10.0 + (top - 120.0));
        // Inside the band, off the label (which sits at ρ = 75 on the axis): ψ = 25°, ρ = 75.
        let psi = 25f64.to_radians();
        let inside = apex + 75.0 * DVec2::new(psi.sin(), psi.cos());
        let p = at(inside.x, inside.y);
        assert!(
            p[0] > 240 && p[1] < 20 && p[2] < 20 && p[3] == 255,
            "inside: {p:?}"
        );
        // In the raster's corner but outside the outline (clipped away): white.
        let corner = DVec2::new(11.0, 11.0);
        assert_eq!(at(corner.x, corner.y).0, [255, 255, 255, 255]);
        // Between the apex and the inner arc (the hole of the band): white.
        let hole = apex + DVec2::new(0.0, 25.0);
        assert_eq!(at(hole.x, hole.y).0, [255, 255, 255, 255]);
        // The outline stroke darkens the bottom of the outer arc.
        let rim = apex + DVec2::new(30.0f64.to_radians().sin(), 30.0f64.to_radians().cos()) * 100.0;
        let q = at(rim.x, rim.y);
        assert!(
            q[0] < 200 && q != image::Rgba([255, 255, 255, 255]),
            "rim: {q:?}"
        );
        // The scale bar's first (black) division.
        let bar = d.scale_bar.origin + DVec2::new(1.0, 1.0);
        let b = at(bar.x, bar.y);
        assert!(b[0] < 60 && b[1] < 60 && b[2] < 60, "bar: {b:?}");
        // Same input, same bytes.
        assert_eq!(svg_to_png(&to_svg(&d), width_px).expect("png"), png);
    }

    /// A substitute with the embedded raster's own pixels gives the same preview bit for bit
    /// (on the fragment sheet: clip path, two strips); one with other pixels shows them,
    /// so the substitute is what was drawn; a PNG matching no substitute is decoded as is.
    #[test]
    fn substitutes_decode_to_the_same_preview() {
        let (d, _) = red_band();
        let svg = to_svg(&d);
        let f = &d.fragments[0];
        let img = image::load_from_memory(&f.png).expect("decode").to_rgba8();
        let (w, h) = img.dimensions();
        let fast = fast_decoding_png(img.as_raw(), w, h).expect("fast png");
        assert!(fast.len() > img.as_raw().len(), "stored, not compressed");
        let plain = svg_to_png(&svg, 400).expect("png");
        let sub = Substitute {
            embedded: &f.png,
            fast: Arc::new(fast),
        };
        assert_eq!(svg_to_png_with(&svg, 400, &[sub]).expect("png"), plain);
        let blue: Vec<u8> = img.pixels().flat_map(|_| [0, 0, 255, 255]).collect();
        let other = Substitute {
            embedded: &f.png,
            fast: Arc::new(fast_decoding_png(&blue, w, h).expect("fast png")),
        };
        let shown = svg_to_png_with(&svg, 400, &[other]).expect("png");
        let decoded = |png: &[u8]| image::load_from_memory(png).expect("decode").to_rgba8();
        let (red, blue) = (decoded(&plain), decoded(&shown));
        let (mut reds, mut blues) = (0, 0);
        for (a, b) in red.pixels().zip(blue.pixels()) {
            reds += usize::from(a[0] > 240 && a[2] < 20);
            blues += usize::from(b[2] > 240 && b[0] < 20);
        }
        assert!(reds > 1000 && blues == reds, "{reds} red, {blues} blue");
        let unrelated = Substitute {
            embedded: b"not the embedded png",
            fast: Arc::new(Vec::new()),
        };
        assert_eq!(
            svg_to_png_with(&svg, 400, &[unrelated]).expect("png"),
            plain
        );
    }

    #[test]
    fn the_two_strips_join_without_a_seam() {
        // Shapes, a clip path and a raster crossing the cut (row 50 of 100): the strips
        // together are the single rendering up to the rounding of the moved transform, which
        // can shift an anti-aliased edge by one of the 16 coverage steps of tiny-skia's
        // supersampling (≈ 16 levels) here and there; a seam would be far worse.
        let raster = with_raster(10.0, 5.0, 4.0, 2.0);
        let image =
            &raster[raster.find("<image").expect("image")..raster.find("</svg>").expect("end")];
        let svg = format!(
            r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="10" height="5" viewBox="0 0 10 5"><defs><clipPath id="c"><circle cx="3" cy="2.5" r="1.7"/></clipPath></defs><g clip-path="url(#c)">{image}</g><path d="M 5 0.3 L 9.7 2.52 L 5.5 4.9 Z" fill="#204060" fill-rule="evenodd"/><path d="M 0.2 2.49 L 9.8 2.51" stroke="black" stroke-width="0.05" fill="none"/></svg>"##
        );
        let ours = image::load_from_memory(&svg_to_png(&svg, 200).expect("png"))
            .expect("decode")
            .to_rgba8();
        let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).expect("svg");
        let mut single = Pixmap::new(200, 100).expect("pixmap");
        single.fill(Color::WHITE);
        resvg::render(
            &tree,
            Transform::from_scale(20.0, 20.0),
            &mut single.as_mut(),
        );
        let diffs: Vec<u8> = ours
            .as_raw()
            .iter()
            .zip(single.data())
            .map(|(a, b)| a.abs_diff(*b))
            .collect();
        let worst = diffs.iter().copied().max().unwrap_or(0);
        let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
        assert!(worst <= 16 && mean < 0.05, "worst {worst}, mean {mean}");
    }

    #[test]
    fn bad_input_is_an_output_error() {
        assert!(matches!(svg_to_png("<svg", 100), Err(Error::Output { .. })));
        let (d, _) = red_band();
        assert!(matches!(
            svg_to_png(&to_svg(&d), 0),
            Err(Error::Output { .. })
        ));
        let msg = svg_to_png("not xml", 10).err().map(|e| e.to_string());
        assert!(msg.is_some_and(|m| m.contains("could not be parsed")));
    }

    /// An SVG `w × h` user units holding one 8 × 4 px raster drawn `iw × ih` units large.
    fn with_raster(w: f64, h: f64, iw: f64, ih: f64) -> String {
        use base64::Engine;
        use image::ImageEncoder;
        let rgba: Vec<u8> = (0..32u8)
            .flat_map(|k| [k * 8, 255 - k * 8, 90, 255])
            .collect();
        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&rgba, 8, 4, image::ExtendedColorType::Rgba8)
            .expect("png");
        let b64 = base64::engine::general_purpose::STANDARD.encode(&png);
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><image x="1" y="1" width="{iw}" height="{ih}" preserveAspectRatio="none" xlink:href="data:image/png;base64,{b64}"/></svg>"#
        )
    }

    #[test]
    fn shrunk_rasters_are_resampled_bilinearly_enlarged_ones_bicubically() {
        let tree = |svg: &str| usvg::Tree::from_str(svg, &usvg::Options::default()).expect("svg");
        // 8 × 4 px drawn 4 × 2 units: shrunk at 1 and 2 px per unit, not at 2.5 or 10.
        let t = tree(&with_raster(10.0, 5.0, 4.0, 2.0));
        assert!(downscaled_only(t.root(), 1.0));
        assert!(downscaled_only(t.root(), 2.0));
        assert!(!downscaled_only(t.root(), 2.5));
        assert!(!downscaled_only(t.root(), 10.0));
        // The preview of an enlarged raster is exactly resvg's bicubic rendering.
        let svg = with_raster(10.0, 5.0, 4.0, 2.0);
        let ours = image::load_from_memory(&svg_to_png(&svg, 100).expect("png"))
            .expect("decode")
            .to_rgba8();
        let mut pixmap = Pixmap::new(100, 50).expect("pixmap");
        pixmap.fill(Color::WHITE);
        resvg::render(&t, Transform::from_scale(10.0, 10.0), &mut pixmap.as_mut());
        assert_eq!(ours.as_raw(), pixmap.data());
        // A shrunk one (8 px into 4) differs from bicubic by little.
        let small = image::load_from_memory(&svg_to_png(&svg, 10).expect("png"))
            .expect("decode")
            .to_rgba8();
        let mut pixmap = Pixmap::new(10, 5).expect("pixmap");
        pixmap.fill(Color::WHITE);
        resvg::render(&t, Transform::from_scale(1.0, 1.0), &mut pixmap.as_mut());
        let worst = small
            .as_raw()
            .iter()
            .zip(pixmap.data())
            .map(|(a, b)| a.abs_diff(*b))
            .max();
        assert!(worst.is_some_and(|d| d <= 40), "{worst:?}");
    }
}
