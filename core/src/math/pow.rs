//! `cos^n` in fixed point without floats: repeated squaring of the complement.
//!
//! Near the highlight `c` is close to 1, where `c^n` is most sensitive to
//! rounding, so the routine works on `d = 1 - c` (Q30 in a `u32`) instead of
//! `c`, using
//!
//! ```text
//! (1 - d)^2        = 1 - (2d - d^2)
//! (1 - a)(1 - b)   = 1 - (a + b - ab)
//! ```
//!
//! with every product floored exactly (`mul_q30`). Both steps are monotone in their
//! inputs (`2d - floor(d^2)` never decreases as `d` grows by one, for
//! `d <= 1`), so [`pow_q30`] is monotone non-decreasing in `c`: this is what
//! lets the cut-off be found by bisection and makes "`c` below the cut-off"
//! equivalent to "specular term below the error budget". The cost is
//! `floor(log2 n) + popcount(n) - 1` multiplies.
//!
//! Error bound: each floored product is off by less than one Q30 unit, and an
//! error in `d` at most doubles through a squaring, so the complement is off
//! by less than `2n` units: `|pow_q30(c, n) - (c/2^30)^n * 2^30| < 2n + 1`
//! (asserted by the tests against f64 for n in 1..=2048), i.e. at most 4e-6
//! for n = 2048, far below an 8-bit LSB (3.9e-3).

use super::Q30_ONE;

/// Largest shininess exponent the renderer accepts.
pub const MAX_SHININESS: u16 = 2048;

/// `(c / 2^30)^n * 2^30` for a cosine `c` in Q30 (values above 1.0 are
/// treated as 1.0) and any `n` (0 gives 1.0). See the module doc for the
/// error bound and monotonicity.
///
/// The squarings up to `n`'s lowest set bit run alone: there the product
/// so far is 1.0, whose complement 0 would combine with `base` to `base`
/// exactly, so that combine and those squarings' bit tests are skipped (the
/// same integers; on the M4F 0.6% of the demo's adaptive frame and 1.8% of
/// its blinn frame).
#[inline]
pub fn pow_q30(c: u32, n: u16) -> u32 {
    if n == 0 {
        return Q30_ONE;
    }
    let mut base = Q30_ONE - c.min(Q30_ONE); // complement of c^(2^k)
    let mut e = n;
    // Up to n's lowest set bit the product so far is 1.0, whose complement
    // 0 combines with `base` to `base` exactly: squarings alone.
    while e & 1 == 0 {
        base = square(base);
        e >>= 1;
    }
    let mut acc = base; // complement of the product so far
    e >>= 1;
    while e != 0 {
        base = square(base);
        if e & 1 != 0 {
            acc = combine(acc, base);
        }
        e >>= 1;
    }
    Q30_ONE - acc
}

/// Complement of `(1 - d)^2`: `2d - d^2`, in `[0, 2^30]` for `d` in `[0, 2^30]`.
#[inline(always)]
fn square(d: u32) -> u32 {
    2 * d - mul_q30(d, d)
}

/// Complement of `(1 - a)(1 - b)`: `a + b - ab`.
#[inline(always)]
fn combine(a: u32, b: u32) -> u32 {
    a + b - mul_q30(a, b)
}

/// `floor(a b / 2^30)` for `a, b <= 2^30`, exactly: on ARMv6-M (recognised
/// as in [`super::wide`]) by [`mul_q30_split`], elsewhere by the widening
/// multiply (one `UMULL` on a Cortex-M3 and up), which is shorter there.
/// Both give the same integer.
#[inline(always)]
fn mul_q30(a: u32, b: u32) -> u32 {
    #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
    {
        mul_q30_split(a, b)
    }
    #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
    {
        ((u64::from(a) * u64::from(b)) >> 30) as u32
    }
}

