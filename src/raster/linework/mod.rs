//! Stage 12: line art. The baked decoration of a fragment traced into closed, filled outlines
//! of its painted regions (ink on clay).
//!
//! 1. **Luminance** `Y = 0.2126 R + 0.7152 G + 0.0722 B` of every opaque pixel, in `0..1`
//!    (on the stored sRGB values: a bilinear blend of two colours blends their `Y` linearly,
//!    which is what makes the edges below sub-pixel accurate).
//!    With an automatic threshold the luminance is first **flattened** against the clay's
//!    local brightness ([`flatten_shading`]): scans bake their lighting into the texture,
//!    and one threshold would take a whole shaded side of the pot for ink.
//! 2. **Ink threshold** `t`: given, or Otsu's (the split of the 256-bin histogram that
//!    maximises the between-class variance `w₀ w₁ (μ₁ − μ₀)²`, taken in the middle of the
//!    plateau of maxima, so two clean modes are split half way). Ink is the darker class. A
//!    fragment whose two classes differ by less than `min_contrast` in mean luminance is plain
//!    (no ink, no paths) unless the threshold is given.
//! 3. **Contours**: marching squares on the field `f = t − Y` sampled at pixel centres, with
//!    crossings interpolated linearly along cell edges (sub-pixel edges), ambiguous cells
//!    resolved by the cell's mean, every segment oriented with ink on the same side, so loops
//!    come out as outer boundaries of one orientation and holes (clay inside ink) of the
//!    other. Transparent pixels next to opaque ones take their neighbours' mean for
//!    [`EXTEND_PX`] rings, so ink touching the fragment's outline runs past it and is cut
//!    exactly by the outline (the SVG clips the layer by the exact outline path).
//! 4. **Smoothing** by one pass of the `(¼, ½, ¼)` filter (moves a vertex by at most half
//!    a pixel, removes the stair steps of hard-edged rasters), then **simplification** by
//!    Ramer–Douglas–Peucker to `tol`, and loops enclosing less than `min_area` dropped
//!    (speckle).
//!
//! Why hand-rolled and not `vtracer`: vtracer traces pixel boundaries (edges on the pixel
//! grid, half a pixel off at best) and brings `image 0.23` and `clap 2` as second copies of
//! crates potroll already has in newer versions; marching squares on the anti-aliased
//! luminance gives sub-pixel edges in about 300 lines with no dependency.

pub mod colour;
mod contours;
pub mod score;
mod sharpness;
mod simplify;
mod threshold;

use crate::raster::bake::Baked;
use contours::{contours, ink_field_into};
use glam::DVec2;
use rayon::prelude::*;
use simplify::smooth_closed;
pub use simplify::{segment_distance, signed_area, simplify_closed};
use threshold::{Lanes, add_histograms, field_histogram, flatten_into, threshold_of_histogram};
pub use threshold::{flatten_radius, flatten_shading, flatten_shading_owned, ink_threshold, otsu};

/// Rings of transparent pixels that take the value of their opaque neighbours (see the
/// module docs): enough to carry ink across the outline's anti-aliased half pixel.
pub const EXTEND_PX: usize = 2;

/// Pixels with alpha below this are transparent (outside the fragment).
const OPAQUE_ALPHA: u8 = 128;

/// How to trace one fragment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceParams {
    /// Ink is luminance below this (0..1); `None` = Otsu's threshold of the fragment.
    pub threshold: Option<f64>,
    /// With an automatic threshold, the two classes' mean luminances must differ by at least
    /// this (0..1) for the fragment to count as decorated.
    pub min_contrast: f64,
    /// Simplification tolerance, model units.
    pub tol: f64,
    /// Loops enclosing less than this area (model units²) are dropped.
    pub min_area: f64,
    /// Ink is the lighter class (white slip or paint on dark clay), not the darker.
    pub light: bool,
}

/// The line art of one fragment.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Linework {
    /// The luminance threshold used (0..1); `None` when the fragment is plain.
    pub threshold: Option<f64>,
    /// Closed loops (last point not repeated), plane coordinates (model units, before layout),
    /// ink on the left: outer boundaries counter-clockwise, holes clockwise. Fill even-odd.
    /// The principal ink: filled solid.
    pub loops: Vec<Vec<DVec2>>,
    /// The principal ink's colour name and mean sRGB colour ([`colour::colour_name`]);
    /// `None` with a given threshold or when nothing is ink.
    pub ink: Option<(String, [u8; 3])>,
    /// Inks of other colours ([`colour`]), drawn as outlines.
    pub colours: Vec<ColourInk>,
}

