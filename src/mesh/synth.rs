//! Synthetic pots with exactly known geometry and decoration, for samples and tests.
//!
//! A pot is a surface of revolution about +z (the mouth up) given by a profile of
//! `(h, r)` points from foot to mouth, with texture coordinates `u = φ / 2π`,
//! `v = 1 − (h − h_min) / (h_max − h_min)` (so the texture's top row is the mouth) and an
//! optional flat base. Its texture is painted by a function of `(φ, h)` in model units, so the
//! ground truth of every painted edge is known exactly.

use crate::mesh::{Material, Mesh, Texture};
use glam::{DMat3, DVec2, DVec3};
use std::sync::Arc;

/// How to build a synthetic pot.
#[derive(Clone, Debug)]
pub struct PotSpec {
    /// Profile `(h, r)` from foot to mouth, model units; h increasing.
    pub profile: Vec<DVec2>,
    /// Vertices around the axis per ring.
    pub around: usize,
    /// Rings inserted between consecutive profile points (≥ 1).
    pub rings_per_span: usize,
    /// Close the foot with a flat disc (normal pointing down).
    pub base: bool,
    /// Texture size in texels.
    pub texture_size: (u32, u32),
}

/// A painter: the RGB colour at azimuth `φ` (radians, 0..2π, from local +x toward +y) and
/// height `h` (model units).
pub type Painter<'a> = &'a (dyn Fn(f64, f64) -> [u8; 3] + Sync);

/// Builds the mesh of `spec` with a texture painted by `paint`.
pub fn revolve(spec: &PotSpec, paint: Painter) -> Mesh {
    let n = spec.around.max(3);
    let prof = densify(&spec.profile, spec.rings_per_span.max(1));
    let h_min = prof.first().map_or(0.0, |p| p.x);
    let h_max = prof.last().map_or(1.0, |p| p.x);
    let height = (h_max - h_min).max(f64::MIN_POSITIVE);
    let mut mesh = Mesh::default();
    // n + 1 columns per ring: the last duplicates the first with u = 1 (texture seam).
    for p in &prof {
        for j in 0..=n {
            let phi = std::f64::consts::TAU * j as f64 / n as f64;
            mesh.positions
                .push(DVec3::new(p.y * phi.cos(), p.y * phi.sin(), p.x));
            mesh.uvs.push(DVec2::new(
                j as f64 / n as f64,
                1.0 - (p.x - h_min) / height,
            ));
        }
    }
    let row = (n + 1) as u32;
    for i in 0..prof.len().saturating_sub(1) as u32 {
        for j in 0..n as u32 {
            let a = i * row + j;
            let b = a + 1;
            let c = a + row;
            let d = c + 1;
            // Counter-clockwise seen from outside: (a, b, d) and (a, d, c).
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    if spec.base && prof.first().is_some_and(|p| p.y > 0.0) {
        let centre = mesh.positions.len() as u32;
        mesh.positions.push(DVec3::new(0.0, 0.0, h_min));
        mesh.uvs.push(DVec2::new(0.5, 1.0));
        for j in 0..n as u32 {
            // Facing down (seen from below, counter-clockwise).
            mesh.triangles.push([centre, j + 1, j]);
        }
    }
    mesh.materials = Arc::new(vec![Material {
        name: "painted".into(),
        base_color: [1.0; 4],
        texture: Some(Arc::new(paint_texture(
            spec.texture_size,
            h_min,
            h_max,
            paint,
        ))),
    }]);
    mesh
}

/// Evaluates `paint` at every texel centre of a `size` texture spanning heights
/// `h_min..h_max` (top row = `h_max`).
pub fn paint_texture(size: (u32, u32), h_min: f64, h_max: f64, paint: Painter) -> Texture {
    let (w, h) = (size.0.max(1), size.1.max(1));
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        let v = (y as f64 + 0.5) / h as f64;
        let height = h_max - v * (h_max - h_min);
        for x in 0..w {
            let phi = std::f64::consts::TAU * (x as f64 + 0.5) / w as f64;
            let c = paint(phi, height);
            rgba.extend_from_slice(&[c[0], c[1], c[2], 255]);
        }
    }
    Texture {
        width: w,
        height: h,
        rgba,
        source: "synthetic".into(),
    }
}

/// Inserts `k - 1` evenly spaced points between consecutive profile points.
fn densify(profile: &[DVec2], k: usize) -> Vec<DVec2> {
    let mut out = Vec::new();
    for pair in profile.windows(2) {
        for s in 0..k {
            out.push(pair[0].lerp(pair[1], s as f64 / k as f64));
        }
    }
    if let Some(last) = profile.last() {
        out.push(*last);
    }
    out
}

/// A rigid motion: rotate by `angle` radians about `axis` (through the origin), then
/// translate by `offset`.
pub fn transform(mesh: &Mesh, axis: DVec3, angle: f64, offset: DVec3) -> Mesh {
    let rot = DMat3::from_axis_angle(axis.normalize(), angle);
    mesh.map_positions(|p| rot * p + offset)
}

/// Adds isotropic pseudo-random noise of standard deviation `sigma` to every vertex
/// (deterministic for a given `seed`), like a scanner's.
pub fn add_noise(mesh: &Mesh, sigma: f64, seed: u64) -> Mesh {
    let mut rng = SplitMix(seed);
    let mut out = mesh.clone();
    for p in &mut out.positions {
        *p += DVec3::new(rng.gauss(), rng.gauss(), rng.gauss()) * sigma;
    }
    out
}

/// A small deterministic PRNG (SplitMix64) so tests and samples need no extra crate.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    pub fn gauss(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// The kinds of sample pot `potroll sample` makes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleKind {
    /// A vase with three patterned bands separated by plain clay and thin border lines.
    Vase,
    /// A bowl, wider at the top, with two bands.
    Bowl,
    /// A cylindrical beaker with two bands.
    Beaker,
    /// A cone narrowing upward with two bands.
    Cone,
}

