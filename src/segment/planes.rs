//! Stage 6: cut the aligned mesh by horizontal planes (the paper's Figure 6) and pick a wall.

use crate::analysis::views::WallFaces;
use crate::mesh::Mesh;
use crate::params::Side;
use glam::DVec3;
use rayon::prelude::*;

use crate::segment::split::{self, Splitter};

/// Default tolerance of the cutting and seam stages, relative to the mesh size: a corner
/// within `REL_TOL × (bounding-box diagonal)` of a plane counts as lying on it.
pub const REL_TOL: f64 = 1e-9;

/// The absolute tolerance [`REL_TOL`] gives for `mesh` (model units; 0 for an empty mesh).
pub fn default_tolerance(mesh: &Mesh) -> f64 {
    diagonal(&mesh.positions).map_or(0.0, |d| REL_TOL * d)
}

/// Points per job of [`diagonal`].
const BOUNDS_CHUNK: usize = 32768;

/// The length of the diagonal `hi − lo` of [`Mesh::bounds`] of the points `p` (the same
/// value), in parallel chunks for many points. Each chunk folds from its first point as
/// `Mesh::bounds` does; without NaN coordinates the chunks' corners combine by `min`/`max`
/// to the sequential fold's corners (up to the sign of a zero, which the length does not
/// see). glam's `min`/`max` keep the right-hand value when a comparison fails, so a NaN
/// makes the fold depend on the order: then the points are folded in one sequential pass.
fn diagonal(p: &[DVec3]) -> Option<f64> {
    let fold = |c: &[DVec3]| -> Option<(DVec3, DVec3, bool)> {
        let first = *c.first()?;
        Some(c.iter().fold((first, first, false), |(lo, hi, nan), q| {
            (lo.min(*q), hi.max(*q), nan || q.is_nan())
        }))
    };
    let corners = if p.len() < 2 * BOUNDS_CHUNK {
        fold(p)
    } else {
        p.par_chunks(BOUNDS_CHUNK)
            .filter_map(fold)
            .reduce_with(|(l0, h0, n0), (l1, h1, n1)| (l0.min(l1), h0.max(h1), n0 || n1))
            .and_then(|c| if c.2 { fold(p) } else { Some(c) })
    };
    corners.map(|(lo, hi, _)| (hi - lo).length())
}

/// Keeps the triangles of the wall `side` (input and output in local coordinates, z = height).
///
/// For a triangle with corners `a, b, c`, normal `n = (b − a) × (c − a)` (length twice the
/// area) and centroid `g`, let `ρ = (g.x, g.y) / |(g.x, g.y)|` be the radial direction there:
///
/// - it is a **cap** — a flat foot's underside, a rim's top, a bowl's floor — when its normal is
///   within `cap_angle_deg` of the axis, `|n.z| ≥ |n| cos(cap_angle)`, or when it has no
///   area, or when its centroid is on the axis (`ρ` undefined). Caps belong to neither wall
///   and are left out of both;
/// - otherwise its radial component `s = n · ρ` (twice the area times the cosine) decides:
///   outer wall when `σ s ≥ 0`, inner wall when `σ s < 0`.
///
/// `σ = ±1` is the orientation of the mesh's winding: `σ = −1` when the area-weighted sum of
/// radial components over the non-cap triangles, `Σ s`, is negative (most of the area faces
/// the axis by winding, so the scan's winding is taken as reversed). Since the outer wall of a
/// vessel has more area than its inner wall, this holds whether or not the inside is scanned.
/// `cap_angle_deg` is clamped to `0..=90` (0: only exactly horizontal facets are caps).
/// Triangles keep their winding; attributes and materials are carried.
pub fn select_side(aligned: &Mesh, side: Side, cap_angle_deg: f64) -> Mesh {
    select_faces(aligned, &wall_faces(aligned, side, cap_angle_deg))
}

/// The triangles of `aligned` that `faces` shows (`faces.0[t] ≠ 0`): [`select_side`] of the
/// side `faces` was made for, from [`wall_faces`].
pub fn select_faces(aligned: &Mesh, faces: &WallFaces) -> Mesh {
    filter_triangles_par(aligned, |t| faces.0.get(t).is_some_and(|&f| f != 0))
}

/// The wall of [`select_side`] as the side views show it ([`WallFaces`]): per triangle of
/// `aligned`, `σ` (the winding's orientation) when the triangle is of the wall `side`, else 0.
/// The wall's visible face is the one its normal `σ·n` points out of: away from the axis on
/// the outer wall, toward it on the inner wall.
pub fn wall_faces(aligned: &Mesh, side: Side, cap_angle_deg: f64) -> WallFaces {
    faces(aligned, side, cap_angle_deg, false)
}

/// What the side views show ([`WallFaces`]): every triangle with area, from the side of its
/// normal `σ·n` (the winding's orientation of [`select_side`]): the pot's surface as seen
/// from outside, whichever wall or cap it is, never a face seen from behind (the far wall's
/// inside through a hole, the inner wall's back through a hole in the outer one).
pub fn view_faces(aligned: &Mesh, cap_angle_deg: f64) -> WallFaces {
    faces(aligned, Side::Outer, cap_angle_deg, true)
}

fn faces(aligned: &Mesh, side: Side, cap_angle_deg: f64, all: bool) -> WallFaces {
    let cap_cos = cap_angle_deg.clamp(0.0, 90.0).to_radians().cos();
    let radial: Vec<Result<f64, bool>> = (0..aligned.triangles.len())
        .into_par_iter()
        .with_min_len(8192)
        .map(|t| {
            let [a, b, c] = aligned.corners(t);
            let n = (b - a).cross(c - a);
            let len = n.length();
            let g = ((a + b + c) / 3.0).truncate();
            let r = g.length();
            let degenerate = len.is_nan() || len <= 0.0 || r.is_nan() || r <= 0.0;
            if degenerate || n.z.abs() >= len * cap_cos {
                // A cap (or a triangle centred on the axis) that has area.
                return Err(len > 0.0);
            }
            Ok(n.truncate().dot(g / r))
        })
        .collect();
    let sum: f64 = radial.iter().filter_map(|s| s.ok()).sum();
    let sigma: i8 = if sum < 0.0 { -1 } else { 1 };
    let keep = |s: Result<f64, bool>| match s {
        Err(area) => all && area,
        Ok(_) if all => true,
        Ok(s) => match side {
            Side::Outer => f64::from(sigma) * s >= 0.0,
            Side::Inner => f64::from(sigma) * s < 0.0,
        },
    };
    WallFaces(
        radial
            .par_iter()
            .with_min_len(8192)
            .map(|&s| if keep(s) { sigma } else { 0 })
            .collect(),
    )
}