/// Ink of one colour besides the principal.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourInk {
    /// Its colour's name ([`colour::colour_name`]).
    pub name: String,
    /// Its mean sRGB colour.
    pub rgb: [u8; 3],
    /// Its loops, as [`Linework::loops`].
    pub loops: Vec<Vec<DVec2>>,
}

/// Luminance (0..1) of an sRGB colour, Rec. 709 weights.
pub fn luminance(rgb: [u8; 3]) -> f64 {
    crate::util::luma::luma_of_bytes(rgb) / 255.0
}

/// The 256-bin luminance histogram of the opaque pixels of `baked` (bin `round(255·Y)`).
pub fn histogram(baked: &Baked) -> [u64; 256] {
    field_histogram(&luminance_field(baked))
}

/// The luminance of every pixel of `baked` (row-major), NaN where it is transparent.
pub fn luminance_field(baked: &Baked) -> Vec<f64> {
    let mut y = Vec::new();
    let n = luminance_into(baked, &mut y);
    y.truncate(n);
    y
}

/// [`luminance_field`] into `y[..n]` (`y` grown when shorter, never shrunk), `n` the pixel
/// count, which is returned.
fn luminance_into(baked: &Baked, y: &mut Vec<f64>) -> usize {
    let n = baked.rgba.len() / 4;
    grow(y, n, 0.0);
    y[..n]
        .par_iter_mut()
        .zip(baked.rgba.par_chunks_exact(4))
        .for_each(|(o, p)| {
            *o = if p[3] >= OPAQUE_ALPHA {
                luminance([p[0], p[1], p[2]])
            } else {
                f64::NAN
            }
        });
    n
}

/// [`luminance_into`] and the histogram of the luminance ([`field_histogram`]), counted in
/// the same pass.
fn luminance_counted(baked: &Baked, y: &mut Vec<f64>) -> (usize, [u64; 256]) {
    // Pixels per parallel block.
    const BLOCK: usize = 1 << 14;
    let n = baked.rgba.len() / 4;
    grow(y, n, 0.0);
    let hist = y[..n]
        .par_chunks_mut(BLOCK)
        .zip(baked.rgba.par_chunks(4 * BLOCK))
        .fold(Lanes::new, |mut lanes, (out, rgba)| {
            for (k, (o, p)) in out.iter_mut().zip(rgba.chunks_exact(4)).enumerate() {
                *o = if p[3] >= OPAQUE_ALPHA {
                    let v = luminance([p[0], p[1], p[2]]);
                    lanes.count(k, v);
                    v
                } else {
                    f64::NAN
                };
            }
            lanes
        })
        .map(|lanes| lanes.total())
        .reduce(|| [0u64; 256], add_histograms);
    (n, hist)
}

/// `v` at least `n` long: replaced by `n` times `fill` when shorter (a fresh buffer: of
/// zeros, that is pages the kernel hands out cleared, not a pass writing them), otherwise
/// left as it is (the caller overwrites what it reads). Returns whether it was replaced.
fn grow<T: Clone>(v: &mut Vec<T>, n: usize, fill: T) -> bool {
    let fresh = v.len() < n;
    if fresh {
        *v = vec![fill; n];
    }
    fresh
}

/// Working buffers of [`trace_with`], reused from one raster to the next: every one is
/// written before it is read, so what a buffer held before does not matter. Fresh memory is
/// costly (each new page is a fault that clears it), and a trace needs about 28 bytes per
/// pixel: reusing one set over several rasters saves all but the largest raster's pages.
/// The contour field has no buffer of its own: it is made once the flattening is done, in
/// the summed-area table's (`FlattenBuffers::sum`).
#[derive(Debug, Default)]
pub struct Scratch {
    /// The luminance (8 B/px).
    lum: Vec<f64>,
    /// The flattening's; its `sum` also holds the contour field ((w+2E)(h+2E) values, each
    /// an f32 widened) after the flattening.
    flatten: FlattenBuffers,
}

/// Working buffers of the shading flattening ([`flatten_into`]).
#[derive(Debug, Default)]
struct FlattenBuffers {
    /// The flattened luminance (8 B/px).
    flat: Vec<f64>,
    /// The summed-area tables ((w+1)(h+1) each, 12 B/px together).
    sum: Vec<f64>,
    cnt: Vec<u32>,
}

