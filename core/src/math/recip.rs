//! Reciprocals without a division: a Cortex-M0 has no divide instruction
//! and its library routine costs dozens of instructions a call, once per
//! vertex and once per triangle. A table look-up with linear interpolation
//! and a one-step correction give the same 16-bit quotient a 32-bit
//! division would, then one Newton step the full precision.

use super::clz::leading_zeros;
use super::wide::{mul_i32, shr_i64};

/// `ceil(2^31 / (2^15 + 128 i))` for `i` in `0..=256`: the quotient at the
/// start of each of the 256 buckets of `[2^15, 2^16]`.
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
const QUOTIENTS: [u32; 257] = {
    let mut t = [0u32; 257];
    let mut i = 0;
    while i < 257 {
        t[i] = (1u32 << 31).div_ceil((1 << 15) + 128 * i as u32);
        i += 1;
    }
    t
};

/// `floor(2^31 / d)` for `d` in `[2^15, 2^16)`: on ARMv6-M (recognised
/// as in [`super::wide`]) by [`quotient_by_table`], elsewhere by the divide
/// instruction, which is faster there. Both give the same quotient.
#[inline]
fn quotient_2_pow_31(d: u32) -> u32 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        quotient_by_table(d)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        (1u32 << 31) / d
    }
}

/// `floor(2^31 / d)` for `d` in `[2^15, 2^16)`, with no division.
///
/// The quotient falls by about 256 over a bucket of 128 divisors and its
/// curvature moves the chord by less than 1, so interpolating between the
/// bucket's ends (rounding the slope term down from the larger end and
/// from quotients rounded up) is never below the floor and at most 3
/// above it (3 for 43 of the 32,768 divisors, 0 for 2^15, 1 or 2 for the
/// others); one product then brings it down to the floor exactly (both
/// asserted over every `d` by the test below): with `p = q d`, the floor
/// is `q - k` for `k` the number of `j` in `0..3` with `p - j d > 2^31`.
/// Three compares, with no branch (a loop of product compares, unrolled
/// by the compiler, took about 12 instructions more a call on ARMv6-M).
/// `p < 2^31 + 4 d < 2^32`, and `p - 2 d > 2^31 - 3 d > 0`.
#[inline]
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn quotient_by_table(d: u32) -> u32 {
    let q = table_estimate(d);
    let p = q * d;
    let over = |excess: u32| u32::from(excess > 1 << 31);
    q - over(p) - over(p - d) - over(p - 2 * d)
}

/// [`quotient_by_table`]'s start: the quotient interpolated between the
/// ends of `d`'s bucket, 0 to 3 above `floor(2^31 / d)`.
#[inline(always)]
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn table_estimate(d: u32) -> u32 {
    // (d >> 7) - 256 for d in [2^15, 2^16), taken as its low byte: then
    // no index is out of bounds, with no check.
    let i = usize::from((d >> 7) as u8);
    let (hi, lo) = (QUOTIENTS[i], QUOTIENTS[i + 1]);
    hi - (((d & 127) * (hi - lo)) >> 7)
}

/// The Newton step's residual `floor((2^61 - m r0) / 2^16)` for `r0 = q
/// 2^15`, that is `floor((2^46 - m q) / 2)`, with `m` in `[2^30, 2^31)` and
/// `q = floor(2^31 / h)` for `h = m >> 15`, in one 32-bit multiply.
///
/// `q h` is in `(2^31 - h, 2^31]` and `m` in `[2^15 h, 2^15 (h + 1))`, so
/// `m q > 2^15 (2^31 - h) > 2^46 - 2^31` and `m q < 2^46 + 2^15 q <=
/// 2^46 + 2^31`: `|2^46 - m q| < 2^31` and the residual is in `[-2^30,
/// 2^30)`.
/// It is therefore its residue modulo 2^31 with bit 30 as the sign, and
/// that residue is the low word of `2^46 - m q` (that of `-m q`) halved:
/// the word's arithmetic shift right by one.
#[inline(always)]
fn newton_residual(m: u32, q: u32) -> i32 {
    (m.wrapping_mul(q).wrapping_neg() as i32) >> 1
}

/// The Newton step's correction `floor(q e / 2^30)` for `q` in `(2^15,
/// 2^16]` and the residual `e` in `[-2^30, 2^30)` (at most 2^16 in
/// magnitude): on ARMv6-M by [`newton_correction_split`], elsewhere the
/// widening multiply and shift, which are shorter there (the split form
/// cost the M4F 0.1-0.25% of a frame). The same result everywhere.
#[inline(always)]
fn newton_correction(q: u32, residual: i32) -> i32 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        newton_correction_split(q, residual)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        (mul_i32(q as i32, residual) >> 30) as i32
    }
}

