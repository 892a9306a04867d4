//! The ink threshold of the line art (steps 1–2 of [`crate::raster::linework`]): the
//! luminance histogram, the flattening of the clay's shading and Otsu's split.

use super::{FlattenBuffers, TraceParams, grow, luminance_field};
use crate::raster::bake::Baked;
use rayon::prelude::*;

/// The 256-bin histogram of the finite values of `y` (bin `round(255·Y)`, clamped to 0..=255).
pub(super) fn field_histogram(y: &[f64]) -> [u64; 256] {
    let mut lanes = Lanes::new();
    for (k, &v) in y.iter().enumerate() {
        if v.is_finite() {
            lanes.count(k, v);
        }
    }
    lanes.total()
}

/// A 256-bin histogram counted in four interleaved lanes (pixel `k` in lane `k mod 4`),
/// added up at the end: runs of one bin (clay) then make four independent chains of
/// increments instead of one, each waiting on the store before it.
pub(super) struct Lanes(Box<[[u64; 256]; 4]>);

impl Lanes {
    pub(super) fn new() -> Lanes {
        Lanes(Box::new([[0; 256]; 4]))
    }

    /// Counts the finite luminance `v` of pixel `k`.
    #[inline]
    pub(super) fn count(&mut self, k: usize, v: f64) {
        self.0[k & 3][bin(v)] += 1;
    }

    pub(super) fn total(&self) -> [u64; 256] {
        let mut hist = [0u64; 256];
        for lane in self.0.iter() {
            for (h, c) in hist.iter_mut().zip(lane) {
                *h += c;
            }
        }
        hist
    }
}

/// The histogram bin of a finite luminance: `round(255·Y)` (half away from zero) clamped to
/// 0..=255, without the libm call: for `0 < x = 255·Y ≤ 256` the truncation `t` and the
/// fraction `x − t` are exact, and `round x = t + [x − t ≥ ½]`; `x ≤ 0` rounds to at most 0.
#[inline]
pub(super) fn bin(v: f64) -> usize {
    let x = (v * 255.0).min(256.0);
    if x > 0.0 {
        // `x ≤ 256`: the cast to i32 is one instruction (to usize it is not, on x86-64).
        let t = x as i32;
        (t as usize + usize::from(x - t as f64 >= 0.5)).min(255)
    } else {
        0
    }
}

/// `a + b`, bin by bin.
pub(super) fn add_histograms(mut a: [u64; 256], b: [u64; 256]) -> [u64; 256] {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
    a
}

/// [`field_histogram`] in parallel blocks (counts: the same in any order).
fn field_histogram_par(y: &[f64]) -> [u64; 256] {
    y.par_chunks(1 << 16)
        .map(field_histogram)
        .reduce(|| [0u64; 256], add_histograms)
}

/// Shading flattening: `Y' = Y · c / B`, where `B` is the local mean luminance of the clay
/// (the pixels at or above the Otsu threshold of the current `Y'`) over a `(2r+1)²` window,
/// and `c` the clay's global mean. Scans bake their lighting into the texture: one side of a
/// pot is darker than the other, and a single threshold then takes a whole shaded side for
/// ink. Dividing by the clay's own local brightness removes that slow variation and keeps
/// the sharp edges of the paint (a smooth factor moves a steep edge's threshold crossing by
/// far less than a pixel). Ink is left out of `B`, so a solid painted area does not lift
/// itself; a window with no clay is doubled until it holds some. Three rounds (the clay mask of
/// each flattened image is better than the one before: the raw one takes a dark side for ink).
/// On uniform clay `B = c` and `Y' = Y`.
///
/// `y`: `w × h` row-major, NaN where transparent.
pub fn flatten_shading(y: &[f64], w: usize, h: usize, r: usize) -> Vec<f64> {
    flatten_shading_owned(y.to_vec(), w, h, r)
}

/// [`flatten_shading`] taking the luminance by value: an evenly lit (or plain) image is
/// given back as it came, and the rounds work in one image buffer besides `y` (a round's
/// clay mask is read only while its tables are built, and every output pixel depends only
/// on `y` and the tables, so the round's output overwrites the image it was masked by).
/// Fewer fresh pages than a copy per round: on a 1.6 Mpx bake they cost as much as the
/// arithmetic.
pub fn flatten_shading_owned(y: Vec<f64>, w: usize, h: usize, r: usize) -> Vec<f64> {
    flatten_counted(y, w, h, r).0
}

