//! Floor, ceiling and rounding without libm, for hot raster loops.
//!
//! On the x86-64 baseline target `f64::floor`, `f64::ceil` and `f32::round` are calls into
//! libm (there is no SSE4.1 `roundsd`); a truncating cast `as i64` is one instruction. Every
//! function here gives exactly the result of its std counterpart, sign of zero included
//! (checked against std in the tests), falling back to std outside the range where the cast
//! is exact.

/// Magnitudes below this are exactly representable as `i64` after truncation, and every
/// f64 at or above it is already an integer (2⁵²).
const EXACT: f64 = 4_503_599_627_370_496.0;

/// `x.floor()`, bit for bit.
#[inline]
pub fn floor(x: f64) -> f64 {
    if x.abs() < EXACT {
        // Truncation towards zero; `copysign` keeps −0 for −0 and for (−1, 0) before the step.
        let t = (x as i64 as f64).copysign(x);
        if t > x { t - 1.0 } else { t }
    } else {
        x.floor()
    }
}

/// `x.ceil()`, bit for bit.
#[inline]
pub fn ceil(x: f64) -> f64 {
    if x.abs() < EXACT {
        let t = (x as i64 as f64).copysign(x);
        if t < x { t + 1.0 } else { t }
    } else {
        x.ceil()
    }
}

/// `v.clamp(0.0, 1.0) * 255.0` rounded half away from zero to a byte, as
/// `(v.clamp(0.0, 1.0) * 255.0).round() as u8` gives it (NaN → 0), without the libm call.
#[inline]
pub fn unit_to_byte(v: f32) -> u8 {
    let s = v.clamp(0.0, 1.0) * 255.0;
    // `s` is in 0..=255 (or NaN, which casts to 0): truncation and the fraction are exact.
    let t = s as u8;
    t + ((s - t as f32) >= 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn floor_and_ceil_match_std_bit_for_bit() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            0.999_999_999_999_999_9,
            -0.999_999_999_999_999_9,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            EXACT - 0.5,
            -(EXACT - 0.5),
            EXACT,
            -EXACT,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        // A deterministic spread of magnitudes and fractions.
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let mant = (s >> 11) as f64 / (1u64 << 53) as f64;
            let exp = ((s & 0x3f) as i32) - 20;
            let sign = if s & 0x40 == 0 { 1.0 } else { -1.0 };
            xs.push(sign * mant * 2f64.powi(exp));
            xs.push(sign * ((s >> 20) % 1000) as f64);
            xs.push(sign * (((s >> 20) % 1000) as f64 + 0.5));
        }
        for x in xs {
            assert!(same(floor(x), x.floor()), "floor {x:e}");
            assert!(same(ceil(x), x.ceil()), "ceil {x:e}");
        }
    }

    #[test]
    fn unit_to_byte_matches_std_rounding() {
        let reference = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        let mut vs = vec![f32::NAN, -1.0, 0.0, -0.0, 1.0, 2.0, f32::INFINITY];
        // Every f32 in a band around each half step, and a fine sweep of 0..1.
        for k in 0..=255 {
            let half = (k as f32 + 0.5) / 255.0;
            let mut v = half;
            for _ in 0..64 {
                v = f32::from_bits(v.to_bits() - 1);
            }
            for _ in 0..128 {
                vs.push(v);
                v = f32::from_bits(v.to_bits() + 1);
            }
        }
        for i in 0..=1_000_000 {
            vs.push(i as f32 / 1e6);
        }
        for v in vs {
            assert_eq!(unit_to_byte(v), reference(v), "{v:e}");
        }
    }
}
