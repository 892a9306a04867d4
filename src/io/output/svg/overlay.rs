//! The overlay layers of the SVG: `distortion` (shaded triangles and the legend) and
//! `linework` (the traced ink), and the stretch annotations of the `labels` layer.

use super::{Anchor, BLACK, Texts, layer, path_data, point, text_group};
use crate::drawing::distortion_map::Patch;
use crate::drawing::overlay::{Legend, caption_text};
use crate::drawing::style::{ANNOTATION_MM, BAR_TEXT_MM, RAMP_MM, SWATCH_MM};
use crate::drawing::{Drawing, PathCmd, format_number};

use svg::node::element::{Group, Path, Rectangle, Title};

/// Stroke drawn round each distortion patch in its own colour, mm: hides the hairline seams
/// anti-aliasing leaves between neighbouring triangles.
pub(crate) const PATCH_STROKE_MM: f64 = 0.05;

/// `#rrggbb`.
fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Width of the outlines of coloured inks, mm on the drawing (never a hairline).
pub const COLOUR_STROKE_MM: f64 = 0.25;

/// The path data of closed loops.
fn loops_data(loops: &[Vec<glam::DVec2>]) -> String {
    let cmds: Vec<PathCmd> = loops
        .iter()
        .flat_map(|l| {
            let mut c = Vec::with_capacity(l.len() + 1);
            for (i, &p) in l.iter().enumerate() {
                c.push(if i == 0 {
                    PathCmd::MoveTo(p)
                } else {
                    PathCmd::LineTo(p)
                });
            }
            c.push(PathCmd::Close);
            c
        })
        .collect();
    path_data(&cmds)
}

/// The `linework` layer: one sublayer per ink, named by its colour. The principal ink of
/// each fragment (the darkest paint) is one even-odd filled black path in the sublayer of
/// its colour's name (`black`, `blue`, …; `ink` when the threshold was given); inks of
/// other colours are outlined in their own mean colour, [`COLOUR_STROKE_MM`] wide, in
/// sublayers `colour NAME`. Every path is clipped by its fragment's exact outline. `None`
/// when no fragment was traced.
pub(super) fn linework_layer(drawing: &Drawing) -> Option<Group> {
    if !drawing.fragments.iter().any(|f| f.overlay.traced) {
        return None;
    }
    let name_of = |f: &crate::drawing::DrawnFragment| {
        f.overlay
            .ink
            .as_ref()
            .map_or_else(|| "ink".to_string(), |(n, _)| n.clone())
    };
    // The sublayers in order of first appearance: filled inks, then outlined colours.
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
    let clip = |mut path: Path, k: usize, f: &crate::drawing::DrawnFragment| {
        if !f.png.is_empty() {
            path = path.set("clip-path", format!("url(#clip-{k})"));
        }
        path
    };
    let mut g = layer("linework").set("fill", BLACK).set("stroke", "none");
    for name in &filled {
        let mut sub = layer(&format!("linework-{name}")).set("inkscape:label", name.as_str());
        for (k, f) in drawing.fragments.iter().enumerate() {
            if f.overlay.linework.is_empty() || &name_of(f) != name {
                continue;
            }
            let colour = f
                .overlay
                .ink
                .as_ref()
                .map_or(String::new(), |(_, rgb)| format!("mean {}, ", hex(*rgb)));
            let label = match f.overlay.ink_threshold {
                Some(t) => format!(
                    "fragment {} ({colour}ink below luminance {})",
                    f.index,
                    format_number(t)
                ),
                None => format!("fragment {}", f.index),
            };
            let path = Path::new()
                .set("id", format!("linework-{k}"))
                .set("inkscape:label", label)
                .set("fill-rule", "evenodd")
                .set("d", loops_data(&f.overlay.linework));
            sub = sub.add(clip(path, k, f));
        }
        g = g.add(sub);
    }
    for name in &outlined {
        let mut sub = layer(&format!("linework-colour-{name}"))
            .set("inkscape:label", format!("colour {name}"))
            .set("fill", "none")
            .set("stroke-width", format_number(COLOUR_STROKE_MM))
            .set("stroke-linejoin", "round");
        for (k, f) in drawing.fragments.iter().enumerate() {
            for (cname, rgb, loops) in &f.overlay.colours {
                if cname != name || loops.is_empty() {
                    continue;
                }
                let path = Path::new()
                    .set("id", format!("linework-{name}-{k}"))
                    .set("inkscape:label", format!("fragment {}", f.index))
                    .set("stroke", hex(*rgb))
                    .set("d", loops_data(loops));
                sub = sub.add(clip(path, k, f));
            }
        }
        g = g.add(sub);
    }
    Some(g)
}

