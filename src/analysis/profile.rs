//! The vessel's profile, as archaeologists draw it: the radius of each wall as a function of
//! the height, measured on the aligned mesh (local frame of the axis, `z` = height from the
//! foot).
//!
//! Slicing. For `n` heights `h_k` spread evenly over the wall's height range (the first and
//! last nudged inward by `1e-9` of the range so the planes do not pass through the rings of
//! vertices exactly at the foot and the rim), every mesh edge `(p, q)` with
//! `min(p_z, q_z) ≤ h_k ≤ max(p_z, q_z)` and `p_z ≠ q_z` crosses the plane `z = h_k` at
//!
//! ```text
//! x(h) = p + t (q − p),   t = (h − p_z) / (q_z − p_z),   r = ‖(x_x, x_y)‖
//! ```
//!
//! and the wall's radius at `h_k` is the median of those `r` (robust to the odd stray facet
//! of a scan; on a lathe-made mesh with `m` vertices per ring every crossing lies between
//! `r(h)·cos(π/m)` and `r(h)`). Heights where no edge crosses are skipped. The polyline is
//! then simplified (Douglas–Peucker) to a tolerance given in model units.
//!
//! The section. With an inner wall, the section of the left half is the closed polygon
//! `outer (foot → rim) · inner (rim → floor) · (0, h_floor) · (0, h_foot)` in the plane
//! `(x, y) = (−r, h)`: the wall and the base cut by the plane through the axis. A foot ring
//! shows as a second, lower run of the inner-facing wall (its inside face), separated from the
//! interior by the base (whose faces are caps, not walls): when the inner wall's heights have a
//! gap wider than [`FOOT_GAP_FRAC`] of the pot's height, the part below the widest gap is the
//! foot ring and the polygon goes `(0, h_floor) · (0, h_base) · ring (top → bottom)` instead,
//! `h_base` the top of the ring's inside face (the underside of the base). Without an inner
//! wall (a scan of the outside only) the left half shows the outer profile as a line. An inner
//! wall known only from the rim down to a gap wider than [`INTERIOR_GAP_FRAC`] of the height
//! (the inside seen through the mouth; below the gap, relief undercuts and debris) gives an
//! *open* section: the wall between the rim and that run's lowest point, closed across, and
//! below it the outer profile as a line. A run of inner wall counts as a foot ring only when it
//! stands on the ground (it starts within [`FOOT_GAP_FRAC`] of the foot).

use crate::mesh::Mesh;
use crate::util::rounding::{ceil_i64, floor_i64};
use glam::DVec2;
use rayon::prelude::*;

/// The profile of one pot, model units: points `(r, h)` (radius, height from the foot),
/// height increasing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    /// The outer wall, foot to rim.
    pub outer: Vec<DVec2>,
    /// The inner wall, floor to rim; empty when the mesh has none.
    pub inner: Vec<DVec2>,
    /// The inside face of the foot ring, ground to the base's underside; empty when none.
    pub foot_ring: Vec<DVec2>,
    /// The lid's own profile (outer and inner walls, in the same frame), when the vessel has
    /// a lid found as an object of its own; it does not count in the dimensions.
    pub lid: Option<Box<Profile>>,
    /// The inner wall is known only from the rim down to `inner`'s first point, not to the
    /// floor (the scan saw the inside through the mouth only): the section is the wall between
    /// those heights, and below them the left half is the outer wall as a line.
    pub open: bool,
}

/// A gap in the inner wall's heights wider than this fraction of the pot's height separates
/// a foot ring's inside face from the interior.
pub const FOOT_GAP_FRAC: f64 = 0.02;

impl Profile {
    /// The pot's largest radius (0 for an empty profile).
    pub fn max_radius(&self) -> f64 {
        self.outer
            .iter()
            .chain(&self.inner)
            .map(|p| p.x)
            .fold(0.0, f64::max)
    }

    /// Lowest and highest height of the outer wall (`(0, 0)` when empty).
    pub fn height_range(&self) -> (f64, f64) {
        let lo = self.outer.first().map_or(0.0, |p| p.y);
        let hi = self.outer.last().map_or(0.0, |p| p.y);
        (lo, hi)
    }

    /// The rim's radius: the outer wall's at its top (0 when empty).
    pub fn rim_radius(&self) -> f64 {
        self.outer.last().map_or(0.0, |p| p.x)
    }

