//! The triangle mesh every stage works on, with the attributes needed to colour it.
//!
//! Positions are in model units: input coordinates straight from the loader, or the aligned
//! frame (x along the seam direction `u`, y along `w = a × u`, z = height along the axis `a`)
//! once [`crate::analysis::axis::Frame::to_local`] has been applied. Splitting a triangle interpolates
//! every per-vertex attribute linearly, so a piece keeps the colours of its parent.

pub mod pots;
pub mod scanlook;
pub mod scene;
pub mod synth;

use glam::{DVec2, DVec3};
use std::sync::Arc;

/// An RGBA8 texture, row 0 at the top. Texture coordinates `(u, v)` address it with `(0, 0)`
/// at the top-left corner and `(1, 1)` at the bottom-right (glTF's convention; the OBJ loader
/// flips `v`). Coordinates outside 0..1 wrap (repeat).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// `width * height * 4` bytes, row-major, top row first.
    pub rgba: Vec<u8>,
    /// Where it came from (file name or "embedded"), for messages.
    pub source: String,
}

impl Texture {
    /// The texel at integer coordinates (wrapped), as 0..1 floats.
    pub fn texel(&self, x: i64, y: i64) -> [f32; 4] {
        let w = self.width as i64;
        let h = self.height as i64;
        let x = x.rem_euclid(w) as usize;
        let y = y.rem_euclid(h) as usize;
        let i = (y * self.width as usize + x) * 4;
        let p = &self.rgba[i..i + 4];
        [
            p[0] as f32 / 255.0,
            p[1] as f32 / 255.0,
            p[2] as f32 / 255.0,
            p[3] as f32 / 255.0,
        ]
    }

    /// Bilinear sample at texture coordinates `uv` (texel centres at half-integers), wrapping
    /// at the edges. The wrap is a compare-and-add in the common case (an index at most one
    /// period out of range); this sits in the inner loop of both rasterisers.
    #[inline]
    pub fn sample_bilinear(&self, uv: DVec2) -> [f32; 4] {
        self.bilinear::<4>(uv)
    }

    /// The red, green and blue channels of [`Texture::sample_bilinear`], bit for bit (for the
    /// side views, which ignore alpha).
    #[inline(always)]
    pub fn sample_bilinear_rgb(&self, uv: DVec2) -> [f32; 3] {
        let [r, g, b, _] = self.bilinear::<4>(uv);
        [r, g, b]
    }

    /// The red, green and blue channels of the bilinear sample at texel coordinates
    /// `(fx, fy) = (u·width − ½, v·height − ½)` (texel centres at integers): what
    /// [`Texture::sample_bilinear_rgb`] gives at `uv`, for a caller that has the texel
    /// coordinates already (the side views step them across a triangle).
    #[inline(always)]
    pub fn sample_texel_rgb(&self, fx: f64, fy: f64) -> [f32; 3] {
        let [r, g, b, _] = self.bilinear_texel::<4>(fx, fy);
        [r, g, b]
    }

    /// [`Texture::sample_texel_rgb`] at texel coordinates the caller knows to be interior,
    /// `0 ≤ fx < width − 1` and `0 ≤ fy < height − 1` (checked once for a whole triangle):
    /// the same bits, without the per-sample finiteness, range and wrap tests. `None` only
    /// when the texels are missing (pixel data shorter than its size). Coordinates outside
    /// the interior give a wrong colour, never a panic.
    #[inline(always)]
    pub fn sample_interior_rgb(&self, fx: f64, fy: f64) -> Option<[f32; 3]> {
        // 0 ≤ fx < w − 1 < 2³¹, so the truncating casts are ⌊·⌋ (as in the fast path of
        // `bilinear_texel`) and the i32 → f64 conversions are exact.
        let (x, y) = (fx as i32, fy as i32);
        let tx = (fx - f64::from(x)) as f32;
        let ty = (fy - f64::from(y)) as f32;
        let w4 = self.width as usize * 4;
        let i = y as usize * w4 + x as usize * 4;
        let top: &[u8; 8] = self.rgba.get(i..i + 8)?.try_into().ok()?;
        let bottom: &[u8; 8] = self.rgba.get(i + w4..i + w4 + 8)?.try_into().ok()?;
        let unit = |p: &[u8; 8], k: usize| -> [f32; 3] {
            std::array::from_fn(|c| UNIT[p[k + c] as usize])
        };
        let [r, g, b] = lerp_texels::<3>(
            unit(top, 0),
            unit(top, 4),
            unit(bottom, 0),
            unit(bottom, 4),
            tx,
            ty,
        );
        Some([r, g, b])
    }

