//! Every tunable of the pipeline in one place, with its default.
//!
//! The CLI, the TUI and session files all fill this struct; stages take the fields they need
//! as plain arguments (tolerances included), never from a global.

use serde::{Deserialize, Serialize};

/// Which wall of the vessel is unrolled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Triangles facing away from the axis (the painted exterior). Default.
    #[default]
    Outer,
    /// Triangles facing the axis (bowls are often painted inside).
    Inner,
}

/// Which of the line art's two luminance classes is the ink.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Ink {
    /// The darker class: dark paint on lighter clay, and black gloss round figures
    /// reserved in the clay (red-figure: the figures come out as holes in the black).
    /// Default.
    #[default]
    Dark,
    /// The lighter class: white slip or light paint on dark clay.
    Light,
}

/// How each segment's frustum is fitted to its profile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum FitKind {
    /// The paper's fit: the radii at the segment's two ends.
    Ends,
    /// Area-weighted orthogonal least squares of the profile in the (height, radius) plane.
    #[default]
    Lsq,
}

/// The developable surface each segment is approximated by (the paper's Figure 10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum SurfaceModel {
    /// One conical frustum per segment (the paper's method). Default.
    #[default]
    Frustum,
    /// The whole pot on one cylinder (no cuts).
    Cylinder,
    /// One cylinder per segment.
    PiecewiseCylinder,
}

/// How the cuts are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum SegmentMode {
    /// Cuts for fidelity (`fidelity`): every frieze whole and apart from its neighbours, the
    /// stretch of each fragment bounded, nothing folded. Default.
    #[default]
    Fidelity,
    /// The paper's rule: Eq. 1 cuts where the curve crosses ε, Eq. 6 merging.
    Paper,
}

impl SegmentMode {
    /// The mode of a session file that names none: it was saved before the fidelity mode
    /// existed, so the paper's (which it reproduces).
    pub fn saved_before_modes() -> SegmentMode {
        SegmentMode::Paper
    }
}

/// What the optional distortion map of the drawing colours each triangle by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum DistortionMap {
    /// Plane area over 3D area.
    Area,
    /// Sander's L2 stretch.
    L2,
}

/// Length unit of the model's coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Millimetres.
    #[default]
    Mm,
    /// Centimetres.
    Cm,
    /// Metres.
    M,
}

impl Units {
    /// Millimetres per model unit.
    pub fn mm_per_unit(self) -> f64 {
        match self {
            Units::Mm => 1.0,
            Units::Cm => 10.0,
            Units::M => 1000.0,
        }
    }
}

/// How the profile and the rollout share the sheet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Orientation {
    /// Profile left of the rollout (a landscape sheet). Default.
    #[default]
    Landscape,
    /// Profile above the rollout (a portrait sheet).
    Portrait,
}

/// The paper the sheet is drawn for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Paper {
    /// Sized to the content. Default.
    #[default]
    #[serde(rename = "fit")]
    Fit,
    /// ISO A4, 210 × 297 mm.
    A4,
    /// ISO A3, 297 × 420 mm.
    A3,
}

