//! Splitting a segment along the seam half-plane so that no triangle spans it.

use crate::mesh::Mesh;
use crate::segment::planes::default_tolerance;
use crate::segment::split::{Class, Splitter, classify};
use crate::util::hashing::IndexMap;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

/// A segment split at the seam, with one azimuth per vertex.
#[derive(Clone, Debug)]
pub struct SeamSplit {
    /// Local coordinates (z = height). Vertices on the seam are duplicated: one copy for the
    /// triangles on the φ≈0 side, one for the φ≈2π side.
    pub mesh: Mesh,
    /// Azimuth of each vertex measured from the seam, in `[0, 2π]`; within one triangle the
    /// spread is below π.
    pub phi: Vec<f64>,
    /// Per triangle of `mesh`, the triangle of the segment it is with the same corners in
    /// the same order (one the split left alone), `u32::MAX` for a piece of a split one.
    pub origin: Vec<u32>,
}

/// Splits every triangle of `segment` (local coordinates) that straddles the half-plane at
/// azimuth `seam_rad` (measured from local +x toward +y), and assigns each vertex its azimuth
/// from the seam. Vertices on the axis (r ≈ 0) take the azimuth of the opposite edge midpoint.
///
/// Uses the tolerance [`default_tolerance`] (relative to the bounding-box diagonal); see
/// [`split_at_seam_tol`] for the exact rules.
pub fn split_at_seam(segment: &Mesh, seam_rad: f64) -> SeamSplit {
    split_at_seam_tol(segment, seam_rad, default_tolerance(segment))
}

/// Edge-cache levels of the two splitting passes.
const LEVEL_SEAM: u32 = 0;
const LEVEL_AXIS: u32 = 1;

/// [`split_at_seam`] with an explicit tolerance `tol` (model units, ≥ 0).
///
/// In the seam frame `x' = x cos s + y sin s`, `y' = −x sin s + y cos s` (`s = seam_rad`), the
/// seam is the half-plane `y' = 0, x' > 0`, and a vertex's azimuth is `φ = atan2(y', x')` in
/// `[0, 2π)`. A vertex is *on the axis* when `r = √(x² + y²) ≤ tol`, *on the seam* when it is
/// not on the axis, `|y'| ≤ tol` and `x' > 0`.
///
/// 1. **Axis pass** (a triangle around the axis spans every half-plane, so it is cut at the
///    axis first). An edge whose ends are off the axis and whose xy-projection passes within
///    `tol` of the axis strictly between its ends is split there (once per edge, shared by
///    both triangles of it; the new vertex is put exactly on the axis); its triangles are
///    split into 2 (or 3, 4 with more such edges). A triangle with no corner on the axis and
///    the axis strictly inside its xy-projection (beyond `tol` from every edge) — a tiny cap
///    at a pole — is split into 3 around the point where the axis pierces it. Corners within
///    a few `tol` of the axis but beyond `tol` are not handled specially.
/// 2. **Seam pass**. An edge crosses the seam when its ends are strictly on opposite sides of
///    `y' = 0` (beyond `tol`) and its crossing has `x' > 0`. A triangle with such an edge is
///    split along `y' = 0` as in the plane cut (a corner on the seam is never moved; a
///    triangle touching the seam at a corner or an edge is not split). Triangles crossing the
///    opposite half-plane (`x' < 0`) are left alone.
/// 3. **Azimuths**, per triangle corner: on the seam, `φ = 2π` if the triangle has a corner
///    with `y' < −tol`, else `0`, so seam vertices are duplicated between the two sides; on
///    the axis, the azimuth of the midpoint of the opposite edge (unwrapped to within π of
///    the mean of that edge's corner azimuths; the mean itself when the midpoint is on the
///    axis, the other corner's when one end is on the axis, 0 when all three are), one vertex
///    copy per distinct value; elsewhere `atan2(y', x')`.
///
/// Triangles keep their winding; attributes and materials are carried; the output holds only
/// the vertices used.
///
/// Work plan (the output is that of one sequential pass over the triangles, bit for bit): the
/// seam-frame coordinates, the axis tests and the *plain* triangles (kept whole by the axis
/// pass's fast path and crossing no seam, whose corners' copies depend on them alone) are
/// found in parallel; only the other triangles are split, in order; then one sequential pass
/// numbers the vertex copies in order of first use (a table lookup per corner), and the copies'
/// positions, attributes and azimuths (the `atan2`s) are gathered in parallel.
pub fn split_at_seam_tol(segment: &Mesh, seam_rad: f64, tol: f64) -> SeamSplit {
    split_at_seam_known(segment, seam_rad, tol, None, None)
}