    /// The outer radius at height `h`, linearly interpolated (clamped at the ends).
    pub fn outer_radius_at(&self, h: f64) -> f64 {
        radius_at(&self.outer, h)
    }

    /// The section of the left half (x = −r): one closed polygon when there is an inner
    /// wall (see the module doc), else empty.
    pub fn section(&self) -> Vec<DVec2> {
        if self.inner.is_empty() || self.outer.is_empty() {
            return Vec::new();
        }
        let left = |p: &DVec2| DVec2::new(-p.x, p.y);
        if self.open {
            // The wall between the inner wall's lowest point and the rim, closed across.
            let from = self.inner[0].y;
            let mut poly = vec![DVec2::new(-self.outer_radius_at(from), from)];
            poly.extend(self.outer.iter().filter(|p| p.y > from).map(left));
            poly.extend(self.inner.iter().rev().map(left));
            return poly;
        }
        let mut poly: Vec<DVec2> = self.outer.iter().map(left).collect();
        poly.extend(self.inner.iter().rev().map(left));
        let floor = self.inner[0].y;
        poly.push(DVec2::new(0.0, floor));
        match self.foot_ring.last() {
            Some(top) => {
                poly.push(DVec2::new(0.0, top.y));
                poly.extend(self.foot_ring.iter().rev().map(left));
            }
            None => poly.push(DVec2::new(0.0, self.outer[0].y)),
        }
        poly
    }

    /// The outer wall of the left half under an open section ([`Profile::open`]), from the
    /// axis at the foot up to the section's lowest height; empty otherwise.
    pub fn below_section(&self) -> Vec<DVec2> {
        let (Some(first), Some(from)) = (self.outer.first(), self.inner.first()) else {
            return Vec::new();
        };
        if !self.open {
            return Vec::new();
        }
        let mut line = vec![DVec2::new(0.0, first.y)];
        line.extend(
            self.outer
                .iter()
                .filter(|p| p.y < from.y)
                .map(|p| DVec2::new(-p.x, p.y)),
        );
        line.push(DVec2::new(-self.outer_radius_at(from.y), from.y));
        line
    }

    /// The lid's outer wall mirrored onto the left half, bottom to top, ending on the axis:
    /// with [`Profile::lid_silhouette`] the lid is drawn in elevation, as it is seen. Its
    /// section is not drawn: sliced row by row, a lid's skirt inside the mouth, its rim and
    /// its underside do not give one inner wall. Empty without a lid.
    pub fn lid_outline(&self) -> Vec<DVec2> {
        self.lid_silhouette()
            .into_iter()
            .map(|p| DVec2::new(-p.x, p.y))
            .collect()
    }

    /// The lid's exterior (right half): its outer wall, bottom to top, ending on the axis.
    pub fn lid_silhouette(&self) -> Vec<DVec2> {
        let Some(lid) = &self.lid else {
            return Vec::new();
        };
        let Some(last) = lid.outer.last() else {
            return Vec::new();
        };
        let mut line = lid.outer.clone();
        line.push(DVec2::new(0.0, last.y));
        line
    }

    /// The top of the drawing: the outer wall's, or the lid's when it is higher.
    pub fn drawn_top(&self) -> f64 {
        let body = self.height_range().1;
        match &self.lid {
            Some(lid) => body.max(lid.height_range().1),
            None => body,
        }
    }

    /// The widest radius drawn, the lid's included.
    pub fn drawn_max_radius(&self) -> f64 {
        let body = self.max_radius();
        match &self.lid {
            Some(lid) => body.max(lid.max_radius()),
            None => body,
        }
    }

    /// The exterior silhouette of the right half: from the axis at the foot out along the
    /// outer wall to the rim and back to the axis.
    pub fn silhouette(&self) -> Vec<DVec2> {
        let (Some(first), Some(last)) = (self.outer.first(), self.outer.last()) else {
            return Vec::new();
        };
        let mut line = vec![DVec2::new(0.0, first.y)];
        line.extend(self.outer.iter().copied());
        line.push(DVec2::new(0.0, last.y));
        line
    }
}