/// The parameters of one run. `Default` gives the documented defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Params {
    /// Turn the estimated axis upside down (the mouth rule chose the wrong end).
    pub flip: bool,
    /// Side-view height in pixels (the gradient curve has one value per row).
    pub view_px: u32,
    /// ε of Eq. 1, in 0..1 of the normalised curve; `None` = automatic (see `cuts::auto_threshold`).
    pub threshold: Option<f64>,
    /// How the cuts are chosen (a session file without it: [`SegmentMode::Paper`]).
    #[serde(default = "SegmentMode::saved_before_modes")]
    pub segment: SegmentMode,
    /// Paper: cuts closer together than this percentage of the pot's height are dropped.
    /// Fidelity: plain gaps narrower than half of it do not part two friezes, and a cut is
    /// kept this far from a frieze when the gap allows.
    pub min_band_pct: f64,
    /// Fidelity: the largest L2 stretch of a fragment (predicted, then checked over its
    /// triangles; a band over it is split).
    pub max_stretch: f64,
    /// Fidelity: the largest L∞ stretch of a fragment, as predicted from its profile's
    /// steepest turn away from its frustum.
    pub max_linf: f64,
    /// Fidelity: decorated runs of the curve at least this tall (mm on the pot; at most
    /// `min_band_pct` of the height) are friezes, kept whole and apart from each other.
    pub min_frieze_mm: f64,
    /// Window of the running median applied to the gradient curve before thresholding, in
    /// percent of the pot's height (0 = none). Removes the one-row spikes that wavy border
    /// lines and scan noise leave, without moving the edges of bands.
    pub smooth_pct: f64,
    /// Unroll the exterior or the interior wall.
    pub side: Side,
    /// Frustum fit.
    pub fit: FitKind,
    /// Surface model.
    pub model: SurfaceModel,
    /// Seam azimuth in degrees about the axis, from the input's +z direction.
    pub seam_deg: f64,
    /// Eq. 6: segments whose mean gradient (0..1 of the curve) is below this are merged;
    /// `None` = ε itself: a segment whose curve lies below the threshold on average is one
    /// of the gaps Eq. 1 cuts out between decorated bands (on real scans the plain clay has a
    /// noise floor well above any fixed small value).
    pub plain: Option<f64>,
    /// Apply Eq. 6 automatically.
    pub auto_merge: bool,
    /// Manual merges of neighbouring fragments (`--merge A,B`): every pair names fragments as
    /// these same parameters without any index merge number them (bottom = 0, the numbers of
    /// the sheet and of the TUI's list), and every crossing inside the two is switched off as
    /// in `disabled_cuts` ([`crate::pipeline::segment`]).
    pub merges: Vec<(usize, usize)>,
    /// Crossings (raw Eq. 1 cuts) switched off by hand (heights from the foot, model units):
    /// a crossing within [`CUT_MATCH_FRAC`] of the height of one listed here is removed,
    /// merging the strips on either side.
    pub disabled_cuts: Vec<f64>,
    /// Raw cuts that the automatic merge must keep (heights, matched the same way): set when a
    /// merged segment is split again by hand.
    pub kept_cuts: Vec<f64>,
    /// Gap between laid-out fragments, in mm on the drawing.
    pub gap_mm: f64,
    /// Unit of the model's coordinates; `None` = automatic (see [`resolve_units`]).
    pub units: Option<Units>,
    /// Drawing scale 1:N.
    pub scale: f64,
    /// Bake resolution in dots per inch on the drawing; `None` = the texture's own density
    /// capped at 300.
    pub dpi: Option<f64>,
    /// Width in pixels of the PNG preview.
    pub preview_px: u32,
    /// Geometric tolerance of outlines and the layout, in mm on the drawing.
    pub tolerance_mm: f64,
    /// The objects of the model file to unroll (glTF nodes, OBJ `o`/`g` names), a union;
    /// `all` for every object; empty = the vessel found among them (see
    /// `io::select_objects`). Written to the report as `object`: null when empty, the name
    /// when one, the list when several.
    #[serde(
        rename = "object",
        serialize_with = "objects_as_written",
        deserialize_with = "objects_as_read"
    )]
    pub objects: Vec<String>,
    /// Unroll handles, spouts and lugs with the body instead of leaving them out (see
    /// `handles`).
    pub keep_handles: bool,
    /// Facets whose normal is more than this many degrees from their segment's frustum normal
    /// are left out of the rollout (they would collapse onto slivers; see `facets`); 90 keeps
    /// every facet.
    pub max_tilt_deg: f64,
    /// Profile beside (landscape) or above (portrait) the rollout.
    pub sheet: Orientation,
    /// Paper size; on A4/A3 the drawing scale is the largest standard one, at most `scale`,
    /// at which the sheet fits.
    pub paper: Paper,
    /// Also write the sheet as PDF.
    pub pdf: bool,
    /// The date in the title block, `YYYY-MM-DD`; `None` = today (UTC).
    pub date: Option<String>,
    /// Trace the decoration into vector line art (the `linework` layer).
    pub linework: bool,
    /// Ink is luminance below this (0..1); `None` = Otsu's threshold, per fragment.
    pub ink_threshold: Option<f64>,
    /// Which luminance class is the ink.
    pub ink: Ink,
    /// Smoothing/simplification tolerance of the line art, mm on the drawing.
    pub line_tol_mm: f64,
    /// Colour every unrolled triangle by this (the `distortion` layer); `None` = no map.
    pub distortion_map: Option<DistortionMap>,
    /// Write each fragment's L2 / L∞ stretch in its middle.
    pub annotate: bool,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            flip: false,
            view_px: 1024,
            threshold: None,
            segment: SegmentMode::Fidelity,
            min_band_pct: 2.0,
            max_stretch: 1.005,
            max_linf: 1.5,
            min_frieze_mm: 4.0,
            smooth_pct: 1.0,
            side: Side::Outer,
            fit: FitKind::Lsq,
            model: SurfaceModel::Frustum,
            seam_deg: 0.0,
            plain: None,
            auto_merge: true,
            merges: Vec::new(),
            disabled_cuts: Vec::new(),
            kept_cuts: Vec::new(),
            gap_mm: 5.0,
            units: None,
            scale: 1.0,
            dpi: None,
            preview_px: 1200,
            tolerance_mm: 0.05,
            objects: Vec::new(),
            keep_handles: false,
            max_tilt_deg: 75.0,
            sheet: Orientation::Landscape,
            paper: Paper::Fit,
            pdf: false,
            date: None,
            linework: true,
            ink_threshold: None,
            ink: Ink::Dark,
            line_tol_mm: 0.1,
            distortion_map: None,
            annotate: false,
        }
    }
}

