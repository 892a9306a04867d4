//! The SVG writer: a [`crate::drawing::Drawing`] to an SVG document (layers for Inkscape).
//!
//! The document is in millimetres (`width="…mm"`, `viewBox` in mm) with four top-level
//! Inkscape layers, bottom to top:
//!
//! - `decoration`: one `<image>` per fragment (PNG data URI in `xlink:href`, which Inkscape 1.2
//!   needs), clipped by the fragment's exact outline (`<clipPath>` in `<defs>`, even-odd);
//! - `outlines`: the exact outlines, stroke only, arcs as `A` commands;
//! - `labels`: the fragment numbers;
//! - `profile` (on a sheet): the section (left half, filled black; or the outer wall as a
//!   line for a scan without an inner wall), the exterior silhouette (right half), the axis
//!   (dash-dot), the cut planes with the fragment numbers, the rim diameter and the height;
//! - `scale-bar`: the alternating bar, its length and the drawing's scale;
//! - `title-block` (on a sheet): file, scale, date and ε in a framed table.
//!
//! Layers other stages add per fragment (vector line work, the distortion map) go between
//! `decoration` and `outlines`; sheet furniture stays on top.
//!
//! Texts are written as `<text>` in [`TEXT_FONT`] (each over a white-stroked copy, its halo),
//! so that Illustrator and Inkscape see words an illustrator can edit; each text group also
//! carries the string as its `<title>` and `inkscape:label`. The PNG preview, the PDF and the
//! terminal's preview are rendered from [`to_svg_outlined`], the same document with the texts
//! as stroked paths of the stroke font of [`crate::drawing::glyphs`]: resvg is built without
//! text support (a font database and shaping would add to the build and make pixels depend on
//! the machine's fonts), and the stroke font is sized to the same cap height and placement, so
//! the words in an editor fall where the preview shows them.
//!
//! Only presentation attributes are used (no `<style>`, no `style=`), colours are 6-digit hex,
//! numbers go through [`format_number`] (≤ 4 decimals, deterministic). Attributes are printed
//! sorted by name, so equal drawings give equal bytes.

use crate::drawing::sheet::{DrawnProfile, TitleBlock};
use crate::drawing::style::{
    BAR_TEXT_MM, BAR_THICKNESS_MM, LABEL_HEIGHT_MM, PROFILE_LABEL_MM, PROFILE_TEXT_MM,
    TITLE_TEXT_MM,
};
use crate::drawing::{Drawing, DrawnFragment, PathCmd, ScaleBar, format_number, glyphs};
use base64::Engine;
use glam::DVec2;
use svg::Document;
use svg::node::element::{
    ClipPath, Definitions, Group, Image, Path, Rectangle, Text as SvgText, Title,
};

pub(crate) mod overlay;

pub(crate) const BLACK: &str = "#000000";
pub(crate) const WHITE: &str = "#ffffff";
/// Stroke width of the outlines, mm.
pub(crate) const OUTLINE_STROKE_MM: f64 = 0.25;
/// Stroke width of the scale bar's frame and divisions, mm.
pub(crate) const BAR_STROKE_MM: f64 = 0.15;
/// Stroke width of the profile's section line and silhouette, mm.
pub(crate) const PROFILE_STROKE_MM: f64 = 0.35;
/// Stroke width of the axis, the cut planes and the title block's frame, mm.
pub(crate) const THIN_STROKE_MM: f64 = 0.18;
/// Dash-dot pattern of the axis, mm: long dash, gap, dot, gap.
pub(crate) const AXIS_DASH: &str = "6 1.5 0.6 1.5";

/// The SVG document for `drawing`, as a string.
///
/// The rasters' base64 text goes in last: the document is written with a short stand-in in
/// each image's `xlink:href` and the base64 written in its place, so
/// the megabytes of it are not copied through the writer's attribute escaping (base64 has
/// nothing to escape: the same bytes). When a stand-in is not found exactly once (a title
/// could hold the same text), the document is written with the data in place instead.
pub fn to_svg(drawing: &Drawing) -> String {
    svg_with(drawing, Texts::Editable)
}

