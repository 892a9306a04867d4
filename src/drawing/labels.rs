//! Where the fragments' numbers go: beside each outline, in the free space of the sheet, never
//! on the decoration.
//!
//! A number's ink box (its text's width × the cap height) is tried at these places around
//! its fragment's outline, `clearance` mm away (sheet mm, y down):
//!
//! 1. left of the outline's leftmost point, centred on the height of the part of the outline
//!    within `clearance` of it (the point itself, or the middle of a side standing about
//!    upright);
//! 2. under the outline there, then over it: flush with the leftmost point, below (above)
//!    every part of the outline within the box's width;
//! 3. right of the rightmost point, then under and over the outline there;
//! 4. below the outline, then above it, in the middle of its width.
//!
//! A place is *free* when no outline comes nearer than `clearance` to the box (no edge
//! crosses the box grown by it, the box lies inside none, none lies inside it) and the
//! numbers placed before keep as clear. The first free place inside the bounding box of all
//! the outlines is taken (so the numbers do not make the sheet larger), else the first free
//! one, else the first. The numbers so stand at the left end of their fragments unless
//! something is in the way, where a reader looks for them.

use glam::DVec2;

/// An axis-aligned box, mm on the sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelBox {
    /// The corner of least x and y.
    pub min: DVec2,
    /// The corner of greatest x and y.
    pub max: DVec2,
}

impl LabelBox {
    /// The box of `size` centred on `centre`.
    pub fn centred(centre: DVec2, size: DVec2) -> LabelBox {
        LabelBox {
            min: centre - 0.5 * size,
            max: centre + 0.5 * size,
        }
    }

    /// The box's centre.
    pub fn centre(&self) -> DVec2 {
        0.5 * (self.min + self.max)
    }

    /// The box grown by `d` on every side.
    pub fn grown(&self, d: f64) -> LabelBox {
        LabelBox {
            min: self.min - DVec2::splat(d),
            max: self.max + DVec2::splat(d),
        }
    }

    /// Do the two boxes share any point?
    pub fn overlaps(&self, other: &LabelBox) -> bool {
        self.min.x <= other.max.x
            && other.min.x <= self.max.x
            && self.min.y <= other.max.y
            && other.min.y <= self.max.y
    }

    fn contains(&self, p: DVec2) -> bool {
        (self.min.x..=self.max.x).contains(&p.x) && (self.min.y..=self.max.y).contains(&p.y)
    }

    /// Does the segment `a`–`b` meet the box (Liang–Barsky clipping)?
    pub fn meets_segment(&self, a: DVec2, b: DVec2) -> bool {
        let d = b - a;
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-d.x, a.x - self.min.x),
            (d.x, self.max.x - a.x),
            (-d.y, a.y - self.min.y),
            (d.y, self.max.y - a.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }

    /// Does the box meet the closed polygon `poly` (an edge crosses it, it lies inside the
    /// polygon by the even-odd rule, or the polygon lies inside it)?
    pub fn meets_polygon(&self, poly: &[DVec2]) -> bool {
        let Some(&first) = poly.first() else {
            return false;
        };
        let (lo, hi) = poly
            .iter()
            .fold((first, first), |(a, b), p| (a.min(*p), b.max(*p)));
        if !self.overlaps(&LabelBox { min: lo, max: hi }) {
            return false;
        }
        if self.contains(first) || inside(poly, self.centre()) {
            return true;
        }
        let n = poly.len();
        (0..n).any(|i| self.meets_segment(poly[i], poly[(i + 1) % n]))
    }
}

