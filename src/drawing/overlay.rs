//! What the line-art and distortion stages add to a [`Drawing`]: per fragment the traced ink
//! ([`crate::raster::linework`]), the shaded triangles ([`crate::drawing::distortion_map`]) and the stretch
//! annotation; for the sheet, the map's legend. All in mm on the sheet (y down), placed with
//! each fragment's [`crate::drawing::Placement`].

use crate::develop::unroll::Fragment;
use crate::drawing::distortion_map::{MAP_CLASSES, Patch, class_colour, class_value, shade};
use crate::drawing::style::{
    BAR_TEXT_MM, LEGEND_GAP_MM, LEGEND_MARGIN_MM, RAMP_MM, SWATCH_MM, TICK_GAP_MM,
};
use crate::drawing::{Drawing, format_number, glyphs};
use crate::params::{DistortionMap, Params};
use crate::raster::bake::Baked;
use crate::raster::linework::{Linework, ScratchPool, TraceParams, trace_with};
use crate::{Error, Result};
use glam::DVec2;
use rayon::prelude::*;

/// Loops of the line art enclosing less than this many pixels are speckle.
pub const SPECKLE_PX2: f64 = 4.0;
/// The smallest feature of the line art, mm² on the drawing: loops enclosing less (specks of
/// temper, pores, grain, worn spots in the glaze) are dropped. A dot of paint 0.8 mm across
/// on the drawing is kept.
pub const MIN_FEATURE_MM2: f64 = 0.5;
/// Default minimum contrast between ink and clay (mean luminance, 0..1) for Otsu's split.
pub const MIN_INK_CONTRAST: f64 = 0.15;

/// What one drawn fragment carries besides its raster and outline.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FragmentOverlay {
    /// Line art was traced for this fragment.
    pub traced: bool,
    /// The ink threshold used (luminance 0..1); `None` = a plain fragment.
    pub ink_threshold: Option<f64>,
    /// Closed loops of the principal ink, mm on the sheet; fill even-odd.
    pub linework: Vec<Vec<DVec2>>,
    /// The principal ink's colour name and mean colour, when known.
    pub ink: Option<(String, [u8; 3])>,
    /// Inks of other colours: name, mean colour and loops (mm on the sheet), drawn as
    /// outlines.
    pub colours: Vec<(String, [u8; 3], Vec<Vec<DVec2>>)>,
    /// The fragment's triangles by distortion class, mm on the sheet.
    pub distortion: Vec<Patch>,
    /// The stretch annotation and the centre of its ink box (mm).
    pub annotation: Option<(String, DVec2)>,
}

/// The distortion map's legend: a ramp of one swatch per class, three tick values below it
/// and a caption naming the quantity to its right.
#[derive(Clone, Debug, PartialEq)]
pub struct Legend {
    /// The quantity the map shows (area ratio or L2 stretch), named in the caption.
    pub quantity: DistortionMap,
    /// The scale saturates at `range^±1`.
    pub range: f64,
    /// Top-left corner of the ramp, mm.
    pub origin: DVec2,
}

impl Legend {
    /// Every swatch: its top-left corner (mm), colour and class, left (blue) to right (red).
    pub fn swatches(&self) -> Vec<(DVec2, [u8; 3], i32)> {
        (-MAP_CLASSES..=MAP_CLASSES)
            .map(|k| {
                let x = self.origin.x + (k + MAP_CLASSES) as f64 * SWATCH_MM;
                (DVec2::new(x, self.origin.y), class_colour(k), k)
            })
            .collect()
    }

    /// Tick labels (`1/range`, `1`, `range`, two decimals at most) and the centres of their
    /// ink boxes under the first, middle and last swatch.
    pub fn ticks(&self) -> Vec<(String, DVec2)> {
        let y = self.origin.y + RAMP_MM + TICK_GAP_MM + 0.5 * BAR_TEXT_MM;
        [-MAP_CLASSES, 0, MAP_CLASSES]
            .into_iter()
            .map(|k| {
                let v = (class_value(k, self.range) * 100.0).round() / 100.0;
                let x = self.origin.x + ((k + MAP_CLASSES) as f64 + 0.5) * SWATCH_MM;
                (format_number(v), DVec2::new(x, y))
            })
            .collect()
    }

    /// The caption (`A2/A3` or `L2`) and the centre of its ink box, right of the ramp.
    pub fn caption(&self) -> (String, DVec2) {
        let text = caption_text(self.quantity);
        let w = glyphs::text_width(text, BAR_TEXT_MM);
        let x = self.origin.x + self.ramp_width() + 3.0 + 0.5 * w;
        (
            text.to_string(),
            DVec2::new(x, self.origin.y + 0.5 * RAMP_MM),
        )
    }

    /// Width of the ramp, mm.
    pub fn ramp_width(&self) -> f64 {
        (2 * MAP_CLASSES + 1) as f64 * SWATCH_MM
    }