/// A field of [`Params`], named by errors about it; front-ends map it to their own name for
/// it (the command line to its option).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// [`Params::flip`].
    Flip,
    /// [`Params::view_px`].
    ViewPx,
    /// [`Params::threshold`].
    Threshold,
    /// [`Params::segment`].
    Segment,
    /// [`Params::min_band_pct`].
    MinBandPct,
    /// [`Params::max_stretch`].
    MaxStretch,
    /// [`Params::max_linf`].
    MaxLinf,
    /// [`Params::min_frieze_mm`].
    MinFriezeMm,
    /// [`Params::smooth_pct`].
    SmoothPct,
    /// [`Params::side`].
    Side,
    /// [`Params::fit`].
    Fit,
    /// [`Params::model`].
    Model,
    /// [`Params::seam_deg`].
    SeamDeg,
    /// [`Params::plain`].
    Plain,
    /// [`Params::auto_merge`].
    AutoMerge,
    /// [`Params::merges`].
    Merges,
    /// [`Params::disabled_cuts`].
    DisabledCuts,
    /// [`Params::kept_cuts`].
    KeptCuts,
    /// [`Params::gap_mm`].
    GapMm,
    /// [`Params::units`].
    Units,
    /// [`Params::scale`].
    Scale,
    /// [`Params::dpi`].
    Dpi,
    /// [`Params::preview_px`].
    PreviewPx,
    /// [`Params::tolerance_mm`].
    ToleranceMm,
    /// [`Params::objects`].
    Object,
    /// [`Params::keep_handles`].
    KeepHandles,
    /// [`Params::max_tilt_deg`].
    MaxTiltDeg,
    /// [`Params::sheet`].
    Sheet,
    /// [`Params::paper`].
    Paper,
    /// [`Params::pdf`].
    Pdf,
    /// [`Params::date`].
    Date,
    /// [`Params::linework`].
    Linework,
    /// [`Params::ink_threshold`].
    InkThreshold,
    /// [`Params::ink`].
    Ink,
    /// [`Params::line_tol_mm`].
    LineTolMm,
    /// [`Params::distortion_map`].
    DistortionMap,
    /// [`Params::annotate`].
    Annotate,
}

impl Field {
    /// Every field, in the order of [`Params`].
    pub const ALL: [Field; 37] = [
        Field::Flip,
        Field::ViewPx,
        Field::Threshold,
        Field::Segment,
        Field::MinBandPct,
        Field::MaxStretch,
        Field::MaxLinf,
        Field::MinFriezeMm,
        Field::SmoothPct,
        Field::Side,
        Field::Fit,
        Field::Model,
        Field::SeamDeg,
        Field::Plain,
        Field::AutoMerge,
        Field::Merges,
        Field::DisabledCuts,
        Field::KeptCuts,
        Field::GapMm,
        Field::Units,
        Field::Scale,
        Field::Dpi,
        Field::PreviewPx,
        Field::ToleranceMm,
        Field::Object,
        Field::KeepHandles,
        Field::MaxTiltDeg,
        Field::Sheet,
        Field::Paper,
        Field::Pdf,
        Field::Date,
        Field::Linework,
        Field::InkThreshold,
        Field::Ink,
        Field::LineTolMm,
        Field::DistortionMap,
        Field::Annotate,
    ];

