//! The sheet painted with tiny-skia straight from a [`Drawing`] and its baked rasters: the
//! PNG preview and the terminal's preview, without writing the outlined SVG, parsing it
//! back and decoding its embedded PNGs.
//!
//! The pixels are those resvg gives for [`crate::io::output::svg::to_svg_outlined`], bit
//! for bit (tested against it): the sheet is painted element by element in the document's
//! order, with the tiny-skia calls resvg makes for each and on the values usvg reads back:
//!
//! - every number is the one the SVG prints (`printed`: four decimals, then `f32`), the
//!   sheet's size the document's millimetres at 96 dpi and the root transform usvg's
//!   `viewBox` mapping (`xMidYMid meet`);
//! - outlines (arcs) go through svgtypes' path parser, which turns arcs into cubics as usvg
//!   does; polylines are built point for point;
//! - a clipped element (a decoration raster, a fragment's line art) is drawn on a layer the
//!   size of its bounding box within the clip's (grown by 2 px and rounded out), the clip
//!   drawn into a mask of that layer, and the layer composited, as resvg isolates a group
//!   with a `clip-path`;
//! - a raster is the baked RGBA premultiplied as tiny-skia's PNG decoder does it, drawn as a
//!   pattern over its pixel rectangle with the image's transform.

use crate::drawing::style::{
    ANNOTATION_MM, BAR_TEXT_MM, BAR_THICKNESS_MM, LABEL_HEIGHT_MM, PROFILE_LABEL_MM,
    PROFILE_TEXT_MM, RAMP_MM, SWATCH_MM, TITLE_TEXT_MM,
};
use crate::drawing::{Drawing, PathCmd, format_number, glyphs};
use crate::io::output::svg::overlay::{COLOUR_STROKE_MM, PATCH_STROKE_MM};
use crate::io::output::svg::{
    AXIS_DASH, BAR_STROKE_MM, OUTLINE_STROKE_MM, PROFILE_STROKE_MM, THIN_STROKE_MM, path_data,
};
use crate::raster::bake::Baked;
use glam::DVec2;
use std::sync::Arc;
use tiny_skia as sk;

/// The value a reader of the SVG gets for `v`: the number [`format_number`] prints (four
/// decimals at most), parsed. Computed without printing when `v·10⁴` is not within 10⁻³ of
/// a half (then `round(v·10⁴)/10⁴`, the correctly rounded quotient, is what parsing the
/// printed decimal gives); printed and parsed otherwise.
pub(crate) fn printed(v: f64) -> f64 {
    if !v.is_finite() {
        return 0.0;
    }
    let t = v * 1e4;
    if t.abs() < 1e12 && (t - t.floor() - 0.5).abs() > 1e-3 {
        let n = t.round();
        return if n == 0.0 { 0.0 } else { n / 1e4 };
    }
    format_number(v).parse().unwrap_or(0.0)
}

/// [`printed`] as the `f32` usvg keeps.
fn num(v: f64) -> f32 {
    printed(v) as f32
}

/// How a shape is filled or stroked: an opaque colour.
type Rgb = [u8; 3];

/// A path with its fill and stroke, as a `<path>` or `<rect>` of the document.
#[derive(Clone, Debug)]
struct Shape {
    path: sk::Path,
    fill: Option<(Rgb, sk::FillRule)>,
    stroke: Option<(Rgb, sk::Stroke)>,
}

/// What a clipped group holds.
#[derive(Clone, Debug)]
enum Content<'a> {
    /// A decoration raster, placed by `transform` (its pixels to user units).
    Raster {
        pixmap: Raster<'a>,
        transform: sk::Transform,
    },
    /// A filled shape (a fragment's line art).
    Shape(Shape),
}

/// One element of the sheet, in the document's order.
#[derive(Clone, Debug)]
enum Element<'a> {
    Shape(Shape),
    /// `content` clipped by `clip` (even-odd), drawn on a layer covering `bbox` (user units:
    /// the content's bounding box within the clip's, as usvg computes a layer's).
    Clipped {
        clip: sk::Path,
        content: Content<'a>,
        bbox: sk::NonZeroRect,
    },
}

/// A decoration raster as tiny-skia reads it (premultiplied RGBA).
#[derive(Clone, Debug)]
enum Raster<'a> {
    /// The baked bytes themselves: every pixel is opaque or transparent black, so they are
    /// premultiplied already.
    Baked(sk::PixmapRef<'a>),
    /// A premultiplied copy.
    Copy(Arc<sk::Pixmap>),
}