    /// Bottom-right corner of everything the legend draws, mm.
    pub fn max_corner(&self) -> DVec2 {
        let (text, c) = self.caption();
        let right = c.x + 0.5 * glyphs::text_width(&text, BAR_TEXT_MM);
        DVec2::new(right, self.origin.y + RAMP_MM + TICK_GAP_MM + BAR_TEXT_MM)
    }
}

/// The legend's caption: "A2/A3" (plane area over 3D area) or "L2".
pub fn caption_text(quantity: DistortionMap) -> &'static str {
    match quantity {
        DistortionMap::Area => "A2/A3",
        DistortionMap::L2 => "L2",
    }
}

/// The annotation of a fragment: `L2 a / L∞ b`, four decimals.
pub fn annotation_text(d: &crate::develop::distortion::Distortion) -> String {
    format!("L2 {:.4} / L∞ {:.4}", d.l2, d.linf)
}

/// What [`add_overlays`] adds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OverlayParams {
    /// Trace line art with these parameters (`tol` and `min_area` in model units, the area
    /// [`MIN_FEATURE_MM2`] on the drawing and raised to [`SPECKLE_PX2`] pixels of each
    /// fragment's raster); `None` = no line art.
    pub trace: Option<TraceParams>,
    /// The distortion map's quantity and range; `None` = no map.
    pub map: Option<(DistortionMap, f64)>,
    /// Annotate each fragment with its L2 / L∞ stretch.
    pub annotate: bool,
}

impl OverlayParams {
    /// The overlays `params` ask for, at `mm_per_unit` mm on the sheet per model unit.
    pub fn from_params(params: &Params, mm_per_unit: f64) -> OverlayParams {
        OverlayParams {
            trace: params.linework.then(|| TraceParams {
                threshold: params.ink_threshold,
                light: params.ink == crate::params::Ink::Light,
                min_contrast: MIN_INK_CONTRAST,
                tol: params.line_tol_mm / mm_per_unit,
                min_area: MIN_FEATURE_MM2 / (mm_per_unit * mm_per_unit),
            }),
            map: params
                .distortion_map
                .map(|q| (q, crate::drawing::distortion_map::MAP_RANGE)),
            annotate: params.annotate,
        }
    }
}

/// Adds the overlays `params` ask for to `drawing`, whose fragment `i` was drawn from
/// `fragments[i]` and `baked[i]`; the sheet grows to hold the legend.
///
/// Errors: [`Error::Argument`] when the slices do not match the drawing's fragments.
pub fn add_overlays(
    drawing: &mut Drawing,
    fragments: &[Fragment],
    baked: &[Baked],
    params: &OverlayParams,
) -> Result<()> {
    let traced = trace_all(baked, params);
    add_overlays_traced(drawing, fragments, baked, params, traced)
}

/// The line art of every raster of `baked` under `params` (in parallel; plane coordinates,
/// before layout), None for each when `params` asks for none. Needs nothing of the drawing,
/// so it can be made while the drawing is laid out.
pub fn trace_all(baked: &[Baked], params: &OverlayParams) -> Vec<Option<Linework>> {
    // The traces running at once share their working buffers with the ones after them.
    let pool = ScratchPool::default();
    baked
        .iter()
        .map(|bake| {
            params.trace.map(|tp| {
                let tp = TraceParams {
                    min_area: tp.min_area.max(SPECKLE_PX2 * bake.px_size * bake.px_size),
                    ..tp
                };
                pool.with(|scratch| trace_with(bake, &tp, scratch))
            })
        })
        .collect()
}