/// [`flatten_shading_owned`] and the 256-bin histogram of what it returns
/// ([`field_histogram`]). Each round's histogram is counted while the round before writes
/// its pixels (in the same parallel pass), so the rounds' Otsu thresholds and the caller's
/// ink threshold need no pass over the image of their own.
fn flatten_counted(y: Vec<f64>, w: usize, h: usize, r: usize) -> (Vec<f64>, [u64; 256]) {
    let mut bufs = FlattenBuffers::default();
    let y_hist = field_histogram_par(&y);
    let (flattened, hist) = flatten_into(&y, y_hist, w, h, r, &mut bufs);
    if flattened {
        bufs.flat.truncate(w * h);
        (bufs.flat, hist)
    } else {
        (y, hist)
    }
}

/// [`flatten_counted`] in reused buffers (each grown when shorter, never shrunk), `y_hist`
/// the histogram of `y`: returns whether the image was flattened (then it is
/// `bufs.flat[..w·h]`; else it is `y` as it came) and the histogram of the image.
pub(super) fn flatten_into(
    y: &[f64],
    y_hist: [u64; 256],
    w: usize,
    h: usize,
    r: usize,
    bufs: &mut FlattenBuffers,
) -> (bool, [u64; 256]) {
    let FlattenBuffers { flat, sum, cnt } = bufs;
    const ROUNDS: usize = 3;
    // Clay whose local brightness stays within 1 % of its mean counts as evenly lit.
    const EVEN_LIGHT: f64 = 0.01;
    if w == 0 || h == 0 || y.len() != w * h {
        return (false, y_hist);
    }
    // Summed-area tables of the clay's luminance and count, (w+1) × (h+1): every round
    // rewrites all of them but the tables' first row and column, zeroed here.
    let stride = w + 1;
    let cells = stride * (h + 1);
    // Fresh tables are zero already (and their pages are first touched by the parallel
    // row pass, not by a sequential loop here).
    let fresh = grow(sum, cells, 0.0) & grow(cnt, cells, 0);
    let (sum, cnt) = (&mut sum[..cells], &mut cnt[..cells]);
    if !fresh {
        sum[..stride].fill(0.0);
        cnt[..stride].fill(0);
        for j in 1..=h {
            sum[j * stride] = 0.0;
            cnt[j * stride] = 0;
        }
    }
    // Whether the current image is `flat` (after the first round) rather than `y`, and
    // its histogram.
    let mut flattened = false;
    let mut hist = y_hist;
    for _ in 0..ROUNDS {
        let cur: &[f64] = if flattened { &flat[..w * h] } else { y };
        let Some((t, _, _)) = otsu(&hist) else {
            return (flattened, hist);
        };
        let (total, n) = clay_tables(y, cur, t, w, sum, cnt);
        if n == 0 {
            return (flattened, hist);
        }
        let c = total / n as f64;
        let clay = ClayWindows {
            sum: &*sum,
            cnt: &*cnt,
            w,
            h,
            r1: r.max(1),
            c,
        };
        // The largest `|B/c − 1|` given the smallest and largest `B` over some pixels: `B ↦
        // B/c − 1` is monotone (division and subtraction round monotonically), so it is
        // reached at one of them (NaN terms, as from `c = 0`, are skipped as `f64::max`
        // skips them). Over more pixels it can only grow.
        let spread_of = |b_min: f64, b_max: f64| {
            [b_min, b_max]
                .into_iter()
                .filter(|b| b.is_finite())
                .fold(0.0f64, |s, b| s.max((b / c - 1.0).abs()))
        };
        if !flattened {
            // Before the first round writes an image: whether the clay is evenly lit, from
            // `B` alone (the same values the round computes). Every `STRIDE`-th row first:
            // uneven there is uneven (the usual case for scans, at a fraction of a pass);
            // else all rows decide, and an evenly lit image is given back unwritten.
            const STRIDE: usize = 8;
            let b_range = |step: usize| {
                (0..h)
                    .into_par_iter()
                    .step_by(step)
                    .map(|j| clay.row_range(j, &y[j * w..][..w]))
                    .reduce(
                        || (f64::INFINITY, f64::NEG_INFINITY),
                        |a, b| (a.0.min(b.0), a.1.max(b.1)),
                    )
            };
            let (lo, hi) = b_range(STRIDE);
            if spread_of(lo, hi) < EVEN_LIGHT {
                let (lo, hi) = b_range(1);
                if spread_of(lo, hi) < EVEN_LIGHT {
                    return (false, y_hist);
                }
            }
        }
        // The round's output: over the image it was masked by (no longer read) after the
        // first round.
        grow(flat, w * h, 0.0);
        let flat_buf = &mut flat[..w * h];
        // Rows in parallel; each pixel depends only on `y` and the tables. The output's
        // histogram is counted on the way.
        let (b_min, b_max, next_hist) = flat_buf
            .par_chunks_mut(w)
            .enumerate()
            .fold(
                || (f64::INFINITY, f64::NEG_INFINITY, Lanes::new()),
                |(mut b_min, mut b_max, mut hist), (j, row)| {
                    let rows = clay.rows(j);
                    let yrow = &y[j * w..][..w];
                    for (i, (out, &yk)) in row.iter_mut().zip(yrow).enumerate() {
                        if !yk.is_finite() {
                            *out = f64::NAN;
                            continue;
                        }
                        let b = clay.brightness(i, j, &rows);
                        let v = if b > 0.0 { yk * c / b } else { yk };
                        *out = v;
                        if v.is_finite() {
                            hist.count(i, v);
                        }
                        b_min = b_min.min(b);
                        b_max = b_max.max(b);
                    }
                    (b_min, b_max, hist)
                },
            )
            .map(|(b_min, b_max, hist)| (b_min, b_max, hist.total()))
            .reduce(
                || (f64::INFINITY, f64::NEG_INFINITY, [0u64; 256]),
                |a, b| (a.0.min(b.0), a.1.max(b.1), add_histograms(a.2, b.2)),
            );
        if spread_of(b_min, b_max) < EVEN_LIGHT {
            // Evenly lit clay: nothing to flatten (and the luminance stays exactly as baked).
            return (false, y_hist);
        }
        flattened = true;
        hist = next_hist;
    }
    (flattened, hist)
}

