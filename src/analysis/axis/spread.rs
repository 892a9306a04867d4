//! The radius-spread objective and its robust Levenberg–Marquardt minimisation.
//!
//! For an axis line `(c, a)` every sample `p` has a height `h = (p−c)·a`, a radial vector
//! `q = (p−c) − h·a` and a radius `r = |q|`. The samples are grouped by height slice
//! (`slices` equal slices over the samples' height range) and by wall side (the face normal
//! pointing away from or toward the axis, so an inner wall is not mixed with the outer one).
//! In each group the profile is modelled as a straight line `r ≈ r̄ + s·(h − h̄)` (weighted
//! least squares), so an exact surface of revolution has zero residual however coarse the
//! slices are, and a sloping wall is not mistaken for spread. The residual of a sample is
//! `e = r − r̄ − s·(h − h̄)`, and its geometric weight is `area · n_r²` where `n_r` is the
//! radial component of its normal: `n_r·e` is then the orthogonal distance to the profile,
//! and flat parts (a base, a rim top), whose radius does not follow the height, drop out.
//!
//! The minimised objective is `Σ wᵢ ρᵢ eᵢ²` over four parameters (two for the direction,
//! two for the position perpendicular to it) by Gauss–Newton with Marquardt damping; the
//! per-group line fits are eliminated by variable projection (Jacobian columns projected off
//! each group's `{1, h − h̄}`). `ρᵢ` are iteratively reweighted robust weights, Huber
//! (`k = 1.345 σ`) for the first [`HUBER_ITERS`] iterations then Tukey's biweight
//! (`c = 4.685 σ`), with `σ = 1.4826 · median|e|`: a handle or a relief sits far from the
//! profile and gets weight zero.

// Index loops over parallel per-sample arrays read more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::Line;
use super::linalg::solve_spd4;
use super::sample::Sample;
use glam::DVec3;
use rayon::prelude::*;
use std::ops::Range;

/// Samples per chunk of every pass over the samples. Each sum is taken in sample order within
/// a chunk (from −0.0, as `Iterator::sum`) and the chunks' partial sums are added in chunk
/// order, so a pass gives the same bits whether its chunks run one after another or on the
/// pool (see [`Geometry::parallel`]).
const CHUNK: usize = 2048;

/// `f` on every [`CHUNK`] of `out` (the chunk's first index and its part), on the pool when
/// `parallel`; the results in chunk order.
fn each_chunk<T: Send, R: Send>(
    out: &mut [T],
    parallel: bool,
    f: impl Fn(usize, &mut [T]) -> R + Sync + Send,
) -> Vec<R> {
    if parallel {
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, s)| f(c * CHUNK, s))
            .collect()
    } else {
        out.chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, s)| f(c * CHUNK, s))
            .collect()
    }
}

/// `f` on the index range of every [`CHUNK`] of `0..n`, as [`each_chunk`].
fn each_range<R: Send>(
    n: usize,
    parallel: bool,
    f: impl Fn(Range<usize>) -> R + Sync + Send,
) -> Vec<R> {
    let range = |c: usize| c * CHUNK..((c + 1) * CHUNK).min(n);
    if parallel {
        (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| f(range(c)))
            .collect()
    } else {
        (0..n.div_ceil(CHUNK)).map(|c| f(range(c))).collect()
    }
}

/// The chunks' per-group partial sums added in chunk order into `total`.
fn add_group_parts<T>(total: &mut [T], parts: &[Vec<T>], add: impl Fn(&mut T, &T)) {
    for part in parts {
        for (t, p) in total.iter_mut().zip(part) {
            add(t, p);
        }
    }
}

/// A wall side (outer or inner) of a slice with less than this share of the slice's weight
/// is left out.
pub(super) const MIN_SIDE_SHARE: f64 = 0.2;

/// Iterations with Huber weights before switching to Tukey's biweight.
const HUBER_ITERS: usize = 3;

/// When [`refine`] stops: a step smaller than `angle_tol` radians in direction and
/// `angle_tol · size` model units in position (after the Huber warm-up), or `max_iter`
/// iterations.
#[derive(Clone, Copy, Debug)]
pub(super) struct Stop {
    pub angle_tol: f64,
    pub size: f64,
    pub max_iter: usize,
}

/// Where the refinement ended.
#[derive(Clone, Copy, Debug)]
pub(super) struct Refined {
    pub line: Line,
    /// Robust residual scale `σ` over the mean radius (dimensionless); `None` when not asked
    /// for (see [`refine`]).
    pub scale: Option<f64>,
    pub iterations: usize,
    pub converged: bool,
}

