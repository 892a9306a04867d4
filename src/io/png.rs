//! The PNG preview: the SVG rasterised by resvg.

use crate::{Error, Result};
use resvg::tiny_skia::{Color, Pixmap, Transform};
use resvg::usvg;
use std::path::PathBuf;

/// Rasterises `svg` to PNG bytes `width_px` wide (height by aspect ratio, at least 1 px) on a
/// white background. Images must be embedded (data URIs): no resources directory is set.
///
/// Errors: [`Error::Output`] when the SVG does not parse, has no area, the requested size is
/// zero or too large for a pixmap, or PNG encoding fails.
pub fn svg_to_png(svg: &str, width_px: u32) -> Result<Vec<u8>> {
    let err = |message: String| Error::Output {
        path: PathBuf::from("PNG preview"),
        message,
    };
    if width_px == 0 {
        return Err(err("the preview width must be at least 1 pixel".into()));
    }
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default())
        .map_err(|e| err(format!("the SVG could not be parsed: {e}")))?;
    let size = tree.size();
    let (w, h) = (size.width() as f64, size.height() as f64);
    if !(w > 0.0 && h > 0.0) {
        return Err(err(format!("the SVG has no area ({w}×{h})")));
    }
    let scale = width_px as f64 / w;
    let height_f = (h * scale).round().max(1.0);
    if height_f > u32::MAX as f64 {
        return Err(err(format!(
            "a {width_px} px wide preview would be too tall"
        )));
    }
    let height_px = height_f as u32;
    let mut pixmap = Pixmap::new(width_px, height_px).ok_or_else(|| {
        err(format!(
            "cannot allocate a {width_px}×{height_px} pixel preview"
        ))
    })?;
    pixmap.fill(Color::WHITE);
    let transform =
        Transform::from_scale((width_px as f64 / w) as f32, (height_px as f64 / h) as f32);
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    encode_opaque(&pixmap).map_err(|e| err(format!("PNG encoding failed: {e}")))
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
}
