//! Stage 4: the gradient curve (Sobel |Gx| summed per row inside the silhouette).
//!
//! OWNER: views/curve helper.

use crate::views::SideViews;
use serde::Serialize;

/// One value per image row, ordered bottom to top.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GradientCurve {
    /// Height (local z, model units) of each row, increasing.
    pub heights: Vec<f64>,
    /// Normalised summed gradient, 0..1 (max = 1 unless the pot is plain: then all 0).
    pub values: Vec<f64>,
    /// The maximum of the raw sums before normalisation (0 = no gradient at all).
    pub raw_max: f64,
}

impl GradientCurve {
    /// Mean curve value over heights `[h0, h1]` (the "mean gradient" of a segment).
    pub fn mean_over(&self, h0: f64, h1: f64) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for (h, v) in self.heights.iter().zip(&self.values) {
            if *h >= h0 && *h <= h1 {
                s += v;
                n += 1;
            }
        }
        if n == 0 { 0.0 } else { s / n as f64 }
    }
}

/// Computes the curve from the four views.
pub fn gradient_curve(views: &SideViews) -> GradientCurve {
    let _ = views;
    unimplemented!("curve helper")
}