    /// The field's name in [`Params`] and in session files.
    pub fn name(self) -> &'static str {
        match self {
            Field::Flip => "flip",
            Field::ViewPx => "view_px",
            Field::Threshold => "threshold",
            Field::Segment => "segment",
            Field::MinBandPct => "min_band_pct",
            Field::MaxStretch => "max_stretch",
            Field::MaxLinf => "max_linf",
            Field::MinFriezeMm => "min_frieze_mm",
            Field::SmoothPct => "smooth_pct",
            Field::Side => "side",
            Field::Fit => "fit",
            Field::Model => "model",
            Field::SeamDeg => "seam_deg",
            Field::Plain => "plain",
            Field::AutoMerge => "auto_merge",
            Field::Merges => "merges",
            Field::DisabledCuts => "disabled_cuts",
            Field::KeptCuts => "kept_cuts",
            Field::GapMm => "gap_mm",
            Field::Units => "units",
            Field::Scale => "scale",
            Field::Dpi => "dpi",
            Field::PreviewPx => "preview_px",
            Field::ToleranceMm => "tolerance_mm",
            Field::Object => "object",
            Field::KeepHandles => "keep_handles",
            Field::MaxTiltDeg => "max_tilt_deg",
            Field::Sheet => "sheet",
            Field::Paper => "paper",
            Field::Pdf => "pdf",
            Field::Date => "date",
            Field::Linework => "linework",
            Field::InkThreshold => "ink_threshold",
            Field::Ink => "ink",
            Field::LineTolMm => "line_tol_mm",
            Field::DistortionMap => "distortion_map",
            Field::Annotate => "annotate",
        }
    }
}

impl std::fmt::Display for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A parameter outside the range where it makes sense: which one, and what is wrong with it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid parameter {field}: {message}")]
pub struct ParamError {
    /// The parameter.
    pub field: Field,
    /// What is wrong, in words that name no front-end (no option, no key).
    pub message: String,
}

impl ParamError {
    /// A [`ParamError`] on `field`.
    pub fn new(field: Field, message: impl Into<String>) -> Self {
        ParamError {
            field,
            message: message.into(),
        }
    }
}

