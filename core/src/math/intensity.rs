//! [`Intensity`]: a linear intensity of one colour channel in Q16, what the
//! shader accumulates and rounds to an output code.

use super::Q12;

/// A linear intensity of one colour channel in Q16: 65536 = full scale.
///
/// The shader sums an ambient term and each light's diffuse and specular
/// terms into one per channel, unsaturated, and saturates at full scale only
/// when it rounds the sum to a code ([`Self::to_code`]): the terms are all
/// non-negative, so that is the same as saturating each addition. Each term
/// is at most 16 full scale (2^20: the ambient term, or a factor below 16,
/// [`Q12`], times a cosine at most 1), and a sum has at most
/// `1 + 2 MAX_LIGHTS` of them, so it stays below 2^24 and `+` cannot
/// overflow.
///
/// Only the operations with a meaning in Q16 are provided: a sum of
/// intensities, a [`Q12`] factor times a fraction of full scale
/// ([`Self::scale`]) and the rounding to a code, so an intensity cannot be
/// added to a factor or a cosine by mistake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(transparent)]
pub struct Intensity(u32);

impl Intensity {
    /// Zero.
    pub const ZERO: Self = Self(0);
    /// Full scale, 1.0: the brightest code.
    pub const FULL: Self = Self(1 << 16);

    /// The intensity with these bits (`bits / 65536` of full scale).
    #[inline(always)]
    pub const fn from_bits(bits: u32) -> Self {
        Self(bits)
    }

    /// Its bits: the intensity times 65536.
    #[inline(always)]
    pub const fn to_bits(self) -> u32 {
        self.0
    }

    /// `self` (at most full scale: a cosine or a power of one, as a
    /// fraction of full scale) times the factor `f`, truncated: `(x f) >>
    /// 12`, below 2^32 because both are at most 2^16. A light's term.
    #[inline(always)]
    pub const fn scale(self, f: Q12) -> Self {
        Self((self.0 * f.to_bits()) >> 12)
    }

    /// Saturated at full scale and rounded to the code of a channel with
    /// `max_code = 2^bits - 1`: `(min(I, 1) max_code + 2^15) >> 16`.
    #[inline(always)]
    pub fn to_code(self, max_code: u32) -> u32 {
        (self.0.min(Self::FULL.0) * max_code + (1 << 15)) >> 16
    }
}

impl core::ops::Add for Intensity {
    type Output = Self;

    /// The sum, unsaturated (see the type's documentation for why it
    /// cannot overflow).
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        Self(self.0 + rhs.0)
    }
}

impl core::ops::AddAssign for Intensity {
    #[inline(always)]
    fn add_assign(&mut self, rhs: Self) {
        self.0 += rhs.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_sum_and_codes() {
        let max = Q12::from_bits(0xFFFF).unwrap();
        // Full scale times the largest factor: just below 16x, no overflow.
        assert_eq!(Intensity::FULL.scale(max).to_bits(), 0xFFFF << 4);
        let half = Q12::from_bits(2048).unwrap();
        assert_eq!(Intensity::from_bits(3).scale(half).to_bits(), 1); // truncated
        assert_eq!(Intensity::FULL.scale(Q12::ZERO), Intensity::ZERO);
        let mut i = Intensity::from_bits(1 << 15);
        i += Intensity::from_bits(1 << 14);
        assert_eq!(i + Intensity::ZERO, Intensity::from_bits(3 << 14));
        // Rounded to nearest; saturated at full scale.
        assert_eq!(i.to_code(31), 23); // 23.25
        assert_eq!(Intensity::FULL.to_code(255), 255);
        assert_eq!(Intensity::from_bits(5 << 16).to_code(255), 255);
        assert_eq!(Intensity::ZERO.to_code(63), 0);
    }
}