    /// The bilinear sample at texel coordinates `(fx, fy) = (u·width − ½, v·height − ½)`:
    /// [`Texture::sample_bilinear`] at `uv`, for a caller that steps the texel coordinates
    /// across a triangle (the bake).
    #[inline(always)]
    pub fn sample_texel(&self, fx: f64, fy: f64) -> [f32; 4] {
        self.bilinear_texel::<4>(fx, fy)
    }

    /// The first `N ≤ 4` channels of the bilinear sample; every channel's arithmetic is the
    /// same whatever `N`, so fewer channels are a prefix of the four.
    #[inline(always)]
    fn bilinear<const N: usize>(&self, uv: DVec2) -> [f32; N] {
        let fx = uv.x * self.width as f64 - 0.5;
        let fy = uv.y * self.height as f64 - 0.5;
        self.bilinear_texel(fx, fy)
    }

    /// The luminance of the texture at texel coordinates `(fx, fy)` (as
    /// [`Texture::sample_texel_rgb`] takes them, wrapping at the edges) with weights `k`: the
    /// bilinear blend of the four texels' luminances `k₀·r + k₁·g + k₂·b` (their bytes, so
    /// in byte units, and never rounded). The same number in exact arithmetic as `255 ×` the
    /// weighted colour sample, and what a [`LumaPlane`] of the texture gives bit for bit.
    /// Non-finite coordinates or an empty texture give 0.
    #[inline(always)]
    pub fn sample_texel_luma(&self, fx: f64, fy: f64, k: [f32; 3]) -> f32 {
        luma_sample(self.width, self.height, fx, fy, |i| self.texel_luma(i, k))
    }

    /// [`Texture::sample_texel_luma`] at texel coordinates the caller knows to be interior
    /// (as for [`Texture::sample_interior_rgb`]): the same bits, without the tests. `None`
    /// only when the texels are missing.
    #[inline(always)]
    pub fn sample_interior_luma(&self, fx: f64, fy: f64, k: [f32; 3]) -> Option<f32> {
        interior_luma(self.width, fx, fy, |i| self.texel_luma(i, k))
    }

    /// Texel `i`'s (row-major) luminance `k₀·r + k₁·g + k₂·b` of its bytes, or None when the
    /// pixel data stops short of it.
    #[inline(always)]
    fn texel_luma(&self, i: usize, k: [f32; 3]) -> Option<f32> {
        let p = self.rgba.get(4 * i..4 * i + 3)?;
        Some(k[0] * f32::from(p[0]) + k[1] * f32::from(p[1]) + k[2] * f32::from(p[2]))
    }

    /// [`Texture::bilinear`] at texel coordinates `(fx, fy)`.
    #[inline(always)]
    fn bilinear_texel<const N: usize>(&self, fx: f64, fy: f64) -> [f32; N] {
        if !fx.is_finite() || !fy.is_finite() || self.width == 0 || self.height == 0 {
            return [0.0; N];
        }
        let lerp = lerp_texels::<N>;
        // Byte k → k / 255 (the correctly rounded f32 division, from a table), the four
        // channels side by side (a function forced inline: as a closure it stayed a call per
        // texel in the bake's inner loop).
        let unit = unit_channels::<N>;
        // Fast path, the same arithmetic: all four texels inside (0 ≤ fx < w − 1, likewise
        // fy), so ⌊fx⌋ is the truncating cast, there is no wrap and two row reads suffice.
        let (w, h) = (self.width as usize, self.height as usize);
        if fx >= 0.0 && fy >= 0.0 && fx < (w - 1) as f64 && fy < (h - 1) as f64 {
            // 0 ≤ fx < w − 1 < 2³², so the one-instruction signed cast truncates the same.
            let (x, y) = (fx as i64 as usize, fy as i64 as usize);
            let tx = (fx - x as f64) as f32;
            let ty = (fy - y as f64) as f32;
            let i = (y * w + x) * 4;
            if let (Some(r0), Some(r1)) = (
                self.rgba.get(i..i + 8),
                self.rgba.get(i + w * 4..i + w * 4 + 8),
            ) {
                let (a, b) = (unit(&r0[..4]), unit(&r0[4..]));
                return lerp(a, b, unit(&r1[..4]), unit(&r1[4..]), tx, ty);
            }
        }
        let ([a, b, c, d], tx, ty) = wrapped_corners(self.width, self.height, fx, fy);
        let texel =
            |i: usize| -> [f32; N] { self.rgba.get(4 * i..4 * i + 4).map_or([0.0; N], unit) };
        let (a, b, c, d) = (texel(a), texel(b), texel(c), texel(d));
        lerp(a, b, c, d, tx, ty)
    }
}