/// [`Mesh::filter_triangles`] (the same mesh), with only the vertex numbering in order:
/// the kept triangles are found and the vertex data gathered in parallel.
pub(crate) fn filter_triangles_par(mesh: &Mesh, keep: impl Fn(usize) -> bool + Sync) -> Mesh {
    filter_triangles_par_used(mesh, keep).0
}

/// [`filter_triangles_par`], also returning, per vertex of the result, the vertex of `mesh`
/// it is.
pub(crate) fn filter_triangles_par_used(
    mesh: &Mesh,
    keep: impl Fn(usize) -> bool + Sync,
) -> (Mesh, Vec<u32>) {
    let (out, used, _) = filter_triangles_par_kept(mesh, keep);
    (out, used)
}

/// [`filter_triangles_par_used`], also returning the kept triangles (per triangle of the
/// result, the triangle of `mesh` it is).
pub(crate) fn filter_triangles_par_kept(
    mesh: &Mesh,
    keep: impl Fn(usize) -> bool + Sync,
) -> (Mesh, Vec<u32>, Vec<u32>) {
    let kept: Vec<u32> = (0..mesh.triangles.len())
        .into_par_iter()
        .with_min_len(8192)
        .filter(|&t| keep(t))
        .map(|t| t as u32)
        .collect();
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut used: Vec<u32> = Vec::with_capacity(kept.len().min(mesh.positions.len()));
    let triangles: Vec<[u32; 3]> = kept
        .iter()
        .map(|&t| {
            mesh.triangles[t as usize].map(|v| {
                let r = &mut remap[v as usize];
                if *r == u32::MAX {
                    *r = used.len() as u32;
                    used.push(v);
                }
                *r
            })
        })
        .collect();
    drop(remap);
    let out = Mesh {
        materials: mesh.materials.clone(),
        positions: gather(&mesh.positions, &used),
        uvs: gather(&mesh.uvs, &used),
        colors: gather(&mesh.colors, &used),
        tri_material: gather(&mesh.tri_material, &kept),
        triangles,
    };
    (out, used, kept)
}

/// `src[i]` for every `i` of `idx`, in order, in parallel (empty when `src` is: an attribute
/// the mesh does not have).
fn gather<T: Copy + Send + Sync>(src: &[T], idx: &[u32]) -> Vec<T> {
    if src.is_empty() {
        return Vec::new();
    }
    idx.par_iter()
        .with_min_len(8192)
        .map(|&i| src[i as usize])
        .collect()
}

/// Splits `aligned` (local coordinates) by the planes `z = h` for each `h` in `cuts`
/// (increasing) into `cuts.len() + 1` pieces, bottom first. Every crossed triangle is split
/// exactly into two or three pieces; new vertices on an edge are created once per edge so the
/// pieces on both sides share positions. Total area is preserved.
///
/// Uses the tolerance [`default_tolerance`] (relative [`REL_TOL`] of the bounding-box
/// diagonal); see [`cut_by_planes_tol`] for the exact rules.
pub fn cut_by_planes(aligned: &Mesh, cuts: &[f64]) -> Vec<Mesh> {
    cut_by_planes_tol(aligned, cuts, default_tolerance(aligned))
}

/// [`cut_by_planes`] with an explicit tolerance `tol` (model units, ≥ 0).
///
/// Rules, for plane `k` at height `h_k`, with piece `k` between `h_{k−1}` and `h_k`:
///
/// - a corner with `|z − h_k| ≤ tol` is *on* the plane; a triangle is crossed by it only when it
///   has corners strictly below (`z < h_k − tol`) and strictly above (`z > h_k + tol`). A
///   triangle with no corner strictly above goes below, one with no corner strictly below goes
///   above (so a triangle touching a plane at a corner or an edge goes to the side of the rest
///   of it, and a horizontal facet lying in the plane goes above);
/// - a crossed triangle is split as in the paper's Fig. 6 (2 pieces through a corner on the plane,
///   else 3), the part above is split again by the next plane it crosses, and so on;
/// - new vertices lie on the original edges' sub-segments with every attribute interpolated,
///   are created once per `(edge, plane)` and then shared by both triangles of the edge, and
///   their `z` is set to exactly `h_k`;
/// - each piece is a compacted mesh (only its vertices), with `tri_material` and the shared
///   `materials`; triangles keep their winding; input triangles that cross no plane are
///   passed through unchanged.
///
/// `cuts` need not be sorted (they are sorted; a NaN counts as `+∞`, giving an empty piece).
/// Only triangles whose z-range spans a plane are touched, found by binary search, so the
/// cost is `O(n log k)` plus the work on crossed triangles.
pub fn cut_by_planes_tol(aligned: &Mesh, cuts: &[f64], tol: f64) -> Vec<Mesh> {
    let cut = cut_core(aligned, cuts, tol);
    let has_mat = aligned.tri_material.len() == aligned.triangles.len();
    let mut remap = vec![u32::MAX; cut.splitter.len()];
    let Cut { splitter, pieces } = cut;
    pieces
        .into_iter()
        .map(|piece| {
            let m = if has_mat { piece.mats } else { Vec::new() };
            split::assemble(&splitter, &piece.tris, m, &mut remap).0
        })
        .collect()
}

/// Where a triangle of a piece came from: the input triangle it is, unchanged, or a piece
/// made by splitting one.
pub(crate) const SPLIT_PIECE: u32 = u32::MAX;

/// One piece of a [`cut_core`]: triangles (indices into the splitter's vertices), their
/// materials, and for each the input triangle it passes through unchanged ([`SPLIT_PIECE`]
/// for a split piece).
pub(crate) struct CutPiece {
    pub tris: Vec<[u32; 3]>,
    pub mats: Vec<u32>,
    pub origin: Vec<u32>,
}

/// The work of [`cut_by_planes_tol`] before the pieces are compacted into meshes.
pub(crate) struct Cut<'a> {
    pub splitter: Splitter<'a>,
    pub pieces: Vec<CutPiece>,
}

/// Files triangle `t`, which lies in pieces `lo..=hi`, in the chunk's `lists`: `t` itself
/// when it lies in one piece, else `t | CROSSED` in every piece it crosses (and `t` in
/// `crossed`, to be split).
fn file_triangle(
    lists: &mut [Vec<u32>],
    crossed: &mut Vec<u32>,
    t: usize,
    (lo, hi): (usize, usize),
) {
    if lo == hi {
        lists[lo].push(t as u32);
    } else {
        crossed.push(t as u32);
        for list in &mut lists[lo..=hi] {
            list.push(t as u32 | CROSSED);
        }
    }
}