/// One sample's geometry relative to a line (32 bytes: the radial vector itself is not kept,
/// see [`Geometry::q12`]).
#[derive(Clone, Copy, Debug, Default)]
struct At {
    /// Height `h = (p−c)·a`.
    h: f64,
    /// Radius `r = |q|`, `q = (p−c) − h·a` the radial vector.
    r: f64,
    /// `area · n_r²`, 0 for samples on the axis (and for a minor wall side, see below).
    geo: f64,
    /// Group `2·slice + side` (side 1: the normal points toward the axis).
    group: u32,
}

/// Per-sample geometry relative to a line, and the grouping. Kept between calls of
/// [`geometry_into`], which overwrites it: the refinement recomputes it a few times per
/// iteration, and fresh buffers of 50 000 samples cost more in page faults than the
/// arithmetic.
#[derive(Default)]
struct Geometry {
    at: Vec<At>,
    /// `(q·e₁, q·e₂)` per sample, `(e₁, e₂)` the line's `any_orthonormal_pair`: all the
    /// Jacobian needs of the radial vector `q`. Filled only when asked for (the main geometry
    /// of the refinement, not its trials).
    q12: Vec<[f64; 2]>,
    groups: usize,
    /// Weight per group (scratch of the minor-side test).
    side_w: Vec<f64>,
    /// `Σ h` in sample order (summed from −0.0, as `Iterator::sum`), for recentring.
    h_sum: f64,
    /// `Σ geo` after the minor-side test (summed as `Iterator::sum`).
    geo_sum: f64,
    /// The `geo`-weighted mean radius `Σ geo·r / Σ geo` (0 without weight).
    rbar: f64,
    /// Whether the passes over this geometry run their chunks on the pool (the same bits
    /// either way).
    parallel: bool,
}

/// Height `h = (p−c)·a` and radial vector `q = (p−c) − h·a` of `p` relative to `line`.
#[inline]
fn radial(p: DVec3, line: &Line) -> (f64, DVec3) {
    let d = p - line.c;
    let hh = d.dot(line.a);
    (hh, d - line.a * hh)
}

/// The first pass of the geometry: height, radius, `area · n_r²` and side of every sample
/// (and `q12` when `with_q12`), the sum of the heights; returns the height range.
fn measure(g: &mut Geometry, samples: &[Sample], line: &Line, with_q12: bool) -> (f64, f64) {
    let n = samples.len();
    g.at.resize(n, At::default());
    let (e1, e2) = line.a.any_orthonormal_pair();
    // One chunk: its samples' records (and `q12`), height range and height sum.
    let chunk = |start: usize, at: &mut [At], mut q12: Option<&mut [[f64; 2]]>| {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut h_sum = -0.0;
        for (i, (a, s)) in at.iter_mut().zip(&samples[start..]).enumerate() {
            let (hh, qq) = radial(s.p, line);
            let rr = qq.length();
            let nr = if rr > 0.0 { s.n.dot(qq) / rr } else { 0.0 };
            lo = lo.min(hh);
            hi = hi.max(hh);
            h_sum += hh;
            *a = At {
                h: hh,
                r: rr,
                geo: if rr > 0.0 { s.w * nr * nr } else { 0.0 },
                // The side for now; the slice is added once the height range is known.
                group: u32::from(nr < 0.0),
            };
            if let Some(q) = q12.as_deref_mut() {
                q[i] = [qq.dot(e1), qq.dot(e2)];
            }
        }
        (lo, hi, h_sum)
    };
    let parts: Vec<(f64, f64, f64)> = if with_q12 {
        g.q12.resize(n, [0.0; 2]);
        if g.parallel {
            g.at.par_chunks_mut(CHUNK)
                .zip(g.q12.par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, (at, q))| chunk(c * CHUNK, at, Some(q)))
                .collect()
        } else {
            g.at.chunks_mut(CHUNK)
                .zip(g.q12.chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, (at, q))| chunk(c * CHUNK, at, Some(q)))
                .collect()
        }
    } else {
        g.q12.clear();
        each_chunk(&mut g.at, g.parallel, |start, at| chunk(start, at, None))
    };
    let (mut lo, mut hi, mut h_sum) = (f64::INFINITY, f64::NEG_INFINITY, -0.0);
    for (l, h, sum) in parts {
        lo = lo.min(l);
        hi = hi.max(h);
        h_sum += sum;
    }
    g.h_sum = h_sum;
    (lo, hi)
}

