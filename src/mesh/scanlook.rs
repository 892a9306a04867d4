//! What a photoscan bakes into a pot's texture besides its paint, generated with a known
//! truth: the lamp's light falling off round one side, occlusion darkening the foot and the
//! lip, soft stains, worn patches of the glaze, camera blur and sensor grain, each seeded.
//! The paint itself is given as an ink mask, so the line art traced from the spoiled texture
//! can be scored against it ([`crate::raster::linework::score`]).
//!
//! The texture is the one [`crate::mesh::synth::revolve`] maps (`u = φ / 2π`, the top row at
//! `h_max`). Its colour is made in this order, as light reaches a camera:
//! 1. the albedo: clay, or ink where the mask says so, lightened toward the clay in worn
//!    patches (a smooth noise field above a threshold: the glaze thinned, still paint);
//!    The clay is mottled (times `1 + mottle · (2n − 1)`, `n` a smooth noise over 8 mm) and
//!    specked: dots of temper and pores 0.1–0.6 mm across, two in three dark.
//! 2. times the light, a lamp on one side over an ambient light:
//!    `1 − lamp · (1 − max(0, cos(φ − φ_lamp)))` (the shadow side, half the pot, at `1 − lamp`),
//!    times the occlusion `1 − occlusion · (e^(−(h − h_min)/w) + e^(−(h_max − h)/w))` with
//!    `w` a sixteenth of the height, times each stain's `1 − s e^(−d²/2σ²)` (the blue
//!    channel a third more: stains are brown);
//! 3. grain: every texel's channels moved by one Gaussian offset of `grain` levels;
//! 4. blur: a Gaussian of `blur` texels (wrapping round the pot, clamped at top and bottom).

use crate::mesh::synth::{
    CLAY, INK, PotSpec, SampleKind, SplitMix, band_painter, revolve, sample_spec,
};
use crate::mesh::{Mesh, Texture};
use crate::params::{Ink, Params};
use glam::DVec2;
use std::f64::consts::TAU;
use std::sync::Arc;

/// How spoiled a generated scan texture is (see the module docs). `ScanLook::default()` is
/// a clean texture: the painter's colours as they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanLook {
    /// Share of the light lost on the side away from the lamp (0: even light).
    pub lamp: f64,
    /// Azimuth of the lamp, radians.
    pub lamp_azimuth: f64,
    /// Darkening at the foot and at the lip (0: none).
    pub occlusion: f64,
    /// How many stains.
    pub stains: u32,
    /// Their strength: the share of the light a stain's centre takes.
    pub stain: f64,
    /// Share of the ink's contrast lost where the glaze is worn most (0: none).
    pub wear: f64,
    /// Specks of the clay's temper and pores per cm² of surface: dark dots 0.1–0.6 mm
    /// across (a third of them light), each taking up to `speck` of the light.
    pub specks: f64,
    /// The darkest speck's share of the light taken.
    pub speck: f64,
    /// The clay's mottling: its brightness varies by up to this share over about 8 mm.
    pub mottle: f64,
    /// Standard deviation of the grain, 8-bit levels.
    pub grain: f64,
    /// Standard deviation of the blur, texels.
    pub blur: f64,
    /// Seed of the stains, the wear and the grain.
    pub seed: u64,
}

impl Default for ScanLook {
    fn default() -> ScanLook {
        ScanLook {
            lamp: 0.0,
            lamp_azimuth: 0.0,
            occlusion: 0.0,
            stains: 0,
            stain: 0.0,
            wear: 0.0,
            specks: 0.0,
            speck: 0.0,
            mottle: 0.0,
            grain: 0.0,
            blur: 0.0,
            seed: 1,
        }
    }
}

