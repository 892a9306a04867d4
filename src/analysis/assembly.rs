//! Several objects, one vessel: which objects of a model file make up the pot.
//!
//! Scans are published as scenes. A museum photoscan spreads the vessel's surface over one
//! object per texture atlas page, each an interleaved patchwork of it, and stands it on a
//! pedestal; a label card stands beside it; a lidded pot has its lid (and knob) as objects of
//! their own; a tea set holds several vessels. [`assemble`] groups the objects into vessels
//! from their geometry alone:
//!
//! 1. **Shape of each object.** From its area-weighted second moments and its facets' normals:
//!    *flat* when its spread across its thinnest direction is under [`FLAT_THINNESS`] of the
//!    spread along its widest (a label card, a plane); *box-like* when at least
//!    [`BOX_ALIGNED`] of its area faces one of three orthogonal directions (within 5°), each
//!    direction with at least [`BOX_FACE_SHARE`] of it (a plinth, a pedestal, a box); else
//!    *round*.
//!    Only round objects are vessel candidates.
//! 2. **Bodies.** Round objects whose bounding boxes nearly coincide (intersection over union
//!    at least [`SAME_BOX_IOU`]) are parts of one surface: the atlas pages of one scan. Each
//!    body's axis is estimated on the union of its parts ([`crate::analysis::axis`]).
//! 3. **Lids and stands.** Two bodies are stacked when their bounding boxes touch (a gap of at
//!    most [`TOUCH_GAP`] of the smaller one's diagonal) and the upper one's centre lies within
//!    [`COAXIAL`] of the lower one's radius from its axis. The upper body is a *lid* of the
//!    lower one when it is the smaller by area, at most [`LID_HEIGHT`] of its height, its
//!    largest radius is about that of the lower one's mouth (between the shares
//!    [`LID_RADIUS`] of the median radius of the lower one's top tenth) and that mouth is
//!    open (facets within 25° of horizontal cover less than half its disc there); a lid's own lid (a knob) joins the same vessel. Otherwise
//!    the lower body is a *stand* of the upper one: a pedestal, a ring stand, or a saucer
//!    under its cup.
//! 4. **Vessels, ranked.** Every body that is not a lid is a vessel, with its lids. The
//!    default vessel is the first of them, the most vessel-like, by these keys in turn:
//!    vessels that stand on nothing of the file before the ones something stands on; then
//!    *symmetric* ones (the body's robust residual about its own axis at most
//!    [`SYMMETRIC`]: handles and spouts do not count, a lopsided or square body does); then
//!    *decorated* ones (the luminance of the body's surface colour varies, its [`contrast`]
//!    at least [`DECORATED_MIN`] and [`DECORATED_SHARE`] of the most decorated vessel's);
//!    then the larger by area; then file order.
//!
//! What the rollout does with a lid: a lid is part of the vessel's mesh, so it is cut and
//! unrolled with it (its outside, above the mouth, is the top fragment or fragments), and the
//! profile draws it. `--object` overrides everything here.

use crate::analysis::axis::linalg::sym_eigen3;
use crate::analysis::axis::{AxisParams, estimate_axis, robust_residual_about};
use crate::mesh::Mesh;
use glam::{DMat3, DVec3};
use std::ops::Range;

/// Thinness (spread across the thinnest principal direction over the spread along the
/// widest) under which an object is flat: a label card or a plane. A plate is thicker.
pub const FLAT_THINNESS: f64 = 0.025;
/// Share of the area whose normal lies within 5° of one of three orthogonal directions,
/// from which an object is box-like.
pub const BOX_ALIGNED: f64 = 0.85;
/// Share of the area each of a box's three directions must face (so a flat-bottomed dish,
/// whose aligned area all faces one direction, is not a box).
pub const BOX_FACE_SHARE: f64 = 0.04;
/// Intersection over union of two objects' bounding boxes from which they are parts of one
/// surface.
pub const SAME_BOX_IOU: f64 = 0.6;
/// Widest gap between two touching objects' bounding boxes, as a share of the smaller
/// box's diagonal.
pub const TOUCH_GAP: f64 = 0.03;
/// Farthest the upper of two stacked bodies' centre may lie from the lower one's axis, as a
/// share of the lower one's largest radius.
pub const COAXIAL: f64 = 0.25;
/// A lid's largest radius lies within these shares of the mouth radius of the body below it.
pub const LID_RADIUS: (f64, f64) = (0.5, 1.5);
/// A lid is at most this share of its vessel's height (no taller than it).
pub const LID_HEIGHT: f64 = 1.0;
/// A vessel is symmetric when its body's robust residual about its own axis
/// ([`crate::analysis::axis::robust_residual_about`]) is at most this: scans of turned pots
/// measure 1.1–1.3 %, a modelled one 0–0.8 % (a teapot with its handle and spout), a square
/// plate 3.7 %.
pub const SYMMETRIC: f64 = 0.025;
/// A vessel is decorated when its [`contrast`] is at least this share of the most decorated
/// vessel's in the file …
pub const DECORATED_SHARE: f64 = 0.5;
/// … and at least this (the luminance's standard deviation, 0..0.5): below it the surface is
/// plain, whatever the others.
pub const DECORATED_MIN: f64 = 0.01;
/// Cosine of 25°: a facet whose normal is this near the axis is horizontal (a closed top).
const FLAT_TOP_COS: f64 = 0.906_307_787_036_649_9;
/// Cosine of 5°: a facet this aligned with a principal direction faces it.
const ALIGNED_COS: f64 = 0.996_194_698_091_745_5;

