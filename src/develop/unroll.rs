//! Stage 8: unroll one segment onto its frustum's development.

use crate::develop::arc::ArcLength;
use crate::develop::distortion::{Distortion, KnownAreas, Measured, measure_all_known, summarize};
use crate::develop::frustum::{CYLINDER_SLOPE_TOL, Development, Frustum};
use crate::develop::outline::Outline;
use crate::develop::seam::{KnownAzimuths, KnownClear, SeamSplit, split_at_seam_known};
use crate::mesh::Mesh;
use crate::segment::facets::Tilted;
use crate::segment::planes::default_tolerance;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use serde::Serialize;

/// Vertices per job of the development (in parallel for large fragments).
const DEVELOP_MIN: usize = 8192;

/// The map of a band onto the plane: the frustum's development, or the arc-length one.
enum Map {
    Frustum(Development),
    Arc(ArcLength),
}

impl Map {
    #[inline]
    fn develop(&self, phi: f64, h: f64, r: f64) -> DVec2 {
        match self {
            Map::Frustum(d) => d.develop(phi, h, r),
            Map::Arc(a) => a.develop(phi, h, r),
        }
    }
}

/// Which development a fragment's plane positions come from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Default)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Developed {
    /// The frustum's (Eqs. 2–5).
    #[default]
    Frustum,
    /// By arc length along the meridian about the frustum's generator
    /// ([`crate::develop::arc`]), the radius fitted as `a + b·s`.
    ArcLength {
        /// The fitted radius where the arc length is 0 (the generator's bottom), model units.
        a: f64,
        /// The fitted `dr/ds` (the sector's angle is `2π|b|`).
        b: f64,
    },
}

/// The plane positions, outline, measurements and distortion of a seam-split band on `map`.
fn develop_on(
    split: &SeamSplit,
    map: &Map,
    frustum: &Frustum,
    inside: bool,
    angles: bool,
    known_areas: Option<KnownAreas>,
) -> (Vec<DVec2>, Outline, Measured, Distortion) {
    let plane: Vec<DVec2> = split
        .mesh
        .positions
        .par_iter()
        .with_min_len(DEVELOP_MIN)
        .zip(&split.phi)
        .map(|(p, &phi)| {
            let q = map.develop(phi, p.z, p.truncate().length());
            if inside { DVec2::new(-q.x, q.y) } else { q }
        })
        .collect();
    // The outline's arcs at the surface's own extreme rings, not at the generator's ends: on
    // a curved profile (a flaring lip) the two differ, and an outline beyond the surface
    // would enclose a bare strip (one short of it would clip the paint).
    let extremes = |f: &(dyn Fn(DVec3) -> f64 + Sync)| {
        split
            .mesh
            .positions
            .par_iter()
            .with_min_len(DEVELOP_MIN)
            .map(|&p| f(p))
            .filter(|a| a.is_finite())
            .fold(
                || (f64::INFINITY, f64::NEG_INFINITY),
                |(lo, hi), a| (lo.min(a), hi.max(a)),
            )
            .reduce(
                || (f64::INFINITY, f64::NEG_INFINITY),
                |a, b| (a.0.min(b.0), a.1.max(b.1)),
            )
    };
    let (lo, hi) = match map {
        Map::Frustum(d) => extremes(&|p| d.across(p.z, p.truncate().length())),
        // Across is monotone in the parameter along the generator: its extremes are those of
        // the extreme parameters.
        Map::Arc(a) => {
            let (t0, t1) = extremes(&|p| a.along(p.z, p.truncate().length()));
            let (x, y) = (a.across_at(t0), a.across_at(t1));
            (x.min(y), x.max(y))
        }
    };
    let outline = match map {
        Map::Frustum(d) => d.outline_across(frustum, lo, hi),
        Map::Arc(a) => a.outline_across(lo, hi),
    };
    let measured = measure_all_known(
        &split.mesh.positions,
        &plane,
        &split.mesh.triangles,
        angles,
        known_areas,
    );
    let distortion = summarize(&measured);
    (plane, outline, measured, distortion)
}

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
    /// How the band was developed: on the frustum, or by arc length about it.
    pub map: Developed,
    /// Local coordinates; vertices on the seam are duplicated.
    pub mesh: Mesh,
    /// Plane position (model units, before layout) of each vertex of `mesh`.
    pub plane: Vec<DVec2>,
    /// The developed frustum's outline, plane coordinates (before layout).
    pub outline: Outline,
    /// How far the development stretches the segment's triangles.
    pub distortion: Distortion,
    /// Facets on the axis that the development would fold, left out of `mesh` (the cuts for
    /// fidelity only): a point on the axis develops onto the whole arc of its ring unless the
    /// apex is there, and a facet touching it can turn over.
    pub at_axis: Tilted,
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
    unroll_measured_known(
        index, segment, frustum, seam_rad, inside, false, true, None, None,
    )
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
    arc: bool,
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
    // The seam split's triangles that are the segment's, traced back to `tris`' mesh.
    let known_areas = tris.map(|a| KnownAreas {
        origin: &split.origin,
        through: a.origin,
        area3: a.area3,
    });
    let ((plane, outline, mut measured, mut distortion), map) =
        develop_truer(&split, frustum, inside, arc, angles, known_areas);
    let mut mesh = split.mesh;
    // For the cuts for fidelity, nothing folds: a facet on the axis that still folds is
    // left out (a point on the axis develops onto the sector's whole arc, unless the apex
    // is there).
    let mut at_axis = Tilted::default();
    if arc && distortion.flipped > 0 {
        let tol = default_tolerance(segment);
        let folded = folded_at_axis(&mesh, &plane, measured.orientation(), tol);
        if folded.iter().any(|&f| f) {
            for (t, _) in folded.iter().enumerate().filter(|(_, f)| **f) {
                at_axis.triangles += 1;
                at_axis.area += mesh.triangle_area(t);
            }
            fn unfolded<T>(v: &mut Vec<T>, folded: &[bool]) {
                let mut flag = folded.iter();
                v.retain(|_| flag.next() != Some(&true));
            }
            unfolded(&mut mesh.triangles, &folded);
            if mesh.tri_material.len() == folded.len() {
                unfolded(&mut mesh.tri_material, &folded);
            }
            measured = measure_all_known(&mesh.positions, &plane, &mesh.triangles, angles, None);
            distortion = summarize(&measured);
        }
    }
    let fragment = Fragment {
        index,
        frustum: *frustum,
        map,
        outline,
        mesh,
        plane,
        distortion,
        at_axis,
    };
    (fragment, measured)
}