impl Params {
    /// Checks every parameter for range; the first one out of range is the error.
    pub fn validate(&self) -> Result<(), ParamError> {
        let bad = |field, message: String| Err(ParamError::new(field, message));
        if !(16..=16384).contains(&self.view_px) {
            return bad(
                Field::ViewPx,
                format!("{} is outside 16..16384", self.view_px),
            );
        }
        if let Some(t) = self.threshold.filter(|t| !(0.0..=1.0).contains(t)) {
            return bad(Field::Threshold, format!("{t} is outside 0..1"));
        }
        if !(0.0..50.0).contains(&self.min_band_pct) {
            return bad(
                Field::MinBandPct,
                format!("{} is outside 0..50 %", self.min_band_pct),
            );
        }
        if !(1.0..=10.0).contains(&self.max_stretch) {
            return bad(
                Field::MaxStretch,
                format!("{} is outside 1..10", self.max_stretch),
            );
        }
        if !(1.0..=100.0).contains(&self.max_linf) {
            return bad(
                Field::MaxLinf,
                format!("{} is outside 1..100", self.max_linf),
            );
        }
        if !(0.0..=1000.0).contains(&self.min_frieze_mm) {
            return bad(
                Field::MinFriezeMm,
                format!("{} mm is outside 0..1000", self.min_frieze_mm),
            );
        }
        if !(0.0..=20.0).contains(&self.smooth_pct) {
            return bad(
                Field::SmoothPct,
                format!("{} is outside 0..20 %", self.smooth_pct),
            );
        }
        if let Some(p) = self.plain.filter(|p| !(0.0..=1.0).contains(p)) {
            return bad(Field::Plain, format!("{p} is outside 0..1"));
        }
        if !(0.0..=1000.0).contains(&self.gap_mm) {
            return bad(
                Field::GapMm,
                format!("{} mm is outside 0..1000", self.gap_mm),
            );
        }
        if !self.seam_deg.is_finite() {
            return bad(Field::SeamDeg, "must be a finite angle".into());
        }
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return bad(
                Field::Scale,
                format!("1:{} is not a drawing scale", self.scale),
            );
        }
        if !(0.0..=90.0).contains(&self.max_tilt_deg) {
            return bad(
                Field::MaxTiltDeg,
                format!("{} is outside 0..90 degrees", self.max_tilt_deg),
            );
        }
        if let Some(d) = self.dpi.filter(|d| !(1.0..=2400.0).contains(d)) {
            return bad(Field::Dpi, format!("{d} is outside 1..2400"));
        }
        if !(16..=20000).contains(&self.preview_px) {
            return bad(
                Field::PreviewPx,
                format!("{} is outside 16..20000", self.preview_px),
            );
        }
        if let Some(t) = self.ink_threshold.filter(|t| !(0.0..=1.0).contains(t)) {
            return bad(Field::InkThreshold, format!("{t} is outside 0..1"));
        }
        if !(self.line_tol_mm > 0.0 && self.line_tol_mm <= 10.0) {
            return bad(
                Field::LineTolMm,
                format!(
                    "{} mm is outside 0..10 (and must be above 0)",
                    self.line_tol_mm
                ),
            );
        }
        if let Some(d) = &self.date {
            crate::io::output::export::check_date(d)
                .map_err(|m| ParamError::new(Field::Date, m))?;
        }
        Ok(())
    }

    /// Sets `field` to its value in `other`.
    pub fn set_from(&mut self, other: &Params, field: Field) {
        match field {
            Field::Flip => self.flip = other.flip,
            Field::ViewPx => self.view_px = other.view_px,
            Field::Threshold => self.threshold = other.threshold,
            Field::Segment => self.segment = other.segment,
            Field::MinBandPct => self.min_band_pct = other.min_band_pct,
            Field::MaxStretch => self.max_stretch = other.max_stretch,
            Field::MaxLinf => self.max_linf = other.max_linf,
            Field::MinFriezeMm => self.min_frieze_mm = other.min_frieze_mm,
            Field::SmoothPct => self.smooth_pct = other.smooth_pct,
            Field::Side => self.side = other.side,
            Field::Fit => self.fit = other.fit,
            Field::Model => self.model = other.model,
            Field::SeamDeg => self.seam_deg = other.seam_deg,
            Field::Plain => self.plain = other.plain,
            Field::AutoMerge => self.auto_merge = other.auto_merge,
            Field::Merges => self.merges = other.merges.clone(),
            Field::DisabledCuts => self.disabled_cuts = other.disabled_cuts.clone(),
            Field::KeptCuts => self.kept_cuts = other.kept_cuts.clone(),
            Field::GapMm => self.gap_mm = other.gap_mm,
            Field::Units => self.units = other.units,
            Field::Scale => self.scale = other.scale,
            Field::Dpi => self.dpi = other.dpi,
            Field::PreviewPx => self.preview_px = other.preview_px,
            Field::ToleranceMm => self.tolerance_mm = other.tolerance_mm,
            Field::Object => self.objects = other.objects.clone(),
            Field::KeepHandles => self.keep_handles = other.keep_handles,
            Field::MaxTiltDeg => self.max_tilt_deg = other.max_tilt_deg,
            Field::Sheet => self.sheet = other.sheet,
            Field::Paper => self.paper = other.paper,
            Field::Pdf => self.pdf = other.pdf,
            Field::Date => self.date = other.date.clone(),
            Field::Linework => self.linework = other.linework,
            Field::InkThreshold => self.ink_threshold = other.ink_threshold,
            Field::Ink => self.ink = other.ink,
            Field::LineTolMm => self.line_tol_mm = other.line_tol_mm,
            Field::DistortionMap => self.distortion_map = other.distortion_map,
            Field::Annotate => self.annotate = other.annotate,
        }
    }
}

/// The stage of the pipeline a parameter feeds first: changing it re-runs that stage and every
/// one after it, and none before. The front ends decide what to recompute by it (the TUI
/// re-prepares the model off its UI thread for [`Stage::Prepare`], re-cuts at once for
/// [`Stage::Cut`], and only redraws its preview for [`Stage::Sheet`]).
///
/// [`Params`] stays one flat struct (its fields are the session file's and the report's keys,
/// in their order); the stage of each field is [`Field::stage`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// Loading and preparing the model ([`crate::io::select_objects`],
    /// [`crate::pipeline::prepare`]): the objects, the unit, the axis, the side views, the
    /// gradient curve and the walls.
    Prepare,
    /// Cutting and developing ([`crate::pipeline::segment`],
    /// [`crate::pipeline::unroll_all`]): the cuts, the frustums, the rollout and its layout.
    Cut,
    /// Drawing the sheet and writing the outputs ([`crate::io::output::export::export`]):
    /// the bake, the line art, the paper and the files.
    Sheet,
}