/// The lowest and highest `y` of the closed polygon's boundary between `x0` and `x1` (its
/// edges clipped to that strip); `None` when no edge enters it.
fn strip_extent(poly: &[DVec2], x0: f64, x1: f64) -> Option<(f64, f64)> {
    let n = poly.len();
    let mut extent: Option<(f64, f64)> = None;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (lo, hi) = (a.x.min(b.x).max(x0), a.x.max(b.x).min(x1));
        if lo > hi {
            continue;
        }
        let y_at = |x: f64| {
            if a.x == b.x {
                (a.y, b.y)
            } else {
                let y = a.y + (x - a.x) / (b.x - a.x) * (b.y - a.y);
                (y, y)
            }
        };
        let ((p, q), (r, s)) = (y_at(lo), y_at(hi));
        let (ymin, ymax) = (p.min(q).min(r).min(s), p.max(q).max(r).max(s));
        extent = Some(extent.map_or((ymin, ymax), |(u, v)| (u.min(ymin), v.max(ymax))));
    }
    extent
}

/// Is `p` inside the closed polygon `poly` (even-odd rule)?
fn inside(poly: &[DVec2], p: DVec2) -> bool {
    let n = poly.len();
    let mut odd = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            odd = !odd;
        }
    }
    odd
}

/// The centre of the number of the fragment whose outline is `polygons[k]` (see the module
/// doc): a box of `size` (mm), `clearance` mm clear of every polygon of `polygons` and of
/// every box of `taken` (numbers placed before). `None` for an empty polygon.
pub fn place(
    polygons: &[Vec<DVec2>],
    k: usize,
    size: DVec2,
    clearance: f64,
    taken: &[LabelBox],
) -> Option<DVec2> {
    let poly = polygons.get(k).filter(|p| !p.is_empty())?;
    let (lo, hi) = poly
        .iter()
        .fold((poly[0], poly[0]), |(a, b), p| (a.min(*p), b.max(*p)));
    // The middle height of the points within the clearance of `x` (a corner, or a side
    // standing about upright); a box beside `x` is clear of the outline at any height.
    let side = |x: f64| {
        let (a, b) = poly
            .iter()
            .filter(|p| (p.x - x).abs() <= clearance)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.y), b.max(p.y))
            });
        0.5 * (a + b)
    };
    let half = 0.5 * size + DVec2::splat(clearance);
    // Under and over the outline, the box's width (and clearance) from `x0`.
    let (flush_left, flush_right) = (lo.x + 0.5 * size.x, hi.x - 0.5 * size.x);
    let under_over = |centre_x: f64| {
        strip_extent(poly, centre_x - half.x, centre_x + half.x).map_or(
            [
                DVec2::new(centre_x, hi.y + half.y),
                DVec2::new(centre_x, lo.y - half.y),
            ],
            |(top, bottom)| {
                [
                    DVec2::new(centre_x, bottom + half.y),
                    DVec2::new(centre_x, top - half.y),
                ]
            },
        )
    };
    let ([l_under, l_over], [r_under, r_over]) = (under_over(flush_left), under_over(flush_right));
    let middle = 0.5 * (lo.x + hi.x);
    let candidates = [
        DVec2::new(lo.x - half.x, side(lo.x)),
        l_under,
        l_over,
        DVec2::new(hi.x + half.x, side(hi.x)),
        r_under,
        r_over,
        DVec2::new(middle, hi.y + half.y),
        DVec2::new(middle, lo.y - half.y),
    ];
    // Free: nothing nearer than the clearance (a candidate touches its own outline at it).
    let free = |c: &DVec2| {
        let grown = LabelBox::centred(*c, size).grown(clearance * (1.0 - 1e-6));
        !polygons.iter().any(|p| grown.meets_polygon(p)) && !taken.iter().any(|t| grown.overlaps(t))
    };
    let all = polygons
        .iter()
        .flatten()
        .fold(LabelBox { min: lo, max: hi }, |b, p| LabelBox {
            min: b.min.min(*p),
            max: b.max.max(*p),
        });
    let within = |c: &DVec2| {
        let b = LabelBox::centred(*c, size);
        b.min.cmpge(all.min).all() && b.max.cmple(all.max).all()
    };
    let best = candidates.iter().copied().find(|c| free(c) && within(c));
    Some(
        best.or_else(|| candidates.iter().copied().find(free))
            .unwrap_or(candidates[0]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(min: DVec2, max: DVec2) -> Vec<DVec2> {
        vec![min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)]
    }

    #[test]
    fn boxes_meet_segments_and_polygons_exactly() {
        let b = LabelBox {
            min: DVec2::ZERO,
            max: DVec2::new(2.0, 1.0),
        };
        assert!(b.meets_segment(DVec2::new(-1.0, 0.5), DVec2::new(3.0, 0.5)));
        assert!(b.meets_segment(DVec2::new(1.0, 0.5), DVec2::new(1.5, 0.6)));
        assert!(!b.meets_segment(DVec2::new(-1.0, 2.0), DVec2::new(3.0, 1.5)));
        assert!(!b.meets_segment(DVec2::new(2.5, -1.0), DVec2::new(4.0, 2.0)));
        // A diagonal passing just past the corner.
        assert!(!b.meets_segment(DVec2::new(1.5, 2.0), DVec2::new(3.0, 0.5)));
        let big = rect(DVec2::splat(-5.0), DVec2::splat(5.0));
        assert!(b.meets_polygon(&big), "inside a polygon");
        assert!(b.meets_polygon(&rect(DVec2::splat(0.5), DVec2::splat(0.6))));
        assert!(!b.meets_polygon(&rect(DVec2::splat(3.0), DVec2::splat(4.0))));
    }

    #[test]
    fn a_number_stands_left_of_its_fragment_clear_of_the_outline() {
        let poly = rect(DVec2::new(20.0, 10.0), DVec2::new(80.0, 30.0));
        let size = DVec2::new(2.0, 3.0);
        let c = place(std::slice::from_ref(&poly), 0, size, 1.5, &[]).unwrap();
        let b = LabelBox::centred(c, size);
        assert!(!b.grown(1.4).meets_polygon(&poly));
        assert!((b.max.x - (20.0 - 1.5)).abs() < 1e-12, "{b:?}");
        assert!((c.y - 20.0).abs() < 1e-12, "the middle of the left side");
    }

    #[test]
    fn a_number_moves_round_what_is_in_the_way() {
        let size = DVec2::new(2.0, 3.0);
        // A neighbour right against the left side: the number goes to the right end, under
        // it (right of it would make the sheet wider).
        let polys = vec![
            rect(DVec2::new(20.0, 10.0), DVec2::new(80.0, 30.0)),
            rect(DVec2::new(0.0, 0.0), DVec2::new(19.0, 40.0)),
        ];
        let c = place(&polys, 0, size, 1.5, &[]).unwrap();
        assert_eq!(c, DVec2::new(79.0, 33.0));
        // Nothing else on the sheet: left of the fragment, though outside the outlines' box.
        let c = place(&polys[..1], 0, size, 1.5, &[]).unwrap();
        assert_eq!(c, DVec2::new(17.5, 20.0));
        // Both sides taken: below the lowest point (y down).
        let mut polys = polys;
        polys.push(rect(DVec2::new(81.0, 0.0), DVec2::new(100.0, 40.0)));
        let c = place(&polys, 0, size, 1.5, &[]).unwrap();
        assert!(c.y > 30.0 && c.x > 20.0 && c.x < 80.0, "{c}");
        for p in &polys {
            assert!(!LabelBox::centred(c, size).grown(1.4).meets_polygon(p));
        }
        // A number placed before counts as in the way.
        let polys = vec![rect(DVec2::new(20.0, 10.0), DVec2::new(80.0, 30.0))];
        let first = place(&polys, 0, size, 1.5, &[]).unwrap();
        let taken = [LabelBox::centred(first, size)];
        let second = place(&polys, 0, size, 1.5, &taken).unwrap();
        assert!(
            !LabelBox::centred(second, size)
                .grown(1.4)
                .overlaps(&taken[0])
        );
        assert!(place(&[Vec::new()], 0, size, 1.5, &[]).is_none());
    }
}
