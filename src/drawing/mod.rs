//! The drawing: a plain value in millimetres on the sheet (SVG convention: x right, y down),
//! built from laid-out fragments. The SVG writer and the PNG rasteriser both consume it.
//!
//! Sheet mapping. A plane point `q` (model units, Y up) of fragment `i` is first moved by
//! `offsets[i]`, then mapped to
//!
//! ```text
//! x_mm = margin + s·(q.x + o.x − X_min)        y_mm = margin + s·(Y_max − q.y − o.y)
//! ```
//!
//! with `s = mm_per_unit` and `[X_min, X_max] × [Y_min, Y_max]` the exact bounding box of all
//! laid-out outlines. The scale bar sits `BAR_GAP_MM` below the content (the sheet's sizes in mm
//! are in [`style`]).
//!
//! Arcs. Every arc of an outline is split at the points where its tangent is horizontal or
//! vertical (ψ a multiple of π/2), so each piece spans at most 90°: the SVG endpoint
//! parameterisation stays well conditioned for sectors close to a full turn, and the bounding
//! box of the path is the bounding box of its vertices in every renderer.

pub mod distortion_map;
pub mod glyphs;
pub mod labels;
pub mod overlay;
pub mod sheet;
pub mod style;

use crate::develop::outline::Outline;
use crate::develop::unroll::Fragment;
use crate::raster::bake::Baked;
use crate::{Error, Result};
use glam::DVec2;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::PathBuf;
use style::{
    BAR_GAP_MM, BAR_SCALE_GAP_MM, BAR_TEXT_GAP_MM, BAR_TEXT_MM, BAR_THICKNESS_MM,
    LABEL_CLEARANCE_MM, LABEL_HEIGHT_MM, LABEL_TOL_MM,
};

/// One command of an outline path, in mm on the sheet (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathCmd {
    /// Starts a subpath at a point.
    MoveTo(DVec2),
    /// A straight line to a point.
    LineTo(DVec2),
    /// SVG elliptical-arc command with equal radii.
    ArcTo {
        /// The arc's radius, mm.
        radius: f64,
        /// SVG's large-arc flag: the arc spans more than 180°.
        large_arc: bool,
        /// SVG's sweep flag: the arc turns clockwise on the sheet (y down).
        sweep: bool,
        /// The arc's end point.
        to: DVec2,
    },
    /// Closes the subpath.
    Close,
}

impl PathCmd {
    /// The end point of the command (`None` for `Close`).
    pub fn end(&self) -> Option<DVec2> {
        match *self {
            PathCmd::MoveTo(p) | PathCmd::LineTo(p) | PathCmd::ArcTo { to: p, .. } => Some(p),
            PathCmd::Close => None,
        }
    }
}

/// A fragment as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnFragment {
    /// Segment index (bottom = 0), also the label shown.
    pub index: usize,
    /// Exact outline (arcs as arcs), mm on the sheet. May hold several closed subpaths
    /// (a full annulus: outer circle and hole); fill it with the even-odd rule.
    pub outline: Vec<PathCmd>,
    /// The baked decoration as PNG bytes, placed at `image_min` with size `image_size` (mm).
    /// Empty when the baked raster has no pixels.
    pub png: Vec<u8>,
    /// Top-left corner of the placed image, mm on the sheet.
    pub image_min: DVec2,
    /// Size of the placed image, mm.
    pub image_size: DVec2,
    /// Where the fragment's number is written: the centre of its ink box (mm), beside the
    /// outline, off the decoration ([`labels`]).
    pub label_at: DVec2,
    /// A point inside the band, the middle of its symmetry line (mm): where the stretch
    /// annotation goes.
    pub centre: DVec2,
    /// How the fragment's plane coordinates map onto the sheet.
    pub placement: Placement,
    /// Line art, distortion map and annotation (empty until [`crate::drawing::overlay::add_overlays`]).
    pub overlay: overlay::FragmentOverlay,
}

impl DrawnFragment {
    /// The fragment's number as written.
    pub fn label(&self) -> String {
        self.index.to_string()
    }

    /// The ink box of the fragment's number (mm).
    pub fn label_box(&self) -> labels::LabelBox {
        labels::LabelBox::centred(self.label_at, label_size(&self.label()))
    }
}

/// The size of a fragment number's ink box, mm.
fn label_size(text: &str) -> DVec2 {
    DVec2::new(glyphs::text_width(text, LABEL_HEIGHT_MM), LABEL_HEIGHT_MM)
}

/// The map from a fragment's plane (model units, Y up, before layout) to the sheet (mm, y
/// down): `x = origin.x + s·q.x`, `y = origin.y − s·q.y` with `s = mm_per_unit`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Placement {
    /// Where the plane's origin lands on the sheet, mm.
    pub origin: DVec2,
    /// mm on the sheet per model unit (`s`).
    pub mm_per_unit: f64,
}

impl Placement {
    /// The sheet position of plane point `q`.
    pub fn apply(&self, q: DVec2) -> DVec2 {
        DVec2::new(
            self.origin.x + self.mm_per_unit * q.x,
            self.origin.y - self.mm_per_unit * q.y,
        )
    }
}