impl SampleKind {
    /// Every kind, in the order the samples folder lists them.
    pub const ALL: [SampleKind; 4] = [
        SampleKind::Vase,
        SampleKind::Bowl,
        SampleKind::Beaker,
        SampleKind::Cone,
    ];

    /// The name used on the command line and for file names.
    pub fn name(self) -> &'static str {
        match self {
            SampleKind::Vase => "vase",
            SampleKind::Bowl => "bowl",
            SampleKind::Beaker => "beaker",
            SampleKind::Cone => "cone",
        }
    }

    /// Parses a name given by [`SampleKind::name`].
    pub fn from_name(name: &str) -> Option<SampleKind> {
        SampleKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// A painted band: the heights (mm) where its ink — the part that carries horizontal
/// gradient — begins and ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Height where the band's ink begins, mm.
    pub bottom: f64,
    /// Height where the band's ink ends, mm.
    pub top: f64,
    /// What is painted in the band.
    pub motif: Motif,
}

/// The motif of a band; every one has strong horizontal gradient over the band's full height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motif {
    /// A zigzag line running round the pot, `n` teeth.
    Zigzag(u32),
    /// A checkerboard, `n` cells around, square-ish.
    Checker(u32),
    /// Vertical stripes, `n` around.
    Stripes(u32),
    /// Lozenges (diamonds) touching the band's top and bottom, `n` around.
    Lozenges(u32),
}

/// Clay (background) colour of the samples.
pub const CLAY: [u8; 3] = [214, 172, 128];
/// Main ink colour.
pub const INK: [u8; 3] = [58, 32, 22];
/// Second ink colour (border lines).
pub const RED: [u8; 3] = [150, 48, 34];

/// Paints `bands` on clay, plus thin horizontal border lines at `borders` (h ranges): border
/// lines have no horizontal gradient, so they do not move the cuts.
pub fn band_painter(
    bands: Vec<Band>,
    borders: Vec<(f64, f64)>,
) -> impl Fn(f64, f64) -> [u8; 3] + Sync {
    move |phi, h| {
        for b in &bands {
            if h >= b.bottom && h <= b.top {
                let t = (h - b.bottom) / (b.top - b.bottom);
                let turn = phi / std::f64::consts::TAU;
                let ink = match b.motif {
                    Motif::Zigzag(n) => {
                        let saw = ((turn * n as f64).fract() * 2.0 - 1.0).abs();
                        (t - saw).abs() < 0.14
                    }
                    Motif::Checker(n) => {
                        let i = (turn * n as f64).floor() as i64;
                        let rows = ((n as f64) * (b.top - b.bottom) / 200.0).round().max(2.0);
                        let j = (t * rows).floor().min(rows - 1.0) as i64;
                        (i + j) % 2 == 0
                    }
                    Motif::Stripes(n) => (turn * n as f64).fract() < 0.35,
                    Motif::Lozenges(n) => {
                        let x = ((turn * n as f64).fract() - 0.5).abs() * 2.0;
                        let y = (t - 0.5).abs() * 2.0;
                        x + y < 0.9 && x + y > 0.45 || x + y <= 0.12 || (x + y >= 0.9 && x < 0.1)
                    }
                };
                return if ink { INK } else { CLAY };
            }
        }
        if borders.iter().any(|&(a, b)| h >= a && h <= b) {
            return RED;
        }
        CLAY
    }
}

