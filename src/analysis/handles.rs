//! Handles, spouts and lugs: the parts of a pot that stand off its surface of revolution.
//!
//! The paper's method unrolls a surface of revolution; a handle is not one, and unrolled on
//! the body's frustum it folds over the decoration and ruins the distortion figures. This stage
//! finds such parts on the aligned mesh (local coordinates, z = height, azimuth
//! `φ = atan2(y, x)`) so that the pipeline can leave them out of the views, the curve and the
//! rollout, and list them in the report.
//!
//! **Profile.** The heights are split into `S` slices and the azimuths into `A` sectors
//! (both from [`HandleParams`], fewer on small meshes so that a cell still holds triangles). In
//! every (slice, sector) cell the largest centroid radius is the outer wall there, or a handle;
//! the *profile* of a slice, `R(k)`, is the median of those maxima over the slice's non-empty
//! sectors, so parts covering less than half the circumference do not move it. Slices with
//! fewer than a quarter of their sectors filled take the profile of the nearest full slice.
//!
//! **Offset.** A triangle with centroid `g` (radius `ρ = |g.xy|`, in slice `k`) stands off by
//! `d = ρ − max(R(k−1), R(k), R(k+1))`: the envelope of three slices keeps the body's own
//! facets at a steep change of profile (a flange, a foot ring) from counting. Only outward
//! offsets count: the inner wall and the inside of the mouth are never handles.
//!
//! **Hysteresis.** With `r = max_k R(k)`, triangles with `d > weak_frac · r` are *candidates*;
//! candidates joined through shared (welded) vertices form regions, and a region is a handle
//! when one of its triangles stands off by more than `strong_frac · r` and its area is at
//! least `min_area_frac` of the mesh's. So a handle's roots, which are close to the wall, go
//! with it, while relief and scan noise (small offsets everywhere) are left alone.
//!
//! **Separate parts.** A modelled handle or spout is often a separate mesh pushed into the body,
//! whose buried part does not stand off at all. A connected component other than the largest
//! that touches a handle and covers less than `max_coverage` of the sectors is taken whole.
//!
//! Vertices are welded by position (to `weld_frac` of the bounding-box diagonal) before any
//! connectivity is taken, so unwelded texture seams do not split a handle or the body. Meshes
//! with fewer than [`MIN_TRIANGLES`] triangles are too coarse to tell a handle from the body:
//! nothing is flagged.

use crate::mesh::Mesh;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Below this many triangles no handle is looked for.
pub const MIN_TRIANGLES: usize = 200;

/// Tunables of [`detect_handles`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandleParams {
    /// Height slices of the profile (at most; fewer on small meshes).
    pub slices: usize,
    /// Azimuth sectors (at most; fewer on small meshes).
    pub sectors: usize,
    /// Offset, as a fraction of the largest profile radius, that makes a triangle a candidate.
    pub weak_frac: f64,
    /// Offset, as a fraction of the largest profile radius, that a handle must reach somewhere.
    pub strong_frac: f64,
    /// Smallest handle, as a fraction of the mesh's area.
    pub min_area_frac: f64,
    /// A separate part touching a handle is taken whole when it covers less than this
    /// fraction of the sectors.
    pub max_coverage: f64,
    /// Vertices closer than this fraction of the bounding-box diagonal are the same vertex.
    pub weld_frac: f64,
}

impl Default for HandleParams {
    fn default() -> Self {
        HandleParams {
            slices: 96,
            sectors: 72,
            weak_frac: 0.03,
            strong_frac: 0.10,
            min_area_frac: 0.002,
            max_coverage: 0.5,
            weld_frac: 1e-7,
        }
    }
}

/// One handle (or spout, lug, separate ornament) left out of the rollout.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Handle {
    /// Triangles of the aligned mesh it is made of.
    pub triangles: usize,
    /// Surface area, squared model units.
    pub area: f64,
    /// Lowest and highest corner, model units from the foot.
    pub height_range: [f64; 2],
    /// Azimuth range of its corners about the axis, degrees counter-clockwise from the seam
    /// direction: `[from, to]` with `from` in `0..360` and `to ≥ from` (above 360 when it
    /// spans the seam); the smallest such arc.
    pub angle_range_deg: [f64; 2],
    /// Largest outward offset of a centroid from the profile, model units.
    pub max_offset: f64,
    /// A separate connected part of the mesh (a modelled handle), not grown out of the body.
    pub separate: bool,
}

