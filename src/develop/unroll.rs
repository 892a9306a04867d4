//! Stage 8: unroll one segment onto its frustum's development.

use crate::develop::distortion::{Distortion, KnownAreas, Measured, measure_all_known, summarize};
use crate::develop::frustum::{CYLINDER_SLOPE_TOL, Frustum};
use crate::develop::outline::Outline;
use crate::develop::seam::{KnownAzimuths, KnownClear, split_at_seam_known};
use crate::mesh::Mesh;
use crate::segment::planes::default_tolerance;
use glam::DVec2;
use rayon::prelude::*;

/// Vertices per job of the development (in parallel for large fragments).
const DEVELOP_MIN: usize = 8192;

/// What is known of a segment's triangles before unrolling it: triangle `t` is triangle
/// `origin[t]` of a mesh (the wall it was cut from; same corners, same order; `u32::MAX` for
/// one it does not have) whose triangles have the 3D areas `area3`
/// ([`crate::develop::distortion::space_areas`]) and the seam flags `clear`
/// ([`crate::develop::seam::clear_triangles`] at the seam of the unroll, tolerance `clear_tol`; empty
/// when not known for that seam).
#[derive(Clone, Copy, Debug)]
pub struct KnownTriangles<'a> {
    /// Per triangle, its triangle of the wall (`u32::MAX`: none).
    pub origin: &'a [u32],
    /// The 3D area of every wall triangle.
    pub area3: &'a [f64],
    /// Per wall triangle, left alone by the seam split (empty: not known).
    pub clear: &'a [bool],
    /// The largest seam-split tolerance `clear` holds for, model units.
    pub clear_tol: f64,
}

/// One unrolled segment: its seam-split mesh and the plane position of every vertex.
///
/// Its outline is the frustum's sector (or rectangle) between the developed extreme rings of
/// the mesh ([`crate::develop::frustum::Development::outline_across`]): the surface covers it.
#[derive(Clone, Debug)]
pub struct Fragment {
    /// Index of the segment (bottom = 0).
    pub index: usize,
    /// The frustum the segment is developed on.
    pub frustum: Frustum,
    /// Local coordinates; vertices on the seam are duplicated.
    pub mesh: Mesh,
    /// Plane position (model units, before layout) of each vertex of `mesh`.
    pub plane: Vec<DVec2>,
    /// The developed frustum's outline, plane coordinates (before layout).
    pub outline: Outline,
    /// How far the development stretches the segment's triangles.
    pub distortion: Distortion,
}

/// Splits `segment` at the seam and develops it onto `frustum`. The development reads
/// correctly as seen from outside the pot; `inside` mirrors it (X → −X) so that a wall seen
/// from inside — a bowl's painted interior — reads correctly too. The outline is symmetric
/// about X = 0, so it is the same either way.
pub fn unroll(
    index: usize,
    segment: &Mesh,
    frustum: &Frustum,
    seam_rad: f64,
    inside: bool,
) -> Fragment {
    unroll_measured(index, segment, frustum, seam_rad, inside).0
}

/// [`unroll`], also returning the distortion measurements of the fragment's triangles, so
/// that the distortion of several fragments together can be summed without measuring again
/// ([`crate::develop::distortion::summarize`] of their concatenation).
pub fn unroll_measured(
    index: usize,
    segment: &Mesh,
    frustum: &Frustum,
    seam_rad: f64,
    inside: bool,
) -> (Fragment, Measured) {
    unroll_measured_known(index, segment, frustum, seam_rad, inside, true, None, None)
}