/// The spec and bands of a sample pot (heights in mm, foot at h = 0, mouth up).
pub fn sample_spec(kind: SampleKind) -> (PotSpec, Vec<Band>, Vec<(f64, f64)>) {
    let p = |pts: &[(f64, f64)]| pts.iter().map(|&(h, r)| DVec2::new(h, r)).collect();
    let band = |bottom, top, motif| Band { bottom, top, motif };
    match kind {
        SampleKind::Vase => (
            PotSpec {
                profile: p(&[
                    (0.0, 40.0),
                    (15.0, 50.0),
                    (45.0, 58.0),
                    (90.0, 62.0),
                    (130.0, 50.0),
                    (160.0, 36.0),
                    (172.0, 33.0),
                    (180.0, 37.0),
                ]),
                around: 96,
                rings_per_span: 6,
                base: true,
                texture_size: (1024, 1024),
            },
            vec![
                band(14.0, 40.0, Motif::Zigzag(16)),
                band(62.0, 102.0, Motif::Lozenges(14)),
                band(128.0, 156.0, Motif::Checker(24)),
            ],
            vec![
                (10.0, 11.5),
                (43.0, 44.5),
                (58.0, 59.5),
                (105.0, 106.5),
                (159.0, 160.5),
            ],
        ),
        SampleKind::Bowl => (
            PotSpec {
                profile: p(&[
                    (0.0, 30.0),
                    (8.0, 45.0),
                    (22.0, 66.0),
                    (40.0, 82.0),
                    (55.0, 90.0),
                ]),
                around: 128,
                rings_per_span: 5,
                base: true,
                texture_size: (1024, 512),
            },
            vec![
                band(10.0, 22.0, Motif::Stripes(36)),
                band(32.0, 50.0, Motif::Zigzag(20)),
            ],
            vec![(26.0, 27.0)],
        ),
        SampleKind::Beaker => (
            PotSpec {
                profile: p(&[(0.0, 35.0), (110.0, 35.0)]),
                around: 72,
                rings_per_span: 30,
                base: true,
                texture_size: (1024, 512),
            },
            vec![
                band(12.0, 42.0, Motif::Checker(18)),
                band(62.0, 98.0, Motif::Zigzag(12)),
            ],
            vec![(50.0, 52.0)],
        ),
        SampleKind::Cone => (
            PotSpec {
                profile: p(&[(0.0, 60.0), (120.0, 25.0)]),
                around: 96,
                rings_per_span: 30,
                base: true,
                texture_size: (1024, 512),
            },
            vec![
                band(15.0, 50.0, Motif::Lozenges(12)),
                band(72.0, 105.0, Motif::Stripes(30)),
            ],
            vec![(60.0, 62.0)],
        ),
    }
}

/// The number of triangles [`revolve`] makes for `spec`: two per cell of the wall
/// (`around` × rings), plus `around` for the base disc when there is one.
pub fn triangle_count(spec: &PotSpec) -> usize {
    let n = spec.around.max(3);
    let spans = spec.profile.len().saturating_sub(1);
    let cells = n * spans * spec.rings_per_span.max(1);
    let base = spec.base && spec.profile.first().is_some_and(|p| p.y > 0.0);
    2 * cells + if base { n } else { 0 }
}

/// The banded sample vase with its rings around and per span scaled by
/// `√(triangles / 101 200)` from 400 and 18 (about `triangles` triangles), as if loaded from a
/// file: the pot of `examples/stages` and `examples/recut`.
pub fn scaled_vase(triangles: f64) -> crate::io::Loaded {
    let scale = (triangles / 101_200.0).sqrt();
    let (mut spec, bands, borders) = sample_spec(SampleKind::Vase);
    spec.around = (400.0 * scale).round() as usize;
    spec.rings_per_span = ((18.0 * scale).round() as usize).max(1);
    crate::io::Loaded {
        mesh: revolve(&spec, &band_painter(bands, borders)),
        warnings: vec![],
        ..crate::io::Loaded::default()
    }
}