/// What [`detect_handles`] found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Handles {
    /// Per triangle of the aligned mesh: is it part of a handle?
    pub flagged: Vec<bool>,
    /// The handles, largest area first.
    pub handles: Vec<Handle>,
}

impl Handles {
    /// Number of flagged triangles.
    pub fn count(&self) -> usize {
        self.flagged.iter().filter(|&&f| f).count()
    }

    /// Is triangle `t` part of a handle? (`false` for an index out of range.)
    pub fn is_flagged(&self, t: usize) -> bool {
        self.flagged.get(t).copied().unwrap_or(false)
    }
}

/// The warning saying how many handles were left out and how much of the mesh they
/// are (`triangles` = the mesh's triangle count).
pub fn summary(found: &Handles, triangles: usize) -> crate::Warning {
    crate::Warning::Handles {
        parts: found.handles.len(),
        flagged: found.count(),
        triangles,
    }
}

/// Finds the handles of `aligned` (local coordinates of the axis frame, z = height); see the
/// module documentation for the method. Triangles with an index out of range or a corner that
/// is not finite are never flagged.
pub fn detect_handles(aligned: &Mesh, params: &HandleParams) -> Handles {
    detect_handles_welded(aligned, params, None)
}

/// [`detect_handles`] with the vertices already welded by
/// `weld_vertices(aligned, params.weld_frac)` (the pipeline shares one welding with the hole
/// count), or welded here when `weld` is `None`.
pub(crate) fn detect_handles_welded(
    aligned: &Mesh,
    params: &HandleParams,
    weld: Option<&Weld>,
) -> Handles {
    let n = aligned.triangles.len();
    let mut out = Handles {
        flagged: vec![false; n],
        handles: Vec::new(),
    };
    if n < MIN_TRIANGLES {
        return out;
    }
    let Some(tris) = triangle_data(aligned) else {
        return out;
    };
    // The usable triangles are `tris.iter().flatten()` (walked again where needed rather than
    // collected: 16 MB of references at 2 M triangles).
    let n_valid = tris.iter().flatten().count();
    // The lowest and highest corner of the usable triangles (min and max are exact in any
    // order, so the chunks are folded in parallel).
    let (h_min, h_max) = aligned
        .triangles
        .par_iter()
        .zip(&tris)
        .filter(|(_, t)| t.is_some())
        .filter_map(|(tri, _)| corner_z_range(aligned, tri))
        .fold(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |a, [lo, hi]| (a.0.min(lo), a.1.max(hi)),
        )
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    let span = h_max - h_min;
    if span.is_nan() || span <= 0.0 || n_valid < MIN_TRIANGLES {
        return out;
    }
    // About four triangles per cell on the outer wall (half the mesh, say): cells ≈ n / 8.
    let cells = (n_valid / 8).max(16);
    let sectors = ((cells as f64).sqrt() as usize).clamp(8, params.sectors.max(8));
    let slices = (cells / sectors).clamp(4, params.slices.max(4));
    let slice_of = |z: f64| (((z - h_min) / span * slices as f64) as usize).min(slices - 1);
    let sector_of = |phi: f64| ((phi.rem_euclid(TAU) / TAU * sectors as f64) as usize) % sectors;

    // Per (slice, sector): the largest centroid radius.
    let mut cell_max = vec![f64::NEG_INFINITY; slices * sectors];
    for t in tris.iter().flatten() {
        let c = slice_of(t.z) * sectors + sector_of(t.phi);
        cell_max[c] = cell_max[c].max(t.rho);
    }
    let mut profile: Vec<Option<f64>> = cell_max
        .chunks(sectors)
        .map(|row| {
            let mut filled: Vec<f64> = row.iter().copied().filter(|r| r.is_finite()).collect();
            if filled.len() * 4 < sectors {
                return None;
            }
            filled.sort_by(f64::total_cmp);
            Some(filled[filled.len() / 2])
        })
        .collect();
    fill_nearest(&mut profile);
    let profile: Vec<f64> = profile.into_iter().map(|r| r.unwrap_or(0.0)).collect();
    let r_scale = profile.iter().copied().fold(0.0f64, f64::max);
    if r_scale.is_nan() || r_scale <= 0.0 {
        return out;
    }
    let envelope: Vec<f64> = (0..slices)
        .map(|k| {
            let lo = k.saturating_sub(1);
            let hi = (k + 1).min(slices - 1);
            profile[lo..=hi].iter().copied().fold(0.0f64, f64::max)
        })
        .collect();
    let offset: Vec<f64> = tris
        .iter()
        .map(|t| {
            t.as_ref()
                .map_or(f64::NEG_INFINITY, |t| t.rho - envelope[slice_of(t.z)])
        })
        .collect();
    let weak = params.weak_frac * r_scale;
    let strong = params.strong_frac * r_scale;

    // Connectivity over welded vertices: the whole mesh, and the candidates alone.
    let own;
    let weld = match weld {
        Some(w) => w,
        None => {
            own = weld_vertices(aligned, params.weld_frac);
            &own
        }
    };
    // (The candidates have valid triangles: an invalid one's offset is −∞.)
    let mut cand = UnionFind::new(weld.count);
    for (t, tri) in aligned.triangles.iter().enumerate() {
        if offset[t] > weak {
            let [a, b, c] = tri.map(|v| weld.id[v as usize]);
            cand.union(a, b);
            cand.union(b, c);
        }
    }
    let root = |uf: &mut UnionFind, t: usize| uf.find(weld.id[aligned.triangles[t][0] as usize]);

    // Candidate regions: area and whether they reach the strong offset.
    let total_area: f64 = tris.iter().flatten().map(|t| t.area).sum();
    // Indexed by the region's root (a welded vertex id); the candidate roots are computed once.
    let cand_root: Vec<u32> = (0..n)
        .map(|t| {
            if offset[t] > weak {
                root(&mut cand, t)
            } else {
                u32::MAX
            }
        })
        .collect();
    let mut regions: Vec<(f64, bool)> = vec![(0.0, false); weld.count];
    for t in 0..n {
        if offset[t] > weak {
            let e = &mut regions[cand_root[t] as usize];
            e.0 += tris[t].as_ref().map_or(0.0, |t| t.area);
            e.1 |= offset[t] > strong;
        }
    }
    let min_area = params.min_area_frac * total_area;
    let is_handle = |&(area, strong): &(f64, bool)| strong && area >= min_area;
    for (t, &d) in offset.iter().enumerate() {
        if d > weak && is_handle(&regions[cand_root[t] as usize]) {
            out.flagged[t] = true;
        }
    }

    // Separate parts: the largest by area is the body; a smaller one that touches a handle
    // and covers few sectors is taken whole. With no handle so far no part touches one, so
    // nothing more can be flagged and there is nothing to group: the mesh's connectivity (a
    // union–find pass over every triangle) is only built when a handle was found.
    if !out.flagged.contains(&true) {
        return out;
    }
    let mut whole = UnionFind::new(weld.count);
    for (t, tri) in aligned.triangles.iter().enumerate() {
        if tris[t].is_some() {
            let [a, b, c] = tri.map(|v| weld.id[v as usize]);
            whole.union(a, b);
            whole.union(b, c);
        }
    }
    // Parts by root, in order of first appearance (`slot[root]`).
    let whole_root: Vec<u32> = (0..n)
        .map(|t| {
            if tris[t].is_some() {
                root(&mut whole, t)
            } else {
                u32::MAX
            }
        })
        .collect();
    let mut slot = vec![u32::MAX; weld.count];
    let mut parts: Vec<Part> = Vec::new();
    for (t, tri) in tris.iter().enumerate() {
        let Some(tri) = tri else { continue };
        let r = whole_root[t] as usize;
        if slot[r] == u32::MAX {
            slot[r] = parts.len() as u32;
            parts.push(Part {
                sectors: vec![false; sectors],
                ..Part::default()
            });
        }
        let p = &mut parts[slot[r] as usize];
        p.area += tri.area;
        p.sectors[sector_of(tri.phi)] = true;
        p.touches_handle |= out.flagged[t];
    }
    let body = parts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.area.total_cmp(&b.1.area))
        .map(|(k, _)| k);
    let taken: Vec<bool> = parts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            Some(k) != body
                && p.touches_handle
                && (p.sectors.iter().filter(|&&s| s).count() as f64)
                    < params.max_coverage * sectors as f64
        })
        .collect();
    let is_taken = |t: usize| tris[t].is_some() && taken[slot[whole_root[t] as usize] as usize];
    for t in 0..n {
        if is_taken(t) {
            out.flagged[t] = true;
        }
    }

    // Group the flagged triangles into handles (connected through flagged triangles).
    let mut groups = UnionFind::new(weld.count);
    for t in (0..n).filter(|&t| out.flagged[t]) {
        let [a, b, c] = aligned.triangles[t].map(|v| weld.id[v as usize]);
        groups.union(a, b);
        groups.union(b, c);
    }
    let mut acc: HashMap<u32, Acc> = HashMap::new();
    for t in (0..n).filter(|&t| out.flagged[t]) {
        let Some(tri) = &tris[t] else { continue };
        let g = acc.entry(root(&mut groups, t)).or_default();
        g.triangles += 1;
        g.area += tri.area;
        if let Some([lo, hi]) = corner_z_range(aligned, &aligned.triangles[t]) {
            g.z_min = g.z_min.min(lo);
            g.z_max = g.z_max.max(hi);
        }
        g.max_offset = g.max_offset.max(offset[t]);
        g.separate |= is_taken(t);
        g.phis.extend(aligned.triangles[t].map(|v| {
            let p = aligned.positions[v as usize];
            p.y.atan2(p.x).rem_euclid(TAU)
        }));
    }
    out.handles = acc
        .into_values()
        .map(|g| Handle {
            triangles: g.triangles,
            area: g.area,
            height_range: [g.z_min, g.z_max],
            angle_range_deg: smallest_arc_deg(g.phis),
            max_offset: g.max_offset.max(0.0),
            separate: g.separate,
        })
        .collect();
    out.handles.sort_by(|a, b| b.area.total_cmp(&a.area));
    out
}