impl Field {
    /// The stage this parameter feeds first ([`Stage`]).
    pub fn stage(self) -> Stage {
        use Field as F;
        match self {
            F::Object | F::Units | F::Flip | F::ViewPx | F::Side | F::KeepHandles | F::SmoothPct => {
                Stage::Prepare
            }
            F::Threshold
            | F::Segment
            | F::MinBandPct
            | F::MaxStretch
            | F::MaxLinf
            | F::MinFriezeMm
            | F::Plain
            | F::AutoMerge
            | F::Merges
            | F::DisabledCuts
            | F::KeptCuts
            | F::Fit
            | F::Model
            | F::MaxTiltDeg
            | F::SeamDeg
            // The rollout's layout, in mm on the drawing.
            | F::GapMm
            | F::ToleranceMm
            | F::Scale => Stage::Cut,
            F::Dpi
            | F::PreviewPx
            | F::Sheet
            | F::Paper
            | F::Pdf
            | F::Date
            | F::Linework
            | F::InkThreshold
            | F::Ink
            | F::LineTolMm
            | F::DistortionMap
            | F::Annotate => Stage::Sheet,
        }
    }
}

impl Params {
    /// The fields of `stage` ([`Field::stage`]), in the order of [`Params`].
    pub fn fields_of(stage: Stage) -> impl Iterator<Item = Field> {
        Field::ALL.into_iter().filter(move |f| f.stage() == stage)
    }

    /// Does `field` differ between `self` and `other`?
    pub fn differs(&self, other: &Params, field: Field) -> bool {
        let mut changed = self.clone();
        changed.set_from(other, field);
        changed != *self
    }

    /// The earliest stage that going from `before` to `self` re-runs: `None` when no
    /// parameter differs.
    pub fn reruns_from(&self, before: &Params) -> Option<Stage> {
        Field::ALL
            .into_iter()
            .filter(|&f| self.differs(before, f))
            .map(Field::stage)
            .min()
    }
}

/// A cut listed in [`Params::disabled_cuts`] or [`Params::kept_cuts`] matches a raw cut this
/// close to it, as a fraction of the pot's height (cuts move a little as ε changes).
pub const CUT_MATCH_FRAC: f64 = 0.005;

/// Is `h` within [`CUT_MATCH_FRAC`] × `height` of one of `list`?
pub fn cut_listed(list: &[f64], h: f64, height: f64) -> bool {
    list.iter()
        .any(|c| (c - h).abs() <= CUT_MATCH_FRAC * height)
}

/// Largest pot, in metres, that the automatic units believe of a glTF model: one taller than
/// this is taken to be in the unit [`guess_units`] gives (exporters often ignore glTF's
/// metres).
pub const MAX_METRES: f64 = 5.0;

/// Shortest and tallest pot, in millimetres, that [`guess_units`] believes (1 cm to 2 m).
pub const POT_HEIGHT_MM: (f64, f64) = (10.0, 2000.0);

/// The units [`guess_units`] tries, in order: the first that puts the height within
/// [`POT_HEIGHT_MM`] is taken. Millimetres first (from 10 to 2000 model units a pot is as
/// likely in mm as in cm, and mm is what CAD and most museum OBJ exports write), then metres
/// (0.01 to 2 units: the photoscan tools' and Poly Haven's unit), then centimetres (what is
/// left: 2 to 10 units, a pot 2–10 cm tall).
pub const GUESS_ORDER: [Units; 3] = [Units::Mm, Units::M, Units::Cm];

/// Where the unit of a model came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum UnitsSource {
    /// Asked for (`--units`).
    Given,
    /// The format's own (glTF: metres).
    Format,
    /// Guessed from the model's height ([`guess_units`]).
    Guessed,
}

/// The unit a model is read in, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedUnits {
    /// The unit taken.
    pub units: Units,
    /// Where it came from: asked for, the format's own, or guessed from the height.
    pub source: UnitsSource,
    /// When the unit was guessed (and no `warning` says so), the line saying so (for stderr).
    pub guess: Option<UnitsGuess>,
    /// A warning when the guess is doubtful: the format's unit was not believed, or no unit
    /// makes the height a pot's.
    pub warning: Option<crate::Warning>,
}

/// A unit guessed from the model's height, as one line: "units: metres, guessed from the
/// height 0.44", then its hint ([`crate::error::Hint::UnitsGuessed`]), in the library's words
/// by [`Display`](std::fmt::Display) or a front end's by [`UnitsGuess::worded`].
#[derive(Clone, Debug, PartialEq)]
pub struct UnitsGuess {
    /// The unit guessed.
    pub units: Units,
    /// The model's height, model units.
    pub height: f64,
}