/// The second pass: adds the slice (of `slices` equal ones over `[lo, hi]`) to every group
/// and sums each group's weight; with weights `w`, also the first sums of every group's fit
/// (`Σ w`, `Σ w·h`, `Σ w·r`, in [`GroupFit`]'s fields) for [`trial_fits`].
fn assign_groups(
    g: &mut Geometry,
    slices: usize,
    (lo, hi): (f64, f64),
    w: Option<&[f64]>,
) -> Option<Vec<GroupFit>> {
    let slices = slices.max(1);
    let span = hi - lo;
    let inv = if span > 0.0 {
        slices as f64 / span
    } else {
        0.0
    };
    let groups = 2 * slices;
    g.groups = groups;
    let parts = each_chunk(&mut g.at, g.parallel, |start, at| {
        let mut side_w = vec![0.0; groups];
        let mut fits = w.map(|_| vec![GroupFit::default(); groups]);
        for (i, a) in at.iter_mut().enumerate() {
            let k = (((a.h - lo) * inv) as u32 as usize).min(slices - 1);
            a.group += 2 * k as u32;
            side_w[a.group as usize] += a.geo;
            if let (Some(f), Some(w)) = (fits.as_mut(), w) {
                add_to_fit(&mut f[a.group as usize], w[start + i], a);
            }
        }
        (side_w, fits)
    });
    g.side_w.clear();
    g.side_w.resize(groups, 0.0);
    let mut fits = w.map(|_| vec![GroupFit::default(); groups]);
    for (side_w, part) in &parts {
        for (t, p) in g.side_w.iter_mut().zip(side_w) {
            *t += p;
        }
        if let (Some(f), Some(part)) = (fits.as_mut(), part) {
            for (t, p) in f.iter_mut().zip(part) {
                t.sw += p.sw;
                t.h_mean += p.h_mean;
                t.r_mean += p.r_mean;
            }
        }
    }
    fits
}

/// The third pass: a wall side holding a small share of its slice is not a wall (the inside
/// of a handle, a stray facet): fitting a profile to it alone would let it pull the axis, so
/// its samples get `geo = 0`. Also sums `geo` and `geo · r` for [`Geometry::rbar`].
fn drop_minor_sides(g: &mut Geometry) {
    let Geometry {
        at,
        side_w,
        parallel,
        ..
    } = g;
    let side_w = &*side_w;
    let parts = each_chunk(at, *parallel, |_, at| {
        let (mut sw, mut swr) = (-0.0, -0.0);
        for a in at.iter_mut() {
            let k = a.group as usize;
            let slice_w = side_w[k & !1] + side_w[k | 1];
            if side_w[k] < MIN_SIDE_SHARE * slice_w {
                a.geo = 0.0;
            }
            sw += a.geo;
            swr += a.geo * a.r;
        }
        (sw, swr)
    });
    let (mut sw, mut swr) = (-0.0, -0.0);
    for (a, b) in parts {
        sw += a;
        swr += b;
    }
    g.geo_sum = sw;
    g.rbar = if sw > 0.0 { swr / sw } else { 0.0 };
}

/// Fills `g` with the geometry of `samples` relative to `line`, in `slices` height slices
/// (and its `q12` when `with_q12`).
fn geometry_into(g: &mut Geometry, samples: &[Sample], line: &Line, slices: usize, with_q12: bool) {
    let range = measure(g, samples, line, with_q12);
    assign_groups(g, slices, range, None);
    drop_minor_sides(g);
}

/// A group's weighted line fit `r ≈ r_mean + slope·(h − h_mean)`.
#[derive(Clone, Copy, Debug, Default)]
struct GroupFit {
    sw: f64,
    h_mean: f64,
    r_mean: f64,
    /// `Σ w (h − h̄)²`; the slope is fitted only when this is clearly positive.
    shh: f64,
    slope: f64,
}

/// Adds one sample of weight `wi` to its group's first sums (`Σw`, `Σw·h`, `Σw·r`).
#[inline]
fn add_to_fit(k: &mut GroupFit, wi: f64, a: &At) {
    k.sw += wi;
    k.h_mean += wi * a.h;
    k.r_mean += wi * a.r;
}