impl Raster<'_> {
    fn pixels(&self) -> sk::PixmapRef<'_> {
        match self {
            Raster::Baked(p) => *p,
            Raster::Copy(p) => p.as_ref().as_ref(),
        }
    }
}

/// The sheet ready to paint at any transform: its elements, its size in CSS pixels (the
/// document's millimetres at 96 dpi, usvg's `Tree::size`) and the map from its millimetres
/// to those pixels.
#[derive(Clone, Debug)]
pub struct SheetPainter<'a> {
    elements: Vec<Element<'a>>,
    size: sk::Size,
    root: sk::Transform,
}

/// How the rasters are resampled: bilinearly (`Smooth`) or bicubically (resvg's default).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resampling {
    /// Bilinear (`image-rendering: smooth`).
    Bilinear,
    /// Bicubic (`optimizeQuality`, usvg's default).
    Bicubic,
}

impl Resampling {
    fn quality(self) -> sk::FilterQuality {
        match self {
            Resampling::Bilinear => sk::FilterQuality::Bilinear,
            Resampling::Bicubic => sk::FilterQuality::Bicubic,
        }
    }
}

impl<'a> SheetPainter<'a> {
    /// The painter of `drawing`, whose fragment `k` is decorated with `baked[k]` (the
    /// rasters it was drawn from, in order; an empty one, or one missing, draws nothing
    /// there, as the SVG has no image for it).
    ///
    /// Returns `None` when the sheet has no area (as usvg refuses such a document).
    pub fn new(drawing: &Drawing, baked: &'a [Baked]) -> Option<SheetPainter<'a>> {
        use rayon::prelude::*;
        let pixmaps: Vec<Option<Raster<'a>>> = (0..drawing.fragments.len())
            .into_par_iter()
            .map(|k| baked.get(k).and_then(premultiplied))
            .collect();
        Self::with_rasters(drawing, pixmaps)
    }

    /// [`SheetPainter::new`] with the rasters ready (`None`: no image).
    fn with_rasters(
        drawing: &Drawing,
        pixmaps: Vec<Option<Raster<'a>>>,
    ) -> Option<SheetPainter<'a>> {
        let (w, h) = (num(drawing.width_mm), num(drawing.height_mm));
        // usvg: the width and height in mm at 96 dpi, the viewBox mapped onto them.
        let size = sk::Size::from_wh(w * 96.0 / 25.4, h * 96.0 / 25.4)?;
        let view_box = sk::NonZeroRect::from_xywh(0.0, 0.0, w, h)?;
        let (sx, sy) = (
            size.width() / view_box.width(),
            size.height() / view_box.height(),
        );
        let s = if sx > sy { sy } else { sx };
        let x = -view_box.x() * s;
        let y = -view_box.y() * s;
        let dw = size.width() - view_box.width() * s;
        let dh = size.height() - view_box.height() * s;
        let root = sk::Transform::from_row(s, 0.0, 0.0, s, x + dw / 2.0, y + dh / 2.0);
        let mut elements = Vec::new();
        let outlines: Vec<Option<sk::Path>> = drawing
            .fragments
            .iter()
            .map(|f| outline_path(&f.outline))
            .collect();
        // decoration
        for (k, f) in drawing.fragments.iter().enumerate() {
            let Some(pixmap) = pixmaps.get(k).cloned().flatten() else {
                continue;
            };
            let Some(rect) = sk::NonZeroRect::from_xywh(
                num(f.image_min.x),
                num(f.image_min.y),
                num(f.image_size.x),
                num(f.image_size.y),
            ) else {
                continue;
            };
            let (pw, ph) = (pixmap.pixels().width(), pixmap.pixels().height());
            let Some(actual) = sk::Size::from_wh(pw as f32, ph as f32) else {
                continue;
            };
            // preserveAspectRatio="none": the viewport's size at its corner.
            let view = rect.size().to_non_zero_rect(rect.x(), rect.y());
            let transform = sk::Transform::from_row(
                view.width() / actual.width(),
                0.0,
                0.0,
                view.height() / actual.height(),
                view.x(),
                view.y(),
            );
            let Some(own) = actual
                .to_rect(0.0, 0.0)
                .and_then(|r| r.to_non_zero_rect())
                .and_then(|r| r.transform(transform))
            else {
                continue;
            };
            push_clipped(
                &mut elements,
                outlines[k].as_ref(),
                own.to_rect(),
                Content::Raster { pixmap, transform },
            );
        }
        if let Some(legend) = &drawing.legend {
            for f in &drawing.fragments {
                for p in &f.overlay.distortion {
                    let mut b = Builder::default();
                    for t in &p.triangles {
                        b.polyline(t, true);
                    }
                    let mut stroke = stroke(PATCH_STROKE_MM, sk::LineCap::Butt);
                    stroke.line_join = sk::LineJoin::Round;
                    push_shape(
                        &mut elements,
                        b.finish(),
                        Some((p.colour, sk::FillRule::Winding)),
                        Some((p.colour, stroke)),
                    );
                }
            }
            for (corner, colour, _) in legend.swatches() {
                let rect = rect_path(corner, DVec2::new(SWATCH_MM, RAMP_MM));
                push_shape(
                    &mut elements,
                    rect,
                    Some((colour, sk::FillRule::Winding)),
                    None,
                );
            }
            let frame = rect_path(legend.origin, DVec2::new(legend.ramp_width(), RAMP_MM));
            let mut frame_stroke = stroke(0.15, sk::LineCap::Butt);
            frame_stroke.line_join = sk::LineJoin::Miter;
            push_shape(&mut elements, frame, None, Some((BLACK, frame_stroke)));
            for (text, centre) in legend.ticks() {
                push_text(&mut elements, &text, Anchor::Centre(centre), BAR_TEXT_MM);
            }
            let (text, centre) = legend.caption();
            push_text(&mut elements, &text, Anchor::Centre(centre), BAR_TEXT_MM);
        }
        if drawing.fragments.iter().any(|f| f.overlay.traced) {
            // As the SVG's `linework` layer: the principal inks filled black, by ink name in
            // order of first appearance, then the other colours outlined, by name likewise.
            let name_of = |f: &crate::drawing::DrawnFragment| {
                f.overlay
                    .ink
                    .as_ref()
                    .map_or_else(|| "ink".to_string(), |(n, _)| n.clone())
            };
            let mut filled: Vec<String> = Vec::new();
            let mut outlined: Vec<String> = Vec::new();
            for f in &drawing.fragments {
                if !f.overlay.linework.is_empty() && !filled.contains(&name_of(f)) {
                    filled.push(name_of(f));
                }
                for (name, _, loops) in &f.overlay.colours {
                    if !loops.is_empty() && !outlined.contains(name) {
                        outlined.push(name.clone());
                    }
                }
            }
            let loops_path = |loops: &[Vec<DVec2>]| {
                let mut b = Builder::default();
                for l in loops {
                    b.polyline(l, true);
                }
                b.finish().filter(|p| p.len() >= 2)
            };
            let push_ink = |elements: &mut Vec<Element<'a>>, k: usize, shape: Shape| {
                if pixmaps.get(k).is_none_or(Option::is_none) {
                    elements.push(Element::Shape(shape));
                    return;
                }
                // usvg's stroke bounding box: the stroked outline's (dashes left out).
                let own = match &shape.stroke {
                    Some((_, stroke)) => shape
                        .path
                        .stroke(stroke, 1.0)
                        .and_then(|p| p.compute_tight_bounds()),
                    None => None,
                }
                .or_else(|| shape.path.compute_tight_bounds());
                if let Some(own) = own {
                    push_clipped(elements, outlines[k].as_ref(), own, Content::Shape(shape));
                }
            };
            for name in &filled {
                for (k, f) in drawing.fragments.iter().enumerate() {
                    if f.overlay.linework.is_empty() || name_of(f) != *name {
                        continue;
                    }
                    let Some(path) = loops_path(&f.overlay.linework) else {
                        continue;
                    };
                    let shape = Shape {
                        path,
                        fill: Some((BLACK, sk::FillRule::EvenOdd)),
                        stroke: None,
                    };
                    push_ink(&mut elements, k, shape);
                }
            }
            for name in &outlined {
                for (k, f) in drawing.fragments.iter().enumerate() {
                    for (cname, rgb, loops) in &f.overlay.colours {
                        if cname != name || loops.is_empty() {
                            continue;
                        }
                        let Some(path) = loops_path(loops) else {
                            continue;
                        };
                        let mut outline = stroke(COLOUR_STROKE_MM, sk::LineCap::Butt);
                        outline.line_join = sk::LineJoin::Round;
                        let shape = Shape {
                            path,
                            fill: None,
                            stroke: Some((*rgb, outline)),
                        };
                        push_ink(&mut elements, k, shape);
                    }
                }
            }
        }
        for outline in &outlines {
            let stroke = round_stroke(OUTLINE_STROKE_MM);
            push_shape(&mut elements, outline.clone(), None, Some((BLACK, stroke)));
        }
        for f in &drawing.fragments {
            let text = f.label();
            push_text(
                &mut elements,
                &text,
                Anchor::Centre(f.label_at),
                LABEL_HEIGHT_MM,
            );
        }
        for f in &drawing.fragments {
            if let Some((text, centre)) = &f.overlay.annotation {
                push_text(&mut elements, text, Anchor::Centre(*centre), ANNOTATION_MM);
            }
        }
        if let Some(p) = &drawing.profile {
            let line = |points: &[DVec2], close: bool| {
                let mut b = Builder::default();
                b.polyline(points, close);
                b.finish()
            };
            if !p.section.is_empty() {
                push_shape(
                    &mut elements,
                    line(&p.section, true),
                    Some((BLACK, sk::FillRule::Winding)),
                    Some((BLACK, round_stroke(PROFILE_STROKE_MM))),
                );
            }
            if !p.section_line.is_empty() {
                push_shape(
                    &mut elements,
                    line(&p.section_line, false),
                    None,
                    Some((BLACK, round_stroke(2.0 * PROFILE_STROKE_MM))),
                );
            }
            push_shape(
                &mut elements,
                line(&p.silhouette, false),
                None,
                Some((BLACK, round_stroke(PROFILE_STROKE_MM))),
            );
            for lid in [&p.lid_outline, &p.lid_silhouette] {
                if !lid.is_empty() {
                    push_shape(
                        &mut elements,
                        line(lid, false),
                        None,
                        Some((BLACK, round_stroke(PROFILE_STROKE_MM))),
                    );
                }
            }
            let mut axis = round_stroke(THIN_STROKE_MM);
            axis.line_cap = sk::LineCap::Butt;
            let dashes: Vec<f32> = AXIS_DASH
                .split(' ')
                .filter_map(|d| d.parse::<f64>().ok())
                .map(|d| d as f32)
                .collect();
            axis.dash = sk::StrokeDash::new(dashes, 0.0);
            push_shape(
                &mut elements,
                line(&p.axis, false),
                None,
                Some((BLACK, axis)),
            );
            if !p.cuts.is_empty() {
                let mut b = Builder::default();
                for c in &p.cuts {
                    b.polyline(c, false);
                }
                push_shape(
                    &mut elements,
                    b.finish(),
                    None,
                    Some((BLACK, round_stroke(THIN_STROKE_MM))),
                );
            }
            for (text, at) in &p.labels {
                push_text(&mut elements, text, Anchor::Centre(*at), PROFILE_LABEL_MM);
            }
            for (text, at) in &p.texts {
                push_text(&mut elements, text, Anchor::Centre(*at), PROFILE_TEXT_MM);
            }
        }
        let bar = &drawing.scale_bar;
        let n = bar.divisions.max(1);
        let step = bar.length_mm / n as f64;
        let mut division_stroke = stroke(BAR_STROKE_MM, sk::LineCap::Butt);
        division_stroke.line_join = sk::LineJoin::Miter;
        for j in 0..n {
            let corner = DVec2::new(bar.origin.x + j as f64 * step, bar.origin.y);
            push_shape(
                &mut elements,
                rect_path(corner, DVec2::new(step, BAR_THICKNESS_MM)),
                Some((
                    if j % 2 == 0 { BLACK } else { WHITE },
                    sk::FillRule::Winding,
                )),
                Some((BLACK, division_stroke.clone())),
            );
        }
        push_text(
            &mut elements,
            &bar.label,
            Anchor::Centre(bar.label_centre()),
            BAR_TEXT_MM,
        );
        push_text(
            &mut elements,
            &bar.scale_label,
            Anchor::Centre(bar.scale_label_centre()),
            BAR_TEXT_MM,
        );
        if let Some(t) = &drawing.title_block {
            let (o, s) = (t.origin, t.size);
            let mut b = Builder::default();
            b.polyline(
                &[
                    o,
                    o + DVec2::new(s.x, 0.0),
                    o + s,
                    o + DVec2::new(0.0, s.y),
                    o,
                ],
                false,
            );
            for k in 1..t.rows.len() {
                let y = o.y + s.y * k as f64 / t.rows.len() as f64;
                b.polyline(&[DVec2::new(o.x, y), DVec2::new(o.x + s.x, y)], false);
            }
            b.polyline(
                &[
                    o + DVec2::new(t.label_width, 0.0),
                    o + DVec2::new(t.label_width, s.y),
                ],
                false,
            );
            let mut frame = stroke(THIN_STROKE_MM, sk::LineCap::Butt);
            frame.line_join = sk::LineJoin::Miter;
            push_shape(
                &mut elements,
                b.finish(),
                Some((WHITE, sk::FillRule::Winding)),
                Some((BLACK, frame)),
            );
            for (k, (label, value)) in t.rows.iter().enumerate() {
                for (column, text) in [(false, label), (true, value)] {
                    let at = t.text_at(k, column);
                    push_text(&mut elements, text, Anchor::Left(at), TITLE_TEXT_MM);
                }
            }
        }
        Some(SheetPainter {
            elements,
            size,
            root,
        })
    }

    /// The sheet's size in CSS pixels (its millimetres at 96 dpi), as usvg's `Tree::size`.
    pub fn size(&self) -> sk::Size {
        self.size
    }

    /// Is every raster drawn at most at its own size in both directions at `scale` device
    /// pixels per CSS pixel? (Then [`Resampling::Bilinear`] gives what bicubic does up to
    /// rounding; see `downscaled_only` in the PNG preview.)
    pub fn downscaled_only(&self, scale: f32) -> bool {
        self.elements.iter().all(|e| match e {
            Element::Clipped {
                content: Content::Raster { pixmap, transform },
                ..
            } => {
                let t = self.root.pre_concat(*transform);
                let (sx, sy) = (t.sx.hypot(t.ky) * scale, t.kx.hypot(t.sy) * scale);
                let (w, h) = (
                    pixmap.pixels().width() as f32,
                    pixmap.pixels().height() as f32,
                );
                w * sx <= w && h * sy <= h
            }
            _ => true,
        })
    }

    /// Paints the sheet onto `pixmap` with `transform` from CSS pixels to device pixels (as
    /// `resvg::render` does), the rasters resampled by `resampling`. Elements whose layer
    /// would fall wholly outside the pixmap's rows are skipped (they would change nothing).
    pub fn paint(
        &self,
        transform: sk::Transform,
        resampling: Resampling,
        pixmap: &mut sk::PixmapMut,
    ) {
        let (pw, ph) = (pixmap.width(), pixmap.height());
        let max_layer = sk::IntRect::from_xywh(
            i32::try_from(pw).unwrap_or(i32::MAX).saturating_mul(-2),
            i32::try_from(ph).unwrap_or(i32::MAX).saturating_mul(-2),
            pw.saturating_mul(5),
            ph.saturating_mul(5),
        )
        .and_then(|r| r.to_rect().round_out());
        let ts = transform.pre_concat(self.root);
        for e in &self.elements {
            match e {
                Element::Shape(shape) => draw_shape(shape, sk::BlendMode::SourceOver, ts, pixmap),
                Element::Clipped {
                    clip,
                    content,
                    bbox,
                } => {
                    if let Some(max_layer) = max_layer {
                        let quality = resampling.quality();
                        draw_clipped(clip, content, *bbox, quality, max_layer, ts, pixmap);
                    }
                }
            }
        }
    }
}

