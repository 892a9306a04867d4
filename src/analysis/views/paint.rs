//! How the side views colour a covered pixel: the paint of a triangle (texture, vertex
//! colours or none) resolved once per triangle and strip, and the luminance in byte units the
//! gradient curve reads.

use super::TriSetup;
use crate::mesh::{LumaPlane, Shade, Texture};
use crate::raster::paint::TexelMap;
use glam::DVec3;

/// How a triangle's pixels get their colour, resolved once per triangle and strip.
#[derive(Clone, Copy, Debug)]
pub(super) enum Paint<'a> {
    /// Texture × base colour, the texel coordinates affine in the pixel offset like the
    /// barycentrics.
    Texture {
        texture: &'a Texture,
        map: TexelMap,
        base: [f32; 3],
        /// The luminance weights times the base colour clamped to `0..=1`, for
        /// [`Texture::sample_texel_luma`] ([`luma_of_unit`] of texture × base, the texture's
        /// bytes standing for `byte / 255`).
        luma_k: [f32; 3],
        /// The texture's luminance with those weights, when it was worth keeping
        /// ([`Scene::new`]): [`Paint::luma`] reads it instead of the texels, same bits.
        plane: Option<&'a LumaPlane>,
        /// Every pixel of the bounding box samples interior texels ([`texel_interior`]), so
        /// [`Texture::sample_interior_rgb`] gives the sample.
        interior: bool,
    },
    /// Vertex colours or one colour: [`Shade::rgb_at`] the barycentrics clamped to the
    /// triangle.
    Bary(Shade<'a>),
    /// No colour (a triangle [`Mesh::shade`] cannot colour): black.
    Black,
}

impl<'a> Paint<'a> {
    /// The paint of a triangle with setup `s` and shade `shade`. The texture coordinates at a
    /// pixel are `uv_c + w_a·(uv_a − uv_c) + w_b·(uv_b − uv_c)`, so they inherit the
    /// barycentrics' affine form. (At a centre inside only by the rasteriser's slack this
    /// extrapolates by at most `INSIDE_SLACK` of the triangle's texture extent.)
    pub(super) fn of(shade: Option<Shade<'a>>, s: &TriSetup, plane: Option<&'a LumaPlane>) -> Self {
        match shade {
            Some(Shade::Texture { texture, uv, base }) => {
                let map = TexelMap::of_barycentrics(
                    uv[2],
                    (uv[0] - uv[2], uv[1] - uv[2]),
                    ([s.ca, s.xa, s.ya], [s.cb, s.xb, s.yb]),
                    [1.0, 1.0],
                    (texture.width, texture.height),
                );
                let (kx, ky) = (s.kx_last as f64, (s.y1 - s.y0) as f64);
                Paint::Texture {
                    texture,
                    map,
                    base: [base[0], base[1], base[2]],
                    luma_k: luma_weights(base),
                    plane,
                    interior: texel_interior(map.x, kx, ky, texture.width)
                        && texel_interior(map.y, kx, ky, texture.height),
                }
            }
            Some(other) => Paint::Bary(other),
            None => Paint::Black,
        }
    }

    /// The colour (red, green, blue in 0..1) at pixel offset `(kx, ky)` of triangle `s`.
    #[inline(always)]
    pub(super) fn rgb(&self, s: &TriSetup, kx: f64, ky: f64) -> [f32; 3] {
        match self {
            Paint::Texture {
                texture,
                map,
                base,
                interior,
                ..
            } => {
                let (tx, ty) = map.at(kx, ky);
                let c = match interior.then(|| texture.sample_interior_rgb(tx, ty)) {
                    Some(Some(c)) => c,
                    _ => texture.sample_texel_rgb(tx, ty),
                };
                [c[0] * base[0], c[1] * base[1], c[2] * base[2]]
            }
            Paint::Bary(shade) => {
                let (wa, wb) = s.bary(kx, ky);
                let (wa, wb) = (wa.max(0.0), wb.max(0.0));
                let wc = (1.0 - wa - wb).max(0.0);
                let sum = wa + wb + wc;
                shade.rgb_at(DVec3::new(wa, wb, wc) / sum)
            }
            Paint::Black => [0.0; 3],
        }
    }

    /// The luminance at pixel offset `(kx, ky)` of triangle `s`, in byte units: for a texture,
    /// [`Texture::sample_texel_luma`] at the texel coordinates [`Paint::rgb`] samples;
    /// otherwise [`luma_of_unit`] of [`Paint::rgb`].
    #[inline(always)]
    pub(super) fn luma(&self, s: &TriSetup, kx: f64, ky: f64) -> f32 {
        match self {
            Paint::Texture {
                texture,
                map,
                luma_k,
                plane,
                interior,
                ..
            } => {
                let (tx, ty) = map.at(kx, ky);
                match (plane, *interior) {
                    (Some(p), true) => p
                        .sample_interior(tx, ty)
                        .unwrap_or_else(|| p.sample(tx, ty)),
                    (Some(p), false) => p.sample(tx, ty),
                    (None, true) => texture
                        .sample_interior_luma(tx, ty, *luma_k)
                        .unwrap_or_else(|| texture.sample_texel_luma(tx, ty, *luma_k)),
                    (None, false) => texture.sample_texel_luma(tx, ty, *luma_k),
                }
            }
            other => luma_of_unit(other.rgb(s, kx, ky)),
        }
    }
}

