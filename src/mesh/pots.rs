//! Synthetic pots for the fidelity segmentation, with their decoration's ink known exactly:
//! a tall banded vase with plain gaps and a thin dotted frieze among its friezes, a globular
//! vase painted all over with a foot turned under, and a stemmed krater. Each can be built
//! tilted, offset, noisy and with irregular triangles.
//!
//! A pot is the surface of revolution of `r(h)` (mm, foot at 0, mouth up), triangulated on a
//! grid of `rings × around` vertices in `(h, φ)`; with `jitter`, every vertex off the seam is
//! moved by up to that fraction of the grid's spacing in `h` and `φ` (staying on the surface)
//! and every quad takes a random diagonal, so the triangles are irregular. The texture is
//! painted by a function of `(φ, h)`.

use crate::mesh::synth::{CLAY, INK, Motif, RED, SplitMix, add_noise, paint_texture, transform};
use crate::mesh::{Material, Mesh};
use glam::{DVec2, DVec3};
use std::f64::consts::TAU;
use std::sync::Arc;

/// A pot's shape and paint.
pub struct Pot {
    /// Its name in tables.
    pub name: &'static str,
    /// Radius at height `h` (mm).
    pub radius: fn(f64) -> f64,
    /// Height of the pot, mm (the foot at 0).
    pub height: f64,
    /// The painter: colour at `(φ, h)`.
    pub paint: fn(f64, f64) -> [u8; 3],
    /// The height ranges (mm) of the ink that carries horizontal gradient: one per frieze,
    /// bottom first (none for a pot painted all over: it has no frieze to keep whole).
    pub ink: Vec<(f64, f64)>,
}

/// How to build a pot's mesh.
#[derive(Clone, Copy, Debug)]
pub struct Build {
    /// Rings of vertices along the height (at least 2).
    pub rings: usize,
    /// Vertices around each ring (at least 3).
    pub around: usize,
    /// Fraction of the grid spacing by which vertices are moved (0: a regular grid).
    pub jitter: f64,
    /// Standard deviation of vertex noise, mm.
    pub noise: f64,
    /// Tilt of the axis (radians, about the x axis) and offset of the pot (mm).
    pub tilt: f64,
    /// Offset of the pot from the origin, mm.
    pub offset: DVec3,
    /// Seed of the jitter and the noise: the same seed builds the same mesh.
    pub seed: u64,
    /// Size of the painted texture (width, height), px.
    pub texture: (u32, u32),
}

impl Default for Build {
    fn default() -> Build {
        Build {
            rings: 440,
            around: 160,
            jitter: 0.0,
            noise: 0.0,
            tilt: 0.0,
            offset: DVec3::ZERO,
            seed: 1,
            texture: (2048, 2048),
        }
    }
}

impl Pot {
    /// The mesh of the pot built as `b` says.
    pub fn mesh(&self, b: &Build) -> Mesh {
        let mesh = revolve_jittered(self, b);
        let mesh = if b.noise > 0.0 {
            add_noise(&mesh, b.noise, b.seed ^ 0x5eed)
        } else {
            mesh
        };
        if b.tilt != 0.0 || b.offset != DVec3::ZERO {
            transform(&mesh, DVec3::X, b.tilt, b.offset)
        } else {
            mesh
        }
    }
}

