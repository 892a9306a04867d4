//! The PNG preview: the sheet painted straight from the drawing ([`drawing_to_png`], with
//! [`SheetPainter`]), or an SVG rasterised by resvg ([`svg_to_png`]): the same pixels for the
//! drawing's outlined SVG, in the same strips and PNG encoding.

use crate::drawing::Drawing;
use crate::io::output::preview::{Resampling, SheetPainter};
use crate::raster::bake::Baked;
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
    /// The PNG as the SVG embeds it.
    pub embedded: &'a [u8],
    /// The same pixels, stored to decode fast.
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
/// — see `downscaled_only`; `image-rendering` set on an element wins either way.
///
/// Errors: [`Error::Output`] when the SVG does not parse, has no area, the requested size is
/// zero or too large for a pixmap, or PNG encoding fails.
pub fn svg_to_png(svg: &str, width_px: u32) -> Result<Vec<u8>> {
    svg_to_png_with(svg, width_px, &[])
}

/// [`svg_to_png`], an embedded PNG equal to some `substitutes[i].embedded` being decoded
/// from `substitutes[i].fast` instead (the same pixels: the same preview, sooner).
pub fn svg_to_png_with(svg: &str, width_px: u32, substitutes: &[Substitute]) -> Result<Vec<u8>> {
    render_png(svg, width_px, substitutes, true)
}

/// The PNG preview of `drawing` (decorated with `baked`, the rasters it was drawn from, in
/// order) `width_px` wide: painted straight from the drawing with tiny-skia
/// ([`SheetPainter`]), the pixels [`svg_to_png`] gives for its outlined SVG, without
/// writing, parsing or decoding it. Sized, resampled and cut into strips as [`svg_to_png`].
///
/// Errors: [`Error::Output`] when the sheet has no area, the requested size is zero or too
/// large for a pixmap, or PNG encoding fails.
pub fn drawing_to_png(drawing: &Drawing, baked: &[Baked], width_px: u32) -> Result<Vec<u8>> {
    let painter = SheetPainter::new(drawing, baked).ok_or_else(|| {
        preview_err(format!(
            "the sheet has no area ({}×{} mm)",
            drawing.width_mm, drawing.height_mm
        ))
    })?;
    painted_png(&painter, width_px)
}

/// The preview's error.
fn preview_err(message: String) -> Error {
    Error::Output {
        path: PathBuf::from("PNG preview"),
        message,
    }
}

/// [`drawing_to_png`] of a sheet made ready to paint.
pub fn painted_png(painter: &SheetPainter, width_px: u32) -> Result<Vec<u8>> {
    let err = preview_err;
    if width_px == 0 {
        return Err(err("the preview width must be at least 1 pixel".into()));
    }
    let size = painter.size();
    let (w, h) = (size.width() as f64, size.height() as f64);
    let scale = width_px as f64 / w;
    let resampling = if painter.downscaled_only(scale as f32) {
        Resampling::Bilinear
    } else {
        Resampling::Bicubic
    };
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
    // The strips of `render_png`, at the same rows: the same pixels.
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
        painter.paint(moved, resampling, &mut part.as_mut());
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

/// What a data URL stands in for a substituted raster's own: these bytes and the
/// substitute's number in decimal (never the start of a PNG, which is `\x89PNG`).
const MARKER: &[u8] = b"potroll-substitute-";

/// `svg` with the base64 text of every embedded PNG that is some `substitutes[i].embedded`
/// replaced by the short [`MARKER`] `i` (the SVG unchanged when there is none). The SVG is
/// parsed once per strip, and each parse decodes every data URL it holds: at scan sizes the
/// base64 text is most of the document, so without it a parse costs a fraction. The marker
/// resolves to `substitutes[i].fast` (the same pixels), so the tree is the one the full text
/// gives, image for image.
fn with_markers<'a>(svg: &'a str, substitutes: &[Substitute]) -> std::borrow::Cow<'a, str> {
    use base64::Engine;
    const URL: &str = "xlink:href=\"data:image/png;base64,";
    if substitutes.is_empty() {
        return std::borrow::Cow::Borrowed(svg);
    }
    let engine = &base64::engine::general_purpose::STANDARD;
    // Each substitute's base64 text, made when first compared (most are, once).
    let mut texts: Vec<Option<String>> = vec![None; substitutes.len()];
    let mut out = String::new();
    let mut from = 0;
    for (at, _) in svg.match_indices(URL) {
        let start = at + URL.len();
        let Some(len) = svg[start..].find('"') else {
            break;
        };
        let b64 = &svg[start..start + len];
        let found = substitutes.iter().enumerate().position(|(i, s)| {
            base64::encoded_len(s.embedded.len(), true) == Some(b64.len())
                && texts[i].get_or_insert_with(|| engine.encode(s.embedded)) == b64
        });
        if let Some(i) = found {
            if out.is_empty() {
                out.reserve(svg.len() / 8);
            }
            out.push_str(&svg[from..start]);
            let mut marker = MARKER.to_vec();
            marker.extend_from_slice(i.to_string().as_bytes());
            out.push_str(&engine.encode(marker));
            from = start + len;
        }
    }
    if from == 0 {
        return std::borrow::Cow::Borrowed(svg);
    }
    out.push_str(&svg[from..]);
    std::borrow::Cow::Owned(out)
}