/// `(r, h)` polyline's radius at `h`, linearly interpolated, clamped at the ends.
fn radius_at(line: &[DVec2], h: f64) -> f64 {
    let Some(first) = line.first() else {
        return 0.0;
    };
    if h <= first.y {
        return first.x;
    }
    for w in line.windows(2) {
        if h <= w[1].y {
            let dh = w[1].y - w[0].y;
            let t = if dh > 0.0 { (h - w[0].y) / dh } else { 1.0 };
            return w[0].x + t * (w[1].x - w[0].x);
        }
    }
    line.last().map_or(0.0, |p| p.x)
}

/// The outer profile of `outer` and, when `inner` holds at least `min_inner_share` of the
/// outer wall's area, the inner profile of `inner`, each sliced at `rows` heights and
/// simplified to `tol` model units.
pub fn profile(outer: &Mesh, inner: &Mesh, rows: usize, tol: f64, min_inner_share: f64) -> Profile {
    let outer_line = simplify(&wall_profile(outer, rows), tol);
    let has_inner = !inner.triangles.is_empty() && inner.area() >= min_inner_share * outer.area();
    let (foot_ring, inner_line, open) = if has_inner {
        let line = wall_profile(inner, rows);
        let (h_lo, h_hi) = (
            outer_line.first().map_or(0.0, |p| p.y),
            outer_line.last().map_or(0.0, |p| p.y),
        );
        let gap = FOOT_GAP_FRAC * (h_hi - h_lo);
        let (ring, interior) = split_at_widest_gap(&line, gap);
        // A foot ring's inside face stands on the ground; a run of inner wall above the
        // widest gap elsewhere is interior.
        let (ring, interior) = match ring.first() {
            Some(p) if p.y > h_lo + gap => (&[][..], &line[..]),
            _ => (ring, interior),
        };
        let (mut interior, open) = top_run(interior, INTERIOR_GAP_FRAC * (h_hi - h_lo));
        if open {
            interior = within_thickness(interior, &outer_line);
        }
        (simplify(ring, tol), simplify(interior, tol), open)
    } else {
        (Vec::new(), Vec::new(), false)
    };
    Profile {
        outer: outer_line,
        inner: inner_line,
        foot_ring,
        lid: None,
        open,
    }
}

/// A gap in the inner wall's heights wider than this fraction of the pot's height ends the
/// interior known from the rim: what lies below it (relief undercuts, scan debris) is no wall.
pub const INTERIOR_GAP_FRAC: f64 = 0.05;

/// An open section's wall is drawn down to where it thickens past this many times its
/// thickness at the rim (or past this share of the rim's radius, if more): below it the
/// inside seen through the mouth is no longer the same wall's (a shoulder turns out, hollow).
pub const OPEN_THICKENING: f64 = 3.0;
/// See [`OPEN_THICKENING`].
pub const OPEN_THICKNESS_OF_RIM: f64 = 0.05;

/// The top run of the inner wall `inner` down to where the wall (the outer wall `outer`'s
/// radius less `inner`'s, at the same height) thickens past [`OPEN_THICKENING`] times its
/// thickness at the top, or [`OPEN_THICKNESS_OF_RIM`] of the rim's radius if more.
fn within_thickness<'a>(inner: &'a [DVec2], outer: &[DVec2]) -> &'a [DVec2] {
    let Some(top) = inner.last() else {
        return inner;
    };
    let thick = |p: &DVec2| radius_at(outer, p.y) - p.x;
    let rim = outer.last().map_or(0.0, |p| p.x);
    let limit = (OPEN_THICKENING * thick(top)).max(OPEN_THICKNESS_OF_RIM * rim);
    match (0..inner.len()).rev().find(|&k| thick(&inner[k]) > limit) {
        Some(k) => &inner[k + 1..],
        None => inner,
    }
}

/// The run of `line` (height increasing) from its top down to its first gap in height wider
/// than `min_gap`, and whether such a gap cut it.
fn top_run(line: &[DVec2], min_gap: f64) -> (&[DVec2], bool) {
    match (1..line.len())
        .rev()
        .find(|&k| line[k].y - line[k - 1].y > min_gap)
    {
        Some(k) => (&line[k..], true),
        None => (line, false),
    }
}

/// `line` split at its widest gap in height when that gap exceeds `min_gap`: (below, above);
/// else (empty, all of it).
fn split_at_widest_gap(line: &[DVec2], min_gap: f64) -> (&[DVec2], &[DVec2]) {
    let widest = line
        .windows(2)
        .enumerate()
        .map(|(k, w)| (w[1].y - w[0].y, k + 1))
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    if widest.0 > min_gap {
        line.split_at(widest.1)
    } else {
        (&[], line)
    }
}