/// A few [`Scratch`] sets shared by parallel traces ([`ScratchPool::with`]): a trace takes
/// one (or a new one when none is free) and gives it back when done.
#[derive(Debug, Default)]
pub struct ScratchPool(std::sync::Mutex<Vec<Scratch>>);

impl ScratchPool {
    /// `f` run with a free scratch set of the pool.
    pub fn with<R>(&self, f: impl FnOnce(&mut Scratch) -> R) -> R {
        // A poisoned lock (a panic elsewhere) only costs the reuse.
        let mut scratch = self
            .0
            .lock()
            .ok()
            .and_then(|mut free| free.pop())
            .unwrap_or_default();
        let r = f(&mut scratch);
        if let Ok(mut free) = self.0.lock() {
            free.push(scratch);
        }
        r
    }
}

/// Traces the ink of `baked` into closed loops (see the module docs).
pub fn trace(baked: &Baked, params: &TraceParams) -> Linework {
    trace_with(baked, params, &mut Scratch::default())
}

/// [`trace`] in the working buffers of `scratch` (the same loops whatever they held).
pub fn trace_with(baked: &Baked, params: &TraceParams, scratch: &mut Scratch) -> Linework {
    let (w, h) = (baked.width as usize, baked.height as usize);
    let Scratch { lum, flatten } = scratch;
    // The contour field goes into the summed-area table's buffer (free once the flattening
    // is done), grown first to the larger of the two: no second buffer of about that size.
    if w > 0 && h > 0 {
        grow(
            &mut flatten.sum,
            (w + 2 * EXTEND_PX) * (h + 2 * EXTEND_PX),
            0.0,
        );
    }
    // An automatic threshold works on the shading-flattened luminance (its histogram
    // counted as the luminance is made); a given one on the luminance as baked.
    let (n, flattened, split) = match params.threshold {
        Some(t) => {
            let n = luminance_into(baked, lum);
            if params.light {
                // Ink is luminance above `t`.
                for v in &mut lum[..n] {
                    *v = 1.0 - *v;
                }
                (n, false, Some((1.0 - t, None)))
            } else {
                (n, false, Some((t, None)))
            }
        }
        None => {
            let (n, y_hist) = if params.light {
                let n = luminance_into(baked, lum);
                reciprocal(&mut lum[..n]);
                (n, field_histogram(&lum[..n]))
            } else {
                luminance_counted(baked, lum)
            };
            let (flattened, hist) = if n == w * h {
                flatten_into(&lum[..n], y_hist, w, h, flatten_radius(w, h), flatten)
            } else {
                (false, y_hist)
            };
            (n, flattened, threshold_of_histogram(&hist, params))
        }
    };
    let Some((threshold, contrast)) = split else {
        return Linework::default();
    };
    if w == 0 || h == 0 || baked.rgba.len() != w * h * 4 {
        return Linework {
            threshold: Some(threshold),
            ..Linework::default()
        };
    }
    let y = if flattened {
        &flatten.flat[..n]
    } else {
        &lum[..n]
    };
    let field = ink_field_into(y, w, h, threshold, &mut flatten.sum);
    let m = EXTEND_PX as f64;
    let px = baked.px_size;
    let to_plane = |g: DVec2| {
        DVec2::new(
            baked.top_left.x + (g.x - m + 0.5) * px,
            baked.top_left.y - (g.y - m + 0.5) * px,
        )
    };
    let opaque = |i: i64, j: i64| {
        i >= 0
            && j >= 0
            && (i as usize) < w
            && (j as usize) < h
            && baked.rgba[(j as usize * w + i as usize) * 4 + 3] >= OPAQUE_ALPHA
    };
    let dims = (w + 2 * EXTEND_PX, h + 2 * EXTEND_PX, EXTEND_PX);
    // The loops of a field (contours, the sharpness test when the ink's contrast in the
    // field's units is known, smoothing, simplification, the speckle floor).
    let loops_of = |field: &[f64], contrast: Option<f64>| -> Vec<Vec<DVec2>> {
        contours(field, dims.0, dims.1)
            .into_iter()
            .filter(|l| {
                contrast.is_none_or(|c| {
                    sharpness::sharp_share(l, field, dims, c, &opaque)
                        .is_none_or(|s| s >= sharpness::MIN_SHARP_LENGTH)
                })
            })
            .map(|l| {
                // The grid's y runs down: reversed, ink is on the left in the plane.
                let plane: Vec<DVec2> = l.into_iter().rev().map(to_plane).collect();
                simplify_closed(&smooth_closed(&plane), params.tol)
            })
            .filter(|l| l.len() >= 3 && signed_area(l).abs() >= params.min_area)
            .collect()
    };
    let Some(contrast) = contrast else {
        return Linework {
            threshold: Some(threshold),
            loops: loops_of(field, None),
            ..Linework::default()
        };
    };
    let split = colour::split(baked, field, contrast);
    let (loops, ink) = match (&split.principal, split.principal_colour) {
        (Some(principal), colour) => (loops_of(principal, Some(1.0)), colour),
        (None, _) => (
            loops_of(field, Some(contrast)),
            colour::ink_colour(baked, field),
        ),
    };
    let colours = split
        .colours
        .iter()
        .map(|c| ColourInk {
            name: c.name.clone(),
            rgb: c.rgb,
            loops: loops_of(&c.field, Some(1.0)),
        })
        .filter(|c| !c.loops.is_empty())
        .collect();
    Linework {
        threshold: Some(threshold),
        loops,
        ink,
        colours,
    }
}