/// The `distortion` layer: per fragment one path per class, and the legend. `None` when the
/// drawing has no map.
pub(super) fn distortion_layer(drawing: &Drawing, texts: Texts) -> Option<Group> {
    let legend = drawing.legend.as_ref()?;
    let mut g = layer("distortion");
    for (k, f) in drawing.fragments.iter().enumerate() {
        let mut frag = Group::new()
            .set("id", format!("distortion-{k}"))
            .set("inkscape:label", format!("fragment {}", f.index));
        for p in &f.overlay.distortion {
            frag = frag.add(patch_path(p));
        }
        g = g.add(frag);
    }
    Some(g.add(legend_group(legend, texts)))
}

fn patch_path(p: &Patch) -> Path {
    let d: Vec<String> = p
        .triangles
        .iter()
        .map(|t| format!("M {} L {} L {} Z", point(t[0]), point(t[1]), point(t[2])))
        .collect();
    let c = hex(p.colour);
    Path::new()
        .set("inkscape:label", format!("class {}", p.class))
        .set("fill", c.as_str())
        .set("stroke", c.as_str())
        .set("stroke-width", format_number(PATCH_STROKE_MM))
        .set("stroke-linejoin", "round")
        .set("d", d.join(" "))
}

fn legend_group(legend: &Legend, texts: Texts) -> Group {
    let name = match legend.quantity {
        crate::params::DistortionMap::Area => "area ratio (plane / 3D)",
        crate::params::DistortionMap::L2 => "L2 stretch (Sander)",
    };
    let mut g = Group::new()
        .set("id", "distortion-legend")
        .set("inkscape:label", format!("legend: {name}"))
        .add(Title::new(format!(
            "{name}, saturating at ×/÷ {}",
            format_number(legend.range)
        )));
    for (corner, colour, _) in legend.swatches() {
        g = g.add(
            Rectangle::new()
                .set("x", format_number(corner.x))
                .set("y", format_number(corner.y))
                .set("width", format_number(SWATCH_MM))
                .set("height", format_number(RAMP_MM))
                .set("fill", hex(colour)),
        );
    }
    g = g.add(
        Rectangle::new()
            .set("x", format_number(legend.origin.x))
            .set("y", format_number(legend.origin.y))
            .set("width", format_number(legend.ramp_width()))
            .set("height", format_number(RAMP_MM))
            .set("fill", "none")
            .set("stroke", BLACK)
            .set("stroke-width", "0.15"),
    );
    for (k, (text, centre)) in legend.ticks().into_iter().enumerate() {
        g = g.add(text_group(
            format!("distortion-legend-tick-{k}"),
            &text,
            Anchor::Centre(centre),
            BAR_TEXT_MM,
            texts,
        ));
    }
    let (text, centre) = legend.caption();
    debug_assert_eq!(text, caption_text(legend.quantity));
    g.add(text_group(
        "distortion-legend-caption".into(),
        &text,
        Anchor::Centre(centre),
        BAR_TEXT_MM,
        texts,
    ))
}