/// The radius of `wall` (aligned: `z` = height) at `rows` ≥ 2 heights over its `z` range, as
/// `(r, h)` points, height increasing (see the module doc). Empty for an empty or flat mesh.
pub fn wall_profile(wall: &Mesh, rows: usize) -> Vec<DVec2> {
    let rows = rows.max(2);
    let (lo, hi) = wall
        .triangles
        .par_chunks(CHUNK)
        .map(|chunk| {
            chunk
                .iter()
                .flatten()
                .map(|&i| wall.positions[i as usize].z)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| {
                    (a.min(z), b.max(z))
                })
        })
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |(a, b), (c, d)| (a.min(c), b.max(d)),
        );
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let nudge = 1e-9 * (hi - lo);
    let (a, b) = (lo + nudge, hi - nudge);
    let step = (b - a) / (rows - 1) as f64;
    crossing_medians(wall, rows, a, step, CHUNK)
}

/// The median radius of the crossings of `wall`'s edges with each plane `z = a + k·step`,
/// `k < rows`, as `(r, h)` points (rows without crossings left out), the triangles taken in
/// parallel chunks of `chunk`.
///
/// The crossings go into one buffer of exactly their number (8 B each), chunk after chunk
/// and, within a chunk, row after row: a first pass counts each chunk's crossings per row
/// (an edge crosses the consecutive rows `k₀..=k₁`, counted by a difference array), a
/// second computes them into the chunk's own part at those offsets. A row's median is taken
/// over its pieces from every chunk, gathered into a small buffer per thread; it does not
/// depend on the order they come in.
fn crossing_medians(wall: &Mesh, rows: usize, a: f64, step: f64, chunk: usize) -> Vec<DVec2> {
    let height = |k: usize| a + step * k as f64;
    // The rows `k₀..=k₁` an edge's span of heights holds (none when `k₀ > k₁`), and its ends.
    // Each corner's height in steps `x = (z − a)/step` (finite and within a step of
    // `0..rows`, the mesh's heights being finite here), rounded up and down, is worked out
    // once for its two edges; an edge holds the rows from the lower corner's `⌈x⌉` to the
    // upper one's `⌊x⌋`.
    let edges = |t: &[u32; 3]| {
        let corners = t.map(|v| {
            let p = wall.positions[v as usize];
            let x = (p.z - a) / step;
            (p, ceil_i64(x), floor_i64(x))
        });
        [(0, 1), (1, 2), (2, 0)].map(|(i, j)| {
            let ((p, p_up, p_down), (q, q_up, q_down)) = (corners[i], corners[j]);
            if p.z.is_nan() || q.z.is_nan() || p.z == q.z {
                return (1, 0, p, q);
            }
            let (k0, k1) = if p.z < q.z {
                (p_up, q_down)
            } else {
                (q_up, p_down)
            };
            if k1 < 0 {
                return (1, 0, p, q);
            }
            (k0.max(0) as usize, (k1 as usize).min(rows - 1), p, q)
        })
    };
    // Each chunk's first crossing of every row in its part (`rows + 1` offsets, the last
    // the part's length).
    let starts: Vec<Vec<usize>> = wall
        .triangles
        .par_chunks(chunk)
        .map(|tris| {
            let mut diff = vec![0isize; rows + 1];
            for t in tris {
                for (k0, k1, _, _) in edges(t) {
                    if k0 <= k1 {
                        diff[k0] += 1;
                        diff[k1 + 1] -= 1;
                    }
                }
            }
            let (mut run, mut at) = (0isize, 0usize);
            let mut starts = Vec::with_capacity(rows + 1);
            for d in &diff[..rows] {
                starts.push(at);
                run += d;
                at += run as usize;
            }
            starts.push(at);
            starts
        })
        .collect();
    let total = starts.iter().map(|s| s[rows]).sum();
    let mut radii = vec![0.0f64; total];
    let mut parts: Vec<&mut [f64]> = Vec::with_capacity(starts.len());
    let mut rest = radii.as_mut_slice();
    for s in &starts {
        let (part, after) = rest.split_at_mut(s[rows]);
        parts.push(part);
        rest = after;
    }
    parts
        .into_par_iter()
        .zip(wall.triangles.par_chunks(chunk))
        .zip(&starts)
        .for_each(|((part, tris), starts)| {
            let mut next = starts[..rows].to_vec();
            for t in tris {
                for (k0, k1, p, q) in edges(t) {
                    for (k, slot) in next.iter_mut().enumerate().take(k1 + 1).skip(k0) {
                        let h = height(k);
                        let s = (h - p.z) / (q.z - p.z);
                        let x = p + s * (q - p);
                        part[*slot] = x.truncate().length();
                        *slot += 1;
                    }
                }
            }
        });
    let mut parts: Vec<&[f64]> = Vec::with_capacity(starts.len());
    let mut rest = radii.as_slice();
    for s in &starts {
        let (part, after) = rest.split_at(s[rows]);
        parts.push(part);
        rest = after;
    }
    (0..rows)
        .into_par_iter()
        .map_init(Vec::new, |row: &mut Vec<f64>, k| {
            row.clear();
            for (part, s) in parts.iter().zip(&starts) {
                row.extend_from_slice(&part[s[k]..s[k + 1]]);
            }
            median(row).map(|r| DVec2::new(r, height(k)))
        })
        .flatten()
        .collect()
}