/// A scale bar: `length_mm` on the sheet representing `label` (e.g. "5 cm").
#[derive(Clone, Debug, PartialEq)]
pub struct ScaleBar {
    /// Top-left corner of the bar, mm.
    pub origin: DVec2,
    /// Length of the bar on the sheet, mm.
    pub length_mm: f64,
    /// Number of alternating black/white divisions.
    pub divisions: u32,
    /// What the bar's length stands for on the pot, e.g. "5 cm".
    pub label: String,
    /// The drawing's scale, e.g. "1:5", written to the right of the bar.
    pub scale_label: String,
}

impl ScaleBar {
    /// Width of the bar's length label, mm.
    fn label_width(&self) -> f64 {
        glyphs::text_width(&self.label, BAR_TEXT_MM)
    }

    /// Centre of the length label's ink box (below the bar, centred on it unless wider).
    pub fn label_centre(&self) -> DVec2 {
        let span = self.length_mm.max(self.label_width());
        self.origin
            + DVec2::new(
                0.5 * span,
                BAR_THICKNESS_MM + BAR_TEXT_GAP_MM + 0.5 * BAR_TEXT_MM,
            )
    }

    /// Centre of the scale text's ink box (right of the bar, on its mid-line).
    pub fn scale_label_centre(&self) -> DVec2 {
        let span = self.length_mm.max(self.label_width());
        let w = glyphs::text_width(&self.scale_label, BAR_TEXT_MM);
        self.origin + DVec2::new(span + BAR_SCALE_GAP_MM + 0.5 * w, 0.5 * BAR_THICKNESS_MM)
    }

    /// Size (mm) of the block made of the bar and its texts, from `origin`.
    pub fn extent(&self) -> DVec2 {
        let span = self.length_mm.max(self.label_width());
        let w = glyphs::text_width(&self.scale_label, BAR_TEXT_MM);
        DVec2::new(
            span + BAR_SCALE_GAP_MM + w,
            BAR_THICKNESS_MM + BAR_TEXT_GAP_MM + BAR_TEXT_MM,
        )
    }
}

/// The whole sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    /// Sheet width, mm.
    pub width_mm: f64,
    /// Sheet height, mm.
    pub height_mm: f64,
    /// The fragments as drawn, placed on the sheet.
    pub fragments: Vec<DrawnFragment>,
    /// The scale bar.
    pub scale_bar: ScaleBar,
    /// Free text for the title (file name, scale).
    pub title: String,
    /// The profile drawing ([`sheet::compose`]); `None` for a rollout alone.
    pub profile: Option<sheet::DrawnProfile>,
    /// The title block ([`sheet::compose`]); `None` for a rollout alone.
    pub title_block: Option<sheet::TitleBlock>,
    /// The distortion map's legend, when the drawing has a map.
    pub legend: Option<overlay::Legend>,
}

/// Inputs of [`build_drawing`] beyond the fragments.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetParams {
    /// mm on the sheet per model unit (= units.mm_per_unit() / scale).
    pub mm_per_unit: f64,
    /// Scale denominator N of 1:N (for the scale bar's label).
    pub scale: f64,
    /// Margin around the content, mm.
    pub margin_mm: f64,
    /// Free text for the title (file name, scale).
    pub title: String,
}

/// Lays the drawing out: fragment `i` is moved by `offsets[i]` (model units, plane Y up) and
/// converted to mm on the sheet with y down; `baked[i]` is encoded as PNG.
///
/// Errors: [`Error::Argument`] when the four slices differ in length, when the sheet parameters
/// are not finite and positive (margin: non-negative) or an outline is degenerate (non-finite,
/// negative radii); [`Error::Image`] when a baked raster's buffer does not match its size.
pub fn build_drawing(
    fragments: &[Fragment],
    outlines: &[Outline],
    offsets: &[DVec2],
    baked: &[Baked],
    sheet: &SheetParams,
) -> Result<Drawing> {
    let n = fragments.len();
    if outlines.len() != n || offsets.len() != n || baked.len() != n {
        return Err(Error::Argument {
            name: "fragments",
            message: format!(
                "{n} fragments but {} outlines, {} offsets and {} baked images",
                outlines.len(),
                offsets.len(),
                baked.len()
            ),
        });
    }
    check_sheet(sheet)?;

    // Outlines in laid-out plane coordinates, and their common bounding box.
    let plane_paths = outlines
        .iter()
        .zip(offsets)
        .map(|(o, &d)| plane_outline(o, d))
        .collect::<Result<Vec<_>>>()?;
    let (lo, hi) = plane_paths
        .iter()
        .flatten()
        .filter_map(PathCmd::end)
        .fold(None, |acc: Option<(DVec2, DVec2)>, p| {
            Some(acc.map_or((p, p), |(a, b)| (a.min(p), b.max(p))))
        })
        .unwrap_or((DVec2::ZERO, DVec2::ZERO));

    let s = sheet.mm_per_unit;
    let m = sheet.margin_mm;
    let to_sheet = |q: DVec2| DVec2::new(m + s * (q.x - lo.x), m + s * (hi.y - q.y));
    let content = (hi - lo) * s;

    // The rasters are encoded in parallel (one fragment each); the first error in fragment
    // order is the one reported.
    let pngs: Vec<Result<Vec<u8>>> = fragments
        .par_iter()
        .zip(baked)
        .map(|(fragment, bake)| encode_png(bake, fragment.index))
        .collect();
    let pngs = pngs.into_iter().collect::<Result<Vec<_>>>()?;
    let mut drawn = Vec::with_capacity(n);
    for ((((fragment, outline), (&offset, bake)), path), png) in fragments
        .iter()
        .zip(outlines)
        .zip(offsets.iter().zip(baked))
        .zip(&plane_paths)
        .zip(pngs)
    {
        let image_size = DVec2::new(bake.width as f64, bake.height as f64) * bake.px_size * s;
        drawn.push(DrawnFragment {
            index: fragment.index,
            outline: path.iter().map(|c| map_cmd(c, s, &to_sheet)).collect(),
            png,
            image_min: to_sheet(bake.top_left + offset),
            image_size,
            // Beside the outline: placed below, once every outline is on the sheet.
            label_at: DVec2::ZERO,
            centre: to_sheet(label_point(outline) + offset),
            placement: Placement {
                origin: to_sheet(offset),
                mm_per_unit: s,
            },
            overlay: Default::default(),
        });
    }

    place_labels(&mut drawn, outlines, offsets, s, &to_sheet);

    let real_mm = nice_bar_length_mm(content.x, sheet.scale);
    let scale_bar = ScaleBar {
        origin: DVec2::new(m, m + content.y + BAR_GAP_MM),
        length_mm: real_mm / sheet.scale,
        divisions: bar_divisions(real_mm),
        label: length_label(real_mm),
        scale_label: format!("1:{}", format_number(sheet.scale)),
    };
    let block = scale_bar.extent();
    Ok(Drawing {
        width_mm: 2.0 * m + content.x.max(block.x),
        height_mm: 2.0 * m + content.y + BAR_GAP_MM + block.y,
        fragments: drawn,
        scale_bar,
        title: sheet.title.clone(),
        profile: None,
        title_block: None,
        legend: None,
    })
}