/// `spec` refined or coarsened to about `triangles` triangles: `around` and
/// `rings_per_span` are scaled by the same factor `√(triangles / now)` (so the cells keep
/// their shape), then `around` is chosen to come nearest to the target with that ring
/// count. The count is [`triangle_count`] of the result (within a ring's worth of the target
/// at these sizes); the profile, base and texture are unchanged.
pub fn with_triangles(spec: &PotSpec, triangles: usize) -> PotSpec {
    let now = triangle_count(spec).max(1) as f64;
    let scale = (triangles.max(1) as f64 / now).sqrt();
    let spans = spec.profile.len().saturating_sub(1).max(1);
    let rings = ((spec.rings_per_span.max(1) as f64 * scale).round() as usize).max(1);
    let base = usize::from(spec.base && spec.profile.first().is_some_and(|p| p.y > 0.0));
    let per_around = 2 * spans * rings + base;
    let around = ((triangles as f64 / per_around as f64).round() as usize).max(3);
    PotSpec {
        around,
        rings_per_span: rings,
        ..spec.clone()
    }
}

/// Sample `kind` with about `triangles` triangles ([`with_triangles`]); the same
/// geometry and bands as [`sample`].
pub fn sample_with_triangles(kind: SampleKind, triangles: usize) -> (Mesh, Vec<Band>) {
    let (spec, bands, borders) = sample_spec(kind);
    let spec = with_triangles(&spec, triangles);
    let paint = band_painter(bands.clone(), borders);
    (revolve(&spec, &paint), bands)
}

/// How `potroll sample` varies a sample: its triangle count, texture size and grain. The
/// default is the sample as it is ([`sample`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SampleSize {
    /// About this many triangles ([`with_triangles`]); `None`: the sample's own mesh.
    pub triangles: Option<usize>,
    /// The texture's width and height in texels; `None`: the sample's own (1024 wide).
    pub texture: Option<(u32, u32)>,
    /// The amplitude of the texture's grain in 8-bit levels ([`add_grain`]); 0: none.
    pub grain: u8,
}

/// Sample `kind` varied by `size` ([`SampleSize`]): the same geometry and bands as
/// [`sample`], with the mesh refined, the texture painted at another size and grained.
pub fn sample_sized(kind: SampleKind, size: SampleSize) -> (Mesh, Vec<Band>) {
    let (mut spec, bands, borders) = sample_spec(kind);
    if let Some(n) = size.triangles {
        spec = with_triangles(&spec, n);
    }
    if let Some(texture) = size.texture {
        spec.texture_size = texture;
    }
    let paint = band_painter(bands.clone(), borders);
    let mut mesh = revolve(&spec, &paint);
    if size.grain > 0 {
        let materials: Vec<Material> = mesh
            .materials
            .iter()
            .map(|m| {
                let mut m = m.clone();
                if let Some(t) = &m.texture {
                    let mut t = (**t).clone();
                    add_grain(&mut t, size.grain, GRAIN_SEED);
                    m.texture = Some(Arc::new(t));
                }
                m
            })
            .collect();
        mesh.materials = Arc::new(materials);
    }
    (mesh, bands)
}

/// The seed of the samples' grain (any fixed value: the same grain on every run).
pub const GRAIN_SEED: u64 = 0x9017_2026;

/// Adds grain to `texture`, like the sensor noise of a photographed scan: every texel's
/// red, green and blue move by one uniform integer offset in `−amount..=amount` (clamped
/// to 0..=255), drawn from [`SplitMix`] seeded with `seed`, texel by texel in row order,
/// so the same call gives the same bytes. Alpha is kept.
pub fn add_grain(texture: &mut Texture, amount: u8, seed: u64) {
    let mut rng = SplitMix(seed);
    let span = 2 * u64::from(amount) + 1;
    for texel in texture.rgba.chunks_exact_mut(4) {
        let offset = (rng.next_u64() % span) as i16 - i16::from(amount);
        for c in &mut texel[..3] {
            *c = (i16::from(*c) + offset).clamp(0, 255) as u8;
        }
    }
}

/// Builds sample `kind`: its mesh (mm, axis +z, foot at 0) and its bands.
pub fn sample(kind: SampleKind) -> (Mesh, Vec<Band>) {
    let (spec, bands, borders) = sample_spec(kind);
    let paint = band_painter(bands.clone(), borders);
    (revolve(&spec, &paint), bands)
}