/// The stretch annotations, added to the `labels` layer.
pub(super) fn annotations(mut labels: Group, drawing: &Drawing, texts: Texts) -> Group {
    for (k, f) in drawing.fragments.iter().enumerate() {
        let Some((text, centre)) = &f.overlay.annotation else {
            continue;
        };
        labels = labels.add(text_group(
            format!("annotation-{k}"),
            text,
            Anchor::Centre(*centre),
            ANNOTATION_MM,
            texts,
        ));
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::super::to_svg;
    use crate::develop::outline::Outline;
    use crate::drawing::overlay::Legend;
    use crate::drawing::tests::{sheet, single};
    use crate::params::DistortionMap;
    use glam::DVec2;
    use resvg::{tiny_skia, usvg};

    /// The drawing of one rectangle fragment with a square ink ring (a hole inside) as its
    /// line art, rendered at 4 px per mm.
    fn ring_drawing() -> crate::drawing::Drawing {
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(300.0, 100.0),
        };
        let mut d = single(o, &sheet(1.0, 1.0));
        let square = |c: DVec2, h: f64, ccw: bool| {
            let mut l = vec![
                c + DVec2::new(-h, -h),
                c + DVec2::new(h, -h),
                c + DVec2::new(h, h),
                c + DVec2::new(-h, h),
            ];
            if !ccw {
                l.reverse();
            }
            l
        };
        let c = DVec2::new(60.0, 60.0);
        let f = &mut d.fragments[0];
        f.overlay.traced = true;
        f.overlay.ink_threshold = Some(0.4);
        f.overlay.linework = vec![square(c, 20.0, true), square(c, 10.0, false)];
        d
    }

    fn render(svg: &str, px_per_mm: f32) -> tiny_skia::Pixmap {
        let tree = usvg::Tree::from_str(svg, &usvg::Options::default()).expect("parses");
        let s = px_per_mm * 25.4 / 96.0;
        let size = tree.size();
        let mut pm = tiny_skia::Pixmap::new(
            (size.width() * s).ceil() as u32,
            (size.height() * s).ceil() as u32,
        )
        .expect("pixmap");
        resvg::render(
            &tree,
            tiny_skia::Transform::from_scale(s, s),
            &mut pm.as_mut(),
        );
        pm
    }

    fn rgb(pm: &tiny_skia::Pixmap, mm: DVec2, px_per_mm: f64) -> [u8; 3] {
        let (x, y) = ((mm.x * px_per_mm) as u32, (mm.y * px_per_mm) as u32);
        let p = pm.pixel(x, y).expect("inside").demultiply();
        [p.red(), p.green(), p.blue()]
    }

    #[test]
    fn ink_is_black_and_holes_show_the_decoration() {
        let svg = to_svg(&ring_drawing());
        assert!(svg.contains("id=\"linework-0\""));
        let pm = render(&svg, 4.0);
        let c = DVec2::new(60.0, 60.0);
        // On the ring: black ink. In the hole and outside the ring: the red decoration.
        assert_eq!(rgb(&pm, c + DVec2::new(15.0, 0.0), 4.0), [0, 0, 0]);
        assert_eq!(rgb(&pm, c, 4.0), [200, 30, 30]);
        assert_eq!(rgb(&pm, c + DVec2::new(30.0, 0.0), 4.0), [200, 30, 30]);
        // A fragment never traced adds no layer.
        let mut d = ring_drawing();
        d.fragments[0].overlay = Default::default();
        assert!(!to_svg(&d).contains("inkscape:label=\"linework\""));
    }

    #[test]
    fn legend_has_one_swatch_per_class_and_its_ticks() {
        let mut d = ring_drawing();
        d.legend = Some(Legend {
            quantity: DistortionMap::Area,
            range: 1.1,
            origin: DVec2::new(20.0, 5.0),
        });
        let svg = to_svg(&d);
        let at = svg.find("id=\"distortion-legend\"").expect("legend");
        let end = svg.find("id=\"outlines\"").expect("outlines layer");
        let legend = &svg[at..end];
        let swatches = legend.matches("<rect").count();
        assert_eq!(
            swatches,
            2 * crate::drawing::distortion_map::MAP_CLASSES as usize + 2
        );
        for t in ["0.91", "1", "1.1", "A2/A3"] {
            assert!(legend.contains(&format!("<title>{t}</title>")), "{t}");
        }
        // The neutral swatch renders in the neutral colour.
        let pm = render(&svg, 4.0);
        let mid = DVec2::new(20.0 + 10.5 * crate::drawing::style::SWATCH_MM, 6.5);
        assert_eq!(
            rgb(&pm, mid, 4.0),
            crate::drawing::distortion_map::class_colour(0)
        );
    }
}