/// The summed-area tables of one flattening round ([`clay_tables`], `(w+1) × (h+1)`), the
/// window's half width `r1 ≥ 1` and the clay's mean `c`: the clay's local brightness `B`.
struct ClayWindows<'a> {
    sum: &'a [f64],
    cnt: &'a [u32],
    w: usize,
    h: usize,
    r1: usize,
    c: f64,
}

/// The first and last table rows of image row `j`'s window ([`ClayWindows::rows`]).
struct WindowRows<'a> {
    s0: &'a [f64],
    s1: &'a [f64],
    c0: &'a [u32],
    c1: &'a [u32],
}

impl<'a> ClayWindows<'a> {
    /// Row `j`'s window rows, taken once per image row.
    #[inline(always)]
    fn rows(&self, j: usize) -> WindowRows<'a> {
        let stride = self.w + 1;
        let (j0, j1) = (j.saturating_sub(self.r1), (j + self.r1 + 1).min(self.h));
        WindowRows {
            s0: &self.sum[j0 * stride..][..stride],
            s1: &self.sum[j1 * stride..][..stride],
            c0: &self.cnt[j0 * stride..][..stride],
            c1: &self.cnt[j1 * stride..][..stride],
        }
    }

    /// The sum and count of the clay in the `(2r+1)²` window round `(i, j)` (clipped to
    /// the image).
    fn boxed(&self, i: usize, j: usize, r: usize) -> (f64, u32) {
        let (stride, sum, cnt) = (self.w + 1, self.sum, self.cnt);
        let (i0, i1) = (i.saturating_sub(r), (i + r + 1).min(self.w));
        let (j0, j1) = (j.saturating_sub(r), (j + r + 1).min(self.h));
        let s = sum[j1 * stride + i1] - sum[j0 * stride + i1] - sum[j1 * stride + i0]
            + sum[j0 * stride + i0];
        let k = cnt[j1 * stride + i1] + cnt[j0 * stride + i0]
            - cnt[j0 * stride + i1]
            - cnt[j1 * stride + i0];
        (s, k)
    }

    /// `B` at pixel `(i, j)`, `rows` those of row `j`: the clay's mean over the window
    /// (the sums of [`ClayWindows::boxed`], term for term).
    #[inline(always)]
    fn brightness(&self, i: usize, j: usize, rows: &WindowRows) -> f64 {
        let WindowRows { s0, s1, c0, c1 } = rows;
        let (i0, i1) = (i.saturating_sub(self.r1), (i + self.r1 + 1).min(self.w));
        let bs = s1[i1] - s0[i1] - s1[i0] + s0[i0];
        let bc = c1[i1] + c0[i0] - c0[i1] - c1[i0];
        if bc > 0 {
            bs / bc as f64
        } else {
            self.grown(i, j)
        }
    }

    /// The smallest and largest `B` over the pixels of row `j` where `yrow` is finite
    /// (`(∞, −∞)` when there are none): [`ClayWindows::brightness`]'s values, the columns
    /// whose window lies inside the row taken in blocks without a branch per pixel (the
    /// window's columns `i ∓ r`, no clipping), each block's `B` first (a loop the compiler
    /// vectorises), then their range. Only the range is kept, and `min`/`max` pick the same
    /// value in any order (up to the sign of a zero, which [`flatten_into`]'s spread does
    /// not see). A row with an empty window goes pixel by pixel.
    fn row_range(&self, j: usize, yrow: &[f64]) -> (f64, f64) {
        // Pixels per block.
        const BLOCK: usize = 64;
        let rows = self.rows(j);
        let (w, r) = (self.w, self.r1);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let scalar = |i: usize, lo: &mut f64, hi: &mut f64| {
            if yrow[i].is_finite() {
                let b = self.brightness(i, j, &rows);
                *lo = lo.min(b);
                *hi = hi.max(b);
            }
        };
        // Interior columns `a..e`: `i − r ≥ 0` and `i + r + 1 ≤ w`.
        let (a, e) = if w > 2 * r { (r, w - r) } else { (0, 0) };
        let WindowRows { s0, s1, c0, c1 } = &rows;
        let mut empty = false;
        let mut q = [0.0f64; BLOCK];
        let mut k0 = a;
        while k0 < e {
            let n = BLOCK.min(e - k0);
            let (l, h) = (k0 - r, k0 + r + 1);
            let ys = &yrow[k0..][..n];
            let (s0l, s0h, s1l, s1h) = (&s0[l..][..n], &s0[h..][..n], &s1[l..][..n], &s1[h..][..n]);
            let (c0l, c0h, c1l, c1h) = (&c0[l..][..n], &c0[h..][..n], &c1[l..][..n], &c1[h..][..n]);
            for k in 0..n {
                // The terms of `brightness`, in its order.
                let bs = s1h[k] - s0h[k] - s1l[k] + s0l[k];
                let bc = c1h[k] + c0l[k] - c0h[k] - c1l[k];
                let opaque = ys[k].is_finite();
                empty |= opaque & (bc == 0);
                q[k] = if opaque & (bc > 0) {
                    bs / bc as f64
                } else {
                    f64::NAN
                };
            }
            // NaN (transparent, or an empty window) is never below nor above.
            for &v in &q[..n] {
                if v < lo {
                    lo = v;
                }
                if v > hi {
                    hi = v;
                }
            }
            k0 += n;
        }
        if empty {
            // Some window holds no clay: the whole row pixel by pixel.
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..w {
                scalar(i, &mut lo, &mut hi);
            }
            return (lo, hi);
        }
        for i in (0..a).chain(e.max(a)..w) {
            scalar(i, &mut lo, &mut hi);
        }
        (lo, hi)
    }

    /// `B` where the window holds no clay: the window grows (doubling) until it holds some
    /// (paint wider than the window takes the brightness of the nearest clay, not its own),
    /// `c` when even the whole image's does not.
    #[cold]
    fn grown(&self, i: usize, j: usize) -> f64 {
        let mut rr = self.r1;
        loop {
            if rr >= self.w.max(self.h) {
                break self.c;
            }
            rr *= 2;
            let (bs, bc) = self.boxed(i, j, rr);
            if bc > 0 {
                break bs / bc as f64;
            }
        }
    }
}