/// A clipped group as resvg draws it: a layer over the group's box (grown by 2 px, rounded
/// out, kept within `max_layer`), the content drawn on it, the clip's mask applied, the
/// layer composited.
fn draw_clipped(
    clip: &sk::Path,
    content: &Content<'_>,
    bbox: sk::NonZeroRect,
    quality: sk::FilterQuality,
    max_layer: sk::IntRect,
    ts: sk::Transform,
    pixmap: &mut sk::PixmapMut,
) -> Option<()> {
    let bbox = bbox.transform(ts)?;
    let layer = sk::IntRect::from_xywh(
        (bbox.x().floor() as i32).checked_sub(2)?,
        (bbox.y().floor() as i32).checked_sub(2)?,
        (bbox.width().ceil() as u32).checked_add(4)?,
        (bbox.height().ceil() as u32).checked_add(4)?,
    )?;
    let layer = fit_to(layer, max_layer)?;
    // Nothing outside the layer's rows changes: a layer off the pixmap is skipped.
    if layer.bottom() <= 0
        || layer.top() >= pixmap.height() as i32
        || layer.right() <= 0
        || layer.left() >= pixmap.width() as i32
    {
        return Some(());
    }
    let (dx, dy) = (
        bbox.x() - (bbox.x() - layer.x() as f32),
        bbox.y() - (bbox.y() - layer.y() as f32),
    );
    let ts = sk::Transform::from_translate(-dx, -dy).pre_concat(ts);
    let mut sub = sk::Pixmap::new(layer.width(), layer.height())?;
    match content {
        Content::Raster {
            pixmap: raster,
            transform,
        } => {
            let raster = raster.pixels();
            let rect = sk::Size::from_wh(raster.width() as f32, raster.height() as f32)?
                .to_rect(0.0, 0.0)?;
            let paint = sk::Paint {
                shader: sk::Pattern::new(
                    raster,
                    sk::SpreadMode::Pad,
                    quality,
                    1.0,
                    sk::Transform::default(),
                ),
                ..sk::Paint::default()
            };
            sub.fill_rect(rect, &paint, ts.pre_concat(*transform), None);
        }
        Content::Shape(shape) => {
            draw_shape(shape, sk::BlendMode::SourceOver, ts, &mut sub.as_mut());
        }
    }
    let mut mask_pixmap = sk::Pixmap::new(sub.width(), sub.height())?;
    mask_pixmap.fill(sk::Color::BLACK);
    let clip_shape = Shape {
        path: clip.clone(),
        fill: Some(([0, 0, 0], sk::FillRule::EvenOdd)),
        stroke: None,
    };
    fill_shape(
        &clip_shape,
        sk::BlendMode::Clear,
        ts,
        &mut mask_pixmap.as_mut(),
    );
    let mut mask = sk::Mask::from_pixmap(mask_pixmap.as_ref(), sk::MaskType::Alpha);
    mask.invert();
    sub.apply_mask(&mask);
    composite(&sub, layer.x(), layer.y(), pixmap);
    Some(())
}

