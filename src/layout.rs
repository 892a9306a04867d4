//! Stage 10: place the fragments bottom-up without overlaps, centred on one vertical axis.
//!
//! OWNER: layout/bake/drawing helper.
//!
//! Each outline is sampled once as a polygon (within `tol`, [`Outline::polygon`]); moving a
//! fragment vertically only shifts its polygon, so the intersection tests during the search
//! reuse it. Placed edges live in a uniform hash grid, cut into pieces no longer than a cell,
//! so one test costs about the moving polygon's edge count.

use crate::outline::Outline;
use glam::DVec2;
use std::collections::HashMap;

/// Coarse steps between the touching start and the first surely free offset; the first
/// free step is then refined by bisection (so a thin free pocket below a real collision is
/// not mistaken for the answer unless it is wider than a step).
const COARSE_STEPS: u32 = 32;

/// Upper bound on bisection halvings (ample for f64).
const MAX_HALVINGS: u32 = 200;

/// Offsets (model units) to add to each fragment's plane coordinates, bottom fragment first.
/// The bottom fragment stays where it is horizontally centred at X = 0; each one above starts
/// touching the one below at the midpoint of their shared arc and moves up until its outline
/// intersects no placed outline, then `gap` further. `tol` bounds the sampling of outlines.
///
/// Precisely: every fragment gets `x = −(centre of its bounds)`. The bottom one gets `y = 0`.
/// Fragment `i > 0` starts at the `y` that puts its [`Outline::bottom_centre`] on the placed
/// [`Outline::top_centre`] of fragment `i − 1`, then rises by the smallest `d ≥ 0` (to within
/// `tol`, by bisection) at which its sampled polygon crosses and contains no placed polygon,
/// then by `gap` (negative or NaN gaps count as 0). Fragments never go below the start.
/// Since sampled polygons are within `tol` of the exact outlines, exact outlines keep at least
/// `gap − tol` apart.
pub fn layout(outlines: &[Outline], gap: f64, tol: f64) -> Vec<DVec2> {
    let gap = if gap > 0.0 { gap } else { 0.0 };
    let polys: Vec<Vec<DVec2>> = outlines.iter().map(|o| o.polygon(tol)).collect();
    let tol = search_tol(tol, outlines);
    let mut placed = PlacedSet::new(cell_size(&polys));
    let mut offsets: Vec<DVec2> = Vec::with_capacity(outlines.len());
    for (i, (outline, poly)) in outlines.iter().zip(&polys).enumerate() {
        let (lo, hi) = outline.bounds();
        let x = -0.5 * (lo.x + hi.x);
        let offset = match (i.checked_sub(1), offsets.last()) {
            (Some(below), Some(&below_offset)) => {
                let start_y =
                    (outlines[below].top_centre() + below_offset).y - outline.bottom_centre().y;
                let moving = Moving::new(poly, DVec2::new(x, start_y), placed.cell);
                let rise = placed.clearance(&moving, tol);
                DVec2::new(x, start_y + rise + gap)
            }
            _ => DVec2::new(x, 0.0),
        };
        placed.add(poly, offset);
        offsets.push(offset);
    }
    offsets
}

/// Do the outlines `a` and `b` overlap (edges of their polygons sampled within `tol` cross or
/// touch, or one lies inside the other)?
pub fn overlaps(a: &Outline, b: &Outline, tol: f64) -> bool {
    let (pa, pb) = (a.polygon(tol), b.polygon(tol));
    let mut placed = PlacedSet::new(cell_size(&[pa.clone(), pb.clone()]));
    placed.add(&pb, DVec2::ZERO);
    placed.hits(&Moving::new(&pa, DVec2::ZERO, placed.cell), 0.0)
}

/// The bisection tolerance: `tol`, or a millionth of the largest outline if `tol` is not a
/// positive number.
fn search_tol(tol: f64, outlines: &[Outline]) -> f64 {
    let size = outlines
        .iter()
        .map(|o| {
            let (lo, hi) = o.bounds();
            (hi - lo).max_element()
        })
        .fold(0.0f64, f64::max);
    let floor = 1e-9 * size.max(f64::MIN_POSITIVE);
    if tol > floor { tol } else { floor }
}

