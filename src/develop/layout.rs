//! Stage 10: place the fragments bottom-up without overlaps, centred on one vertical axis; a
//! plate's or saucer's rings nested about one centre.
//!
//! Each outline is sampled once as a polygon (within `tol`, [`Outline::polygon`]); moving a
//! fragment vertically only shifts its polygon, so the intersection tests during the search
//! reuse it. Placed edges live in a uniform hash grid, cut into pieces no longer than a cell,
//! so one test costs about the moving polygon's edge count.
//!
//! A plate's fragments are near-flat cone bands, developed into (nearly) whole annuli of about
//! the plate's own radii: stacked in a column they make a sheet several plates tall. When the
//! rings carry most of the outlines' area ([`nested_layout`]), those that fit inside one
//! another are laid concentrically, as they sit on the plate.

use crate::develop::outline::Outline;
use glam::DVec2;
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Coarse steps between the touching start and the first surely free offset; the first
/// free step is then refined by bisection (so a thin free pocket below a real collision is
/// not mistaken for the answer unless it is wider than a step).
const COARSE_STEPS: u32 = 32;

/// Upper bound on bisection halvings (ample for f64).
const MAX_HALVINGS: u32 = 200;

/// A *ring* is a sector spanning at least this share of a turn: the development of a cone
/// within 41° of flat (sector angle 2π·sin α, α the cone's half-angle), as a plate's base,
/// wall and rim are.
pub const RING_TURN: f64 = 0.75;

/// The fragments are a plate's (or a saucer's) when rings carry at least this share of the
/// outlines' area. A bowl's or a cup's walls are steeper: the sample bowl's rings carry 41 %,
/// the tea set's cups 3 %, its plates and saucers 90–100 %.
pub const PLATE_SHARE: f64 = 0.75;

/// Sectors spanning at least this share of a turn may nest with the rings (a saucer's rim,
/// turned up more steeply); narrower ones, whose apex lies far off, stay in the column.
pub const NEST_TURN: f64 = 0.5;

/// Offsets (model units) to add to each fragment's plane coordinates, bottom fragment first:
/// [`nested_layout`] when it applies and its bounding box is no larger in area than the
/// column's, else [`column_layout`]. `gap` is the least distance between placed outlines
/// (negative or NaN gaps count as 0), `tol` bounds the sampling of outlines.
pub fn layout(outlines: &[Outline], gap: f64, tol: f64) -> Vec<DVec2> {
    let column = column_layout(outlines, gap, tol);
    match nested_layout(outlines, gap, tol) {
        Some(nested) if extent_area(outlines, &nested) <= extent_area(outlines, &column) => nested,
        _ => column,
    }
}