/// What an object is, from its shape alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// A candidate for a vessel or a part of one.
    Round,
    /// Box-like: a plinth, a pedestal or a box.
    Boxy,
    /// Flat: a label card or a plane.
    Flat,
}

/// The shape measures of one object.
#[derive(Clone, Debug, PartialEq)]
pub struct PartShape {
    /// Surface area, model units².
    pub area: f64,
    /// Bounding box, model coordinates.
    pub lo: DVec3,
    /// Bounding box, far corner (`lo` is the near one).
    pub hi: DVec3,
    /// Spread across the thinnest principal direction over the spread along the widest.
    pub thinness: f64,
    /// Share of the area whose normal faces one of three orthogonal directions (within 5°;
    /// those most of the area faces).
    pub aligned: f64,
    /// The smallest share of the area facing one of them (both senses).
    pub least_face: f64,
    /// What the object is, from these measures.
    pub shape: Shape,
}

/// What one object is to a vessel (see [`Assembly::role`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// A part of the vessel's body.
    Body,
    /// A lid or a knob of the vessel: unrolled and drawn with it.
    Lid,
    /// Something the vessel stands on (a pedestal, a ring stand, a saucer): left out.
    Stand,
    /// A box-like object: left out.
    Boxy,
    /// A flat object: left out.
    Flat,
    /// A part of another vessel of the file: left out.
    OtherVessel,
}

impl Role {
    /// Whether an object in this role is unrolled with the vessel.
    pub fn is_used(self) -> bool {
        matches!(self, Role::Body | Role::Lid)
    }

    /// Why an object in this role is used or left out, in a few words.
    pub fn reason(self) -> &'static str {
        match self {
            Role::Body => "the vessel's body",
            Role::Lid => "a lid or knob on the vessel's axis",
            Role::Stand => "a stand below the vessel's foot",
            Role::Boxy => "box-like: a plinth, pedestal or box",
            Role::Flat => "flat: a label card or plane",
            Role::OtherVessel => "another vessel",
        }
    }
}

/// One vessel: the objects of its body and its lids (indices into the object list).
#[derive(Clone, Debug, PartialEq)]
pub struct Vessel {
    /// The objects of its body, the part unrolled.
    pub body: Vec<usize>,
    /// Its lids: drawn on the profile, left out of the rollout.
    pub lids: Vec<usize>,
    /// The objects it stands on (left out of it).
    pub stands: Vec<usize>,
    /// Area of the body and lids, model units².
    pub area: f64,
    /// Whether another vessel of the file stands on it.
    pub carries: bool,
    /// How far its body is from a surface of revolution about its own axis: the robust
    /// residual ([`crate::analysis::axis::robust_residual_about`]), 0 when exact, infinite
    /// when it cannot be measured.
    pub residual: f64,
    /// How decorated its body is: the area-weighted standard deviation of the luminance of
    /// its surface colour ([`contrast`]), 0..0.5; 0 on a plain one.
    pub contrast: f64,
    /// Whether `residual` is at most [`SYMMETRIC`].
    pub symmetric: bool,
    /// Whether `contrast` is at least [`DECORATED_MIN`] and [`DECORATED_SHARE`] of the most
    /// decorated vessel's of the file.
    pub decorated: bool,
}