/// Cuts as [`cut_by_planes_tol`] describes, keeping the pieces as triangle lists over the
/// splitter's vertices (the input's vertices, borrowed, plus the new ones).
///
/// Large meshes are classified in parallel (chunks of [`CUT_CHUNK`] triangles); the crossed
/// triangles are then split in order, so the result is the same as one sequential pass.
pub(crate) fn cut_core<'a>(aligned: &'a Mesh, cuts: &[f64], tol: f64) -> Cut<'a> {
    let n = aligned.triangles.len();
    if n < 2 * CUT_CHUNK || cuts.is_empty() || n >= CROSSED as usize {
        return cut_core_of(aligned, cuts, tol, None);
    }
    let tol = sane_tolerance(tol);
    let h = plane_heights(cuts);
    let n_pieces = h.len() + 1;
    let z_of = |t: usize| aligned.triangles[t].map(|v| aligned.positions[v as usize].z);
    // Per chunk and piece, the triangles in order: an input triangle `t` kept whole, or
    // `t | CROSSED` for one whose split pieces go there; and the chunk's crossed triangles.
    let chunks: Vec<Filed> = (0..n.div_ceil(CUT_CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut lists = vec![Vec::new(); n_pieces];
            let mut crossed = Vec::new();
            for t in c * CUT_CHUNK..((c + 1) * CUT_CHUNK).min(n) {
                file_triangle(
                    &mut lists,
                    &mut crossed,
                    t,
                    crossed_planes(z_of(t), &h, tol),
                );
            }
            Filed::Lists { lists, crossed }
        })
        .collect();
    cut_from_lists(aligned, &h, tol, chunks)
}

/// One chunk's triangles as [`cut_core`] files them: per piece, the triangles in order (an
/// input triangle `t` kept whole, or `t | CROSSED` for one whose split pieces go there) with
/// the chunk's crossed triangles; or, when every triangle of the chunk lies whole in one
/// piece, that piece and the chunk's run of triangles (the lists that would be: the run in
/// that piece, nothing elsewhere, nothing crossed).
enum Filed {
    Lists {
        lists: Vec<Vec<u32>>,
        crossed: Vec<u32>,
    },
    Run {
        piece: usize,
        tris: std::ops::Range<usize>,
    },
}

impl Filed {
    /// The chunk's crossed triangles, in order.
    fn crossed(&self) -> &[u32] {
        match self {
            Filed::Lists { crossed, .. } => crossed,
            Filed::Run { .. } => &[],
        }
    }

    /// How many entries the chunk files in piece `k`.
    fn count_in(&self, k: usize) -> usize {
        match self {
            Filed::Lists { lists, .. } => lists[k].len(),
            Filed::Run { piece, tris } if *piece == k => tris.len(),
            Filed::Run { .. } => 0,
        }
    }
}

/// [`cut_core`] of `aligned` at the final cuts `cuts`, a subset of the planes of a finer cut
/// whose classification is known: per chunk of `chunk` triangles (in order), `labels[c][i]`
/// is the piece of the finer cut that triangle `c · chunk + i` lies in whole, or `u8::MAX`
/// when a plane of the finer cut crosses it; `final_of[k]` is the piece of this cut that
/// piece `k` of the finer one lies in. Only the crossed ones are classified again; the
/// result is [`cut_core`]'s (the same lists, splits and vertices).
///
/// Why the labels give the classification: with the finer cut's sorted heights `h` and a
/// triangle of corner heights `z` that no plane of `h` crosses, lying in its piece `k`, the
/// planes with `c ≤ min z + tol` are the first `k` of `h` and those with `c < max z − tol`
/// a prefix of at most `k` of them ([`crossed_planes`]); so of any subset of the planes the
/// second kind is contained in the first and the triangle is crossed by none of the subset,
/// lying in the piece numbered by the subset's planes among the first `k`. The caller must
/// pass finer cuts sorted without NaN (then their order is `h`'s) and `cuts` a subset of
/// them, with `final_of` counting as described.
pub(crate) fn cut_core_labelled<'a>(
    aligned: &'a Mesh,
    cuts: &[f64],
    tol: f64,
    labels: &[Vec<u8>],
    chunk: usize,
    final_of: &[u32],
) -> Cut<'a> {
    let n = aligned.triangles.len();
    let covered = chunk > 0
        && labels.len() == n.div_ceil(chunk)
        && labels
            .iter()
            .enumerate()
            .all(|(c, l)| l.len() == chunk.min(n - c * chunk));
    if n >= CROSSED as usize || !covered {
        return cut_core(aligned, cuts, tol);
    }
    let tol = sane_tolerance(tol);
    let h = plane_heights(cuts);
    let n_pieces = h.len() + 1;
    let z_of = |t: usize| aligned.triangles[t].map(|v| aligned.positions[v as usize].z);
    let chunks: Vec<Filed> = labels
        .par_iter()
        .enumerate()
        .map(|(c, labels)| {
            // A chunk all in one piece of the finer cut lies in one piece of this one.
            let first = labels.first().copied().unwrap_or(u8::MAX);
            let whole = final_of.get(first as usize).filter(|_| first != u8::MAX);
            if let Some(&j) = whole.filter(|&&j| (j as usize) < n_pieces)
                && labels.iter().all(|&l| l == first)
            {
                let start = c * chunk;
                return Filed::Run {
                    piece: j as usize,
                    tris: start..start + labels.len(),
                };
            }
            let mut lists = vec![Vec::new(); n_pieces];
            let mut crossed = Vec::new();
            for (i, &label) in labels.iter().enumerate() {
                let t = c * chunk + i;
                let whole = final_of.get(label as usize).filter(|_| label != u8::MAX);
                let span = match whole {
                    Some(&j) if (j as usize) < n_pieces => (j as usize, j as usize),
                    _ => crossed_planes(z_of(t), &h, tol),
                };
                file_triangle(&mut lists, &mut crossed, t, span);
            }
            Filed::Lists { lists, crossed }
        })
        .collect();
    cut_from_lists(aligned, &h, tol, chunks)
}