/// Puts every fragment's number beside its outline ([`labels::place`]), bottom fragment
/// first, clear of every outline and of the numbers placed before; a fragment without an
/// outline keeps its number at its centre.
fn place_labels(
    drawn: &mut [DrawnFragment],
    outlines: &[Outline],
    offsets: &[DVec2],
    s: f64,
    to_sheet: &dyn Fn(DVec2) -> DVec2,
) {
    let tol = LABEL_TOL_MM / s;
    let polygons: Vec<Vec<DVec2>> = outlines
        .iter()
        .zip(offsets)
        .map(|(o, &d)| {
            o.polygon(tol)
                .into_iter()
                .map(|q| to_sheet(q + d))
                .collect()
        })
        .collect();
    let mut taken = Vec::with_capacity(drawn.len());
    for (k, f) in drawn.iter_mut().enumerate() {
        let size = label_size(&f.label());
        f.label_at =
            labels::place(&polygons, k, size, LABEL_CLEARANCE_MM, &taken).unwrap_or(f.centre);
        taken.push(f.label_box());
    }
}

/// A number printed compactly and deterministically: at most 4 decimals, trailing zeros and
/// a trailing point trimmed, no negative zero; non-finite values print as `0`.
pub fn format_number(v: f64) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let s = format!("{v:.4}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" { "0".into() } else { s.into() }
}

/// The scale bar's real length in mm: the value of 1, 2 or 5 × 10^k mm (k ≥ 0) closest, in
/// ratio, to a quarter of the content's real width, so the bar covers about 1/5 to 1/3 of
/// the drawing (`content_width_mm` on the sheet, scale 1:`scale`). 10 mm when the content
/// has no width.
pub fn nice_bar_length_mm(content_width_mm: f64, scale: f64) -> f64 {
    let target = 0.25 * content_width_mm * scale;
    if !(target.is_finite() && target > 0.0) {
        return 10.0;
    }
    let mut best = 1.0;
    for k in 0..10 {
        for lead in [1.0, 2.0, 5.0] {
            let c = lead * 10f64.powi(k);
            if (c / target).ln().abs() < (best / target).ln().abs() {
                best = c;
            }
        }
    }
    best
}

/// Alternating divisions of a bar of `real_mm`: 5 for 1·10^k and 5·10^k, 4 for 2·10^k.
fn bar_divisions(real_mm: f64) -> u32 {
    let lead = real_mm / 10f64.powi(real_mm.log10().floor() as i32);
    if (lead - 2.0).abs() < 1e-9 { 4 } else { 5 }
}

/// "5 mm" below a centimetre, else whole centimetres ("10 cm").
fn length_label(real_mm: f64) -> String {
    if real_mm < 10.0 {
        format!("{} mm", format_number(real_mm))
    } else {
        format!("{} cm", format_number(real_mm / 10.0))
    }
}

fn check_sheet(sheet: &SheetParams) -> Result<()> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(sheet.mm_per_unit) {
        return Err(Error::Argument {
            name: "mm_per_unit",
            message: format!("{} is not a positive length", sheet.mm_per_unit),
        });
    }
    if !positive(sheet.scale) {
        return Err(Error::Argument {
            name: "scale",
            message: format!("1:{} is not a drawing scale", sheet.scale),
        });
    }
    if !(sheet.margin_mm.is_finite() && sheet.margin_mm >= 0.0) {
        return Err(Error::Argument {
            name: "margin_mm",
            message: format!("{} is not a margin", sheet.margin_mm),
        });
    }
    Ok(())
}

fn bad_outline(message: String) -> Error {
    Error::Argument {
        name: "outline",
        message,
    }
}