/// What the detection needs of one triangle.
#[derive(Clone, Copy, Debug)]
struct Tri {
    /// Height of the centroid.
    z: f64,
    /// Distance of the centroid from the axis.
    rho: f64,
    /// Azimuth of the centroid, radians.
    phi: f64,
    area: f64,
}

/// The lowest and the highest corner height of `tri`, or `None` when an index is out of range.
#[inline]
fn corner_z_range(mesh: &Mesh, tri: &[u32; 3]) -> Option<[f64; 2]> {
    let [a, b, c] = [
        mesh.positions.get(tri[0] as usize)?.z,
        mesh.positions.get(tri[1] as usize)?.z,
        mesh.positions.get(tri[2] as usize)?.z,
    ];
    Some([a.min(b).min(c), a.max(b).max(c)])
}

/// Per triangle, its data, or `None` when an index is out of range or a corner not finite.
/// `None` overall when the mesh has no usable triangle.
fn triangle_data(mesh: &Mesh) -> Option<Vec<Option<Tri>>> {
    let tris: Vec<Option<Tri>> = mesh
        .triangles
        .par_iter()
        .map(|tri| {
            let [a, b, c] = tri.map(|v| mesh.positions.get(v as usize).copied());
            let (a, b, c) = (a?, b?, c?);
            if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                return None;
            }
            let centroid = (a + b + c) / 3.0;
            Some(Tri {
                z: centroid.z,
                rho: centroid.truncate().length(),
                phi: centroid.y.atan2(centroid.x),
                area: 0.5 * (b - a).cross(c - a).length(),
            })
        })
        .collect();
    tris.iter().any(Option::is_some).then_some(tris)
}