impl UnitsGuess {
    /// The line without its hint.
    pub(crate) fn finding(&self) -> String {
        format!(
            "units: {}, guessed from the height {}",
            units_name(self.units),
            sig3(self.height)
        )
    }
}

impl std::fmt::Display for UnitsGuess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.worded(|h| h.to_string()))
    }
}

/// [`Params::objects`] as the report writes it: null, one name, or a list.
fn objects_as_written<S: serde::Serializer>(v: &[String], s: S) -> Result<S::Ok, S::Error> {
    use serde::Serialize;
    match v {
        [] => s.serialize_none(),
        [one] => one.serialize(s),
        many => many.serialize(s),
    }
}

/// [`Params::objects`] read back as [`objects_as_written`] writes it.
fn objects_as_read<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Written {
        One(String),
        Many(Vec<String>),
    }
    Ok(match Option::<Written>::deserialize(d)? {
        None => Vec::new(),
        Some(Written::One(one)) => vec![one],
        Some(Written::Many(many)) => many,
    })
}

/// The unit of a model `height` units tall that carries none: the first of [`GUESS_ORDER`]
/// that makes it [`POT_HEIGHT_MM`] tall, with `true`; when none does, the one that brings it
/// nearest that range (by ratio), with `false`.
pub fn guess_units(height: f64) -> (Units, bool) {
    let (lo, hi) = POT_HEIGHT_MM;
    let off = |u: Units| {
        let mm = height * u.mm_per_unit();
        if mm < lo {
            lo / mm
        } else if mm > hi {
            mm / hi
        } else {
            1.0
        }
    };
    if let Some(&u) = GUESS_ORDER.iter().find(|&&u| off(u) == 1.0) {
        return (u, true);
    }
    let nearest = GUESS_ORDER
        .iter()
        .copied()
        .min_by(|&a, &b| off(a).total_cmp(&off(b)))
        .unwrap_or_default();
    (nearest, false)
}

/// `x` to 3 significant digits, without trailing zeros (0.44, 180, 0.00123).
pub(crate) fn sig3(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The name of `u` in messages ("millimetres", "centimetres", "metres").
pub fn units_name(u: Units) -> &'static str {
    match u {
        Units::Mm => "millimetres",
        Units::Cm => "centimetres",
        Units::M => "metres",
    }
}