/// [`to_svg`] with every text drawn as stroked glyphs instead of `<text>`: the document the
/// PNG preview, the PDF and the terminal's preview are rendered from (resvg is built without
/// text support, and the strokes look the same everywhere).
pub fn to_svg_outlined(drawing: &Drawing) -> String {
    svg_with(drawing, Texts::Outlined)
}

fn svg_with(drawing: &Drawing, texts: Texts) -> String {
    let text = document(drawing, true, texts);
    splice_rasters(&text, drawing).unwrap_or_else(|| document(drawing, false, texts))
}

/// How the document writes its texts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Texts {
    /// As `<text>` in [`TEXT_FONT`] over a white halo: words an illustrator edits.
    Editable,
    /// As the stroked glyphs of [`crate::drawing::glyphs`].
    Outlined,
}

/// The font family of the editable texts: common sans-serif faces, the generic last.
pub const TEXT_FONT: &str = "DejaVu Sans, Arial, Helvetica, sans-serif";

/// A sans-serif face's cap height as a share of its font size (DejaVu Sans 0.73, Arial
/// 0.716): the font size that gives the stroke font's cap height.
const CAP_HEIGHT_EM: f64 = 0.72;

/// Where a text goes: its ink box centred on a point, or its left end on a baseline.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Anchor {
    Centre(DVec2),
    Left(DVec2),
}

/// The href of fragment `k`'s image while the document is written
/// ([`to_svg`]); no base64 text holds `-`.
fn href_stand_in(k: usize) -> String {
    format!("data:image/png;base64,potroll-raster-{k}-")
}

/// `text` (the document with stand-ins) with each stand-in replaced by its raster's
/// base64 text, or None when one does not occur exactly once.
fn splice_rasters(text: &str, drawing: &Drawing) -> Option<String> {
    let engine = &base64::engine::general_purpose::STANDARD;
    let mut at = Vec::new();
    let mut extra = 0;
    for (k, f) in drawing.fragments.iter().enumerate() {
        if f.png.is_empty() {
            continue;
        }
        let key = format!("\"{}\"", href_stand_in(k));
        let mut found = text.match_indices(&key);
        let (i, _) = found.next()?;
        if found.next().is_some() {
            return None;
        }
        at.push((i + 1, key.len() - 2, &f.png));
        extra += base64::encoded_len(f.png.len(), true)?;
    }
    at.sort_by_key(|&(i, ..)| i);
    let mut out = String::with_capacity(text.len() + extra);
    let mut from = 0;
    for (i, len, png) in at {
        out.push_str(&text[from..i]);
        out.push_str("data:image/png;base64,");
        engine.encode_string(png, &mut out);
        from = i + len;
    }
    out.push_str(&text[from..]);
    Some(out)
}

/// The document of [`to_svg`]; `stand_ins`: each image's href is [`href_stand_in`] instead
/// of its data.
fn document(drawing: &Drawing, stand_ins: bool, texts: Texts) -> String {
    let (w, h) = (
        format_number(drawing.width_mm),
        format_number(drawing.height_mm),
    );
    let mut doc = Document::new()
        .set("version", "1.1")
        .set("xmlns:xlink", "http://www.w3.org/1999/xlink")
        .set(
            "xmlns:inkscape",
            "http://www.inkscape.org/namespaces/inkscape",
        )
        .set("width", format!("{w}mm"))
        .set("height", format!("{h}mm"))
        .set("viewBox", format!("0 0 {w} {h}"));
    if !drawing.title.is_empty() {
        doc = doc.add(Title::new(drawing.title.as_str()));
    }

    let mut defs = Definitions::new();
    let mut decoration = layer("decoration");
    for (k, f) in drawing.fragments.iter().enumerate() {
        if f.png.is_empty() {
            continue;
        }
        defs = defs.add(
            ClipPath::new()
                .set("id", format!("clip-{k}"))
                .set("clipPathUnits", "userSpaceOnUse")
                .add(
                    Path::new()
                        .set("d", path_data(&f.outline))
                        .set("clip-rule", "evenodd"),
                ),
        );
        decoration = decoration.add(image(k, f, stand_ins));
    }
    doc = doc.add(defs).add(decoration);
    if let Some(g) = overlay::distortion_layer(drawing, texts) {
        doc = doc.add(g);
    }
    if let Some(g) = overlay::linework_layer(drawing) {
        doc = doc.add(g);
    }

    let mut outlines = layer("outlines")
        .set("fill", "none")
        .set("stroke", BLACK)
        .set("stroke-width", format_number(OUTLINE_STROKE_MM))
        .set("stroke-linejoin", "round")
        .set("stroke-linecap", "round");
    for (k, f) in drawing.fragments.iter().enumerate() {
        outlines = outlines.add(
            Path::new()
                .set("id", format!("outline-{k}"))
                .set("inkscape:label", format!("fragment {}", f.index))
                .set("fill-rule", "evenodd")
                .set("d", path_data(&f.outline)),
        );
    }
    doc = doc.add(outlines);

    let mut labels = layer("labels");
    for (k, f) in drawing.fragments.iter().enumerate() {
        let text = f.label();
        labels = labels.add(text_group(
            format!("label-{k}"),
            &text,
            Anchor::Centre(f.label_at),
            LABEL_HEIGHT_MM,
            texts,
        ));
    }
    let labels = overlay::annotations(labels, drawing, texts);
    doc = doc.add(labels);
    if let Some(p) = &drawing.profile {
        doc = doc.add(profile_layer(p, texts));
    }
    doc = doc.add(scale_bar(&drawing.scale_bar, texts));
    if let Some(t) = &drawing.title_block {
        doc = doc.add(title_block(t, texts));
    }
    doc.to_string()
}