/// The indices (row-major) of the four texels of the bilinear sample at texel coordinates
/// `(fx, fy)` (finite) of a `width × height` texture (not empty), wrapped into it, in the
/// order top left, top right, bottom left, bottom right, and the fractions `(tx, ty)`
/// between them.
fn wrapped_corners(width: u32, height: u32, fx: f64, fy: f64) -> ([usize; 4], f32, f32) {
    // `rounding::floor` is `f64::floor` bit for bit, without the libm call.
    let x0 = crate::util::rounding::floor(fx);
    let y0 = crate::util::rounding::floor(fy);
    let tx = (fx - x0) as f32;
    let ty = (fy - y0) as f32;
    let wrap = |v: i64, n: i64| {
        if (0..n).contains(&v) {
            v
        } else if (-n..0).contains(&v) {
            v + n
        } else if (n..2 * n).contains(&v) {
            v - n
        } else {
            v.rem_euclid(n)
        }
    };
    let (w, h) = (i64::from(width), i64::from(height));
    let (x0, y0) = (x0 as i64, y0 as i64);
    let (xa, xb) = (wrap(x0, w) as usize, wrap(x0 + 1, w) as usize);
    let (ya, yb) = (wrap(y0, h) as usize, wrap(y0 + 1, h) as usize);
    let row = width as usize;
    let at = |x: usize, y: usize| y * row + x;
    ([at(xa, ya), at(xb, ya), at(xa, yb), at(xb, yb)], tx, ty)
}

/// The luminance sample at texel coordinates `(fx, fy)` of a `width × height` texture whose
/// texel `i` (row-major) has luminance `texel(i)` (None: missing, taken as 0): the bilinear
/// blend, wrapping at the edges; [`interior_luma`] when the four texels are inside. Non-finite
/// coordinates or an empty texture give 0.
#[inline(always)]
fn luma_sample(
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    texel: impl Fn(usize) -> Option<f32>,
) -> f32 {
    if !fx.is_finite() || !fy.is_finite() || width == 0 || height == 0 {
        return 0.0;
    }
    let (w, h) = (width as usize, height as usize);
    if fx >= 0.0
        && fy >= 0.0
        && fx < (w - 1) as f64
        && fy < (h - 1) as f64
        && let Some(y) = interior_luma(width, fx, fy, &texel)
    {
        return y;
    }
    let (corners, tx, ty) = wrapped_corners(width, height, fx, fy);
    let [a, b, c, d] = corners.map(|i| [texel(i).unwrap_or(0.0)]);
    lerp_texels::<1>(a, b, c, d, tx, ty)[0]
}

/// [`luma_sample`] at interior coordinates, `0 ≤ fx < width − 1` and `0 ≤ fy < height − 1`:
/// the same bits without the tests (so the truncating casts are ⌊·⌋ and the conversions
/// exact); None when a texel is missing.
#[inline(always)]
fn interior_luma(
    width: u32,
    fx: f64,
    fy: f64,
    texel: impl Fn(usize) -> Option<f32>,
) -> Option<f32> {
    let (x, y) = (fx as i32, fy as i32);
    let tx = (fx - f64::from(x)) as f32;
    let ty = (fy - f64::from(y)) as f32;
    let w = width as usize;
    let i = y as usize * w + x as usize;
    let [a, b, c, d] = [texel(i)?, texel(i + 1)?, texel(i + w)?, texel(i + w + 1)?];
    Some(lerp_texels::<1>([a], [b], [c], [d], tx, ty)[0])
}

/// The luminance of every texel of a texture with weights `k` (`k₀·r + k₁·g + k₂·b` of its
/// bytes, [`Texture::sample_texel_luma`]'s), kept so that a renderer sampling the texture
/// many times reads one float per texel instead of three bytes: [`LumaPlane::sample`] is
/// [`Texture::sample_texel_luma`] bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct LumaPlane {
    width: u32,
    height: u32,
    values: Vec<f32>,
}