/// The surface of revolution of `pot` on a (jittered) grid, with a flat base.
fn revolve_jittered(pot: &Pot, b: &Build) -> Mesh {
    let (rings, around) = (b.rings.max(2), b.around.max(3));
    let mut rng = SplitMix(b.seed);
    let dh = pot.height / (rings - 1) as f64;
    let dphi = TAU / around as f64;
    let mut mesh = Mesh::default();
    let columns = around + 1;
    for i in 0..rings {
        // The end rings stay flat (the foot and the mouth are planar).
        let inner = i > 0 && i + 1 < rings;
        let mut seam_h = i as f64 * dh;
        if inner {
            seam_h += (rng.uniform() - 0.5) * 2.0 * b.jitter * dh;
        }
        for j in 0..columns {
            let (mut h, mut phi) = (i as f64 * dh, j as f64 * dphi);
            if j == 0 || j == around {
                h = seam_h;
            } else if inner {
                h += (rng.uniform() - 0.5) * 2.0 * b.jitter * dh;
                phi += (rng.uniform() - 0.5) * 2.0 * b.jitter * dphi;
            } else {
                phi += (rng.uniform() - 0.5) * 2.0 * b.jitter * dphi;
            }
            let r = (pot.radius)(h);
            mesh.positions
                .push(DVec3::new(r * phi.cos(), r * phi.sin(), h));
            mesh.uvs.push(DVec2::new(phi / TAU, 1.0 - h / pot.height));
        }
    }
    let row = columns as u32;
    for i in 0..(rings - 1) as u32 {
        for j in 0..around as u32 {
            let a = i * row + j;
            let (bb, c) = (a + 1, a + row);
            let d = c + 1;
            if b.jitter > 0.0 && rng.uniform() < 0.5 {
                mesh.triangles.push([a, bb, c]);
                mesh.triangles.push([bb, d, c]);
            } else {
                mesh.triangles.push([a, bb, d]);
                mesh.triangles.push([a, d, c]);
            }
        }
    }
    let centre = mesh.positions.len() as u32;
    mesh.positions.push(DVec3::ZERO);
    mesh.uvs.push(DVec2::new(0.5, 1.0));
    for j in 0..around as u32 {
        mesh.triangles.push([centre, j + 1, j]);
    }
    mesh.materials = Arc::new(vec![Material {
        name: "painted".into(),
        base_color: [1.0; 4],
        texture: Some(Arc::new(paint_texture(
            b.texture, 0.0, pot.height, &pot.paint,
        ))),
    }]);
    mesh
}

/// Ink of a standard motif over the band `[lo, hi]` at `(φ, h)` (as `synth::band_painter`
/// paints them).
fn motif(m: Motif, lo: f64, hi: f64, phi: f64, h: f64) -> bool {
    let t = (h - lo) / (hi - lo);
    let turn = phi / TAU;
    match m {
        Motif::Zigzag(n) => {
            let saw = ((turn * n as f64).fract() * 2.0 - 1.0).abs();
            (t - saw).abs() < 0.14
        }
        Motif::Checker(n) => {
            let i = (turn * n as f64).floor() as i64;
            let rows = ((n as f64) * (hi - lo) / 200.0).round().max(2.0);
            let j = (t * rows).floor().min(rows - 1.0) as i64;
            (i + j) % 2 == 0
        }
        Motif::Stripes(n) => (turn * n as f64).fract() < 0.35,
        Motif::Lozenges(n) => {
            let x = ((turn * n as f64).fract() - 0.5).abs() * 2.0;
            let y = (t - 0.5).abs() * 2.0;
            x + y < 0.9 && x + y > 0.45 || x + y <= 0.12 || (x + y >= 0.9 && x < 0.1)
        }
    }
}

/// Dots of diameter `d` (mm) centred at height `hc`, `n` around, on a pot of radius `r`.
fn dots(n: u32, hc: f64, d: f64, r: f64, phi: f64, h: f64) -> bool {
    let cell = TAU / n as f64;
    let x = (phi.rem_euclid(cell) - 0.5 * cell) * r;
    x.hypot(h - hc) < 0.5 * d
}

// ---- The banded vase ------------------------------------------------------------------

/// The banded vase's profile: an ovoid body on a low foot, a neck and a flaring lip
/// (440 mm tall).
fn banded_radius(h: f64) -> f64 {
    let body = 70.0 + 55.0 * (std::f64::consts::PI * (h + 20.0) / 400.0).sin().max(0.0);
    let lip = 6.0 * ((h - 400.0) / 40.0).clamp(0.0, 1.0).powi(2);
    body + lip
}

/// The banded vase's friezes: `(lo, hi, motif)`; the thin dotted one is painted apart.
const BANDED: [(f64, f64, Motif); 5] = [
    (30.0, 70.0, Motif::Zigzag(24)),
    (100.0, 150.0, Motif::Checker(32)),
    (225.0, 275.0, Motif::Lozenges(20)),
    (300.0, 330.0, Motif::Stripes(40)),
    (360.0, 400.0, Motif::Checker(28)),
];

