//! The overlay layers of the SVG: `distortion` (shaded triangles and the legend) and
//! `linework` (the traced ink), and the stretch annotations of the `labels` layer.

use super::{BLACK, layer, path_data, point, text_group};
use crate::distortion_map::Patch;
use crate::drawing::{BAR_TEXT_MM, Drawing, PathCmd, format_number, glyphs};
use crate::overlay::{ANNOTATION_MM, Legend, RAMP_MM, SWATCH_MM, caption_text};

use svg::node::element::{Group, Path, Rectangle, Title};

/// Stroke drawn round each distortion patch in its own colour, mm: hides the hairline seams
/// anti-aliasing leaves between neighbouring triangles.
const PATCH_STROKE_MM: f64 = 0.05;

/// `#rrggbb`.
fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The `linework` layer: per traced fragment one even-odd filled black path, clipped by the
/// fragment's exact outline. `None` when no fragment was traced.
pub(super) fn linework_layer(drawing: &Drawing) -> Option<Group> {
    if !drawing.fragments.iter().any(|f| f.overlay.traced) {
        return None;
    }
    let mut g = layer("linework").set("fill", BLACK).set("stroke", "none");
    for (k, f) in drawing.fragments.iter().enumerate() {
        if f.overlay.linework.is_empty() {
            continue;
        }
        let cmds: Vec<PathCmd> = f
            .overlay
            .linework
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
        let label = match f.overlay.ink_threshold {
            Some(t) => format!(
                "fragment {} (ink below luminance {})",
                f.index,
                format_number(t)
            ),
            None => format!("fragment {}", f.index),
        };
        let mut path = Path::new()
            .set("id", format!("linework-{k}"))
            .set("inkscape:label", label)
            .set("fill-rule", "evenodd")
            .set("d", path_data(&cmds));
        if !f.png.is_empty() {
            path = path.set("clip-path", format!("url(#clip-{k})"));
        }
        g = g.add(path);
    }
    Some(g)
}

/// The `distortion` layer: per fragment one path per class, and the legend. `None` when the
/// drawing has no map.
pub(super) fn distortion_layer(drawing: &Drawing) -> Option<Group> {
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
    Some(g.add(legend_group(legend)))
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

fn legend_group(legend: &Legend) -> Group {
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
        let strokes = glyphs::centred_strokes(&text, centre, BAR_TEXT_MM);
        g = g.add(text_group(
            format!("distortion-legend-tick-{k}"),
            &text,
            &strokes,
            BAR_TEXT_MM,
        ));
    }
    let (text, centre) = legend.caption();
    debug_assert_eq!(text, caption_text(legend.quantity));
    let strokes = glyphs::centred_strokes(&text, centre, BAR_TEXT_MM);
    g.add(text_group(
        "distortion-legend-caption".into(),
        &text,
        &strokes,
        BAR_TEXT_MM,
    ))
}

/// The stretch annotations, added to the `labels` layer.
pub(super) fn annotations(mut labels: Group, drawing: &Drawing) -> Group {
    for (k, f) in drawing.fragments.iter().enumerate() {
        let Some((text, centre)) = &f.overlay.annotation else {
            continue;
        };
        let strokes = glyphs::centred_strokes(text, *centre, ANNOTATION_MM);
        labels = labels.add(text_group(
            format!("annotation-{k}"),
            text,
            &strokes,
            ANNOTATION_MM,
        ));
    }
    labels
}