/// One channel of tiny-skia's high-precision source-over: `d·(1 − sa) + s` on `v/255`
/// values in `f32`, clamped to `0..=1`, scaled by 255 and rounded to the nearest (ties to
/// even, as its SIMD conversion does).
#[inline(always)]
fn over(s: u8, sa: u8, d: u8) -> u8 {
    const F: f32 = 1.0 / 255.0;
    let (s, sa, d) = (s as f32 * F, sa as f32 * F, d as f32 * F);
    let v = d * (1.0 - sa) + s;
    (v.clamp(0.0, 1.0) * 255.0).round_ties_even() as u8
}

/// `layer` (premultiplied) composited source-over onto `pixmap` with its top-left corner at
/// pixel `(x, y)`, as resvg composites a layer: a pattern of it at that integer offset
/// (sampled nearest, tiny-skia's reduction of bilinear at an integer translation) filling
/// the pixel-aligned rectangle it covers, through tiny-skia's high-precision pipeline
/// ([`over`] on every channel). A transparent layer pixel leaves the pixel as it is and an
/// opaque one replaces it: what [`over`] gives there (tested on every value).
fn composite(layer: &sk::Pixmap, x: i32, y: i32, pixmap: &mut sk::PixmapMut) {
    let (pw, ph) = (pixmap.width() as i64, pixmap.height() as i64);
    let (lw, lh) = (layer.width() as i64, layer.height() as i64);
    let (x, y) = (x as i64, y as i64);
    let (x0, x1) = (x.max(0), (x + lw).min(pw));
    let (y0, y1) = (y.max(0), (y + lh).min(ph));
    if x0 >= x1 || y0 >= y1 {
        return;
    }
    let n = (x1 - x0) as usize * 4;
    let src = layer.data();
    let dst = pixmap.data_mut();
    for row in y0..y1 {
        let from = (((row - y) * lw + (x0 - x)) * 4) as usize;
        let to = ((row * pw + x0) * 4) as usize;
        for (s, d) in src[from..from + n]
            .chunks_exact(4)
            .zip(dst[to..to + n].chunks_exact_mut(4))
        {
            match s[3] {
                0 if s == [0, 0, 0, 0] => {}
                255 => d.copy_from_slice(s),
                sa => {
                    for c in 0..4 {
                        d[c] = over(s[c], sa, d[c]);
                    }
                }
            }
        }
    }
}