/// A loop handle: half a torus standing out of a pot whose axis is +z, as a separate mesh
/// (no welding to the body, as modellers make them). Its centre line is the half circle of
/// radius `loop_radius` about the point at distance `attach_radius` from the axis, height
/// `centre_h` and azimuth `phi` (radians), in the plane through the axis, bulging outward; the
/// tube has radius `tube`. Both ends sit at `attach_radius` (heights `centre_h ± loop_radius`),
/// so with `attach_radius` the wall's radius there they are buried in the wall. `around` ×
/// `along` quads, open ends, outward normals; texture coordinates all (0.5, 0.5) and the
/// materials of `like`, so that it can be joined to `like` with [`Mesh::join`].
#[allow(clippy::too_many_arguments)]
pub fn loop_handle(
    like: &Mesh,
    attach_radius: f64,
    centre_h: f64,
    phi: f64,
    loop_radius: f64,
    tube: f64,
    around: usize,
    along: usize,
) -> Mesh {
    let (around, along) = (around.max(3), along.max(1));
    let radial = DVec3::new(phi.cos(), phi.sin(), 0.0);
    let tangent = DVec3::new(-phi.sin(), phi.cos(), 0.0);
    let centre = radial * attach_radius + DVec3::Z * centre_h;
    let mut mesh = Mesh {
        materials: like.materials.clone(),
        ..Mesh::default()
    };
    for i in 0..=along {
        let theta = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / along as f64;
        let out = radial * theta.cos() + DVec3::Z * theta.sin();
        let spine = centre + out * loop_radius;
        for j in 0..around {
            let psi = std::f64::consts::TAU * j as f64 / around as f64;
            mesh.positions
                .push(spine + (out * psi.cos() + tangent * psi.sin()) * tube);
            mesh.uvs.push(DVec2::splat(0.5));
            if !like.colors.is_empty() {
                mesh.colors.push([0.5, 0.5, 0.5, 1.0]);
            }
        }
    }
    let n = around as u32;
    for i in 0..along as u32 {
        for j in 0..n {
            let a = i * n + j;
            let b = i * n + (j + 1) % n;
            let (c, d) = (a + n, b + n);
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    mesh.tri_material = vec![0; mesh.triangles.len()];
    mesh
}

#[cfg(test)]
mod tests {

    #[test]
    fn triangle_count_matches_revolve_and_with_triangles_comes_near() {
        for kind in SampleKind::ALL {
            let (spec, bands, borders) = sample_spec(kind);
            let paint = band_painter(bands, borders);
            assert_eq!(
                triangle_count(&spec),
                revolve(&spec, &paint).triangles.len()
            );
            for target in [1_248usize, 87_599, 500_000] {
                let sized = with_triangles(&spec, target);
                let n = triangle_count(&sized);
                // Nearest `around` for the ring count: off by at most half a column.
                let column = 2 * (spec.profile.len() - 1) * sized.rings_per_span + 1;
                assert!(
                    n.abs_diff(target) <= column / 2 + 1,
                    "{kind:?} {target}: {n}"
                );
            }
        }
        let (mesh, _) = sample_with_triangles(SampleKind::Vase, 20_000);
        let spec = with_triangles(&sample_spec(SampleKind::Vase).0, 20_000);
        assert_eq!(mesh.triangles.len(), triangle_count(&spec));
    }

    #[test]
    fn sized_samples_change_only_what_they_are_asked_to() {
        let texture_of = |m: &Mesh| {
            m.materials[0]
                .texture
                .as_ref()
                .map(|t| (**t).clone())
                .unwrap()
        };
        let (plain, bands) = sample(SampleKind::Vase);
        let (same, same_bands) = sample_sized(SampleKind::Vase, SampleSize::default());
        assert_eq!(same.positions, plain.positions);
        assert_eq!(same.triangles, plain.triangles);
        assert_eq!(texture_of(&same).rgba, texture_of(&plain).rgba);
        assert_eq!(same_bands, bands);
        let (sized, _) = sample_sized(
            SampleKind::Vase,
            SampleSize {
                triangles: Some(20_000),
                texture: Some((256, 128)),
                grain: 0,
            },
        );
        let (refined, _) = sample_with_triangles(SampleKind::Vase, 20_000);
        assert_eq!(sized.positions, refined.positions);
        let t = texture_of(&sized);
        assert_eq!((t.width, t.height, t.rgba.len()), (256, 128, 256 * 128 * 4));
        // Grain: every texel within `amount` of the clean one, grey (the same offset on
        // each channel, unless clamped), the same on every call, and not all zero.
        let size = SampleSize {
            triangles: None,
            texture: Some((256, 128)),
            grain: 12,
        };
        let (grainy, _) = sample_sized(SampleKind::Vase, size);
        let g = texture_of(&grainy);
        assert_eq!(
            g.rgba,
            texture_of(&sample_sized(SampleKind::Vase, size).0).rgba
        );
        let mut moved = 0;
        for (a, b) in g.rgba.chunks_exact(4).zip(t.rgba.chunks_exact(4)) {
            let d: Vec<i16> = (0..3).map(|k| i16::from(a[k]) - i16::from(b[k])).collect();
            assert!(d.iter().all(|d| d.abs() <= 12), "{d:?}");
            assert!(d.iter().all(|&x| x == d[0]), "{d:?}");
            assert_eq!(a[3], b[3]);
            moved += usize::from(d[0] != 0);
        }
        assert!(moved > g.rgba.len() / 4 * 9 / 10, "{moved}");
    }
    use super::*;

    fn cylinder() -> Mesh {
        let spec = PotSpec {
            profile: vec![DVec2::new(0.0, 10.0), DVec2::new(20.0, 10.0)],
            around: 64,
            rings_per_span: 4,
            base: true,
            texture_size: (8, 8),
        };
        revolve(&spec, &|_, _| [200, 100, 50])
    }

    #[test]
    fn samples_have_their_bands_inside_the_pot_and_ink_only_there() {
        for kind in SampleKind::ALL {
            let (spec, bands, borders) = sample_spec(kind);
            let top = spec.profile.last().unwrap().x;
            let paint = band_painter(bands.clone(), borders.clone());
            for b in &bands {
                assert!(b.bottom > 0.0 && b.top < top, "{kind:?}");
                // Ink somewhere in the band's lowest and highest millimetre.
                for h in [b.bottom + 0.3, b.top - 0.3] {
                    let inked = (0..2000).any(|i| paint(i as f64 * 0.00314, h) == INK);
                    assert!(inked, "{kind:?} band {b:?} has no ink at {h}");
                }
            }
            // Outside bands and borders: plain clay.
            let plain = (0..200).map(|i| i as f64 * top / 200.0).filter(|h| {
                !bands.iter().any(|b| *h >= b.bottom && *h <= b.top)
                    && !borders.iter().any(|&(a, c)| *h >= a && *h <= c)
            });
            for h in plain {
                assert!((0..100).all(|i| paint(i as f64 * 0.0628, h) == CLAY));
            }
            assert_eq!(SampleKind::from_name(kind.name()), Some(kind));
        }
    }

    #[test]
    fn cylinder_area_converges_to_exact() {
        let m = cylinder();
        // Inscribed 64-gon: side area 2·n·r·sin(π/n)·H, base n/2·r²·sin(2π/n).
        let n = 64.0;
        let pi = std::f64::consts::PI;
        let side = 2.0 * n * 10.0 * (pi / n).sin() * 20.0;
        let base = 0.5 * n * 100.0 * (2.0 * pi / n).sin();
        assert!((m.area() - side - base).abs() < 1e-9 * (side + base));
    }

    #[test]
    fn outer_triangles_face_outward_and_base_down() {
        let m = cylinder();
        for t in 0..m.triangles.len() {
            let [a, b, c] = m.corners(t);
            let n = (b - a).cross(c - a);
            let centre = (a + b + c) / 3.0;
            if centre.truncate().length() > 5.0 && n.z.abs() < 1e-9 {
                assert!(n.truncate().dot(centre.truncate()) > 0.0, "triangle {t}");
            } else {
                assert!(n.z < 0.0, "base triangle {t} faces down");
            }
        }
    }

    #[test]
    fn noise_is_deterministic_and_has_the_asked_spread() {
        let m = cylinder();
        let a = add_noise(&m, 0.1, 7);
        let b = add_noise(&m, 0.1, 7);
        assert_eq!(a.positions, b.positions);
        let var: f64 = a
            .positions
            .iter()
            .zip(&m.positions)
            .map(|(p, q)| (*p - *q).length_squared())
            .sum::<f64>()
            / (3.0 * m.positions.len() as f64);
        assert!((var.sqrt() - 0.1).abs() < 0.01, "sigma {}", var.sqrt());
    }
}