/// Azimuths known before a seam split, so that it need not take their `atan2`: vertex `v` of
/// the segment is vertex `sources[v]` of a wall whose vertices have the natural azimuths
/// `phi` ([`natural_azimuths`] for the same seam); `sources[v] ≥ phi.len()` marks a vertex
/// the wall does not have (one a plane cut made). Used only when `sources` has one entry per
/// vertex of the segment.
#[derive(Clone, Copy, Debug)]
pub struct KnownAzimuths<'a> {
    /// Per vertex of the segment, its vertex of the wall (`≥ phi.len()`: none).
    pub sources: &'a [u32],
    /// The natural azimuth of every wall vertex about the seam, radians.
    pub phi: &'a [f64],
}

/// The natural azimuth `atan2(y', x')` in `[0, 2π)` of every point of `positions` about the
/// seam at `seam_rad` (in parallel): the value [`split_at_seam_tol`] gives a vertex that is
/// neither on the axis nor on the seam, bit for bit.
pub fn natural_azimuths(positions: &[DVec3], seam_rad: f64) -> Vec<f64> {
    let rot = seam_rotation(seam_rad);
    positions
        .par_iter()
        .with_min_len(PAR_MIN)
        .map(|&p| natural_azimuth(rot(p)))
        .collect()
}

/// Triangles known to be left alone by every seam split at one seam with a tolerance up to
/// `tol`: triangle `t` of the segment is triangle `origin[t]` of a mesh (same corners, same
/// order) whose flags are `clear` ([`clear_triangles`]; `origin[t] ≥ clear.len()` for one the
/// mesh does not have). Used only when `origin` has one entry per triangle of the segment
/// and the split's tolerance is at most `tol`.
#[derive(Clone, Copy, Debug)]
pub struct KnownClear<'a> {
    /// Per triangle of the segment, its triangle of the known mesh (`≥ clear.len()`: none).
    pub origin: &'a [u32],
    /// Per triangle of the known mesh, left alone by the seam split ([`clear_triangles`]).
    pub clear: &'a [bool],
    /// The largest split tolerance `clear` holds for, model units.
    pub tol: f64,
}

/// Per triangle of `mesh`, whether [`split_at_seam_tol`] at `seam_rad` with any tolerance
/// up to `tol` (≥ 0) leaves it alone and gives its corners their natural copies: when, in the
/// seam frame, its corners lie strictly beyond `tol` on one side of a line `x = ±tol` or
/// `y = ±tol` (the axis pass's fast path) and all strictly beyond `tol` on one side of
/// `y' = 0` (no edge crosses the seam's plane, no corner is on the seam). Both tests only
/// get easier with a smaller tolerance. In parallel.
pub fn clear_triangles(mesh: &Mesh, seam_rad: f64, tol: f64) -> Vec<bool> {
    let rot = seam_rotation(seam_rad);
    mesh.triangles
        .par_iter()
        .with_min_len(PAR_MIN)
        .map(|tri| {
            let [a, b, c] = tri.map(|v| mesh.positions.get(v as usize).copied());
            let (Some(a), Some(b), Some(c)) = (a, b, c) else {
                return false;
            };
            let xy = [a, b, c].map(|p| p.truncate());
            let y = [a, b, c].map(|p| rot(p).y);
            axis_clear(xy, tol) && (y.iter().all(|&y| y > tol) || y.iter().all(|&y| y < -tol))
        })
        .collect()
}

/// The map into the seam frame, `p ↦ (x cos s + y sin s, −x sin s + y cos s)` (`s =
/// seam_rad`, 0 when not finite).
fn seam_rotation(seam_rad: f64) -> impl Fn(DVec3) -> DVec2 + Copy + Send + Sync {
    let seam = if seam_rad.is_finite() { seam_rad } else { 0.0 };
    let (sin, cos) = seam.sin_cos();
    move |p: DVec3| DVec2::new(p.x * cos + p.y * sin, -p.x * sin + p.y * cos)
}

