//! Angles and their sine and cosine in fixed point, so a pose can change every
//! frame without floats.

/// An angle in binary angle units: 65536 units make a full turn, so angles
/// wrap naturally and one unit is 0.0055 degrees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Angle(pub u16);

impl Angle {
    /// Zero.
    pub const ZERO: Self = Self(0);

    /// An angle of a whole number of degrees (any sign; wraps).
    pub const fn from_degrees(deg: i32) -> Self {
        // 65536 / 360 = 2^16 / 360; multiply first, round to nearest.
        let units = (deg as i64 * 65536 + 180 * deg.signum() as i64) / 360;
        Self(units as u16)
    }

    /// `numerator / denominator` of a full turn, rounded to nearest (for
    /// frame `i` of a turntable of `n` frames: `Angle::from_turns(i, n)`).
    /// A zero denominator gives zero.
    pub const fn from_turns(numerator: u32, denominator: u32) -> Self {
        if denominator == 0 {
            return Self::ZERO;
        }
        let units = ((numerator as u64 % denominator as u64) * 65536 + denominator as u64 / 2)
            / denominator as u64;
        Self(units as u16)
    }

    /// The sum of two angles, wrapping at a full turn.
    pub const fn wrapping_add(self, other: Self) -> Self {
        Self(self.0.wrapping_add(other.0))
    }

    /// `(sin, cos)` in Q30.
    ///
    /// The argument is reduced to `[0, pi/4]` by octant symmetry and the Taylor
    /// series is summed to the x^9 (sine) and x^10 (cosine) terms in `i64`
    /// Q30; the truncation error is below 2e-9 and the result is within
    /// 4 LSB of Q30 (4e-9) of the exact value, which `trig_table` checks. Exact
    /// at multiples of 90 degrees.
    pub fn sin_cos(self) -> (i32, i32) {
        const ONE: i64 = 1 << 30;
        // pi/2 in Q46 (pi/2 * 2^46, rounded).
        const HALF_PI_Q46: i64 = 110_534_964_875_444;
        let quadrant = self.0 >> 14;
        let mut x = i64::from(self.0 & 0x3FFF); // [0, 2^14): a quarter turn
        let swap = x > 1 << 13;
        if swap {
            x = (1 << 14) - x;
        }
        // theta in Q30: x / 2^14 * pi/2.
        let t = (x * HALF_PI_Q46 + (1 << 29)) >> 30;
        let mul = |a: i64, b: i64| (a * b + (1 << 29)) >> 30;
        let t2 = mul(t, t);
        // Horner forms of the Taylor series.
        let mut s = ONE - t2 / 72;
        s = ONE - mul(t2, s) / 42;
        s = ONE - mul(t2, s) / 20;
        s = ONE - mul(t2, s) / 6;
        let s = mul(t, s);
        let mut c = ONE - t2 / 90;
        c = ONE - mul(t2, c) / 56;
        c = ONE - mul(t2, c) / 30;
        c = ONE - mul(t2, c) / 12;
        c = ONE - mul(t2, c) / 2;
        let (s, c) = if swap { (c, s) } else { (s, c) };
        let (s, c) = (s as i32, c as i32);
        match quadrant {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    #[test]
    fn trig_table() {
        // Every 7th unit over a full turn against f64.
        let mut worst = 0f64;
        for u in (0..=u16::MAX)
            .step_by(7)
            .chain([16384, 32768, 49152, 65535])
        {
            let (s, c) = Angle(u).sin_cos();
            let a = f64::from(u) / 65536.0 * core::f64::consts::TAU;
            let es = (f64::from(s) - a.sin() * 2f64.powi(30)).abs();
            let ec = (f64::from(c) - a.cos() * 2f64.powi(30)).abs();
            worst = worst.max(es).max(ec);
        }
        assert!(worst <= 4.0, "worst error {worst} LSB of Q30");
        assert_eq!(Angle(0).sin_cos(), (0, 1 << 30));
        assert_eq!(Angle(16384).sin_cos(), (1 << 30, 0));
        assert_eq!(Angle(32768).sin_cos(), (0, -(1 << 30)));
        assert_eq!(Angle(49152).sin_cos(), (-(1 << 30), 0));
    }

    #[test]
    fn degrees_and_turns() {
        assert_eq!(Angle::from_degrees(90), Angle(16384));
        assert_eq!(Angle::from_degrees(-90), Angle(49152));
        assert_eq!(Angle::from_degrees(360), Angle(0));
        assert_eq!(Angle::from_degrees(45), Angle(8192));
        assert_eq!(Angle::from_turns(1, 4), Angle(16384));
        assert_eq!(Angle::from_turns(5, 4), Angle(16384));
        assert_eq!(Angle::from_turns(1, 0), Angle(0));
        assert_eq!(Angle::from_turns(1, 36), Angle(1820));
    }
}
