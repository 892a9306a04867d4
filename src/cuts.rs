//! Stage 5: cut heights from the curve (Eq. 1 of the paper) and the automatic ε.
//!
//! OWNER: views/curve helper.

use crate::curve::GradientCurve;

/// The automatic ε for `curve` (document the rule here).
pub fn auto_threshold(curve: &GradientCurve) -> f64 {
    let _ = curve;
    unimplemented!("cuts helper")
}

/// Eq. 1: heights (increasing, model units) where the curve crosses `eps`; one cut per
/// crossing; cuts closer than `min_band` (model units) to each other or to the pot's ends
/// are dropped.
pub fn find_cuts(curve: &GradientCurve, eps: f64, min_band: f64) -> Vec<f64> {
    let _ = (curve, eps, min_band);
    unimplemented!("cuts helper")
}