/// [`split_at_seam_tol`], taking the natural azimuth of the vertices `known` has from it
/// instead of computing it (the same values, so the same output bit for bit).
pub fn split_at_seam_known(
    segment: &Mesh,
    seam_rad: f64,
    tol: f64,
    known: Option<KnownAzimuths>,
    clear: Option<KnownClear>,
) -> SeamSplit {
    let tol = if tol.is_finite() { tol.max(0.0) } else { 0.0 };
    let seam = if seam_rad.is_finite() { seam_rad } else { 0.0 };
    let (sin, cos) = seam.sin_cos();
    let rot = seam_rotation(seam);
    let known = known.filter(|k| k.sources.len() == segment.positions.len());
    // Unit vector of +y' in local coordinates.
    let ey = DVec3::new(-sin, cos, 0.0);
    let y_of = move |p: DVec3| rot(p).y;
    let snap = move |p: DVec3| p - ey * ey.dot(p);

    let mut sp = Splitter::new(segment);
    let has_mat = segment.tri_material.len() == segment.triangles.len();
    // Per vertex (source, then new): position in the seam frame and whether on the axis;
    // extended as the sequential pass adds vertices.
    let mut state = Output {
        seam_q: segment
            .positions
            .par_iter()
            .with_min_len(PAR_MIN)
            .map(|&p| rot(p))
            .collect(),
        axis_copies: IndexMap::default(),
        axis_keys: Vec::new(),
        tol,
    };
    // A triangle is *plain* when the axis pass keeps it whole by its fast path and it does
    // not cross the seam: its one output triangle's corner keys depend on it alone (found
    // in parallel: bit k is corner k's copy variant). The others go through passes 1–2 one
    // at a time, in order.
    let clear = clear.filter(|c| c.origin.len() == segment.triangles.len() && tol <= c.tol);
    let plain: Vec<u8> = segment
        .triangles
        .par_iter()
        .with_min_len(PAR_MIN)
        .enumerate()
        .map(|(t, &tri)| {
            if clear.is_some_and(|c| c.clear.get(c.origin[t] as usize) == Some(&true)) {
                return 0;
            }
            let clear = axis_clear(tri.map(|v| segment.positions[v as usize].truncate()), tol);
            if clear && !crosses_seam(&state.seam_q, tri, tol) {
                state.variants(tri)
            } else {
                SPECIAL
            }
        })
        .collect();
    // Output triangles (corner keys, material) of the other triangles, in order.
    let mut special: Vec<Vec<([u64; 3], u32)>> = Vec::new();
    let (mut around, mut neg, mut pos) = (Vec::new(), Vec::new(), Vec::new());
    // Found by their marks alone (a byte per triangle, not its corners).
    for t in (0..plain.len()).filter(|&t| plain[t] == SPECIAL) {
        let tri = segment.triangles[t];
        let mat = if has_mat { segment.tri_material[t] } else { 0 };
        let mut out = Vec::new();
        around.clear();
        split_at_axis(&mut sp, tri, tol, mat, &mut around);
        state.extend(&sp, &rot);
        for &(piece, mat) in &around {
            if !crosses_seam(&state.seam_q, piece, tol) {
                out.push((state.emit(&sp, piece, &rot), mat));
                continue;
            }
            neg.clear();
            pos.clear();
            sp.split_triangle(piece, LEVEL_SEAM, &y_of, tol, &snap, &mut neg, &mut pos);
            state.extend(&sp, &rot);
            for &piece in neg.iter().chain(&pos) {
                out.push((state.emit(&sp, piece, &rot), mat));
            }
        }
        special.push(out);
    }
    // Axis copies get the keys after every vertex's two.
    let axis_base = 2 * sp.len() as u64;
    let fix = |k: u64| {
        if k & AXIS_KEY != 0 {
            axis_base + (k & !AXIS_KEY)
        } else {
            k
        }
    };
    // Step 3's numbering: the copies (keys) in order of first use, one pass.
    let mut copies = vec![u32::MAX; axis_base as usize + state.axis_keys.len()];
    let mut fresh: Vec<u64> =
        Vec::with_capacity(segment.positions.len() + segment.positions.len() / 8);
    // Exactly the output's triangles: one per plain triangle, the pieces of the others (no
    // growth, so no copy of the lists and no fresh pages for a larger one).
    let n_out =
        segment.triangles.len() - special.len() + special.iter().map(Vec::len).sum::<usize>();
    let mut triangles = Vec::with_capacity(n_out);
    let mut origin = Vec::with_capacity(n_out);
    let mut tri_material = Vec::with_capacity(if has_mat { n_out } else { 0 });
    let mut number = |k: u64| -> u32 {
        let c = &mut copies[k as usize];
        if *c == u32::MAX {
            *c = fresh.len() as u32;
            fresh.push(k);
        }
        *c
    };
    let mut special = special.iter();
    for (t, (&tri, &bits)) in segment.triangles.iter().zip(&plain).enumerate() {
        if bits != SPECIAL {
            triangles.push(std::array::from_fn(|k| {
                number(2 * tri[k] as u64 + (bits >> k & 1) as u64)
            }));
            origin.push(t as u32);
            if has_mat {
                tri_material.push(segment.tri_material[t]);
            }
        } else if let Some(list) = special.next() {
            for &(keys, mat) in list {
                triangles.push(keys.map(|k| number(fix(k))));
                origin.push(u32::MAX);
                if has_mat {
                    tri_material.push(mat);
                }
            }
        }
    }
    drop(plain);
    // The vertices, in order of first use: a key's vertex and azimuth, read straight from
    // the keys by each parallel gather (no list of them in between).
    let vertex_of = |k: u64| -> u32 {
        if k >= axis_base {
            state.axis_keys[(k - axis_base) as usize].0
        } else {
            (k / 2) as u32
        }
    };
    let azimuth_of = |k: u64| -> f64 {
        if k >= axis_base {
            state.axis_keys[(k - axis_base) as usize].1
        } else {
            let v = (k / 2) as usize;
            let q = state.seam_q[v];
            if q.y.abs() <= tol && q.x > 0.0 {
                if k % 2 == 1 { TAU } else { 0.0 }
            } else {
                known
                    .and_then(|c| c.phi.get(*c.sources.get(v)? as usize).copied())
                    .unwrap_or_else(|| natural_azimuth(q))
            }
        }
    };
    let sp = &sp;
    let out = Mesh {
        positions: fresh
            .par_iter()
            .with_min_len(PAR_MIN)
            .map(|&k| sp.pos(vertex_of(k)))
            .collect(),
        uvs: if sp.has_uvs() {
            fresh
                .par_iter()
                .with_min_len(PAR_MIN)
                .map(|&k| sp.uv(vertex_of(k)))
                .collect()
        } else {
            Vec::new()
        },
        colors: if sp.has_colors() {
            fresh
                .par_iter()
                .with_min_len(PAR_MIN)
                .map(|&k| sp.color(vertex_of(k)))
                .collect()
        } else {
            Vec::new()
        },
        materials: segment.materials.clone(),
        triangles,
        tri_material,
    };
    SeamSplit {
        mesh: out,
        phi: fresh
            .par_iter()
            .with_min_len(PAR_MIN)
            .map(|&k| azimuth_of(k))
            .collect(),
        origin,
    }
}