/// Per triangle of `mesh`, whether it is folded in `plane` (its orientation against the
/// majority's, `orientation`: [`Measured::orientation`]) with a corner within `tol` of the
/// axis.
fn folded_at_axis(mesh: &Mesh, plane: &[DVec2], orientation: f64, tol: f64) -> Vec<bool> {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| plane[i as usize]);
            (b - a).perp_dot(c - a) * orientation < 0.0
                && t.iter()
                    .any(|&i| mesh.positions[i as usize].truncate().length() <= tol)
        })
        .collect()
}

/// The development of `split` on `frustum`, or by arc length about it (when `arc`) where that
/// is truer, and which.
fn develop_truer(
    split: &SeamSplit,
    frustum: &Frustum,
    inside: bool,
    arc: bool,
    angles: bool,
    known_areas: Option<KnownAreas>,
) -> (Finished, Developed) {
    let frustum_map = Map::Frustum(frustum.development(CYLINDER_SLOPE_TOL));
    let develop = |map: &Map| develop_on(split, map, frustum, inside, angles, known_areas);
    let Some(arc) = arc.then(|| ArcLength::fit(&split.mesh, frustum)).flatten() else {
        return (develop(&frustum_map), Developed::Frustum);
    };
    let on_arc = Developed::ArcLength { a: arc.a, b: arc.b };
    let arc_map = Map::Arc(arc);
    // The arc-length development where it is truer (fewer folds, or an L2 lower by a
    // margin: `arc_is_truer`). A band of up to 4 × `CHOICE_SAMPLE` triangles is developed
    // and measured both ways; a larger one both ways on a sample of its triangles (their
    // corners about 3 × `CHOICE_SAMPLE` vertices, each developed twice), and in full the way
    // the sample says is truer (and the other way too if that one folds).
    let pick = |a: Finished, f: Finished| {
        if arc_is_truer(&a.3, &f.3) {
            (a, on_arc)
        } else {
            (f, Developed::Frustum)
        }
    };
    let sample = CHOICE_SAMPLE;
    if split.mesh.triangles.len() <= 4 * sample {
        return pick(develop(&arc_map), develop(&frustum_map));
    }
    if arc_is_truer(
        &sampled(split, &arc_map, inside, sample),
        &sampled(split, &frustum_map, inside, sample),
    ) {
        let a = develop(&arc_map);
        if a.3.flipped == 0 {
            return (a, on_arc);
        }
        pick(a, develop(&frustum_map))
    } else {
        let f = develop(&frustum_map);
        if f.3.flipped == 0 {
            return (f, Developed::Frustum);
        }
        pick(develop(&arc_map), f)
    }
}

/// Triangles of a large band measured both ways to choose its development.
const CHOICE_SAMPLE: usize = 1024;

/// The distortion of `map` on about `n` of the band's triangles, evenly strided (only their
/// corners developed).
fn sampled(split: &SeamSplit, map: &Map, inside: bool, n: usize) -> Distortion {
    let (positions, tris) = (&split.mesh.positions, &split.mesh.triangles);
    let stride = tris.len().div_ceil(n.max(1)).max(1);
    // Each corner once: its index among the sample's vertices.
    let mut slot = vec![u32::MAX; positions.len()];
    let (mut space, mut plane) = (Vec::new(), Vec::new());
    let corners: Vec<[u32; 3]> = tris
        .iter()
        .step_by(stride)
        .map(|t| {
            t.map(|i| {
                let k = &mut slot[i as usize];
                if *k == u32::MAX {
                    let p = positions[i as usize];
                    let q = map.develop(split.phi[i as usize], p.z, p.truncate().length());
                    *k = space.len() as u32;
                    space.push(p);
                    plane.push(if inside { DVec2::new(-q.x, q.y) } else { q });
                }
                *k
            })
        })
        .collect();
    summarize(&crate::develop::distortion::measure_all_with(
        &space, &plane, &corners, false,
    ))
}

