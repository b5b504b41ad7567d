//! 32 x 32 -> 64-bit multiplies, and 64-bit shifts by a variable amount.
//!
//! A Cortex-M0 (ARMv6-M) has only a 32 x 32 -> 32 multiply, and the
//! compiler's 64-bit multiply is a library call of about 40 instructions.
//! There these functions build the product from four 16 x 16 partial
//! products inline (about 16 instructions); everywhere else (Cortex-M3 and
//! up with `UMULL`, x86, RISC-V with M) they are the plain widening multiply.
//! Where both factors are below 2^31 and only the top of the product is
//! wanted ([`mul_u31_high`], [`mul_u31_shr31`]) the partial products sum
//! in one word, with no carries.
//! ARMv6-M is recognised as the ARM profile without 32-bit atomics. Both
//! forms give the exact product, so results are the same on every target.

/// `a * b`, exactly.
#[inline(always)]
pub fn mul_i32(a: i32, b: i32) -> i64 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_i32_split(a, b)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        i64::from(a) * i64::from(b)
    }
}

/// `a * b`, exactly.
#[inline(always)]
pub fn mul_u32(a: u32, b: u32) -> u64 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_u32_split(a, b)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        u64::from(a) * u64::from(b)
    }
}

/// `floor(a b / 2^32)`, the high word of the product, for `a, b < 2^31`:
/// on ARMv6-M [`mul_u31_high_split`] (no carries between the partial
/// products), elsewhere the widening multiply. The same result everywhere.
#[inline(always)]
pub fn mul_u31_high(a: u32, b: u32) -> u32 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_u31_high_split(a, b)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        (mul_u32(a, b) >> 32) as u32
    }
}

/// `floor(a b / 2^31)` for `a, b < 2^31` (below 2^31): on ARMv6-M
/// [`mul_u31_shr31_split`], elsewhere the widening multiply and shift. The
/// same result everywhere.
#[inline(always)]
pub fn mul_u31_shr31(a: u32, b: u32) -> u32 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_u31_shr31_split(a, b)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        (mul_u32(a, b) >> 31) as u32
    }
}

/// `floor(a b / 2^32)`, the high word of the product, for an even `a` and
/// `b < 2^31`: on ARMv6-M `floor((a / 2) b / 2^31)` by
/// [`mul_u31_shr31_split`], elsewhere the widening multiply, which there
/// needs no shift. The same result everywhere.
#[inline(always)]
pub fn mul_even_u32_high(a: u32, b: u32) -> u32 {
    debug_assert!(a.is_multiple_of(2) && b < 1 << 31);
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_u31_shr31_split(a >> 1, b)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        (mul_u32(a, b) >> 32) as u32
    }
}

/// For `a, b < 2^31` with `a = ah 2^16 + al` and `b = bh 2^16 + bl` (`ah,
/// bh < 2^15`; `al, bl < 2^16`): `ah bh` and `floor(a b / 2^16) - 2^16 ah
/// bh = ah bl + al bh + floor(al bl / 2^16)`, which is at most
/// `2 (2^15 - 1) (2^16 - 1) + 2^16 - 2 < 2^32 - 2^17`: one word, with no
/// carry to propagate (for a 32-bit operand the sum can pass 2^32).
#[inline(always)]
fn u31_partial_products(a: u32, b: u32) -> (u32, u32) {
    let (ah, al) = (a >> 16, a & 0xFFFF);
    let (bh, bl) = (b >> 16, b & 0xFFFF);
    (ah * bh, ah * bl + al * bh + ((al * bl) >> 16))
}

/// [`mul_u31_high`] from 16-bit halves (`a = ah 2^16 + al`, `b = bh 2^16 +
/// bl`): `ah bh + floor(mid / 2^16)` with `mid = ah bl + al bh + floor(al
/// bl / 2^16)`, which for factors below 2^31 fits one word, no carries.
#[inline(always)]
pub fn mul_u31_high_split(a: u32, b: u32) -> u32 {
    let (high, mid) = u31_partial_products(a, b);
    high + (mid >> 16)
}