impl LumaPlane {
    /// The plane of `texture` with weights `k` (rows in parallel). Texels missing from a
    /// short pixel buffer are 0, as the texture's own sampling takes them.
    pub fn of(texture: &Texture, k: [f32; 3]) -> LumaPlane {
        use rayon::prelude::*;
        let n = texture.width as usize * texture.height as usize;
        let mut values = vec![0.0f32; n];
        values
            .par_chunks_mut(1 << 14)
            .enumerate()
            .for_each(|(c, out)| {
                let start = c << 14;
                for (i, v) in out.iter_mut().enumerate() {
                    *v = texture.texel_luma(start + i, k).unwrap_or(0.0);
                }
            });
        LumaPlane {
            width: texture.width,
            height: texture.height,
            values,
        }
    }

    /// [`Texture::sample_texel_luma`] of the plane's texture and weights, bit for bit.
    #[inline(always)]
    pub fn sample(&self, fx: f64, fy: f64) -> f32 {
        luma_sample(self.width, self.height, fx, fy, |i| {
            self.values.get(i).copied()
        })
    }

    /// [`Texture::sample_interior_luma`] of the plane's texture and weights, bit for bit.
    #[inline(always)]
    pub fn sample_interior(&self, fx: f64, fy: f64) -> Option<f32> {
        interior_luma(self.width, fx, fy, |i| self.values.get(i).copied())
    }
}

/// The bilinear blend of texels `a b` (top row) and `c d` (bottom row) at fractions
/// `(tx, ty)`, channel by channel (a function forced inline: as a closure it stayed a call
/// per pixel in the bake's inner loop).
#[inline(always)]
fn lerp_texels<const N: usize>(
    a: [f32; N],
    b: [f32; N],
    c: [f32; N],
    d: [f32; N],
    tx: f32,
    ty: f32,
) -> [f32; N] {
    let mut out = [0.0f32; N];
    for k in 0..N {
        let top = a[k] + (b[k] - a[k]) * tx;
        let bottom = c[k] + (d[k] - c[k]) * tx;
        out[k] = top + (bottom - top) * ty;
    }
    out
}

/// The first `N` bytes of `p` as `UNIT[byte]`.
#[inline(always)]
fn unit_channels<const N: usize>(p: &[u8]) -> [f32; N] {
    std::array::from_fn(|k| UNIT[p[k] as usize])
}

/// `UNIT[k] = k / 255` as `f32` (the correctly rounded division, done at compile time): a
/// load instead of a conversion and a division per texel channel in the rasterisers.
static UNIT: [f32; 256] = {
    let mut t = [0.0f32; 256];
    let mut k = 0;
    while k < 256 {
        t[k] = k as f32 / 255.0;
        k += 1;
    }
    t
};

/// How one triangle is coloured, resolved once so a rasteriser can shade many pixels of it
/// cheaply (see [`Mesh::shade`]).
#[derive(Clone, Copy, Debug)]
pub enum Shade<'a> {
    /// Texture × base colour at the interpolated texture coordinates.
    Texture {
        /// The material's texture.
        texture: &'a Texture,
        /// The triangle's texture coordinates, one per corner.
        uv: [DVec2; 3],
        /// The material's base colour, RGBA 0..1 (multiplies the texture).
        base: [f32; 4],
    },
    /// Interpolated vertex colours.
    Vertex([[f32; 4]; 3]),
    /// One colour.
    Flat([f32; 4]),
}

impl Shade<'_> {
    /// The colour at barycentric coordinates `bary` (summing to 1).
    pub fn at(&self, bary: DVec3) -> [f32; 4] {
        match self {
            Shade::Texture { texture, uv, base } => {
                let c = texture.sample_bilinear(uv[0] * bary.x + uv[1] * bary.y + uv[2] * bary.z);
                [
                    c[0] * base[0],
                    c[1] * base[1],
                    c[2] * base[2],
                    c[3] * base[3],
                ]
            }
            Shade::Vertex([a, b, c]) => {
                let mut out = [0.0f32; 4];
                for n in 0..4 {
                    out[n] = a[n] * bary.x as f32 + b[n] * bary.y as f32 + c[n] * bary.z as f32;
                }
                out
            }
            Shade::Flat(c) => *c,
        }
    }

    /// The red, green and blue channels of [`Shade::at`], bit for bit.
    #[inline(always)]
    pub fn rgb_at(&self, bary: DVec3) -> [f32; 3] {
        match self {
            Shade::Texture { texture, uv, base } => {
                let c =
                    texture.sample_bilinear_rgb(uv[0] * bary.x + uv[1] * bary.y + uv[2] * bary.z);
                [c[0] * base[0], c[1] * base[1], c[2] * base[2]]
            }
            Shade::Vertex([a, b, c]) => std::array::from_fn(|n| {
                a[n] * bary.x as f32 + b[n] * bary.y as f32 + c[n] * bary.z as f32
            }),
            Shade::Flat(c) => [c[0], c[1], c[2]],
        }
    }
}