/// The summed-area tables of the clay (the pixels with `cur ≥ t`, `cur` finite) of the
/// `w`-wide image `y`: `sum[(j+1)(w+1) + i+1] = Σ y` and `cnt[…]` the count over the clay in
/// rows `≤ j`, columns `≤ i` (row and column 0 stay zero). Returns `(Σ y, count)` over all
/// the clay, summed in row-major order.
///
/// One sweep in row-major order: each table row is the row above plus the row's running
/// sum (`running + above`, the additions of a row-by-row sweep, so the same bits), and the
/// total runs beside the running sums (two chains of additions in one loop, each hiding the
/// other's latency; a pixel that is not clay adds `+0.0`, which changes no sum: a sum that
/// starts at `+0.0` is never `−0.0`). Rows depend on the rows above, so this is sequential;
/// it reads the image once and writes the tables once, where separate passes for the rows,
/// the columns and the total read the tables twice and the image twice.
fn clay_tables(
    y: &[f64],
    cur: &[f64],
    t: f64,
    w: usize,
    sum: &mut [f64],
    cnt: &mut [u32],
) -> (f64, u64) {
    let stride = w + 1;
    let (mut total, mut n) = (0.0, 0u64);
    for (j, (yrow, mrow)) in y.chunks_exact(w).zip(cur.chunks_exact(w)).enumerate() {
        let (above_s, rest_s) = sum.split_at_mut((j + 1) * stride);
        let (above_c, rest_c) = cnt.split_at_mut((j + 1) * stride);
        // Row `j` of the table (row 0 is zero) and row `j + 1`, both from column 1.
        let (above_s, above_c) = (&above_s[j * stride + 1..], &above_c[j * stride + 1..]);
        let (srow, crow) = (&mut rest_s[1..stride], &mut rest_c[1..stride]);
        let (mut row_s, mut row_c) = (0.0, 0u32);
        for ((((&v, &m), (s, &sa)), c), &ca) in yrow
            .iter()
            .zip(mrow)
            .zip(srow.iter_mut().zip(above_s))
            .zip(crow.iter_mut())
            .zip(above_c)
        {
            let clay = m.is_finite() & (m >= t);
            let add = if clay { v } else { 0.0 };
            row_s += add;
            total += add;
            row_c += u32::from(clay);
            n += u64::from(clay);
            *s = row_s + sa;
            *c = row_c + ca;
        }
    }
    (total, n)
}