/// [`mul_u31_shr31`] from 16-bit halves, as [`mul_u31_high_split`]:
/// `2 ah bh + floor(mid / 2^15)`, where `2 ah bh < 2^31` and `mid >> 15 <
/// 2^17`.
#[inline(always)]
pub fn mul_u31_shr31_split(a: u32, b: u32) -> u32 {
    let (high, mid) = u31_partial_products(a, b);
    2 * high + (mid >> 15)
}

/// `v >> shift` (arithmetic, `shift < 64`). On ARMv6-M a 64-bit shift by a
/// variable amount is a library call; there it is built from 32-bit shifts
/// of the two words (a few instructions). The same result everywhere.
#[inline(always)]
pub fn shr_i64(v: i64, shift: u32) -> i64 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        shr_i64_split(v, shift)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        v >> shift
    }
}

/// `(v + 2^(shift - 1)) >> shift`, `v / 2^shift` rounded to nearest (ties
/// up), for `1 <= shift < 64`. On ARMv6-M [`shr_round_i64_split`], which
/// builds no 64-bit constant by a variable shift (a library call there);
/// elsewhere the plain sum and shift, which is shorter there. The same
/// result everywhere.
#[inline(always)]
pub fn shr_round_i64(v: i64, shift: u32) -> i64 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        shr_round_i64_split(v, shift)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        (v + (1 << (shift - 1))) >> shift
    }
}

/// [`shr_round_i64`] as `((v >> (shift - 1)) + 1) >> 1`: with
/// `v = a 2^(shift-1) + r`, `0 <= r < 2^(shift-1)`, both are
/// `floor((a + 1) / 2)`, and `a` is one [`shr_i64_split`].
#[inline(always)]
pub fn shr_round_i64_split(v: i64, shift: u32) -> i64 {
    (shr_i64_split(v, shift - 1) + 1) >> 1
}

/// [`shr_i64`] from 32-bit words.
#[inline(always)]
pub fn shr_i64_split(v: i64, shift: u32) -> i64 {
    let (hi, lo) = ((v >> 32) as i32, v as u32);
    if shift >= 32 {
        i64::from(hi >> (shift - 32))
    } else if shift == 0 {
        v
    } else {
        let low = (lo >> shift) | ((hi as u32) << (32 - shift));
        (i64::from(hi >> shift) << 32) | i64::from(low)
    }
}

/// `a * b` modulo 2^64 (wrapping), for an `i64` plane value times a small
/// step count: the low word's product exactly ([`mul_u32`]) plus the high
/// word's, shifted, so no 64 x 64 multiply (a library call on a Cortex-M0).
#[inline(always)]
pub fn mul_i64_i32_wrapping(a: i64, b: i32) -> i64 {
    let lo = mul_u32(a as u32, b as u32) as i64;
    // (a_lo + 2^32 a_hi) b = a_lo b + 2^32 (a_hi b), where `b as u32` is
    // `b + 2^32` for negative b: that adds 2^32 a_lo, removed below.
    let hi = ((a >> 32) as i32).wrapping_mul(b);
    let fix = if b < 0 { a as u32 } else { 0 };
    lo.wrapping_add(i64::from(hi.wrapping_sub(fix as i32)) << 32)
}

/// `a * b` from 16-bit halves: with `a = ah 2^16 + al` (`ah` signed, `al`
/// in `0..2^16`) and likewise `b`, `ab = ah bh 2^32 + (ah bl + al bh) 2^16 +
/// al bl`, where `|ah bh| <= 2^30`, `|ah bl|, |al bh| < 2^31` and
/// `al bl < 2^32`.
#[inline(always)]
pub fn mul_i32_split(a: i32, b: i32) -> i64 {
    let (ah, al) = (a >> 16, a & 0xFFFF);
    let (bh, bl) = (b >> 16, b & 0xFFFF);
    let low = (al as u32) * (bl as u32);
    let mid = i64::from(ah * bl) + i64::from(al * bh);
    (i64::from(ah * bh) << 32) + (mid << 16) + i64::from(low)
}