/// Completes the fits from their first sums (see [`add_to_fit`]): the means, then a second
/// pass for `Σ w (h − h̄)²` and `Σ w (h − h̄)(r − r̄)`, and the slopes.
fn finish_fits(g: &Geometry, w: &[f64], f: &mut [GroupFit]) {
    for k in f.iter_mut() {
        if k.sw > 0.0 {
            k.h_mean /= k.sw;
            k.r_mean /= k.sw;
        }
    }
    let f_ref = &*f;
    let parts = each_range(g.at.len(), g.parallel, |range| {
        let (mut shh, mut shr) = (vec![0.0; g.groups], vec![0.0; g.groups]);
        for (a, &wi) in g.at[range.clone()].iter().zip(&w[range]) {
            let k = a.group as usize;
            let dh = a.h - f_ref[k].h_mean;
            shh[k] += wi * dh * dh;
            shr[k] += wi * dh * (a.r - f_ref[k].r_mean);
        }
        (shh, shr)
    });
    let mut shr = vec![0.0; g.groups];
    for (shh_part, shr_part) in &parts {
        for (fit, p) in f.iter_mut().zip(shh_part) {
            fit.shh += p;
        }
        for (t, p) in shr.iter_mut().zip(shr_part) {
            *t += p;
        }
    }
    for (k, fit) in f.iter_mut().enumerate() {
        // A group at (numerically) one height gets a mean only.
        let spread = fit.shh / fit.sw.max(f64::MIN_POSITIVE);
        let scale = fit.r_mean.abs().max(fit.h_mean.abs()).max(1.0);
        if fit.sw > 0.0 && spread > 1e-20 * scale * scale {
            fit.slope = shr[k] / fit.shh;
        } else {
            fit.shh = 0.0;
        }
    }
}

fn fit_groups(g: &Geometry, w: &[f64]) -> Vec<GroupFit> {
    let parts = each_range(g.at.len(), g.parallel, |range| {
        let mut f = vec![GroupFit::default(); g.groups];
        for (a, &wi) in g.at[range.clone()].iter().zip(&w[range]) {
            add_to_fit(&mut f[a.group as usize], wi, a);
        }
        f
    });
    let mut f = vec![GroupFit::default(); g.groups];
    add_group_parts(&mut f, &parts, |t, p| {
        t.sw += p.sw;
        t.h_mean += p.h_mean;
        t.r_mean += p.r_mean;
    });
    finish_fits(g, w, &mut f);
    f
}

/// A trial's geometry (without `q12`, and without the minor-side test, which the fit does
/// not read: [`drop_minor_sides`] follows if the trial is accepted) and its group fits with
/// the weights `w`, the fits' first sums taken in the grouping pass.
fn trial_fits(
    g: &mut Geometry,
    samples: &[Sample],
    line: &Line,
    slices: usize,
    w: &[f64],
) -> Vec<GroupFit> {
    let range = measure(g, samples, line, false);
    let mut f = assign_groups(g, slices, range, Some(w)).unwrap_or_default();
    finish_fits(g, w, &mut f);
    f
}

/// The residual `e = r − r̄ − s·(h − h̄)` of one sample.
#[inline]
fn residual(a: &At, k: &GroupFit) -> f64 {
    a.r - k.r_mean - k.slope * (a.h - k.h_mean)
}

/// The residuals of every sample into `e`, and the objective `Σ w e²` (summed by chunks, see
/// [`CHUNK`]).
fn residuals_objective(g: &Geometry, f: &[GroupFit], w: &[f64], e: &mut Vec<f64>) -> f64 {
    e.resize(g.at.len(), 0.0);
    each_chunk(e, g.parallel, |start, e| {
        let mut obj = -0.0;
        for ((ei, a), &wi) in e.iter_mut().zip(&g.at[start..]).zip(&w[start..]) {
            *ei = residual(a, &f[a.group as usize]);
            obj += wi * *ei * *ei;
        }
        obj
    })
    .into_iter()
    .fold(-0.0, |sum, part| sum + part)
}

/// The residuals `e = r − r̄ − s·(h − h̄)` of every sample, into `e`.
fn residuals_into(g: &Geometry, f: &[GroupFit], e: &mut Vec<f64>) {
    e.resize(g.at.len(), 0.0);
    each_chunk(e, g.parallel, |start, e| {
        for (ei, a) in e.iter_mut().zip(&g.at[start..]) {
            *ei = residual(a, &f[a.group as usize]);
        }
    });
}

