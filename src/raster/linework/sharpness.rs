//! Which traced loops are paint: paint has a sharp edge, while a stain, a shadow or a worn
//! patch of the glaze fades into the clay over millimetres. Each loop's edge is sampled
//! across: at the middle of every segment, the contour field `f = t − Y` a distance
//! [`ACROSS_PX`] either side along the normal, and the segment is sharp when the two differ
//! by at least [`SHARP_SHARE`] of the ink's contrast (the Otsu classes' mean difference).
//! A loop whose sharp share of length is below [`MIN_SHARP_LENGTH`] is no paint. Only the
//! parts of a loop over opaque pixels count (past the outline the field is extended flat);
//! a loop with none there is kept.

/// How far either side of the edge the field is read, pixels.
pub const ACROSS_PX: f64 = 1.5;

/// A segment is sharp when the field across it changes by this share of the ink's contrast.
pub const SHARP_SHARE: f64 = 0.3;

/// A loop is paint when at least this share of its length (over opaque pixels) is sharp.
pub const MIN_SHARP_LENGTH: f64 = 0.5;

/// The share of `grid_loop`'s length over opaque pixels where its edge is sharp (see the
/// module docs), `None` when none of it is over opaque pixels. `field` is `fw × fh`, the
/// raster's pixel `(i, j)` at `(i + pad, j + pad)`; `opaque(i, j)` tells the raster's pixels.
pub fn sharp_share(
    grid_loop: &[glam::DVec2],
    field: &[f64],
    (fw, fh, pad): (usize, usize, usize),
    contrast: f64,
    opaque: &dyn Fn(i64, i64) -> bool,
) -> Option<f64> {
    let at = |x: f64, y: f64| {
        let x = x.clamp(0.0, (fw - 1) as f64);
        let y = y.clamp(0.0, (fh - 1) as f64);
        let (i, j) = (x.floor() as usize, y.floor() as usize);
        let (i1, j1) = ((i + 1).min(fw - 1), (j + 1).min(fh - 1));
        let (fx, fy) = (x - i as f64, y - j as f64);
        let row = |j: usize| field[j * fw + i] + fx * (field[j * fw + i1] - field[j * fw + i]);
        row(j) + fy * (row(j1) - row(j))
    };
    let (mut inside, mut sharp) = (0.0, 0.0);
    let n = grid_loop.len();
    for k in 0..n {
        let (a, b) = (grid_loop[k], grid_loop[(k + 1) % n]);
        let len = a.distance(b);
        if len <= 0.0 {
            continue;
        }
        let m = 0.5 * (a + b);
        let (pi, pj) = (
            m.x.round() as i64 - pad as i64,
            m.y.round() as i64 - pad as i64,
        );
        if !opaque(pi, pj) {
            continue;
        }
        let normal = glam::DVec2::new(b.y - a.y, a.x - b.x) / len * ACROSS_PX;
        let d = (at(m.x + normal.x, m.y + normal.y) - at(m.x - normal.x, m.y - normal.y)).abs();
        inside += len;
        if d >= SHARP_SHARE * contrast {
            sharp += len;
        }
    }
    (inside > 0.0).then(|| sharp / inside)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    /// A square loop of side 10 round (20, 20) on a 40 × 40 field.
    fn square() -> Vec<DVec2> {
        let mut l = Vec::new();
        for k in 0..10 {
            l.push(DVec2::new(15.0 + k as f64, 15.0));
        }
        for k in 0..10 {
            l.push(DVec2::new(25.0, 15.0 + k as f64));
        }
        for k in 0..10 {
            l.push(DVec2::new(25.0 - k as f64, 25.0));
        }
        for k in 0..10 {
            l.push(DVec2::new(15.0, 25.0 - k as f64));
        }
        l
    }

    #[test]
    fn a_painted_edge_is_sharp_and_a_stain_is_not() {
        let w = 40;
        // Paint: f steps from −0.25 to +0.25 at the square's edge. A stain: f rises by
        // 0.01 a pixel, crossing 0 there.
        let paint: Vec<f64> = (0..w * w)
            .map(|k| {
                let (x, y) = ((k % w) as f64, (k / w) as f64);
                let inside = (15.0..=25.0).contains(&x) && (15.0..=25.0).contains(&y);
                if inside { 0.25 } else { -0.25 }
            })
            .collect();
        let stain: Vec<f64> = (0..w * w)
            .map(|k| {
                let (x, y) = ((k % w) as f64 - 20.0, (k / w) as f64 - 20.0);
                0.05 - 0.01 * x.abs().max(y.abs())
            })
            .collect();
        let all = |_: i64, _: i64| true;
        let s = sharp_share(&square(), &paint, (w, w, 0), 0.5, &all).expect("inside");
        assert!(s > 0.9, "{s}");
        let s = sharp_share(&square(), &stain, (w, w, 0), 0.5, &all).expect("inside");
        assert_eq!(s, 0.0);
        // Over no opaque pixel: not judged. Over the left half only: that half's share.
        assert_eq!(
            sharp_share(&square(), &paint, (w, w, 0), 0.5, &|_, _| false),
            None
        );
        let left = |i: i64, _: i64| i < 20;
        let s = sharp_share(&square(), &paint, (w, w, 0), 0.5, &left).expect("inside");
        assert!(s > 0.9, "{s}");
    }
}