/// The rest of [`cut_core`] once every chunk's triangles are listed per piece (`t`, or
/// `t | CROSSED` for one whose split pieces go there) with the chunk's crossed triangles:
/// the crossed ones split in order, and the pieces assembled (in parallel).
fn cut_from_lists<'a>(aligned: &'a Mesh, h: &[f64], tol: f64, chunks: Vec<Filed>) -> Cut<'a> {
    let n_pieces = h.len() + 1;
    let has_mat = aligned.tri_material.len() == aligned.triangles.len();
    let z_of = |t: usize| aligned.triangles[t].map(|v| aligned.positions[v as usize].z);
    // The crossed triangles, split in order (as the sequential pass splits them): their
    // pieces in `parts`, and for each (crossed triangle, piece) the range of them.
    let crossed: Vec<u32> = chunks.iter().flat_map(Filed::crossed).copied().collect();
    let mut splitter = Splitter::new(aligned);
    let mut parts: Vec<[u32; 3]> = Vec::new();
    let mut ranges: Vec<(u32, u32, usize, usize)> = Vec::new();
    let mut bufs = Default::default();
    for (c, &t) in crossed.iter().enumerate() {
        let tri = aligned.triangles[t as usize];
        let (lo, hi) = crossed_planes(z_of(t as usize), h, tol);
        split_across(&mut splitter, tri, lo, hi, h, tol, &mut bufs, |k, tris| {
            ranges.push((c as u32, k as u32, parts.len(), parts.len() + tris.len()));
            parts.extend_from_slice(tris);
        });
    }
    let pieces: Vec<CutPiece> = (0..n_pieces)
        .into_par_iter()
        .map(|k| {
            let len: usize = chunks.iter().map(|f| f.count_in(k)).sum();
            let mut piece = CutPiece {
                tris: Vec::with_capacity(len),
                mats: Vec::with_capacity(len),
                origin: Vec::with_capacity(len),
            };
            for filed in &chunks {
                let lists = match filed {
                    Filed::Lists { lists, .. } => lists,
                    Filed::Run { piece: j, tris } => {
                        if *j == k {
                            piece
                                .tris
                                .extend_from_slice(&aligned.triangles[tris.clone()]);
                            if has_mat {
                                piece
                                    .mats
                                    .extend_from_slice(&aligned.tri_material[tris.clone()]);
                            } else {
                                piece.mats.extend(std::iter::repeat_n(0, tris.len()));
                            }
                            piece.origin.extend(tris.clone().map(|t| t as u32));
                        }
                        continue;
                    }
                };
                for &e in &lists[k] {
                    let t = (e & !CROSSED) as usize;
                    let mat = if has_mat { aligned.tri_material[t] } else { 0 };
                    if e & CROSSED == 0 {
                        piece.tris.push(aligned.triangles[t]);
                        piece.mats.push(mat);
                        piece.origin.push(t as u32);
                        continue;
                    }
                    let Ok(c) = crossed.binary_search(&(t as u32)) else {
                        continue;
                    };
                    let key = (c as u32, k as u32);
                    if let Ok(r) = ranges.binary_search_by(|r| (r.0, r.1).cmp(&key)) {
                        let (_, _, s, e) = ranges[r];
                        push_split(&mut piece, &parts[s..e], mat);
                    }
                }
            }
            piece
        })
        .collect();
    Cut { splitter, pieces }
}

/// Triangles per job of the parallel [`cut_core`].
const CUT_CHUNK: usize = 16384;

/// Marks a crossed triangle in [`cut_core`]'s lists.
const CROSSED: u32 = 1 << 31;

/// Scratch lists of [`split_across`].
type SplitBufs = (Vec<[u32; 3]>, Vec<[u32; 3]>, Vec<[u32; 3]>);

/// Splits `tri`, which strictly crosses the planes `lo..hi` of `h`, by each in turn (the part
/// above one is split by the next), handing the pieces of every piece `k` in `lo..=hi` to
/// `put(k, pieces)` in increasing `k`.
#[allow(clippy::too_many_arguments)]
fn split_across(
    splitter: &mut Splitter,
    tri: [u32; 3],
    lo: usize,
    hi: usize,
    h: &[f64],
    tol: f64,
    (below, above, rest): &mut SplitBufs,
    mut put: impl FnMut(usize, &[[u32; 3]]),
) {
    rest.clear();
    rest.push(tri);
    for (k, &hk) in h.iter().enumerate().take(hi).skip(lo) {
        below.clear();
        above.clear();
        let f = move |p: DVec3| p.z - hk;
        let snap = move |p: DVec3| DVec3::new(p.x, p.y, hk);
        for &piece in rest.iter() {
            splitter.split_triangle(piece, k as u32, &f, tol, &snap, below, above);
        }
        put(k, below);
        std::mem::swap(rest, above);
    }
    put(hi, rest);
}

/// The sorted plane heights [`cut_by_planes_tol`] cuts at (a NaN counts as `+∞`).
pub(crate) fn plane_heights(cuts: &[f64]) -> Vec<f64> {
    let mut h: Vec<f64> = cuts
        .iter()
        .map(|&c| if c.is_nan() { f64::INFINITY } else { c })
        .collect();
    h.sort_by(f64::total_cmp);
    h
}

/// The tolerance [`cut_by_planes_tol`] works with (finite, ≥ 0).
pub(crate) fn sane_tolerance(tol: f64) -> f64 {
    if tol.is_finite() { tol.max(0.0) } else { 0.0 }
}

/// The planes `lo..hi` of the sorted heights `h` that a triangle with corner heights `z`
/// strictly crosses (see [`cut_by_planes_tol`]); the planes below `lo` have it above them.
/// `lo == hi`: it crosses none and lies whole in piece `lo`.
///
/// Both ends are counts of a prefix of `h` (the predicates `c ≤ min z + tol` and
/// `c < max z − tol` hold on a prefix of sorted heights): up to [`COUNT_MAX`] planes they are
/// counted over all of `h` without branches (a binary search mispredicts about every other
/// step), beyond by binary search; the same numbers.
#[inline]
pub(crate) fn crossed_planes(z: [f64; 3], h: &[f64], tol: f64) -> (usize, usize) {
    let zmin = z[0].min(z[1]).min(z[2]);
    let zmax = z[0].max(z[1]).max(z[2]);
    let (below, under) = (zmin + tol, zmax - tol);
    let (lo, hi) = if h.len() <= COUNT_MAX {
        h.iter().fold((0, 0), |(lo, hi), &c| {
            (lo + (c <= below) as usize, hi + (c < under) as usize)
        })
    } else {
        (
            h.partition_point(|&c| c <= below),
            h.partition_point(|&c| c < under),
        )
    };
    (lo, hi.max(lo))
}

/// Plane counts up to which [`crossed_planes`] counts instead of searching.
const COUNT_MAX: usize = 32;

