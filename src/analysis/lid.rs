//! A lid modelled in the vessel's own object: found by the connected pieces of the surface.
//!
//! A lid that is an object of its own is found by [`crate::analysis::assembly`]. Scans often
//! hold the vessel and its lid in one mesh, as two surfaces that do not meet (the lid rests on
//! the mouth; the scanner saw a gap between them). Here the aligned body (`z` = height from the
//! foot, the mouth up) is split into its connected pieces, corners welded within
//! [`WELD_REL`] of the mesh's size (so a texture seam does not split a surface). The piece
//! holding the lowest point is the vessel. Another piece (with its own pieces above it: a
//! knob) is its lid when
//! * it starts near the vessel's top: its lowest point is within [`SEAT_REL`] of the vessel's
//!   height below the vessel's highest one, and it rises above it;
//! * its largest radius is about the mouth's (between the shares
//!   [`crate::analysis::assembly::LID_RADIUS`] of the median radius of the vessel's top
//!   tenth), and its centre lies within [`crate::analysis::assembly::COAXIAL`] of the
//!   vessel's largest radius from the axis;
//! * it is no taller than the vessel.
//!
//! Pieces smaller than [`DEBRIS_SHARE`] of the body's area (scan debris) are neither. The
//! rollout is not changed by this (a lid in the vessel's object is unrolled with it); the
//! profile draws the vessel's walls without it, so the section and the rim are the vessel's,
//! and the lid in elevation above them.

use crate::analysis::assembly::{COAXIAL, LID_RADIUS};
use crate::mesh::Mesh;
use glam::DVec3;
use std::collections::HashMap;

/// Corners closer than this share of the bounding-box diagonal are one corner.
pub const WELD_REL: f64 = 1e-6;
/// A lid's lowest point lies at most this share of the vessel's height below the vessel's top.
pub const SEAT_REL: f64 = 0.15;
/// A piece with less than this share of the body's area is scan debris.
pub const DEBRIS_SHARE: f64 = 0.01;

/// One connected piece of the body.
#[derive(Clone, Copy, Debug)]
struct Piece {
    area: f64,
    z: (f64, f64),
    r_max: f64,
    /// Area-weighted sum of the triangles' centroids.
    moment: DVec3,
}