/// Items per parallel job of [`split_at_seam_tol`].
const PAR_MIN: usize = 8192;

/// [`split_at_seam_tol`]'s mark of a triangle that is not plain.
const SPECIAL: u8 = 0xff;

/// Marks an axis copy's provisional key (its number among the axis copies below it).
const AXIS_KEY: u64 = 1 << 63;

/// What [`split_at_seam_tol`] knows of every vertex as it goes.
struct Output {
    /// Vertex `v` in the seam frame.
    seam_q: Vec<DVec2>,
    /// Provisional key of each axis copy, per (vertex, azimuth bits).
    axis_copies: IndexMap<(u32, u64), u64>,
    /// Vertex and azimuth of each axis copy.
    axis_keys: Vec<(u32, f64)>,
    tol: f64,
}

impl Output {
    /// Makes room for the vertices `verts` has added since the last call.
    fn extend(&mut self, verts: &Splitter, rot: &dyn Fn(DVec3) -> DVec2) {
        for v in self.seam_q.len()..verts.len() {
            let p = verts.pos(v as u32);
            self.seam_q.push(rot(p));
        }
    }

    /// The copy variant of each corner of a triangle with no corner on the axis, as bit k
    /// for corner k: 1 for a seam corner when the triangle has a corner with `y' < −tol`
    /// (φ = 2π), else 0.
    fn variants(&self, tri: [u32; 3]) -> u8 {
        let tol = self.tol;
        let q = tri.map(|v| self.seam_q[v as usize]);
        let far_side = q.iter().any(|q| q.y < -tol);
        (0..3).fold(0u8, |acc, k| {
            let seam = q[k].y.abs() <= tol && q[k].x > 0.0;
            acc | (((seam && far_side) as u8) << k)
        })
    }

    /// Step 3 for one triangle of the split mesh: its corners' keys (vertex `v`'s copies are
    /// keys `2v` (natural azimuth, or φ = 0 on the seam) and `2v + 1` (φ = 2π on the seam);
    /// an axis corner's copy per azimuth is an [`AXIS_KEY`] one).
    fn emit(&mut self, verts: &Splitter, tri: [u32; 3], rot: &dyn Fn(DVec3) -> DVec2) -> [u64; 3] {
        let tol = self.tol;
        // On the axis: r ≤ tol.
        let on = tri.map(|v| verts.pos(v).truncate().length() <= tol);
        let q = tri.map(|v| self.seam_q[v as usize]);
        let far_side = q.iter().any(|q| q.y < -tol);
        let azimuth = |k: usize| -> Option<f64> {
            if on[k] {
                None
            } else if q[k].y.abs() <= tol && q[k].x > 0.0 {
                Some(if far_side { TAU } else { 0.0 })
            } else {
                Some(natural_azimuth(q[k]))
            }
        };
        let mut keys = [0u64; 3];
        for k in 0..3 {
            keys[k] = if on[k] {
                let (j, l) = ((k + 1) % 3, (k + 2) % 3);
                let p = [tri[j], tri[l]].map(|v| verts.pos(v));
                let f = axis_azimuth(p[0], p[1], azimuth(j), azimuth(l), rot, tol);
                let next = AXIS_KEY | self.axis_keys.len() as u64;
                let key = *self
                    .axis_copies
                    .entry((tri[k], f.to_bits()))
                    .or_insert(next);
                if key == next {
                    self.axis_keys.push((tri[k], f));
                }
                key
            } else {
                let seam = q[k].y.abs() <= tol && q[k].x > 0.0;
                2 * tri[k] as u64 + (seam && far_side) as u64
            };
        }
        keys
    }
}

