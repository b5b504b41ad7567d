//! Output: colour formats and band buffers (colour plus 16-bit depth) that
//! the frame renders into. Writing a finished band to an `embedded-graphics`
//! [`DrawTarget`](embedded_graphics::draw_target::DrawTarget), with one
//! `fill_contiguous` call, is the frame's job (`crate::frame`).
//!
//! A 240x240 Rgb565 frame rendered in bands of 16 rows needs
//! `240 * 16 * (2 + 2)` = 15 KiB for the band instead of 225 KiB for a whole
//! frame and its depth buffer; the cost is that each band walks the bins of
//! the triangle list again, and a triangle that spans several bands is set
//! up in each (see `crate::frame`).

use embedded_graphics::pixelcolor::{
    Bgr555, Bgr565, Bgr666, Bgr888, PixelColor, Rgb555, Rgb565, Rgb666, Rgb888,
};

/// A colour format the shader can write: channel depths and construction
/// from channel codes.
pub trait OutputColor: PixelColor + Copy {
    /// Largest code of the red, green and blue channels (`2^bits - 1`).
    const MAX_CODE: [u32; 3];
    /// The colour with these channel codes (each at most its `MAX_CODE`).
    fn from_codes(codes: [u32; 3]) -> Self;
    /// The channel codes of this colour.
    fn to_codes(self) -> [u32; 3];
}

macro_rules! output_color {
    ($($t:ty),*) => {$(
        impl OutputColor for $t {
            const MAX_CODE: [u32; 3] = [
                <$t>::MAX_R as u32,
                <$t>::MAX_G as u32,
                <$t>::MAX_B as u32,
            ];
            #[inline(always)]
            fn from_codes(c: [u32; 3]) -> Self {
                <$t>::new(c[0] as u8, c[1] as u8, c[2] as u8)
            }
            #[inline(always)]
            fn to_codes(self) -> [u32; 3] {
                [self.r().into(), self.g().into(), self.b().into()]
            }
        }
    )*};
}

use embedded_graphics::pixelcolor::RgbColor;
output_color!(
    Rgb555, Bgr555, Rgb565, Bgr565, Rgb666, Bgr666, Rgb888, Bgr888
);

/// Depth of an empty pixel: farther than anything drawn.
pub const DEPTH_CLEAR: u16 = u16::MAX;

/// A band of the frame in caller memory: `rows` rows of `width` pixels of
/// colour and depth, row-major.
#[derive(Debug)]
pub struct BandBuffer<'a, C> {
    pub(crate) color: &'a mut [C],
    pub(crate) depth: &'a mut [u16],
    pub(crate) width: usize,
    pub(crate) rows: usize,
}

/// Why a buffer was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum BufferError {
    /// The colour and depth slices cannot hold one row of the viewport.
    BandTooSmall {
        /// Pixels in one row.
        width: usize,
        /// Pixels in the smaller of the two slices.
        available: usize,
    },
    /// `Frame::draw_binned` was given fewer than 2 bytes of bins.
    BinsTooSmall {
        /// Bytes needed at least.
        needed: usize,
        /// Entries in the buffer.
        available: usize,
    },
    /// The vertex buffer has fewer entries than the mesh has vertices.
    VertexBufferTooSmall {
        /// Vertices in the mesh.
        needed: usize,
        /// Entries in the buffer.
        available: usize,
    },
}

impl core::fmt::Display for BufferError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Self::BandTooSmall { width, available } => write!(
                f,
                "band buffer holds {available} pixels, less than one row of {width}"
            ),
            Self::BinsTooSmall { needed, available } => write!(
                f,
                "triangle bins hold {available} bytes, at least {needed} are needed"
            ),
            Self::VertexBufferTooSmall { needed, available } => write!(
                f,
                "vertex buffer holds {available} vertices, the mesh has {needed}"
            ),
        }
    }
}

impl core::error::Error for BufferError {}

impl<'a, C: Copy> BandBuffer<'a, C> {
    /// A band over `color` and `depth` for rows of `width` pixels; its height
    /// is as many whole rows as both slices hold.
    pub fn new(color: &'a mut [C], depth: &'a mut [u16], width: u16) -> Result<Self, BufferError> {
        let width = usize::from(width);
        let available = color.len().min(depth.len());
        if width == 0 || available < width {
            return Err(BufferError::BandTooSmall { width, available });
        }
        Ok(Self {
            color,
            depth,
            width,
            rows: available / width,
        })
    }

    /// Rows the band holds.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The colours of the first `rows` rows, row-major.
    pub fn colors(&self, rows: usize) -> &[C] {
        &self.color[..rows.min(self.rows) * self.width]
    }

    /// Fills the first `rows` rows with `background` and clears their depth.
    pub(crate) fn clear(&mut self, rows: usize, background: C) {
        let n = rows.min(self.rows) * self.width;
        self.color[..n].fill(background);
        self.depth[..n].fill(DEPTH_CLEAR);
    }
}

/// Static storage for a band of `PIXELS` pixels (width times band height),
/// for targets without a heap.
#[derive(Debug)]
pub struct BandStorage<C, const PIXELS: usize> {
    /// Colours.
    pub color: [C; PIXELS],
    /// Depths.
    pub depth: [u16; PIXELS],
}

impl<C: Copy, const PIXELS: usize> BandStorage<C, PIXELS> {
    /// Storage filled with `fill`.
    pub const fn new(fill: C) -> Self {
        Self {
            color: [fill; PIXELS],
            depth: [DEPTH_CLEAR; PIXELS],
        }
    }

    /// A band over this storage for rows of `width` pixels.
    pub fn band(&mut self, width: u16) -> Result<BandBuffer<'_, C>, BufferError> {
        BandBuffer::new(&mut self.color, &mut self.depth, width)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_depths() {
        assert_eq!(Rgb565::MAX_CODE, [31, 63, 31]);
        assert_eq!(Rgb888::MAX_CODE, [255, 255, 255]);
        assert_eq!(Bgr666::MAX_CODE, [63, 63, 63]);
        assert_eq!(Rgb565::from_codes([31, 0, 7]), Rgb565::new(31, 0, 7));
    }

    #[test]
    fn band_rows_and_errors() {
        let mut c = [Rgb565::BLACK; 100];
        let mut d = [0u16; 90];
        let band = BandBuffer::new(&mut c, &mut d, 20).unwrap();
        assert_eq!(band.rows(), 4);
        let mut c = [Rgb565::BLACK; 10];
        let mut d = [0u16; 10];
        assert_eq!(
            BandBuffer::new(&mut c, &mut d, 20).unwrap_err(),
            BufferError::BandTooSmall {
                width: 20,
                available: 10
            }
        );
    }
}