/// Triangles per parallel work item of [`wall_profile`].
const CHUNK: usize = 32_768;

/// The median of `v` (the lower one of the middle two for an even count); `None` if empty.
fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mid = (v.len() - 1) / 2;
    v.select_nth_unstable_by(mid, f64::total_cmp);
    Some(v[mid])
}

/// Douglas–Peucker simplification of an open polyline: the kept points are a subsequence
/// (ends included) such that every dropped point lies within `tol` of the chord that
/// replaces it. `tol ≤ 0` keeps every point.
pub fn simplify(line: &[DVec2], tol: f64) -> Vec<DVec2> {
    if line.len() < 3 || tol.is_nan() || tol <= 0.0 {
        return line.to_vec();
    }
    let mut keep = vec![false; line.len()];
    keep[0] = true;
    keep[line.len() - 1] = true;
    let mut stack = vec![(0, line.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        let (a, b) = (line[i], line[j]);
        let mut worst = (0.0, i);
        for (k, p) in line.iter().enumerate().take(j).skip(i + 1) {
            let d = segment_distance(*p, a, b);
            if d > worst.0 {
                worst = (d, k);
            }
        }
        if worst.0 > tol {
            keep[worst.1] = true;
            stack.push((i, worst.1));
            stack.push((worst.1, j));
        }
    }
    line.iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}

/// Distance from `p` to the segment `a..b`.
fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + t * d - p).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::synth::{PotSpec, SampleKind, revolve, sample_spec};
    use crate::params::Side;
    use crate::segment::planes::select_side;

    /// The exact radius of `spec` at `h` (its profile is piecewise linear in `(h, r)`).
    fn exact(spec: &PotSpec, h: f64) -> f64 {
        let line: Vec<DVec2> = spec.profile.iter().map(|p| DVec2::new(p.y, p.x)).collect();
        radius_at(&line, h)
    }

    fn walls(mesh: &Mesh) -> (Mesh, Mesh) {
        (
            select_side(mesh, Side::Outer, 10.0),
            select_side(mesh, Side::Inner, 10.0),
        )
    }

    #[test]
    fn sample_profiles_match_the_exact_ones() {
        for kind in SampleKind::ALL {
            let (spec, _, _) = sample_spec(kind);
            let mesh = revolve(&spec, &|_, _| [200, 200, 200]);
            let (outer, inner) = walls(&mesh);
            let p = profile(&outer, &inner, 400, 0.0, 0.05);
            assert!(p.inner.is_empty(), "{kind:?} has one surface only");
            assert!(p.foot_ring.is_empty());
            let h_max = spec.profile.last().map_or(0.0, |q| q.x);
            let (lo, hi) = p.height_range();
            assert!(
                lo.abs() < 1e-6 && (hi - h_max).abs() < 1e-6,
                "{kind:?}: {lo}..{hi}"
            );
            // Every crossing lies between r·cos(π/m) and r: the median too.
            let chord = 1.0 - (std::f64::consts::PI / spec.around as f64).cos();
            for q in &p.outer {
                let r = exact(&spec, q.y);
                assert!(
                    q.x <= r + 1e-9 && q.x >= r * (1.0 - chord) - 1e-9,
                    "{kind:?} at h {}: {} vs {r}",
                    q.y,
                    q.x
                );
            }
            assert_eq!(p.outer.len(), 400);
            // Simplified to 0.05 units, it stays within that (plus the chord) everywhere.
            let s = profile(&outer, &inner, 400, 0.05, 0.05);
            assert!(
                s.outer.len() < p.outer.len() / 4,
                "{} points",
                s.outer.len()
            );
            for k in 0..=1000 {
                let h = h_max * k as f64 / 1000.0;
                let r = exact(&spec, h);
                let got = s.outer_radius_at(h);
                assert!(
                    (got - r).abs() <= 0.05 + r * chord + 1e-6,
                    "{kind:?} at h {h}: {got} vs {r}"
                );
            }
        }
    }

    #[test]
    fn a_thick_walled_pot_has_a_closed_section() {
        // Outer wall r = 40 over 0..100 with a base; inner wall r = 35 over 5..100, facing in.
        let outer = revolve(
            &PotSpec {
                profile: vec![DVec2::new(0.0, 40.0), DVec2::new(100.0, 40.0)],
                around: 64,
                rings_per_span: 10,
                base: true,
                texture_size: (4, 4),
            },
            &|_, _| [0, 0, 0],
        );
        let mut inner = revolve(
            &PotSpec {
                profile: vec![
                    DVec2::new(5.0, 35.0),
                    DVec2::new(60.0, 30.0),
                    DVec2::new(100.0, 35.0),
                ],
                around: 64,
                rings_per_span: 10,
                base: false,
                texture_size: (4, 4),
            },
            &|_, _| [0, 0, 0],
        );
        for t in &mut inner.triangles {
            t.swap(1, 2);
        }
        let pot = Mesh::join(&[&outer, &inner]);
        let (o, i) = walls(&pot);
        let p = profile(&o, &i, 200, 0.01, 0.05);
        assert!(!p.inner.is_empty());
        let chord = 1.0 - (std::f64::consts::PI / 64.0).cos();
        for q in &p.outer {
            assert!((q.x - 40.0).abs() <= 40.0 * chord + 0.01, "{q}");
        }
        for q in &p.inner {
            let r = if q.y < 60.0 {
                35.0 - 5.0 * (q.y - 5.0) / 55.0
            } else {
                30.0 + 5.0 * (q.y - 60.0) / 40.0
            };
            assert!((q.x - r).abs() <= 35.0 * chord + 0.01, "{q} vs {r}");
        }
        let sec = p.section();
        assert_eq!(sec.len(), p.outer.len() + p.inner.len() + 2);
        assert!((sec[0] - DVec2::new(-p.outer[0].x, 0.0)).length() < 1e-6);
        // Closed along the base: the last two points are on the axis, at floor and foot.
        let n = sec.len();
        assert!((sec[n - 2] - DVec2::new(0.0, p.inner[0].y)).length() < 1e-12);
        assert!((sec[n - 1] - DVec2::new(0.0, 0.0)).length() < 1e-6);
        assert!((p.inner[0].y - 5.0).abs() < 1e-6);
        // The polygon's area: wall and base of the half section.
        let area: f64 = (0..n)
            .map(|k| sec[k].perp_dot(sec[(k + 1) % n]))
            .sum::<f64>()
            .abs()
            * 0.5;
        // Outer rectangle 40 × 100 minus the cavity (trapezoids 5..60 and 60..100).
        let expected = 4000.0 - (55.0 * 32.5 + 40.0 * 32.5);
        assert!((area - expected).abs() < 5.0, "{area} vs {expected}");
        // The silhouette starts and ends on the axis.
        let sil = p.silhouette();
        assert_eq!(sil[0].x, 0.0);
        assert_eq!(sil[sil.len() - 1].x, 0.0);
    }

    /// A closed jar scanned from outside: its inside seen only through the mouth (a neck
    /// r = 28 from 170 to 200 under a lip 1.5 mm thick) and a patch of inward faces far below
    /// (a relief's undercut at 100–110 mm). The section is open: the lip's wall alone, down to
    /// where it thickens, and the outer wall below it as a line from the foot.
    #[test]
    fn a_jar_seen_inside_through_its_mouth_has_an_open_section() {
        let ring = |profile: Vec<DVec2>, base: bool, facing_in: bool| {
            let mut m = revolve(
                &PotSpec {
                    profile,
                    around: 64,
                    rings_per_span: 10,
                    base,
                    texture_size: (4, 4),
                },
                &|_, _| [0, 0, 0],
            );
            if facing_in {
                for t in &mut m.triangles {
                    t.swap(1, 2);
                }
            }
            m
        };
        // Outer: a body r = 60 up to 150, a shoulder in to r = 29.5 at 190, a neck to 200.
        let outer = ring(
            vec![
                DVec2::new(0.0, 40.0),
                DVec2::new(60.0, 60.0),
                DVec2::new(150.0, 60.0),
                DVec2::new(190.0, 29.5),
                DVec2::new(200.0, 29.5),
            ],
            true,
            false,
        );
        let neck = ring(
            vec![DVec2::new(170.0, 28.0), DVec2::new(200.0, 28.0)],
            false,
            true,
        );
        let undercut = ring(
            vec![DVec2::new(100.0, 58.0), DVec2::new(110.0, 58.0)],
            false,
            true,
        );
        let pot = Mesh::join(&[&outer, &neck, &undercut]);
        let (o, i) = walls(&pot);
        let p = profile(&o, &i, 400, 0.01, 0.05);
        assert!(p.open, "{:?}", p.inner);
        assert!(p.foot_ring.is_empty(), "the undercut stands on nothing");
        // The lip's wall: thickness 1.5 at the rim, 4.5 at most, so down to about 186 mm.
        let lowest = p.inner[0].y;
        assert!(lowest > 180.0 && lowest < 192.0, "{lowest}");
        let sec = p.section();
        assert!(
            sec.iter().all(|q| q.y >= lowest - 1e-9 && q.x <= 0.0),
            "{sec:?}"
        );
        assert!((sec[0].y - lowest).abs() < 1e-9);
        // Below it, the outer wall from the axis at the foot up to the section.
        let below = p.below_section();
        assert_eq!(below[0], DVec2::new(0.0, p.outer[0].y));
        let last = below[below.len() - 1];
        assert!((last.y - lowest).abs() < 1e-9 && (last.x - sec[0].x).abs() < 1e-9);
        // A pot with its whole inside has a closed section and nothing below it.
        let full = ring(
            vec![
                DVec2::new(5.0, 38.0),
                DVec2::new(60.0, 58.0),
                DVec2::new(150.0, 58.0),
                DVec2::new(190.0, 28.0),
                DVec2::new(200.0, 28.0),
            ],
            false,
            true,
        );
        let (o, i) = walls(&Mesh::join(&[&outer, &full]));
        let p = profile(&o, &i, 400, 0.01, 0.05);
        assert!(!p.open && p.below_section().is_empty());
    }

    #[test]
    fn a_foot_ring_closes_the_section_under_the_base() {
        // Outer: the ring's outside r 30 for h 0..5, then the wall out to r 60 at h 50.
        // Inner-facing: the ring's inside r 25 for h 0..4; the interior r 20 at h 8 to r 55.
        let spec = |profile: Vec<DVec2>| PotSpec {
            profile,
            around: 64,
            rings_per_span: 10,
            base: false,
            texture_size: (4, 4),
        };
        let paint = |_: f64, _: f64| [0, 0, 0];
        let outer = revolve(
            &spec(vec![
                DVec2::new(0.0, 30.0),
                DVec2::new(5.0, 30.0),
                DVec2::new(50.0, 60.0),
            ]),
            &paint,
        );
        let mut ring = revolve(
            &spec(vec![DVec2::new(0.0, 25.0), DVec2::new(4.0, 25.0)]),
            &paint,
        );
        let mut interior = revolve(
            &spec(vec![DVec2::new(8.0, 20.0), DVec2::new(50.0, 55.0)]),
            &paint,
        );
        for t in ring.triangles.iter_mut().chain(&mut interior.triangles) {
            t.swap(1, 2);
        }
        let pot = Mesh::join(&[&outer, &ring, &interior]);
        let (o, i) = walls(&pot);
        let p = profile(&o, &i, 500, 0.01, 0.05);
        assert!((p.foot_ring[0].y).abs() < 1e-6);
        assert!((p.foot_ring.last().map_or(0.0, |q| q.y) - 4.0).abs() < 0.11);
        assert!((p.inner[0] - DVec2::new(20.0, 8.0)).length() < 0.11);
        let sec = p.section();
        let n = sec.len();
        // … interior down to the floor, to the axis, down to the base's underside, out to the
        // ring's inside face and down it to the ground; closing along the ground to the outside.
        let k = p.outer.len() + p.inner.len();
        assert!((sec[k] - DVec2::new(0.0, p.inner[0].y)).length() < 1e-12);
        assert!((sec[k + 1].x).abs() < 1e-12 && (sec[k + 1].y - 4.0).abs() < 0.11);
        assert!(
            (sec[n - 1] - DVec2::new(-25.0, 0.0)).length() < 0.1,
            "{}",
            sec[n - 1]
        );
        assert!((sec[0] - DVec2::new(-30.0, 0.0)).length() < 0.1);
    }

    #[test]
    fn a_stray_facet_does_not_move_the_median() {
        let spec = PotSpec {
            profile: vec![DVec2::new(0.0, 30.0), DVec2::new(50.0, 30.0)],
            around: 48,
            rings_per_span: 5,
            base: false,
            texture_size: (4, 4),
        };
        let mut mesh = revolve(&spec, &|_, _| [0, 0, 0]);
        let k = mesh.positions.len() as u32;
        mesh.positions.extend([
            glam::DVec3::new(90.0, 0.0, 10.0),
            glam::DVec3::new(90.0, 1.0, 40.0),
            glam::DVec3::new(91.0, 0.0, 25.0),
        ]);
        mesh.uvs.extend([DVec2::ZERO; 3]);
        mesh.triangles.push([k, k + 1, k + 2]);
        let line = wall_profile(&mesh, 50);
        for q in &line {
            assert!((q.x - 30.0).abs() < 30.0 * 0.003, "{q}");
        }
    }

    /// The crossings' medians row by row as the definition says: every edge's crossing
    /// with every plane it spans pushed onto that row's list.
    fn medians_by_definition(wall: &Mesh, rows: usize, a: f64, step: f64) -> Vec<DVec2> {
        let mut radii: Vec<Vec<f64>> = vec![Vec::new(); rows];
        for t in &wall.triangles {
            for (i, j) in [(0, 1), (1, 2), (2, 0)] {
                let (p, q) = (wall.positions[t[i] as usize], wall.positions[t[j] as usize]);
                let (z0, z1) = (p.z.min(q.z), p.z.max(q.z));
                if z1 <= z0 {
                    continue;
                }
                // Rows k with z0 ≤ h_k ≤ z1, decided as `wall_profile` decides them.
                let (k0, k1) = (((z0 - a) / step).ceil(), ((z1 - a) / step).floor());
                for (k, slot) in radii.iter_mut().enumerate() {
                    if k0 <= k as f64 && k as f64 <= k1 {
                        let h = a + step * k as f64;
                        let s = (h - p.z) / (q.z - p.z);
                        slot.push((p + s * (q - p)).truncate().length());
                    }
                }
            }
        }
        radii
            .iter_mut()
            .enumerate()
            .filter_map(|(k, rs)| median(rs).map(|r| DVec2::new(r, a + step * k as f64)))
            .collect()
    }

    #[test]
    fn chunked_crossings_give_the_medians_of_the_definition() {
        for kind in SampleKind::ALL {
            let mesh = revolve(&sample_spec(kind).0, &|_, _| [0, 0, 0]);
            let (lo, hi) = mesh
                .positions
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.z), b.max(p.z))
                });
            let rows = 37;
            // Planes past both ends too (rows with no crossing are left out).
            let (a, step) = (lo - 3.0, (hi - lo + 6.0) / (rows - 1) as f64);
            let expected = medians_by_definition(&mesh, rows, a, step);
            assert!(expected.len() > rows / 2, "{kind:?}");
            for chunk in [1, 7, 100, 1 << 20] {
                assert_eq!(
                    crossing_medians(&mesh, rows, a, step, chunk),
                    expected,
                    "{kind:?}, chunks of {chunk}"
                );
            }
        }
    }

    #[test]
    fn simplify_keeps_the_ends_and_the_corners() {
        let line: Vec<DVec2> = (0..=20)
            .map(|k| {
                let x = k as f64;
                DVec2::new(x, if k <= 10 { 0.0 } else { x - 10.0 })
            })
            .collect();
        let s = simplify(&line, 1e-9);
        assert_eq!(s, vec![line[0], line[10], line[20]]);
        assert_eq!(simplify(&line, 0.0), line);
        assert!(wall_profile(&Mesh::default(), 10).is_empty());
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut []), None);
    }
}