/// The fragment of the band from its development.
type Finished = (Vec<DVec2>, Outline, Measured, Distortion);

/// The least L2 gain for which the arc-length development replaces the frustum's.
const ARC_MIN_GAIN: f64 = 1e-6;

/// Whether the arc-length development `arc` is to replace the frustum's `frustum`: fewer
/// folds; or as many, and an L2 lower by [`ARC_MIN_GAIN`] and by 1 % of the frustum's excess
/// stretch `L2 − 1`.
fn arc_is_truer(arc: &Distortion, frustum: &Distortion) -> bool {
    if arc.flipped != frustum.flipped {
        return arc.flipped < frustum.flipped;
    }
    if frustum.l2.is_nan() {
        return arc.l2.is_finite();
    }
    let excess = frustum.l2 - 1.0;
    arc.l2 < frustum.l2 - ARC_MIN_GAIN.max(0.01 * excess)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The arc length replaces the frustum on fewer folds, or on a lower L2 by the margin.
    #[test]
    fn the_arc_length_must_be_truer_by_a_margin() {
        let d = |l2: f64, flipped: usize| Distortion {
            l2,
            flipped,
            ..Distortion::default()
        };
        assert!(arc_is_truer(&d(1.5, 0), &d(1.01, 3)), "fewer folds first");
        assert!(!arc_is_truer(&d(1.0, 1), &d(1.2, 0)));
        assert!(arc_is_truer(&d(1.0050, 0), &d(1.0100, 0)));
        // 1 % of the excess 0.01 is 1e-4: 0.99e-4 lower is not enough.
        assert!(!arc_is_truer(&d(1.010 - 0.99e-4, 0), &d(1.010, 0)));
        assert!(arc_is_truer(&d(1.010 - 1.01e-4, 0), &d(1.010, 0)));
        // A true frustum stays: its L2 is 1 to rounding.
        assert!(!arc_is_truer(&d(1.0, 0), &d(1.0 + 1e-12, 0)));
        assert!(arc_is_truer(&d(1.01, 0), &d(f64::NAN, 0)));
    }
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

    /// A band that also crosses the axis away from its frustum's apex (the floor under a
    /// hollow knob, scan debris at a lid's centre): a facet there can turn over, since its
    /// corner on the axis develops onto the ring's whole arc. For the cuts for fidelity it is
    /// left out and counted; the paper's development keeps it as it is.
    #[test]
    fn a_facet_folding_at_the_axis_is_left_out_for_fidelity() {
        let mut mesh = revolve(
            &PotSpec {
                profile: vec![DVec2::new(0.0, 12.0), DVec2::new(22.0, 4.0)],
                around: 64,
                rings_per_span: 8,
                base: false,
                texture_size: (4, 4),
            },
            &|_, _| [200, 200, 200],
        );
        mesh.uvs.clear();
        // A spiky fan about the axis at h = 3: six corners 0.5 out, up and down in turn.
        let centre = mesh.positions.len() as u32;
        mesh.positions.push(DVec3::new(0.0, 0.0, 3.0));
        for k in 0..6 {
            let phi = std::f64::consts::TAU * (k as f64 + 0.3) / 6.0;
            let h = if k % 2 == 0 { 2.4 } else { 3.6 };
            mesh.positions
                .push(DVec3::new(0.5 * phi.cos(), 0.5 * phi.sin(), h));
        }
        for k in 0..6u32 {
            mesh.triangles
                .push([centre, centre + 1 + k, centre + 1 + (k + 1) % 6]);
        }
        let frustum = fit(&mesh, 0.0, 22.0, FitKind::Lsq, false).expect("area");
        let count = mesh.triangles.len();
        let (paper, _) =
            unroll_measured_known(0, &mesh, &frustum, 0.0, false, false, true, None, None);
        let (ours, _) =
            unroll_measured_known(0, &mesh, &frustum, 0.0, false, true, true, None, None);
        assert!(paper.distortion.flipped > 0, "{:?}", paper.distortion);
        assert_eq!(paper.at_axis, Tilted::default());
        assert_eq!(ours.distortion.flipped, 0, "{:?}", ours.distortion);
        // Only facets of the fan, and no more than it has (split at the seam and the axis).
        assert!(ours.at_axis.triangles > 0 && ours.at_axis.area > 0.0);
        let fan_area: f64 = (0..6).map(|k| mesh.triangle_area(count - 6 + k)).sum();
        assert!(
            ours.at_axis.area <= fan_area * (1.0 + 1e-9),
            "{:?}",
            ours.at_axis
        );
        assert_eq!(
            ours.mesh.triangles.len() + ours.at_axis.triangles,
            paper.mesh.triangles.len()
        );
    }
}
