//! [`Direction`]: a unit vector in Q15, the per-frame form of the light,
//! half and viewer vectors and a spot's axis.

use super::{Q15_ONE, normalize_rounded};

/// A unit direction in Q15: each component an `i32` with 1.0 = 32768, or
/// the zero vector where there is no direction (a half vector `H` with
/// `L = -V`, a light with no model-space direction).
///
/// Built by [`Direction::normalize`], each component is within 0.5 LSB of
/// the exact unit vector's (within 1 LSB when rounded from a Q30 unit
/// vector inside the crate), so `|d|` is within `sqrt(3) 2^-15` of 1 and
/// every component within `32768 + 1`. That keeps each product this type
/// forms in an `i32` with a Cortex-M0's 32-bit multiply: the dot product
/// with a vector of length at most 1 (plus rounding) is at most about
/// `2^30 (1 + 2^-13)` in Q30, or `2^29 (1 + 2^-13)` in Q29.
///
/// Its products say their formats: [`Self::dot_q15`] against a Q15 vector
/// is Q30 (a cosine), [`Self::dot_q14`] against a Q1.14 normal Q29, and
/// a `Direction` is not an `[i32; 3]`, so a Q15 direction cannot be taken
/// for a Q1.14 normal or a Q30 vector by mistake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(transparent)]
pub struct Direction([i32; 3]);

impl Direction {
    /// No direction: the zero vector, whose every product is 0.
    pub const ZERO: Self = Self([0; 3]);
    /// +Z, towards a viewer at infinity in view space.
    pub const PLUS_Z: Self = Self([0, 0, Q15_ONE]);

    /// The unit vector along `v` (any integer scale), each component
    /// rounded to within 0.5 LSB of exact (exact integer arithmetic);
    /// `None` for the zero vector.
    pub fn normalize(v: [i64; 3]) -> Option<Self> {
        normalize_rounded(v, 15).map(|q| Self(q.map(|c| c as i32)))
    }

    /// A Q30 unit vector (each component within `2^-26` relative of
    /// exact) rounded to nearest Q15: each component within 1 LSB of
    /// exact. Per pixel under point and spot lights.
    #[inline(always)]
    pub(crate) fn from_q30(u: [i32; 3]) -> Self {
        Self(u.map(|c| (c + (1 << 14)) >> 15))
    }

    /// The components, Q15 (32768 = 1.0).
    #[inline(always)]
    pub const fn to_bits(self) -> [i32; 3] {
        self.0
    }

    /// The components in Q30 (`2^30` = 1.0), exactly: for sums with Q30
    /// unit vectors.
    #[inline(always)]
    pub fn to_q30(self) -> [i32; 3] {
        self.0.map(|c| c << 15)
    }

    /// `|d|^2` in Q30, exactly (within `2^-14` of 1 for a unit direction).
    #[inline(always)]
    pub fn length_squared(self) -> i64 {
        self.0.iter().map(|&c| i64::from(c) * i64::from(c)).sum()
    }

    /// `R^T self`, normalised again (the rotation rounds); `None` for zero.
    pub(crate) fn rotated_back(self, r: &super::Rotation) -> Option<Self> {
        let d = r.transpose_apply(self.0);
        Self::normalize(d.map(i64::from))
    }

    /// The half vector `normalize(self + other)` of two directions (the
    /// exact sum, rounded as [`Self::normalize`]); `None` when they are
    /// opposite (`L = -V`: no highlight).
    #[inline]
    pub fn halfway(self, other: Self) -> Option<Self> {
        Self::normalize(core::array::from_fn(|k| {
            i64::from(self.0[k]) + i64::from(other.0[k])
        }))
    }

    /// `v . d` for a Q15 vector `v` of length at most 1 (plus rounding; an
    /// interpolated normal, another direction): Q30, the cosine times `|v|`.
    /// One 32-bit multiply a component.
    #[inline(always)]
    pub const fn dot_q15(self, v: [i32; 3]) -> i32 {
        let d = self.0;
        v[0] * d[0] + v[1] * d[1] + v[2] * d[2]
    }

    /// `n . d` for a Q1.14 normal `n` (a [`super::Normal`] widened by
    /// [`super::Normal::to_i32`]): Q29, exact, at most `2^29` plus
    /// rounding.
    #[inline(always)]
    pub const fn dot_q14(self, n: [i32; 3]) -> i32 {
        let d = self.0;
        n[0] * d[0] + n[1] * d[1] + n[2] * d[2]
    }

    /// `self . other`, two directions: Q30, the cosine between them.
    #[inline(always)]
    pub const fn dot(self, other: Self) -> i32 {
        self.dot_q15(other.0)
    }

    /// `g . d` for a vector `g` in any format Q`f` (`i32` components),
    /// exactly in an `i64`: Q`f + 15`. Through [`super::wide::mul_i32`], so
    /// a Cortex-M0 needs no library call.
    #[inline(always)]
    pub fn dot_wide(self, g: [i32; 3]) -> i64 {
        let d = self.0;
        super::wide::mul_i32(g[0], d[0])
            + super::wide::mul_i32(g[1], d[1])
            + super::wide::mul_i32(g[2], d[2])
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    #[test]
    fn normalize_rounds_to_half_an_lsb() {
        let d = [3i64, -4, 12];
        let q = Direction::normalize(d).unwrap().to_bits();
        for (q, c) in q.iter().zip(d) {
            let exact = c as f64 / 13.0 * 32768.0;
            assert!((*q as f64 - exact).abs() <= 0.5 + 1e-9);
        }
        assert_eq!(Direction::normalize([0, 0, 0]), None);
        assert_eq!(
            Direction::normalize([0, 0, 1 << 40]),
            Some(Direction::PLUS_Z)
        );
    }

    #[test]
    fn products_say_their_formats() {
        let x = Direction::normalize([1, 0, 0]).unwrap();
        let d = Direction::normalize([3, -4, 12]).unwrap();
        // Q15 against Q15: Q30.
        assert_eq!(x.dot(x), 1 << 30);
        assert_eq!(d.dot_q15(x.to_bits()), d.to_bits()[0] << 15);
        // Q1.14 against Q15: Q29.
        assert_eq!(x.dot_q14([1 << 14, 0, 0]), 1 << 29);
        // Wide: Q28 against Q15, Q43.
        assert_eq!(x.dot_wide([1 << 28, 0, 0]), 1 << 43);
        assert_eq!(d.to_q30(), d.to_bits().map(|c| c << 15));
        assert!((d.length_squared() - (1 << 30)).abs() < 1 << 16);
        // Halfway between +x and +z, and none between opposites.
        let h = x.halfway(Direction::PLUS_Z).unwrap().to_bits();
        assert_eq!(h, [23170, 0, 23170]);
        let minus_x = Direction::normalize([-1, 0, 0]).unwrap();
        assert_eq!(x.halfway(minus_x), None);
        // A Q30 unit vector rounded to Q15.
        assert_eq!(Direction::from_q30([1 << 30, 0, 0]), x);
        assert_eq!(
            Direction::from_q30([(1 << 14) - 1, 1 << 14, -(1 << 14)]).to_bits(),
            [0, 1, 0]
        );
    }
}