/// Replaces every `None` by the nearest `Some` (the lower one on a tie); all `None` stays.
fn fill_nearest(v: &mut [Option<f64>]) {
    let known: Vec<usize> = (0..v.len()).filter(|&k| v[k].is_some()).collect();
    if known.is_empty() {
        return;
    }
    for k in 0..v.len() {
        if v[k].is_none() {
            let j = known.partition_point(|&j| j < k);
            let below = j.checked_sub(1).map(|i| known[i]);
            let above = known.get(j).copied();
            let pick = match (below, above) {
                (Some(b), Some(a)) => {
                    if k - b <= a - k {
                        b
                    } else {
                        a
                    }
                }
                (Some(b), None) => b,
                (None, Some(a)) => a,
                (None, None) => continue,
            };
            v[k] = v[pick];
        }
    }
}

/// The smallest arc (degrees) containing every azimuth of `phis` (radians in `0..2π`):
/// `[from, to]` with `from` in `0..360` and `to ≥ from`.
fn smallest_arc_deg(mut phis: Vec<f64>) -> [f64; 2] {
    phis.retain(|p| p.is_finite());
    phis.sort_by(f64::total_cmp);
    let (Some(&first), Some(&last)) = (phis.first(), phis.last()) else {
        return [0.0, 0.0];
    };
    // The arc starts just after the largest gap between consecutive azimuths.
    let (mut gap, mut start) = (first + TAU - last, 0usize);
    for k in 1..phis.len() {
        let g = phis[k] - phis[k - 1];
        if g > gap {
            gap = g;
            start = k;
        }
    }
    let from = phis[start];
    let width = TAU - gap;
    [from.to_degrees(), (from + width).to_degrees()]
}