/// The substitute a [`MARKER`] names, if `data` is one.
fn marked<'s, 'a>(data: &[u8], substitutes: &'s [Substitute<'a>]) -> Option<&'s Substitute<'a>> {
    let digits = data.strip_prefix(MARKER)?;
    let i: usize = std::str::from_utf8(digits).ok()?.parse().ok()?;
    substitutes.get(i)
}

/// `svg` parsed by usvg (its default options, `image-rendering` of the rasters
/// `optimizeQuality`), an embedded PNG equal to some `substitutes[i].embedded` decoded from
/// `substitutes[i].fast` and left out of the text parsed (a short marker in its place): the tree the
/// plain parse gives, sooner. The TUI's preview is parsed this way.
///
/// Errors: the parser's message when the SVG does not parse.
pub fn parse_svg_with(
    svg: &str,
    substitutes: &[Substitute],
) -> std::result::Result<usvg::Tree, String> {
    parse_marked(
        &with_markers(svg, substitutes),
        substitutes,
        usvg::Options::default().image_rendering,
    )
}

/// `text` (marked by [`with_markers`] with `substitutes`, or not) parsed with rasters
/// rendered by `mode`: every marker, and every PNG equal to a substitute's, decodes from the
/// substitute's fast PNG.
fn parse_marked(
    text: &str,
    substitutes: &[Substitute],
    mode: usvg::ImageRendering,
) -> std::result::Result<usvg::Tree, String> {
    let default = usvg::ImageHrefResolver::default_data_resolver();
    let resolve_data: usvg::ImageHrefDataResolverFn = Box::new(
        move |mime: &str, data: Arc<Vec<u8>>, opts: &usvg::Options| match marked(&data, substitutes)
            .or_else(|| substitutes.iter().find(|s| s.embedded == data.as_slice()))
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
    usvg::Tree::from_str(text, &opts).map_err(|e| format!("the SVG could not be parsed: {e}"))
}

/// Every raster of `baked` as [`fast_decoding_png`] (in parallel), None for an empty one or
/// when encoding fails (the preview then decodes the SVG's own PNG).
pub fn fast_decoding_pngs(baked: &[Baked]) -> Vec<Option<Arc<Vec<u8>>>> {
    use rayon::prelude::*;
    baked
        .par_iter()
        .map(|b| {
            (!b.rgba.is_empty())
                .then(|| {
                    fast_decoding_png(&b.rgba, b.width, b.height)
                        .ok()
                        .map(Arc::new)
                })
                .flatten()
        })
        .collect()
}

/// The stand-ins of `drawing`'s embedded rasters: its fragments are those `fast` was made
/// for ([`fast_decoding_pngs`] of the rasters it was drawn from), in order.
pub fn substitutes<'a>(
    drawing: &'a Drawing,
    fast: Vec<Option<Arc<Vec<u8>>>>,
) -> Vec<Substitute<'a>> {
    drawing
        .fragments
        .iter()
        .zip(fast)
        .filter_map(|(f, fast)| {
            Some(Substitute {
                embedded: &f.png,
                fast: fast?,
            })
        })
        .collect()
}