/// [`newton_correction`] in two 32-bit products where a 32 x 32 -> 64
/// multiply takes four: with `e = 2^16 a + b` (`a` signed, in `[-2^14,
/// 2^14)`; `b` in `0..2^16`), `q e = 2^16 q a + q b` with `|q a| <= 2^30`
/// and `q b < 2^32`, and `floor(q e / 2^30) = floor((q a + floor(q b /
/// 2^16)) / 2^14)`, whose sum is below `2^30 + 2^16` in magnitude.
#[inline(always)]
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn newton_correction_split(q: u32, residual: i32) -> i32 {
    let (high, low) = (residual >> 16, residual as u32 & 0xFFFF);
    (q as i32 * high + ((q * low) >> 16) as i32) >> 14
}

/// `1 / d` for `d` in `1..2^31`, as `r / 2^(62 - s)` with `r` in
/// `(2^30, 2^31)` and `s` the leading zeros of `d`.
///
/// `d` is normalised to `m = d 2^(s-1)` in `[2^30, 2^31)`; `2^31 / (m >> 15)`
/// (found without dividing) is `2^46 / m` to 16 bits, and one Newton step
/// `r += r (2^61 - m r) / 2^61` brings `r = 2^61 / m` to within 2^-28
/// (asserted by the test below over every octave). `r` is kept below 2^31
/// (it would reach it only for `m = 2^30`, at a cost of 2^-31) so that it
/// fits an `i32` for [`mul_i32`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reciprocal {
    r: i32,
    s: u32,
}

impl Reciprocal {
    /// The reciprocal of `d` (`1 <= d < 2^31`; 0 is treated as 1).
    /// Inlined everywhere: once a vertex and once a triangle, and on ARMv6-M
    /// (where the compiler left it a call) inlining it saves 0.2-0.3% of a
    /// frame. (Taking an `i32` with one `max(1)` in place of the clamp
    /// saved the peer scene 0.1-0.2% but cost the floor scene 0.9% on the
    /// M4F, measured at 05a2b50.)
    #[inline(always)]
    pub fn new(d: u32) -> Self {
        let d = d.clamp(1, (1 << 31) - 1);
        let s = leading_zeros(d); // 1..=31
        let m = d << (s - 1);
        let q = quotient_2_pow_31(m >> 15); // in (2^15, 2^16]
        let residual = newton_residual(m, q);
        // r0 residual / 2^45 = q residual / 2^30 for r0 = q 2^15: at most
        // 2^16 in magnitude, and r0 in (2^30, 2^31], so the sum is a u32.
        // With y = 2^61 / m the exact Newton step gives 2 r0 - r0^2 / y =
        // y - (y - r0)^2 / y, and the two floors take less than 1 + 2^-15
        // off it, so y - 6 < r <= y: |y - r0| < 2^16 (2^46 / m and q are
        // both in (2^31 / h - 2, 2^31 / h]) and y > 2^30. So r < 2^31 but
        // for m = 2^30 (r = y = 2^31), and r >= 2^30 wherever y >= 2^30 + 6,
        // every m up to 2^31 - 12; the test checks the top bucket, so only
        // the upper bound needs a clamp.
        let r0 = q << 15;
        let correction = newton_correction(q, residual);
        let r = r0.wrapping_add_signed(correction);
        Self {
            r: r.min(i32::MAX as u32) as i32,
            s,
        }
    }

    /// The mantissa `r`, in `[2^30, 2^31)`.
    pub const fn mantissa(self) -> i32 {
        self.r
    }

    /// `62 - s`: `1 / d = mantissa / 2^exponent`.
    pub const fn exponent(self) -> u32 {
        62 - self.s
    }

