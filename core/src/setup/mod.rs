//! Everything built once, before the first frame: the camera, the lighting
//! (with the cut-offs), meshes and their normals. This is the only module
//! where floats are allowed (`clippy::float_arithmetic` is denied everywhere
//! else in the crate); what it produces is fixed point, and the per-frame
//! code never sees a float.
//!
//! Floats here are IEEE single precision, computed with `micromath`'s
//! software routines and the basic operations only (no fused multiply-add),
//! so the same setup gives the same bits on every target.

use core::fmt;

use micromath::F32Ext;

mod camera;
pub mod demo;
pub mod lighting;
pub mod normals;
pub mod shapes;
pub mod teapot;
mod teapot_data;

pub use lighting::{Budget, DirectionalLight, Lighting, Material};

/// Why a camera, material or light was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SetupError {
    /// The field of view is not in `[1, 170]` degrees, or makes the focal
    /// constant too large for the viewport.
    FieldOfView,
    /// `near` and `far` are not finite with `2^-8 <= near < far <= 32767`
    /// and `far / near <= 4096`.
    DepthRange,
    /// A material parameter is out of range.
    Material(&'static str),
    /// A light parameter is out of range.
    Light {
        /// Index of the light.
        index: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// More than [`crate::shade::MAX_LIGHTS`] lights.
    TooManyLights,
    /// The error budget or the explicit `q` is not positive and finite.
    Budget,
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::FieldOfView => f.write_str("field of view must be within 1..=170 degrees"),
            Self::DepthRange => f.write_str(
                "near and far must satisfy 1/256 <= near < far <= 32767 and far/near <= 4096",
            ),
            Self::Material(reason) => write!(f, "invalid material: {reason}"),
            Self::Light { index, reason } => write!(f, "invalid light {index}: {reason}"),
            Self::TooManyLights => write!(f, "at most {} lights", crate::shade::MAX_LIGHTS),
            Self::Budget => f.write_str("error budget and q must be positive and finite"),
        }
    }
}

impl core::error::Error for SetupError {}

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