impl ScanLook {
    /// The looks' names, mildest first: `clean` ([`ScanLook::default`]), `moderate`,
    /// `deep shadow` and `harsh`.
    pub const NAMES: [&'static str; 4] = ["clean", "moderate", "deep shadow", "harsh"];

    /// The look named `name` ([`ScanLook::NAMES`]) with `seed`.
    pub fn by_name(name: &str, seed: u64) -> Option<ScanLook> {
        match name {
            "clean" => Some(ScanLook::default()),
            "moderate" => Some(ScanLook::moderate(seed)),
            "deep shadow" => Some(ScanLook::deep_shadow(seed)),
            "harsh" => Some(ScanLook::harsh(seed)),
            _ => None,
        }
    }

    /// A scan lit moderately from one side: the shadow side at 60 %, light occlusion, a
    /// few stains, some wear, specks of temper, mottled clay, grain and a slight blur.
    pub fn moderate(seed: u64) -> ScanLook {
        ScanLook {
            lamp: 0.4,
            lamp_azimuth: 1.0,
            occlusion: 0.25,
            stains: 6,
            stain: 0.2,
            wear: 0.25,
            specks: 4.0,
            speck: 0.5,
            mottle: 0.1,
            grain: 8.0,
            blur: 0.6,
            seed,
        }
    }

    /// A scan with a deep shadow side (at 30 %), strong occlusion, more and darker stains,
    /// worn glaze, many dark specks, heavy grain and blur.
    pub fn deep_shadow(seed: u64) -> ScanLook {
        ScanLook {
            lamp: 0.7,
            lamp_azimuth: 4.0,
            occlusion: 0.4,
            stains: 10,
            stain: 0.3,
            wear: 0.35,
            specks: 8.0,
            speck: 0.7,
            mottle: 0.15,
            grain: 12.0,
            blur: 0.8,
            seed,
        }
    }
}

impl ScanLook {
    /// Harsher than any scan should be: the shadow side at 20 %, heavy occlusion, many dark
    /// stains, glaze worn nearly half way to the clay, dense specks, strong grain and blur.
    pub fn harsh(seed: u64) -> ScanLook {
        ScanLook {
            lamp: 0.8,
            lamp_azimuth: 2.5,
            occlusion: 0.5,
            stains: 14,
            stain: 0.4,
            wear: 0.45,
            specks: 12.0,
            speck: 0.8,
            mottle: 0.2,
            grain: 16.0,
            blur: 1.2,
            seed,
        }
    }
}

/// One soft stain: its centre (azimuth, height) and size (mm) and strength.
#[derive(Clone, Copy, Debug)]
struct Stain {
    phi: f64,
    h: f64,
    sigma: f64,
    strength: f64,
}

/// The texture of a pot `radius` mm round (for the stains' and the wear's scale in mm),
/// heights `h_min..h_max`, painted `clay` with the colour `paint(φ, h)` where it gives one,
/// spoiled by `look`.
pub fn scan_texture(
    size: (u32, u32),
    (h_min, h_max): (f64, f64),
    radius: f64,
    clay: [u8; 3],
    paint: &PaintFn<'_>,
    look: &ScanLook,
) -> Texture {
    let (w, h) = (size.0.max(1) as usize, size.1.max(1) as usize);
    let mut rng = SplitMix(look.seed);
    let height = (h_max - h_min).max(f64::MIN_POSITIVE);
    let stains: Vec<Stain> = (0..look.stains)
        .map(|_| Stain {
            phi: TAU * rng.uniform(),
            h: h_min + height * rng.uniform(),
            sigma: height * (0.04 + 0.1 * rng.uniform()),
            strength: look.stain * (0.5 + 0.5 * rng.uniform()),
        })
        .collect();
    let wear = ValueNoise::new(rng.next_u64(), 3.0);
    let mottle = ValueNoise::new(rng.next_u64(), 8.0);
    let area_cm2 = TAU * radius * height / 100.0;
    let specks = Specks::new(
        &mut rng,
        (look.specks * area_cm2).round() as usize,
        (TAU * radius, h_min, height),
        look.speck,
    );
    let occlusion_w = height / 16.0;
    // Linear RGB values 0..255 before the grain, row-major.
    let mut img = vec![[0.0f64; 3]; w * h];
    for y in 0..h {
        let hh = h_max - (y as f64 + 0.5) / h as f64 * height;
        let occ = 1.0
            - look.occlusion
                * ((-(hh - h_min) / occlusion_w).exp() + (-(h_max - hh) / occlusion_w).exp());
        for x in 0..w {
            let phi = TAU * (x as f64 + 0.5) / w as f64;
            let arc = phi * radius;
            let albedo = if let Some(ink) = paint(phi, hh) {
                // Worn where the noise is high: the ink moved toward the clay.
                let n = wear.at(arc, hh);
                let worn = look.wear * ((n - 0.5) / 0.5).clamp(0.0, 1.0);
                std::array::from_fn(|c| {
                    f64::from(ink[c]) + worn * (f64::from(clay[c]) - f64::from(ink[c]))
                })
            } else {
                let m = 1.0 + look.mottle * (2.0 * mottle.at(arc, hh) - 1.0);
                let s = specks.at(arc, hh);
                clay.map(|c| (f64::from(c) * m * s).min(255.0))
            };
            let lamp = (phi - look.lamp_azimuth).cos().max(0.0);
            let light = occ * (1.0 - look.lamp * (1.0 - lamp));
            let mut stain = [1.0f64; 3];
            for s in &stains {
                let mut dphi = (phi - s.phi).rem_euclid(TAU);
                if dphi > 0.5 * TAU {
                    dphi -= TAU;
                }
                let d2 = (dphi * radius).powi(2) + (hh - s.h).powi(2);
                let g = s.strength * (-d2 / (2.0 * s.sigma * s.sigma)).exp();
                stain[0] *= 1.0 - g;
                stain[1] *= 1.0 - g;
                stain[2] *= (1.0 - 4.0 / 3.0 * g).max(0.0);
            }
            img[y * w + x] = std::array::from_fn(|c| albedo[c] * light * stain[c]);
        }
    }
    if look.grain > 0.0 {
        for p in &mut img {
            let g = look.grain * rng.gauss();
            for c in p.iter_mut() {
                *c += g;
            }
        }
    }
    if look.blur > 0.0 {
        img = gaussian_blur(&img, w, h, look.blur);
    }
    let mut rgba = Vec::with_capacity(w * h * 4);
    for p in &img {
        rgba.extend(p.map(|c| c.round().clamp(0.0, 255.0) as u8));
        rgba.push(255);
    }
    Texture {
        width: w as u32,
        height: h as u32,
        rgba,
        source: "synthetic scan".into(),
    }
}

/// The ink mask as a texture of the same mapping: black where `paint` gives a colour (or
/// only where it gives `only`), white elsewhere.
pub fn mask_texture(
    size: (u32, u32),
    h_range: (f64, f64),
    paint: &PaintFn<'_>,
    only: Option<[u8; 3]>,
) -> Texture {
    let black = move |phi, h| {
        paint(phi, h)
            .filter(|c| only.is_none_or(|o| o == *c))
            .map(|_| [0; 3])
    };
    let mut t = scan_texture(size, h_range, 1.0, [255; 3], &black, &ScanLook::default());
    t.source = "ink mask".into();
    t
}

/// A Gaussian blur of standard deviation `sigma` texels, separable, wrapping across the
/// columns (round the pot) and clamped at the top and bottom rows.
fn gaussian_blur(img: &[[f64; 3]], w: usize, h: usize, sigma: f64) -> Vec<[f64; 3]> {
    let r = (3.0 * sigma).ceil() as i64;
    let kernel: Vec<f64> = (-r..=r)
        .map(|k| (-(k * k) as f64 / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = kernel.iter().sum();
    let kernel: Vec<f64> = kernel.iter().map(|k| k / total).collect();
    let pass = |src: &[[f64; 3]], along_x: bool| {
        let mut out = vec![[0.0; 3]; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut acc = [0.0; 3];
                for (k, kv) in kernel.iter().enumerate() {
                    let d = k as i64 - r;
                    let (sx, sy) = if along_x {
                        ((x as i64 + d).rem_euclid(w as i64) as usize, y)
                    } else {
                        (x, (y as i64 + d).clamp(0, h as i64 - 1) as usize)
                    };
                    let p = src[sy * w + sx];
                    for c in 0..3 {
                        acc[c] += kv * p[c];
                    }
                }
                out[y * w + x] = acc;
            }
        }
        out
    };
    pass(&pass(img, true), false)
}

/// Specks in the clay: discs at random places, each multiplying the light by its factor
/// (below 1 dark, above light), kept in a grid of 1 mm cells for lookup.
struct Specks {
    /// Per 1 mm cell, its specks: centre x, y, radius and factor.
    cells: std::collections::HashMap<(i64, i64), Vec<[f64; 4]>>,
    around: f64,
}

impl Specks {
    /// `n` specks over an unrolled surface `around` mm wide (wrapping) and `height` mm tall
    /// from `h0`, the darkest taking `darkest` of the light.
    fn new(
        rng: &mut SplitMix,
        n: usize,
        (around, h0, height): (f64, f64, f64),
        darkest: f64,
    ) -> Specks {
        let mut cells: std::collections::HashMap<_, Vec<_>> = std::collections::HashMap::new();
        for _ in 0..n {
            let x = around * rng.uniform();
            let y = h0 + height * rng.uniform();
            let r = 0.05 + 0.25 * rng.uniform().powi(2);
            let f = if rng.uniform() < 1.0 / 3.0 {
                1.0 + 0.3 * rng.uniform()
            } else {
                1.0 - darkest * (0.3 + 0.7 * rng.uniform())
            };
            cells
                .entry((x.floor() as i64, y.floor() as i64))
                .or_default()
                .push([x, y, r, f]);
        }
        Specks { cells, around }
    }

    /// The factor of the light at `(x, y)` mm (`x` along the circumference).
    fn at(&self, x: f64, y: f64) -> f64 {
        let x = x.rem_euclid(self.around);
        let (cx, cy) = (x.floor() as i64, y.floor() as i64);
        let last = (self.around.floor()) as i64;
        let mut f = 1.0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                // Cells past the seam wrap round to the other end.
                let (mut kx, mut shift) = (cx + dx, 0.0);
                if kx < 0 {
                    kx = last;
                    shift = -self.around;
                } else if kx > last {
                    kx = 0;
                    shift = self.around;
                }
                for &[sx, sy, r, sf] in self.cells.get(&(kx, cy + dy)).into_iter().flatten() {
                    let (ddx, ddy) = (x - (sx + shift), y - sy);
                    if ddx * ddx + ddy * ddy < r * r {
                        f *= sf;
                    }
                }
            }
        }
        f
    }
}

