//! Float helpers for the constructors that run once, before the first
//! frame (the camera, the shading, the built-in meshes): the only place
//! besides those constructors where `clippy::float_arithmetic` is allowed.
//!
//! Floats here are IEEE single precision, computed with `micromath`'s
//! software routines and the basic operations only (no fused multiply-add),
//! so the same set-up gives the same bits on every target.

use micromath::F32Ext;

/// `x` rounded to the nearest integer (ties away from zero), saturating at
/// the `i64` range; zero for NaN.
pub(crate) fn round(x: f32) -> i64 {
    // From 2^23 up every f32 is an integer; `as` saturates (and maps NaN to
    // zero).
    if x.abs() >= 8_388_608.0 {
        return x as i64;
    }
    // `as` truncates towards zero; the fraction x - trunc(x) is exact.
    let t = x as i64;
    let fraction = x - t as f32;
    if fraction >= 0.5 {
        t + 1
    } else if fraction <= -0.5 {
        t - 1
    } else {
        t
    }
}

/// `sqrt(x)` for `x >= 0`, accurate to about 1 ulp: micromath's bit-level
/// estimate (within 5%) refined by three Newton steps `g = (g + x/g) / 2`
/// (relative error 5% -> 1.3e-3 -> 8e-7 -> f32 rounding). Basic operations
/// only, so it gives the same bits on every target. Zero for zero and for
/// negative or NaN input.
pub(crate) fn sqrt(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 {
        return 0.0;
    }
    if x == f32::INFINITY {
        return x;
    }
    let mut g = F32Ext::sqrt(x);
    for _ in 0..3 {
        g = 0.5 * (g + x / g);
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_is_within_an_ulp() {
        for x in [
            1e-38f32,
            1e-10,
            0.25,
            1.0,
            2.0,
            3.0,
            10.0,
            12345.678,
            1e30,
            f32::MAX,
        ] {
            let exact = f64::from(x).sqrt();
            let got = f64::from(sqrt(x));
            assert!(
                (got - exact).abs() <= exact * 1.2e-7,
                "{x}: {got} vs {exact}"
            );
        }
        assert_eq!(sqrt(0.0), 0.0);
        assert_eq!(sqrt(-1.0), 0.0);
        assert_eq!(sqrt(f32::NAN), 0.0);
    }

    #[test]
    fn rounding_to_integers() {
        let cases = [
            (0.49f32, 0i64),
            (0.5, 1),
            (-0.5, -1),
            (-0.49, 0),
            (2.5, 3),
            (8_388_609.0, 8_388_609),
            (16_777_216.0, 16_777_216),
            (-1e20, i64::MIN),
            (f32::NAN, 0),
        ];
        for (x, r) in cases {
            assert_eq!(round(x), r, "{x}");
        }
    }
}