/// An open (`close = false`) or closed polyline as path data.
fn line_data(points: &[DVec2], close: bool) -> String {
    let mut d = polyline_data(std::slice::from_ref(&points.to_vec()));
    if close && !points.is_empty() {
        d.push_str(" Z");
    }
    d
}

/// The `profile` layer (see the module doc).
fn profile_layer(p: &DrawnProfile, texts: Texts) -> Group {
    let mut g = layer("profile")
        .set("fill", "none")
        .set("stroke", BLACK)
        .set("stroke-linejoin", "round")
        .set("stroke-linecap", "round");
    if !p.section.is_empty() {
        g = g.add(
            Path::new()
                .set("id", "profile-section")
                .set("inkscape:label", "section")
                .set("fill", BLACK)
                .set("stroke-width", format_number(PROFILE_STROKE_MM))
                .set("d", line_data(&p.section, true)),
        );
    }
    if !p.section_line.is_empty() {
        g = g.add(
            Path::new()
                .set("id", "profile-section")
                .set("inkscape:label", "section (outer wall)")
                .set("stroke-width", format_number(2.0 * PROFILE_STROKE_MM))
                .set("d", line_data(&p.section_line, false)),
        );
    }
    g = g.add(
        Path::new()
            .set("id", "profile-silhouette")
            .set("inkscape:label", "exterior")
            .set("stroke-width", format_number(PROFILE_STROKE_MM))
            .set("d", line_data(&p.silhouette, false)),
    );
    for (id, label, line) in [
        ("profile-lid-left", "lid (left half)", &p.lid_outline),
        ("profile-lid-right", "lid (right half)", &p.lid_silhouette),
    ] {
        if !line.is_empty() {
            g = g.add(
                Path::new()
                    .set("id", id)
                    .set("inkscape:label", label)
                    .set("stroke-width", format_number(PROFILE_STROKE_MM))
                    .set("d", line_data(line, false)),
            );
        }
    }
    g = g.add(
        Path::new()
            .set("id", "profile-axis")
            .set("inkscape:label", "axis")
            .set("stroke-width", format_number(THIN_STROKE_MM))
            .set("stroke-linecap", "butt")
            .set("stroke-dasharray", AXIS_DASH)
            .set("d", line_data(&p.axis, false)),
    );
    let cuts: Vec<Vec<DVec2>> = p.cuts.iter().map(|c| c.to_vec()).collect();
    if !cuts.is_empty() {
        g = g.add(
            Path::new()
                .set("id", "profile-cuts")
                .set("inkscape:label", "cut planes")
                .set("stroke-width", format_number(THIN_STROKE_MM))
                .set("d", polyline_data(&cuts)),
        );
    }
    for (k, (text, at)) in p.labels.iter().enumerate() {
        g = g.add(text_group(
            format!("profile-label-{k}"),
            text,
            Anchor::Centre(*at),
            PROFILE_LABEL_MM,
            texts,
        ));
    }
    for (k, (text, at)) in p.texts.iter().enumerate() {
        g = g.add(text_group(
            format!("profile-text-{k}"),
            text,
            Anchor::Centre(*at),
            PROFILE_TEXT_MM,
            texts,
        ));
    }
    g
}