/// `r` cut to `bounds` (resvg's `fit_to_rect`).
fn fit_to(r: sk::IntRect, bounds: sk::IntRect) -> Option<sk::IntRect> {
    sk::IntRect::from_ltrb(
        r.left().max(bounds.left()),
        r.top().max(bounds.top()),
        r.right().min(bounds.right()),
        r.bottom().min(bounds.bottom()),
    )
}

/// A shape filled, then stroked.
fn draw_shape(shape: &Shape, blend: sk::BlendMode, ts: sk::Transform, pixmap: &mut sk::PixmapMut) {
    fill_shape(shape, blend, ts, pixmap);
    if let Some((rgb, stroke)) = &shape.stroke {
        let mut paint = sk::Paint::default();
        paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
        paint.anti_alias = true;
        paint.blend_mode = blend;
        pixmap.stroke_path(&shape.path, &paint, stroke, ts, None);
    }
}

/// A shape's fill (none for a path without area: a horizontal or vertical line).
fn fill_shape(shape: &Shape, blend: sk::BlendMode, ts: sk::Transform, pixmap: &mut sk::PixmapMut) {
    let Some((rgb, rule)) = shape.fill else {
        return;
    };
    let bounds = shape.path.bounds();
    if bounds.width() == 0.0 || bounds.height() == 0.0 {
        return;
    }
    let mut paint = sk::Paint::default();
    paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    paint.anti_alias = true;
    paint.blend_mode = blend;
    pixmap.fill_path(&shape.path, &paint, rule, ts, None);
}

