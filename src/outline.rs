//! The outline of a developed fragment (annular sector or rectangle) and its geometry:
//! sampling as a polygon, bounds, containment.
//!
//! OWNER: layout/bake helper.

use glam::DVec2;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The outline of a developed frustum in the plane (model units, before layout).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Outline {
    /// Annular sector centred on `apex`, radii `rho_min..rho_max`, spanning `theta` radians
    /// symmetric about the vertical through the apex; the band lies below the apex when
    /// `apex_above` (narrowing upward), above it otherwise.
    Sector {
        apex: DVec2,
        rho_min: f64,
        rho_max: f64,
        theta: f64,
        apex_above: bool,
    },
    /// Axis-aligned rectangle (a cylinder's development).
    Rect { min: DVec2, max: DVec2 },
}

/// Angles within this of 2π count as a full turn (a disc or an annulus).
const FULL_TURN_EPS: f64 = 1e-9;

/// Smallest tolerance used for sampling, relative to the outline's size, so that a zero,
/// negative or NaN `tol` still gives a finite polygon.
const MIN_REL_TOL: f64 = 1e-7;

impl Outline {
    /// A closed polygon (counter-clockwise, no repeated end point) within `tol` of the outline.
    ///
    /// Every vertex lies on the exact outline. Arcs are cut into chords with the
    /// chord–sagitta rule: a chord subtending `δ` on an arc of radius `ρ` strays
    /// `ρ·(1 − cos(δ/2))` from it, so `δ = 2·acos(1 − tol/ρ)`; every arc gets an even number of
    /// chords (at least one per quarter turn), so its midpoint `ψ' = 0` is a vertex and the
    /// polygon is exactly mirror-symmetric about the apex's vertical.
    ///
    /// A full-turn sector (`theta ≈ 2π`) is a disc (`rho_min = 0`: the sampled outer circle)
    /// or an annulus, given as a keyhole: the outer circle, a cut along the seam, the inner
    /// circle backwards and the cut back (the two cut edges coincide; the region enclosed is
    /// the annulus and point-in-polygon tests treat it so). `tol` is in model units; values
    /// below `1e-7` of the outline's size are raised to that.
    pub fn polygon(&self, tol: f64) -> Vec<DVec2> {
        match *self {
            Outline::Rect { min, max } => {
                vec![min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)]
            }
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let tol = effective_tol(tol, rho_max);
                let full = is_full_turn(theta);
                let theta = if full { TAU } else { theta.max(0.0) };
                // Increasing ψ' turns counter-clockwise about the apex when the band lies below
                // it, clockwise when it lies above; the outer arc must run counter-clockwise.
                let ccw = if apex_above { 1.0 } else { -1.0 };
                let n_outer = arc_chords(rho_max, theta, tol);
                let mut out = Vec::with_capacity(n_outer + arc_chords(rho_min, theta, tol) + 2);
                let half = (n_outer / 2) as i64;
                let outer_end = if full && rho_min <= 0.0 {
                    half - 1
                } else {
                    half
                };
                for k in -half..=outer_end {
                    let psi = ccw * theta * (k as f64) / (n_outer as f64);
                    out.push(apex + rho_max * sector_dir(psi, apex_above));
                }
                if rho_min > 0.0 {
                    let n_inner = arc_chords(rho_min, theta, tol);
                    let half = (n_inner / 2) as i64;
                    for k in (-half..=half).rev() {
                        let psi = ccw * theta * (k as f64) / (n_inner as f64);
                        out.push(apex + rho_min * sector_dir(psi, apex_above));
                    }
                } else if !full {
                    out.push(apex);
                }
                out
            }
        }
    }

    /// Bounding box `(min, max)`, exact: the corners plus the outer arc's extreme points in
    /// ±X and ±Y that fall within the sector's angle.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match *self {
            Outline::Rect { min, max } => (min.min(max), min.max(max)),
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let half = if is_full_turn(theta) {
                    PI
                } else {
                    0.5 * theta.max(0.0)
                };
                let corner = sector_dir(half, apex_above);
                let mirror = DVec2::new(-corner.x, corner.y);
                let mut lo = apex + rho_max * corner;
                let mut hi = lo;
                for p in [
                    apex + rho_max * mirror,
                    apex + rho_min * corner,
                    apex + rho_min * mirror,
                ] {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                let axis = if apex_above { -1.0 } else { 1.0 };
                // Extreme directions: ψ' = 0 (along the axis), ±π/2 (sideways), π (against).
                let extremes = [
                    (0.0, DVec2::new(0.0, axis)),
                    (FRAC_PI_2, DVec2::X),
                    (FRAC_PI_2, DVec2::NEG_X),
                    (PI, DVec2::new(0.0, -axis)),
                ];
                for (psi, dir) in extremes {
                    if psi <= half {
                        let p = apex + rho_max * dir;
                        lo = lo.min(p);
                        hi = hi.max(p);
                    }
                }
                (lo, hi)
            }
        }
    }

    /// Is `p` inside (or on) the outline? A point of a sector is inside when
    /// `rho_min ≤ |p − apex| ≤ rho_max` and its angle from the band's axis is at most `θ/2`
    /// (tested as `v·axis ≥ |v|·cos(θ/2)`, no trigonometry per point); boundaries are
    /// inclusive up to a relative `1e-12`.
    pub fn contains(&self, p: DVec2) -> bool {
        match *self {
            Outline::Rect { min, max } => {
                let (lo, hi) = (min.min(max), min.max(max));
                p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y
            }
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => {
                let v = p - apex;
                let r = v.length();
                let eps = 1e-12 * rho_max.abs().max(f64::MIN_POSITIVE);
                if !(r >= rho_min - eps && r <= rho_max + eps) {
                    return false;
                }
                if is_full_turn(theta) {
                    return true;
                }
                let along = if apex_above { -v.y } else { v.y };
                along >= r * (0.5 * theta).cos() - 1e-12 * r
            }
        }
    }

    /// The outline moved by `offset`.
    pub fn translated(&self, offset: DVec2) -> Outline {
        match *self {
            Outline::Rect { min, max } => Outline::Rect {
                min: min + offset,
                max: max + offset,
            },
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                theta,
                apex_above,
            } => Outline::Sector {
                apex: apex + offset,
                rho_min,
                rho_max,
                theta,
                apex_above,
            },
        }
    }

    /// The midpoint of the top boundary (on the vertical through the apex, or the rectangle's
    /// centre line): where the fragment above touches this one on the pot.
    pub fn top_centre(&self) -> DVec2 {
        match *self {
            Outline::Rect { min, max } => DVec2::new(0.5 * (min.x + max.x), min.y.max(max.y)),
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                apex_above,
                ..
            } => {
                if apex_above {
                    apex - DVec2::new(0.0, rho_min)
                } else {
                    apex + DVec2::new(0.0, rho_max)
                }
            }
        }
    }

    /// The midpoint of the bottom boundary (see [`Outline::top_centre`]).
    pub fn bottom_centre(&self) -> DVec2 {
        match *self {
            Outline::Rect { min, max } => DVec2::new(0.5 * (min.x + max.x), min.y.min(max.y)),
            Outline::Sector {
                apex,
                rho_min,
                rho_max,
                apex_above,
                ..
            } => {
                if apex_above {
                    apex - DVec2::new(0.0, rho_max)
                } else {
                    apex + DVec2::new(0.0, rho_min)
                }
            }
        }
    }

    /// Exact area in squared model units (`θ/2·(ρmax² − ρmin²)` for a sector).
    pub fn area(&self) -> f64 {
        match *self {
            Outline::Rect { min, max } => ((max.x - min.x) * (max.y - min.y)).abs(),
            Outline::Sector {
                rho_min,
                rho_max,
                theta,
                ..
            } => {
                let theta = if is_full_turn(theta) { TAU } else { theta };
                0.5 * theta * (rho_max * rho_max - rho_min * rho_min)
            }
        }
    }
}