/// A surface material: a base colour, optionally multiplied by a texture.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The material's name in the model file.
    pub name: String,
    /// RGBA in 0..1 (display values, not linearised).
    pub base_color: [f32; 4],
    /// The texture the base colour multiplies, if any.
    pub texture: Option<Arc<Texture>>,
}

/// The material of a mesh that names none: a light grey.
pub static DEFAULT_MATERIAL: Material = Material {
    name: String::new(),
    base_color: [0.8, 0.8, 0.8, 1.0],
    texture: None,
};

impl Default for Material {
    fn default() -> Self {
        DEFAULT_MATERIAL.clone()
    }
}

/// An indexed triangle mesh with optional texture coordinates, vertex colours and materials.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions, model units.
    pub positions: Vec<DVec3>,
    /// Empty, or one per vertex (see [`Texture`] for the convention).
    pub uvs: Vec<DVec2>,
    /// Empty, or one RGBA (0..1) per vertex.
    pub colors: Vec<[f32; 4]>,
    /// Triangles, three indices into `positions` each.
    pub triangles: Vec<[u32; 3]>,
    /// Empty (every triangle uses material 0), or one material index per triangle.
    pub tri_material: Vec<u32>,
    /// Shared between a mesh and the pieces cut from it. May be empty (then a default grey).
    pub materials: Arc<Vec<Material>>,
}