const BLACK: Rgb = [0, 0, 0];
const WHITE: Rgb = [255, 255, 255];

/// A stroke `width_mm` wide with `cap`, mitred joins (SVG's defaults otherwise).
fn stroke(width_mm: f64, cap: sk::LineCap) -> sk::Stroke {
    sk::Stroke {
        width: num(width_mm),
        miter_limit: 4.0,
        line_cap: cap,
        line_join: sk::LineJoin::Miter,
        dash: None,
    }
}

/// A stroke `width_mm` wide with round caps and joins.
fn round_stroke(width_mm: f64) -> sk::Stroke {
    let mut s = stroke(width_mm, sk::LineCap::Round);
    s.line_join = sk::LineJoin::Round;
    s
}

/// Adds a shape, unless its path is missing (empty data: usvg leaves such an element out)
/// or draws nothing.
fn push_shape(
    elements: &mut Vec<Element<'_>>,
    path: Option<sk::Path>,
    fill: Option<(Rgb, sk::FillRule)>,
    stroke: Option<(Rgb, sk::Stroke)>,
) {
    let Some(path) = path.filter(|p| p.len() >= 2) else {
        return;
    };
    if fill.is_none() && stroke.is_none() {
        return;
    }
    elements.push(Element::Shape(Shape { path, fill, stroke }));
}