/// Grid cell size: twice the mean sampled edge length (finite and positive).
fn cell_size(polys: &[Vec<DVec2>]) -> f64 {
    let (mut total, mut count) = (0.0, 0usize);
    for p in polys {
        for (a, b) in edges(p) {
            let l = a.distance(b);
            if l.is_finite() {
                total += l;
                count += 1;
            }
        }
    }
    let cell = 2.0 * total / count.max(1) as f64;
    if cell > 0.0 && cell.is_finite() {
        cell
    } else {
        1.0
    }
}

/// The closed polygon's edges.
fn edges(poly: &[DVec2]) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
    let n = poly.len();
    (0..n).map(move |i| (poly[i], poly[(i + 1) % n]))
}

/// The polygon's edges, each cut into collinear pieces no longer than `max_len` (at most
/// `MAX_PIECES` each, so a huge outline with tiny cells stays bounded).
fn split_edges(poly: &[DVec2], offset: DVec2, max_len: f64) -> Vec<(DVec2, DVec2)> {
    const MAX_PIECES: f64 = 4096.0;
    let mut out = Vec::with_capacity(poly.len());
    for (a, b) in edges(poly) {
        let (a, b) = (a + offset, b + offset);
        let pieces = (a.distance(b) / max_len).ceil().clamp(1.0, MAX_PIECES) as usize;
        let mut prev = a;
        for k in 1..=pieces {
            let next = if k == pieces {
                b
            } else {
                a.lerp(b, k as f64 / pieces as f64)
            };
            out.push((prev, next));
            prev = next;
        }
    }
    out
}

