//! What the two rasterisers (the side views of [`crate::analysis::views`] and the bake of
//! [`crate::raster::bake`]) share: which pixels' centres a span covers, and the texel
//! coordinates of a textured triangle stepped across its pixels.
//!
//! Each keeps its own `Paint` enum: the side views read a luminance (from a texture, clamped
//! barycentrics, or black), the bake writes bytes (from a texture, one colour, or the edge
//! weights), and each variant holds what its sampler needs. Their textured variants hold one
//! [`TexelMap`].

use crate::util::rounding::{ceil, floor};
use glam::DVec2;

/// The pixels `k` in `0..n` whose centre `k + ½` lies in `[lo, hi]` (pixel units) within
/// `slack` pixels: `⌈lo − ½ − slack⌉ ≤ k ≤ ⌊hi − ½ + slack⌋`, clamped; `None` when none is
/// left (also for NaN bounds: every comparison is false). Each rasteriser passes its own
/// slack (the side views 10⁻⁷, the bake 10⁻⁶).
#[inline]
pub(crate) fn centre_range(lo: f64, hi: f64, n: usize, slack: f64) -> Option<(usize, usize)> {
    let first = ceil(lo - 0.5 - slack);
    let last = floor(hi - 0.5 + slack);
    let max = n as f64 - 1.0;
    if n == 0 || !(last >= 0.0 && first <= max && first <= last) {
        return None;
    }
    Some((first.max(0.0) as usize, last.min(max) as usize))
}

/// The texel coordinates (`u·width − ½`, `v·height − ½`) of a triangle's pixels, affine in the
/// pixel offset `(kx, ky)` from the pixel it is measured from: `x(kx, ky) = (x[0] + x[2]·ky) +
/// x[1]·kx`, `y` likewise. Every sampler evaluates it in that order ([`TexelMap::at`],
/// [`TexelMap::row`]), so all get the same bits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TexelMap {
    pub(crate) x: [f64; 3],
    pub(crate) y: [f64; 3],
}

impl TexelMap {
    /// The map of the texture coordinates `uv0 + λ₁·d₁ + λ₂·d₂` over a `width × height` texture,
    /// for barycentric weights `λ₁`, `λ₂` affine in the pixel offset: `l1 = [λ₁ at the origin,
    /// its gradient's x, its gradient's y]` (likewise `l2`), the x and y parts times `step`
    /// (`[1, 1]` when the gradients are already per pixel).
    pub(crate) fn of_barycentrics(
        uv0: DVec2,
        (d1, d2): (DVec2, DVec2),
        (l1, l2): ([f64; 3], [f64; 3]),
        step: [f64; 2],
        (width, height): (u32, u32),
    ) -> Self {
        let affine = |at: f64, d1: f64, d2: f64, scale: f64| {
            [
                (at + l1[0] * d1 + l2[0] * d2) * scale - 0.5,
                (l1[1] * d1 + l2[1] * d2) * scale * step[0],
                (l1[2] * d1 + l2[2] * d2) * scale * step[1],
            ]
        };
        TexelMap {
            x: affine(uv0.x, d1.x, d2.x, f64::from(width)),
            y: affine(uv0.y, d1.y, d2.y, f64::from(height)),
        }
    }

    /// The texel coordinates at pixel offset `(kx, ky)`.
    #[inline(always)]
    pub(crate) fn at(&self, kx: f64, ky: f64) -> (f64, f64) {
        (
            (self.x[0] + self.x[2] * ky) + self.x[1] * kx,
            (self.y[0] + self.y[2] * ky) + self.y[1] * kx,
        )
    }

