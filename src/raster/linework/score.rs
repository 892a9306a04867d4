//! How well traced line art matches the true ink: intersection over union of the two masks
//! at the pixel centres of the fragment's raster, edges excluded.
//!
//! The true mask is the fragment baked from an ink-mask texture (black ink on white,
//! [`crate::mesh::scanlook::mask_texture`]): a pixel is ink when it is opaque and its
//! luminance is below ½. The traced mask is the even-odd fill of the loops at the same
//! pixel centres. Pixels within `edge_px` pixels (in rows and columns) of an edge of the
//! true mask, or of the fragment's outline, are not compared: there the two differ by the
//! sub-pixel position of the edge, which [`super::trace`]'s own tests bound.

use super::{OPAQUE_ALPHA, luminance};
use crate::raster::bake::Baked;
use glam::DVec2;

/// Pixel counts of one comparison; they add up over fragments.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InkScore {
    /// Pixels ink in both masks.
    pub both: u64,
    /// Pixels ink in either.
    pub either: u64,
    /// Pixels compared (opaque, away from the edges).
    pub compared: u64,
}

impl InkScore {
    /// Intersection over union; 1 when neither mask has ink.
    pub fn iou(&self) -> f64 {
        if self.either == 0 {
            1.0
        } else {
            self.both as f64 / self.either as f64
        }
    }

    /// The counts of `self` and `other` together.
    pub fn plus(self, other: InkScore) -> InkScore {
        InkScore {
            both: self.both + other.both,
            either: self.either + other.either,
            compared: self.compared + other.compared,
        }
    }
}