/// The axis pass's fast path: a triangle whose xy-projection `xy` lies strictly on one side
/// of a line `x = ±tol` or `y = ±tol` has no edge passing within `tol` of the axis and
/// cannot contain it.
fn axis_clear(xy: [DVec2; 3], tol: f64) -> bool {
    let clear = |f: &dyn Fn(DVec2) -> bool| xy.iter().all(|&q| f(q));
    clear(&|q| q.x > tol)
        || clear(&|q| q.x < -tol)
        || clear(&|q| q.y > tol)
        || clear(&|q| q.y < -tol)
}

/// The azimuth given to an axis corner: that of the midpoint of the opposite edge `(a, b)`,
/// whose corners have azimuths `fa`, `fb` (None on the axis).
fn axis_azimuth(
    a: DVec3,
    b: DVec3,
    fa: Option<f64>,
    fb: Option<f64>,
    rot: &dyn Fn(DVec3) -> DVec2,
    tol: f64,
) -> f64 {
    match (fa, fb) {
        (None, None) => 0.0,
        (Some(f), None) | (None, Some(f)) => f,
        (Some(fa), Some(fb)) => {
            let mean = 0.5 * (fa + fb);
            let m = rot(0.5 * (a + b));
            if m.length() <= tol {
                return mean;
            }
            let mut f = m.y.atan2(m.x);
            while f - mean > PI {
                f -= TAU;
            }
            while f - mean < -PI {
                f += TAU;
            }
            f.clamp(0.0, TAU)
        }
    }
}

/// `atan2(y', x')` in `[0, 2π)`.
fn natural_azimuth(q: DVec2) -> f64 {
    let a = q.y.atan2(q.x);
    if a < 0.0 { a + TAU } else { a }
}

/// Does an edge of `tri` cross the seam half-plane (`y' = 0`, `x' > 0`)?
/// `q[v]` is vertex `v` in the seam frame.
fn crosses_seam(q: &[DVec2], tri: [u32; 3], tol: f64) -> bool {
    (0..3).any(|k| {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        let (ql, qh) = (q[lo as usize], q[hi as usize]);
        let (cl, ch) = (classify(ql.y, tol), classify(qh.y, tol));
        if cl == Class::On || ch == Class::On || cl == ch {
            return false;
        }
        let t = ql.y / (ql.y - qh.y);
        ql.x + (qh.x - ql.x) * t > 0.0
    })
}

/// The weight along `lo → hi` at which the edge's xy-projection passes within `tol` of the
/// axis, strictly between its ends (farther than `tol` from both), if it does.
fn axis_crossing(lo: DVec3, hi: DVec3, tol: f64) -> Option<f64> {
    let (p, q) = (lo.truncate(), hi.truncate());
    if p.length() <= tol || q.length() <= tol {
        return None;
    }
    let d = q - p;
    let len2 = d.length_squared();
    if len2.is_nan() || len2 <= 0.0 {
        return None;
    }
    let t = -p.dot(d) / len2;
    let len = len2.sqrt();
    if t * len <= tol || (1.0 - t) * len <= tol {
        return None;
    }
    ((p + d * t).length() <= tol).then_some(t)
}