/// Is `theta` a full turn (within [`FULL_TURN_EPS`] of 2π, or more)?
fn is_full_turn(theta: f64) -> bool {
    theta >= TAU - FULL_TURN_EPS
}

/// The unit direction from the apex at developed angle `psi` (ψ'): `(sin ψ', −cos ψ')` when the
/// band lies below the apex, `(sin ψ', cos ψ')` otherwise.
fn sector_dir(psi: f64, apex_above: bool) -> DVec2 {
    let (s, c) = psi.sin_cos();
    DVec2::new(s, if apex_above { -c } else { c })
}

/// `tol`, raised to [`MIN_REL_TOL`] of `size` (also when `tol` is NaN).
fn effective_tol(tol: f64, size: f64) -> f64 {
    let floor = MIN_REL_TOL * size.abs().max(f64::MIN_POSITIVE);
    if tol > floor { tol } else { floor }
}

/// Even number of chords for an arc of radius `rho` over `theta` radians staying within `tol`
/// (chord–sagitta rule), at least two and at least one per quarter turn.
fn arc_chords(rho: f64, theta: f64, tol: f64) -> usize {
    if !(rho > 0.0) || !(theta > 0.0) {
        return 2;
    }
    let step = if tol >= rho {
        PI
    } else {
        2.0 * (1.0 - tol / rho).acos()
    };
    let by_tol = (theta / step).ceil();
    let by_quarter = (theta / FRAC_PI_2).ceil();
    let n = by_tol.max(by_quarter).clamp(1.0, 1e8) as usize;
    n + (n & 1)
}