/// [`mul_q30`] in 32-bit multiplies (a Cortex-M0 has no 32x32 -> 64
/// multiply). With `a = ah 2^15 + al` and likewise `b`, `ab / 2^30 = ah bh +
/// (ah bl + al bh + al bl / 2^15) / 2^15`, and flooring the inner quotient
/// first does not change the outer floor. Every product and the sum stay
/// below 2^32.
#[inline(always)]
#[cfg(any(test, all(target_arch = "arm", not(target_has_atomic = "32"))))]
fn mul_q30_split(a: u32, b: u32) -> u32 {
    let (ah, al) = (a >> 15, a & 0x7FFF);
    let (bh, bl) = (b >> 15, b & 0x7FFF);
    ah * bh + ((ah * bl + al * bh + ((al * bl) >> 15)) >> 15)
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    fn exact(c: u32, n: u16) -> f64 {
        (f64::from(c) / f64::from(Q30_ONE)).powi(i32::from(n)) * f64::from(Q30_ONE)
    }

    #[test]
    fn error_bound_every_n() {
        for n in 1..=MAX_SHININESS {
            // Cosines spread over the range that matters for this n: from the
            // point where c^n is negligible up to 1.
            let span = (f64::from(Q30_ONE) * 20.0 / f64::from(n)).min(f64::from(Q30_ONE)) as u32;
            for k in 0..=40u32 {
                let c = Q30_ONE - (u64::from(span) * u64::from(k) / 40) as u32;
                let got = f64::from(pow_q30(c, n));
                let want = exact(c, n);
                assert!(
                    (got - want).abs() < 2.0 * f64::from(n) + 1.0,
                    "n={n} c={c}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn monotone_in_c_exhaustively_near_one_and_sampled_below() {
        for n in [1u16, 2, 3, 7, 8, 63, 64, 100, 511, 512, 1000, 2047, 2048] {
            let near_one = Q30_ONE - 65536;
            let mut prev = 0;
            for c in (0..near_one).step_by(4093).chain(near_one..=Q30_ONE) {
                let p = pow_q30(c, n);
                assert!(p >= prev, "n={n} c={c}: {p} < {prev}");
                prev = p;
            }
        }
    }

    #[test]
    fn the_split_product_is_the_exact_floor() {
        let mut x = 0x1234_5678u32;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x % (Q30_ONE + 1)
        };
        for _ in 0..200_000 {
            let (a, b) = (next(), next());
            let exact = ((u64::from(a) * u64::from(b)) >> 30) as u32;
            assert_eq!(mul_q30_split(a, b), exact, "{a} {b}");
        }
        for (a, b) in [
            (Q30_ONE, Q30_ONE),
            (0, Q30_ONE),
            (Q30_ONE, 1),
            (0x7FFF, 0x7FFF),
            (Q30_ONE - 1, Q30_ONE - 1),
        ] {
            assert_eq!(
                mul_q30_split(a, b),
                ((u64::from(a) * u64::from(b)) >> 30) as u32
            );
        }
    }

    /// The plain right-to-left powering, which combines at every set bit,
    /// the first time with the complement 0 of 1.0: the integers
    /// [`pow_q30`] must give.
    fn pow_by_every_bit(c: u32, n: u16) -> u32 {
        let mut base = Q30_ONE - c.min(Q30_ONE);
        let mut acc = 0u32;
        let mut e = n;
        while e != 0 {
            if e & 1 != 0 {
                acc = combine(acc, base);
            }
            base = square(base);
            e >>= 1;
        }
        Q30_ONE - acc
    }

    #[test]
    fn skipping_the_first_combine_changes_no_value() {
        let mut x = 0x2545_F491u32;
        for n in 0..=MAX_SHININESS {
            for _ in 0..64 {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                // Cosines near 1 (where the terms are large) and anywhere.
                let c = if x & 1 == 0 {
                    Q30_ONE - (x >> 12)
                } else {
                    x >> 2
                };
                assert_eq!(pow_q30(c, n), pow_by_every_bit(c, n), "n={n} c={c}");
            }
        }
    }

    #[test]
    fn exact_points() {
        assert_eq!(pow_q30(Q30_ONE, 2048), Q30_ONE);
        assert_eq!(pow_q30(u32::MAX, 7), Q30_ONE);
        assert_eq!(pow_q30(0, 1), 0);
        assert_eq!(pow_q30(0, 2048), 0);
        assert_eq!(pow_q30(Q30_ONE / 2, 1), Q30_ONE / 2);
        assert_eq!(pow_q30(Q30_ONE / 2, 2), Q30_ONE / 4);
        assert_eq!(pow_q30(Q30_ONE / 2, 0), Q30_ONE);
    }
}