/// `a * b` from 16-bit halves, unsigned: as [`mul_i32_split`] with every
/// partial product below 2^32 and their sum in a `u64`.
#[inline(always)]
pub fn mul_u32_split(a: u32, b: u32) -> u64 {
    let (ah, al) = (a >> 16, a & 0xFFFF);
    let (bh, bl) = (b >> 16, b & 0xFFFF);
    let mid = u64::from(ah * bl) + u64::from(al * bh);
    (u64::from(ah * bh) << 32) + (mid << 16) + u64::from(al * bl)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_products_are_exact() {
        let mut next = crate::math::xorshift64(0x9E37_79B9_7F4A_7C15);
        let edges = [
            0i32,
            1,
            -1,
            0xFFFF,
            0x1_0000,
            -0x1_0000,
            i32::MAX,
            i32::MIN,
            i32::MIN + 1,
        ];
        for &a in &edges {
            for &b in &edges {
                assert_eq!(mul_i32_split(a, b), i64::from(a) * i64::from(b), "{a} {b}");
                let (ua, ub) = (a as u32, b as u32);
                assert_eq!(mul_u32_split(ua, ub), u64::from(ua) * u64::from(ub));
            }
        }
        for _ in 0..1_000_000 {
            let v = next() as i64;
            let shift = (next() % 64) as u32;
            assert_eq!(shr_i64_split(v, shift), v >> shift, "{v} >> {shift}");
            let (v, shift) = (v >> 1, shift.max(1));
            assert_eq!(
                shr_round_i64_split(v, shift),
                (v + (1 << (shift - 1))) >> shift
            );
        }
        for _ in 0..1_000_000 {
            let (a, b) = (next() as i64, next() as i32);
            assert_eq!(
                mul_i64_i32_wrapping(a, b),
                a.wrapping_mul(i64::from(b)),
                "{a} {b}"
            );
        }
        for &a in &edges {
            for &b in &edges {
                let wide = i64::from(a) << 17 | 0x1234;
                assert_eq!(
                    mul_i64_i32_wrapping(wide, b),
                    wide.wrapping_mul(i64::from(b))
                );
            }
        }
        for _ in 0..1_000_000 {
            let v = next();
            let (a, b) = (v as i32, (v >> 32) as i32);
            assert_eq!(mul_i32_split(a, b), i64::from(a) * i64::from(b), "{a} {b}");
            let (ua, ub) = (a as u32, b as u32);
            assert_eq!(
                mul_u32_split(ua, ub),
                u64::from(ua) * u64::from(ub),
                "{ua} {ub}"
            );
        }
    }

    /// The two 31-bit products against the 64-bit ones at the largest
    /// halves (where the middle sum is nearest 2^32: a carry assumed away
    /// wrongly fails there), the ends of the range and a million random
    /// pairs.
    #[test]
    fn u31_products_are_exact() {
        let mut next = crate::math::xorshift64(0x2545_F491_4F6C_DD1D);
        let edges = [
            0u32,
            1,
            0xFFFF,
            0x1_0000,
            0x4000_0000,
            0x7FFF_0000,
            0x7FFF_FFFF,
        ];
        let check = |a: u32, b: u32| {
            let wide = u64::from(a) * u64::from(b);
            assert_eq!(u64::from(mul_u31_high_split(a, b)), wide >> 32, "{a} {b}");
            assert_eq!(u64::from(mul_u31_shr31_split(a, b)), wide >> 31, "{a} {b}");
        };
        for a in edges {
            for b in edges {
                check(a, b);
            }
        }
        for _ in 0..1_000_000 {
            let v = next();
            check(v as u32 >> 1, (v >> 33) as u32);
            // mul_even_u32_high's ARMv6-M form, for an even 32-bit word.
            let (even, b) = (v as u32 & !1, (v >> 33) as u32);
            let wide = u64::from(even) * u64::from(b);
            assert_eq!(u64::from(mul_u31_shr31_split(even >> 1, b)), wide >> 32);
        }
    }
}