/// Weighted median of `|e|` (weights `w`), 0 without weight: the smallest `|eᵢ|` at which
/// the weight of the values up to it (in increasing order) reaches half the total.
///
/// Found by selection rather than a sort (expected linear time): partition about the middle
/// element; when the weight below it already reaches the target the answer is below, when
/// adding the pivot's reaches it the pivot is the answer, else it is above (with the target
/// less the weight left behind). In exact arithmetic this is the sorted scan's answer; the
/// weights are summed in another order, so a total landing within rounding of a crossing
/// could pick the neighbouring value.
fn weighted_median_abs(e: &[f64], w: impl Iterator<Item = f64>, v: &mut Vec<(f64, f64)>) -> f64 {
    v.clear();
    v.extend(
        e.iter()
            .zip(w)
            .filter(|(e, w)| *w > 0.0 && e.is_finite())
            .map(|(e, w)| (e.abs(), w)),
    );
    let total: f64 = v.iter().map(|x| x.1).sum();
    let mut target = 0.5 * total;
    let mut rest = v.as_mut_slice();
    while !rest.is_empty() {
        let mid = rest.len() / 2;
        let (below, pivot, above) = rest.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0));
        let (x, wp) = *pivot;
        let wb: f64 = below.iter().map(|x| x.1).sum();
        if wb >= target && !below.is_empty() {
            rest = below;
        } else if wb + wp >= target || above.is_empty() {
            return x;
        } else {
            target -= wb + wp;
            rest = above;
        }
    }
    0.0
}

/// Robust weights `geo · ρ(e/σ)` into `w`, and the scale `σ` (floored at `1e-7` of the mean
/// radius so an exact pot does not divide by zero); `scratch` holds the median's pairs.
fn robust_weights(
    g: &Geometry,
    e: &[f64],
    tukey: bool,
    w: &mut Vec<f64>,
    scratch: &mut Vec<(f64, f64)>,
) -> f64 {
    let sigma = (1.4826 * weighted_median_abs(e, g.at.iter().map(|a| a.geo), scratch))
        .max(1e-7 * g.rbar.max(f64::MIN_POSITIVE));
    w.clear();
    w.extend(g.at.iter().zip(e).map(|(a, &e)| {
        let u = e.abs() / sigma;
        let rho = if tukey {
            let t = u / 4.685;
            if t < 1.0 { (1.0 - t * t).powi(2) } else { 0.0 }
        } else if u <= 1.345 {
            1.0
        } else {
            1.345 / u
        };
        a.geo * rho
    }));
    sigma
}

/// The raw Jacobian row of a sample's residual w.r.t. `(α, β, γ, δ)` (see [`refine`]), before
/// the projection off its group's line fit; 0 on the axis and without weight.
#[inline]
fn jacobian_row(at: &At, q: &[f64; 2], wi: f64, s: f64) -> [f64; 4] {
    let (r, h) = (at.r, at.h);
    if r > 0.0 && wi > 0.0 {
        let [q1, q2] = *q;
        [-h * q1 / r - s * q1, -h * q2 / r - s * q2, -q1 / r, -q2 / r]
    } else {
        [0.0; 4]
    }
}

