//! [`PixelNormal`]: the interpolated normal at a pixel, the shader's input.

use super::Direction;

/// The normal the rasterizer interpolates at a pixel, not renormalised:
/// Q15 in `i32` (32768 = 1.0), the perspective-weighted sum of the
/// triangle's vertex normals scaled so that its length is at most 1 plus
/// rounding (see `raster`'s module doc: `|n|` is within `[2^14, 2^15] |m|`
/// for the weighted mean `m` of the unit vertex normals). Short, or zero,
/// where the vertex normals nearly cancel; the shader divides by its
/// length.
///
/// That bound keeps every product the shader forms in an `i32`: the
/// squared length is below `2^31` (Q30) and a dot product with a
/// [`Direction`] at most about `2^30` (Q30, the cosine times `|n|`). A
/// `PixelNormal` is neither a Q1.14 mesh normal nor a unit direction, so
/// the shader cannot be handed either by mistake.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(transparent)]
pub struct PixelNormal([i32; 3]);

impl PixelNormal {
    /// From Q15 components of length at most 1 (plus rounding).
    #[inline(always)]
    pub(crate) const fn from_bits(n: [i32; 3]) -> Self {
        Self(n)
    }

    /// The components, Q15.
    #[inline(always)]
    pub const fn to_bits(self) -> [i32; 3] {
        self.0
    }

    /// `|n|^2` in Q30: three 32-bit multiplies, below `2^31`.
    #[inline(always)]
    pub const fn length_squared(self) -> u32 {
        let n = self.0;
        (n[0] * n[0]) as u32 + (n[1] * n[1]) as u32 + (n[2] * n[2]) as u32
    }

    /// `n . d`: Q30, the cosine with `d` times `|n|`.
    #[inline(always)]
    pub const fn dot(self, d: Direction) -> i32 {
        d.dot_q15(self.0)
    }
}
