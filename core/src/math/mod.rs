//! Fixed-point scalars and vectors: the number formats every later stage uses.
//!
//! | quantity | type | format |
//! |---|---|---|
//! | positions, pose | [`Vec3`] of [`I16F16`] | 16.16 |
//! | vertex normals (in the mesh) | [`Normal`] | Q1.14 in `i16`: 1.0 = 16384 |
//! | light, half and viewer vectors, spot axes, per frame | [`Direction`] | Q15 in `i32`: 1.0 = 32768 |
//! | interpolated normals, per pixel | [`PixelNormal`] | Q15 in `i32`, length at most 1 |
//! | cosines, `pow` | `u32` / `i32` | Q30: 1.0 = 2^30 |
//! | rotations | [`Rotation`] | Q30 in `i32` |
//! | intensities, per channel | [`Intensity`] | Q16 in `u32`: 1.0 = full scale = 65536 |
//! | diffuse and specular factors | [`Q12`] | Q12 in `u32`: 1.0 = 4096, below 16 |
//!
//! Products of two Q15 values are Q30 and fit an `i32` as long as the vectors
//! have length at most 1 (plus rounding), which is why the per-pixel path can
//! stay in 32-bit arithmetic on a Cortex-M0. Wider products are written out as
//! `i64` where they are needed.

mod direction;
// Set-up only: the constructors' float helpers.
pub mod clz;
#[allow(clippy::float_arithmetic)]
pub(crate) mod float;
mod intensity;
mod pixel_normal;
pub mod pow;
pub mod recip;
pub mod rsqrt;
pub mod trig;
pub mod wide;

pub use direction::Direction;
pub use fixed::types::I16F16;
pub use intensity::Intensity;
pub use pixel_normal::PixelNormal;

/// Marsaglia's xorshift64 (shifts 13, 7, 17) from `seed`: the unit tests'
/// deterministic stream of random words.
#[cfg(test)]
pub(crate) fn xorshift64(mut seed: u64) -> impl FnMut() -> u64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    }
}

/// 1.0 in Q1.14 (vertex normals).
pub const Q14_ONE: i32 = 1 << 14;
/// 1.0 in Q15 (per-frame light and half vectors, interpolated normals).
pub const Q15_ONE: i32 = 1 << 15;
/// 1.0 in Q30 (cosines and `pow`).
pub const Q30_ONE: u32 = 1 << 30;

/// A light's diffuse or specular factor for one channel (`Il kd C` or
/// `Il ks`), in Q12: 4096 = 1.0, at most `0xFFFF` (below 16). Its one
/// use is to scale a Q16 [`Intensity`] ([`Intensity::scale`]), so a factor
/// cannot be added to an intensity or taken for another format by mistake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(transparent)]
pub struct Q12(u32);

impl Q12 {
    /// Zero.
    pub const ZERO: Self = Self(0);

    /// The factor with these bits (`bits / 4096`); `None` above `0xFFFF`.
    pub const fn from_bits(bits: u32) -> Option<Self> {
        if bits > 0xFFFF {
            None
        } else {
            Some(Self(bits))
        }
    }

    /// [`Self::from_bits`] for bits the caller has checked (at most
    /// `0xFFFF`).
    pub(crate) const fn from_checked_bits(bits: u32) -> Self {
        Self(bits)
    }

    /// Its bits: the factor times 4096.
    #[inline(always)]
    pub const fn to_bits(self) -> u32 {
        self.0
    }
}

/// A point or direction in model or view space, in 16.16 fixed point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Vec3 {
    /// x component.
    pub x: I16F16,
    /// y component.
    pub y: I16F16,
    /// z component.
    pub z: I16F16,
}

impl Vec3 {
    /// The origin.
    pub const ZERO: Self = Self::from_bits(0, 0, 0);

    /// A vector from its three components.
    pub const fn new(x: I16F16, y: I16F16, z: I16F16) -> Self {
        Self { x, y, z }
    }

    /// A vector from the raw 16.16 bits of its components (`65536` is 1.0), for
    /// meshes stored as `const` data.
    pub const fn from_bits(x: i32, y: i32, z: i32) -> Self {
        Self::new(
            I16F16::from_bits(x),
            I16F16::from_bits(y),
            I16F16::from_bits(z),
        )
    }