/// The flattening window's half width in pixels for a `w × h` raster: a thirty-second of
/// the longer side, at least 16 px (slow lighting, not paint, varies on that scale). On the
/// generated scans (`examples/ink_iou`) a sixteenth left the occlusion at the foot and the
/// lip on the shadow side as ink (IoU 0.985 and 0.977 in deep shadow, against 0.996 and
/// 0.995); a sixty-fourth began to lift the clay inside wide solid glaze.
pub fn flatten_radius(w: usize, h: usize) -> usize {
    (w.max(h) / 32).max(16)
}

/// Otsu's split of `hist`: `(t, μ₀, μ₁)`, or `None` when the histogram holds fewer than two
/// distinct values.
///
/// The dark class is bins `0..=k`; `k` maximises `w₀ w₁ (μ₁ − μ₀)²` (weights and means of
/// the two classes in bins). When several `k` reach the maximum (an empty gap between two
/// modes), the middle of the first run of maxima is taken. The threshold is `t = (k + ½)/255`,
/// so a luminance `Y` is dark exactly when `Y < t` (up to the binning). `μ₀, μ₁` are the
/// class means in luminance (0..1).
pub fn otsu(hist: &[u64; 256]) -> Option<(f64, f64, f64)> {
    let total: f64 = hist.iter().map(|&c| c as f64).sum();
    let sum: f64 = hist
        .iter()
        .enumerate()
        .map(|(i, &c)| i as f64 * c as f64)
        .sum();
    let mut w0 = 0.0;
    let mut s0 = 0.0;
    let mut best = 0.0;
    let mut run: Option<(usize, usize)> = None;
    for (k, &c) in hist.iter().enumerate().take(255) {
        w0 += c as f64;
        s0 += k as f64 * c as f64;
        let w1 = total - w0;
        if w0 == 0.0 || w1 == 0.0 {
            continue;
        }
        let d = s0 / w0 - (sum - s0) / w1;
        let between = w0 * w1 * d * d;
        // Relative comparison: the plateau across an empty gap is exactly flat in theory,
        // within rounding in practice.
        if between > best * (1.0 + 1e-12) {
            best = between;
            run = Some((k, k));
        } else if let Some((start, end)) = run
            && between >= best * (1.0 - 1e-12)
            && end + 1 == k
        {
            run = Some((start, k));
        }
    }
    let (start, end) = run?;
    let k = (start + end) / 2;
    let (mut w0, mut s0) = (0.0, 0.0);
    for (i, &c) in hist.iter().enumerate().take(k + 1) {
        w0 += c as f64;
        s0 += i as f64 * c as f64;
    }
    let mu0 = s0 / w0 / 255.0;
    let mu1 = (sum - s0) / (total - w0) / 255.0;
    Some(((k as f64 + 0.5) / 255.0, mu0, mu1))
}