/// The outline moved by `offset`, as path commands in plane coordinates (Y up). Here an
/// `ArcTo`'s `sweep` means counter-clockwise in the plane; [`map_cmd`] converts it.
fn plane_outline(outline: &Outline, offset: DVec2) -> Result<Vec<PathCmd>> {
    match *outline {
        Outline::Rect { min, max } => {
            if !(min.is_finite() && max.is_finite()) {
                return Err(bad_outline(format!(
                    "rectangle {min:?}..{max:?} is not finite"
                )));
            }
            let (a, b) = (min.min(max) + offset, min.max(max) + offset);
            Ok(vec![
                PathCmd::MoveTo(DVec2::new(a.x, b.y)),
                PathCmd::LineTo(b),
                PathCmd::LineTo(DVec2::new(b.x, a.y)),
                PathCmd::LineTo(a),
                PathCmd::Close,
            ])
        }
        Outline::Sector {
            apex,
            rho_min,
            rho_max,
            theta,
            apex_above,
        } => {
            let finite = apex.is_finite() && rho_min.is_finite() && rho_max.is_finite();
            if !finite || !theta.is_finite() || rho_min < 0.0 || rho_max < rho_min || theta < 0.0 {
                return Err(bad_outline(format!(
                    "sector at {apex:?} with radii {rho_min}..{rho_max} and angle {theta} is degenerate"
                )));
            }
            let band = Band {
                apex: apex + offset,
                down: if apex_above { -1.0 } else { 1.0 },
            };
            let mut cmds = Vec::new();
            if crate::develop::outline::is_full_turn(theta) {
                cmds.push(PathCmd::MoveTo(band.at(rho_max, -PI)));
                band.arc(&mut cmds, rho_max, -PI, PI);
                cmds.push(PathCmd::Close);
                if rho_min > 0.0 {
                    cmds.push(PathCmd::MoveTo(band.at(rho_min, PI)));
                    band.arc(&mut cmds, rho_min, PI, -PI);
                    cmds.push(PathCmd::Close);
                }
            } else {
                let h = 0.5 * theta;
                cmds.push(PathCmd::MoveTo(band.at(rho_max, -h)));
                band.arc(&mut cmds, rho_max, -h, h);
                if rho_min > 0.0 {
                    cmds.push(PathCmd::LineTo(band.at(rho_min, h)));
                    band.arc(&mut cmds, rho_min, h, -h);
                } else {
                    cmds.push(PathCmd::LineTo(band.apex));
                }
                cmds.push(PathCmd::Close);
            }
            Ok(cmds)
        }
    }
}

/// A sector's polar frame: the point at (ρ, ψ) is `apex + ρ·(sin ψ, down·cos ψ)`, with
/// `down = −1` when the band hangs below the apex.
struct Band {
    apex: DVec2,
    down: f64,
}

impl Band {
    fn at(&self, rho: f64, psi: f64) -> DVec2 {
        self.apex + rho * DVec2::new(psi.sin(), self.down * psi.cos())
    }

    /// Appends the arc of radius `rho` from ψ0 (the current point) to ψ1, split at every
    /// multiple of π/2 strictly between them.
    fn arc(&self, cmds: &mut Vec<PathCmd>, rho: f64, psi0: f64, psi1: f64) {
        let dir = if psi1 >= psi0 { 1.0 } else { -1.0 };
        // Polar angle of the point is ψ − π/2 (down = −1) or π/2 − ψ (down = +1).
        let ccw = (dir > 0.0) == (self.down < 0.0);
        let mut stops = Vec::new();
        let (a, b) = (psi0.min(psi1), psi0.max(psi1));
        let mut k = (a / FRAC_PI_2).floor() as i64 + 1;
        while (k as f64) * FRAC_PI_2 < b - 1e-9 {
            let q = k as f64 * FRAC_PI_2;
            if q > a + 1e-9 {
                stops.push(q);
            }
            k += 1;
        }
        if dir < 0.0 {
            stops.reverse();
        }
        stops.push(psi1);
        let mut from = psi0;
        for to in stops {
            cmds.push(PathCmd::ArcTo {
                radius: rho,
                large_arc: (to - from).abs() > PI,
                sweep: ccw,
                to: self.at(rho, to),
            });
            from = to;
        }
    }
}

/// A plane command to the sheet: points through `to_sheet`, radii scaled by `s`; the y flip
/// turns counter-clockwise-in-the-plane into SVG's sweep-flag 0.
fn map_cmd(cmd: &PathCmd, s: f64, to_sheet: &impl Fn(DVec2) -> DVec2) -> PathCmd {
    match *cmd {
        PathCmd::MoveTo(p) => PathCmd::MoveTo(to_sheet(p)),
        PathCmd::LineTo(p) => PathCmd::LineTo(to_sheet(p)),
        PathCmd::ArcTo {
            radius,
            large_arc,
            sweep,
            to,
        } => PathCmd::ArcTo {
            radius: radius * s,
            large_arc,
            sweep: !sweep,
            to: to_sheet(to),
        },
        PathCmd::Close => PathCmd::Close,
    }
}

/// A point inside the band (plane, before layout): the middle of the sector's symmetry line
/// (ψ = 0, ρ halfway), or the rectangle's centre.
fn label_point(outline: &Outline) -> DVec2 {
    0.5 * (outline.top_centre() + outline.bottom_centre())
}