/// The `title-block` layer: a frame with a rule under every row and between the columns.
fn title_block(t: &TitleBlock, texts: Texts) -> Group {
    let mut g = layer("title-block");
    let (o, s) = (t.origin, t.size);
    let mut rules = vec![vec![
        o,
        o + DVec2::new(s.x, 0.0),
        o + s,
        o + DVec2::new(0.0, s.y),
        o,
    ]];
    for k in 1..t.rows.len() {
        let y = o.y + s.y * k as f64 / t.rows.len() as f64;
        rules.push(vec![DVec2::new(o.x, y), DVec2::new(o.x + s.x, y)]);
    }
    rules.push(vec![
        o + DVec2::new(t.label_width, 0.0),
        o + DVec2::new(t.label_width, s.y),
    ]);
    g = g.add(
        Path::new()
            .set("id", "title-block-frame")
            .set("fill", WHITE)
            .set("stroke", BLACK)
            .set("stroke-width", format_number(THIN_STROKE_MM))
            .set("d", polyline_data(&rules)),
    );
    for (k, (label, value)) in t.rows.iter().enumerate() {
        for (column, text) in [(false, label), (true, value)] {
            let at = t.text_at(k, column);
            g = g.add(text_group(
                format!("title-{k}-{}", if column { "value" } else { "label" }),
                text,
                Anchor::Left(at),
                TITLE_TEXT_MM,
                texts,
            ));
        }
    }
    g
}

/// A top-level Inkscape layer.
fn layer(name: &str) -> Group {
    Group::new()
        .set("id", name)
        .set("inkscape:groupmode", "layer")
        .set("inkscape:label", name)
}

/// The decoration image of fragment `k`, clipped by `clip-k`; its href [`href_stand_in`]
/// when `stand_in`, else the PNG's data.
fn image(k: usize, f: &DrawnFragment, stand_in: bool) -> Image {
    let href = if stand_in {
        href_stand_in(k)
    } else {
        let b64 = base64::engine::general_purpose::STANDARD.encode(&f.png);
        format!("data:image/png;base64,{b64}")
    };
    Image::new()
        .set("id", format!("decoration-{k}"))
        .set("inkscape:label", format!("fragment {}", f.index))
        .set("x", format_number(f.image_min.x))
        .set("y", format_number(f.image_min.y))
        .set("width", format_number(f.image_size.x))
        .set("height", format_number(f.image_size.y))
        .set("preserveAspectRatio", "none")
        .set("clip-path", format!("url(#clip-{k})"))
        .set("xlink:href", href)
}