/// Adds `content` (whose own box is `own`, user units) clipped by `clip`: its layer box is
/// `own` within the clip's tight bounds (usvg's layer bounding box). Nothing is added
/// without a clip path or when the two boxes do not meet (usvg then has no layer either).
fn push_clipped<'a>(
    elements: &mut Vec<Element<'a>>,
    clip: Option<&sk::Path>,
    own: sk::Rect,
    content: Content<'a>,
) {
    let Some(clip) = clip else {
        return;
    };
    let Some(bbox) = clip
        .compute_tight_bounds()
        .and_then(|c| own.intersect(&c))
        .and_then(|r| r.to_non_zero_rect())
    else {
        return;
    };
    elements.push(Element::Clipped {
        clip: clip.clone(),
        content,
        bbox,
    });
}

/// Where a text goes (as in the SVG writer).
#[derive(Clone, Copy, Debug)]
enum Anchor {
    Centre(DVec2),
    Left(DVec2),
}

/// A text as the outlined SVG draws it: its glyph strokes stroked white three times as wide
/// (the halo), then black.
fn push_text(elements: &mut Vec<Element<'_>>, text: &str, anchor: Anchor, height_mm: f64) {
    let strokes = match anchor {
        Anchor::Centre(c) => glyphs::centred_strokes(text, c, height_mm),
        Anchor::Left(p) => glyphs::text_strokes(text, p.x, p.y, height_mm),
    };
    let mut b = Builder::default();
    for s in &strokes {
        b.polyline(s, false);
    }
    let Some(path) = b.finish() else {
        return;
    };
    let width = glyphs::stroke_width(height_mm);
    for (rgb, w) in [(WHITE, 3.0 * width), (BLACK, width)] {
        push_shape(
            elements,
            Some(path.clone()),
            None,
            Some((rgb, round_stroke(w))),
        );
    }
}

/// The rectangle `corner + size` as usvg builds a `<rect>` (its lengths as printed).
fn rect_path(corner: DVec2, size: DVec2) -> Option<sk::Path> {
    let (w, h) = (num(size.x), num(size.y));
    if !(w > 0.0 && h > 0.0) {
        return None;
    }
    sk::Rect::from_xywh(num(corner.x), num(corner.y), w, h).map(sk::PathBuilder::from_rect)
}