/// `bake` as PNG bytes (deterministic: fixed encoder settings). Empty for an empty raster.
fn encode_png(bake: &Baked, index: usize) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let err = |message: String| Error::Image {
        path: PathBuf::from(format!("decoration of fragment {index}")),
        message,
    };
    let expected = bake.width as usize * bake.height as usize * 4;
    if bake.rgba.len() != expected {
        return Err(err(format!(
            "{}×{} RGBA raster holds {} bytes instead of {expected}",
            bake.width,
            bake.height,
            bake.rgba.len()
        )));
    }
    if !(bake.px_size.is_finite() && bake.px_size > 0.0 && bake.top_left.is_finite()) {
        return Err(err(format!(
            "pixel size {} at {:?} cannot be placed",
            bake.px_size, bake.top_left
        )));
    }
    if expected == 0 {
        return Ok(Vec::new());
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(
            &bake.rgba,
            bake.width,
            bake.height,
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| err(format!("PNG encoding failed: {e}")))?;
    Ok(png)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::develop::distortion::Distortion;
    use crate::develop::frustum::Frustum;
    use crate::mesh::Mesh;
    use glam::DVec3;
    use std::f64::consts::TAU;

    pub(crate) fn assert_near(a: f64, b: f64, tol: f64) {
        assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
    }

    /// A fragment carrying `outline`; the mesh is a single triangle (only `index` is read).
    pub(crate) fn fragment(index: usize, outline: Outline) -> Fragment {
        let mesh = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Z],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        Fragment {
            index,
            frustum: Frustum {
                bottom: DVec2::new(0.0, 50.0),
                top: DVec2::new(40.0, 30.0),
            },
            map: Default::default(),
            mesh,
            plane: vec![DVec2::ZERO, DVec2::X, DVec2::Y],
            outline,
            distortion: Distortion::default(),
            at_axis: Default::default(),
        }
    }

    /// A `w`×`h` raster of one opaque colour.
    pub(crate) fn solid(w: u32, h: u32, rgba: [u8; 4], top_left: DVec2, px_size: f64) -> Baked {
        Baked {
            width: w,
            height: h,
            rgba: (0..w * h).flat_map(|_| rgba).collect(),
            top_left,
            px_size,
        }
    }

    pub(crate) fn sheet(mm_per_unit: f64, scale: f64) -> SheetParams {
        SheetParams {
            mm_per_unit,
            scale,
            margin_mm: 10.0,
            title: "test pot 1:1".into(),
        }
    }

    /// A baked raster covering `outline`'s bounding box `lo..hi` at `px` units per pixel.
    pub(crate) fn covering(lo: DVec2, hi: DVec2, px: f64, rgba: [u8; 4]) -> Baked {
        let w = ((hi.x - lo.x) / px).ceil() as u32;
        let h = ((hi.y - lo.y) / px).ceil() as u32;
        solid(w, h, rgba, DVec2::new(lo.x, hi.y), px)
    }

    /// One fragment drawn alone, no offset.
    pub(crate) fn single(outline: Outline, s: &SheetParams) -> Drawing {
        let f = fragment(3, outline);
        let b = solid(8, 4, [200, 30, 30, 255], DVec2::new(-100.0, 100.0), 25.0);
        build_drawing(&[f], &[outline], &[DVec2::ZERO], &[b], s).expect("drawing")
    }

    pub(crate) fn path_points(cmds: &[PathCmd]) -> (DVec2, DVec2) {
        cmds.iter()
            .filter_map(PathCmd::end)
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), p| {
                (a.min(p), b.max(p))
            })
    }

    /// The centre of an SVG arc with equal radii and no rotation (SVG 1.1, F.6.5).
    fn arc_centre(from: DVec2, to: DVec2, r: f64, large: bool, sweep: bool) -> DVec2 {
        let h = 0.5 * (from - to);
        let d2 = h.length_squared();
        let k = ((r * r - d2).max(0.0) / d2).sqrt();
        let sign = if large != sweep { 1.0 } else { -1.0 };
        sign * k * DVec2::new(h.y, -h.x) + 0.5 * (from + to)
    }

    /// Every arc of `cmds` has its centre at `centre` and the given radius set.
    fn check_arcs(cmds: &[PathCmd], centre: DVec2, radii: &[f64]) -> usize {
        let mut current = DVec2::ZERO;
        let mut arcs = 0;
        for c in cmds {
            if let PathCmd::ArcTo {
                radius,
                large_arc,
                sweep,
                to,
            } = *c
            {
                assert!(radii.iter().any(|r| (r - radius).abs() < 1e-9), "{radius}");
                let got = arc_centre(current, to, radius, large_arc, sweep);
                assert!((got - centre).length() < 1e-6, "centre {got} vs {centre}");
                assert!(!large_arc, "pieces span at most 90°");
                arcs += 1;
            }
            if let Some(p) = c.end() {
                current = p;
            }
        }
        arcs
    }

    #[test]
    fn sector_below_apex_maps_exactly() {
        // Band below the apex, 120°: plane bbox x ±80·sin60°, y 20..80.
        let o = Outline::Sector {
            apex: DVec2::new(0.0, 100.0),
            rho_min: 40.0,
            rho_max: 80.0,
            theta: 2.0 * PI / 3.0,
            apex_above: true,
        };
        let d = single(o, &sheet(0.5, 2.0));
        let f = &d.fragments[0];
        let kinds: Vec<u8> = f
            .outline
            .iter()
            .map(|c| match c {
                PathCmd::MoveTo(_) => b'M',
                PathCmd::LineTo(_) => b'L',
                PathCmd::ArcTo { .. } => b'A',
                PathCmd::Close => b'Z',
            })
            .collect();
        // Each arc is split at ψ = 0 (its lowest point).
        assert_eq!(kinds, b"MAALAAZ");
        let half_w = 80.0 * (PI / 3.0).sin();
        let (lo, hi) = path_points(&f.outline);
        assert_near(lo.x, 10.0, 1e-9);
        assert_near(hi.x, 10.0 + half_w, 1e-9);
        assert_near(lo.y, 10.0, 1e-9);
        assert_near(hi.y, 10.0 + 30.0, 1e-9);
        // Apex (0, 100) on the sheet: x = 10 + 0.5·half_w, y = 10 + 0.5·(80 − 100).
        let apex = DVec2::new(10.0 + 0.5 * half_w, 0.0);
        assert_eq!(check_arcs(&f.outline, apex, &[20.0, 40.0]), 4);
        // Outer arc goes left → bottom → right: counter-clockwise on the page, sweep 0.
        assert!(matches!(f.outline[1], PathCmd::ArcTo { sweep: false, .. }));
        // The centre sits at ρ = 60 straight below the apex: sheet y = 0 + 0.5·60.
        assert_near(f.centre.x, apex.x, 1e-9);
        assert_near(f.centre.y, 30.0, 1e-9);
        // The number stands under the left end, flush with the leftmost point (the outer
        // arc's end, sheet y 20) and clear of the arc below it, inside the outline's box.
        let b = f.label_box();
        assert_near(b.min.x, 10.0, 1e-9);
        assert!(b.min.y > 20.0 && b.max.y <= 40.0, "{b:?}");
        let poly: Vec<DVec2> = o
            .polygon(0.01)
            .into_iter()
            .map(|q| DVec2::new(10.0 + 0.5 * (q.x + half_w), 10.0 + 0.5 * (80.0 - q.y)))
            .collect();
        // (The placement sees the outline sampled within LABEL_TOL_MM.)
        assert!(
            !b.grown(LABEL_CLEARANCE_MM - LABEL_TOL_MM - 1e-9)
                .meets_polygon(&poly)
        );
        // The raster: 8×4 px of 25 units at (−100, 100) → 100×50 mm at the mapped corner.
        assert_near(f.image_size.x, 100.0, 1e-9);
        assert_near(f.image_size.y, 50.0, 1e-9);
        assert_near(f.image_min.x, 10.0 + 0.5 * (half_w - 100.0), 1e-9);
        assert_near(f.image_min.y, 10.0 + 0.5 * (80.0 - 100.0), 1e-9);
        assert_eq!(f.index, 3);
    }

    #[test]
    fn wide_sector_above_apex_is_split_at_quadrants() {
        // Band above the apex, 200°: x spans ±60 (ψ = ±90° inside), y from 60·cos100° to 60.
        let o = Outline::Sector {
            apex: DVec2::ZERO,
            rho_min: 30.0,
            rho_max: 60.0,
            theta: 200f64.to_radians(),
            apex_above: false,
        };
        let d = single(o, &sheet(1.0, 1.0));
        let f = &d.fragments[0];
        let (lo, hi) = path_points(&f.outline);
        let ymin = 60.0 * 100f64.to_radians().cos();
        assert_near(hi.x - lo.x, 120.0, 1e-9);
        assert_near(hi.y - lo.y, 60.0 - ymin, 1e-9);
        // Apex at sheet (10 + 60, 10 + 60); outer arc split at ψ = −90°, 0, 90° → 4 pieces.
        assert_eq!(
            check_arcs(&f.outline, DVec2::new(70.0, 70.0), &[30.0, 60.0]),
            8
        );
        // Outer arc goes left → top → right: clockwise on the page, sweep 1.
        assert!(matches!(f.outline[1], PathCmd::ArcTo { sweep: true, .. }));
        assert_near(f.centre.y, 70.0 - 45.0, 1e-9);
    }

    #[test]
    fn full_annulus_and_disc() {
        let ring = Outline::Sector {
            apex: DVec2::new(5.0, 5.0),
            rho_min: 10.0,
            rho_max: 20.0,
            theta: TAU,
            apex_above: true,
        };
        let d = single(ring, &sheet(1.0, 1.0));
        let f = &d.fragments[0];
        let moves = f
            .outline
            .iter()
            .filter(|c| matches!(c, PathCmd::MoveTo(_)))
            .count();
        assert_eq!(moves, 2, "outer circle and hole");
        assert_eq!(
            check_arcs(&f.outline, DVec2::new(30.0, 30.0), &[10.0, 20.0]),
            8
        );
        let (lo, hi) = path_points(&f.outline);
        assert_near(lo.x, 10.0, 1e-9);
        assert_near(hi.y, 50.0, 1e-9);

        let disc = Outline::Sector {
            apex: DVec2::new(5.0, 5.0),
            rho_min: 0.0,
            rho_max: 20.0,
            theta: TAU,
            apex_above: true,
        };
        let d = single(disc, &sheet(1.0, 1.0));
        let cmds = &d.fragments[0].outline;
        assert_eq!(cmds.len(), 6, "M, four quarter arcs, Z: {cmds:?}");
        // A pie: M, arcs, L to the apex, Z.
        let pie = Outline::Sector {
            apex: DVec2::new(5.0, 5.0),
            rho_min: 0.0,
            rho_max: 20.0,
            theta: 1.0,
            apex_above: true,
        };
        let d = single(pie, &sheet(1.0, 1.0));
        let cmds = &d.fragments[0].outline;
        let apex_on_sheet = cmds[cmds.len() - 2];
        let (lo, hi) = path_points(cmds);
        assert_eq!(
            apex_on_sheet,
            PathCmd::LineTo(DVec2::new(0.5 * (lo.x + hi.x), lo.y))
        );
    }

    #[test]
    fn rect_and_offsets() {
        let a = Outline::Rect {
            min: DVec2::new(-50.0, 0.0),
            max: DVec2::new(50.0, 20.0),
        };
        let b = Outline::Rect {
            min: DVec2::new(-25.0, 0.0),
            max: DVec2::new(25.0, 10.0),
        };
        let frags = [fragment(0, a), fragment(1, b)];
        let offsets = [DVec2::ZERO, DVec2::new(0.0, 30.0)];
        let baked = [
            solid(2, 2, [0, 0, 255, 255], DVec2::new(-50.0, 20.0), 10.0),
            solid(1, 1, [0, 255, 0, 255], DVec2::new(-25.0, 10.0), 10.0),
        ];
        let d = build_drawing(&frags, &[a, b], &offsets, &baked, &sheet(2.0, 1.0)).expect("ok");
        // Content: x −50..50, y 0..40 → 200 × 80 mm at margin 10.
        let top = &d.fragments[1];
        assert_eq!(
            top.outline,
            vec![
                PathCmd::MoveTo(DVec2::new(60.0, 10.0)),
                PathCmd::LineTo(DVec2::new(160.0, 10.0)),
                PathCmd::LineTo(DVec2::new(160.0, 30.0)),
                PathCmd::LineTo(DVec2::new(60.0, 30.0)),
                PathCmd::Close,
            ]
        );
        assert_eq!(top.centre, DVec2::new(110.0, 20.0));
        // The narrow top one's number left of it, halfway up its side; the wide bottom one's
        // over its upper-left corner (left of it would widen the sheet).
        let b = top.label_box();
        assert_near(b.max.x, 60.0 - LABEL_CLEARANCE_MM, 1e-9);
        assert_near(b.centre().y, 20.0, 1e-9);
        let b = d.fragments[0].label_box();
        assert_near(b.min.x, 10.0, 1e-9);
        assert_near(b.max.y, 50.0 - LABEL_CLEARANCE_MM, 1e-9);
        assert_eq!(top.image_min, DVec2::new(60.0, 10.0));
        assert_eq!(top.image_size, DVec2::new(20.0, 20.0));
        let bottom = &d.fragments[0];
        assert_eq!(
            path_points(&bottom.outline),
            (DVec2::new(10.0, 50.0), DVec2::new(210.0, 90.0))
        );
        // Scale bar 8 mm under the content; the sheet ends a margin below its texts.
        assert_eq!(d.scale_bar.origin, DVec2::new(10.0, 98.0));
        assert_near(
            d.height_mm,
            98.0 + BAR_THICKNESS_MM + BAR_TEXT_GAP_MM + BAR_TEXT_MM + 10.0,
            1e-12,
        );
        assert_near(d.width_mm, 220.0, 1e-12);
        assert_eq!(d.title, "test pot 1:1");
    }

    /// Every fragment number of a laid-out pot (sectors below and above their apexes, a
    /// rectangle, a full annulus, packed as the layout packs them) stands clear of every
    /// outline and of every other number, and at the size of the profile's numbers.
    #[test]
    fn fragment_numbers_stay_off_every_outline() {
        let below = |rho_min: f64, rho_max: f64, theta: f64| Outline::Sector {
            apex: DVec2::new(0.0, rho_max + 20.0),
            rho_min,
            rho_max,
            theta,
            apex_above: true,
        };
        let above = |rho_min: f64, rho_max: f64, theta: f64| Outline::Sector {
            apex: DVec2::new(0.0, -rho_min),
            rho_min,
            rho_max,
            theta,
            apex_above: false,
        };
        let outlines = [
            below(60.0, 90.0, 2.2),
            Outline::Rect {
                min: DVec2::new(-150.0, 0.0),
                max: DVec2::new(150.0, 40.0),
            },
            above(120.0, 150.0, 1.4),
            above(30.0, 50.0, 3.0),
            below(5.0, 25.0, TAU),
        ];
        let offsets = crate::develop::layout::layout(&outlines, 5.0, 0.05);
        let frags: Vec<Fragment> = (0..outlines.len())
            .map(|k| fragment(k, outlines[k]))
            .collect();
        let baked: Vec<Baked> = outlines
            .iter()
            .map(|_| solid(1, 1, [9, 9, 9, 255], DVec2::ZERO, 1.0))
            .collect();
        let d = build_drawing(&frags, &outlines, &offsets, &baked, &sheet(1.0, 1.0)).expect("ok");
        let polygons: Vec<Vec<DVec2>> = outlines
            .iter()
            .zip(&offsets)
            .map(|(o, off)| {
                let q0 = d.fragments[0].placement.origin - offsets[0] * DVec2::new(1.0, -1.0);
                o.polygon(0.01)
                    .into_iter()
                    .map(|q| q0 + (q + *off) * DVec2::new(1.0, -1.0))
                    .collect()
            })
            .collect();
        for (k, f) in d.fragments.iter().enumerate() {
            let b = f.label_box();
            assert_near(b.max.y - b.min.y, LABEL_HEIGHT_MM, 1e-12);
            for (j, p) in polygons.iter().enumerate() {
                assert!(
                    !b.grown(LABEL_CLEARANCE_MM - 0.1).meets_polygon(p),
                    "number {k} on outline {j}: {b:?}"
                );
            }
            for g in &d.fragments[..k] {
                assert!(!b.overlaps(&g.label_box()), "numbers {k} and {}", g.index);
            }
        }
    }

    #[test]
    fn scale_bar_is_a_nice_fraction_of_the_width() {
        // 300 mm wide at 1:1 → 10 cm, at 1:5 (60 mm on the sheet) → still 10 cm = 20 mm.
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(300.0, 100.0),
        };
        let d1 = single(o, &sheet(1.0, 1.0));
        assert_eq!(d1.scale_bar.label, "10 cm");
        assert_eq!(d1.scale_bar.scale_label, "1:1");
        assert_near(d1.scale_bar.length_mm, 100.0, 1e-12);
        assert_eq!(d1.scale_bar.divisions, 5);
        let d5 = single(o, &sheet(0.2, 5.0));
        assert_eq!(d5.scale_bar.label, "10 cm");
        assert_eq!(d5.scale_bar.scale_label, "1:5");
        assert_near(d5.scale_bar.length_mm, 20.0, 1e-12);
        // 200 mm wide → 5 cm; 1:2.5 prints compactly.
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(200.0, 10.0),
        };
        let d = single(o, &sheet(0.4, 2.5));
        assert_eq!(d.scale_bar.label, "5 cm");
        assert_eq!(d.scale_bar.scale_label, "1:2.5");
        assert_near(d.scale_bar.length_mm, 20.0, 1e-12);
        // Over a range of widths the bar stays near a quarter of the content.
        for w in [7.0, 33.0, 120.0, 480.0, 999.0, 4000.0] {
            for n in [1.0, 2.0, 5.0, 10.0] {
                let real = nice_bar_length_mm(w, n);
                let frac = real / n / w;
                assert!((0.15..=0.4).contains(&frac), "{w} mm at 1:{n}: {frac}");
                let lead = real / 10f64.powi(real.log10().floor() as i32);
                assert!([1.0, 2.0, 5.0].iter().any(|l| (l - lead).abs() < 1e-9));
            }
        }
        assert_eq!(length_label(5.0), "5 mm");
        assert_eq!(length_label(200.0), "20 cm");
        assert_eq!(bar_divisions(20.0), 4);
    }

    #[test]
    fn numbers_print_compactly() {
        assert_eq!(format_number(1.0), "1");
        assert_eq!(format_number(-0.00001), "0");
        assert_eq!(format_number(12.345678), "12.3457");
        assert_eq!(format_number(0.5), "0.5");
        assert_eq!(format_number(-3.25), "-3.25");
        assert_eq!(format_number(f64::NAN), "0");
    }

    #[test]
    fn bad_inputs_are_errors() {
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::ONE,
        };
        let f = fragment(0, o);
        let b = solid(1, 1, [0; 4], DVec2::ZERO, 1.0);
        let s = sheet(1.0, 1.0);
        assert!(matches!(
            build_drawing(
                std::slice::from_ref(&f),
                &[o],
                &[],
                std::slice::from_ref(&b),
                &s
            ),
            Err(Error::Argument {
                name: "fragments",
                ..
            })
        ));
        let mut short = b.clone();
        short.rgba.pop();
        assert!(matches!(
            build_drawing(std::slice::from_ref(&f), &[o], &[DVec2::ZERO], &[short], &s),
            Err(Error::Image { .. })
        ));
        let bad = Outline::Sector {
            apex: DVec2::ZERO,
            rho_min: 2.0,
            rho_max: 1.0,
            theta: 1.0,
            apex_above: true,
        };
        assert!(
            build_drawing(
                std::slice::from_ref(&f),
                &[bad],
                &[DVec2::ZERO],
                std::slice::from_ref(&b),
                &s
            )
            .is_err()
        );
        let zero_scale = SheetParams {
            scale: 0.0,
            ..s.clone()
        };
        assert!(
            build_drawing(
                std::slice::from_ref(&f),
                &[o],
                &[DVec2::ZERO],
                std::slice::from_ref(&b),
                &zero_scale
            )
            .is_err()
        );
        // An empty raster is not an error: the fragment has no image.
        let empty = solid(0, 0, [0; 4], DVec2::ZERO, 1.0);
        let d = build_drawing(&[f], &[o], &[DVec2::ZERO], &[empty], &s).expect("ok");
        assert!(d.fragments[0].png.is_empty());
        // No fragments: an empty sheet with a 1 cm bar.
        let d = build_drawing(&[], &[], &[], &[], &s).expect("ok");
        assert_eq!(d.scale_bar.label, "1 cm");
    }

    #[test]
    fn baked_png_round_trips() {
        let o = Outline::Rect {
            min: DVec2::ZERO,
            max: DVec2::new(3.0, 2.0),
        };
        let mut b = solid(3, 2, [10, 20, 30, 255], DVec2::new(0.0, 2.0), 1.0);
        b.rgba[0..4].copy_from_slice(&[1, 2, 3, 0]);
        let d = build_drawing(
            &[fragment(0, o)],
            &[o],
            &[DVec2::ZERO],
            std::slice::from_ref(&b),
            &sheet(1.0, 1.0),
        )
        .expect("ok");
        let img = image::load_from_memory(&d.fragments[0].png)
            .expect("png")
            .to_rgba8();
        assert_eq!((img.width(), img.height()), (3, 2));
        assert_eq!(img.as_raw(), &b.rgba);
    }
}