/// [`cut_core`] of the triangles `only` of `aligned` (all of them when `None`), in the order
/// given.
pub(crate) fn cut_core_of<'a>(
    aligned: &'a Mesh,
    cuts: &[f64],
    tol: f64,
    only: Option<&[u32]>,
) -> Cut<'a> {
    let tol = sane_tolerance(tol);
    let h = plane_heights(cuts);
    let n_pieces = h.len() + 1;
    let mut splitter = Splitter::new(aligned);
    let mut pieces: Vec<CutPiece> = (0..n_pieces)
        .map(|_| CutPiece {
            tris: Vec::new(),
            mats: Vec::new(),
            origin: Vec::new(),
        })
        .collect();
    let has_mat = aligned.tri_material.len() == aligned.triangles.len();
    let mut bufs = SplitBufs::default();
    let mut one = |t: usize| {
        let tri = aligned.triangles[t];
        let mat = if has_mat { aligned.tri_material[t] } else { 0 };
        let z = tri.map(|v| aligned.positions[v as usize].z);
        let (lo, hi) = crossed_planes(z, &h, tol);
        if lo == hi {
            let piece = &mut pieces[lo];
            piece.tris.push(tri);
            piece.mats.push(mat);
            piece.origin.push(t as u32);
            return;
        }
        split_across(&mut splitter, tri, lo, hi, &h, tol, &mut bufs, |k, tris| {
            push_split(&mut pieces[k], tris, mat);
        });
    };
    match only {
        None => (0..aligned.triangles.len()).for_each(&mut one),
        Some(list) => list.iter().for_each(|&t| one(t as usize)),
    }
    Cut { splitter, pieces }
}