/// Smooth value noise in 0..1 on a square lattice of `cell` mm: random values at the
/// lattice points, blended by the smoothstep of the position in the cell.
struct ValueNoise {
    seed: u64,
    cell: f64,
}

impl ValueNoise {
    fn new(seed: u64, cell: f64) -> ValueNoise {
        ValueNoise { seed, cell }
    }

    /// The lattice value at `(i, j)`.
    fn lattice(&self, i: i64, j: i64) -> f64 {
        let key = self
            .seed
            .wrapping_add((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
            .wrapping_add((j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F));
        SplitMix(key).uniform()
    }

    /// The noise at `(x, y)` mm.
    fn at(&self, x: f64, y: f64) -> f64 {
        let (u, v) = (x / self.cell, y / self.cell);
        let (i, j) = (u.floor(), v.floor());
        let s = |t: f64| t * t * (3.0 - 2.0 * t);
        let (fx, fy) = (s(u - i), s(v - j));
        let (i, j) = (i as i64, j as i64);
        let a = self.lattice(i, j) + fx * (self.lattice(i + 1, j) - self.lattice(i, j));
        let b = self.lattice(i, j + 1) + fx * (self.lattice(i + 1, j + 1) - self.lattice(i, j + 1));
        a + fy * (b - a)
    }
}

/// The generated pots the line art is scored on (see [`scan_pot`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScanPot {
    /// A cylinder 80 mm across and 120 mm tall with friezes of every scale: a checker band,
    /// three lines 1.2 mm wide, a ring of dots 2.4 mm across, a zigzag, a solid band of
    /// glaze and a 0.8 mm line under the lip, all in dark paint on clay. Texture
    /// 2048 × 1024.
    Friezes,
    /// The sample vase ([`SampleKind::Vase`]: curved, three bands and border lines), its
    /// texture at 2048 × 2048.
    Vase,
    /// The friezes pot in three colours: its lines and dots red ([`RED`]), its zigzag a
    /// pale green lighter than the clay ([`GREEN`]), the rest dark.
    Polychrome,
    /// The friezes pot in white slip ([`SLIP`]) on dark clay ([`DARK_CLAY`]): light ink,
    /// traced with `--ink light`.
    Slip,
}

/// The polychrome pot's red.
pub const RED: [u8; 3] = [170, 50, 36];
/// The polychrome pot's pale green, lighter than the clay.
pub const GREEN: [u8; 3] = [150, 205, 150];
/// The slip-painted pot's slip.
pub const SLIP: [u8; 3] = [236, 226, 204];
/// The slip-painted pot's clay.
pub const DARK_CLAY: [u8; 3] = [96, 60, 44];

impl ScanPot {
    /// Every pot.
    pub const ALL: [ScanPot; 4] = [
        ScanPot::Friezes,
        ScanPot::Vase,
        ScanPot::Polychrome,
        ScanPot::Slip,
    ];

    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            ScanPot::Friezes => "friezes",
            ScanPot::Vase => "vase",
            ScanPot::Polychrome => "polychrome",
            ScanPot::Slip => "slip",
        }
    }

    /// The parameters it is traced with: the defaults, and `--ink light` for the slip.
    pub fn params(self) -> Params {
        Params {
            ink: if self == ScanPot::Slip {
                Ink::Light
            } else {
                Ink::Dark
            },
            ..Params::default()
        }
    }
}