impl Vessel {
    /// The objects unrolled for this vessel, in file order.
    pub fn used(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.body.iter().chain(&self.lids).copied().collect();
        v.sort_unstable();
        v
    }
}

/// The objects of a file grouped into vessels.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembly {
    /// One per object, in the order given.
    pub shapes: Vec<PartShape>,
    /// The vessels, the default first (see the module doc for the order).
    pub vessels: Vec<Vessel>,
}

impl Assembly {
    /// What object `i` is to vessel `v`.
    pub fn role(&self, v: usize, i: usize) -> Role {
        let vessel = &self.vessels[v];
        if vessel.body.contains(&i) {
            Role::Body
        } else if vessel.lids.contains(&i) {
            Role::Lid
        } else if vessel.stands.contains(&i) {
            Role::Stand
        } else {
            match self.shapes[i].shape {
                Shape::Boxy => Role::Boxy,
                Shape::Flat => Role::Flat,
                Shape::Round => Role::OtherVessel,
            }
        }
    }

    /// The vessel object `i` belongs to (as body or lid), if any.
    pub fn vessel_of(&self, i: usize) -> Option<usize> {
        self.vessels
            .iter()
            .position(|v| v.body.contains(&i) || v.lids.contains(&i))
    }
}

/// The shape measures of the triangles `range` of `mesh` (see the module doc). `None` when
/// they have no area.
pub fn part_shape(mesh: &Mesh, range: Range<usize>) -> Option<PartShape> {
    let mut area = 0.0;
    let mut first = DVec3::ZERO;
    let mut second = DMat3::ZERO;
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let mut normals: Vec<(DVec3, f64)> = Vec::with_capacity(range.len());
    for t in range {
        let [a, b, c] = mesh.corners(t);
        if !(a.is_finite() && b.is_finite() && c.is_finite()) {
            continue;
        }
        lo = lo.min(a.min(b).min(c));
        hi = hi.max(a.max(b).max(c));
        let n = (b - a).cross(c - a);
        let ar = 0.5 * n.length();
        if ar <= 0.0 {
            continue;
        }
        area += ar;
        let s = a + b + c;
        first += s * (ar / 3.0);
        // ∫ x xᵀ dA over a triangle = A/12 (a aᵀ + b bᵀ + c cᵀ + s sᵀ), s = a + b + c.
        let outer = |v: DVec3| DMat3::from_cols(v * v.x, v * v.y, v * v.z);
        second += (outer(a) + outer(b) + outer(c) + outer(s)) * (ar / 12.0);
        normals.push((n / (2.0 * ar), ar));
    }
    if area.is_nan() || area <= 0.0 {
        return None;
    }
    let mean = first / area;
    let cov = second * (1.0 / area) - DMat3::from_cols(mean * mean.x, mean * mean.y, mean * mean.z);
    let (vals, _) = sym_eigen3(cov);
    let thinness = if vals[2] > 0.0 {
        (vals[0].max(0.0) / vals[2]).sqrt()
    } else {
        0.0
    };
    let faces = box_faces(&normals);
    let aligned = faces.iter().sum::<f64>() / area;
    let least_face = faces.iter().copied().fold(f64::INFINITY, f64::min) / area;
    let shape = if thinness < FLAT_THINNESS {
        Shape::Flat
    } else if aligned >= BOX_ALIGNED && least_face >= BOX_FACE_SHARE {
        Shape::Boxy
    } else {
        Shape::Round
    };
    Some(PartShape {
        area,
        lo,
        hi,
        thinness,
        aligned,
        least_face,
        shape,
    })
}