/// Per triangle of `body` (aligned), whether it belongs to a lid modelled in the same mesh as
/// the vessel (see the module docs); `None` when there is none.
pub fn lid_triangles(body: &Mesh) -> Option<Vec<bool>> {
    let n = body.positions.len();
    if body.triangles.is_empty() || n == 0 {
        return None;
    }
    let (lo, hi) = body.bounds()?;
    let tol = WELD_REL * (hi - lo).length();
    if !(tol > 0.0 && tol.is_finite()) {
        return None;
    }
    // Triangles joined by their corners; then, unless that leaves one piece, corners welded
    // on two grids offset by half a cell.
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for t in &body.triangles {
        if t.iter().any(|&i| i as usize >= n) {
            return None;
        }
        union(&mut parent, t[0], t[1]);
        union(&mut parent, t[0], t[2]);
    }
    let first_root = find(&mut parent, body.triangles[0][0]);
    if body
        .triangles
        .iter()
        .all(|t| find(&mut parent, t[0]) == first_root)
    {
        return None;
    }
    for offset in [0.0, 0.5] {
        let mut first: HashMap<[i64; 3], u32> = HashMap::with_capacity(n);
        for (i, p) in body.positions.iter().enumerate() {
            let key = (*p / tol + DVec3::splat(offset))
                .round()
                .to_array()
                .map(|c| c as i64);
            let j = *first.entry(key).or_insert(i as u32);
            union(&mut parent, i as u32, j);
        }
    }
    let mut index: HashMap<u32, usize> = HashMap::new();
    let mut pieces: Vec<Piece> = Vec::new();
    let mut of_tri = Vec::with_capacity(body.triangles.len());
    for (k, t) in body.triangles.iter().enumerate() {
        let root = find(&mut parent, t[0]);
        let next = pieces.len();
        let p = *index.entry(root).or_insert(next);
        if p == next {
            pieces.push(Piece {
                area: 0.0,
                z: (f64::INFINITY, f64::NEG_INFINITY),
                r_max: 0.0,
                moment: DVec3::ZERO,
            });
        }
        let piece = &mut pieces[p];
        let [a, b, c] = body.corners(k);
        let area = 0.5 * (b - a).cross(c - a).length();
        if area.is_finite() {
            piece.area += area;
            piece.moment += (a + b + c) / 3.0 * area;
        }
        for q in [a, b, c] {
            piece.z = (piece.z.0.min(q.z), piece.z.1.max(q.z));
            piece.r_max = piece.r_max.max(q.truncate().length());
        }
        of_tri.push(p);
    }
    if pieces.len() < 2 {
        return None;
    }
    let total: f64 = pieces.iter().map(|p| p.area).sum();
    let vessel = (0..pieces.len())
        .filter(|&p| pieces[p].area >= DEBRIS_SHARE * total)
        .min_by(|&a, &b| pieces[a].z.0.total_cmp(&pieces[b].z.0))?;
    let v = pieces[vessel];
    let height = v.z.1 - v.z.0;
    // The mouth: the median radius of the vessel's corners in its top tenth.
    let top = v.z.1 - 0.1 * height;
    let mut radii: Vec<f64> = body
        .triangles
        .iter()
        .zip(&of_tri)
        .filter(|&(_, &p)| p == vessel)
        .flat_map(|(t, _)| t.iter().map(|&i| body.positions[i as usize]))
        .filter(|q| q.z >= top)
        .map(|q| q.truncate().length())
        .collect();
    if radii.is_empty() || height.is_nan() || height <= 0.0 {
        return None;
    }
    let mid = radii.len() / 2;
    let mouth = *radii.select_nth_unstable_by(mid, f64::total_cmp).1;
    let is_lid = |p: &Piece| {
        let centre = p.moment / p.area;
        p.area >= DEBRIS_SHARE * total
            && p.z.0 >= v.z.1 - SEAT_REL * height
            && p.z.1 > v.z.1
            && p.z.1 - p.z.0 <= height
            && p.r_max >= LID_RADIUS.0 * mouth
            && p.r_max <= LID_RADIUS.1 * mouth
            && centre.truncate().length() <= COAXIAL * v.r_max
    };
    let lid: Vec<bool> = pieces.iter().map(is_lid).collect();
    // A knob: a piece resting on the lid, above the vessel, on the axis.
    let lid_top = pieces
        .iter()
        .zip(&lid)
        .filter(|(_, l)| **l)
        .map(|(p, _)| p.z.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let knob = |p: &Piece| {
        p.z.0 > v.z.1
            && p.z.0 <= lid_top
            && (p.moment / p.area).truncate().length() <= COAXIAL * v.r_max
    };
    let lid: Vec<bool> = pieces
        .iter()
        .zip(&lid)
        .map(|(p, &l)| l || (lid_top.is_finite() && p.area > 0.0 && knob(p)))
        .collect();
    lid.iter()
        .any(|&l| l)
        .then(|| of_tri.iter().map(|&p| lid[p]).collect())
}

fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let up = parent[parent[i as usize] as usize];
        parent[i as usize] = up;
        i = up;
    }
    i
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (a, b) = (find(parent, a), find(parent, b));
    if a != b {
        parent[a.max(b) as usize] = a.min(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::scene::{SceneSpec, museum_scene};

    /// The scene's vase with its lid (one mesh), and the lid's triangles.
    fn lidded() -> (Mesh, std::ops::Range<usize>) {
        let (mesh, objects) = museum_scene(&SceneSpec {
            parts: 1,
            plinth: false,
            card: false,
            lid: true,
            ..SceneSpec::default()
        });
        let lid = objects
            .iter()
            .find(|(name, _)| name == "lid")
            .map(|(_, r)| r.clone())
            .expect("a lid");
        (mesh, lid)
    }

    /// The scene's vase and its lid in one mesh: the lid's triangles, and no others, are
    /// found; the vase alone has none.
    #[test]
    fn a_lid_in_the_vessel_s_own_mesh_is_found() {
        let (mesh, lid) = lidded();
        let flags = lid_triangles(&mesh).expect("found");
        for (t, &f) in flags.iter().enumerate() {
            assert_eq!(f, lid.contains(&t), "triangle {t}");
        }
        let vase = mesh.filter_triangles(|t| !lid.contains(&t));
        assert_eq!(lid_triangles(&vase), None);
    }

    /// A piece on top three times as wide as the mouth is no lid.
    #[test]
    fn a_wide_piece_on_top_is_no_lid() {
        let (mesh, lid) = lidded();
        let mut wide = mesh.clone();
        let mut corners: Vec<u32> = wide.triangles[lid].iter().flatten().copied().collect();
        corners.sort_unstable();
        corners.dedup();
        for i in corners {
            let p = &mut wide.positions[i as usize];
            p.x *= 3.0;
            p.y *= 3.0;
        }
        assert_eq!(lid_triangles(&wide), None);
    }

    /// Through the pipeline, the lidded vase as one object: the profile's rim is the vase's
    /// mouth (2 × 37 mm), not the knob's, and the lid is drawn above it up to the knob's top
    /// (21 mm above the rim); the rollout still holds the lid.
    #[test]
    fn the_profile_of_a_vessel_with_its_lid_in_one_mesh_is_the_vessel_s() {
        use crate::params::Params;
        use crate::pipeline::{prepare, profile};
        let (mesh, _) = lidded();
        let triangles = mesh.triangles.len();
        let loaded = crate::io::Loaded {
            mesh,
            ..Default::default()
        };
        let params = Params::default();
        let prep = prepare("lidded.obj", loaded, &params).expect("prepared");
        assert_eq!(prep.body().triangles.len(), triangles);
        let p = profile(&prep, &params);
        assert!(
            (2.0 * p.rim_radius() - 74.0).abs() < 0.5,
            "{}",
            p.rim_radius()
        );
        let lid = p.lid.as_ref().expect("the lid drawn");
        let rim = p.height_range().1;
        assert!((lid.height_range().1 - rim - 21.0).abs() < 0.5, "{rim}");
    }
}