/// [`add_overlays`] with the line art already traced (`traced` from [`trace_all`] on the
/// same rasters and parameters).
pub fn add_overlays_traced(
    drawing: &mut Drawing,
    fragments: &[Fragment],
    baked: &[Baked],
    params: &OverlayParams,
    traced: Vec<Option<Linework>>,
) -> Result<()> {
    let n = drawing.fragments.len();
    if fragments.len() != n || baked.len() != n {
        return Err(Error::Argument {
            name: "fragments",
            message: format!(
                "{n} drawn fragments but {} fragments and {} baked images",
                fragments.len(),
                baked.len()
            ),
        });
    }
    if traced.len() != n {
        return Err(Error::Argument {
            name: "fragments",
            message: format!("{n} drawn fragments but {} traced", traced.len()),
        });
    }
    let overlays: Vec<FragmentOverlay> = drawing
        .fragments
        .par_iter()
        .zip(fragments)
        .zip(traced)
        .map(|((drawn, fragment), lw)| {
            let place = |p: DVec2| drawn.placement.apply(p);
            let mut o = FragmentOverlay::default();
            if let Some(lw) = lw {
                o.traced = true;
                o.ink_threshold = lw.threshold;
                let placed = |loops: &[Vec<DVec2>]| -> Vec<Vec<DVec2>> {
                    loops
                        .iter()
                        .map(|l| l.iter().copied().map(place).collect())
                        .collect()
                };
                o.linework = placed(&lw.loops);
                o.ink = lw.ink.clone();
                o.colours = lw
                    .colours
                    .iter()
                    .map(|c| (c.name.clone(), c.rgb, placed(&c.loops)))
                    .collect();
            }
            if let Some((q, range)) = params.map {
                o.distortion = shade(fragment, q, range)
                    .into_iter()
                    .map(|patch| Patch {
                        triangles: patch.triangles.iter().map(|t| t.map(place)).collect(),
                        ..patch
                    })
                    .collect();
            }
            if params.annotate {
                o.annotation = Some((annotation_text(&fragment.distortion), drawn.centre));
            }
            o
        })
        .collect();
    for (f, o) in drawing.fragments.iter_mut().zip(overlays) {
        f.overlay = o;
    }
    if let Some((quantity, range)) = params.map {
        let bar = &drawing.scale_bar;
        let legend = Legend {
            quantity,
            range,
            origin: bar.origin + DVec2::new(bar.extent().x + LEGEND_GAP_MM, 0.0),
        };
        let corner = legend.max_corner();
        drawing.width_mm = drawing.width_mm.max(corner.x + LEGEND_MARGIN_MM);
        drawing.height_mm = drawing.height_mm.max(corner.y + LEGEND_MARGIN_MM);
        drawing.legend = Some(legend);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::outline::Outline;
    use crate::drawing::build_drawing;
    use crate::drawing::tests::{covering, fragment, sheet};

    #[test]
    fn overlays_are_placed_on_the_sheet_and_the_legend_grows_it() {
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(40.0, 20.0),
        };
        let mut f = fragment(0, o);
        f.distortion.l2 = 1.01234;
        f.distortion.linf = 1.5;
        // Ink on the left half of the raster (0.5 units per pixel).
        let mut b = covering(
            DVec2::ZERO,
            DVec2::new(40.0, 20.0),
            0.5,
            [214, 172, 128, 255],
        );
        for (k, p) in b.rgba.chunks_exact_mut(4).enumerate() {
            if k % 80 < 40 {
                p.copy_from_slice(&[58, 32, 22, 255]);
            }
        }
        let s = sheet(2.0, 1.0);
        let plain = build_drawing(
            std::slice::from_ref(&f),
            &[o],
            &[DVec2::ZERO],
            std::slice::from_ref(&b),
            &s,
        )
        .expect("drawing");
        let mut d = plain.clone();
        let params = OverlayParams {
            trace: Some(TraceParams {
                threshold: None,
                min_contrast: MIN_INK_CONTRAST,
                tol: 0.05,
                min_area: 0.0,
                light: false,
            }),
            map: Some((DistortionMap::L2, 1.1)),
            annotate: true,
        };
        add_overlays(
            &mut d,
            std::slice::from_ref(&f),
            std::slice::from_ref(&b),
            &params,
        )
        .expect("overlays");
        // Traced beforehand (as the pipeline does, beside the layout): the same overlays;
        // line art for another number of fragments is refused.
        let mut early = plain.clone();
        let traced = trace_all(std::slice::from_ref(&b), &params);
        let (one, two) = (std::slice::from_ref(&f), std::slice::from_ref(&b));
        let doubled = vec![traced[0].clone(), traced[0].clone()];
        add_overlays_traced(&mut early, one, two, &params, traced).expect("overlays");
        assert_eq!(early, d);
        let mut refused = plain.clone();
        let e = add_overlays_traced(&mut refused, one, two, &params, doubled);
        assert!(matches!(e, Err(Error::Argument { .. })));
        let o = &d.fragments[0].overlay;
        assert!(o.traced && o.ink_threshold.is_some());
        // One loop: the left half, x = 0..20 units → 10..50 mm on the sheet (margin 10,
        // 2 mm per unit), its right edge the painted one at 50 mm.
        assert_eq!(o.linework.len(), 1);
        let max_x = o.linework[0].iter().map(|p| p.x).fold(f64::MIN, f64::max);
        assert!((max_x - 50.0).abs() < 0.5, "{max_x}");
        // The single triangle of the test fragment, placed as the outline is.
        let placed = d.fragments[0].placement;
        assert_eq!(o.distortion.len(), 1);
        assert_eq!(
            o.distortion[0].triangles[0],
            f.plane
                .clone()
                .try_into()
                .map(|t: [DVec2; 3]| t.map(|p| placed.apply(p)))
                .expect("3")
        );
        let (text, at) = o.annotation.clone().expect("annotated");
        assert_eq!(text, "L2 1.0123 / L∞ 1.5000");
        // Inside the band, where the number used to be (the number is beside the outline).
        assert_eq!(at, d.fragments[0].centre);
        // The legend sits right of the scale bar; the sheet grew to hold it.
        let legend = d.legend.clone().expect("legend");
        assert!(legend.origin.x > d.scale_bar.origin.x + d.scale_bar.extent().x);
        assert!(d.width_mm >= legend.max_corner().x + LEGEND_MARGIN_MM);
        assert!(d.width_mm > plain.width_mm);
        // Slices that do not match are an error.
        assert!(matches!(
            add_overlays(&mut d, &[], &[], &params),
            Err(Error::Argument { .. })
        ));
    }
}