/// Axis pass for one triangle (see [`split_at_seam_tol`]), appending its pieces to `out`.
fn split_at_axis(
    sp: &mut Splitter,
    tri: [u32; 3],
    tol: f64,
    mat: u32,
    out: &mut Vec<([u32; 3], u32)>,
) {
    // Fast path: a triangle whose xy-projection lies strictly on one side of a line `x = ±tol`
    // or `y = ±tol` has no edge passing within `tol` of the axis and cannot contain it.
    if axis_clear(tri.map(|v| sp.pos(v).truncate()), tol) {
        out.push((tri, mat));
        return;
    }
    let onto_axis = |p: DVec3| DVec3::new(0.0, 0.0, p.z);
    // Split points on the edges (k, k + 1).
    let mut mid = [None; 3];
    for k in 0..3 {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        if axis_crossing(sp.pos(lo), sp.pos(hi), tol).is_some() {
            let make = |l: DVec3, h: DVec3| axis_crossing(l, h, tol).unwrap_or(0.5);
            mid[k] = Some(sp.edge_vertex(lo, hi, LEVEL_AXIS, make, onto_axis));
        }
    }
    let count = mid.iter().flatten().count();
    if count > 0 {
        let [a, b, c] = tri;
        let pieces: Vec<[u32; 3]> = match mid {
            [Some(m), None, None] => vec![[a, m, c], [m, b, c]],
            [None, Some(m), None] => vec![[a, b, m], [a, m, c]],
            [None, None, Some(m)] => vec![[a, b, m], [m, b, c]],
            [Some(x), Some(y), None] => vec![[a, x, c], [x, b, y], [x, y, c]],
            [None, Some(y), Some(z)] => vec![[a, b, z], [z, b, y], [z, y, c]],
            [Some(x), None, Some(z)] => vec![[a, x, z], [x, b, c], [x, c, z]],
            [Some(x), Some(y), Some(z)] => vec![[a, x, z], [x, b, y], [z, y, c], [x, y, z]],
            [None, None, None] => vec![tri],
        };
        out.extend(pieces.into_iter().map(|t| (t, mat)));
        return;
    }
    // Axis strictly inside the projection: fan around the piercing point.
    let p = tri.map(|v| sp.pos(v).truncate());
    if p.iter().any(|q| q.length() <= tol) {
        out.push((tri, mat));
        return;
    }
    let area2 = (p[1] - p[0]).perp_dot(p[2] - p[0]);
    if area2 == 0.0 || !area2.is_finite() {
        out.push((tri, mat));
        return;
    }
    // Signed distance of the axis from each edge line, positive inside.
    let inside = (0..3).all(|k| {
        let (u, v) = (p[k], p[(k + 1) % 3]);
        let e = v - u;
        let d = e.perp_dot(-u) / e.length() * area2.signum();
        d > tol
    });
    if !inside {
        out.push((tri, mat));
        return;
    }
    // Barycentric weights of the origin: λ_k ∝ the area opposite corner k.
    let l0 = (p[1]).perp_dot(p[2]) / area2;
    let l1 = (p[2]).perp_dot(p[0]) / area2;
    let l2 = 1.0 - l0 - l1;
    let m = sp.push_mix(tri[0], tri[1], l1 / (l0 + l1));
    let centre = sp.push_mix(m, tri[2], l2);
    let z = sp.pos(centre).z;
    sp.set_pos(centre, DVec3::new(0.0, 0.0, z));
    let [a, b, c] = tri;
    out.extend([[centre, a, b], [centre, b, c], [centre, c, a]].map(|t| (t, mat)));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::synth::{PotSpec, SplitMix, revolve, transform};
    use std::collections::HashSet;

    fn vase(around: usize, base: bool) -> Mesh {
        let spec = PotSpec {
            profile: vec![
                DVec2::new(0.0, 6.0),
                DVec2::new(5.0, 10.0),
                DVec2::new(12.0, 8.0),
                DVec2::new(17.0, 4.0),
                DVec2::new(20.0, 5.0),
            ],
            around,
            rings_per_span: 4,
            base,
            texture_size: (4, 4),
        };
        revolve(&spec, &|_, _| [1, 2, 3])
    }

    fn wrap(a: f64) -> f64 {
        (a + PI).rem_euclid(TAU) - PI
    }

    fn bits(p: DVec3) -> [u64; 3] {
        [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
    }

    /// The invariants of a seam split; returns it.
    fn check(mesh: &Mesh, seam: f64) -> SeamSplit {
        let s = split_at_seam(mesh, seam);
        let m = &s.mesh;
        let tol = default_tolerance(mesh);
        assert_eq!(s.phi.len(), m.positions.len());
        assert_eq!(
            m.uvs.len(),
            if mesh.uvs.is_empty() {
                0
            } else {
                m.positions.len()
            }
        );
        let rel = (m.area() - mesh.area()).abs() / mesh.area();
        assert!(rel < 1e-9, "area changed by {rel}");
        assert!(s.phi.iter().all(|f| (0.0..=TAU).contains(f)));
        let old: HashSet<[u64; 3]> = mesh.positions.iter().map(|&p| bits(p)).collect();
        for (p, &f) in m.positions.iter().zip(&s.phi) {
            let (x, y) = (
                p.x * seam.cos() + p.y * seam.sin(),
                -p.x * seam.sin() + p.y * seam.cos(),
            );
            let r = p.truncate().length();
            if r > tol {
                assert!(wrap(f - y.atan2(x)).abs() < 1e-9, "phi {f} at {p}");
            }
            if !old.contains(&bits(*p)) {
                // New vertices only on the seam half-plane or on the axis.
                assert!(
                    r <= tol || (y.abs() <= tol && x > 0.0),
                    "new vertex {p} off the seam"
                );
            }
        }
        for (t, tri) in m.triangles.iter().enumerate() {
            let f = tri.map(|v| s.phi[v as usize]);
            let spread = f[0].max(f[1]).max(f[2]) - f[0].min(f[1]).min(f[2]);
            assert!(spread < PI, "triangle {t}: spread {spread}");
            assert!(m.triangle_area(t) > 0.0, "triangle {t} has no area");
        }
        // A triangle left alone is the segment's, corner for corner; the others are pieces
        // of split ones (less area).
        assert_eq!(s.origin.len(), m.triangles.len());
        for (t, &o) in s.origin.iter().enumerate() {
            let corners = m.triangles[t].map(|v| bits(m.positions[v as usize]));
            match mesh.triangles.get(o as usize) {
                Some(w) => assert_eq!(corners, w.map(|v| bits(mesh.positions[v as usize]))),
                None => assert_eq!(o, u32::MAX),
            }
        }
        s
    }

    /// Bits of a split's vertices, azimuths and triangles.
    fn split_bits(s: &SeamSplit) -> (Vec<[u64; 3]>, Vec<u64>, Vec<[u32; 3]>) {
        (
            s.mesh.positions.iter().map(|&p| bits(p)).collect(),
            s.phi.iter().map(|f| f.to_bits()).collect(),
            s.mesh.triangles.clone(),
        )
    }

    #[test]
    fn known_azimuths_give_the_same_split_bit_for_bit() {
        let m = vase(48, true);
        let n = m.positions.len() as u32;
        // A "wall" holding the segment's vertices in reverse order; segment vertex 0 and 5
        // are marked as not the wall's (their azimuths are computed).
        let wall: Vec<DVec3> = m.positions.iter().rev().copied().collect();
        let mut sources: Vec<u32> = (0..n).map(|v| n - 1 - v).collect();
        sources[0] = n;
        sources[5] = u32::MAX;
        for deg in [37.0f64, 37.5, 200.0, -100.0] {
            let seam = deg.to_radians();
            let tol = default_tolerance(&m);
            let phi = natural_azimuths(&wall, seam);
            let known = KnownAzimuths {
                sources: &sources,
                phi: &phi,
            };
            let want = split_bits(&split_at_seam_tol(&m, seam, tol));
            let got = split_bits(&split_at_seam_known(&m, seam, tol, Some(known), None));
            assert_eq!(got, want, "seam {deg}°");
            // Azimuths that are not the wall's would show: the cache is read.
            let wrong: Vec<f64> = phi.iter().map(|f| f + 1.0).collect();
            let wrong = KnownAzimuths {
                sources: &sources,
                phi: &wrong,
            };
            let moved = split_bits(&split_at_seam_known(&m, seam, tol, Some(wrong), None));
            assert_ne!(moved.1, want.1, "seam {deg}°");
            // A source list of the wrong length is ignored.
            let short = KnownAzimuths {
                sources: &sources[1..],
                phi: &phi,
            };
            let got = split_bits(&split_at_seam_known(&m, seam, tol, Some(short), None));
            assert_eq!(got, want, "seam {deg}°");
        }
    }

    /// Triangles known to be clear of the seam and the axis give the same split bit for bit,
    /// at seams between and through vertex columns, with a base disc around the axis.
    #[test]
    fn known_clear_triangles_give_the_same_split_bit_for_bit() {
        let m = vase(48, true);
        let n = m.triangles.len() as u32;
        // A "wall" holding the segment's triangles in reverse order; triangle 3 is marked as
        // not the wall's.
        let wall = Mesh {
            triangles: m.triangles.iter().rev().copied().collect(),
            ..m.clone()
        };
        let mut origin: Vec<u32> = (0..n).map(|t| n - 1 - t).collect();
        origin[3] = u32::MAX;
        let tol = default_tolerance(&m);
        for deg in [0.0f64, 37.0, 37.5, 200.0, -100.0] {
            let seam = deg.to_radians();
            let want = split_at_seam_tol(&m, seam, tol);
            for wall_tol in [tol, 2.0 * tol, 0.05] {
                let clear = clear_triangles(&wall, seam, wall_tol);
                let count = clear.iter().filter(|&&c| c).count();
                assert!(count > 0 && count < clear.len(), "seam {deg}°: {count}");
                let known = KnownClear {
                    origin: &origin,
                    clear: &clear,
                    tol: wall_tol,
                };
                let got = split_at_seam_known(&m, seam, tol, None, Some(known));
                assert_eq!(split_bits(&got), split_bits(&want), "seam {deg}°");
                assert_eq!(got.origin, want.origin, "seam {deg}°");
            }
            // Flags for a smaller tolerance than the split's are not used: all clear would
            // leave the seam's triangles whole.
            let all = vec![true; m.triangles.len()];
            let loose = KnownClear {
                origin: &origin,
                clear: &all,
                tol: 0.5 * tol,
            };
            let got = split_at_seam_known(&m, seam, tol, None, Some(loose));
            assert_eq!(split_bits(&got), split_bits(&want), "seam {deg}°");
        }
    }

    #[test]
    fn vase_at_many_seams() {
        let m = vase(48, true);
        for deg in [37.0, 0.0, 37.5, 180.0, -100.0, 400.0, 359.99] {
            check(&m, f64::to_radians(deg));
        }
    }

    #[test]
    fn split_counts_at_37_and_at_a_vertex_column() {
        let m = vase(48, true);
        // 37° lies inside column span 30°..37.5°: per ring row both triangles of that quad
        // are split into 3 (+2 each), and the base triangle there is split through the
        // centre into 2 (+1).
        let rows = 4 * 4;
        let s = check(&m, 37f64.to_radians());
        assert_eq!(s.mesh.triangles.len(), m.triangles.len() + 2 * 2 * rows + 1);
        // Exactly on column 5 (37.5°): nothing is split, the column's vertices are duplicated
        // (φ = 0 and 2π).
        let s = check(&m, 37.5f64.to_radians());
        assert_eq!(s.mesh.triangles.len(), m.triangles.len());
        let zero = s.phi.iter().filter(|&&f| f == 0.0).count();
        let full = s.phi.iter().filter(|&&f| f == TAU).count();
        assert_eq!((zero, full), (rows + 1, rows + 1));
        // Both copies of each seam vertex sit at the same place.
        let at = |want: f64| -> HashSet<[u64; 3]> {
            (0..s.phi.len())
                .filter(|&v| s.phi[v] == want)
                .map(|v| bits(s.mesh.positions[v]))
                .collect()
        };
        assert_eq!(at(0.0), at(TAU));
    }

    #[test]
    fn base_centre_takes_the_opposite_midpoint_azimuth() {
        let m = vase(12, true);
        let seam = 37f64.to_radians();
        let s = check(&m, seam);
        let mut seen = 0;
        for tri in &s.mesh.triangles {
            for k in 0..3 {
                let v = tri[k] as usize;
                if s.mesh.positions[v].truncate().length() > 0.0 {
                    continue;
                }
                let mid = 0.5
                    * (s.mesh.positions[tri[(k + 1) % 3] as usize]
                        + s.mesh.positions[tri[(k + 2) % 3] as usize]);
                let want = mid.y.atan2(mid.x) - seam;
                assert!(wrap(s.phi[v] - want).abs() < 1e-12);
                seen += 1;
            }
        }
        // 12 base triangles, one split in two through the centre.
        assert_eq!(seen, 13);
    }

    #[test]
    fn tiny_pole_cap_is_split_at_the_axis() {
        let ring = |deg: f64, z: f64| {
            let a = deg.to_radians();
            DVec3::new(a.cos(), a.sin(), z)
        };
        let m = Mesh {
            positions: vec![ring(10.0, 0.0), ring(130.0, 0.5), ring(250.0, 1.0)],
            uvs: vec![DVec2::ZERO, DVec2::X, DVec2::Y],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        for deg in [0.0, 70.0, 200.0, 10.0] {
            let s = check(&m, f64::to_radians(deg));
            let on_axis = s
                .mesh
                .positions
                .iter()
                .filter(|p| p.truncate().length() == 0.0)
                .count();
            assert!(on_axis >= 3, "axis corner copies: {on_axis}");
            let n = if deg == 10.0 { 3 } else { 4 };
            assert_eq!(s.mesh.triangles.len(), n, "seam {deg}°");
        }
    }

    #[test]
    fn edge_through_the_axis_is_split_once() {
        // A square split along the diagonal (1,1)–(−1,−1), which passes through the axis.
        let m = Mesh {
            positions: vec![
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::new(-1.0, 1.0, 0.2),
                DVec3::new(-1.0, -1.0, 0.4),
                DVec3::new(1.0, -1.0, 0.2),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            ..Mesh::default()
        };
        let s = check(&m, 0.0);
        // Axis pass: 2 → 4 around one shared axis vertex; the seam then splits (P, 3, 0).
        assert_eq!(s.mesh.triangles.len(), 5);
        let centres: HashSet<[u64; 3]> = s
            .mesh
            .positions
            .iter()
            .filter(|p| p.truncate().length() == 0.0)
            .map(|&p| bits(p))
            .collect();
        assert_eq!(centres.len(), 1);
    }

    #[test]
    fn random_orientations_and_soups() {
        let m = vase(32, true);
        let mut rng = SplitMix(5);
        for _ in 0..6 {
            let r = transform(&m, DVec3::Z, rng.uniform() * TAU, DVec3::ZERO);
            check(&r, rng.uniform() * TAU);
        }
        // Small triangles scattered around the axis (none contains it).
        let mut soup = Mesh::default();
        for t in 0..400u32 {
            let (a, r, z) = (
                rng.uniform() * TAU,
                3.0 + 5.0 * rng.uniform(),
                10.0 * rng.uniform(),
            );
            let c = DVec3::new(r * a.cos(), r * a.sin(), z);
            for _ in 0..3 {
                let p = c + DVec3::new(rng.gauss(), rng.gauss(), rng.gauss()) * 0.7;
                soup.positions.push(p);
                soup.uvs.push(DVec2::new(p.x - p.z, p.y + 2.0 * p.z));
            }
            soup.triangles.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        for _ in 0..4 {
            let s = check(&soup, rng.uniform() * TAU);
            for (p, uv) in s.mesh.positions.iter().zip(&s.mesh.uvs) {
                assert!((*uv - DVec2::new(p.x - p.z, p.y + 2.0 * p.z)).length() < 1e-9);
            }
        }
    }
}
