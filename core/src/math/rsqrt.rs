//! Reciprocal square root in fixed point, for renormalising interpolated
//! normals without a division.
//!
//! The per-pixel normal `n` (Q15 components) has squared length `nn` (Q30);
//! for any vector `v` (Q15) the cosine of the angle between them is
//!
//! ```text
//! cos = (n . v) / |n| / |v|,   and with |v| = 1:   cos_q30 = (n . v)_q30 * 2^15 / sqrt(nn)
//! ```
//!
//! [`InvLength`] holds `2^15 / sqrt(nn)` as a Q30 mantissa `y` in `(1, 2]` and a
//! shift, so [`InvLength::cosine`] is one `i64` multiply and a shift.
//!
//! `nn` is normalised by an even shift to `m` in `[2^30, 2^32)`, i.e.
//! `u = m / 2^32` in `[1/4, 1)`, and `Y = 1/sqrt(u)` is read from a table at
//! `u = k/256` (`k` in 64..=256) with linear interpolation on 12 fraction bits.
//! That *coarse* value is within 2^-14 (relative) of exact; one Newton step
//! `Y' = Y + Y (1 - u Y^2) / 2` gives the *refined* value, within 2^-26.
//! Both bounds are asserted by the tests below against f64 over every
//! table bucket.

use super::wide::{mul_i32, mul_u32, shr_i64};

/// `Y_k = 1 / sqrt(k / 256)` in Q30 for `k` in `64..=256`:
/// `floor(sqrt(2^68 / k))`, within 1 LSB of exact, and exact at both ends.
/// Indexed directly by `m >> 24` (entries below 64 are unused), so the
/// index and its successor are in range by construction, with no check.
const TABLE: [u32; 257] = {
    let mut t = [0u32; 257];
    let mut k = 64;
    while k < 257 {
        t[k] = ((1u128 << 68) / k as u128).isqrt() as u32;
        k += 1;
    }
    t
};

/// Squared lengths below this (`|n| < 2^-10`) count as a zero normal: the
/// interpolated normal only gets that short where vertex normals nearly
/// cancel, and the shader then falls back to the ambient term.
pub const MIN_LENGTH_SQUARED: u32 = 1 << 10;

/// `2^15 / sqrt(nn)` for a squared length `nn` in Q30: see the module doc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvLength {
    /// `Y = 1/sqrt(u)` in Q30, in `(2^30, 2^31]`.
    y: u32,
    /// `nn` shifted left by an even amount into `[2^30, 2^32)`.
    m: u32,
    /// `j`, where `nn` was shifted left by `2j` (at most 10).
    j: u32,
}

impl InvLength {
    /// The table-and-interpolation value: relative error below 2^-14, enough
    /// for diffuse shading. `None` below [`MIN_LENGTH_SQUARED`].
    ///
    /// Interpolated unit-ish normals have `nn` within a factor 16 of 2^30, so
    /// the normalising shift is found with two compares (no count of leading
    /// zeros, which a Cortex-M0 does not have).
    #[inline(always)]
    pub fn coarse(nn: u32) -> Option<Self> {
        let j = if nn >= 1 << 30 {
            0
        } else if nn >= 1 << 28 {
            1
        } else if nn >= 1 << 26 {
            2
        } else if nn >= MIN_LENGTH_SQUARED {
            nn.leading_zeros() / 2
        } else {
            return None;
        };
        let m = nn << (2 * j);
        let k = (m >> 24) as usize; // in 64..=255
        let frac = (m >> 12) & 0xFFF;
        let (hi, lo) = (TABLE[k], TABLE[k + 1]);
        // (hi - lo) < 2^24, so (hi - lo) >> 5 times a 12-bit fraction fits.
        let y = hi - ((((hi - lo) >> 5) * frac) >> 7);
        Some(Self { y, m, j })
    }

    /// One Newton step on the coarse value: relative error below 2^-26, for
    /// the specular term (a cosine error `e` moves `cos^n` by about `n e`).
    ///
    /// Out of line on purpose: it is loop-invariant in the shader's light
    /// loop, and inlined, the compiler hoists its three 64-bit multiplies
    /// (library calls on a Cortex-M0) above the early-out that should skip
    /// them.
    #[inline(never)]
    pub fn refined(self) -> Self {
        // Q30, about 1/u; at most 2^32 (for y = 2^31), clamped to a u32.
        let y2 = (mul_u32(self.y, self.y) >> 30).min(u64::from(u32::MAX)) as u32;
        let uy2 = mul_u32(y2, self.m); // Q62, about 2^62
        let e = (1i64 << 62) - uy2 as i64; // Q62, |e| < 2^49
        // y e / 2 in Q30: (y / 2) (e >> 31) / 2^31, both halves in an i32.
        let y1 = i64::from(self.y) + (mul_i32((self.y >> 1) as i32, (e >> 31) as i32) >> 31);
        Self {
            y: y1 as u32,
            ..self
        }
    }

    /// `dot * 2^15 / sqrt(nn)`: the cosine in Q30 when `dot` is the Q30 dot
    /// product of the normal with a unit Q15 vector. Rounded to nearest;
    /// one `i64` multiply.
    #[inline]
    pub fn cosine(self, dot: i32) -> i32 {
        // dot y / 2^(31 - j), with y halved to fit an i32 (y is even to
        // within 2^-31, far below the refined error). j <= 10, so the
        // shift is in 20..=30: masked to say so, it is a shift of the two
        // words by less than 32 and the rounding term fits an i32 (as a
        // general 64-bit shift, 20 instructions on the M4F).
        let shift = (30 - self.j) & 31;
        let half = 1i32 << ((shift - 1) & 31);
        shr_i64(mul_i32(dot, (self.y >> 1) as i32) + i64::from(half), shift) as i32
    }