/// The even-odd fill of `loops` (plane coordinates) at the pixel centres of a raster the
/// size and place of `raster`, row-major.
pub fn fill_mask(loops: &[Vec<DVec2>], raster: &Baked) -> Vec<bool> {
    let (w, h) = (raster.width as usize, raster.height as usize);
    let mut mask = vec![false; w * h];
    let mut xs = Vec::new();
    for row in 0..h {
        let y = raster.pixel_centre(0, row as u32).y;
        xs.clear();
        for l in loops {
            for k in 0..l.len() {
                let (a, b) = (l[k], l[(k + 1) % l.len()]);
                // Half-open in y, so a vertex on the row is counted once.
                if (a.y <= y) != (b.y <= y) {
                    xs.push(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            // Columns whose centre lies in [pair[0], pair[1]).
            let col = |x: f64| ((x - raster.top_left.x) / raster.px_size - 0.5).ceil();
            let lo = col(pair[0]).clamp(0.0, w as f64) as usize;
            let hi = col(pair[1]).clamp(0.0, w as f64) as usize;
            for m in &mut mask[row * w + lo..row * w + hi.max(lo)] {
                *m = true;
            }
        }
    }
    mask
}

/// The true ink of `truth` (a fragment baked from an ink mask): `Some(ink)` for every
/// opaque pixel, `None` for transparent ones.
pub fn true_mask(truth: &Baked) -> Vec<Option<bool>> {
    truth
        .rgba
        .chunks_exact(4)
        .map(|p| (p[3] >= OPAQUE_ALPHA).then(|| luminance([p[0], p[1], p[2]]) < 0.5))
        .collect()
}

/// Compares the traced `loops` with the true ink of `truth` (see the module docs).
pub fn score(loops: &[Vec<DVec2>], truth: &Baked, edge_px: usize) -> InkScore {
    score_mask(&fill_mask(loops, truth), truth, edge_px)
}

/// [`score`] of a traced mask at the pixel centres of `truth` (row-major).
pub fn score_mask(traced: &[bool], truth: &Baked, edge_px: usize) -> InkScore {
    let (w, h) = (truth.width as usize, truth.height as usize);
    let truth_mask = true_mask(truth);
    let near = left_out(&truth_mask, w, h, edge_px);
    let mut s = InkScore::default();
    for k in 0..w * h {
        let Some(t) = truth_mask[k] else { continue };
        if near[k] {
            continue;
        }
        s.compared += 1;
        s.both += u64::from(t && traced[k]);
        s.either += u64::from(t || traced[k]);
    }
    s
}

/// The pixels [`score`] leaves out of a `w × h` true mask: the `edge_px` either side of its
/// edges (see the module docs).
pub fn left_out(truth_mask: &[Option<bool>], w: usize, h: usize, edge_px: usize) -> Vec<bool> {
    if edge_px == 0 {
        return vec![false; w * h];
    }
    // Pixels next to a different one (or to a transparent one, or the raster's border).
    let at = |i: i64, j: i64| {
        if i < 0 || j < 0 || i >= w as i64 || j >= h as i64 {
            None
        } else {
            truth_mask[j as usize * w + i as usize]
        }
    };
    let mut edge = vec![false; w * h];
    for j in 0..h as i64 {
        for i in 0..w as i64 {
            let here = at(i, j);
            edge[j as usize * w + i as usize] = [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|&(di, dj)| at(i + di, j + dj) != here);
        }
    }
    dilate(&edge, w, h, edge_px - 1)
}

/// `mask` grown by `r` pixels in rows and columns (a square window), separably.
fn dilate(mask: &[bool], w: usize, h: usize, r: usize) -> Vec<bool> {
    let mut rows = vec![false; w * h];
    for j in 0..h {
        for i in 0..w {
            let (a, b) = (i.saturating_sub(r), (i + r).min(w - 1));
            rows[j * w + i] = mask[j * w + a..=j * w + b].iter().any(|&m| m);
        }
    }
    let mut out = vec![false; w * h];
    for j in 0..h {
        let (a, b) = (j.saturating_sub(r), (j + r).min(h - 1));
        for i in 0..w {
            out[j * w + i] = (a..=b).any(|jj| rows[jj * w + i]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::raster;
    use super::*;

    #[test]
    fn a_square_scores_by_its_pixels_and_edges_are_left_out() {
        // Truth: ink in 10 ≤ x < 20, 10 ≤ y < 20 of a 30 × 30 raster at 1 unit a pixel.
        let truth = raster(30, 30, 1.0, |p| {
            let ink = (10.0..20.0).contains(&p.x) && (10.0..20.0).contains(&p.y);
            Some(if ink { [0; 3] } else { [255; 3] })
        });
        let square = |a: f64, b: f64| {
            vec![vec![
                DVec2::new(a, a),
                DVec2::new(b, a),
                DVec2::new(b, b),
                DVec2::new(a, b),
            ]]
        };
        // The square traced exactly: all compared pixels agree.
        let exact = score(&square(10.0, 20.0), &truth, 0);
        assert_eq!((exact.both, exact.either, exact.compared), (100, 100, 900));
        assert_eq!(exact.iou(), 1.0);
        // Traced one pixel too small all round: 64 of 100.
        let small = score(&square(11.0, 19.0), &truth, 0);
        assert_eq!((small.both, small.either), (64, 100));
        // With the edges' pixels left out (one pixel either side of the truth's edges,
        // and the raster's border), the one-pixel error is not seen; two pixels leave out
        // a ring more.
        let lenient = score(&square(11.0, 19.0), &truth, 1);
        assert_eq!((lenient.both, lenient.either), (64, 64));
        let wider = score(&square(11.0, 19.0), &truth, 2);
        assert_eq!((wider.both, wider.either), (36, 36));
        // A hole (clockwise or not: even-odd) is no ink.
        let mut ring = square(10.0, 20.0);
        ring.extend(square(13.0, 17.0));
        let holed = score(&ring, &truth, 0);
        assert_eq!((holed.both, holed.either), (84, 100));
        // Nothing traced: IoU 0; nothing true and nothing traced: 1.
        assert_eq!(score(&[], &truth, 0).iou(), 0.0);
        let blank = raster(8, 8, 1.0, |_| Some([255; 3]));
        assert_eq!(score(&[], &blank, 0).iou(), 1.0);
    }
}