/// Axis-aligned box of a set of points.
fn box_of(points: impl Iterator<Item = DVec2>) -> (DVec2, DVec2) {
    points.fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

fn boxes_meet(a: (DVec2, DVec2), b: (DVec2, DVec2)) -> bool {
    a.0.x <= b.1.x && b.0.x <= a.1.x && a.0.y <= b.1.y && b.0.y <= a.1.y
}

/// The fragment being placed: its polygon at the start position, with pre-split edges.
struct Moving {
    poly: Vec<DVec2>,
    pieces: Vec<(DVec2, DVec2)>,
    bounds: (DVec2, DVec2),
}

impl Moving {
    fn new(poly: &[DVec2], offset: DVec2, cell: f64) -> Moving {
        let poly: Vec<DVec2> = poly.iter().map(|p| *p + offset).collect();
        Moving {
            pieces: split_edges(&poly, DVec2::ZERO, cell),
            bounds: box_of(poly.iter().copied()),
            poly,
        }
    }
}

/// The polygons placed so far, their edges in a uniform hash grid.
struct PlacedSet {
    cell: f64,
    polys: Vec<(Vec<DVec2>, (DVec2, DVec2))>,
    pieces: Vec<(DVec2, DVec2)>,
    grid: HashMap<(i64, i64), Vec<u32>>,
    top: f64,
}

impl PlacedSet {
    fn new(cell: f64) -> PlacedSet {
        PlacedSet {
            cell,
            polys: Vec::new(),
            pieces: Vec::new(),
            grid: HashMap::new(),
            top: f64::NEG_INFINITY,
        }
    }

    fn cell_of(&self, p: DVec2) -> (i64, i64) {
        // Saturating float-to-int casts keep absurd coordinates from panicking.
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    fn add(&mut self, poly: &[DVec2], offset: DVec2) {
        let moved: Vec<DVec2> = poly.iter().map(|p| *p + offset).collect();
        let bounds = box_of(moved.iter().copied());
        self.top = self.top.max(bounds.1.y);
        for piece in split_edges(&moved, DVec2::ZERO, self.cell) {
            let index = self.pieces.len() as u32;
            let (lo, hi) = (piece.0.min(piece.1), piece.0.max(piece.1));
            let (c0, c1) = (self.cell_of(lo), self.cell_of(hi));
            for cx in c0.0..=c1.0 {
                for cy in c0.1..=c1.1 {
                    self.grid.entry((cx, cy)).or_default().push(index);
                }
            }
            self.pieces.push(piece);
        }
        self.polys.push((moved, bounds));
    }

    /// Does `moving`, raised by `rise`, touch or overlap any placed polygon?
    fn hits(&self, moving: &Moving, rise: f64) -> bool {
        let shift = DVec2::new(0.0, rise);
        let bounds = (moving.bounds.0 + shift, moving.bounds.1 + shift);
        if !self.polys.iter().any(|(_, b)| boxes_meet(*b, bounds)) {
            return false;
        }
        for &(a, b) in &moving.pieces {
            let (a, b) = (a + shift, b + shift);
            let (lo, hi) = (a.min(b), a.max(b));
            let (c0, c1) = (self.cell_of(lo), self.cell_of(hi));
            for cx in c0.0..=c1.0 {
                for cy in c0.1..=c1.1 {
                    let Some(list) = self.grid.get(&(cx, cy)) else {
                        continue;
                    };
                    for &k in list {
                        let (p, q) = self.pieces[k as usize];
                        if boxes_meet((lo, hi), (p.min(q), p.max(q))) && segments_meet(a, b, p, q) {
                            return true;
                        }
                    }
                }
            }
        }
        // No boundary contact: overlap only if one lies wholly inside the other.
        self.polys.iter().any(|(poly, b)| {
            boxes_meet(*b, bounds)
                && (inside_polygon(moving.poly[0] + shift, poly)
                    || inside_polygon_shifted(poly[0], &moving.poly, shift))
        })
    }

    /// The smallest rise `d ≥ 0` (to within `tol`) at which `moving` is clear of every placed
    /// polygon; 0 when it already is.
    fn clearance(&self, moving: &Moving, tol: f64) -> f64 {
        if !self.hits(moving, 0.0) {
            return 0.0;
        }
        // Above this rise the moving polygon's bottom is above everything placed.
        let sure = (self.top - moving.bounds.0.y).max(0.0) + tol;
        let step = sure / COARSE_STEPS as f64;
        let (mut lo, mut hi) = (0.0, sure);
        for k in 1..=COARSE_STEPS {
            let d = if k == COARSE_STEPS {
                sure
            } else {
                step * k as f64
            };
            if !self.hits(moving, d) {
                hi = d;
                break;
            }
            lo = d;
        }
        for _ in 0..MAX_HALVINGS {
            if hi - lo <= tol {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if self.hits(moving, mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}

/// Twice the signed area of the triangle `a, b, c` (positive when counter-clockwise).
fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    (b - a).perp_dot(c - a)
}

/// Do the closed segments `a–b` and `p–q` share a point (crossing, touching or overlapping)?
fn segments_meet(a: DVec2, b: DVec2, p: DVec2, q: DVec2) -> bool {
    let d1 = orient(p, q, a);
    let d2 = orient(p, q, b);
    let d3 = orient(a, b, p);
    let d4 = orient(a, b, q);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let within = |s: DVec2, t: DVec2, r: DVec2| {
        r.x >= s.x.min(t.x) && r.x <= s.x.max(t.x) && r.y >= s.y.min(t.y) && r.y <= s.y.max(t.y)
    };
    (d1 == 0.0 && within(p, q, a))
        || (d2 == 0.0 && within(p, q, b))
        || (d3 == 0.0 && within(a, b, p))
        || (d4 == 0.0 && within(a, b, q))
}

/// Even–odd point-in-polygon (crossing number). Coincident edges (a keyhole's cut) cancel.
fn inside_polygon(p: DVec2, poly: &[DVec2]) -> bool {
    inside_polygon_shifted(p, poly, DVec2::ZERO)
}

/// [`inside_polygon`] against `poly` moved by `shift`.
fn inside_polygon_shifted(p: DVec2, poly: &[DVec2], shift: DVec2) -> bool {
    let p = p - shift;
    let mut inside = false;
    for (a, b) in edges(poly) {
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}