/// A text with a white halo underneath (legible over the decoration), at `anchor`, cap
/// height `height_mm`: as `<text>` (the halo a copy stroked white under it) or as stroked
/// glyphs ([`Texts`]). The string itself is kept as `<title>` and `inkscape:label` either way.
pub(crate) fn text_group(
    id: String,
    text: &str,
    anchor: Anchor,
    height_mm: f64,
    texts: Texts,
) -> Group {
    let width = glyphs::stroke_width(height_mm);
    let g = Group::new()
        .set("id", id)
        .set("inkscape:label", text)
        .add(Title::new(text));
    match texts {
        Texts::Outlined => {
            let strokes = match anchor {
                Anchor::Centre(c) => glyphs::centred_strokes(text, c, height_mm),
                Anchor::Left(p) => glyphs::text_strokes(text, p.x, p.y, height_mm),
            };
            let d = polyline_data(&strokes);
            let stroke = |colour: &str, w: f64| {
                Path::new()
                    .set("d", d.as_str())
                    .set("fill", "none")
                    .set("stroke", colour)
                    .set("stroke-width", format_number(w))
                    .set("stroke-linecap", "round")
                    .set("stroke-linejoin", "round")
            };
            g.add(stroke(WHITE, 3.0 * width)).add(stroke(BLACK, width))
        }
        Texts::Editable => {
            // The stroke font's baseline: a centred text's ink box is its cap height tall.
            let (at, align) = match anchor {
                Anchor::Centre(c) => (DVec2::new(c.x, c.y + 0.5 * height_mm), "middle"),
                Anchor::Left(p) => (p, "start"),
            };
            let word = |halo: bool| {
                let t = SvgText::new(text)
                    .set("x", format_number(at.x))
                    .set("y", format_number(at.y))
                    .set("font-family", TEXT_FONT)
                    .set("font-size", format_number(height_mm / CAP_HEIGHT_EM))
                    .set("text-anchor", align);
                if halo {
                    t.set("fill", WHITE)
                        .set("stroke", WHITE)
                        .set("stroke-width", format_number(3.0 * width))
                        .set("stroke-linejoin", "round")
                        .set("inkscape:label", "halo")
                } else {
                    t.set("fill", BLACK)
                }
            };
            g.add(word(true)).add(word(false))
        }
    }
}

/// The scale bar layer: alternating black/white divisions framed in black, the length below,
/// the scale to the right.
fn scale_bar(bar: &ScaleBar, texts: Texts) -> Group {
    let mut g = layer("scale-bar");
    let n = bar.divisions.max(1);
    let step = bar.length_mm / n as f64;
    let mut divisions = Group::new()
        .set("id", "scale-bar-divisions")
        .set("stroke", BLACK)
        .set("stroke-width", format_number(BAR_STROKE_MM));
    for j in 0..n {
        divisions = divisions.add(
            Rectangle::new()
                .set("x", format_number(bar.origin.x + j as f64 * step))
                .set("y", format_number(bar.origin.y))
                .set("width", format_number(step))
                .set("height", format_number(BAR_THICKNESS_MM))
                .set("fill", if j % 2 == 0 { BLACK } else { WHITE }),
        );
    }
    g = g.add(divisions);
    g = g.add(text_group(
        "scale-bar-length".into(),
        &bar.label,
        Anchor::Centre(bar.label_centre()),
        BAR_TEXT_MM,
        texts,
    ));
    g.add(text_group(
        "scale-bar-scale".into(),
        &bar.scale_label,
        Anchor::Centre(bar.scale_label_centre()),
        BAR_TEXT_MM,
        texts,
    ))
}

fn point(p: DVec2) -> String {
    format!("{} {}", format_number(p.x), format_number(p.y))
}

/// SVG path data of `cmds` (absolute commands).
pub fn path_data(cmds: &[PathCmd]) -> String {
    let parts: Vec<String> = cmds
        .iter()
        .map(|c| match *c {
            PathCmd::MoveTo(p) => format!("M {}", point(p)),
            PathCmd::LineTo(p) => format!("L {}", point(p)),
            PathCmd::ArcTo {
                radius,
                large_arc,
                sweep,
                to,
            } => {
                let r = format_number(radius);
                format!(
                    "A {r} {r} 0 {} {} {}",
                    u8::from(large_arc),
                    u8::from(sweep),
                    point(to)
                )
            }
            PathCmd::Close => "Z".into(),
        })
        .collect();
    parts.join(" ")
}