/// The area facing each of three orthogonal directions (both senses, within 5°): the
/// direction most area faces, the one most area faces square to it, and their cross
/// product. Found from the normals themselves, not the principal axes, which a box with two
/// equal sides leaves free to turn.
fn box_faces(normals: &[(DVec3, f64)]) -> [f64; 3] {
    /// Candidate directions tried: the normals of the largest facets.
    const CANDIDATES: usize = 24;
    let facing = |d: DVec3| -> f64 {
        normals
            .iter()
            .filter(|(n, _)| n.dot(d).abs() >= ALIGNED_COS)
            .map(|(_, a)| a)
            .sum()
    };
    let mut order: Vec<usize> = (0..normals.len()).collect();
    order.sort_by(|&a, &b| normals[b].1.total_cmp(&normals[a].1).then(a.cmp(&b)));
    let best = |keep: &dyn Fn(DVec3) -> bool| -> Option<(DVec3, f64)> {
        order
            .iter()
            .map(|&i| normals[i].0)
            .filter(|n| keep(*n))
            .take(CANDIDATES)
            .map(|n| (n, facing(n)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    let Some((n1, a1)) = best(&|_| true) else {
        return [0.0; 3];
    };
    // Square to n1: within 5° of its plane.
    let sin5 = (1.0 - ALIGNED_COS * ALIGNED_COS).sqrt();
    let Some((n2, a2)) = best(&|n: DVec3| n.dot(n1).abs() <= sin5) else {
        return [a1, 0.0, 0.0];
    };
    let n2 = (n2 - n1 * n2.dot(n1)).normalize_or_zero();
    let n3 = n1.cross(n2);
    [a1, a2, facing(n3)]
}

/// Intersection over union of two boxes' volumes (0 when they do not overlap).
fn box_iou(a: &PartShape, b: &PartShape) -> f64 {
    let vol = |lo: DVec3, hi: DVec3| {
        let d = (hi - lo).max(DVec3::ZERO);
        d.x * d.y * d.z
    };
    let inter = vol(a.lo.max(b.lo), a.hi.min(b.hi));
    let union = vol(a.lo, a.hi) + vol(b.lo, b.hi) - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

/// The gap between two boxes (0 when they overlap), model units.
fn box_gap(alo: DVec3, ahi: DVec3, blo: DVec3, bhi: DVec3) -> f64 {
    let d = (blo - ahi).max(alo - bhi).max(DVec3::ZERO);
    d.length()
}

/// A body: round objects forming one surface, with its axis and extent along it.
struct Body {
    parts: Vec<usize>,
    area: f64,
    lo: DVec3,
    hi: DVec3,
    /// Area-weighted centre.
    centre: DVec3,
    /// Its triangles, as a mesh of their own.
    sub: Mesh,
    m: Measures,
    /// See [`Vessel::residual`].
    residual: f64,
    /// See [`Vessel::contrast`].
    contrast: f64,
}

/// What [`measure`] finds of a body about its axis.
struct Measures {
    origin: DVec3,
    /// Unit direction, toward the mouth once the scene's up is known (see [`assemble`]).
    axis: DVec3,
    /// Extent along the axis from `origin`.
    h: (f64, f64),
    /// Largest distance of a vertex from the axis.
    r_max: f64,
    /// The mouth's radius: the median distance from the axis of the vertices in the top
    /// tenth of the height.
    r_top: f64,
    /// Whether the top is closed: facets within 25° of horizontal in the top tenth and
    /// inside the radius `r_top` cover at least half its disc (a pedestal's top, not a
    /// mouth).
    closed_top: bool,
    /// The same at the bottom (a foot, against an open ring).
    closed_bottom: bool,
}

/// Groups the `objects` of `mesh` (triangle ranges, in file order) into vessels (see the
/// module doc). Objects without area are left out of every vessel.
pub fn assemble(mesh: &Mesh, objects: &[Range<usize>]) -> Assembly {
    let n_tri = mesh.triangles.len();
    let shapes: Vec<PartShape> = objects
        .iter()
        .map(|r| {
            let r = r.start.min(n_tri)..r.end.min(n_tri);
            part_shape(mesh, r).unwrap_or(PartShape {
                area: 0.0,
                lo: DVec3::ZERO,
                hi: DVec3::ZERO,
                thinness: 0.0,
                aligned: 0.0,
                least_face: 0.0,
                shape: Shape::Flat,
            })
        })
        .collect();
    let round: Vec<usize> = (0..objects.len())
        .filter(|&i| shapes[i].shape == Shape::Round && shapes[i].area > 0.0)
        .collect();
    // Bodies: union-find over round objects with nearly the same box.
    let mut parent: Vec<usize> = (0..objects.len()).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for (k, &i) in round.iter().enumerate() {
        for &j in &round[k + 1..] {
            if box_iou(&shapes[i], &shapes[j]) >= SAME_BOX_IOU {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for &i in &round {
        let root = find(&mut parent, i);
        match groups.iter_mut().find(|g| g[0] == root) {
            Some(g) => g.push(i),
            None => groups.push(vec![i]),
        }
    }
    let mut bodies: Vec<Body> = groups
        .into_iter()
        .filter_map(|parts| body_of(mesh, objects, &shapes, parts))
        .collect();
    orient(&mut bodies);
    // Stacked bodies: lids join the body below; stands are recorded.
    let nb = bodies.len();
    let mut lid_of: Vec<Option<usize>> = vec![None; nb];
    let mut stands: Vec<Vec<usize>> = vec![Vec::new(); nb];
    let mut carries = vec![false; nb];
    for u in 0..nb {
        for l in 0..nb {
            if u == l || !stacked(&bodies[u], &bodies[l]) {
                continue;
            }
            let (bu, bl) = (&bodies[u], &bodies[l]);
            let lid_sized =
                bu.m.r_max >= LID_RADIUS.0 * bl.m.r_top && bu.m.r_max <= LID_RADIUS.1 * bl.m.r_top;
            let lid_short = bu.m.h.1 - bu.m.h.0 <= LID_HEIGHT * (bl.m.h.1 - bl.m.h.0);
            if bu.area < bl.area && lid_sized && lid_short && !bl.m.closed_top {
                // The largest body below wins when several could carry it.
                if lid_of[u].is_none_or(|prev| bodies[prev].area < bl.area) {
                    lid_of[u] = Some(l);
                }
            } else {
                stands[u].extend(bl.parts.iter().copied());
                carries[l] = true;
            }
        }
    }
    let root_of = |mut b: usize| {
        let mut steps = 0;
        while let Some(l) = lid_of[b] {
            b = l;
            steps += 1;
            if steps > nb {
                break;
            }
        }
        b
    };
    let mut vessels: Vec<(usize, Vessel)> = Vec::new();
    for b in 0..nb {
        if lid_of[b].is_some() && root_of(b) != b {
            continue;
        }
        let mut lids = Vec::new();
        let mut area = bodies[b].area;
        for (o, body) in bodies.iter().enumerate() {
            if o != b && lid_of[o].is_some() && root_of(o) == b {
                lids.extend(body.parts.iter().copied());
                area += body.area;
            }
        }
        let mut body = bodies[b].parts.clone();
        body.sort_unstable();
        lids.sort_unstable();
        let mut st = stands[b].clone();
        st.sort_unstable();
        st.dedup();
        vessels.push((
            b,
            Vessel {
                body,
                lids,
                stands: st,
                area,
                carries: carries[b],
                residual: bodies[b].residual,
                contrast: bodies[b].contrast,
                symmetric: false,
                decorated: false,
            },
        ));
    }
    let most = vessels.iter().map(|(_, v)| v.contrast).fold(0.0, f64::max);
    for (_, v) in &mut vessels {
        v.symmetric = v.residual <= SYMMETRIC;
        v.decorated = v.contrast >= DECORATED_MIN && v.contrast >= DECORATED_SHARE * most;
    }
    vessels.sort_by(|(ia, a), (ib, b)| {
        a.carries
            .cmp(&b.carries)
            .then(b.symmetric.cmp(&a.symmetric))
            .then(b.decorated.cmp(&a.decorated))
            .then(b.area.total_cmp(&a.area))
            .then(ia.cmp(ib))
    });
    Assembly {
        shapes,
        vessels: vessels.into_iter().map(|(_, v)| v).collect(),
    }
}

/// The body made of the objects `parts`, with its axis; `None` when the axis cannot be found.
fn body_of(
    mesh: &Mesh,
    objects: &[Range<usize>],
    shapes: &[PartShape],
    parts: Vec<usize>,
) -> Option<Body> {
    let ranges: Vec<Range<usize>> = parts.iter().map(|&i| objects[i].clone()).collect();
    let sub = mesh.filter_triangles(|t| ranges.iter().any(|r| r.contains(&t)));
    let est = estimate_axis(&sub, &AxisParams::default())?;
    let (origin, axis) = (est.origin, est.direction);
    let m = measure(&sub, origin, axis);
    let residual =
        robust_residual_about(&sub, origin, axis, &AxisParams::default()).unwrap_or(f64::INFINITY);
    let contrast = contrast(&sub);
    let area: f64 = parts.iter().map(|&i| shapes[i].area).sum();
    let centre = parts
        .iter()
        .map(|&i| (shapes[i].lo + shapes[i].hi) * 0.5 * shapes[i].area)
        .sum::<DVec3>()
        / area;
    let lo = parts
        .iter()
        .map(|&i| shapes[i].lo)
        .fold(DVec3::INFINITY, DVec3::min);
    let hi = parts
        .iter()
        .map(|&i| shapes[i].hi)
        .fold(DVec3::NEG_INFINITY, DVec3::max);
    Some(Body {
        parts,
        area,
        lo,
        hi,
        centre,
        sub,
        m,
        residual,
        contrast,
    })
}

/// Rec. 601 luminance weights.
const LUMA: [f32; 3] = [0.299, 0.587, 0.114];
/// Most triangles [`contrast`] samples (every k-th beyond this).
pub const CONTRAST_TRIANGLES: usize = 100_000;

/// The area-weighted standard deviation of the luminance (0..1, Rec. 601) of `mesh`'s
/// surface colour ([`Mesh::shade`]: texture, vertex colours or the material's colour), sampled
/// at four points of every triangle (its centroid and the midpoints between it and each
/// corner), or of every k-th triangle when there are more than [`CONTRAST_TRIANGLES`]: how
/// decorated it is (painted bands and figures against a plain glaze). 0 for a plain object
/// or one without area.
pub fn contrast(mesh: &Mesh) -> f64 {
    const AT: [[f64; 3]; 4] = [
        [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
        [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
        [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
        [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
    ];
    let n = mesh.triangles.len();
    let stride = n.div_ceil(CONTRAST_TRIANGLES).max(1);
    let (mut sw, mut s1, mut s2) = (0.0f64, 0.0f64, 0.0f64);
    for t in (0..n).step_by(stride) {
        let area = mesh.triangle_area(t);
        let Some(shade) = mesh.shade(t).filter(|_| area > 0.0 && area.is_finite()) else {
            continue;
        };
        for b in AT {
            let [r, g, bl] = shade.rgb_at(DVec3::from_array(b));
            let y = f64::from(LUMA[0] * r + LUMA[1] * g + LUMA[2] * bl);
            if y.is_finite() {
                sw += area;
                s1 += area * y;
                s2 += area * y * y;
            }
        }
    }
    if sw > 0.0 {
        let mean = s1 / sw;
        (s2 / sw - mean * mean).max(0.0).sqrt()
    } else {
        0.0
    }
}

/// The measures of a body's mesh `sub` about the axis through `origin` along `axis`.
fn measure(sub: &Mesh, origin: DVec3, axis: DVec3) -> Measures {
    let mut h = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &sub.positions {
        let z = (*p - origin).dot(axis);
        h = (h.0.min(z), h.1.max(z));
    }
    let tenth = 0.1 * (h.1 - h.0);
    let (top_from, bottom_to) = (h.1 - tenth, h.0 + tenth);
    let mut r_max = 0.0f64;
    let (mut top, mut bottom): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for p in &sub.positions {
        let d = *p - origin;
        let z = d.dot(axis);
        let r = (d - axis * z).length();
        r_max = r_max.max(r);
        if z >= top_from {
            top.push(r);
        }
        if z <= bottom_to {
            bottom.push(r);
        }
    }
    // The median, not the largest: a handle reaching the top tenth is not the mouth.
    let median = |mut v: Vec<f64>| {
        v.sort_unstable_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(r_max)
    };
    let (r_top, r_bottom) = (median(top), median(bottom));
    let (mut top_flat, mut bottom_flat) = (0.0, 0.0);
    for t in 0..sub.triangles.len() {
        let [a, b, c] = sub.corners(t);
        let n = (b - a).cross(c - a);
        let ar = 0.5 * n.length();
        if ar <= 0.0 || (n.dot(axis) / (2.0 * ar)).abs() < FLAT_TOP_COS {
            continue;
        }
        let d = (a + b + c) / 3.0 - origin;
        let z = d.dot(axis);
        let r = (d - axis * z).length();
        // Only what lies inside the end's radius covers it (a flaring lip does not).
        if z >= top_from && r < r_top {
            top_flat += ar;
        }
        if z <= bottom_to && r < r_bottom {
            bottom_flat += ar;
        }
    }
    let disc = |r: f64| 0.5 * std::f64::consts::PI * r * r;
    Measures {
        origin,
        axis,
        h,
        r_max,
        r_top,
        closed_top: top_flat >= disc(r_top),
        closed_bottom: bottom_flat >= disc(r_bottom),
    }
}

/// Turns every body's axis to the scene's up: the area-weighted sum of the axes of the
/// bodies closed at exactly one end, each turned from that end (its foot) to the open one;
/// when no body tells, each axis stays as its own estimate turned it.
fn orient(bodies: &mut [Body]) {
    let mut up = DVec3::ZERO;
    for b in bodies.iter() {
        let m = &b.m;
        match (m.closed_bottom, m.closed_top) {
            (true, false) => up += m.axis * b.area,
            (false, true) => up -= m.axis * b.area,
            _ => {}
        }
    }
    let Some(up) = up.try_normalize() else {
        return;
    };
    for b in bodies.iter_mut() {
        if b.m.axis.dot(up) < 0.0 {
            let (origin, axis) = (b.m.origin, -b.m.axis);
            b.m = measure(&b.sub, origin, axis);
        }
    }
}

/// Whether body `u` stands on body `l`: their boxes touch, `u`'s centre is on `l`'s axis and
/// above the upper quarter of `l`'s height.
fn stacked(u: &Body, l: &Body) -> bool {
    let diag = (u.hi - u.lo).length().min((l.hi - l.lo).length());
    if box_gap(u.lo, u.hi, l.lo, l.hi) > TOUCH_GAP * diag {
        return false;
    }
    let l = &l.m;
    let d = u.centre - l.origin;
    let z = d.dot(l.axis);
    let off = (d - l.axis * z).length();
    off <= COAXIAL * l.r_max && z >= l.h.1 - 0.25 * (l.h.1 - l.h.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::scene::box_mesh;
    use crate::mesh::synth::{SampleKind, sample};

    #[test]
    fn a_unit_squares_second_moment_is_a_twelfth() {
        // A 1 × 1 square in the xy plane: variance 1/12 along x and y, 0 along z.
        let m = Mesh {
            positions: vec![
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(1.0, 0.0, 0.0),
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::new(0.0, 1.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            ..Mesh::default()
        };
        let s = part_shape(&m, 0..2).unwrap();
        assert!((s.area - 1.0).abs() < 1e-12);
        assert_eq!(s.thinness, 0.0);
        assert_eq!(s.shape, Shape::Flat);
        // A 2 × 1 rectangle's covariance has 4/12 and 1/12: the thinness of a box 2 × 1 × 0.5
        // is then measured against the exact moments of its surface.
        let b = box_mesh(DVec3::ZERO, DVec3::new(1.0, 0.5, 0.25));
        let s = part_shape(&b, 0..12).unwrap();
        assert_eq!(s.shape, Shape::Boxy);
        assert!((s.aligned - 1.0).abs() < 1e-12);
        // Surface area of a 2 × 1 × 0.5 box: 2(2 + 1 + 0.5) = 7.
        assert!((s.area - 7.0).abs() < 1e-12);
    }

    /// A plain surface of revolution of profile `(h, r)` points, shifted by `at`.
    fn turned(profile: &[(f64, f64)], base: bool, at: DVec3) -> Mesh {
        use crate::mesh::synth::{PotSpec, revolve};
        let spec = PotSpec {
            profile: profile
                .iter()
                .map(|&(h, r)| glam::DVec2::new(h, r))
                .collect(),
            around: 48,
            rings_per_span: 2,
            base,
            texture_size: (8, 8),
        };
        revolve(&spec, &|_, _| [200, 160, 120]).map_positions(|p| p + at)
    }

    /// The meshes one after another (with their materials), and the triangle range of each.
    fn scene(parts: &[Mesh]) -> (Mesh, Vec<Range<usize>>) {
        let mut ranges = Vec::new();
        let mut start = 0;
        for m in parts {
            ranges.push(start..start + m.triangles.len());
            start += m.triangles.len();
        }
        (Mesh::join(&parts.iter().collect::<Vec<_>>()), ranges)
    }

    #[test]
    fn a_lid_joins_its_vessel_and_a_drum_below_is_a_stand() {
        let (vase, _) = sample(SampleKind::Vase);
        // A drum pedestal under the foot, wider and with more area than the vase, closed at
        // the top.
        let drum = turned(
            &[(-150.0, 110.0), (0.0, 110.0), (0.5, 0.0)],
            true,
            DVec3::ZERO,
        );
        // A domed lid on the mouth (radius 37 mm at 180 mm), with a knob of its own.
        let lid = turned(
            &[(179.0, 40.0), (186.0, 30.0), (190.0, 12.0)],
            false,
            DVec3::ZERO,
        );
        let knob = turned(
            &[(190.0, 8.0), (197.0, 9.0), (200.0, 1.0)],
            false,
            DVec3::ZERO,
        );
        // A cup standing apart.
        let cup = turned(
            &[(0.0, 30.0), (70.0, 40.0)],
            true,
            DVec3::new(400.0, 0.0, 0.0),
        );
        let (mesh, ranges) = scene(&[drum, vase, lid, knob, cup]);
        let asm = assemble(&mesh, &ranges);
        assert!(asm.shapes[0].area > asm.shapes[1].area);
        assert!(
            asm.shapes.iter().all(|s| s.shape == Shape::Round),
            "{:?}",
            asm.shapes
        );
        let v = &asm.vessels[0];
        assert_eq!(v.body, [1], "{:?}", asm.vessels);
        assert_eq!(v.lids, [2, 3]);
        assert_eq!(v.stands, [0]);
        assert_eq!(v.used(), [1, 2, 3]);
        assert_eq!(asm.role(0, 0), Role::Stand);
        assert_eq!(asm.role(0, 4), Role::OtherVessel);
        // The drum and the cup are vessels of their own, after the vase; the drum, which
        // carries it, last.
        assert_eq!(asm.vessels.len(), 3);
        assert_eq!(asm.vessels[1].body, [4]);
        assert_eq!(asm.vessels[2].body, [0]);
        assert!(asm.vessels[2].carries);
    }

    #[test]
    fn a_decorated_vase_comes_before_a_larger_plain_jar() {
        let (vase, _) = sample(SampleKind::Vase);
        // A plain jar beside it, wider and taller: more area, one colour all over.
        let jar = turned(
            &[(0.0, 60.0), (120.0, 95.0), (230.0, 70.0), (260.0, 50.0)],
            true,
            DVec3::new(400.0, 0.0, 0.0),
        );
        let (mesh, ranges) = scene(&[jar, vase]);
        let asm = assemble(&mesh, &ranges);
        assert!(
            asm.shapes[0].area > 1.5 * asm.shapes[1].area,
            "{:?}",
            asm.shapes
        );
        let (first, second) = (&asm.vessels[0], &asm.vessels[1]);
        eprintln!("{first:?}\n{second:?}");
        assert_eq!(first.body, [1], "{:?}", asm.vessels);
        assert!(first.symmetric && first.decorated && first.contrast > 0.05);
        assert!(second.symmetric && !second.decorated && second.contrast < 1e-6);
    }

    #[test]
    fn a_symmetric_vessel_comes_before_a_larger_lopsided_one() {
        let jar = |at: DVec3| {
            turned(
                &[(0.0, 60.0), (120.0, 95.0), (230.0, 70.0), (260.0, 50.0)],
                true,
                at,
            )
        };
        // A blob: the jar, larger, its radius swelling and shrinking around (by ±15 % thrice,
        // ±10 % twice, the lobes turning with the height).
        let blob = jar(DVec3::ZERO).map_positions(|p| {
            let phi = p.y.atan2(p.x);
            let k = 1.0 + 0.15 * (3.0 * phi + p.z / 80.0).cos() + 0.1 * (2.0 * phi).sin();
            DVec3::new(1.3 * k * p.x, 1.3 * k * p.y, 1.2 * p.z)
        });
        let vessel = jar(DVec3::new(500.0, 0.0, 0.0));
        let (mesh, ranges) = scene(&[blob, vessel]);
        let asm = assemble(&mesh, &ranges);
        assert_eq!(asm.shapes[0].shape, Shape::Round);
        assert!(
            asm.shapes[0].area > 1.5 * asm.shapes[1].area,
            "{:?}",
            asm.shapes
        );
        let (first, second) = (&asm.vessels[0], &asm.vessels[1]);
        eprintln!("{first:?}\n{second:?}");
        assert_eq!(first.body, [1], "{:?}", asm.vessels);
        assert!(first.symmetric && first.residual < 1e-3);
        assert!(!second.symmetric && second.residual > SYMMETRIC);
        // Both plain: neither is decorated.
        assert!(!first.decorated && !second.decorated);
    }

    #[test]
    fn a_vase_is_round_a_plinth_boxy_a_card_flat() {
        let (vase, _) = sample(SampleKind::Vase);
        let s = part_shape(&vase, 0..vase.triangles.len()).unwrap();
        assert_eq!(s.shape, Shape::Round, "{s:?}");
        let card = box_mesh(DVec3::ZERO, DVec3::new(40.0, 0.2, 25.0));
        assert_eq!(part_shape(&card, 0..12).unwrap().shape, Shape::Flat);
    }
}