/// The friezes pot's paint ([`ScanPot::Friezes`]) at `(φ, h)`: `dark` for the checker, the
/// glaze band and the line under the lip, `lines` for the three lines and the dots, `zigzag`
/// for the zigzag.
fn friezes(phi: f64, h: f64, [dark, lines, zigzag]: [[u8; 3]; 3]) -> Option<[u8; 3]> {
    const R: f64 = 40.0;
    let turn = phi / TAU;
    let arc = phi * R;
    let in_band = |a: f64, b: f64| h >= a && h < b;
    if in_band(14.0, 38.0) {
        let i = (turn * 16.0).floor() as i64;
        let j = ((h - 14.0) / 8.0).floor() as i64;
        return ((i + j) % 2 == 0).then_some(dark);
    }
    if [44.0, 47.0, 50.0].iter().any(|&a| in_band(a, a + 1.2)) {
        return Some(lines);
    }
    // Dots every 10 mm of arc (25 round the pot, 251.3 mm), 2.4 mm across.
    let spacing = TAU * R / 25.0;
    let dx = arc - spacing * (arc / spacing).round();
    if dx * dx + (h - 57.0).powi(2) < 1.2 * 1.2 {
        return Some(lines);
    }
    if in_band(64.0, 92.0) {
        let t = (h - 64.0) / 28.0;
        let saw = ((turn * 12.0).fract() * 2.0 - 1.0).abs();
        return ((t - saw).abs() < 0.14).then_some(zigzag);
    }
    (in_band(100.0, 108.0) || in_band(112.0, 112.8)).then_some(dark)
}