#[derive(Default)]
struct Part {
    area: f64,
    sectors: Vec<bool>,
    touches_handle: bool,
}

struct Acc {
    triangles: usize,
    area: f64,
    z_min: f64,
    z_max: f64,
    max_offset: f64,
    separate: bool,
    phis: Vec<f64>,
}

impl Default for Acc {
    fn default() -> Self {
        Acc {
            triangles: 0,
            area: 0.0,
            z_min: f64::INFINITY,
            z_max: f64::NEG_INFINITY,
            max_offset: f64::NEG_INFINITY,
            separate: false,
            phis: Vec::new(),
        }
    }
}

/// Welded vertex ids: `id[v]` for every vertex, `count` distinct.
pub(crate) struct Weld {
    pub(crate) id: Vec<u32>,
    pub(crate) count: usize,
}

/// Gives vertices whose positions round to the same cell of side `frac` × the bounding-box
/// diagonal the same id (non-finite positions each get their own).
pub(crate) fn weld_vertices(mesh: &Mesh, frac: f64) -> Weld {
    let cell = mesh
        .bounds()
        .map_or(1.0, |(lo, hi)| (hi - lo).length() * frac)
        .max(f64::MIN_POSITIVE);
    // Sort the vertices by cell (non-finite ones each in a cell of their own, after the
    // rest); a run of one cell is one welded vertex, numbered by the order of the run's first
    // vertex in the mesh (as a single sequential pass with a map would number them).
    let n = mesh.positions.len();
    let mut order: Vec<(Option<[i64; 3]>, u32)> = mesh
        .positions
        .par_iter()
        .enumerate()
        .map(|(v, p)| {
            let key = p.is_finite().then(|| {
                let q = *p / cell;
                // `rounding::round` is `f64::round` bit for bit, without the libm call.
                [q.x, q.y, q.z].map(|c| crate::util::rounding::round(c) as i64)
            });
            (key, v as u32)
        })
        .collect();
    order.par_sort_unstable_by(|x, y| match (&x.0, &y.0) {
        (Some(a), Some(b)) => a.cmp(b).then(x.1.cmp(&y.1)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => x.1.cmp(&y.1),
    });
    // `first[v]`: the first vertex of v's cell; the runs are sorted by index inside.
    let mut first = vec![0u32; n];
    let mut is_first = vec![false; n];
    for run in order.chunk_by(|x, y| x.0.is_some() && x.0 == y.0) {
        let f = run[0].1;
        is_first[f as usize] = true;
        for &(_, v) in run {
            first[v as usize] = f;
        }
    }
    let mut rank = vec![0u32; n];
    let mut count = 0u32;
    for (v, &f) in is_first.iter().enumerate() {
        if f {
            rank[v] = count;
            count += 1;
        }
    }
    let id: Vec<u32> = first.iter().map(|&f| rank[f as usize]).collect();
    Weld {
        id,
        count: count as usize,
    }
}

/// Union–find with path halving and union by size.
struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a as usize] < self.size[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::axis::{AxisParams, estimate_axis};
    use crate::mesh::synth::{SampleKind, add_noise, loop_handle, sample, transform};
    use glam::DVec3;

    /// The sample vase with a loop handle at azimuth 1 rad, joined as a separate part; the
    /// handle's triangles are the last ones.
    fn vase_with_handle() -> (Mesh, usize) {
        let (vase, _) = sample(SampleKind::Vase);
        let body = vase.triangles.len();
        let handle = loop_handle(&vase, 56.0, 110.0, 1.0, 30.0, 5.0, 16, 40);
        (Mesh::join(&[&vase, &handle]), body)
    }

    /// (precision, recall) of `found` against the triangles `truth` says.
    fn precision_recall(found: &Handles, truth: impl Fn(usize) -> bool) -> (f64, f64) {
        let n = found.flagged.len();
        let tp = (0..n).filter(|&t| found.flagged[t] && truth(t)).count() as f64;
        let flagged = found.count() as f64;
        let real = (0..n).filter(|&t| truth(t)).count() as f64;
        (tp / flagged.max(1.0), tp / real.max(1.0))
    }

    /// The welding by a sequential pass over the vertices with a map (the definition).
    fn weld_by_map(mesh: &Mesh, frac: f64) -> Vec<u32> {
        let cell = mesh
            .bounds()
            .map_or(1.0, |(lo, hi)| (hi - lo).length() * frac)
            .max(f64::MIN_POSITIVE);
        let mut map = HashMap::new();
        let mut next = 0u32;
        let mut fresh = || {
            next += 1;
            next - 1
        };
        mesh.positions
            .iter()
            .map(|p| match p.is_finite() {
                true => *map
                    .entry((*p / cell).round().as_i64vec3().to_array())
                    .or_insert_with(&mut fresh),
                false => fresh(),
            })
            .collect()
    }

    #[test]
    fn weld_numbers_cells_by_first_vertex() {
        let mut mesh = sample(SampleKind::Vase).0;
        // Duplicates (exact and within the cell), non-finite vertices, out of order.
        let p = mesh.positions.clone();
        mesh.positions.push(p[5]);
        mesh.positions.insert(3, DVec3::NAN);
        mesh.positions.push(p[0] + DVec3::splat(1e-12));
        mesh.positions.push(DVec3::new(f64::INFINITY, 0.0, 0.0));
        mesh.positions.insert(0, p[7]);
        let w = weld_vertices(&mesh, 1e-7);
        let want = weld_by_map(&mesh, 1e-7);
        assert_eq!(w.id, want);
        assert_eq!(w.count, *want.iter().max().unwrap() as usize + 1);
        assert!(w.count < mesh.positions.len());
        assert!(weld_vertices(&Mesh::default(), 1e-7).id.is_empty());
    }

    #[test]
    fn a_plain_pot_has_no_handles_even_with_noise() {
        for kind in SampleKind::ALL {
            let (m, _) = sample(kind);
            let noisy = add_noise(&m, 0.3, 11);
            for mesh in [&m, &noisy] {
                let h = detect_handles(mesh, &HandleParams::default());
                assert_eq!(h.count(), 0, "{kind:?}: {:?}", h.handles);
            }
        }
    }

    #[test]
    fn a_loop_handle_is_found_whole_and_nothing_else() {
        let (m, body) = vase_with_handle();
        let h = detect_handles(&m, &HandleParams::default());
        let (p, r) = precision_recall(&h, |t| t >= body);
        eprintln!(
            "separate loop handle: precision {p:.4}, recall {r:.4}, {:?}",
            h.handles
        );
        assert_eq!(h.handles.len(), 1);
        assert!(p == 1.0 && r == 1.0);
        let handle = &h.handles[0];
        assert!(handle.separate);
        // Centre line from h = 80 to 140, tube radius 5.
        assert!((handle.height_range[0] - 75.0).abs() < 0.5, "{handle:?}");
        assert!((handle.height_range[1] - 145.0).abs() < 0.5, "{handle:?}");
        // Azimuth 1 rad = 57.3°, half-width asin(5 / 56) at the ends at least.
        let mid = 0.5 * (handle.angle_range_deg[0] + handle.angle_range_deg[1]);
        assert!((mid - 1f64.to_degrees()).abs() < 0.5, "{handle:?}");
        // The loop reaches 56 + 30 + 5 = 91 mm from the axis where the wall is at 56 mm.
        assert!((handle.max_offset - 35.0).abs() < 2.0, "{handle:?}");
    }

    #[test]
    fn a_lug_grown_out_of_the_wall_is_found_with_its_roots() {
        // Push the vase's wall out by up to 12 mm in a patch around azimuth 3 rad, h 60..100
        // (a moulded lug, connected to the body through its own vertices).
        let (mut m, _) = sample(SampleKind::Vase);
        let bump = |p: DVec3| {
            let dphi = (p.y.atan2(p.x) - 3.0 + std::f64::consts::PI).rem_euclid(TAU)
                - std::f64::consts::PI;
            let s = (1.0 - (dphi / 0.3).powi(2)).max(0.0)
                * (1.0 - ((p.z - 80.0) / 20.0).powi(2)).max(0.0);
            12.0 * s
        };
        let base_r = |p: DVec3| p.truncate().length();
        let mut moved = vec![0.0; m.positions.len()];
        for (k, p) in m.positions.iter_mut().enumerate() {
            let d = bump(*p);
            if base_r(*p) > 1.0 && d > 0.0 {
                let radial = p.truncate().normalize();
                *p += DVec3::new(radial.x, radial.y, 0.0) * d;
                moved[k] = d;
            }
        }
        let h = detect_handles(&m, &HandleParams::default());
        // Precision against the whole lug (a corner moved at all), recall against its core
        // (every corner pushed out by more than 2 mm).
        let lug = |t: usize| m.triangles[t].iter().any(|&v| moved[v as usize] > 0.0);
        let core = |t: usize| m.triangles[t].iter().all(|&v| moved[v as usize] > 2.0);
        let (p, _) = precision_recall(&h, lug);
        let (_, r) = precision_recall(&h, core);
        eprintln!("lug: precision {p:.3}, recall {r:.3}, {:?}", h.handles);
        assert_eq!(h.handles.len(), 1);
        assert!(!h.handles[0].separate);
        assert!(p == 1.0 && r > 0.9, "precision {p}, recall {r}");
    }

    #[test]
    fn the_axis_is_not_thrown_off_by_a_handle() {
        let (m, body) = vase_with_handle();
        let axis = DVec3::new(0.3, 1.0, -0.2).normalize();
        let rot = glam::DQuat::from_rotation_arc(DVec3::Z, axis);
        let (ax, angle) = rot.to_axis_angle();
        let moved = transform(&m, ax, angle, DVec3::new(5.0, -3.0, 12.0));
        let Some(est) = estimate_axis(&moved, &AxisParams::default()) else {
            panic!("no axis");
        };
        let err = est.direction.dot(axis).clamp(-1.0, 1.0).acos().to_degrees();
        eprintln!("axis error with a handle: {err:.4}°");
        assert!(err < 0.1, "axis off by {err}°");
        // And the handle is still found in the estimated frame.
        let frame = crate::analysis::axis::Frame::new(est.origin, est.direction, 0.0);
        let aligned = moved.map_positions(|p| frame.to_local(p));
        let h = detect_handles(&aligned, &HandleParams::default());
        let (p, r) = precision_recall(&h, |t| t >= body);
        eprintln!("in the estimated frame: precision {p:.4}, recall {r:.4}");
        assert!(p == 1.0 && r == 1.0);
    }

    #[test]
    fn small_meshes_are_left_alone() {
        let m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let h = detect_handles(&m, &HandleParams::default());
        assert_eq!(h.flagged, vec![false]);
        assert!(h.handles.is_empty());
        assert_eq!(
            detect_handles(&Mesh::default(), &HandleParams::default()).count(),
            0
        );
    }

    #[test]
    fn arcs_and_gaps() {
        let d = |v: f64| v.to_radians();
        let [a, b] = smallest_arc_deg(vec![d(350.0), d(10.0), d(5.0)]);
        assert!(
            (a - 350.0).abs() < 1e-9 && (b - 370.0).abs() < 1e-9,
            "{a} {b}"
        );
        let [a, b] = smallest_arc_deg(vec![d(20.0), d(40.0)]);
        assert!((a - 20.0).abs() < 1e-9 && (b - 40.0).abs() < 1e-9);
        let mut v = vec![None, Some(1.0), None, None, Some(4.0), None];
        fill_nearest(&mut v);
        assert_eq!(
            v,
            vec![
                Some(1.0),
                Some(1.0),
                Some(1.0),
                Some(4.0),
                Some(4.0),
                Some(4.0)
            ]
        );
    }
}