/// The thin dotted frieze: a 24 mm band (175–199) between border lines, its 8 mm dots
/// centred at 187.
const DOTTED: (f64, f64) = (175.0, 199.0);
const DOT_CENTRE: f64 = 187.0;
const DOT: f64 = 8.0;

fn banded_paint(phi: f64, h: f64) -> [u8; 3] {
    for &(lo, hi, m) in &BANDED {
        if h >= lo && h <= hi {
            return if motif(m, lo, hi, phi, h) { INK } else { CLAY };
        }
        // Border lines 3–5 mm outside every frieze: no horizontal gradient.
        if (lo - 5.0..lo - 3.0).contains(&h) || (hi + 3.0..hi + 5.0).contains(&h) {
            return RED;
        }
    }
    if (DOTTED.0..DOTTED.0 + 2.0).contains(&h) || (DOTTED.1 - 2.0..DOTTED.1).contains(&h) {
        return RED;
    }
    if dots(36, DOT_CENTRE, DOT, banded_radius(DOT_CENTRE), phi, h) {
        return INK;
    }
    CLAY
}

/// The tall banded vase: five friezes and a thin dotted one between plain gaps.
pub fn banded_vase() -> Pot {
    let mut ink: Vec<(f64, f64)> = BANDED.iter().map(|b| (b.0, b.1)).collect();
    ink.push((DOT_CENTRE - 0.5 * DOT, DOT_CENTRE + 0.5 * DOT));
    ink.sort_by(|a, b| a.0.total_cmp(&b.0));
    Pot {
        name: "banded vase",
        radius: banded_radius,
        height: 440.0,
        paint: banded_paint,
        ink,
    }
}

// ---- The vase painted all over ---------------------------------------------------------

/// A globular body on a foot turned under (the foot narrows upward over its first 10 mm,
/// then the body swells), a neck and a lip (330 mm tall).
fn all_over_radius(h: f64) -> f64 {
    if h < 10.0 {
        52.0 - 1.5 * h
    } else {
        let t = (h - 10.0) / 320.0;
        37.0 + 78.0 * (std::f64::consts::PI * t).sin() * (1.0 - 0.3 * t) + 14.0 * t.powi(6)
    }
}

/// Rows of five-petalled flowers every 24 mm, staggered so that the rows overlap, with small
/// leaves between the flowers: every row of the pot has ink, the least between the rows of
/// flowers.
fn all_over_paint(phi: f64, h: f64) -> [u8; 3] {
    let n = 18.0;
    let x = phi / TAU * n; // flower cells around
    let flower = |row: f64| -> (bool, bool) {
        let hc = 4.0 + 24.0 * row;
        let shift = if (row as i64).rem_euclid(2) == 0 {
            0.0
        } else {
            0.5
        };
        let cx = (x - shift).rem_euclid(1.0) - 0.5;
        // Cell width about 30 mm at the reference radius.
        let (u, v) = (cx * 30.0, h - hc);
        let petal = (0..5).any(|k| {
            let a = TAU * k as f64 / 5.0 + 0.3;
            (u - 7.0 * a.cos()).hypot(v - 7.0 * a.sin()) < 5.5
        });
        (petal, u.hypot(v) < 2.5)
    };
    let row = ((h - 4.0) / 24.0).floor();
    let (p0, c0) = flower(row);
    let (p1, c1) = flower(row + 1.0);
    // Leaves between the flowers of a row.
    let hc = 4.0 + 24.0 * row + 12.0;
    let lu = ((x + 0.25).rem_euclid(0.5) - 0.25) * 30.0;
    let leaf = (lu / 4.0).powi(2) + ((h - hc) / 2.5).powi(2) < 1.0;
    if c0 || c1 {
        RED
    } else if p0 || p1 || leaf {
        INK
    } else {
        CLAY
    }
}

/// A vase painted all over with flowers, on a strongly curved profile with a foot turned
/// under.
pub fn all_over_vase() -> Pot {
    Pot {
        name: "painted all over",
        radius: all_over_radius,
        height: 330.0,
        paint: all_over_paint,
        ink: Vec::new(),
    }
}

// ---- The stemmed krater ----------------------------------------------------------------