/// The ink threshold of `baked` under `params` (see the module docs), or `None` when the
/// fragment is plain.
pub fn ink_threshold(baked: &Baked, params: &TraceParams) -> Option<f64> {
    ink_threshold_of(&luminance_field(baked), params)
}

/// [`ink_threshold`] on a luminance field.
fn ink_threshold_of(y: &[f64], params: &TraceParams) -> Option<f64> {
    if let Some(t) = params.threshold {
        return Some(t);
    }
    threshold_of_histogram(&field_histogram(y), params).map(|(t, _)| t)
}

/// Otsu's threshold of `hist` when its classes differ by at least `params.min_contrast`,
/// with that difference (the ink's contrast).
pub(super) fn threshold_of_histogram(
    hist: &[u64; 256],
    params: &TraceParams,
) -> Option<(f64, Option<f64>)> {
    let (t, mu0, mu1) = otsu(hist)?;
    (mu1 - mu0 >= params.min_contrast).then_some((t, Some(mu1 - mu0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::linework::tests::{CLAY, params, raster};
    use crate::raster::linework::{histogram, luminance, trace};
    use glam::DVec2;

    #[test]
    fn otsu_splits_two_modes_half_way() {
        let mut hist = [0u64; 256];
        // Two noisy modes around 40 and 180, unequal weights.
        for d in -5i32..=5 {
            hist[(40 + d) as usize] += 100 - (d * d) as u64;
            hist[(180 + d) as usize] += 300 - (d * d) as u64;
        }
        let (t, mu0, mu1) = otsu(&hist).expect("two modes");
        assert!(t > 45.0 / 255.0 && t < 175.0 / 255.0, "{t}");
        // Across the empty gap the middle of the plateau: (45 + 174)/2 = 109.
        assert!((t * 255.0 - 109.5).abs() < 1e-9, "{}", t * 255.0);
        assert!((mu0 * 255.0 - 40.0).abs() < 1e-9 && (mu1 * 255.0 - 180.0).abs() < 1e-9);
        // One value only: no split.
        let mut flat = [0u64; 256];
        flat[120] = 1000;
        assert_eq!(otsu(&flat), None);
    }

    #[test]
    fn shading_is_flattened_so_a_dark_side_is_not_ink() {
        // Clay lit from the left: its luminance falls from CLAY to 45 % of it across 200 px;
        // three ink discs of radius 6 px, each at a third of the local clay's brightness.
        // A single threshold over the raw image takes the dark side for ink; after
        // flattening exactly the three discs are traced, each edge within half a pixel.
        let centres = [
            DVec2::new(30.0, 20.0),
            DVec2::new(100.0, 20.0),
            DVec2::new(170.0, 20.0),
        ];
        let b = raster(200, 40, 1.0, |p| {
            let light = 1.0 - 0.55 * p.x / 200.0;
            let inside = centres.iter().any(|c| p.distance(*c) < 6.0);
            let f = if inside { light / 3.0 } else { light };
            Some(CLAY.map(|c| (c as f64 * f).round() as u8))
        });
        let raw = otsu(&histogram(&b)).unwrap().0;
        let dark_side = (b.width as usize / 2..b.width as usize)
            .filter(|&i| {
                luminance([
                    b.rgba[4 * (20 * 200 + i)],
                    b.rgba[4 * (20 * 200 + i) + 1],
                    b.rgba[4 * (20 * 200 + i) + 2],
                ]) < raw
            })
            .count();
        assert!(
            dark_side > 20,
            "the raw threshold should misread the dark side ({dark_side} px)"
        );
        let lw = trace(&b, &params());
        assert_eq!(lw.loops.len(), 3, "three discs, nothing else");
        for l in &lw.loops {
            let c = l.iter().copied().sum::<DVec2>() / l.len() as f64;
            let near = centres
                .iter()
                .map(|k| k.distance(c))
                .fold(f64::INFINITY, f64::min);
            assert!(near < 0.5, "loop centred at {c}, {near} px from a disc");
            for p in l {
                let r = centres
                    .iter()
                    .map(|k| k.distance(*p))
                    .fold(f64::INFINITY, f64::min);
                assert!((r - 6.0).abs() < 0.75, "{p}: radius {r}");
            }
        }
    }

    /// Shading flattening by its definition, with the window sums taken pixel by pixel
    /// (no summed-area tables, one fresh image per round).
    fn flatten_by_definition(y: &[f64], w: usize, h: usize, r: usize) -> Vec<f64> {
        let mut flat = y.to_vec();
        for _ in 0..3 {
            let (t, _, _) = otsu(&field_histogram(&flat)).expect("two levels");
            let clay = |k: usize| flat[k].is_finite() && flat[k] >= t;
            let ks: Vec<usize> = (0..w * h).filter(|&k| clay(k)).collect();
            let c = ks.iter().map(|&k| y[k]).sum::<f64>() / ks.len() as f64;
            let mut spread = 0.0f64;
            let mut next = vec![f64::NAN; w * h];
            for j in 0..h {
                for i in 0..w {
                    let k = j * w + i;
                    if !y[k].is_finite() {
                        continue;
                    }
                    let mut rr = r.max(1);
                    let b = loop {
                        let (mut s, mut n) = (0.0, 0);
                        for jj in j.saturating_sub(rr)..(j + rr + 1).min(h) {
                            for ii in i.saturating_sub(rr)..(i + rr + 1).min(w) {
                                if clay(jj * w + ii) {
                                    s += y[jj * w + ii];
                                    n += 1;
                                }
                            }
                        }
                        if n > 0 {
                            break s / n as f64;
                        }
                        if rr >= w.max(h) {
                            break c;
                        }
                        rr *= 2;
                    };
                    next[k] = if b > 0.0 { y[k] * c / b } else { y[k] };
                    spread = spread.max((b / c - 1.0).abs());
                }
            }
            if spread < 0.01 {
                return y.to_vec();
            }
            flat = next;
        }
        flat
    }

    /// Clay lit from one side (0.45 to 0.9 across), ink dots, a transparent corner: the
    /// rounds (their output written over the image they were masked by) give what the
    /// definition gives; evenly lit luminance is handed back in its own buffer.
    #[test]
    fn flattening_in_one_buffer_follows_the_definition() {
        let (w, h) = (40, 30);
        let y: Vec<f64> = (0..w * h)
            .map(|k| {
                let (i, j) = (k % w, k / w);
                if i + j < 6 {
                    f64::NAN
                } else if (i / 5 + j / 5) % 3 == 0 && i % 5 < 2 && j % 5 < 2 {
                    0.08
                } else {
                    0.45 + 0.45 * i as f64 / (w - 1) as f64
                }
            })
            .collect();
        let expected = flatten_by_definition(&y, w, h, 4);
        let got = flatten_shading_owned(y.clone(), w, h, 4);
        assert_ne!(got.iter().filter(|v| v.is_finite()).count(), 0);
        for (k, (a, b)) in expected.iter().zip(&got).enumerate() {
            assert!(
                a.to_bits() == b.to_bits() || (a - b).abs() < 1e-12,
                "pixel {k}: {a} vs {b}"
            );
        }
        let moved = y
            .iter()
            .zip(&got)
            .filter(|(a, b)| (*a - *b).abs() > 0.01)
            .count();
        assert!(
            moved > 100,
            "the lighting was flattened ({moved} pixels moved)"
        );
        let even: Vec<f64> = (0..w * h)
            .map(|k| if k % 7 == 0 { 0.1 } else { 0.8 })
            .collect();
        let at = even.as_ptr();
        let back = flatten_shading_owned(even.clone(), w, h, 4);
        assert_eq!(back, even);
        let back = flatten_shading_owned(even, w, h, 4);
        assert_eq!(back.as_ptr(), at, "given back, not copied");
    }

    /// The first round's test for even light samples every eighth row first; light that
    /// varies only between those rows is still found (and flattened as defined).
    #[test]
    fn uneven_light_between_the_sampled_rows_is_flattened() {
        let (w, h) = (40, 30);
        // Clay 0.8, a dark band (rows 3–5) and a bright one (11–13) of as many clay pixels:
        // the clay's mean is 0.8, and with r = 1 the windows of rows 0, 8, 16 and 24 hold
        // clay of 0.8 only, so the sampled rows alone look evenly lit.
        let y: Vec<f64> = (0..w * h)
            .map(|k| {
                let (i, j) = (k % w, k / w);
                if i % 5 < 2 && j % 5 < 2 {
                    0.08
                } else if (3..=5).contains(&j) {
                    0.6
                } else if (11..=13).contains(&j) {
                    1.0
                } else {
                    0.8
                }
            })
            .collect();
        let expected = flatten_by_definition(&y, w, h, 1);
        let got = flatten_shading_owned(y.clone(), w, h, 1);
        for (k, (a, b)) in expected.iter().zip(&got).enumerate() {
            assert!(
                a.to_bits() == b.to_bits() || (a - b).abs() < 1e-12,
                "pixel {k}: {a} vs {b}"
            );
        }
        let moved = |rows: std::ops::RangeInclusive<usize>| {
            rows.flat_map(|j| (0..w).map(move |i| j * w + i))
                .filter(|&k| (y[k] - got[k]).abs() > 0.01)
                .count()
        };
        assert!(moved(4..=4) > 0 && moved(12..=12) > 0);
        assert_eq!(moved(0..=0) + moved(8..=8) + moved(24..=24), 0);
    }

    /// The bin without libm is `round(255·Y)` clamped, halves and the ends included.
    #[test]
    fn bins_round_half_away_and_clamp() {
        let by_definition = |v: f64| ((v * 255.0).round().max(0.0) as usize).min(255);
        let mut vs = vec![
            0.0,
            -0.0,
            -1.0,
            1.0,
            2.0,
            1e300,
            -1e300,
            0.5 / 255.0,
            254.5 / 255.0,
        ];
        vs.extend((0..=600).map(|k| k as f64 / 510.0));
        vs.extend((0..=600).map(|k| (k as f64 / 510.0).next_up()));
        vs.extend((1..=600).map(|k| (k as f64 / 510.0).next_down()));
        vs.extend((0..1000).map(|k| (k as f64 * 0.618_033_988_7).fract() * 1.2 - 0.1));
        for v in vs {
            assert_eq!(bin(v), by_definition(v), "{v}");
        }
    }

    /// The histogram counted by the rounds is that of the image they give back.
    #[test]
    fn flattening_counts_the_histogram_of_its_output() {
        let (w, h) = (61, 37);
        let y: Vec<f64> = (0..w * h)
            .map(|k| {
                let (i, j) = (k % w, k / w);
                if i + j < 5 {
                    f64::NAN
                } else if (i / 6 + j / 4) % 3 == 0 && i % 6 < 3 {
                    0.1
                } else {
                    0.4 + 0.5 * i as f64 / w as f64
                }
            })
            .collect();
        let (flat, hist) = flatten_counted(y.clone(), w, h, 5);
        assert_ne!(flat, y, "lighting flattened");
        assert_eq!(hist, field_histogram(&flat));
        let even = vec![0.7; w * h];
        let (back, hist) = flatten_counted(even.clone(), w, h, 5);
        assert_eq!((back, hist), (even.clone(), field_histogram(&even)));
    }

    #[test]
    fn flattening_leaves_uniform_clay_and_solid_paint_alone() {
        // Uniform clay with a solid painted block wider than the window: B = c everywhere.
        let (w, h) = (64, 32);
        let y: Vec<f64> = (0..w * h)
            .map(|k| if (k % w) < 40 { 0.2 } else { 0.8 })
            .collect();
        let flat = flatten_shading(&y, w, h, 4);
        for (a, b) in y.iter().zip(&flat) {
            assert!((a - b).abs() < 1e-12, "{a} → {b}");
        }
    }
}
