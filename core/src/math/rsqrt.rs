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
//! `u = m / 2^32` in `[1/4, 1)`, and `Y = 1/sqrt(u)` is read from a 193-entry
//! table at `u = (64 + i)/256` with linear interpolation on 12 fraction bits.
//! That *coarse* value is within 2^-14 (relative) of exact; one Newton step
//! `Y' = Y + Y (1 - u Y^2) / 2` gives the *refined* value, within 2^-26.
//! Both bounds are asserted by the tests below against f64 over every
//! table bucket.

/// `Y_i = 1 / sqrt((64 + i) / 256)` in Q30: `floor(sqrt(2^68 / (64 + i)))`,
/// within 1 LSB of exact, and exact at both ends.
const TABLE: [u32; 193] = {
    let mut t = [0u32; 193];
    let mut i = 0;
    while i < 193 {
        let k = 64 + i as u128;
        t[i] = ((1u128 << 68) / k).isqrt() as u32;
        i += 1;
    }
    t
};

/// `2^15 / sqrt(nn)` for a squared length `nn` in Q30: see the module doc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvLength {
    /// `Y = 1/sqrt(u)` in Q30, in `(2^30, 2^31]`.
    y: u32,
    /// `nn` shifted left by an even amount into `[2^30, 2^32)`.
    m: u32,
    /// `31 - j`, where `nn` was shifted left by `2j`.
    shift: u32,
}

impl InvLength {
    /// The table-and-interpolation value: relative error below 2^-14, enough
    /// for diffuse shading. `None` when `nn` is 0 (a zero normal).
    #[inline]
    pub fn coarse(nn: u32) -> Option<Self> {
        if nn == 0 {
            return None;
        }
        let j = nn.leading_zeros() / 2;
        let m = nn << (2 * j);
        let idx = ((m >> 24) - 64) as usize; // m >> 24 is in [64, 256)
        let frac = (m >> 12) & 0xFFF;
        let (hi, lo) = (TABLE[idx], TABLE[idx + 1]);
        // (hi - lo) < 2^24, so (hi - lo) >> 5 times a 12-bit fraction fits.
        let y = hi - ((((hi - lo) >> 5) * frac) >> 7);
        Some(Self {
            y,
            m,
            shift: 31 - j,
        })
    }

    /// One Newton step on the coarse value: relative error below 2^-26, for
    /// the specular term (a cosine error `e` moves `cos^n` by about `n e`).
    #[inline]
    pub fn refined(self) -> Self {
        let y = u64::from(self.y);
        let y2 = (y * y) >> 30; // Q30, about 1/u, at most 2^32
        let uy2 = y2 * u64::from(self.m); // Q62, about 2^62
        let e = (1i64 << 62) - uy2 as i64; // Q62, |e| < 2^49
        let y1 = y as i64 + ((y as i64 * (e >> 31)) >> 32);
        Self {
            y: y1 as u32,
            ..self
        }
    }

    /// `dot * 2^15 / sqrt(nn)`: the cosine in Q30 when `dot` is the Q30 dot
    /// product of the normal with a unit Q15 vector. Rounded to nearest.
    #[inline]
    pub fn cosine(self, dot: i32) -> i32 {
        let p = i64::from(dot) * i64::from(self.y);
        ((p + (1 << (self.shift - 1))) >> self.shift) as i32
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
        f64::from(inv.y) / 2f64.powi(30) * 2f64.powi(30 - inv.shift as i32)
    }

    #[test]
    fn table_ends_are_exact() {
        assert_eq!(TABLE[0], 1 << 31);
        assert_eq!(TABLE[192], 1 << 30);
    }

    #[test]
    fn error_bounds_hold_over_every_bucket() {
        let (mut worst_coarse, mut worst_refined) = (0f64, 0f64);
        // Every bucket, at many points, across several octaves of nn.
        for shift in [0u32, 2, 3, 8, 15, 16, 24, 30] {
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

    #[test]
    fn extremes() {
        assert_eq!(InvLength::coarse(0), None);
        for nn in [
            1u32,
            2,
            3,
            4,
            u32::MAX,
            1 << 30,
            (1 << 30) - 1,
            (1 << 30) + 1,
        ] {
            let r = InvLength::coarse(nn).unwrap().refined();
            let e = exact(nn);
            assert!((value(r) - e).abs() / e < 2f64.powi(-26), "{nn}");
        }
        // A unit normal along +Z against +Z: cosine exactly 1.
        let inv = InvLength::coarse(1 << 30).unwrap().refined();
        assert_eq!(inv.cosine(1 << 30), 1 << 30);
    }
}