    /// Row `ky` of the map: for x and y, the value at `kx = 0` and the step per column, so that
    /// `row.0 + row.1·kx` gives the bits of [`TexelMap::at`].
    #[inline(always)]
    pub(crate) fn row(&self, ky: f64) -> ((f64, f64), (f64, f64)) {
        (
            (self.x[0] + self.x[2] * ky, self.x[1]),
            (self.y[0] + self.y[2] * ky, self.y[1]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::rounding::{ceil_i64, floor_i64};

    /// The range computed in integers after clamping the arguments to `[−1, n]` (the side
    /// views' former form) is the same for every finite bound (the rasterisers' bounds are
    /// finite): on a pixel centre, past either end, and for `n = 0`. Infinite and huge bounds,
    /// beyond the integer form's range, are checked on their own.
    #[test]
    fn centre_range_equals_the_clamped_integer_form() {
        let integer = |lo: f64, hi: f64, n: usize, s: f64| {
            let k0 = ceil_i64((lo - 0.5 - s).max(-1.0)).max(0);
            let k1 = floor_i64((hi - 0.5 + s).min(n as f64)).min(n as i64 - 1);
            (k0 <= k1).then_some((k0 as usize, k1 as usize))
        };
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let special = [0.5, -0.5, 1e12, -1e12, 0.5 + 1e-7];
        let mut some = 0;
        for case in 0..20_000 {
            let n = 1 + (rnd() % 40) as usize;
            let pick = |r: u64| {
                if r.is_multiple_of(10) {
                    special[(r / 10) as usize % special.len()]
                } else if r % 10 == 1 {
                    (r / 10 % 40) as f64 + 0.5
                } else {
                    (r % 100_000) as f64 / 1000.0 - 30.0
                }
            };
            let (a, b) = (pick(rnd()), pick(rnd()));
            let (lo, hi) = if case % 5 == 0 {
                (b, a)
            } else {
                (a.min(b), a.max(b))
            };
            for s in [1e-7, 1e-6] {
                let got = centre_range(lo, hi, n, s);
                assert_eq!(got, integer(lo, hi, n, s), "{lo} {hi} {n} {s}");
                some += usize::from(got.is_some());
            }
        }
        assert!(some > 5000, "{some}");
        assert_eq!(centre_range(f64::NAN, 3.0, 5, 1e-6), None);
        let inf = f64::INFINITY;
        assert_eq!(centre_range(-inf, inf, 10, 1e-7), Some((0, 9)));
        assert_eq!(centre_range(inf, 29.6, 10, 1e-7), None);
        assert_eq!(centre_range(-inf, -inf, 10, 1e-7), None);
        assert_eq!(centre_range(-inf, 3.0, 10, 1e-6), Some((0, 2)));
        assert_eq!(centre_range(1e300, 20.5, 15, 1e-7), None);
        assert_eq!(centre_range(-1e300, 1e300, 15, 1e-7), Some((0, 14)));
        assert_eq!(centre_range(-12.0, 0.5, 0, 1e-7), None);
    }

    /// A map whose weights are the pixel offsets themselves (a quarter of a texture coordinate
    /// per pixel on a 4-texel texture): one texel per pixel, half a texel off; a row gives
    /// [`TexelMap::at`]'s bits.
    #[test]
    fn texel_map_steps_the_texture_coordinates() {
        let map = TexelMap::of_barycentrics(
            DVec2::ZERO,
            (DVec2::X, DVec2::Y),
            ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            [0.25, 0.25],
            (4, 4),
        );
        assert_eq!(map.at(2.0, 3.0), (1.5, 2.5));
        let skew = TexelMap {
            x: [0.1, 0.3, 0.7],
            y: [-0.2, 1e-3, 0.9],
        };
        for (kx, ky) in [(0.0, 0.0), (3.0, 7.0), (11.0, 2.0)] {
            let ((x0, dx), (y0, dy)) = skew.row(ky);
            let (x, y) = skew.at(kx, ky);
            assert_eq!(
                (x.to_bits(), y.to_bits()),
                ((x0 + dx * kx).to_bits(), (y0 + dy * kx).to_bits())
            );
        }
    }
}