/// [`unroll_measured`], measuring the corner-angle and the area error only when `angles` (see
/// [`crate::develop::distortion::measure_all_with`]; without them `angle_error_deg` and `area_error`
/// are NaN), with the
/// natural azimuths of the vertices `known` has (see [`crate::develop::seam::split_at_seam_known`]):
/// the same fragment bit for bit as without them, fewer `atan2`s; and with what `tris` knows
/// of the triangles of `segment` (see [`KnownTriangles`]): the same fragment and
/// measurements bit for bit, fewer tests and products.
#[allow(clippy::too_many_arguments)]
pub fn unroll_measured_known(
    index: usize,
    segment: &Mesh,
    frustum: &Frustum,
    seam_rad: f64,
    inside: bool,
    angles: bool,
    known: Option<KnownAzimuths>,
    tris: Option<KnownTriangles>,
) -> (Fragment, Measured) {
    let tris = tris.filter(|k| k.origin.len() == segment.triangles.len());
    let clear = tris.map(|k| KnownClear {
        origin: k.origin,
        clear: k.clear,
        tol: k.clear_tol,
    });
    let split = split_at_seam_known(segment, seam_rad, default_tolerance(segment), known, clear);
    // The cone's terms once, not per vertex (the same points bit for bit).
    let development = frustum.development(CYLINDER_SLOPE_TOL);
    let plane: Vec<DVec2> = split
        .mesh
        .positions
        .par_iter()
        .with_min_len(DEVELOP_MIN)
        .zip(&split.phi)
        .map(|(p, &phi)| {
            let q = development.develop(phi, p.z, p.truncate().length());
            if inside { DVec2::new(-q.x, q.y) } else { q }
        })
        .collect();
    // The outline's arcs at the surface's own extreme rings, not at the generator's ends: on
    // a curved profile (a flaring lip) the two differ, and an outline beyond the surface
    // would enclose a bare strip (one short of it would clip the paint).
    let (lo, hi) = split
        .mesh
        .positions
        .par_iter()
        .with_min_len(DEVELOP_MIN)
        .map(|p| development.across(p.z, p.truncate().length()))
        .filter(|a| a.is_finite())
        .fold(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |(lo, hi), a| (lo.min(a), hi.max(a)),
        )
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    let outline = development.outline_across(frustum, lo, hi);
    // The seam split's triangles that are the segment's, traced back to `tris`' mesh.
    let known_areas = tris.map(|a| KnownAreas {
        origin: &split.origin,
        through: a.origin,
        area3: a.area3,
    });
    let measured = measure_all_known(
        &split.mesh.positions,
        &plane,
        &split.mesh.triangles,
        angles,
        known_areas,
    );
    let distortion = summarize(&measured);
    let fragment = Fragment {
        index,
        frustum: *frustum,
        outline,
        mesh: split.mesh,
        plane,
        distortion,
    };
    (fragment, measured)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::develop::frustum::fit;
    use crate::mesh::synth::{PotSpec, revolve};
    use crate::params::FitKind;

    /// A true frustum (and a cylinder) unrolls without distortion onto an outline whose arcs
    /// are the frustum's own, with its bottom and top rings on them; a flaring lip (a curved
    /// profile) gets its arcs at its extreme rings, so the outline is covered.
    #[test]
    fn the_outline_is_at_the_surface_s_extreme_rings() {
        let pot = |profile: &[(f64, f64)]| {
            revolve(
                &PotSpec {
                    profile: profile.iter().map(|&(h, r)| DVec2::new(h, r)).collect(),
                    around: 90,
                    rings_per_span: 8,
                    base: false,
                    texture_size: (4, 4),
                },
                &|_, _| [200, 200, 200],
            )
        };
        for profile in [
            &[(10.0, 40.0), (60.0, 25.0)][..],
            &[(0.0, 30.0), (50.0, 30.0)],
        ] {
            let mesh = pot(profile);
            let (h0, h1) = (profile[0].0, profile[1].0);
            let f = fit(&mesh, h0, h1, FitKind::Lsq, false).expect("area");
            let frag = unroll(0, &mesh, &f, 0.0, false);
            assert!(
                (frag.distortion.l2 - 1.0).abs() < 1e-7,
                "{:?}",
                frag.distortion
            );
            assert_eq!(frag.distortion.flipped, 0);
            let size = 60.0;
            match (frag.outline, f.outline()) {
                (
                    Outline::Sector {
                        apex,
                        rho_min,
                        rho_max,
                        theta,
                        ..
                    },
                    Outline::Sector {
                        apex: a2,
                        rho_min: lo2,
                        rho_max: hi2,
                        theta: t2,
                        ..
                    },
                ) => {
                    assert_eq!((apex, theta), (a2, t2));
                    assert!((rho_min - lo2).abs() < 1e-12 * size, "{rho_min} {lo2}");
                    assert!((rho_max - hi2).abs() < 1e-12 * size, "{rho_max} {hi2}");
                    for (p, q) in frag.mesh.positions.iter().zip(&frag.plane) {
                        let on = if p.z == h0 { rho_max } else { rho_min };
                        if p.z == h0 || p.z == h1 {
                            assert!(((*q - apex).length() - on).abs() < 1e-9 * size);
                        }
                    }
                }
                (Outline::Rect { min, max }, Outline::Rect { min: m2, max: x2 }) => {
                    assert!(
                        (min - m2).length() < 1e-12 * size && (max - x2).length() < 1e-12 * size
                    );
                }
                other => panic!("{other:?}"),
            }
        }
        // A neck flaring into a lip, on one frustum: the lip's ring lies beyond the
        // generator's top, and the outline's arc goes with it.
        let mesh = pot(&[(0.0, 50.0), (30.0, 36.0), (42.0, 33.0), (50.0, 37.0)]);
        let f = fit(&mesh, 0.0, 50.0, FitKind::Lsq, false).expect("area");
        let frag = unroll(0, &mesh, &f, 0.0, false);
        let dev = f.development(CYLINDER_SLOPE_TOL);
        let (lo, hi) = frag
            .mesh
            .positions
            .iter()
            .map(|p| dev.across(p.z, p.truncate().length()))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let Outline::Sector {
            rho_min, rho_max, ..
        } = frag.outline
        else {
            panic!("{:?}", frag.outline);
        };
        let Outline::Sector {
            rho_min: g_lo,
            rho_max: g_hi,
            ..
        } = f.outline()
        else {
            panic!();
        };
        eprintln!("lip: the surface spans ρ {lo:.4}..{hi:.4}, the generator {g_lo:.4}..{g_hi:.4}");
        assert!(
            (g_lo - lo).abs().max((g_hi - hi).abs()) > 1.0,
            "the lip does not flare"
        );
        assert_eq!((rho_min, rho_max), (lo, hi));
    }
}