    /// `v 2^k / d`, floored, for `k <= exponent - 1`: one 32 x 32 -> 64
    /// multiply.
    #[inline]
    pub fn ratio(self, v: i32, k: u32) -> i64 {
        shr_i64(mul_i32(v, self.r), self.exponent() - k)
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    #[test]
    fn the_quotient_is_the_division_for_every_divisor() {
        let mut steps = [0u32; 4];
        for d in 1u32 << 15..1 << 16 {
            assert_eq!(quotient_by_table(d), (1u32 << 31) / d, "{d}");
            steps[(table_estimate(d) - (1u32 << 31) / d) as usize] += 1;
        }
        assert_eq!(steps, [1, 13_420, 19_304, 43], "steps of the correction");
    }

    /// [`Reciprocal::new`] as it was with 64-bit products: the residual
    /// `(2^61 - m q 2^15) >> 16` and the correction `(q residual) >> 30`.
    fn reciprocal_by_wide_products(d: u32) -> Reciprocal {
        let d = d.clamp(1, (1 << 31) - 1);
        let s = d.leading_zeros();
        let m = d << (s - 1);
        let q = (1u32 << 31) / (m >> 15);
        let e = (1i64 << 61) - ((i64::from(m) * i64::from(q)) << 15);
        let correction = (i64::from(q) * (e >> 16)) >> 30;
        let r = (i64::from(q << 15) + correction).clamp(1 << 30, i64::from(i32::MAX));
        Reciprocal { r: r as i32, s }
    }

    /// The residual's one 32-bit product against the 64-bit formula for
    /// every bucket `h` at both ends of its mantissas (where `|2^46 - m
    /// q|` is largest), the split correction against the 64-bit one for
    /// every quotient and residuals at the ends of their range and halves,
    /// and the reciprocal against the 64-bit one (which clamped it to
    /// `[2^30, 2^31)`) for the top bucket, every bit length and a million
    /// random divisors.
    #[test]
    fn the_narrow_newton_step_is_the_wide_one() {
        for h in 1u32 << 15..1 << 16 {
            let q = (1u32 << 31) / h;
            for l in [0, 1, 1 << 14, (1 << 15) - 2, (1 << 15) - 1] {
                let m = h << 15 | l;
                let wide = ((1i64 << 61) - ((i64::from(m) * i64::from(q)) << 15)) >> 16;
                assert_eq!(i64::from(newton_residual(m, q)), wide, "{m}");
            }
        }
        let mut next = crate::math::xorshift64(0x2545_F491_4F6C_DD1D);
        // Edges of both halves of the residual: a wrong sign extension of
        // the high half or a carry lost from the low one fails here.
        let mut residuals = [0i32; 74];
        let edges = [-1 << 30, (-1 << 30) + 1, -0x1_0000, -0xFFFF, -1, 0, 1];
        let edges = edges.into_iter().chain([0xFFFF, 0x1_0000, (1 << 30) - 1]);
        let random = core::iter::repeat_with(|| ((next() >> 32) as i32) >> 1);
        for (slot, e) in residuals.iter_mut().zip(edges.chain(random)) {
            *slot = e;
        }
        for q in (1u32 << 15) + 1..=1 << 16 {
            for &e in &residuals {
                let wide = (i64::from(q) * i64::from(e)) >> 30;
                assert_eq!(i64::from(newton_correction_split(q, e)), wide, "{q} {e}");
            }
        }
        // Every mantissa of the top bucket: nearest 2^30 from above, where
        // the reciprocal needs no lower clamp (see `Reciprocal::new`).
        for d in (1u32 << 31) - (1 << 15)..1 << 31 {
            assert_eq!(Reciprocal::new(d), reciprocal_by_wide_products(d), "{d}");
        }
        let edges = (0..32).flat_map(|b| [1u32 << b, (1u32 << b).wrapping_sub(1), (1 << b) + 1]);
        let random = (0..1_000_000).map(|_| (next() >> 33) as u32 >> (next() % 31));
        for d in edges.chain(random).chain([0, u32::MAX]) {
            assert_eq!(Reciprocal::new(d), reciprocal_by_wide_products(d), "{d}");
        }
    }

    #[test]
    fn within_2_pow_minus_28_over_every_octave() {
        let mut a = 1u64;
        while a < 1 << 31 {
            for d in [a, a + 1, a * 3 / 2 + 7, (2 * a - 1).min((1 << 31) - 1)] {
                let rc = Reciprocal::new(d as u32);
                let got = f64::from(rc.mantissa()) / 2f64.powi(rc.exponent() as i32);
                let exact = 1.0 / d as f64;
                assert!(
                    (got / exact - 1.0).abs() < 2f64.powi(-28),
                    "{d}: {got} vs {exact}"
                );
                let q = rc.ratio(-12_345_678, 10) as f64;
                let want = -12_345_678.0 * 1024.0 / d as f64;
                assert!((q - want).abs() <= want.abs() * 2f64.powi(-27) + 1.0, "{d}");
            }
            a *= 2;
        }
    }
}