/// A spreading foot (70 → 24 mm over 14 mm), a stem (20 mm), the bowl's underside swelling
/// out to 140 mm, the body up to a rim of 150 mm (280 mm tall).
fn krater_radius(h: f64) -> f64 {
    let smooth = |t: f64| {
        let t = t.clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    if h < 14.0 {
        70.0 - 46.0 * smooth(h / 14.0)
    } else if h < 60.0 {
        24.0 - 4.0 * smooth((h - 14.0) / 20.0) + 4.0 * smooth((h - 40.0) / 20.0)
    } else if h < 150.0 {
        24.0 + 116.0 * (1.0 - (1.0 - (h - 60.0) / 90.0).powi(2))
    } else {
        140.0 + 10.0 * smooth((h - 150.0) / 130.0)
    }
}

/// The krater's friezes (Geometric: a meander-like checker, zigzags, stripes) on the body,
/// one on the foot.
const KRATER: [(f64, f64, Motif); 4] = [
    (2.0, 10.0, Motif::Stripes(48)),
    (165.0, 200.0, Motif::Checker(48)),
    (215.0, 240.0, Motif::Zigzag(36)),
    (252.0, 272.0, Motif::Lozenges(30)),
];

fn krater_paint(phi: f64, h: f64) -> [u8; 3] {
    for &(lo, hi, m) in &KRATER {
        if h >= lo && h <= hi {
            return if motif(m, lo, hi, phi, h) { INK } else { CLAY };
        }
    }
    // A painted stem and bowl underside: dark with no pattern (no horizontal gradient).
    if (20.0..150.0).contains(&h) {
        return INK;
    }
    CLAY
}

/// A Geometric krater on a stem.
pub fn stemmed_krater() -> Pot {
    Pot {
        name: "stemmed krater",
        radius: krater_radius,
        height: 280.0,
        paint: krater_paint,
        ink: KRATER.iter().map(|b| (b.0, b.1)).collect(),
    }
}

/// How far (mm) the cut at height `c` lies inside one of the ink ranges `ink` (0 outside
/// them).
pub fn depth_in_ink(c: f64, ink: &[(f64, f64)]) -> f64 {
    ink.iter()
        .filter(|&&(lo, hi)| c > lo && c < hi)
        .map(|&(lo, hi)| (c - lo).min(hi - c))
        .fold(0.0, f64::max)
}

/// Are the ink ranges `ink` each within one band of `cuts` (no cut inside), and every two
/// neighbouring ones in different bands?
pub fn friezes_whole_and_apart(cuts: &[f64], ink: &[(f64, f64)]) -> (bool, bool) {
    let band = |h: f64| cuts.partition_point(|&c| c < h);
    let whole = ink.iter().all(|&(lo, hi)| band(lo) == band(hi));
    let apart = ink.windows(2).all(|w| band(w[0].1) != band(w[1].0));
    (whole, apart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pots_are_closed_walls_with_their_ink_where_said() {
        for pot in [banded_vase(), all_over_vase(), stemmed_krater()] {
            let b = Build {
                rings: 60,
                around: 24,
                jitter: 0.3,
                texture: (64, 64),
                ..Build::default()
            };
            let m = pot.mesh(&b);
            assert_eq!(m.triangles.len(), 2 * 59 * 24 + 24);
            assert!(m.positions.iter().all(|p| p.is_finite()));
            // Every triangle of the wall is counter-clockwise seen from outside.
            for t in &m.triangles[..2 * 59 * 24] {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                let n = (b - a).cross(c - a);
                let g = (a + b + c) / 3.0;
                assert!(
                    n.truncate().dot(g.truncate()) > -1e-9 * n.length(),
                    "{}",
                    pot.name
                );
            }
        }
        assert_eq!(depth_in_ink(40.0, &[(30.0, 70.0)]), 10.0);
        assert_eq!(depth_in_ink(80.0, &[(30.0, 70.0)]), 0.0);
        assert_eq!(
            friezes_whole_and_apart(&[80.0], &[(30.0, 70.0), (100.0, 150.0)]),
            (true, true)
        );
        assert_eq!(
            friezes_whole_and_apart(&[160.0], &[(30.0, 70.0), (100.0, 150.0)]),
            (true, false)
        );
    }
}