/// The area of the bounding box of `outlines` moved by `offsets` (0 without outlines).
fn extent_area(outlines: &[Outline], offsets: &[DVec2]) -> f64 {
    let (lo, hi) = outlines.iter().zip(offsets).fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), (o, d)| {
            let (a, b) = o.translated(*d).bounds();
            (lo.min(a), hi.max(b))
        },
    );
    let size = (hi - lo).max(DVec2::ZERO);
    size.x * size.y
}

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
pub fn column_layout(outlines: &[Outline], gap: f64, tol: f64) -> Vec<DVec2> {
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

/// A plate's layout: its rings nested about one centre, the rest in a column above them.
/// `None` (lay out by [`column_layout`]) unless both of these hold:
///
/// * the fragments are a plate's: sectors spanning at least [`RING_TURN`] of a turn carry at
///   least [`PLATE_SHARE`] of the outlines' area;
/// * at least two sectors spanning [`NEST_TURN`] of a turn or more fit inside one another with
///   their apexes at one point: radius ranges `ρmin..ρmax` apart by at least `gap + tol`
///   (so the sampled polygons keep `gap` apart). Of those that overlap, the set of the
///   largest total area is nested (an exact choice among intervals, by dynamic programming).
///
/// [`layout`] takes it only when its bounding box is no larger than the column's. The nested sectors' common apex is at X = 0, at the height of the lowest-numbered one's
/// apex. The others go above them, in order, as [`column_layout`] stacks them: the first starts
/// with its bounding box on the nest's top, each next one on the previous one's top centre,
/// each rising until clear of everything placed, then by `gap`.
pub fn nested_layout(outlines: &[Outline], gap: f64, tol: f64) -> Option<Vec<DVec2>> {
    let gap = if gap > 0.0 { gap } else { 0.0 };
    let turn = |o: &Outline| match *o {
        Outline::Sector {
            theta,
            rho_min,
            rho_max,
            ..
        } if rho_min.is_finite() && rho_max.is_finite() => (theta / TAU).min(1.0),
        _ => 0.0,
    };
    let total: f64 = outlines.iter().map(Outline::area).sum();
    let rings: f64 = outlines
        .iter()
        .filter(|o| turn(o) >= RING_TURN)
        .map(Outline::area)
        .sum();
    if !(total > 0.0 && rings >= PLATE_SHARE * total) {
        return None;
    }
    let search = search_tol(tol, outlines);
    let candidates: Vec<usize> = (0..outlines.len())
        .filter(|&i| turn(&outlines[i]) >= NEST_TURN)
        .collect();
    let nest = widest_nest(outlines, &candidates, gap + search);
    if nest.len() < 2 {
        return None;
    }
    let apex = |i: usize| match outlines[i] {
        Outline::Sector { apex, .. } => apex,
        Outline::Rect { .. } => DVec2::ZERO,
    };
    let centre = DVec2::new(0.0, apex(nest[0]).y);
    let polys: Vec<Vec<DVec2>> = outlines.iter().map(|o| o.polygon(tol)).collect();
    let mut placed = PlacedSet::new(cell_size(&polys));
    let mut offsets = vec![DVec2::ZERO; outlines.len()];
    for &i in &nest {
        offsets[i] = centre - apex(i);
        placed.add(&polys[i], offsets[i]);
    }
    let mut below: Option<usize> = None;
    for i in (0..outlines.len()).filter(|i| !nest.contains(i)) {
        let (lo, hi) = outlines[i].bounds();
        let x = -0.5 * (lo.x + hi.x);
        let start_y = match below {
            Some(b) => (outlines[b].top_centre() + offsets[b]).y - outlines[i].bottom_centre().y,
            None => placed.top - lo.y,
        };
        let moving = Moving::new(&polys[i], DVec2::new(x, start_y), placed.cell);
        let rise = placed.clearance(&moving, search);
        offsets[i] = DVec2::new(x, start_y + rise + gap);
        placed.add(&polys[i], offsets[i]);
        below = Some(i);
    }
    Some(offsets)
}

/// Of the sectors `candidates` (indices into `outlines`), the set of the largest total area
/// whose radius ranges, taken in order, are each at least `apart` beyond the previous one's
/// (weighted interval scheduling); in increasing index order. Ties keep the earlier choice.
fn widest_nest(outlines: &[Outline], candidates: &[usize], apart: f64) -> Vec<usize> {
    let range = |i: usize| match outlines[i] {
        Outline::Sector {
            rho_min, rho_max, ..
        } => (rho_min, rho_max),
        Outline::Rect { .. } => (0.0, 0.0),
    };
    let mut order = candidates.to_vec();
    order.sort_by(|&a, &b| range(a).1.total_cmp(&range(b).1).then(a.cmp(&b)));
    // best[k]: the largest area among the first k of `order`, and the choice it takes.
    let mut best: Vec<(f64, Vec<usize>)> = vec![(0.0, Vec::new())];
    for (k, &i) in order.iter().enumerate() {
        let (inner, _) = range(i);
        let fits = order[..k]
            .iter()
            .rposition(|&j| range(j).1 + apart <= inner)
            .map_or(0, |p| p + 1);
        let with = best[fits].0 + outlines[i].area();
        let next = if with > best[k].0 {
            let mut choice = best[fits].1.clone();
            choice.push(i);
            (with, choice)
        } else {
            best[k].clone()
        };
        best.push(next);
    }
    let mut nest = best.pop().map(|(_, c)| c).unwrap_or_default();
    nest.sort_unstable();
    nest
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    /// The development of the frustum band from `(h0, r0)` to `(h1, r1)`, placed as the
    /// frustum stage does: symmetric about X = 0, bottom-arc midpoint at Y = h0.
    fn band(h0: f64, r0: f64, h1: f64, r1: f64) -> Outline {
        if r0 == r1 {
            return Outline::Rect {
                min: DVec2::new(-PI * r0, h0),
                max: DVec2::new(PI * r0, h1),
            };
        }
        let sin_a = if h1 == h0 {
            1.0
        } else {
            let s = (r1 - r0) / (h1 - h0);
            s.abs() / (1.0 + s * s).sqrt()
        };
        let (rho0, rho1) = (r0 / sin_a, r1 / sin_a);
        let theta = TAU * sin_a;
        if r1 > r0 {
            Outline::Sector {
                apex: DVec2::new(0.0, h0 - rho0),
                rho_min: rho0,
                rho_max: rho1,
                theta,
                apex_above: false,
            }
        } else {
            Outline::Sector {
                apex: DVec2::new(0.0, h0 + rho0),
                rho_min: rho1,
                rho_max: rho0,
                theta,
                apex_above: true,
            }
        }
    }

    /// Lays out `outlines` and checks every promise of [`layout`].
    fn check(outlines: &[Outline], gap: f64, tol: f64) -> Vec<DVec2> {
        let offsets = layout(outlines, gap, tol);
        assert_eq!(offsets.len(), outlines.len());
        let placed: Vec<Outline> = outlines
            .iter()
            .zip(&offsets)
            .map(|(o, d)| o.translated(*d))
            .collect();
        // Bottom one unmoved (its outline is already centred), all centred on X = 0.
        assert!(offsets[0].length() < 1e-9, "bottom moved by {}", offsets[0]);
        for o in &placed {
            let (lo, hi) = o.bounds();
            assert!((lo.x + hi.x).abs() < 1e-9, "{o:?} not centred");
        }
        for i in 0..placed.len() {
            for j in 0..i {
                assert!(
                    !overlaps(&placed[i], &placed[j], tol),
                    "{i} overlaps {j} after layout"
                );
            }
        }
        for i in 1..placed.len() {
            let (below, above) = (&placed[i - 1], &placed[i]);
            let along = above.bottom_centre().y - below.top_centre().y;
            assert!(along >= gap - tol, "centre-line gap {along} below {gap}");
            // Tight: a little lower (but not below the start) it would collide.
            let start = below.top_centre().y - outlines[i].bottom_centre().y;
            let rise = offsets[i].y - gap - start;
            assert!(rise >= 0.0, "fragment {i} went below its start");
            if rise > 0.0 {
                let lower = DVec2::new(offsets[i].x, start + (rise - 2.0 * tol).max(0.0));
                let probe = outlines[i].translated(lower);
                assert!(
                    (0..i).any(|j| overlaps(&probe, &placed[j], tol)),
                    "fragment {i} could sit lower"
                );
            }
        }
        offsets
    }

    fn touching(lower: &Outline, upper: &Outline) -> Outline {
        upper.translated(DVec2::new(
            0.0,
            lower.top_centre().y - upper.bottom_centre().y,
        ))
    }

    #[test]
    fn vase_stack_is_separated_centred_and_tight() {
        // Widening foot, cylinder, narrowing shoulder, widening neck (a waist at the join).
        let outlines = [
            band(0.0, 50.0, 40.0, 70.0),
            band(40.0, 70.0, 70.0, 70.0),
            band(70.0, 70.0, 110.0, 40.0),
            band(110.0, 40.0, 130.0, 55.0),
        ];
        // The shoulder and the neck collide when merely touching at their centres.
        assert!(overlaps(
            &outlines[2],
            &touching(&outlines[2], &outlines[3]),
            0.01
        ));
        let offsets = check(&outlines, 2.0, 0.01);
        // The cylinder sits on the foot's top centre: nothing else is in its way.
        let start = outlines[0].top_centre().y - outlines[1].bottom_centre().y;
        assert!((offsets[1].y - start - 2.0).abs() < 0.01 + 1e-9);
        // The neck had to rise.
        let placed2 = outlines[2].translated(offsets[2]);
        let start3 = placed2.top_centre().y - outlines[3].bottom_centre().y;
        assert!(offsets[3].y - 2.0 - start3 > 1.0);
    }

    #[test]
    fn nested_looking_sectors_are_pushed_apart() {
        // A gentle flare under a strong one: the upper band's drooping ends cut the lower.
        let outlines = [band(0.0, 50.0, 30.0, 55.0), band(30.0, 55.0, 45.0, 80.0)];
        assert!(overlaps(
            &outlines[0],
            &touching(&outlines[0], &outlines[1]),
            0.001
        ));
        for (gap, tol) in [(1.0, 0.01), (0.0, 0.001), (5.0, 0.1)] {
            let offsets = check(&outlines, gap, tol);
            assert!(offsets[1].y - gap > 1.0);
        }
    }

    #[test]
    fn base_disc_and_lid_annulus_lay_out() {
        // A flat base (a full disc), a wall, a flat shoulder ring (a full annulus), a neck.
        let outlines = [
            band(0.0, 0.0, 0.0, 50.0),
            band(0.0, 50.0, 60.0, 60.0),
            band(60.0, 60.0, 60.0, 20.0),
            band(60.0, 20.0, 80.0, 20.0),
        ];
        assert!(matches!(outlines[0], Outline::Sector { theta, .. } if theta == TAU));
        check(&outlines, 1.0, 0.01);
    }

    #[test]
    fn off_centre_bottom_is_centred_and_uneven_input_is_safe() {
        let rect = Outline::Rect {
            min: DVec2::new(2.0, 5.0),
            max: DVec2::new(6.0, 7.0),
        };
        let offsets = layout(&[rect, rect], 0.5, 0.01);
        assert_eq!(offsets[0], DVec2::new(-4.0, 0.0));
        // Rectangles on top of each other touch along a whole edge: they rise by ~0, then gap.
        assert!((offsets[1].y - (2.0 + 0.5)).abs() <= 0.01 + 1e-12);
        assert!(layout(&[], 1.0, 0.1).is_empty());
        // Zero/negative tolerances and gaps neither hang nor overlap.
        let outlines = [band(0.0, 50.0, 30.0, 55.0), band(30.0, 55.0, 45.0, 80.0)];
        let offsets = layout(&outlines, -1.0, 0.0);
        let placed: Vec<Outline> = outlines
            .iter()
            .zip(&offsets)
            .map(|(o, d)| o.translated(*d))
            .collect();
        assert!(!overlaps(&placed[0], &placed[1], 0.01 * 1e-7 * 80.0));
    }

    /// The outlines moved by their offsets.
    fn placed(outlines: &[Outline], offsets: &[DVec2]) -> Vec<Outline> {
        outlines
            .iter()
            .zip(offsets)
            .map(|(o, d)| o.translated(*d))
            .collect()
    }

    /// No two of `placed` overlap (sampled within `tol`).
    fn assert_apart(placed: &[Outline], tol: f64) {
        for i in 0..placed.len() {
            for j in 0..i {
                assert!(!overlaps(&placed[i], &placed[j], tol), "{i} overlaps {j}");
            }
        }
    }

    /// The bounding box of `placed`.
    fn extent(placed: &[Outline]) -> DVec2 {
        let (lo, hi) = placed.iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), o| {
                let (a, b) = o.bounds();
                (lo.min(a), hi.max(b))
            },
        );
        hi - lo
    }

    /// A plate 200 across: a flat base ring (radius 20 to 80), a rim rising 25° to radius 100.
    fn plate() -> Vec<Outline> {
        let rise = 20.0 * 25f64.to_radians().tan();
        vec![band(0.0, 20.0, 0.0, 80.0), band(0.0, 80.0, rise, 100.0)]
    }

    #[test]
    fn a_plates_rings_nest_about_one_centre_at_its_own_size() {
        let (gap, tol) = (5.0, 0.01);
        let outlines = plate();
        let offsets = layout(&outlines, gap, tol);
        let nested = placed(&outlines, &offsets);
        assert_apart(&nested, tol);
        let size = extent(&nested);
        let column = extent(&placed(&outlines, &column_layout(&outlines, gap, tol)));
        eprintln!("plate 200 across: nested {size:.1}, column {column:.1}");
        // The rim's development has radii 100/sin 65° = 110.3: the plate at 1.10 × its size.
        assert!(size.max_element() <= 1.2 * 200.0 && size.min_element() >= 200.0);
        assert!(size.x * size.y <= column.x * column.y);
        // One centre (the column lifts the rim off it by about the gap), and the rim's inner
        // arc the gap clear of the base's outer one.
        let apex = |o: &Outline| match *o {
            Outline::Sector { apex, .. } => apex,
            Outline::Rect { .. } => panic!("a rectangle"),
        };
        assert!(apex(&nested[0]).distance(apex(&nested[1])) < 1e-9);
        assert!(matches!(
            (nested[0], nested[1]),
            (Outline::Sector { rho_max: a, .. }, Outline::Sector { rho_min: b, .. }) if b - a >= gap
        ));
    }

    #[test]
    fn a_plate_with_a_band_that_cannot_nest_stacks_it_above() {
        let (gap, tol) = (5.0, 0.01);
        // As the tea set's round plate: its base and wall as one ring (radius 24 to 94, nearly
        // flat), an upright lip 1 high (a rectangle 590 long), and the rim's top turning in
        // and up at 41° (radius 94 to 92: developed at 125 to 122).
        let rise = 2.0 * 41f64.to_radians().tan();
        let outlines = [
            band(0.0, 24.0, 15.0, 94.0),
            band(15.0, 94.0, 16.0, 94.0),
            band(16.0, 94.0, 16.0 + rise, 92.0),
        ];
        let offsets = layout(&outlines, gap, tol);
        let nested = placed(&outlines, &offsets);
        assert_apart(&nested, tol);
        let size = extent(&nested);
        let column = extent(&placed(&outlines, &column_layout(&outlines, gap, tol)));
        eprintln!("round plate: nested {size:.1}, column {column:.1}");
        // The rings nest (the rim around the base), the lip goes above them.
        assert!(size.y < column.y - 150.0, "{size} vs {column}");
        let (_, ring_top) = nested[2].bounds();
        let (lip_bottom, _) = nested[1].bounds();
        assert!(
            lip_bottom.y >= ring_top.y + gap - tol,
            "{lip_bottom} {ring_top}"
        );
    }

    #[test]
    fn overlapping_rings_nest_the_largest_set_that_fits() {
        let (gap, tol) = (5.0, 0.01);
        // A square plate's bands: at every height the radius spans the side to the corner, so
        // the rings' ranges overlap: 20–80, 70–105, 94–103 (flat).
        let outlines = [
            band(0.0, 20.0, 0.0, 80.0),
            band(0.0, 70.0, 0.0, 105.0),
            band(0.0, 94.0, 0.0, 103.0),
        ];
        assert_eq!(widest_nest(&outlines, &[0, 1, 2], gap + tol), [0, 2]);
        let offsets = layout(&outlines, gap, tol);
        let nested = placed(&outlines, &offsets);
        assert_apart(&nested, tol);
        // Two rings tall, not three.
        let size = extent(&nested);
        assert!(
            size.y < 2.0 * 210.0 + 2.0 * gap && size.y > 2.0 * 200.0,
            "{size}"
        );
    }

    #[test]
    fn a_pot_that_is_not_a_plate_keeps_the_column() {
        for outlines in [
            // A flat base, a wall, a flat shoulder and a neck: the rings carry 43 %.
            vec![
                band(0.0, 0.0, 0.0, 50.0),
                band(0.0, 50.0, 60.0, 60.0),
                band(60.0, 60.0, 60.0, 20.0),
                band(60.0, 20.0, 80.0, 20.0),
            ],
            // A plate's rings, but too close to nest with the gap: its rim rises 10°.
            vec![
                band(0.0, 20.0, 0.0, 80.0),
                band(0.0, 80.0, 20.0 * 10f64.to_radians().tan(), 100.0),
            ],
        ] {
            assert!(
                nested_layout(&outlines, 5.0, 0.01).is_none(),
                "{outlines:?}"
            );
            assert_eq!(
                layout(&outlines, 5.0, 0.01),
                column_layout(&outlines, 5.0, 0.01)
            );
        }
    }

    #[test]
    fn overlaps_detects_crossing_containment_and_separation() {
        let big = Outline::Rect {
            min: DVec2::new(0.0, 0.0),
            max: DVec2::new(10.0, 10.0),
        };
        let small = Outline::Rect {
            min: DVec2::new(4.0, 4.0),
            max: DVec2::new(5.0, 5.0),
        };
        assert!(overlaps(&big, &small, 0.1) && overlaps(&small, &big, 0.1));
        assert!(!overlaps(
            &big,
            &small.translated(DVec2::new(20.0, 0.0)),
            0.1
        ));
        // A disc inside an annulus's hole does not overlap it; one on the ring does.
        let ring = Outline::Sector {
            apex: DVec2::ZERO,
            rho_min: 5.0,
            rho_max: 8.0,
            theta: TAU,
            apex_above: true,
        };
        let disc = Outline::Sector {
            apex: DVec2::ZERO,
            rho_min: 0.0,
            rho_max: 2.0,
            theta: TAU,
            apex_above: false,
        };
        assert!(!overlaps(&ring, &disc, 0.01) && !overlaps(&disc, &ring, 0.01));
        let on_ring = disc.translated(DVec2::new(0.0, -6.5));
        assert!(overlaps(&ring, &on_ring, 0.01) && overlaps(&on_ring, &ring, 0.01));
        // Crossing sectors.
        let a = band(0.0, 50.0, 30.0, 55.0);
        assert!(overlaps(&a, &a.translated(DVec2::new(3.0, 10.0)), 0.01));
    }
}