/// An outline (arcs and all) as usvg reads its path data: svgtypes turns each arc into
/// cubics, every number as printed.
fn outline_path(cmds: &[PathCmd]) -> Option<sk::Path> {
    let d = path_data(cmds);
    let mut b = sk::PathBuilder::new();
    for segment in svgtypes::SimplifyingPathParser::from(d.as_str()) {
        let Ok(segment) = segment else {
            break;
        };
        match segment {
            svgtypes::SimplePathSegment::MoveTo { x, y } => b.move_to(x as f32, y as f32),
            svgtypes::SimplePathSegment::LineTo { x, y } => b.line_to(x as f32, y as f32),
            svgtypes::SimplePathSegment::Quadratic { x1, y1, x, y } => {
                b.quad_to(x1 as f32, y1 as f32, x as f32, y as f32);
            }
            svgtypes::SimplePathSegment::CurveTo {
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => b.cubic_to(
                x1 as f32, y1 as f32, x2 as f32, y2 as f32, x as f32, y as f32,
            ),
            svgtypes::SimplePathSegment::ClosePath => b.close(),
        }
    }
    b.finish()
}

/// Polylines built as usvg reads `M … L … [Z]` path data.
#[derive(Default)]
struct Builder {
    path: sk::PathBuilder,
}

impl Builder {
    /// `points` as one subpath, closed when `close` (an empty one: only its `Z`, which
    /// svgtypes drops after another or before any `M`).
    fn polyline(&mut self, points: &[DVec2], close: bool) {
        for (i, p) in points.iter().enumerate() {
            let (x, y) = (num(p.x), num(p.y));
            if i == 0 {
                self.path.move_to(x, y);
            } else {
                self.path.line_to(x, y);
            }
        }
        if close && !self.path.is_empty() {
            self.path.close();
        }
    }

    fn finish(self) -> Option<sk::Path> {
        self.path.finish()
    }
}

/// `baked` premultiplied as tiny-skia's PNG decoder does: the bytes themselves when every
/// pixel is opaque or transparent black (the usual case), else a copy (`None` for an empty
/// raster or a buffer that does not match its size).
fn premultiplied(baked: &Baked) -> Option<Raster<'_>> {
    let size = sk::IntSize::from_wh(baked.width, baked.height)?;
    if baked.rgba.len() != 4 * baked.width as usize * baked.height as usize {
        return None;
    }
    if baked
        .rgba
        .chunks_exact(4)
        .all(|p| p[3] == 255 || p == [0, 0, 0, 0])
    {
        return sk::PixmapRef::from_bytes(&baked.rgba, baked.width, baked.height)
            .map(Raster::Baked);
    }
    let mut data = baked.rgba.clone();
    for p in data.chunks_exact_mut(4) {
        let a = p[3];
        if a != 255 {
            let c = sk::ColorU8::from_rgba(p[0], p[1], p[2], a).premultiply();
            p[0] = c.red();
            p[1] = c.green();
            p[2] = c.blue();
        }
    }
    sk::Pixmap::from_vec(data, size).map(|p| Raster::Copy(Arc::new(p)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortcuts of [`composite`] are [`over`]'s values: a transparent black pixel
    /// leaves every value as it is, an opaque one replaces it.
    #[test]
    fn over_keeps_and_replaces_exactly() {
        for d in 0..=255u8 {
            assert_eq!(over(0, 0, d), d);
            for s in 0..=255u8 {
                assert_eq!(over(s, 255, d), s, "s {s}, d {d}");
            }
        }
    }

    /// The value read back is the printed number's, on values near and at the ties of the
    /// fourth decimal, of every magnitude and sign, and on the non-finite ones.
    #[test]
    fn printed_is_what_the_svg_reads_back() {
        let parsed = |v: f64| -> f64 { format_number(v).parse().expect("a number") };
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..200_000 {
            let r = next();
            let mantissa = (r >> 11) as f64 / (1u64 << 53) as f64;
            let v = (mantissa - 0.5) * 10f64.powi((r % 9) as i32);
            assert_eq!(printed(v).to_bits(), parsed(v).to_bits(), "{v:e}");
            // Ties and their neighbours: k/20000 and one ulp either side.
            let tie = (next() % 4_000_000) as f64 / 20_000.0 - 100.0;
            for t in [tie, tie.next_up(), tie.next_down()] {
                assert_eq!(printed(t).to_bits(), parsed(t).to_bits(), "{t:e}");
            }
        }
        for v in [0.0, -0.0, -0.00004, 1e13, -3e15, f64::NAN, f64::INFINITY] {
            assert_eq!(printed(v).to_bits(), parsed(v).to_bits(), "{v:e}");
        }
    }
}