    /// The raw 16.16 bits of the three components.
    pub const fn to_bits(self) -> [i32; 3] {
        [self.x.to_bits(), self.y.to_bits(), self.z.to_bits()]
    }
}

#[cfg(feature = "defmt")]
impl defmt::Format for Vec3 {
    fn format(&self, f: defmt::Formatter<'_>) {
        let [x, y, z] = self.to_bits();
        defmt::write!(f, "Vec3({=i32}, {=i32}, {=i32} in 16.16)", x, y, z);
    }
}

/// A unit vertex normal in Q1.14: each component is an `i16` with 1.0 = 16384.
///
/// Meshes only accept normals whose squared length is within
/// [`Normal::UNIT_TOLERANCE`] of 1, so the renderer can rely on it; build them
/// with [`Normal::from_direction`] (exact integer normalisation) or take the
/// output of [`crate::setup::normals`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Normal {
    /// x component, Q1.14.
    pub x: i16,
    /// y component, Q1.14.
    pub y: i16,
    /// z component, Q1.14.
    pub z: i16,
}

impl Normal {
    /// +Z, the fallback normal for a vertex with no well-defined normal.
    pub const PLUS_Z: Self = Self::from_bits(0, 0, Q14_ONE as i16);

    /// Largest accepted deviation of `|N|^2` from 1, in Q28 units (2^-11, so
    /// `|N|` is within 0.025% of 1). Rounding a unit vector to Q1.14 moves
    /// `|N|^2` by at most about 2^-13.
    pub const UNIT_TOLERANCE: i32 = 1 << 17;

    /// A normal from raw Q1.14 components (16384 is 1.0).
    pub const fn from_bits(x: i16, y: i16, z: i16) -> Self {
        Self { x, y, z }
    }

    /// The components widened to `i32`, still Q1.14.
    pub const fn to_i32(self) -> [i32; 3] {
        [self.x as i32, self.y as i32, self.z as i32]
    }

    /// `|N|^2` in Q28.
    pub const fn length_squared(self) -> i32 {
        let [x, y, z] = self.to_i32();
        x * x + y * y + z * z
    }

    /// Whether `|N|^2` is within [`Self::UNIT_TOLERANCE`] of 1.
    pub const fn is_unit(self) -> bool {
        let d = self.length_squared() - (1 << 28);
        -Self::UNIT_TOLERANCE <= d && d <= Self::UNIT_TOLERANCE
    }

    /// The unit normal along an integer direction (any scale), rounded to
    /// Q1.14 with an exact integer square root; `None` for the zero vector.
    ///
    /// Each component is within 0.5 LSB of the exact unit vector's, so the
    /// result always satisfies [`Self::is_unit`].
    pub fn from_direction(d: [i64; 3]) -> Option<Self> {
        let q = normalize_rounded(d, 14)?;
        Some(Self::from_bits(q[0] as i16, q[1] as i16, q[2] as i16))
    }
}

/// `d / |d| * 2^frac_bits`, each component rounded to nearest (ties away from
/// zero); `None` for the zero vector. Exact integer arithmetic: the vector is
/// first scaled so its largest component is in `[2^29, 2^30)`, which keeps the
/// squares in a `u64` and loses at most 2^-29 relative before the rounding.
fn normalize_rounded(d: [i64; 3], frac_bits: u32) -> Option<[i64; 3]> {
    let max = d.iter().map(|c| c.unsigned_abs()).max().unwrap_or(0);
    if max == 0 {
        return None;
    }
    let bits = 64 - max.leading_zeros();
    let v = d.map(|c| {
        if bits > 30 {
            c >> (bits - 30)
        } else {
            c << (30 - bits)
        }
    });
    let len2: u64 = v.iter().map(|&c| (c * c) as u64).sum();
    // len >= 2^29 because the largest component is >= 2^29.
    let len = len2.isqrt() as i64;
    Some(v.map(|c| {
        let r = ((c.abs() << frac_bits) + len / 2) / len;
        if c < 0 { -r } else { r }
    }))
}