/// Minimises the robust radius spread from `start`. Stops when a step moves the direction by
/// less than `angle_tol` radians and the line by less than `angle_tol · size` (model units),
/// after the Huber warm-up, or after `max_iter` iterations. The robust scale of the result
/// (the weights and the geometry of the last line) is computed only when `want_scale`.
///
/// Each iteration makes two passes over the current geometry (residuals, objective and the
/// Jacobian's per-group sums; then the normal equations, the Jacobian rows recomputed from
/// `q12` rather than stored) and four over each trial (geometry, grouping with the fits'
/// first sums, the fits' second sums, residuals with the objective).
pub(super) fn refine(
    samples: &[Sample],
    start: Line,
    slices: usize,
    stop: Stop,
    want_scale: bool,
    parallel: bool,
) -> Refined {
    let Stop {
        angle_tol,
        size,
        max_iter,
    } = stop;
    let mut line = start;
    // Buffers kept across iterations: the current and the trial geometry, their residuals,
    // the weights and the median's scratch.
    let geometry = || Geometry {
        parallel,
        ..Geometry::default()
    };
    let (mut g, mut gt) = (geometry(), geometry());
    let (mut e, mut et, mut w) = (Vec::new(), Vec::new(), Vec::new());
    let mut scratch = Vec::new();
    geometry_into(&mut g, samples, &line, slices, true);
    w.extend(g.at.iter().map(|a| a.geo));
    let fits = fit_groups(&g, &w);
    residuals_into(&g, &fits, &mut e);
    let mut sigma = robust_weights(&g, &e, false, &mut w, &mut scratch);
    let mut lambda = 1e-3;
    let mut converged = false;
    let mut iterations = 0;
    for it in 0..max_iter {
        iterations = it + 1;
        let fits = fit_groups(&g, &w);
        // Jacobian of e w.r.t. (α, β, γ, δ): a' = norm(a + α e1 + β e2), c' = c + γ e1 + δ e2
        // (`g.q12` holds q·e1, q·e2 for this line).
        let (e1, e2) = line.a.any_orthonormal_pair();
        // Residuals, objective and the raw rows' per-group sums `Σ w j`, `Σ w (h − h̄) j`.
        e.resize(g.at.len(), 0.0);
        let parts = each_chunk(&mut e, parallel, |start, e| {
            let mut f0 = -0.0;
            let mut sj = vec![[0.0f64; 4]; g.groups];
            let mut shj = vec![[0.0f64; 4]; g.groups];
            let rest = g.at[start..].iter().zip(&w[start..]).zip(&g.q12[start..]);
            for (ei, ((at, &wi), q)) in e.iter_mut().zip(rest) {
                let k = at.group as usize;
                let fit = &fits[k];
                *ei = residual(at, fit);
                f0 += wi * *ei * *ei;
                let j = jacobian_row(at, q, wi, fit.slope);
                let dh = at.h - fit.h_mean;
                for c in 0..4 {
                    sj[k][c] += wi * j[c];
                    shj[k][c] += wi * dh * j[c];
                }
            }
            (f0, sj, shj)
        });
        let mut f0 = -0.0;
        let mut sj = vec![[0.0f64; 4]; g.groups];
        let mut shj = vec![[0.0f64; 4]; g.groups];
        for (f0_part, sj_part, shj_part) in &parts {
            f0 += f0_part;
            for (t, p) in sj
                .iter_mut()
                .zip(sj_part)
                .chain(shj.iter_mut().zip(shj_part))
            {
                for c in 0..4 {
                    t[c] += p[c];
                }
            }
        }
        // Normal equations of the projected rows `j − Σwj/Σw − (h − h̄)·Σw(h − h̄)j/shh`;
        // the quotients `Σwj/Σw` per group once (the same divisions, so the same values).
        // (A group without weight gets NaN here and is never read.)
        for (k, fit) in sj.iter_mut().zip(&fits) {
            for c in k.iter_mut() {
                *c /= fit.sw;
            }
        }
        let parts = each_range(g.at.len(), parallel, |range| {
            let mut nm = [[0.0f64; 4]; 4];
            let mut grad = [0.0f64; 4];
            for i in range {
                let wi = w[i];
                if wi <= 0.0 {
                    continue;
                }
                let at = &g.at[i];
                let k = at.group as usize;
                let fit = &fits[k];
                let dh = at.h - fit.h_mean;
                let mut j = jacobian_row(at, &g.q12[i], wi, fit.slope);
                for c in 0..4 {
                    j[c] -= sj[k][c];
                    if fit.shh > 0.0 {
                        j[c] -= dh * shj[k][c] / fit.shh;
                    }
                }
                for a in 0..4 {
                    grad[a] += wi * j[a] * e[i];
                    for b in 0..4 {
                        nm[a][b] += wi * j[a] * j[b];
                    }
                }
            }
            (nm, grad)
        });
        let mut nm = [[0.0f64; 4]; 4];
        let mut grad = [0.0f64; 4];
        for (nm_part, grad_part) in &parts {
            for a in 0..4 {
                grad[a] += grad_part[a];
                for b in 0..4 {
                    nm[a][b] += nm_part[a][b];
                }
            }
        }
        let mut accepted = None;
        for _ in 0..16 {
            let mut damped = nm;
            for (d, row) in damped.iter_mut().enumerate() {
                row[d] += lambda * nm[d][d] + 1e-300;
            }
            let Some(step) = solve_spd4(damped, grad.map(|x| -x)) else {
                lambda *= 4.0;
                continue;
            };
            let trial = Line {
                c: line.c + e1 * step[2] + e2 * step[3],
                a: (line.a + e1 * step[0] + e2 * step[1]).normalize(),
            };
            if !trial.c.is_finite() || !trial.a.is_finite() {
                lambda *= 4.0;
                continue;
            }
            let ft = trial_fits(&mut gt, samples, &trial, slices, &w);
            if residuals_objective(&gt, &ft, &w, &mut et) <= f0 {
                lambda = (lambda / 3.0).max(1e-12);
                accepted = Some((trial, step));
                break;
            }
            lambda *= 4.0;
        }
        let tukey = it + 1 >= HUBER_ITERS;
        // Without a scale to report, the weights and geometry after the last step are not
        // needed.
        let last = it + 1 == max_iter;
        match accepted {
            Some((trial, step)) => {
                line = trial.recentred(gt.h_sum, gt.at.len());
                let small = (step[0] * step[0] + step[1] * step[1]).sqrt() < angle_tol
                    && (step[2] * step[2] + step[3] * step[3]).sqrt() < angle_tol * size;
                let stop = small && it + 1 > HUBER_ITERS;
                if !want_scale && (stop || last) {
                    converged = stop;
                    break;
                }
                drop_minor_sides(&mut gt);
                // The new weights (from the trial's geometry) and the recentred line's
                // geometry are independent: side by side.
                (sigma, ()) = rayon::join(
                    || robust_weights(&gt, &et, tukey, &mut w, &mut scratch),
                    || geometry_into(&mut g, samples, &line, slices, true),
                );
                if stop {
                    converged = true;
                    break;
                }
            }
            None => {
                // No descent at any damping: a minimum for these weights.
                if !want_scale && (it + 1 > HUBER_ITERS || last) {
                    converged = it + 1 > HUBER_ITERS;
                    break;
                }
                sigma = robust_weights(&g, &e, tukey, &mut w, &mut scratch);
                lambda = 1e-3;
                if it + 1 > HUBER_ITERS {
                    converged = true;
                    break;
                }
            }
        }
    }
    let rbar = g.rbar;
    Refined {
        line,
        scale: want_scale.then(|| {
            if rbar > 0.0 {
                sigma / rbar
            } else {
                f64::INFINITY
            }
        }),
        iterations,
        converged,
    }
}