impl Mesh {
    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Area of triangle `t` in squared model units.
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.corners(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total surface area, summed in f64.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| self.triangle_area(t))
            .sum()
    }

    /// The material of triangle `t` (a default grey if there is none).
    pub fn material(&self, t: usize) -> Material {
        let m = self.tri_material.get(t).copied().unwrap_or(0) as usize;
        self.materials.get(m).cloned().unwrap_or_default()
    }

    /// Does any material carry a texture?
    pub fn has_texture(&self) -> bool {
        !self.uvs.is_empty() && self.materials.iter().any(|m| m.texture.is_some())
    }

    /// How triangle `t` is coloured: texture × base colour when its material has a texture
    /// and the mesh has texture coordinates, else the vertex colours, else the base colour.
    /// `None` for a triangle index or corner out of range.
    pub fn shade(&self, t: usize) -> Option<Shade<'_>> {
        let m = self.tri_material.get(t).copied().unwrap_or(0) as usize;
        let mat = self.materials.get(m).unwrap_or(&DEFAULT_MATERIAL);
        let corners = self.triangles.get(t)?.map(|v| v as usize);
        if let (Some(texture), false) = (mat.texture.as_deref(), self.uvs.is_empty()) {
            let uv = [
                *self.uvs.get(corners[0])?,
                *self.uvs.get(corners[1])?,
                *self.uvs.get(corners[2])?,
            ];
            return Some(Shade::Texture {
                texture,
                uv,
                base: mat.base_color,
            });
        }
        if !self.colors.is_empty() {
            return Some(Shade::Vertex([
                *self.colors.get(corners[0])?,
                *self.colors.get(corners[1])?,
                *self.colors.get(corners[2])?,
            ]));
        }
        Some(Shade::Flat(mat.base_color))
    }

    /// The surface colour of triangle `t` at barycentric coordinates `bary` (summing to 1),
    /// as [`Mesh::shade`] says; transparent black for a triangle out of range.
    pub fn color_at(&self, t: usize, bary: DVec3) -> [f32; 4] {
        self.shade(t).map_or([0.0; 4], |s| s.at(bary))
    }

    /// Axis-aligned bounding box `(min, max)`, or `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// A copy with every position mapped by `f` (attributes and topology unchanged).
    pub fn map_positions(&self, f: impl Fn(DVec3) -> DVec3) -> Mesh {
        Mesh {
            positions: self.positions.iter().map(|p| f(*p)).collect(),
            ..self.clone()
        }
    }

    /// A mesh with the same vertices and attributes but only the triangles `keep` says.
    /// Unused vertices are dropped and indices remapped.
    pub fn filter_triangles(&self, keep: impl Fn(usize) -> bool) -> Mesh {
        let mut remap = vec![u32::MAX; self.positions.len()];
        let mut out = Mesh {
            materials: self.materials.clone(),
            ..Mesh::default()
        };
        for t in 0..self.triangles.len() {
            if !keep(t) {
                continue;
            }
            let tri = self.triangles[t].map(|v| {
                let v = v as usize;
                if remap[v] == u32::MAX {
                    remap[v] = out.positions.len() as u32;
                    out.positions.push(self.positions[v]);
                    if !self.uvs.is_empty() {
                        out.uvs.push(self.uvs[v]);
                    }
                    if !self.colors.is_empty() {
                        out.colors.push(self.colors[v]);
                    }
                }
                remap[v]
            });
            out.triangles.push(tri);
            if !self.tri_material.is_empty() {
                out.tri_material.push(self.tri_material[t]);
            }
        }
        out
    }

    /// The meshes joined into one: vertices and triangles concatenated, materials listed one
    /// after the other (triangle material indices offset accordingly). Texture coordinates and
    /// colours are kept only when every part has them.
    pub fn join(parts: &[&Mesh]) -> Mesh {
        let mut materials: Vec<Material> = Vec::new();
        let mut out = Mesh::default();
        let all_uv = parts.iter().all(|m| m.uvs.len() == m.positions.len());
        let all_col = parts.iter().all(|m| m.colors.len() == m.positions.len());
        for m in parts {
            let base = out.positions.len() as u32;
            let mat_base = materials.len() as u32;
            if m.materials.is_empty() {
                materials.push(Material::default());
            } else {
                materials.extend(m.materials.iter().cloned());
            }
            out.positions.extend_from_slice(&m.positions);
            if all_uv {
                out.uvs.extend_from_slice(&m.uvs);
            }
            if all_col {
                out.colors.extend_from_slice(&m.colors);
            }
            out.triangles
                .extend(m.triangles.iter().map(|t| t.map(|v| v + base)));
            out.tri_material.extend(
                (0..m.triangles.len())
                    .map(|t| mat_base + m.tri_material.get(t).copied().unwrap_or(0)),
            );
        }
        out.materials = Arc::new(materials);
        out
    }

    /// Appends vertex `v` of `src` interpolated with weight `t` toward vertex `w`
    /// (`t = 0` gives `v`), returning its new index. Used by the splitting stages.
    pub fn push_lerp(&mut self, src: &Mesh, v: usize, w: usize, t: f64) -> u32 {
        let i = self.positions.len() as u32;
        self.positions
            .push(src.positions[v].lerp(src.positions[w], t));
        if !src.uvs.is_empty() {
            self.uvs.push(src.uvs[v].lerp(src.uvs[w], t));
        }
        if !src.colors.is_empty() {
            let (a, b) = (src.colors[v], src.colors[w]);
            let tf = t as f32;
            self.colors.push([
                a[0] + (b[0] - a[0]) * tf,
                a[1] + (b[1] - a[1]) * tf,
                a[2] + (b[2] - a[2]) * tf,
                a[3] + (b[3] - a[3]) * tf,
            ]);
        }
        i
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Texture {
        // 2×2: black, white / white, black
        let mut rgba = Vec::new();
        for v in [0u8, 255, 255, 0] {
            rgba.extend_from_slice(&[v, v, v, 255]);
        }
        Texture {
            width: 2,
            height: 2,
            rgba,
            source: "test".into(),
        }
    }

    #[test]
    fn byte_table_is_the_division() {
        for k in 0..=255u8 {
            let q = std::hint::black_box(k) as f32 / std::hint::black_box(255.0f32);
            assert_eq!(UNIT[k as usize].to_bits(), q.to_bits(), "{k}");
        }
    }

    #[test]
    fn bilinear_hits_texel_centres_and_blends_between() {
        let t = checker();
        assert_eq!(t.sample_bilinear(DVec2::new(0.25, 0.25))[0], 0.0);
        assert_eq!(t.sample_bilinear(DVec2::new(0.75, 0.25))[0], 1.0);
        let mid = t.sample_bilinear(DVec2::new(0.5, 0.25))[0];
        assert!((mid - 0.5).abs() < 1e-6);
    }

    /// The textbook bilinear sample with `rem_euclid` wrapping, to check the fast path.
    fn reference_bilinear(t: &Texture, uv: DVec2) -> [f32; 4] {
        let fx = uv.x * t.width as f64 - 0.5;
        let fy = uv.y * t.height as f64 - 0.5;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = ((fx - x0) as f32, (fy - y0) as f32);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (a, b) = (t.texel(x0, y0), t.texel(x0 + 1, y0));
        let (c, d) = (t.texel(x0, y0 + 1), t.texel(x0 + 1, y0 + 1));
        let mut out = [0.0f32; 4];
        for k in 0..4 {
            let top = a[k] + (b[k] - a[k]) * tx;
            let bottom = c[k] + (d[k] - c[k]) * tx;
            out[k] = top + (bottom - top) * ty;
        }
        out
    }

    #[test]
    fn fast_wrapping_is_the_textbook_bilinear_bit_for_bit() {
        let rgba: Vec<u8> = (0..15u8)
            .flat_map(|k| [k * 17, 255 - k * 13, k * k, 200])
            .collect();
        let t = Texture {
            width: 5,
            height: 3,
            rgba,
            source: "test".into(),
        };
        for i in -40..80 {
            for j in -30..50 {
                let uv = DVec2::new(i as f64 * 0.037 + 0.001, j as f64 * 0.051 - 0.002);
                assert_eq!(t.sample_bilinear(uv), reference_bilinear(&t, uv), "{uv}");
            }
        }
        let far = DVec2::new(-123.4, 987.6);
        assert_eq!(t.sample_bilinear(far), reference_bilinear(&t, far));
        assert_eq!(t.sample_bilinear(DVec2::new(f64::NAN, 0.5)), [0.0; 4]);
    }

    /// A `w × h` texture whose byte `k` is `k·mul mod m`.
    fn patterned(w: u32, h: u32, mul: u32, m: u32) -> Texture {
        Texture {
            width: w,
            height: h,
            rgba: (0..w * h * 4).map(|k| (k * mul % m) as u8).collect(),
            source: "test".into(),
        }
    }

    /// The interior sampler is the general one bit for bit wherever its precondition holds
    /// (`0 ≤ fx < w − 1`, `0 ≤ fy < h − 1`), texel centres and the last interior
    /// coordinates included, and says `None` for pixel data shorter than its size.
    #[test]
    fn interior_sampling_is_the_general_sample_bit_for_bit() {
        let (w, h) = (7u32, 5u32);
        let t = patterned(w, h, 37, 251);
        let below = |n: u32| f64::from(n - 1).next_down();
        let mut n = 0;
        for i in 0..=120 {
            for j in 0..=80 {
                let (fx, fy) = (i as f64 * 0.05, j as f64 * 0.05);
                for (fx, fy) in [(fx, fy), (fx.min(below(w)), fy.min(below(h)))] {
                    if fx < f64::from(w - 1) && fy < f64::from(h - 1) {
                        let got = t.sample_interior_rgb(fx, fy).map(|c| c.map(f32::to_bits));
                        let want = t.sample_texel_rgb(fx, fy).map(f32::to_bits);
                        assert_eq!(got, Some(want), "({fx}, {fy})");
                        let k = [0.2, 0.7, 0.1];
                        let got = t.sample_interior_luma(fx, fy, k).map(f32::to_bits);
                        let want = t.sample_texel_luma(fx, fy, k).to_bits();
                        assert_eq!(got, Some(want), "luminance at ({fx}, {fy})");
                        n += 1;
                    }
                }
            }
        }
        assert!(n > 8000);
        let short = Texture {
            rgba: t.rgba[..40].to_vec(),
            ..t.clone()
        };
        assert_eq!(short.sample_interior_rgb(3.5, 2.5), None);
        assert_eq!(short.sample_interior_luma(3.5, 2.5, [1.0; 3]), None);
    }

    /// A luminance plane is the texture's luminance sampling bit for bit: at interior and
    /// wrapped coordinates, from a short pixel buffer (missing texels 0) and when empty.
    #[test]
    fn luminance_plane_samples_the_texture_bit_for_bit() {
        let (w, h) = (9u32, 5u32);
        let full = patterned(w, h, 97, 256);
        let short = Texture {
            rgba: full.rgba[..70].to_vec(),
            ..full.clone()
        };
        let l = crate::util::luma::REC709_F32;
        let k = [l[0], l[1] * 0.8, l[2] * 0.5];
        for t in [&full, &short] {
            let plane = LumaPlane::of(t, k);
            let mut n = 0;
            for i in -40..=140 {
                for j in -25..=80 {
                    let (fx, fy) = (i as f64 * 0.0913, j as f64 * 0.0887);
                    let want = t.sample_texel_luma(fx, fy, k);
                    assert_eq!(
                        plane.sample(fx, fy).to_bits(),
                        want.to_bits(),
                        "({fx}, {fy})"
                    );
                    if fx >= 0.0 && fy >= 0.0 && fx < f64::from(w - 1) && fy < f64::from(h - 1) {
                        // (The plane has every texel, a missing one as 0: its interior
                        // sample is the texture's full one even where the texture's own
                        // interior sample finds texels missing.)
                        let got = plane.sample_interior(fx, fy).map(f32::to_bits);
                        assert_eq!(got, Some(want.to_bits()), "interior ({fx}, {fy})");
                        n += 1;
                    }
                }
            }
            assert!(n > 3000);
            assert_eq!(plane.sample(f64::INFINITY, 0.5), 0.0);
        }
        let empty = Texture {
            width: 0,
            height: 0,
            rgba: Vec::new(),
            source: "test".into(),
        };
        assert_eq!(LumaPlane::of(&empty, k).sample(0.5, 0.5), 0.0);
    }

    /// The luminance sample is 255 × the weighted colour sample (the same blend, of the bytes
    /// instead of the bytes ÷ 255), wrapping included, to f32 rounding; bad input gives 0.
    #[test]
    fn luminance_sample_is_the_weighted_colour_sample() {
        let t = patterned(6, 4, 53, 256);
        let k = crate::util::luma::REC709_F32;
        for i in -30..=90 {
            for j in -20..=60 {
                let (fx, fy) = (i as f64 * 0.0937, j as f64 * 0.0911);
                let c = t.sample_texel_rgb(fx, fy);
                let want = 255.0 * (k[0] * c[0] + k[1] * c[1] + k[2] * c[2]);
                let got = t.sample_texel_luma(fx, fy, k);
                assert!((got - want).abs() < 1e-3, "({fx}, {fy}): {got} vs {want}");
            }
        }
        // A texel centre is the texel's own luminance, exactly: 0.2·10 + 0.5·20 + 0.25·40.
        let one = Texture {
            width: 2,
            height: 2,
            rgba: [10, 20, 40, 255].repeat(4),
            source: "test".into(),
        };
        assert_eq!(one.sample_texel_luma(0.0, 0.0, [0.2, 0.5, 0.25]), 22.0);
        assert_eq!(one.sample_texel_luma(-3.0, 7.0, [0.2, 0.5, 0.25]), 22.0);
        assert_eq!(t.sample_texel_luma(f64::NAN, 1.0, k), 0.0);
        let empty = Texture {
            width: 0,
            height: 0,
            rgba: Vec::new(),
            source: "test".into(),
        };
        assert_eq!(empty.sample_texel_luma(0.5, 0.5, k), 0.0);
    }

    #[test]
    fn shade_picks_texture_then_vertex_colours_then_base() {
        let t = checker();
        let mut m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            uvs: vec![
                DVec2::new(0.25, 0.25),
                DVec2::new(0.75, 0.25),
                DVec2::new(0.25, 0.75),
            ],
            colors: vec![[1.0, 0.0, 0.0, 1.0]; 3],
            triangles: vec![[0, 1, 2]],
            materials: Arc::new(vec![Material {
                name: "m".into(),
                base_color: [1.0, 0.5, 1.0, 1.0],
                texture: Some(Arc::new(t)),
            }]),
            ..Mesh::default()
        };
        let corner = DVec3::new(0.0, 1.0, 0.0);
        assert_eq!(m.color_at(0, corner), [1.0, 0.5, 1.0, 1.0]);
        m.uvs.clear();
        assert_eq!(m.color_at(0, corner), [1.0, 0.0, 0.0, 1.0]);
        m.colors.clear();
        assert_eq!(m.color_at(0, corner), [1.0, 0.5, 1.0, 1.0]);
        assert_eq!(m.color_at(5, corner), [0.0; 4]);
        m.materials = Arc::new(Vec::new());
        assert_eq!(m.color_at(0, corner), DEFAULT_MATERIAL.base_color);
    }

    #[test]
    fn filter_keeps_attributes_and_remaps() {
        let m = Mesh {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            colors: vec![[0.0; 4], [1.0; 4], [0.5; 4], [0.25; 4]],
            triangles: vec![[0, 1, 2], [1, 3, 2]],
            ..Mesh::default()
        };
        let f = m.filter_triangles(|t| t == 1);
        assert_eq!(f.triangles, vec![[0, 1, 2]]);
        assert_eq!(f.positions, vec![DVec3::X, DVec3::Z, DVec3::Y]);
        assert_eq!(f.colors[1], [0.25; 4]);
        assert!((m.area() - (0.5 + 0.5 * 3f64.sqrt())).abs() < 1e-12);
    }
}