/// A pot's paint by azimuth and height: its colour, `None` where the clay shows.
pub type PaintFn<'a> = dyn Fn(f64, f64) -> Option<[u8; 3]> + Sync + 'a;

/// Pot `pot` with its texture spoiled by `look`, and the true ink mask as a texture of the
/// same mapping ([`mask_texture`]): every paint, whatever its colour.
pub fn scan_pot(pot: ScanPot, look: &ScanLook) -> (Mesh, Texture) {
    let cylinder = PotSpec {
        profile: vec![DVec2::new(0.0, 40.0), DVec2::new(120.0, 40.0)],
        around: 180,
        rings_per_span: 60,
        base: true,
        texture_size: (2048, 1024),
    };
    let (spec, radius, clay, paint): (PotSpec, f64, [u8; 3], Box<PaintFn<'static>>) = match pot {
        ScanPot::Friezes => (
            cylinder,
            40.0,
            CLAY,
            Box::new(|phi, h| friezes(phi, h, [INK; 3])),
        ),
        ScanPot::Polychrome => (
            cylinder,
            40.0,
            CLAY,
            Box::new(|phi, h| friezes(phi, h, [INK, RED, GREEN])),
        ),
        ScanPot::Slip => (
            cylinder,
            40.0,
            DARK_CLAY,
            Box::new(|phi, h| friezes(phi, h, [SLIP; 3])),
        ),
        ScanPot::Vase => {
            let (mut spec, bands, borders) = sample_spec(SampleKind::Vase);
            spec.texture_size = (2048, 2048);
            let paint = band_painter(bands, borders);
            (
                spec,
                55.0,
                CLAY,
                Box::new(move |phi, h| (paint(phi, h) != CLAY).then_some(INK)),
            )
        }
    };
    let h_range = (
        spec.profile.first().map_or(0.0, |p| p.x),
        spec.profile.last().map_or(1.0, |p| p.x),
    );
    let mut mesh = revolve(&spec, &|_, _| CLAY);
    let texture = scan_texture(spec.texture_size, h_range, radius, clay, &*paint, look);
    let mask = mask_texture(spec.texture_size, h_range, &*paint, None);
    let mut materials = (*mesh.materials).clone();
    for m in &mut materials {
        m.texture = Some(Arc::new(texture.clone()));
    }
    mesh.materials = Arc::new(materials);
    (mesh, mask)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLAY_INK: [u8; 3] = INK;

    fn half(phi: f64, _h: f64) -> Option<[u8; 3]> {
        (phi < 0.5 * TAU).then_some(CLAY_INK)
    }

    #[test]
    fn a_clean_look_paints_the_mask_and_the_lamp_darkens_the_far_side() {
        let size = (64, 16);
        let clean = scan_texture(size, (0.0, 10.0), 10.0, CLAY, &half, &ScanLook::default());
        for (k, p) in clean.rgba.chunks_exact(4).enumerate() {
            let expect = if k % 64 < 32 { INK } else { CLAY };
            assert_eq!(p[..3], expect, "texel {k}");
        }
        let mask = mask_texture(size, (0.0, 10.0), &half, None);
        assert_eq!(mask.rgba[0..3], [0, 0, 0]);
        assert_eq!(mask.rgba[4 * 40..4 * 40 + 3], [255, 255, 255]);
        // The lamp at φ = 0: clay at φ ≈ π (column 32..) gets 1 − lamp of the light.
        let lit = ScanLook {
            lamp: 0.5,
            ..ScanLook::default()
        };
        let t = scan_texture(size, (0.0, 10.0), 10.0, CLAY, &|_, _| None, &lit);
        let far = &t.rgba[4 * 32..4 * 32 + 3];
        let near = &t.rgba[0..3];
        assert!((f64::from(far[0]) - 0.5 * 214.0).abs() <= 1.0, "{far:?}");
        assert!((f64::from(near[0]) - 214.0).abs() <= 1.0, "{near:?}");
        // Seeded: the same look gives the same bytes, another seed others.
        let spoiled = ScanLook::deep_shadow(3);
        let a = scan_texture(size, (0.0, 10.0), 10.0, CLAY, &half, &spoiled);
        let b = scan_texture(size, (0.0, 10.0), 10.0, CLAY, &half, &spoiled);
        let c = scan_texture(
            size,
            (0.0, 10.0),
            10.0,
            CLAY,
            &half,
            &ScanLook::deep_shadow(4),
        );
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn the_blur_keeps_a_uniform_image_and_spreads_an_edge() {
        let flat = vec![[100.0, 50.0, 20.0]; 12 * 5];
        for p in gaussian_blur(&flat, 12, 5, 1.3) {
            for c in 0..3 {
                assert!((p[c] - flat[0][c]).abs() < 1e-9);
            }
        }
        let edge: Vec<[f64; 3]> = (0..12 * 5)
            .map(|k| if k % 12 < 6 { [0.0; 3] } else { [255.0; 3] })
            .collect();
        let b = gaussian_blur(&edge, 12, 5, 1.0);
        assert!(b[5][0] > 10.0 && b[5][0] < 127.5, "{:?}", b[5]);
        assert!(b[6][0] > 127.5 && b[6][0] < 245.0, "{:?}", b[6]);
    }
}