/// A rotation matrix in Q30 (row-major, `i32` entries; 1.0 = 2^30).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Rotation(pub [[i32; 3]; 3]);

impl Rotation {
    /// The identity.
    pub const IDENTITY: Self = Self([
        [Q30_ONE as i32, 0, 0],
        [0, Q30_ONE as i32, 0],
        [0, 0, Q30_ONE as i32],
    ]);

    /// Rotation about +Y (the vertical axis) by `angle`, counter-clockwise seen
    /// from above.
    pub fn about_y(angle: trig::Angle) -> Self {
        let (s, c) = angle.sin_cos();
        Self([[c, 0, s], [0, Q30_ONE as i32, 0], [-s, 0, c]])
    }

    /// Rotation about +X by `angle`, right-handed (+Y turns towards +Z).
    pub fn about_x(angle: trig::Angle) -> Self {
        let (s, c) = angle.sin_cos();
        Self([[Q30_ONE as i32, 0, 0], [0, c, -s], [0, s, c]])
    }

    /// Rotation about +Z by `angle`, right-handed.
    pub fn about_z(angle: trig::Angle) -> Self {
        let (s, c) = angle.sin_cos();
        Self([[c, -s, 0], [s, c, 0], [0, 0, Q30_ONE as i32]])
    }

    /// The product `self * rhs` (apply `rhs` first), rounded to nearest.
    pub fn then_after(self, rhs: Self) -> Self {
        let mut out = [[0i32; 3]; 3];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                let sum: i64 = (0..3)
                    .map(|k| i64::from(self.0[i][k]) * i64::from(rhs.0[k][j]))
                    .sum();
                *cell = ((sum + (1 << 29)) >> 30) as i32;
            }
        }
        Self(out)
    }

    /// `self^T * v`: takes a view-space direction into model space. `v` in
    /// any integer format; the result is in the same format, rounded.
    pub fn transpose_apply(self, v: [i32; 3]) -> [i32; 3] {
        core::array::from_fn(|j| {
            let sum: i64 = (0..3)
                .map(|k| i64::from(self.0[k][j]) * i64::from(v[k]))
                .sum();
            ((sum + (1 << 29)) >> 30) as i32
        })
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    #[test]
    fn q12_factors() {
        assert_eq!(Q12::from_bits(0x1_0000), None);
        assert_eq!(Q12::from_bits(0xFFFF).map(Q12::to_bits), Some(0xFFFF));
        assert_eq!(Q12::ZERO.to_bits(), 0);
    }

    #[test]
    fn from_direction_is_unit_and_rounds_each_component() {
        let cases: [[i64; 3]; 6] = [
            [1, 0, 0],
            [0, -5, 0],
            [1, 1, 1],
            [3, -4, 12],
            [i64::from(i32::MAX), 7, -9],
            [-1_000_000_007, 3, 999_999_999],
        ];
        for d in cases {
            let n = Normal::from_direction(d).unwrap();
            assert!(n.is_unit(), "{d:?} -> {n:?}");
            let len = (d.iter().map(|&c| (c as f64) * (c as f64)).sum::<f64>()).sqrt();
            for (q, c) in n.to_i32().iter().zip(d) {
                let exact = c as f64 / len * 16384.0;
                assert!(
                    (*q as f64 - exact).abs() <= 0.5 + 1e-6,
                    "{d:?}: {q} vs {exact}"
                );
            }
        }
        assert_eq!(Normal::from_direction([0, 0, 0]), None);
    }

    #[test]
    fn rotation_products_compose() {
        // 22.5 degrees is exact in binary angle units.
        let a = trig::Angle(4096);
        let r = Rotation::about_y(a).then_after(Rotation::about_y(a));
        let r45 = Rotation::about_y(trig::Angle(8192));
        for i in 0..3 {
            for j in 0..3 {
                assert!((r.0[i][j] - r45.0[i][j]).abs() <= 4, "{r:?} vs {r45:?}");
            }
        }
        let v = Rotation::about_x(trig::Angle::from_degrees(90)).transpose_apply([0, 0, 32768]);
        assert_eq!(v, [0, 32768, 0]);
    }
}