/// The symmetry residual of `line` (see the module doc of [`crate::analysis::axis`]): the RMS, weighted
/// by `area · n_r²`, of the deviation of the radius from each group's line fit, over the
/// weighted mean radius. Not robust, so handles and relief raise it.
pub(super) fn symmetry_residual(samples: &[Sample], line: &Line, slices: usize) -> f64 {
    let mut g = Geometry {
        parallel: true,
        ..Geometry::default()
    };
    geometry_into(&mut g, samples, line, slices, false);
    let geo: Vec<f64> = g.at.iter().map(|a| a.geo).collect();
    let fits = fit_groups(&g, &geo);
    let mut e = Vec::new();
    let obj = residuals_objective(&g, &fits, &geo, &mut e);
    let (sw, rbar) = (g.geo_sum, g.rbar);
    if sw > 0.0 && rbar > 0.0 {
        (obj / sw).sqrt() / rbar
    } else {
        f64::INFINITY
    }
}

/// A robust symmetry residual of `line`: the scale `σ = 1.4826 · median|e|` (weights
/// `area · n_r²`) of the residuals from each group's line fit, over the weighted mean radius,
/// after one Tukey reweighting of the fits (`c = 4.685 σ`), so a handle or a spout, a minority
/// of each slice's area, neither pulls the fits nor counts. 0 on an exact surface of
/// revolution; infinite without weight.
pub(super) fn robust_residual(samples: &[Sample], line: &Line, slices: usize) -> f64 {
    let mut g = Geometry {
        parallel: true,
        ..Geometry::default()
    };
    geometry_into(&mut g, samples, line, slices, false);
    if !(g.geo_sum > 0.0 && g.rbar > 0.0) {
        return f64::INFINITY;
    }
    let geo: Vec<f64> = g.at.iter().map(|a| a.geo).collect();
    let mut e = Vec::new();
    let (mut w, mut scratch) = (Vec::new(), Vec::new());
    residuals_into(&g, &fit_groups(&g, &geo), &mut e);
    robust_weights(&g, &e, true, &mut w, &mut scratch);
    residuals_into(&g, &fit_groups(&g, &w), &mut e);
    1.4826 * weighted_median_abs(&e, g.at.iter().map(|a| a.geo), &mut scratch) / g.rbar
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::axis::sample::sample_surface;
    use crate::mesh::synth::{PotSpec, revolve};
    use glam::DVec2;

    /// The stopping rule of the tests (a pot about 40 units tall).
    fn stop(angle_tol: f64, max_iter: usize) -> Stop {
        Stop {
            angle_tol,
            size: 40.0,
            max_iter,
        }
    }

    fn cone() -> Vec<Sample> {
        let spec = PotSpec {
            profile: vec![DVec2::new(0.0, 20.0), DVec2::new(40.0, 30.0)],
            around: 64,
            rings_per_span: 20,
            base: true,
            texture_size: (4, 4),
        };
        sample_surface(&revolve(&spec, &|_, _| [0, 0, 0]), usize::MAX)
    }

    #[test]
    fn exact_cone_has_zero_residual_and_a_tilted_axis_does_not() {
        let s = cone();
        let truth = Line {
            c: DVec3::ZERO,
            a: DVec3::Z,
        };
        let r0 = symmetry_residual(&s, &truth, 16);
        // Not exactly 0: the centroids of a ring's two kinds of triangles sit at slightly
        // different fractions of the chord, O((2π/n)²·Δr/r).
        assert!(r0 < 1e-5, "residual on the true axis {r0}");
        let tilted = Line {
            c: DVec3::ZERO,
            a: DVec3::new(0.02, 0.0, 1.0).normalize(),
        };
        assert!(symmetry_residual(&s, &tilted, 16) > 1e-3);
    }

    #[test]
    fn skipping_the_scale_leaves_the_line_bit_for_bit() {
        let s = cone();
        let start = Line {
            c: DVec3::new(0.8, -0.5, 3.0),
            a: DVec3::new(0.05, 0.03, 1.0).normalize(),
        };
        // Converging (tolerance reached) and stopped by the iteration bound.
        for (tol, iters) in [(1e-9, 60), (1e-12, 5), (1e-9, 2)] {
            let with = refine(&s, start, 16, stop(tol, iters), true, false);
            let without = refine(&s, start, 16, stop(tol, iters), false, false);
            assert_eq!(with.line, without.line, "tol {tol}, {iters} iterations");
            assert_eq!(with.iterations, without.iterations);
            assert_eq!(with.converged, without.converged);
            assert!(with.scale.is_some_and(|x| x.is_finite()) && without.scale.is_none());
        }
    }

    /// The chunked passes give the same bits on a two-thread pool as one chunk after another
    /// on one thread: the refinement (converging and bound-stopped) and the residual.
    #[test]
    fn parallel_passes_are_the_sequential_ones_bit_for_bit() {
        let spec = PotSpec {
            profile: vec![
                DVec2::new(0.0, 20.0),
                DVec2::new(20.0, 26.0),
                DVec2::new(40.0, 22.0),
            ],
            around: 96,
            rings_per_span: 20,
            base: true,
            texture_size: (4, 4),
        };
        let s = sample_surface(&revolve(&spec, &|_, _| [0, 0, 0]), usize::MAX);
        assert!(s.len() > 3 * CHUNK, "{} samples", s.len());
        let start = Line {
            c: DVec3::new(0.8, -0.5, 3.0),
            a: DVec3::new(0.05, 0.03, 1.0).normalize(),
        };
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("pool")
        };
        let (one, two) = (pool(1), pool(2));
        for (tol, iters, scale) in [(1e-9, 60, true), (1e-12, 3, false)] {
            let a = one.install(|| refine(&s, start, 16, stop(tol, iters), scale, false));
            let b = two.install(|| refine(&s, start, 16, stop(tol, iters), scale, true));
            assert_eq!(a.line, b.line, "tol {tol}, {iters} iterations");
            assert_eq!(a.scale.map(f64::to_bits), b.scale.map(f64::to_bits));
            assert_eq!((a.iterations, a.converged), (b.iterations, b.converged));
            let ra = one.install(|| symmetry_residual(&s, &a.line, 16));
            let rb = two.install(|| symmetry_residual(&s, &a.line, 16));
            assert_eq!(ra.to_bits(), rb.to_bits());
        }
    }

    #[test]
    fn refine_returns_to_the_true_axis() {
        let s = cone();
        let start = Line {
            c: DVec3::new(0.8, -0.5, 3.0),
            a: DVec3::new(0.05, 0.03, 1.0).normalize(),
        };
        let out = refine(&s, start, 16, stop(1e-9, 60), true, false);
        assert!(out.converged, "{out:?}");
        assert!(out.line.a.dot(DVec3::Z).abs() > (1e-7f64).cos(), "{out:?}");
        let d = out
            .line
            .distance_to(DVec3::ZERO)
            .max(out.line.distance_to(DVec3::Z * 40.0));
        assert!(d < 1e-6, "{out:?}");
    }
}