/// The unit of a model `height` units tall along its axis: the one asked for; else the
/// format's own (glTF: metres by its specification) unless the model is taller than
/// [`MAX_METRES`] in it; else (OBJ and PLY carry no unit, or glTF's was not believed) the
/// one [`guess_units`] gives.
pub fn resolve_units(asked: Option<Units>, format: Option<Units>, height: f64) -> ResolvedUnits {
    let (lo, hi) = POT_HEIGHT_MM;
    let mut warning = None;
    match (asked, format) {
        (Some(units), _) => {
            return ResolvedUnits {
                units,
                source: UnitsSource::Given,
                guess: None,
                warning: None,
            };
        }
        (None, Some(u)) if height * u.mm_per_unit() <= MAX_METRES * 1000.0 => {
            return ResolvedUnits {
                units: u,
                source: UnitsSource::Format,
                guess: None,
                warning: None,
            };
        }
        (None, Some(u)) => {
            warning = Some(crate::Warning::FormatUnitsImplausible {
                format: u,
                metres: height * u.mm_per_unit() / 1000.0,
                taking: guess_units(height).0,
            });
        }
        (None, None) => {}
    }
    let (units, plausible) = guess_units(height);
    if !plausible && warning.is_none() {
        warning = Some(crate::Warning::NoPlausibleUnits {
            lo_mm: lo,
            hi_m: hi / 1000.0,
            taking: units,
            height_mm: height * units.mm_per_unit(),
        });
    }
    // A warning says which unit was taken: the line would repeat it.
    let guess = warning.is_none().then_some(UnitsGuess { units, height });
    ResolvedUnits {
        units,
        source: UnitsSource::Guessed,
        guess,
        warning,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_field_out_of_range_and_no_option() {
        assert_eq!(Params::default().validate(), Ok(()));
        let cases = [
            (
                Params {
                    threshold: Some(1.5),
                    ..Params::default()
                },
                Field::Threshold,
            ),
            (
                Params {
                    min_band_pct: 60.0,
                    ..Params::default()
                },
                Field::MinBandPct,
            ),
            (
                Params {
                    gap_mm: -5.0,
                    ..Params::default()
                },
                Field::GapMm,
            ),
            (
                Params {
                    seam_deg: f64::NAN,
                    ..Params::default()
                },
                Field::SeamDeg,
            ),
            (
                Params {
                    scale: 0.0,
                    ..Params::default()
                },
                Field::Scale,
            ),
            (
                Params {
                    view_px: 4,
                    ..Params::default()
                },
                Field::ViewPx,
            ),
            (
                Params {
                    line_tol_mm: 0.0,
                    ..Params::default()
                },
                Field::LineTolMm,
            ),
            (
                Params {
                    date: Some("2026-13-01".into()),
                    ..Params::default()
                },
                Field::Date,
            ),
        ];
        for (params, field) in cases {
            let e = params.validate().unwrap_err();
            assert_eq!(e.field, field, "{e}");
            assert!(!e.to_string().contains("--"), "{e}");
            assert!(e.to_string().contains(field.name()), "{e}");
        }
    }

    #[test]
    fn set_from_copies_one_field() {
        let other = Params {
            threshold: Some(0.3),
            merges: vec![(1, 2)],
            ..Params::default()
        };
        let mut p = Params::default();
        p.set_from(&other, Field::Merges);
        assert_eq!(p.merges, vec![(1, 2)]);
        assert_eq!(p.threshold, None);
        for f in Field::ALL {
            p.set_from(&other, f);
        }
        assert_eq!(p, other);
        let names: std::collections::HashSet<_> = Field::ALL.iter().map(|f| f.name()).collect();
        assert_eq!(names.len(), Field::ALL.len());
    }

    #[test]
    fn a_session_without_a_mode_keeps_the_papers_rule() {
        let p: Params = toml::from_str("threshold = 0.2\n").unwrap();
        assert_eq!(p.segment, SegmentMode::Paper);
        assert_eq!(Params::default().segment, SegmentMode::Fidelity);
        let back: Params = toml::from_str(&toml::to_string(&Params::default()).unwrap()).unwrap();
        assert_eq!(back, Params::default());
    }

    #[test]
    fn units_are_asked_or_the_formats_or_guessed_from_the_height() {
        let r = resolve_units(Some(Units::Cm), Some(Units::M), 0.3);
        assert_eq!(
            (r.units, r.source, r.guess),
            (Units::Cm, UnitsSource::Given, None)
        );
        let r = resolve_units(None, Some(Units::M), 0.3);
        assert_eq!((r.units, r.source), (Units::M, UnitsSource::Format));
        assert_eq!((r.guess, r.warning), (None, None));
        // glTF's metres not believed: 107 m → the guess, millimetres, with a warning.
        let r = resolve_units(None, Some(Units::M), 107.0);
        assert_eq!((r.units, r.source), (Units::Mm, UnitsSource::Guessed));
        assert!(r.warning.unwrap().to_string().contains("parameter units"));
        // Unitless: mm from 10 to 2000, else metres from 0.01 to 2, else cm (2 to 10).
        let guessed = |h: f64| {
            let r = resolve_units(None, None, h);
            assert_eq!(r.source, UnitsSource::Guessed, "{h}");
            // Said once: in the guess's line, or in the warning when doubtful.
            let said = r
                .guess
                .as_ref()
                .map(ToString::to_string)
                .or(r.warning.as_ref().map(ToString::to_string))
                .unwrap_or_default();
            assert!(said.contains("parameter units"), "{h}");
            assert!(said.contains(units_name(r.units)), "{h}: {said}");
            assert_eq!(r.guess.is_some(), r.warning.is_none(), "{h}");
            (r.units, r.warning.is_none())
        };
        for (h, u) in [
            (10.0, Units::Mm),
            (180.0, Units::Mm),
            (2000.0, Units::Mm),
            (0.01, Units::M),
            (0.44, Units::M),
            (1.0, Units::M),
            (2.0, Units::M),
            (2.01, Units::Cm),
            (5.0, Units::Cm),
            (9.99, Units::Cm),
        ] {
            assert_eq!(guessed(h), (u, true), "{h}");
        }
        // Out of every range: the nearest, with a warning.
        assert_eq!(guessed(0.001), (Units::M, false));
        assert_eq!(guessed(5000.0), (Units::Mm, false));
        assert_eq!(
            resolve_units(None, None, 0.44).guess.unwrap().to_string(),
            "units: metres, guessed from the height 0.44 (parameter units sets them)"
        );
        assert_eq!(resolve_units(Some(Units::M), None, 180.0).units, Units::M);
    }
}