/// SVG path data of open polylines.
fn polyline_data(strokes: &[Vec<DVec2>]) -> String {
    let mut parts = Vec::new();
    for s in strokes {
        for (i, p) in s.iter().enumerate() {
            parts.push(format!("{} {}", if i == 0 { "M" } else { "L" }, point(*p)));
        }
    }
    parts.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::outline::Outline;
    use crate::drawing::tests::{assert_near, covering, fragment, sheet, single};
    use crate::drawing::{SheetParams, build_drawing};
    use resvg::usvg;
    use std::f64::consts::TAU;

    /// A two-fragment drawing: a wide band below its apex and a full annulus above it, both
    /// with opaque decoration rasters covering their bounding boxes.
    pub(crate) fn two_fragments(s: &SheetParams) -> Drawing {
        let band = Outline::Sector {
            apex: DVec2::new(0.0, 150.0),
            rho_min: 60.0,
            rho_max: 120.0,
            theta: 1.2,
            apex_above: true,
        };
        let ring = Outline::Sector {
            apex: DVec2::new(0.0, 200.0),
            rho_min: 10.0,
            rho_max: 25.0,
            theta: TAU,
            apex_above: false,
        };
        let band_lo = DVec2::new(-120.0 * 0.6f64.sin(), 30.0);
        let band_hi = DVec2::new(120.0 * 0.6f64.sin(), 150.0 - 60.0 * 0.6f64.cos());
        let baked = [
            covering(band_lo, band_hi, 2.0, [180, 40, 20, 255]),
            covering(
                DVec2::new(-25.0, 175.0),
                DVec2::new(25.0, 225.0),
                1.0,
                [20, 40, 180, 255],
            ),
        ];
        build_drawing(
            &[fragment(0, band), fragment(1, ring)],
            &[band, ring],
            &[DVec2::ZERO, DVec2::ZERO],
            &baked,
            s,
        )
        .expect("drawing")
    }

    fn tree(svg: &str) -> usvg::Tree {
        usvg::Tree::from_str(svg, &usvg::Options::default()).expect("usvg parses the SVG")
    }

    fn attr<'a>(svg: &'a str, name: &str) -> &'a str {
        let key = format!(" {name}=\"");
        let start = svg.find(&key).expect(name) + key.len();
        let len = svg[start..].find('"').expect("closing quote");
        &svg[start..start + len]
    }

    #[test]
    fn layers_images_and_presentation() {
        let d = two_fragments(&sheet(1.0, 1.0));
        let svg = to_svg(&d);
        tree(&svg);
        let mut last = 0;
        for name in ["decoration", "outlines", "labels", "scale-bar"] {
            let at = svg
                .find(&format!(" id=\"{name}\""))
                .unwrap_or_else(|| panic!("layer {name} missing"));
            let start = svg[..at].rfind('<').expect("tag start");
            let end = at + svg[at..].find('>').expect("tag end");
            let tag = &svg[start..end];
            assert!(tag.starts_with("<g "), "{tag}");
            assert!(tag.contains(" inkscape:groupmode=\"layer\""), "{tag}");
            assert!(
                tag.contains(&format!(" inkscape:label=\"{name}\"")),
                "{tag}"
            );
            assert!(at > last, "layers in order");
            last = at;
        }
        // The layers are children of the root: nothing but <title> and <defs> before them.
        let first = svg.find(" id=\"decoration\"").expect("decoration");
        assert_eq!(svg[..first].matches("<g").count(), 1);
        assert!(svg.contains("xmlns:xlink=\"http://www.w3.org/1999/xlink\""));
        assert!(svg.contains("xmlns:inkscape=\"http://www.inkscape.org/namespaces/inkscape\""));
        assert!(!svg.contains("<style") && !svg.contains("style="));
        assert!(!svg.contains(" href="), "only xlink:href");
        // Texts are words an illustrator edits, in a named font, each over a white halo; the
        // outlined document (the PNG's and the PDF's) draws them as stroke-font paths.
        assert_eq!(
            svg.matches(&format!(
                "<text fill=\"#000000\" font-family=\"{TEXT_FONT}\""
            ))
            .count(),
            svg.matches("inkscape:label=\"halo\"").count()
        );
        for f in &d.fragments {
            assert!(
                svg.contains(&format!(">\n{}\n</text>", f.label())),
                "{}",
                f.label()
            );
        }
        assert!(svg.contains(&format!(">\n{}\n</text>", d.scale_bar.label)));
        let outlined = to_svg_outlined(&d);
        assert!(!outlined.contains("<text"), "texts are stroke-font paths");
        assert_eq!(
            outlined.matches("<title>").count(),
            svg.matches("<title>").count()
        );

        // Every image: xlink:href base64 PNG decoding to the baked size, clipped, not scaled
        // uniformly.
        let key = "xlink:href=\"data:image/png;base64,";
        let mut sizes = Vec::new();
        for (at, _) in svg.match_indices(key) {
            let start = at + key.len();
            let end = start + svg[start..].find('"').expect("quote");
            let bytes = base64::engine::general_purpose::STANDARD
                .decode(&svg[start..end])
                .expect("base64");
            let img = image::load_from_memory(&bytes).expect("png");
            sizes.push((img.width(), img.height()));
        }
        let w_band = (2.0 * 120.0 * 0.6f64.sin() / 2.0).ceil() as u32;
        let h_band = ((150.0 - 60.0 * 0.6f64.cos() - 30.0) / 2.0).ceil() as u32;
        assert_eq!(sizes, vec![(w_band, h_band), (50, 50)]);
        assert_eq!(svg.matches("preserveAspectRatio=\"none\"").count(), 2);
        assert_eq!(svg.matches("<clipPath ").count(), 2);
        assert!(svg.contains("clip-path=\"url(#clip-1)\""));

        // Colours: every '#' outside url(#…) starts exactly 6 lowercase hex digits.
        for (at, _) in svg.match_indices('#') {
            if svg[..at].ends_with("url(") {
                continue;
            }
            let hex = &svg[at + 1..at + 7];
            assert!(
                hex.chars()
                    .all(|c| c.is_ascii_digit() || ('a'..='f').contains(&c)),
                "colour #{hex}"
            );
            assert_eq!(&svg[at + 7..at + 8], "\"");
        }
        for key in ["fill", "stroke"] {
            for (at, _) in svg.match_indices(&format!(" {key}=\"")) {
                let v = &svg[at + key.len() + 3..];
                assert!(
                    v.starts_with("none\"") || v.starts_with('#'),
                    "{key}={}",
                    &v[..8]
                );
            }
        }
        // Numbers: at most 4 decimals in every path.
        let d_attr = attr(&svg, "d");
        for tok in d_attr.split(' ') {
            if let Some((_, frac)) = tok.split_once('.') {
                assert!(frac.len() <= 4 && !frac.ends_with('0'), "{tok}");
            }
        }
    }

    #[test]
    fn size_in_mm_matches_view_box() {
        let d = two_fragments(&sheet(0.5, 2.0));
        let svg = to_svg(&d);
        let w = attr(&svg, "width");
        let h = attr(&svg, "height");
        let w = w.strip_suffix("mm").expect("width in mm");
        let h = h.strip_suffix("mm").expect("height in mm");
        assert_eq!(attr(&svg, "viewBox"), format!("0 0 {w} {h}"));
        assert_near(w.parse::<f64>().expect("number"), d.width_mm, 1e-4);
        assert_near(h.parse::<f64>().expect("number"), d.height_mm, 1e-4);
        let t = tree(&svg);
        // usvg converts mm to CSS px at 96 dpi.
        assert_near(t.size().width() as f64, d.width_mm * 96.0 / 25.4, 1e-2);
    }

    /// usvg's tight bounding box (user units = mm) of `outline-0` equals `lo..hi`.
    fn check_bbox(outline: Outline, lo: DVec2, hi: DVec2) {
        let s = sheet(1.0, 1.0);
        let d = single(outline, &s);
        let t = tree(&to_svg(&d));
        let Some(usvg::Node::Path(p)) = t.node_by_id("outline-0") else {
            panic!("outline-0 is not a path");
        };
        let b = p.bounding_box().expect("bbox");
        // The content's top-left sits at the margin, so the sheet bbox is margin + (hi − lo)
        // in x; y flips.
        let m = s.margin_mm;
        let tol = 1e-3;
        assert_near(b.left() as f64, m, tol);
        assert_near(b.top() as f64, m, tol);
        assert_near(b.right() as f64, m + hi.x - lo.x, tol);
        assert_near(b.bottom() as f64, m + hi.y - lo.y, tol);
        assert!(t.node_by_id("decoration-0").is_some());
    }

    #[test]
    fn outline_bounding_boxes_are_exact() {
        // Below the apex, 100°: x ±r·sin50°, y from apex − R to apex − r·cos50°.
        let (r, big) = (37.0, 91.0);
        let h = 50f64.to_radians();
        check_bbox(
            Outline::Sector {
                apex: DVec2::new(3.0, 120.0),
                rho_min: r,
                rho_max: big,
                theta: 2.0 * h,
                apex_above: true,
            },
            DVec2::new(3.0 - big * h.sin(), 120.0 - big),
            DVec2::new(3.0 + big * h.sin(), 120.0 - r * h.cos()),
        );
        // Above the apex, 250°: x ±R, y from R·cos125° to R.
        let h = 125f64.to_radians();
        check_bbox(
            Outline::Sector {
                apex: DVec2::new(-7.0, 2.0),
                rho_min: r,
                rho_max: big,
                theta: 2.0 * h,
                apex_above: false,
            },
            DVec2::new(-7.0 - big, 2.0 + big * h.cos()),
            DVec2::new(-7.0 + big, 2.0 + big),
        );
        // A full annulus: the outer circle's box.
        check_bbox(
            Outline::Sector {
                apex: DVec2::new(1.0, 1.0),
                rho_min: r,
                rho_max: big,
                theta: TAU,
                apex_above: true,
            },
            DVec2::splat(1.0 - big),
            DVec2::splat(1.0 + big),
        );
        // Almost a full turn (a slit of 1e-6 rad) stays well conditioned.
        check_bbox(
            Outline::Sector {
                apex: DVec2::ZERO,
                rho_min: r,
                rho_max: big,
                theta: TAU - 1e-6,
                apex_above: true,
            },
            DVec2::splat(-big),
            DVec2::splat(big),
        );
    }

    /// The rasters spliced in after writing give the document written with them in place,
    /// also when a title holds a stand-in's text (then they are written in place).
    #[test]
    fn spliced_rasters_are_the_document_written_with_them() {
        let mut d = two_fragments(&sheet(0.2, 5.0));
        assert!(d.fragments.iter().filter(|f| !f.png.is_empty()).count() >= 2);
        assert_eq!(to_svg(&d), document(&d, false, Texts::Editable));
        assert!(!to_svg(&d).contains("potroll-raster-"));
        d.title = format!("a \"{}\" title", href_stand_in(1));
        assert!(splice_rasters(&document(&d, true, Texts::Editable), &d).is_none());
        assert_eq!(to_svg(&d), document(&d, false, Texts::Editable));
        // An empty raster is not embedded.
        d.title.clear();
        d.fragments[0].png.clear();
        let svg = to_svg(&d);
        assert_eq!(svg, document(&d, false, Texts::Editable));
        assert_eq!(svg.matches("data:image/png;base64,").count(), 1);
    }

    #[test]
    fn output_is_deterministic() {
        let a = to_svg(&two_fragments(&sheet(0.2, 5.0)));
        let b = to_svg(&two_fragments(&sheet(0.2, 5.0)));
        assert_eq!(a, b);
        assert!(a.contains("<title>1:5</title>"));
        assert!(a.contains("<title>10 cm</title>") || a.contains("<title>5 cm</title>"));
    }

    #[test]
    fn scale_bar_length_in_the_svg() {
        // 300 mm of content: a 10 cm bar, 100 mm at 1:1, 20 mm at 1:5, 5 black/white steps.
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(300.0, 50.0),
        };
        for (mm_per_unit, n, len) in [(1.0, 1.0, 100.0), (0.2, 5.0, 20.0)] {
            let d = single(o, &sheet(mm_per_unit, n));
            let t = tree(&to_svg(&d));
            let mut xs = Vec::new();
            collect_rects(t.root(), &mut xs);
            assert_eq!(xs.len(), 5);
            let lo = xs.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
            let hi = xs.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
            assert_near(hi - lo, len, 1e-3);
            assert_near(lo, d.scale_bar.origin.x, 1e-3);
        }
    }

    /// x extents of the scale bar's division rectangles (paths with a fill, inside the
    /// `scale-bar-divisions` group).
    fn collect_rects(g: &usvg::Group, out: &mut Vec<(f64, f64)>) {
        for n in g.children() {
            let usvg::Node::Group(c) = n else { continue };
            if c.id() != "scale-bar-divisions" {
                collect_rects(c, out);
                continue;
            }
            for k in c.children() {
                if let usvg::Node::Path(p) = k {
                    let b = p.bounding_box().expect("bbox");
                    out.push((b.left() as f64, b.right() as f64));
                }
            }
        }
    }
}