/// The Rec. 709 luminance weights of red, green and blue ([`crate::analysis::curve`]).
pub(super) const LUMA: [f32; 3] = crate::util::luma::REC709_F32;

/// The luminance weights of a texture under base colour `base` (clamped to `0..=1`): the
/// texture's bytes stand for `byte / 255`, so these give [`luma_of_unit`] of texture × base.
pub(super) fn luma_weights(base: [f32; 4]) -> [f32; 3] {
    std::array::from_fn(|c| LUMA[c] * unit(base[c]))
}

/// `v` clamped to `0..=1`, NaN taken as 0.
#[inline(always)]
pub(super) fn unit(v: f32) -> f32 {
    // `max` returns the other argument for a NaN (`clamp` would keep it).
    #[allow(clippy::manual_clamp)]
    v.max(0.0).min(1.0)
}

/// The luminance `Y = 0.2126 R + 0.7152 G + 0.0722 B` of a colour in `0..1` (each channel
/// clamped to `0..=1` first, NaN taken as 0), in byte units (`0..=255`): the colour before
/// it is rounded to bytes, so the gradient curve sees no 8-bit steps.
#[inline(always)]
pub(crate) fn luma_of_unit(c: [f32; 3]) -> f32 {
    (LUMA[0] * 255.0) * unit(c[0]) + (LUMA[1] * 255.0) * unit(c[1]) + (LUMA[2] * 255.0) * unit(c[2])
}

/// Whether the texel coordinate `f(kx, ky) = (f[0] + f[2]·ky) + f[1]·kx` (one of a
/// [`TexelMap`]'s), as [`Paint::rgb`] computes it, lies in `[0, n − 1)` at every pixel offset of the box `[0, kx] × [0, ky]`
/// (then the bilinear sample needs no range or wrap test; `n` is at most 2³¹, so the texel
/// indices fit an `i32`). The real affine function has its
/// extremes at the box's corners, and every computed value (corners included) is within a
/// few roundings, `2⁻⁵¹·S` with `S = |f[0]| + |f[2]|·ky + |f[1]|·kx`, of the real one; the
/// corners are checked with a margin of `2⁻⁴⁹·S` and a tenth of a millionth of a texel. NaN
/// or infinite coefficients give `false`.
pub(super) fn texel_interior(f: [f64; 3], kx: f64, ky: f64, n: u32) -> bool {
    let margin = (f[0].abs() + f[2].abs() * ky + f[1].abs() * kx) * f64::powi(2.0, -49) + 1e-7;
    let row0 = [f[0], f[0] + f[1] * kx];
    let row1 = [f[0] + f[2] * ky, (f[0] + f[2] * ky) + f[1] * kx];
    let [a, b, c, d] = [row0[0], row0[1], row1[0], row1[1]];
    let (lo, hi) = (a.min(b).min(c).min(d), a.max(b).max(c).max(d));
    (2..=1 << 31).contains(&n) && lo - margin >= 0.0 && hi + margin < f64::from(n - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::views::tests::uniform;

    /// [`texel_interior`] says yes only when every pixel offset of the box gives a texel
    /// coordinate in `[0, n − 1)` as [`Paint::rgb`] computes it (checked at every offset), on
    /// random affine maps near the texture's edges, and it says yes for most maps well inside.
    #[test]
    fn texel_interior_holds_at_every_pixel_of_the_box() {
        let mut rnd = uniform(0x1234_5678_9abc_def1);
        let n = 64u32;
        let (mut yes, mut inside_all) = (0, 0);
        for case in 0..20_000 {
            let (kx, ky) = ((rnd() * 12.0) as u32 as f64, (rnd() * 12.0) as u32 as f64);
            let scale = [1e-9, 0.01, 0.5, 3.0][case % 4];
            let f = [
                rnd() * 66.0 - 1.0,
                (rnd() - 0.5) * scale,
                (rnd() - 0.5) * scale,
            ];
            let all = (0..=kx as u32).all(|i| {
                (0..=ky as u32).all(|j| {
                    let v = (f[0] + f[2] * j as f64) + f[1] * i as f64;
                    (0.0..f64::from(n - 1)).contains(&v)
                })
            });
            let claim = texel_interior(f, kx, ky, n);
            assert!(!claim || all, "case {case}: {f:?} over {kx} x {ky}");
            yes += usize::from(claim);
            inside_all += usize::from(all);
        }
        assert!(yes * 100 > inside_all * 95, "{yes} of {inside_all}");
        assert!(!texel_interior([f64::NAN, 0.0, 0.0], 1.0, 1.0, n));
        assert!(!texel_interior([1.0, f64::INFINITY, 0.0], 0.0, 1.0, n));
        assert!(!texel_interior([0.5, 0.0, 0.0], 0.0, 0.0, 1));
    }
}