/// [`svg_to_png_with`]; `cull`: each strip leaves out the clipped elements wholly outside
/// it ([`clipped_rows`], [`culled_text`]; the same pixels, less work), else every strip
/// draws the whole tree.
fn render_png(svg: &str, width_px: u32, substitutes: &[Substitute], cull: bool) -> Result<Vec<u8>> {
    let err = |message: String| Error::Output {
        path: PathBuf::from("PNG preview"),
        message,
    };
    if width_px == 0 {
        return Err(err("the preview width must be at least 1 pixel".into()));
    }
    let svg = with_markers(svg, substitutes);
    let svg = svg.as_ref();
    // Parsed for bilinear resampling of the embedded rasters first; parsed again for
    // resvg's bicubic default when some raster would be enlarged (see `downscaled_only`).
    let parse = |text: &str, mode| parse_marked(text, substitutes, mode).map_err(err);
    let mut mode = usvg::ImageRendering::Smooth;
    let mut tree = parse(svg, mode)?;
    let size = tree.size();
    let (w, h) = (size.width() as f64, size.height() as f64);
    if !(w > 0.0 && h > 0.0) {
        return Err(err(format!("the SVG has no area ({w}×{h})")));
    }
    let scale = width_px as f64 / w;
    if !downscaled_only(tree.root(), scale as f32) {
        mode = usvg::ImageRendering::OptimizeQuality;
        tree = parse(svg, mode)?;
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
    // resvg draws a clipped element's whole layer whichever part of it the pixmap shows,
    // so each strip leaves out the clipped elements that fall wholly outside its rows.
    let clipped = (split > 0 && cull).then(|| clipped_rows(svg, &tree, transform.sy));
    let strip = |y0: u32, rows: u32| -> Option<Pixmap> {
        let mut part = Pixmap::new(width_px, rows)?;
        part.fill(Color::WHITE);
        let moved = transform.post_translate(0.0, -(y0 as f32));
        let culled = clipped
            .as_ref()
            .and_then(|c| culled_text(svg, c, y0 as f32, (y0 + rows) as f32))
            .and_then(|text| parse(&text, mode).ok());
        resvg::render(culled.as_ref().unwrap_or(&tree), moved, &mut part.as_mut());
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

/// The elements of `svg` clipped by one clip path, and the preview rows they can touch.
#[derive(Clone, Debug, PartialEq)]
struct Clipped {
    /// Byte ranges of the elements in `svg` (self-closing tags), in order.
    spans: Vec<std::ops::Range<usize>>,
    /// The rows (device pixels, `top ≤ bottom`) their layers span, margins included.
    top: f32,
    bottom: f32,
}

/// Margin round a clipped element's layer, device pixels: resvg grows a layer by 2 px on
/// every side (and rounds it outwards); the rest covers the rounding of the transforms.
const LAYER_MARGIN_PX: f32 = 4.0;

/// The clipped elements of `svg` that a strip may leave out, by clip path: for each clip
/// path `id` referenced in the parsed `tree`, the union of the layers of the groups it
/// clips (device rows at `sy` pixels per user unit), and the text of the elements with
/// `clip-path="url(#id)"`. A clip path is only listed when every such element is one
/// self-closing tag and there are as many as clipped groups in the tree (so what is left
/// out of the text is exactly what the listed layers draw).
///
/// resvg draws a clipped group as a layer (its layer bounding box, grown by 2 px and
/// rounded out) composited by a pixel-aligned rectangle: nothing outside those rows of the
/// pixmap changes, so leaving the group out of a strip that does not reach them gives the
/// same strip, bit for bit.
fn clipped_rows(svg: &str, tree: &usvg::Tree, sy: f32) -> Vec<Clipped> {
    use std::collections::BTreeMap;
    // id → (top, bottom, groups); an unbounded group makes the rows infinite.
    let mut rows: BTreeMap<String, (f32, f32, usize)> = BTreeMap::new();
    fn walk(g: &usvg::Group, sy: f32, rows: &mut BTreeMap<String, (f32, f32, usize)>) {
        for node in g.children() {
            if let usvg::Node::Group(child) = node {
                if let Some(clip) = child.clip_path() {
                    let (top, bottom) = child
                        .abs_layer_bounding_box()
                        .map_or((f32::NEG_INFINITY, f32::INFINITY), |b| {
                            (b.top() * sy, b.bottom() * sy)
                        });
                    let e = rows.entry(clip.id().to_string()).or_insert((
                        f32::INFINITY,
                        f32::NEG_INFINITY,
                        0,
                    ));
                    *e = (e.0.min(top), e.1.max(bottom), e.2 + 1);
                }
                walk(child, sy, rows);
            }
        }
    }
    walk(tree.root(), sy, &mut rows);
    rows.into_iter()
        .filter(|(id, _)| !id.is_empty())
        .filter_map(|(id, (top, bottom, groups))| {
            let spans = clip_references(svg, &id)?;
            (spans.len() == groups && top.is_finite() && bottom.is_finite()).then_some(Clipped {
                spans,
                top: top - LAYER_MARGIN_PX,
                bottom: bottom + LAYER_MARGIN_PX,
            })
        })
        .collect()
}

/// The byte ranges of the elements of `svg` carrying `clip-path="url(#id)"`, or `None` when
/// one of them is not a single self-closing tag.
fn clip_references(svg: &str, id: &str) -> Option<Vec<std::ops::Range<usize>>> {
    let attr = format!("clip-path=\"url(#{id})\"");
    let mut spans = Vec::new();
    for (at, _) in svg.match_indices(&attr) {
        // `<` cannot occur inside an attribute value; `>` can, so the tag must end `/>`
        // at its first `>`, else it is not taken.
        let start = svg[..at].rfind('<')?;
        let end = at + svg[at..].find('>')? + 1;
        let opens = svg[start + 1..].starts_with(|c: char| c.is_ascii_alphabetic());
        if !opens || !svg[..end].ends_with("/>") {
            return None;
        }
        spans.push(start..end);
    }
    Some(spans)
}

/// `svg` without the clipped elements whose rows lie wholly outside `y0..y1` (device rows),
/// or `None` when every one of them reaches the strip.
fn culled_text(svg: &str, clipped: &[Clipped], y0: f32, y1: f32) -> Option<String> {
    let mut out: Vec<&std::ops::Range<usize>> = clipped
        .iter()
        .filter(|c| c.bottom < y0 || c.top > y1)
        .flat_map(|c| &c.spans)
        .collect();
    if out.is_empty() {
        return None;
    }
    out.sort_by_key(|r| r.start);
    let mut text = String::with_capacity(svg.len());
    let mut from = 0;
    for r in out {
        text.push_str(&svg[from..r.start]);
        from = r.end;
    }
    text.push_str(&svg[from..]);
    Some(text)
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
/// adaptive filtering): a preview is written often and read once, so encoding speed matters
/// more than a slightly smaller file. On the white background every pixel is opaque, so the premultiplied pixels are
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
    use crate::develop::outline::Outline;
    use crate::drawing::tests::{covering, fragment, sheet};
    use crate::drawing::{Drawing, build_drawing};
    use crate::io::output::svg::to_svg_outlined as to_svg;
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

    /// The marked text holds no base64 of a substituted raster, only of one matching no
    /// substitute, and renders as the full text does.
    #[test]
    fn marked_text_drops_the_substituted_rasters() {
        use base64::Engine;
        let (d, _) = red_band();
        let svg = to_svg(&d);
        let f = &d.fragments[0];
        let img = image::load_from_memory(&f.png).expect("decode").to_rgba8();
        let (w, h) = img.dimensions();
        let fast = Arc::new(fast_decoding_png(img.as_raw(), w, h).expect("fast png"));
        let b64 = base64::engine::general_purpose::STANDARD.encode(&f.png);
        assert!(svg.contains(&b64));
        let unrelated = Substitute {
            embedded: b"not the embedded png",
            fast: Arc::new(Vec::new()),
        };
        let sub = Substitute {
            embedded: &f.png,
            fast,
        };
        let subs = [unrelated, sub];
        let marked_svg = with_markers(&svg, &subs);
        assert!(!marked_svg.contains(&b64));
        assert!(marked_svg.len() + b64.len() / 2 < svg.len());
        let marker = base64::engine::general_purpose::STANDARD.encode(b"potroll-substitute-1");
        assert_eq!(marked_svg.matches(&marker).count(), 1);
        assert!(matches!(
            with_markers(&svg, &subs[..1]),
            std::borrow::Cow::Borrowed(_)
        ));
        let plain = svg_to_png(&svg, 400).expect("png");
        assert_eq!(svg_to_png_with(&svg, 400, &subs).expect("png"), plain);
        assert!(marked(b"potroll-substitute-7", &subs).is_none());
        assert!(marked(b"potroll-substitute-1", &subs).is_some());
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

    /// Two clipped rasters with line art, one in each half of the sheet, a third across
    /// the cut: each strip leaves out the clipped elements of the fragment it does not
    /// reach, and the preview is the one of every strip drawing everything, bit for bit.
    #[test]
    fn strips_leave_out_what_they_do_not_reach_with_the_same_pixels() {
        let rect = |y0: f64, y1: f64| Outline::Rect {
            min: DVec2::new(-40.0, y0),
            max: DVec2::new(40.0, y1),
        };
        let outlines = [rect(0.0, 20.0), rect(0.0, 30.0), rect(0.0, 20.0)];
        let offsets = [DVec2::ZERO, DVec2::new(0.0, 45.0), DVec2::new(0.0, 100.0)];
        // A gradient raster a little larger than the outline (clipped), 0.5 units per px.
        let gradient = |h: f64| {
            let (w, rows) = (170u32, (h / 0.5) as u32 + 10);
            let rgba = (0..w * rows)
                .flat_map(|k| {
                    let (i, j) = (k % w, k / w);
                    [(i * 3 % 256) as u8, (j * 5 % 256) as u8, 120, 255]
                })
                .collect();
            Baked {
                width: w,
                height: rows,
                rgba,
                top_left: DVec2::new(-42.5, h + 2.5),
                px_size: 0.5,
            }
        };
        let baked = [gradient(20.0), gradient(30.0), gradient(20.0)];
        let frags: Vec<_> = (0..3).map(|k| fragment(k, outlines[k])).collect();
        let mut d =
            build_drawing(&frags, &outlines, &offsets, &baked, &sheet(1.0, 1.0)).expect("drawing");
        for f in &mut d.fragments {
            // A diamond of ink poking out of the outline (the clip cuts it).
            let c = f.image_min + 0.5 * f.image_size;
            f.overlay.traced = true;
            f.overlay.linework = vec![vec![
                c + DVec2::new(-45.0, 0.0),
                c + DVec2::new(0.0, 14.0),
                c + DVec2::new(45.0, 0.0),
                c + DVec2::new(0.0, -14.0),
            ]];
        }
        let svg = to_svg(&d);
        let width_px = 300;
        let culled = render_png(&svg, width_px, &[], true).expect("png");
        let whole = render_png(&svg, width_px, &[], false).expect("png");
        assert!(culled == whole, "culled strips differ from whole ones");
        // What was left out: the sheet is drawn y down, so fragment 2 (offset highest) is
        // at the top, fragment 0 at the bottom, fragment 1 across the cut.
        let tree = usvg::Tree::from_str(&svg, &usvg::Options::default()).expect("svg");
        let sy = width_px as f32 / tree.size().width();
        let clipped = clipped_rows(&svg, &tree, sy);
        assert_eq!(clipped.len(), 3, "{clipped:?}");
        for c in &clipped {
            // The image and the line art.
            assert_eq!(c.spans.len(), 2);
        }
        let height = (tree.size().height() * sy).round();
        let half = (height / 2.0).round();
        let top = culled_text(&svg, &clipped, 0.0, half + 8.0).expect("culled");
        let bottom = culled_text(&svg, &clipped, half - 8.0, height).expect("culled");
        for (text, gone, kept) in [(&top, 0, [1, 2]), (&bottom, 2, [0, 1])] {
            assert!(!text.contains(&format!("url(#clip-{gone})")));
            assert!(
                text.contains(&format!("id=\"clip-{gone}\"")),
                "the def stays"
            );
            for k in kept {
                assert_eq!(text.matches(&format!("url(#clip-{k})")).count(), 2);
            }
        }
        // A strip reaching everything leaves nothing out.
        assert_eq!(culled_text(&svg, &clipped, 0.0, height), None);
        // Elements that are not single self-closing tags are never taken.
        let open = r##"<svg><g clip-path="url(#c)"><rect/></g></svg>"##;
        assert_eq!(clip_references(open, "c"), None);
        let closed = r##"<svg><rect clip-path="url(#c)" x="1"/></svg>"##;
        let spans =
            clip_references(closed, "c").map(|v| v.iter().map(|r| (r.start, r.end)).collect());
        assert_eq!(spans, Some(vec![(5, 38)]));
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