    /// The same cosine in Q16 from the top 15 bits of both factors, in one
    /// 32-bit multiply: up to 8 Q16 units below `cosine(dot) >> 14` (each
    /// truncation loses up to 2^-14 of its factor), for diffuse shading
    /// (8 units are 0.03 of an 8-bit LSB) and the early-out's first look.
    ///
    /// `|dot| <= |n| 2^15 < 2^(31 - j)`, so `dot >> (15 - j)` keeps 15
    /// significant bits of a cosine near 1 whatever the normal's length, and
    /// the product stays below 2^31.
    #[inline(always)]
    pub fn cosine_q16(self, dot: i32) -> i32 {
        ((dot >> (15 - self.j)) * (self.y >> 16) as i32) >> 14
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    fn exact(nn: u32) -> f64 {
        32768.0 / f64::from(nn).sqrt()
    }

    fn value(inv: InvLength) -> f64 {
        f64::from(inv.y) / 2f64.powi(30) * 2f64.powi(inv.j as i32 - 1)
    }

    #[test]
    fn table_ends_are_exact() {
        assert_eq!(TABLE[64], 1 << 31);
        assert_eq!(TABLE[256], 1 << 30);
    }

    #[test]
    fn error_bounds_hold_over_every_bucket() {
        let (mut worst_coarse, mut worst_refined) = (0f64, 0f64);
        // Every bucket, at many points, across several octaves of nn.
        for shift in [0u32, 2, 3, 8, 15, 16, 20] {
            for i in 0..(192u32 * 64) {
                let m = (1u64 << 30) + u64::from(i) * ((3u64 << 30) / (192 * 64)) + 12345;
                let nn = (m >> shift) as u32;
                if nn == 0 {
                    continue;
                }
                let c = InvLength::coarse(nn).unwrap();
                let r = c.refined();
                let e = exact(nn);
                worst_coarse = worst_coarse.max((value(c) - e).abs() / e);
                worst_refined = worst_refined.max((value(r) - e).abs() / e);
            }
        }
        assert!(worst_coarse < 2f64.powi(-14), "coarse {worst_coarse:e}");
        assert!(worst_refined < 2f64.powi(-26), "refined {worst_refined:e}");
    }

    /// `cosine`'s masked shift against the wide formula, for every `j`
    /// that `coarse` gives (squared lengths from the smallest to the
    /// largest) and dots of either sign up to `|n| 2^15`.
    #[test]
    fn cosine_rounds_as_the_wide_formula() {
        let mut next = crate::math::xorshift64(0xD1B5_4A32_D192_ED03);
        let mut js = [false; 11];
        for _ in 0..200_000 {
            let nn = ((next() >> 32) as u32 >> (next() % 23)).max(MIN_LENGTH_SQUARED);
            let inv = InvLength::coarse(nn).unwrap().refined();
            js[inv.j as usize] = true;
            let reach = (f64::from(nn).sqrt() * 32768.0) as i64;
            let dot = ((next() >> 1) as i64 % (2 * reach + 1) - reach) as i32;
            let shift = 30 - inv.j;
            let p = i128::from(dot) * i128::from(inv.y >> 1);
            let want = (p + (1 << (shift - 1))) >> shift;
            assert_eq!(i128::from(inv.cosine(dot)), want, "{nn} {dot}");
        }
        assert_eq!(js, [true; 11], "every j from 0 to 10");
    }

    #[test]
    fn extremes() {
        assert_eq!(InvLength::coarse(0), None);
        assert_eq!(InvLength::coarse(MIN_LENGTH_SQUARED - 1), None);
        for nn in [
            MIN_LENGTH_SQUARED,
            1 << 11,
            3 << 20,
            u32::MAX,
            1 << 30,
            (1 << 30) - 1,
            (1 << 30) + 1,
        ] {
            let r = InvLength::coarse(nn).unwrap().refined();
            let e = exact(nn);
            assert!((value(r) - e).abs() / e < 2f64.powi(-26), "{nn}");
        }
        // The 32-bit cosine agrees with the 64-bit one.
        for nn in [
            MIN_LENGTH_SQUARED,
            1 << 17,
            3 << 26,
            1 << 28,
            5 << 27,
            1 << 30,
            u32::MAX,
        ] {
            let inv = InvLength::coarse(nn).unwrap();
            let len = f64::from(nn).sqrt();
            // |dot| <= |n| 2^15, as for a unit light or half vector.
            for f in [0.0, 0.01, -0.5, 0.7, 0.999, 1.0] {
                let dot = (len * 32768.0 * f) as i32;
                let wide = inv.cosine(dot) >> 14;
                let narrow = inv.cosine_q16(dot);
                assert!(
                    narrow <= wide + 1 && narrow >= wide - 8,
                    "{nn} {dot}: {narrow} vs {wide}"
                );
            }
        }
        // A unit normal along +Z against +Z: cosine exactly 1.
        let inv = InvLength::coarse(1 << 30).unwrap().refined();
        assert_eq!(inv.cosine(1 << 30), 1 << 30);
    }
}