/// Appends split pieces `tris` of material `mat` to `piece`.
fn push_split(piece: &mut CutPiece, tris: &[[u32; 3]], mat: u32) {
    piece.tris.extend_from_slice(tris);
    piece.mats.extend(std::iter::repeat_n(mat, tris.len()));
    piece
        .origin
        .extend(std::iter::repeat_n(SPLIT_PIECE, tris.len()));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::synth::{PotSpec, SplitMix, revolve, transform};
    use glam::{DVec2, DVec3};
    use std::collections::HashSet;

    /// The parallel filter gives exactly `Mesh::filter_triangles`' mesh (vertex order,
    /// attributes, materials), on a pot large enough to be split into several jobs.
    #[test]
    fn filter_triangles_par_is_filter_triangles() {
        let mut m = pot(&[(0.0, 3.0), (4.0, 5.0), (9.0, 2.0)], 120, 60, true);
        m.colors = (0..m.positions.len())
            .map(|i| [i as f32, 0.5, 0.25, 1.0])
            .collect();
        m.tri_material = (0..m.triangles.len() as u32).map(|t| t % 3).collect();
        assert!(m.triangles.len() > 3 * 8192);
        let keep = |t: usize| !(t * 7919).is_multiple_of(5);
        let a = filter_triangles_par(&m, keep);
        let b = m.filter_triangles(keep);
        assert!(!a.uvs.is_empty());
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.uvs, b.uvs);
        assert_eq!(a.colors, b.colors);
        assert_eq!(a.triangles, b.triangles);
        assert_eq!(a.tri_material, b.tri_material);
        assert!(a.triangles.len() < m.triangles.len());
    }

    /// The counted plane ranges are the binary searches' (duplicate heights, infinities,
    /// heights on a corner, NaN corners), for few planes and many.
    #[test]
    fn crossed_planes_counts_as_it_searches() {
        let search = |z: [f64; 3], h: &[f64], tol: f64| {
            let zmin = z[0].min(z[1]).min(z[2]);
            let zmax = z[0].max(z[1]).max(z[2]);
            let lo = h.partition_point(|&c| c <= zmin + tol);
            let hi = h.partition_point(|&c| c < zmax - tol).max(lo);
            (lo, hi)
        };
        let mut rng = SplitMix(11);
        for n in [0, 1, 2, 6, COUNT_MAX, COUNT_MAX + 1, 80] {
            let mut cuts: Vec<f64> = (0..n)
                .map(|_| (rng.uniform() * 20.0).round() / 2.0)
                .collect();
            if n > 3 {
                cuts[1] = f64::INFINITY;
                cuts[2] = f64::NAN;
            }
            let h = plane_heights(&cuts);
            for _ in 0..2000 {
                let mut z = [0.0; 3].map(|_| (rng.uniform() * 24.0 - 2.0).round() / 2.0);
                if rng.uniform() < 0.3 {
                    z[0] += rng.gauss();
                }
                if rng.uniform() < 0.02 {
                    z[1] = f64::NAN;
                }
                for tol in [0.0, 0.25, 1e-9] {
                    assert_eq!(
                        crossed_planes(z, &h, tol),
                        search(z, &h, tol),
                        "{z:?} {h:?}"
                    );
                }
            }
        }
    }

    /// The parallel diagonal is that of `Mesh::bounds`, with and without NaN coordinates
    /// (whose fold depends on the order) and with signed zeros.
    #[test]
    fn parallel_diagonal_is_mesh_bounds_diagonal() {
        let seq = |m: &Mesh| m.bounds().map(|(lo, hi)| (hi - lo).length());
        let same = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => a == b || (a.is_nan() && b.is_nan()),
            (a, b) => a.is_none() && b.is_none(),
        };
        let mut rng = SplitMix(7);
        let mut m = Mesh {
            positions: (0..5 * BOUNDS_CHUNK + 17)
                .map(|_| DVec3::new(rng.uniform(), rng.uniform() - 3.0, 1e3 * rng.uniform()))
                .collect(),
            ..Mesh::default()
        };
        assert!(same(diagonal(&m.positions), seq(&m)));
        m.positions[0] = DVec3::new(-0.0, 0.5, -1.0);
        m.positions[2 * BOUNDS_CHUNK + 5] = DVec3::new(0.0, -3.5, 0.0);
        assert!(same(diagonal(&m.positions), seq(&m)));
        // Away from the first chunk, a NaN changes the sequential fold's corners.
        m.positions[3 * BOUNDS_CHUNK + 1] = DVec3::new(-7.0, f64::NAN, 2e3);
        let d = diagonal(&m.positions);
        assert!(same(d, seq(&m)), "{d:?} vs {:?}", seq(&m));
        for p in &mut m.positions {
            p.y = f64::NAN;
        }
        assert!(same(diagonal(&m.positions), seq(&m)));
        assert_eq!(default_tolerance(&Mesh::default()), 0.0);
        assert_eq!(diagonal(&[]), None);
    }

    fn pot(profile: &[(f64, f64)], around: usize, rings: usize, base: bool) -> Mesh {
        let spec = PotSpec {
            profile: profile.iter().map(|&(h, r)| DVec2::new(h, r)).collect(),
            around,
            rings_per_span: rings,
            base,
            texture_size: (4, 4),
        };
        revolve(&spec, &|_, _| [10, 20, 30])
    }

    fn vase() -> Mesh {
        pot(
            &[
                (0.0, 6.0),
                (5.0, 10.0),
                (12.0, 8.0),
                (17.0, 4.0),
                (20.0, 5.0),
            ],
            48,
            4,
            true,
        )
    }

    #[test]
    fn parallel_cut_is_the_sequential_cut() {
        // Enough triangles for the chunked path, cuts through vertices' rings and between.
        let mesh = pot(
            &[(0.0, 6.0), (5.0, 10.0), (12.0, 8.0), (20.0, 5.0)],
            200,
            40,
            true,
        );
        assert!(mesh.triangles.len() >= 2 * CUT_CHUNK);
        let tol = default_tolerance(&mesh);
        let cuts = [3.3, 5.0, 9.99, 15.0, 15.2];
        let par = cut_core(&mesh, &cuts, tol);
        let seq = cut_core_of(&mesh, &cuts, tol, None);
        assert_eq!(par.splitter.len(), seq.splitter.len());
        assert!(
            par.splitter.len() > mesh.positions.len(),
            "some triangles were split"
        );
        for v in 0..par.splitter.len() as u32 {
            assert_eq!(par.splitter.pos(v), seq.splitter.pos(v));
        }
        assert_eq!(par.pieces.len(), seq.pieces.len());
        for (a, b) in par.pieces.iter().zip(&seq.pieces) {
            assert_eq!(a.tris, b.tris);
            assert_eq!(a.mats, b.mats);
            assert_eq!(a.origin, b.origin);
        }
    }

    /// The final cut read from a finer cut's labels is the cut itself (splits, vertices,
    /// lists), for several subsets of the finer planes and chunk sizes, on a pot with planes
    /// through rings of vertices and between them, with materials and without; chunks
    /// labelled all in one piece (taken as a run) and others occur.
    #[test]
    fn labelled_cut_is_the_cut() {
        let plain = pot(
            &[(0.0, 6.0), (5.0, 10.0), (12.0, 8.0), (20.0, 5.0)],
            120,
            20,
            true,
        );
        let mut with_mat = plain.clone();
        with_mat.tri_material = (0..plain.triangles.len() as u32).map(|t| t % 2).collect();
        let (mut runs, mut lists) = (0, 0);
        for mesh in [&with_mat, &plain] {
            labelled_cut_is_the_cut_of(mesh, &mut runs, &mut lists);
        }
        assert!(runs > 0 && lists > 0, "{runs} runs, {lists} lists");
    }

    /// [`labelled_cut_is_the_cut`] of one mesh, counting the chunks all in one piece and the
    /// others.
    fn labelled_cut_is_the_cut_of(mesh: &Mesh, runs: &mut usize, lists: &mut usize) {
        let mesh = mesh.clone();
        let tol = default_tolerance(&mesh);
        let fine = [3.3, 5.0, 9.99, 15.0, 15.0, 15.2];
        let h = plane_heights(&fine);
        let n = mesh.triangles.len();
        let z = |t: usize| mesh.triangles[t].map(|v| mesh.positions[v as usize].z);
        // Subsets of the fine planes by index, as groups of fine pieces start after them.
        for subset in [
            vec![],
            vec![1, 3],
            vec![0, 1, 2, 3, 4, 5],
            vec![4],
            vec![2, 5],
        ] {
            let cuts: Vec<f64> = subset.iter().map(|&i| fine[i]).collect();
            let final_of: Vec<u32> = (0..=fine.len())
                .map(|k| subset.iter().filter(|&&i| i < k).count() as u32)
                .collect();
            for chunk in [1000, 4096, n] {
                let labels: Vec<Vec<u8>> = (0..n)
                    .step_by(chunk)
                    .map(|s| {
                        (s..(s + chunk).min(n))
                            .map(|t| match crossed_planes(z(t), &h, tol) {
                                (lo, hi) if lo == hi => lo as u8,
                                _ => u8::MAX,
                            })
                            .collect()
                    })
                    .collect();
                assert!(labels.iter().flatten().any(|&l| l == u8::MAX));
                for l in &labels {
                    if l[0] != u8::MAX && l.iter().all(|&x| x == l[0]) {
                        *runs += 1;
                    } else {
                        *lists += 1;
                    }
                }
                let got = cut_core_labelled(&mesh, &cuts, tol, &labels, chunk, &final_of);
                let want = cut_core_of(&mesh, &cuts, tol, None);
                assert_eq!(got.splitter.len(), want.splitter.len(), "{subset:?}");
                for v in 0..got.splitter.len() as u32 {
                    assert_eq!(got.splitter.pos(v), want.splitter.pos(v));
                }
                assert_eq!(got.pieces.len(), want.pieces.len());
                for (a, b) in got.pieces.iter().zip(&want.pieces) {
                    assert_eq!(a.tris, b.tris);
                    assert_eq!(a.mats, b.mats);
                    assert_eq!(a.origin, b.origin);
                }
            }
        }
        // Labels that do not cover the mesh: the plain cut.
        let got = cut_core_labelled(&mesh, &[5.0], tol, &[vec![0; 10]], 10, &[0, 1]);
        let want = cut_core_of(&mesh, &[5.0], tol, None);
        assert_eq!(got.pieces[1].tris, want.pieces[1].tris);
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    /// Checks the invariants of a cut: piece count, area, z-ranges, no zero-area triangle,
    /// material count, winding (normals against the parent's are checked via area sums).
    fn check_cut(mesh: &Mesh, cuts: &[f64]) -> Vec<Mesh> {
        let pieces = cut_by_planes(mesh, cuts);
        assert_eq!(pieces.len(), cuts.len() + 1);
        let total: f64 = pieces.iter().map(Mesh::area).sum();
        assert!(
            rel(total, mesh.area()) < 1e-9,
            "area {total} vs {}",
            mesh.area()
        );
        let scale = default_tolerance(mesh) / REL_TOL;
        let eps = 1e-12 * scale;
        for (k, p) in pieces.iter().enumerate() {
            let lo = if k == 0 {
                f64::NEG_INFINITY
            } else {
                cuts[k - 1]
            };
            let hi = cuts.get(k).copied().unwrap_or(f64::INFINITY);
            for q in &p.positions {
                assert!(q.z >= lo - eps && q.z <= hi + eps, "piece {k}: z {}", q.z);
            }
            for t in 0..p.triangles.len() {
                assert!(p.triangle_area(t) > 0.0, "zero-area triangle in piece {k}");
            }
            assert_eq!(p.uvs.len(), p.positions.len());
            if !mesh.tri_material.is_empty() {
                assert_eq!(p.tri_material.len(), p.triangles.len());
            }
            assert!(std::sync::Arc::ptr_eq(&p.materials, &mesh.materials));
            // Compacted: every vertex used.
            let used: HashSet<u32> = p.triangles.iter().flatten().copied().collect();
            assert_eq!(used.len(), p.positions.len());
        }
        pieces
    }

    fn key(p: DVec3, uv: DVec2) -> [u64; 5] {
        [
            p.x.to_bits(),
            p.y.to_bits(),
            p.z.to_bits(),
            uv.x.to_bits(),
            uv.y.to_bits(),
        ]
    }

    /// Every vertex of piece k on plane k occurs in piece k + 1 (same position and uv), and
    /// vice versa.
    fn check_shared(pieces: &[Mesh], cuts: &[f64]) {
        for (k, &c) in cuts.iter().enumerate() {
            let on = |m: &Mesh| -> HashSet<[u64; 5]> {
                (0..m.positions.len())
                    .filter(|&v| m.positions[v].z == c)
                    .map(|v| key(m.positions[v], m.uvs[v]))
                    .collect()
            };
            let (a, b) = (on(&pieces[k]), on(&pieces[k + 1]));
            assert!(!a.is_empty(), "no vertex on plane {k}");
            assert_eq!(a, b, "plane {k}: vertices not shared");
        }
    }

    #[test]
    fn vase_cut_preserves_area_and_shares_vertices() {
        let m = vase();
        for cuts in [
            vec![2.5],
            vec![1.3, 7.77, 14.2, 19.9],
            // Exactly at ring heights (rings every 1.25 on 0..5, every 1.75 on 5..12).
            vec![2.5, 5.0, 8.5, 17.0],
            // Several planes through one band of triangles.
            vec![5.1, 5.2, 5.3, 5.4],
        ] {
            let pieces = check_cut(&m, &cuts);
            check_shared(&pieces, &cuts);
        }
    }

    #[test]
    fn cuts_at_ring_heights_split_nothing() {
        let m = vase();
        let pieces = check_cut(&m, &[5.0, 12.0, 17.0]);
        let n: usize = pieces.iter().map(|p| p.triangles.len()).sum();
        assert_eq!(n, m.triangles.len());
        // The base disc (z = 0) and the first 4 ring spans: 48 + 4·96 triangles.
        assert_eq!(pieces[0].triangles.len(), 48 + 4 * 96);
    }

    #[test]
    fn cylinder_piece_areas_are_exact() {
        // Lateral faces are vertical rectangles: area between two heights is linear.
        let m = pot(&[(0.0, 10.0), (20.0, 10.0)], 40, 3, false);
        let cuts = [0.5, 3.0, 6.6666, 13.0, 19.99];
        let pieces = check_cut(&m, &cuts);
        let total = m.area();
        let mut prev = 0.0;
        for (k, p) in pieces.iter().enumerate() {
            let next = cuts.get(k).copied().unwrap_or(20.0);
            let want = total * (next - prev) / 20.0;
            assert!(
                rel(p.area(), want) < 1e-9,
                "piece {k}: {} vs {want}",
                p.area()
            );
            prev = next;
        }
    }

    #[test]
    fn one_triangle_crossed_by_many_planes_is_sliced_exactly() {
        // Base edge at z = 0, apex at z = 1: area above height h is A (1 − h)².
        let m = Mesh {
            positions: vec![
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(3.0, 0.0, 0.0),
                DVec3::new(1.0, 1.0, 1.0),
            ],
            uvs: vec![DVec2::ZERO, DVec2::X, DVec2::Y],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let a = m.area();
        let cuts = [0.1, 0.25, 0.5, 0.8, 0.95];
        let pieces = check_cut(&m, &cuts);
        check_shared(&pieces, &cuts);
        let above = |h: f64| a * (1.0 - h) * (1.0 - h);
        let mut prev = 0.0;
        for (k, p) in pieces.iter().enumerate() {
            let next = cuts.get(k).copied().unwrap_or(1.0);
            let want = above(prev) - above(next);
            assert!(rel(p.area(), want) < 1e-12, "piece {k}");
            prev = next;
        }
        // Bottom: corner triangle split off the apex side → a trapezoid of 2 triangles;
        // middle slabs: 2 triangles each; top: the apex triangle.
        assert_eq!(pieces[0].triangles.len(), 2);
        assert_eq!(pieces[5].triangles.len(), 1);
    }

    #[test]
    fn corner_on_plane_gives_two_pieces_and_no_sliver() {
        let m = Mesh {
            positions: vec![
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(2.0, 0.0, 1.0),
                DVec3::new(0.0, 2.0, 2.0),
            ],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let pieces = cut_by_planes(&m, &[1.0]);
        assert_eq!(pieces[0].triangles.len(), 1);
        assert_eq!(pieces[1].triangles.len(), 1);
        assert_eq!(pieces[0].positions.len(), 3);
        // Plane through the lowest corner: the triangle goes whole above.
        let pieces = cut_by_planes(&m, &[0.0, 2.0]);
        assert_eq!(
            pieces.iter().map(|p| p.triangles.len()).collect::<Vec<_>>(),
            vec![0, 1, 0]
        );
    }

    /// A random triangle soup whose uv and colour are affine functions of position, so every
    /// interpolated attribute can be checked exactly.
    fn soup(n: usize, seed: u64) -> Mesh {
        let mut rng = SplitMix(seed);
        let mut m = Mesh::default();
        let uv = |p: DVec3| DVec2::new(p.x + 2.0 * p.y - 0.5 * p.z, 0.25 * p.z - p.x);
        for t in 0..n {
            let c = DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 10.0;
            for _ in 0..3 {
                let p = c + DVec3::new(rng.gauss(), rng.gauss(), rng.gauss());
                m.positions.push(p);
                m.uvs.push(uv(p));
                m.colors.push([(p.z / 12.0) as f32, 0.5, 0.5, 1.0]);
            }
            let i = 3 * t as u32;
            m.triangles.push([i, i + 1, i + 2]);
            m.tri_material.push((t % 3) as u32);
        }
        m
    }

    #[test]
    fn random_soup_attributes_are_interpolated() {
        let m = soup(500, 42);
        let cuts = [1.0, 2.5, 4.0, 4.1, 6.0, 9.0];
        let pieces = check_cut(&m, &cuts);
        let mut per_mat = [0.0f64; 3];
        for p in &pieces {
            for (q, uv) in p.positions.iter().zip(&p.uvs) {
                let want = DVec2::new(q.x + 2.0 * q.y - 0.5 * q.z, 0.25 * q.z - q.x);
                assert!((*uv - want).length() < 1e-9, "uv {uv} vs {want}");
            }
            for (q, c) in p.positions.iter().zip(&p.colors) {
                assert!((c[0] as f64 - q.z / 12.0).abs() < 1e-5);
            }
            for t in 0..p.triangles.len() {
                per_mat[p.tri_material[t] as usize] += p.triangle_area(t);
            }
        }
        for (k, &a) in per_mat.iter().enumerate() {
            let want: f64 = (0..m.triangles.len())
                .filter(|t| t % 3 == k)
                .map(|t| m.triangle_area(t))
                .sum();
            assert!(rel(a, want) < 1e-9, "material {k}");
        }
        // Winding kept: the summed vector area is preserved.
        let vec_area = |m: &Mesh| -> DVec3 {
            (0..m.triangles.len())
                .map(|t| {
                    let [a, b, c] = m.corners(t);
                    (b - a).cross(c - a)
                })
                .sum()
        };
        let want = vec_area(&m);
        let got: DVec3 = pieces.iter().map(vec_area).sum();
        assert!((got - want).length() < 1e-9 * want.length().max(1.0));
    }

    #[test]
    fn oblique_pots_cut_cleanly() {
        let base = vase();
        let mut rng = SplitMix(9);
        for _ in 0..4 {
            let axis = DVec3::new(rng.gauss(), rng.gauss(), rng.gauss());
            let m = transform(&base, axis, rng.uniform() * 6.0, DVec3::new(1.0, -2.0, 3.0));
            let (lo, hi) = m.bounds().map_or((DVec3::ZERO, DVec3::ONE), |b| b);
            let cuts: Vec<f64> = (1..6)
                .map(|i| lo.z + (hi.z - lo.z) * (i as f64 / 6.0 + 0.013 * rng.gauss()))
                .collect();
            let pieces = check_cut(&m, &cuts);
            check_shared(&pieces, &cuts);
        }
    }

    #[test]
    fn unsorted_and_empty_cuts() {
        let m = vase();
        assert_eq!(cut_by_planes(&m, &[]).len(), 1);
        let a = cut_by_planes(&m, &[12.0, 3.0]);
        let b = cut_by_planes(&m, &[3.0, 12.0]);
        assert_eq!(a[0].triangles.len(), b[0].triangles.len());
        assert!(
            cut_by_planes(&Mesh::default(), &[1.0])
                .iter()
                .all(|p| p.triangles.is_empty())
        );
    }

    /// A pot with an outer wall (outward winding) and an inner wall (radius 1 less, winding
    /// reversed so it faces the axis), plus the outer base disc.
    fn double_walled() -> (Mesh, f64, f64) {
        let outer = pot(
            &[(0.0, 8.0), (6.0, 11.0), (14.0, 9.0), (18.0, 7.0)],
            40,
            3,
            true,
        );
        let mut inner = pot(
            &[(0.5, 7.0), (6.0, 10.0), (14.0, 8.0), (18.0, 6.0)],
            40,
            3,
            false,
        );
        for t in &mut inner.triangles {
            t.swap(1, 2);
        }
        let n_base = 40;
        let outer_wall: f64 = (0..outer.triangles.len() - n_base)
            .map(|t| outer.triangle_area(t))
            .sum();
        let inner_wall = inner.area();
        let off = outer.positions.len() as u32;
        let mut m = outer;
        m.positions.extend_from_slice(&inner.positions);
        m.uvs.extend_from_slice(&inner.uvs);
        m.triangles
            .extend(inner.triangles.iter().map(|t| t.map(|v| v + off)));
        (m, outer_wall, inner_wall)
    }

    #[test]
    fn select_side_separates_walls_either_winding() {
        let (m, outer, inner) = double_walled();
        let mut flipped = m.clone();
        for t in &mut flipped.triangles {
            t.swap(0, 1);
        }
        for mesh in [&m, &flipped] {
            let o = select_side(mesh, Side::Outer, 30.0);
            let i = select_side(mesh, Side::Inner, 30.0);
            assert!(
                rel(o.area(), outer) < 1e-12,
                "outer {} vs {outer}",
                o.area()
            );
            assert!(
                rel(i.area(), inner) < 1e-12,
                "inner {} vs {inner}",
                i.area()
            );
        }
    }

    #[test]
    fn select_side_cap_angle_controls_floor() {
        // A wide bowl: its wall's normals are atan(1/2) ≈ 26.6° from the axis (pointing down
        // and out), the base's exactly along it.
        let n = 32.0;
        let m = pot(&[(0.0, 2.0), (4.0, 10.0)], 32, 2, true);
        let base = 0.5 * n * 4.0 * (std::f64::consts::TAU / n).sin();
        for cap in [0.5, 10.0, 26.0] {
            let outer = select_side(&m, Side::Outer, cap);
            assert!(rel(outer.area(), m.area() - base) < 1e-9, "cap {cap}");
            assert_eq!(select_side(&m, Side::Inner, cap).triangles.len(), 0);
        }
        assert_eq!(select_side(&m, Side::Outer, 27.0).triangles.len(), 0);
    }

    /// Not a test: a timing figure (`cargo test --lib cut_timing -- --ignored --nocapture`).
    #[test]
    #[ignore]
    fn cut_timing() {
        let spec = PotSpec {
            profile: [
                (0.0, 6.0),
                (5.0, 10.0),
                (12.0, 8.0),
                (17.0, 4.0),
                (20.0, 5.0),
            ]
            .iter()
            .map(|&(h, r)| DVec2::new(h, r))
            .collect(),
            around: 250,
            rings_per_span: 50,
            base: true,
            texture_size: (4, 4),
        };
        let m = revolve(&spec, &|_, _| [0, 0, 0]);
        let cuts = [2.1, 4.3, 7.7, 11.1, 14.9, 18.2];
        let start = std::time::Instant::now();
        let pieces = cut_by_planes(&m, &cuts);
        let cut = start.elapsed();
        let start = std::time::Instant::now();
        let seams: Vec<_> = pieces
            .iter()
            .map(|p| crate::develop::seam::split_at_seam(p, 0.65))
            .collect();
        let seam = start.elapsed();
        let n: usize = seams.iter().map(|s| s.mesh.triangles.len()).sum();
        eprintln!(
            "{} triangles: cut by {} planes {cut:?}, seam split of all pieces {seam:?} ({n} out)",
            m.triangles.len(),
            cuts.len()
        );
    }
}
