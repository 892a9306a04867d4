//! How the bake colours a covered pixel: a triangle's paint (texture × base colour, one
//! colour, or vertex colours) resolved once, and the per-row colour sources its pixel loops
//! read.

use super::{Ctx, Edge};
use crate::mesh::{Shade, Texture};
use crate::raster::paint::TexelMap;
use crate::util::rounding::unit_to_bytes as to_bytes;
use glam::DVec2;
use glam::DVec3;

/// The colour of a covered pixel, column `col` at offset `kx` from [`Resolved::origin`]
/// (None: leave it). Methods forced inline, so each paint gets its own pixel loop.
pub(super) trait Colour {
    fn at(&self, col: usize, kx: f64) -> Option<[u8; 4]>;
}

/// Texture × base colour at texel coordinates `fx.0 + fx.1·kx`, `fy` likewise (a row of
/// [`Paint::Texture`]'s map, [`TexelMap::row`]).
pub(super) struct Texels<'t> {
    pub(super) texture: &'t Texture,
    pub(super) fx: (f64, f64),
    pub(super) fy: (f64, f64),
    pub(super) base: [f32; 4],
}

impl Colour for Texels<'_> {
    #[inline(always)]
    fn at(&self, _: usize, kx: f64) -> Option<[u8; 4]> {
        let (b, c) = (
            self.base,
            self.texture
                .sample_texel(self.fx.0 + self.fx.1 * kx, self.fy.0 + self.fy.1 * kx),
        );
        Some(to_bytes([
            c[0] * b[0],
            c[1] * b[1],
            c[2] * b[2],
            c[3] * b[3],
        ]))
    }
}

/// One colour.
pub(super) struct Solid(pub(super) [u8; 4]);

impl Colour for Solid {
    #[inline(always)]
    fn at(&self, _: usize, _: f64) -> Option<[u8; 4]> {
        Some(self.0)
    }
}

/// [`Shade::at`] the normalised edge weights of the row with edge row terms `terms`.
pub(super) struct Weights<'c, 'a> {
    pub(super) ctx: &'c Ctx<'a>,
    pub(super) edges: &'c [Edge; 3],
    pub(super) terms: [f64; 3],
    pub(super) shade: &'c Shade<'a>,
}

impl Colour for Weights<'_, '_> {
    #[inline(always)]
    fn at(&self, col: usize, _: f64) -> Option<[u8; 4]> {
        let x = self.ctx.x(col);
        let w = [0, 1, 2].map(|k| self.edges[k].weight(self.terms[k], x));
        let [Some(w0), Some(w1), Some(w2)] = w else {
            return None;
        };
        let sum = w0 + w1 + w2;
        if sum.is_nan() || sum <= 0.0 {
            return None;
        }
        Some(to_bytes(self.shade.at(DVec3::new(w0, w1, w2) / sum)))
    }
}

/// A triangle's colouring and clipping, resolved once.
pub(super) struct Resolved<'a> {
    /// Surely inside the outline ([`triangle_within`]): no per-pixel test.
    pub(super) within: bool,
    pub(super) paint: Paint<'a>,
    /// The pixel `(col, row)` the texel coordinates are measured from.
    pub(super) origin: (f64, f64),
}

/// How a triangle's covered pixels get their colour.
pub(super) enum Paint<'a> {
    /// Texture × base colour, the texel coordinates affine in the pixel offset `(kx, ky)`
    /// from [`Resolved::origin`] ([`texture_paint`]).
    Texture {
        texture: &'a Texture,
        map: TexelMap,
        base: [f32; 4],
    },
    /// One colour, as bytes.
    Solid([u8; 4]),
    /// Vertex colours: [`Shade::at`] the edge weights normalised, as the edge tests give them.
    Weights(Shade<'a>),
}

/// The texture paint of the triangle `verts` (corners `a, b, c`) with texture coordinates
/// `uv`, its texel coordinates measured from the pixel centre `p0`.
///
/// In the plane, `uv(p) = uv_a + λ_b(p)·(uv_b − uv_a) + λ_c(p)·(uv_c − uv_a)` with the
/// barycentrics `λ_b = (p − a)×(c − a) / D`, `λ_c = (b − a)×(p − a) / D`,
/// `D = (b − a)×(c − a)`: affine in `p`, with gradients `∇λ_b = ((c − a).y, −(c − a).x)/D`
/// and `∇λ_c = (−(b − a).y, (b − a).x)/D`. A column step moves `p` by `(px, 0)`, a row step
/// by `(0, −px)`. The texel coordinate `u·width − ½` is then `x[0]` at `p0`, plus `x[1]`
/// per column and `x[2]` per row of the [`TexelMap`] (likewise `y` with `v·height`). Stepping these replaces
/// the per-pixel barycentric division and uv interpolation; the values agree with them to
/// rounding (about 10⁻¹³ texel).
pub(super) fn texture_paint<'a>(
    verts: [DVec2; 3],
    texture: &'a Texture,
    uv: [DVec2; 3],
    base: [f32; 4],
    ctx: &Ctx,
    p0: DVec2,
) -> Paint<'a> {
    let [a, b, c] = verts;
    let (ab, ac, ap) = (b - a, c - a, p0 - a);
    let inv_d = 1.0 / ab.perp_dot(ac);
    let (lb, lc) = (ap.perp_dot(ac) * inv_d, ab.perp_dot(ap) * inv_d);
    let (gb, gc) = (
        DVec2::new(ac.y, -ac.x) * inv_d,
        DVec2::new(-ab.y, ab.x) * inv_d,
    );
    let px = ctx.px_size;
    Paint::Texture {
        texture,
        map: TexelMap::of_barycentrics(
            uv[0],
            (uv[1] - uv[0], uv[2] - uv[0]),
            ([lb, gb.x, gb.y], [lc, gc.x, gc.y]),
            [px, -px],
            (texture.width, texture.height),
        ),
        base,
    }
}
