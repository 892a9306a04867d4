//! The drawing: a plain value in millimetres on the sheet (SVG convention: x right, y down),
//! built from laid-out fragments. The SVG writer and the PNG rasteriser both consume it.
//!
//! OWNER: drawing/svg helper.

use crate::bake::Baked;
use crate::outline::Outline;
use crate::unroll::Fragment;
use glam::DVec2;

/// One command of an outline path, in mm on the sheet (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathCmd {
    MoveTo(DVec2),
    LineTo(DVec2),
    /// SVG elliptical-arc command with equal radii.
    ArcTo {
        radius: f64,
        large_arc: bool,
        sweep: bool,
        to: DVec2,
    },
    Close,
}

/// A fragment as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct DrawnFragment {
    /// Segment index (bottom = 0), also the label shown.
    pub index: usize,
    /// Exact outline (arcs as arcs), mm on the sheet.
    pub outline: Vec<PathCmd>,
    /// The baked decoration as PNG bytes, placed at `image_min` with size `image_size` (mm).
    pub png: Vec<u8>,
    pub image_min: DVec2,
    pub image_size: DVec2,
    /// Where the fragment's number is written (mm).
    pub label_at: DVec2,
}

/// A scale bar: `length_mm` on the sheet representing `label` (e.g. "5 cm").
#[derive(Clone, Debug, PartialEq)]
pub struct ScaleBar {
    pub origin: DVec2,
    pub length_mm: f64,
    /// Number of alternating black/white divisions.
    pub divisions: u32,
    pub label: String,
}

/// The whole sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    pub width_mm: f64,
    pub height_mm: f64,
    pub fragments: Vec<DrawnFragment>,
    pub scale_bar: ScaleBar,
    /// Free text for the title (file name, scale).
    pub title: String,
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
    pub title: String,
}

/// Lays the drawing out: fragment `i` is moved by `offsets[i]` (model units, plane Y up) and
/// converted to mm on the sheet with y down; `baked[i]` is encoded as PNG.
pub fn build_drawing(
    fragments: &[Fragment],
    outlines: &[Outline],
    offsets: &[DVec2],
    baked: &[Baked],
    sheet: &SheetParams,
) -> crate::Result<Drawing> {
    let _ = (fragments, outlines, offsets, baked, sheet);
    unimplemented!("drawing helper")
}
