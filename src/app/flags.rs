//! The command line's names for the parameters: each [`Field`]'s option, and the hints of
//! warnings ([`Hint`]) in those words. The library names a parameter by its field; the
//! command line, and the TUI it starts, by these.

use potroll::error::Hint;
use potroll::params::Field;

/// The option of each parameter that has one, by its clap id (the field of
/// [`crate::app::cli::PipelineOpts`]); the flag is the id with dashes. `disabled_cuts`, `kept_cuts` (set in the
/// TUI) and `tolerance_mm` have none.
pub const OPTIONS: &[(Field, &str)] = &[
    (Field::Flip, "flip"),
    (Field::ViewPx, "view_px"),
    (Field::Threshold, "threshold"),
    (Field::Segment, "segment"),
    (Field::MinBandPct, "min_band"),
    (Field::MaxStretch, "max_stretch"),
    (Field::SmoothPct, "smooth"),
    (Field::Side, "side"),
    (Field::Fit, "fit"),
    (Field::Model, "model"),
    (Field::SeamDeg, "seam_deg"),
    (Field::Plain, "plain"),
    (Field::AutoMerge, "no_auto_merge"),
    (Field::Merges, "merge"),
    (Field::GapMm, "gap"),
    (Field::Units, "units"),
    (Field::Scale, "scale"),
    (Field::Dpi, "dpi"),
    (Field::PreviewPx, "preview_px"),
    (Field::Object, "object"),
    (Field::KeepHandles, "keep_handles"),
    (Field::MaxTiltDeg, "max_tilt"),
    (Field::Sheet, "sheet"),
    (Field::Paper, "paper"),
    (Field::Pdf, "pdf"),
    (Field::Date, "date"),
    (Field::Linework, "no_linework"),
    (Field::InkThreshold, "ink_threshold"),
    (Field::Ink, "ink"),
    (Field::LineTolMm, "line_tol"),
    (Field::DistortionMap, "distortion"),
    (Field::Annotate, "annotate"),
];

/// The command-line name of `field`: its flag (`--min-band`), else the field's own name.
pub fn flag(field: Field) -> String {
    OPTIONS.iter().find(|(f, _)| *f == field).map_or_else(
        || field.name().to_string(),
        |(_, id)| format!("--{}", id.replace('_', "-")),
    )
}

/// `hint` in the command line's words, naming the option of its parameter (the TUI shows the
/// same words): e.g. " (--keep-handles keeps them)".
pub fn hint_words(hint: Hint) -> String {
    let option = flag(hint.field());
    match hint {
        Hint::OtherObject => format!("; {option} NAME picks another, --list-objects lists them"),
        Hint::OtherObjects => format!("; {option} NAME picks others, --list-objects lists them"),
        Hint::SetUnits => format!(" (set {option})"),
        Hint::SetUnitsTo => format!(" (set {option} mm, cm or m)"),
        Hint::UnitsGuessed => format!(" (use {option} to set them)"),
        Hint::KeepHandles => format!(" ({option} keeps them)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use potroll::Warning;
    use potroll::params::{Units, UnitsGuess};

    /// The command line words the library's warnings as it did when the library named the
    /// options itself: these lines are what stderr and the report have always said.
    #[test]
    fn warnings_name_the_options_on_the_command_line() {
        let said = |w: Warning| w.worded(hint_words).to_string();
        assert_eq!(
            said(Warning::Handles {
                parts: 1,
                flagged: 20,
                triangles: 300
            }),
            "1 part standing off the surface of revolution (handles, spouts; 20 of 300 \
             triangles) left out of the rollout (--keep-handles keeps them)"
        );
        assert_eq!(
            said(Warning::FormatUnitsImplausible {
                format: Units::M,
                metres: 273.4,
                taking: Units::Mm
            }),
            "the format says metres, but the model would be 273 m tall: taking millimetres \
             (set --units)"
        );
        assert_eq!(
            said(Warning::NoPlausibleUnits {
                lo_mm: 10.0,
                hi_m: 2.0,
                taking: Units::Cm,
                height_mm: 4.4e5
            }),
            "no unit makes the model 10 mm to 2 m tall: taking centimetres, which makes it \
             440000 mm (set --units mm, cm or m)"
        );
        assert_eq!(
            said(Warning::LargestObject {
                objects: 3,
                name: "big".into(),
                share: 0.8
            }),
            "3 objects in the file: unrolling the largest, \"big\" (80 % of the area); \
             --object NAME picks another, --list-objects lists them"
        );
        assert_eq!(
            said(Warning::VesselChosen {
                objects: 3,
                body: vec!["pot".into()],
                lids: vec![],
                left_out: vec![("stand".into(), "a stand".into())],
            }),
            "3 objects in the file: unrolling the vessel \"pot\"; left out \"stand\" (a stand); \
             --object NAME picks others, --list-objects lists them"
        );
        assert_eq!(
            said(Warning::Isotropic),
            Warning::Isotropic.to_string(),
            "no hint, no difference"
        );
        let guess = UnitsGuess {
            units: Units::M,
            height: 0.44,
        };
        assert_eq!(
            guess.worded(hint_words).to_string(),
            "units: metres, guessed from the height 0.44 (use --units to set them)"
        );
    }
}
