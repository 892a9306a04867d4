//! The sheet's sizes in mm: text heights, gaps and margins of the rollout, its scale bar,
//! the overlays' annotations and legend, the profile and the title block. One place for them,
//! so the drawing, its overlays, the sheet and the writers read the same values.

// The rollout and its scale bar.
/// Cap height of the fragment numbers, mm (as the profile's, [`PROFILE_LABEL_MM`]).
pub const LABEL_HEIGHT_MM: f64 = 3.0;
/// Free space kept between a fragment number and any outline, mm.
pub const LABEL_CLEARANCE_MM: f64 = 1.5;
/// How closely the outlines are sampled to keep the numbers off them, mm on the sheet.
pub const LABEL_TOL_MM: f64 = 0.05;
/// Vertical distance from the bottom of the content to the top of the scale bar, mm.
pub const BAR_GAP_MM: f64 = 8.0;
/// Thickness of the scale bar, mm.
pub const BAR_THICKNESS_MM: f64 = 2.0;
/// Cap height of the scale bar's texts, mm.
pub const BAR_TEXT_MM: f64 = 2.5;
/// Gap between the bar and its length label below it, mm.
pub const BAR_TEXT_GAP_MM: f64 = 1.5;
/// Gap between the bar (or its label) and the scale ("1:5") on its right, mm.
pub const BAR_SCALE_GAP_MM: f64 = 4.0;

// The overlays: annotations and the legend.
/// Cap height of the stretch annotations, mm.
pub const ANNOTATION_MM: f64 = 2.0;
/// Gap between the scale bar block and the legend on its right, mm.
pub const LEGEND_GAP_MM: f64 = 10.0;
/// Width of one class's swatch in the legend, mm.
pub const SWATCH_MM: f64 = 2.5;
/// Height of the legend's colour ramp, mm.
pub const RAMP_MM: f64 = 3.0;
/// Gap between the ramp and its tick labels, mm.
pub const TICK_GAP_MM: f64 = 1.5;
/// Margin kept right of and below the legend when the sheet grows for it, mm.
pub const LEGEND_MARGIN_MM: f64 = 10.0;

// The profile and the title block.
/// Gap between the profile and the rollout, mm.
pub const BLOCK_GAP_MM: f64 = 15.0;
/// Cap height of the profile's texts and fragment numbers, mm.
pub const PROFILE_TEXT_MM: f64 = 2.5;
/// Cap height of the profile's fragment numbers, mm.
pub const PROFILE_LABEL_MM: f64 = 3.0;
/// How far the cut lines reach past the silhouette, and the gap before the numbers, mm.
pub const CUT_OVERHANG_MM: f64 = 3.0;
/// How far the axis reaches past the foot and the rim, mm.
pub const AXIS_OVERHANG_MM: f64 = 4.0;
/// Cap height of the title block's texts, mm.
pub const TITLE_TEXT_MM: f64 = 2.5;
/// Height of one title-block row, mm.
pub const TITLE_ROW_MM: f64 = 5.0;
/// Inner padding of a title-block cell, mm.
pub const TITLE_PAD_MM: f64 = 1.5;