/// For light ink: `q / max(Y, q)` for every luminance `Y` (NaN stays NaN), `q` the 1 %
/// quantile of the luminance (at least 1/255). A scan's luminance is the paint's times the
/// light; so is its reciprocal, with the light clay dark and the dark clay light, so that
/// the flattening and the darker-class rule apply to it unchanged (`1 − Y` would not be a
/// product of the two). `q` spreads the values over 0..1.
fn reciprocal(y: &mut [f64]) {
    let hist = field_histogram(y);
    let total: u64 = hist.iter().sum();
    let mut seen = 0;
    let mut q = 1.0 / 255.0;
    for (bin, &count) in hist.iter().enumerate() {
        seen += count;
        if seen * 100 >= total {
            q = (bin as f64 / 255.0).max(q);
            break;
        }
    }
    for v in y.iter_mut().filter(|v| v.is_finite()) {
        *v = q / v.max(q);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// A baked raster from a colour function of the pixel centre (plane coordinates).
    pub(super) fn raster(
        w: u32,
        h: u32,
        px: f64,
        colour: impl Fn(DVec2) -> Option<[u8; 3]>,
    ) -> Baked {
        let mut b = Baked {
            width: w,
            height: h,
            rgba: Vec::new(),
            top_left: DVec2::new(0.0, h as f64 * px),
            px_size: px,
        };
        for row in 0..h {
            for col in 0..w {
                let c = colour(b.pixel_centre(col, row));
                b.rgba.extend(match c {
                    Some(c) => [c[0], c[1], c[2], 255],
                    None => [0; 4],
                });
            }
        }
        b
    }

    pub(super) fn params() -> TraceParams {
        TraceParams {
            threshold: None,
            min_contrast: 0.15,
            tol: 0.01,
            min_area: 0.0,
            light: false,
        }
    }

    pub(super) const CLAY: [u8; 3] = [214, 172, 128];
    pub(super) const INK: [u8; 3] = [58, 32, 22];

    #[test]
    fn disc_with_a_hole_traces_sub_pixel_and_holes_are_holes() {
        // An ink ring 2 < r < 4 (model units) centred in a 10 × 10 area at 0.25 px, with
        // anti-aliased edges (coverage by 4 × 4 supersampling).
        let c = DVec2::splat(5.0);
        let px = 0.25;
        let b = raster(40, 40, px, |p| {
            let mut ink = 0.0;
            for a in 0..4 {
                for k in 0..4 {
                    let q = p + DVec2::new((a as f64 - 1.5) / 4.0, (k as f64 - 1.5) / 4.0) * px;
                    let r = q.distance(c);
                    ink += f64::from(u8::from(r > 2.0 && r < 4.0)) / 16.0;
                }
            }
            let mix = |i: usize| (ink * INK[i] as f64 + (1.0 - ink) * CLAY[i] as f64).round();
            Some([mix(0) as u8, mix(1) as u8, mix(2) as u8])
        });
        let lw = trace(&b, &params());
        assert_eq!(lw.loops.len(), 2, "outer circle and hole");
        let mut areas: Vec<f64> = lw.loops.iter().map(|l| signed_area(l)).collect();
        areas.sort_by(f64::total_cmp);
        // The hole runs the other way round.
        assert!(areas[0] < 0.0 && areas[1] > 0.0, "{areas:?}");
        let pi = std::f64::consts::PI;
        assert!((areas[1] - pi * 16.0).abs() < 0.02 * pi * 16.0, "{areas:?}");
        assert!((-areas[0] - pi * 4.0).abs() < 0.04 * pi * 4.0, "{areas:?}");
        // Every vertex within a fifth of a pixel of a true edge.
        for l in &lw.loops {
            for p in l {
                let r = p.distance(c);
                let d = (r - 2.0).abs().min((r - 4.0).abs());
                assert!(d < 0.2 * px, "{p} is {d} off");
            }
        }
        assert!(lw.threshold.is_some());
    }

    /// One scratch set reused over rasters of other sizes, shadings and transparency (and
    /// first filled with garbage) gives every raster the loops of a fresh trace.
    #[test]
    fn reused_scratch_traces_the_same_loops() {
        let shaded = raster(200, 40, 1.0, |p| {
            let light = 1.0 - 0.55 * p.x / 200.0;
            let ink = p.distance(DVec2::new(60.0, 20.0)) < 6.0;
            let f = if ink { light / 3.0 } else { light };
            Some(CLAY.map(|c| (c as f64 * f).round() as u8))
        });
        let ring = raster(40, 40, 0.25, |p| {
            let r = p.distance(DVec2::splat(5.0));
            Some(if r > 2.0 && r < 4.0 { INK } else { CLAY })
        });
        // Ink stripes on a disc, transparent outside it (the field is extended past it).
        let disc = raster(60, 50, 0.5, |p| {
            let r = p.distance(DVec2::new(15.0, 12.5));
            (r < 11.0).then_some(if (p.x / 3.0) as i32 % 2 == 0 {
                INK
            } else {
                CLAY
            })
        });
        let given = TraceParams {
            threshold: Some(0.45),
            ..params()
        };
        let mut scratch = Scratch {
            lum: vec![f64::NAN; 90_000],
            flatten: FlattenBuffers {
                flat: vec![-3.0; 70_000],
                sum: vec![1e9; 50_000],
                cnt: vec![7; 50_000],
            },
        };
        for (b, p) in [
            (&shaded, params()),
            (&ring, params()),
            (&disc, params()),
            (&shaded, given),
            (&disc, given),
            (&ring, params()),
            (&shaded, params()),
        ] {
            let fresh = trace(b, &p);
            assert!(!fresh.loops.is_empty());
            assert_eq!(trace_with(b, &p, &mut scratch), fresh);
        }
        // The luminance's histogram counted as it is made is the one counted after.
        for b in [&shaded, &ring, &disc] {
            let (n, hist) = luminance_counted(b, &mut scratch.lum);
            let bits = |y: &[f64]| y.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&scratch.lum[..n]), bits(&luminance_field(b)));
            assert_eq!(hist, histogram(b));
        }
        // A pool hands out distinct sets to traces running at once and keeps them.
        let pool = ScratchPool::default();
        pool.with(|a| {
            a.lum.push(1.0);
            pool.with(|b| assert!(b.lum.is_empty()));
        });
        assert_eq!(pool.0.lock().map(|v| v.len()).ok(), Some(2));
        pool.with(|s| assert!(s.lum.len() <= 1));
    }

    #[test]
    fn plain_fragment_gives_no_paths_and_given_threshold_overrides() {
        let b = raster(20, 10, 1.0, |_| Some(CLAY));
        assert_eq!(trace(&b, &params()), Linework::default());
        // Faint noise on clay: Otsu splits it, but the classes are too close to be ink.
        let b = raster(20, 10, 1.0, |p| {
            let d = ((p.x * 7.1 + p.y * 3.3).sin() * 6.0) as i32;
            Some(CLAY.map(|c| (c as i32 + d) as u8))
        });
        assert!(otsu(&histogram(&b)).is_some());
        assert_eq!(trace(&b, &params()).loops.len(), 0);
        // Half ink, half clay: Otsu picks a threshold between the two.
        let b = raster(20, 10, 1.0, |p| Some(if p.x < 10.0 { INK } else { CLAY }));
        let auto = trace(&b, &params());
        let t = auto.threshold.expect("decorated");
        assert!(t > luminance(INK) && t < luminance(CLAY), "{t}");
        assert_eq!(auto.loops.len(), 1);
        // Ink is the left half: x of every vertex within half a pixel of 0..10 (the
        // outer boundary lies on the padding, half a pixel beyond the last centre).
        let xs: Vec<f64> = auto.loops[0].iter().map(|p| p.x).collect();
        let max_x = xs.iter().copied().fold(f64::MIN, f64::max);
        assert!((max_x - 10.0).abs() < 0.51, "{max_x}");
        // A threshold below both colours: nothing is ink. Above both: everything is.
        let none = trace(
            &b,
            &TraceParams {
                threshold: Some(0.05),
                ..params()
            },
        );
        assert_eq!((none.threshold, none.loops.len()), (Some(0.05), 0));
        let all = trace(
            &b,
            &TraceParams {
                threshold: Some(0.95),
                ..params()
            },
        );
        assert_eq!(all.loops.len(), 1);
        let a = signed_area(&all.loops[0]);
        assert!(a > 200.0, "the whole 20 × 10 raster: {a}");
    }

    #[test]
    fn ink_at_the_outline_runs_past_it() {
        // Ink fills the left half of a disc; outside the disc is transparent.
        let c = DVec2::splat(5.0);
        let b = raster(40, 40, 0.25, |p| {
            (p.distance(c) <= 4.0).then_some(if p.x < 5.0 { INK } else { CLAY })
        });
        let lw = trace(&b, &params());
        assert_eq!(lw.loops.len(), 1);
        // The ink loop reaches beyond the disc's edge on the left (to be clipped there).
        let min_x = lw.loops[0].iter().map(|p| p.x).fold(f64::MAX, f64::min);
        assert!(min_x < 1.0 - 0.25, "{min_x}");
        // And its right edge is the painted one at x = 5.
        let near_cut = lw.loops[0]
            .iter()
            .filter(|p| p.distance(c) < 3.0 && p.x > 4.0)
            .all(|p| (p.x - 5.0).abs() < 0.15);
        assert!(near_cut);
    }

    /// Black, red and pale green paint on clay: the black filled, the red (darker than the
    /// threshold) and the green (lighter) found as colours of their own, each where it is
    /// painted; one colour with grain gives no second; light ink on dark clay with `light`.
    #[test]
    fn colours_are_told_apart_and_light_ink_is_traced() {
        const RED: [u8; 3] = [170, 50, 36];
        const GREEN: [u8; 3] = [150, 205, 150];
        // Grain of ±10 levels from a hash of the position.
        let noisy = |c: [u8; 3], p: DVec2| {
            let g = (((p.x * 12.9898 + p.y * 78.233).sin() * 43758.5453).fract() * 10.0) as i32;
            c.map(|v| (i32::from(v) + g).clamp(0, 255) as u8)
        };
        // 80 × 40 units at 0.2: a black stripe 10 wide, a red disc r = 5, a green square 10.
        let b = raster(400, 200, 0.2, |p| {
            let c = if (5.0..15.0).contains(&p.x) {
                INK
            } else if p.distance(DVec2::new(35.0, 20.0)) < 5.0 {
                RED
            } else if (55.0..65.0).contains(&p.x) && (15.0..25.0).contains(&p.y) {
                GREEN
            } else {
                CLAY
            };
            Some(noisy(c, p))
        });
        let lw = trace(&b, &params());
        assert_eq!(lw.ink.as_ref().map(|i| i.0.as_str()), Some("black"));
        let area = |loops: &[Vec<DVec2>]| loops.iter().map(|l| signed_area(l)).sum::<f64>();
        // The stripe runs past the raster's top and bottom (by the extension rings).
        assert!(
            (area(&lw.loops) - 400.0).abs() < 16.0,
            "{}",
            area(&lw.loops)
        );
        let names: Vec<&str> = lw.colours.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["red", "green"], "{:?}", lw.colours);
        let pi = std::f64::consts::PI;
        assert!((area(&lw.colours[0].loops) - 25.0 * pi).abs() < 4.0);
        assert!((area(&lw.colours[1].loops) - 100.0).abs() < 4.0);
        // Black paint only, with the same grain: no colour split.
        let mono = raster(400, 200, 0.2, |p| {
            Some(noisy(
                if (5.0..15.0).contains(&p.x) {
                    INK
                } else {
                    CLAY
                },
                p,
            ))
        });
        let lw = trace(&mono, &params());
        assert!(lw.colours.is_empty(), "{:?}", lw.colours);
        assert!((area(&lw.loops) - 400.0).abs() < 16.0);
        // White slip dots on dark clay, lit from one side: with `light` the dots are the
        // ink; without, the clay round them is.
        let slip = raster(400, 200, 0.2, |p| {
            let light = 1.0 - 0.5 * p.x / 80.0;
            let dot = (0..4).any(|k| p.distance(DVec2::new(10.0 + 20.0 * k as f64, 20.0)) < 4.0);
            let c: [u8; 3] = if dot { [236, 226, 204] } else { [96, 60, 44] };
            Some(c.map(|v| (f64::from(v) * light).round() as u8))
        });
        let light = trace(
            &slip,
            &TraceParams {
                light: true,
                ..params()
            },
        );
        assert_eq!(light.loops.len(), 4, "{:?}", light.loops.len());
        assert!(
            (area(&light.loops) - 4.0 * 16.0 * pi).abs() < 8.0,
            "{}",
            area(&light.loops)
        );
        let dark = trace(&slip, &params());
        assert!(area(&dark.loops) > 2000.0, "{}", area(&dark.loops));
    }

    /// Points in a uniform hash grid, for "is there one within r of p" queries.
    struct PointSet {
        cell: f64,
        cells: HashMap<(i64, i64), Vec<DVec2>>,
    }

    impl PointSet {
        fn new(cell: f64, pts: impl IntoIterator<Item = DVec2>) -> PointSet {
            let mut cells: HashMap<(i64, i64), Vec<DVec2>> = HashMap::new();
            for p in pts {
                let key = ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
                cells.entry(key).or_default().push(p);
            }
            PointSet { cell, cells }
        }

        /// Distance from `p` to the nearest point within one cell of it (∞ when none).
        fn nearest(&self, p: DVec2) -> f64 {
            let (cx, cy) = (
                (p.x / self.cell).floor() as i64,
                (p.y / self.cell).floor() as i64,
            );
            let mut best = f64::INFINITY;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for q in self.cells.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                        best = best.min(p.distance(*q));
                    }
                }
            }
            best
        }
    }

    /// Traces the band of sample `kind` between the cuts `lo..hi` (mm; an exact frustum of the
    /// sample) baked at `px` mm per pixel, and checks it against the painter's true edges:
    /// every path point away from the outline is within `tol_mm` of a true edge, and every
    /// true edge away from the outline has a path point within `tol_mm`. Returns the largest
    /// distances found both ways.
    fn check_against_paint(
        kind: crate::mesh::synth::SampleKind,
        lo: f64,
        hi: f64,
        px: f64,
        tol_mm: f64,
    ) -> (f64, f64) {
        use crate::mesh::synth::{CLAY, band_painter, revolve, sample_spec};
        let (spec, bands, borders) = sample_spec(kind);
        let paint = band_painter(bands, borders);
        let mesh = revolve(&spec, &paint);
        let wall = crate::segment::planes::select_side(&mesh, crate::params::Side::Outer, 10.0);
        let pieces = crate::segment::planes::cut_by_planes(&wall, &[lo, hi]);
        let frustum =
            crate::develop::frustum::fit(&pieces[1], lo, hi, crate::params::FitKind::Lsq, false)
                .expect("frustum");
        let fragment = crate::develop::unroll::unroll(0, &pieces[1], &frustum, 0.0, false);
        let baked = crate::raster::bake::bake(&fragment, px);
        let lw = trace(
            &baked,
            &TraceParams {
                threshold: None,
                min_contrast: 0.15,
                tol: 0.1,
                min_area: 4.0 * px * px,
                light: false,
            },
        );
        assert!(lw.threshold.is_some() && !lw.loops.is_empty(), "{kind:?}");
        // The true surface radius at height h (the profile is one straight span here).
        let radius = |h: f64| {
            let (a, b) = (spec.profile[0], spec.profile[spec.profile.len() - 1]);
            a.y + (b.y - a.y) * (h - a.x) / (b.x - a.x)
        };
        // True edges: midpoints of neighbouring samples of the painter, 0.04 mm apart on
        // the surface, that differ in ink, developed onto the frustum.
        let step = 0.04;
        let r_max = radius(lo).max(radius(hi));
        let n_phi = (std::f64::consts::TAU * r_max / step).ceil() as usize;
        let n_h = ((hi - lo) / step).ceil() as usize;
        let ink = |phi: f64, h: f64| paint(phi, h) != CLAY;
        let mut edges = Vec::new();
        for j in 0..=n_h {
            let h = lo + (hi - lo) * j as f64 / n_h as f64;
            let h_up = lo + (hi - lo) * (j + 1) as f64 / n_h as f64;
            for i in 0..n_phi {
                let phi = std::f64::consts::TAU * (i as f64 + 0.5) / n_phi as f64;
                let phi_next = std::f64::consts::TAU * (i as f64 + 1.5) / n_phi as f64;
                let here = ink(phi, h);
                if i + 1 < n_phi && here != ink(phi_next, h) {
                    let (pm, hm) = (0.5 * (phi + phi_next), h);
                    edges.push(frustum.develop(pm, hm, radius(hm)));
                }
                if j < n_h && here != ink(phi, h_up) {
                    let hm = 0.5 * (h + h_up);
                    edges.push(frustum.develop(phi, hm, radius(hm)));
                }
            }
        }
        assert!(edges.len() > 1000, "{kind:?}: {} edge points", edges.len());
        // Path points every 0.04 mm along every loop.
        let mut path_pts = Vec::new();
        for l in &lw.loops {
            for k in 0..l.len() {
                let (a, b) = (l[k], l[(k + 1) % l.len()]);
                let n = (a.distance(b) / step).ceil().max(1.0) as usize;
                path_pts.extend((0..n).map(|s| a.lerp(b, s as f64 / n as f64)));
            }
        }
        let outline = fragment.outline;
        let away = |p: &DVec2| {
            outline.contains(*p)
                && crate::develop::outline::tests::boundary_dist(&outline, *p) > 0.6
        };
        let edge_set = PointSet::new(1.0, edges.iter().copied());
        let path_set = PointSet::new(1.0, path_pts.iter().copied());
        let mut worst_path = 0.0f64;
        for p in path_pts.iter().filter(|p| away(p)) {
            let d = edge_set.nearest(*p);
            assert!(
                d <= tol_mm,
                "{kind:?}: path point {p} is {d} mm from any painted edge"
            );
            worst_path = worst_path.max(d);
        }
        let mut worst_edge = 0.0f64;
        for e in edges.iter().filter(|p| away(p)) {
            let d = path_set.nearest(*e);
            assert!(
                d <= tol_mm,
                "{kind:?}: painted edge at {e} is {d} mm from any path"
            );
            worst_edge = worst_edge.max(d);
        }
        (worst_path, worst_edge)
    }

    #[test]
    fn paths_lie_within_half_a_millimetre_of_the_painted_edges() {
        use crate::mesh::synth::SampleKind;
        // Exact frustums: the cone's lozenge and stripe bands, the beaker's checker and
        // zigzag bands (a cylinder), at 0.1 mm per pixel (254 dpi at 1:1).
        for (kind, lo, hi) in [
            (SampleKind::Cone, 10.0, 55.0),
            (SampleKind::Cone, 66.0, 110.0),
            (SampleKind::Beaker, 5.0, 47.0),
            (SampleKind::Beaker, 55.0, 105.0),
        ] {
            let (p, e) = check_against_paint(kind, lo, hi, 0.1, 0.5);
            eprintln!("{kind:?} {lo}..{hi}: path→edge {p:.3} mm, edge→path {e:.3} mm");
        }
    }

    /// Throughput figure, not a test:
    /// `cargo test --release --lib trace_throughput -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn trace_throughput() {
        // 4000 × 2500 px of checkerboard-and-disc decoration.
        let b = raster(4000, 2500, 0.1, |p| {
            let cell = ((p.x / 7.0).floor() + (p.y / 7.0).floor()) as i64;
            let disc = (p - DVec2::new(200.0, 125.0)).length() < 60.0;
            Some(if (cell % 2 == 0) != disc { INK } else { CLAY })
        });
        let start = std::time::Instant::now();
        let lw = trace(&b, &params());
        let s = start.elapsed().as_secs_f64();
        let points: usize = lw.loops.iter().map(|l| l.len()).sum();
        eprintln!(
            "10 MP: {s:.2} s ({:.1} MP/s), {} loops, {points} points",
            10.0 / s,
            lw.loops.len()
        );
    }
}
