//! A [`DrawTarget`] that checksums the frame instead of showing it: CRC-32
//! of the `Rgb565` pixels in row order.
//!
//! The CRC is CRC-32/ISO-HDLC (the zlib and PNG one: reflected polynomial
//! `0xEDB88320`, initial value and final XOR `0xFFFFFFFF`) over each pixel's
//! 16-bit raw value, most significant byte first, as an SPI display receives
//! it. It runs two bytes a step with two 256-entry tables (2 KB of flash).
//!
//! The renderer writes each band with one `fill_contiguous` over the band's
//! full-width rectangle, top to bottom; this target accepts exactly that, so
//! a frame that is not written once, in order and whole, fails
//! ([`CrcError`]) instead of giving a plausible checksum.
//!
//! This file is shared: the firmware uses it as a module, and the host test
//! `tests/firmware_crc.rs` includes it, so both sides checksum with the same
//! code.

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::pixelcolor::raw::{RawData, RawU16};
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Pixel, Size};
use embedded_graphics::primitives::Rectangle;

/// Reflected CRC-32 polynomial.
const POLY: u32 = 0xEDB8_8320;

/// `T[0][b]`: the CRC register after shifting byte `b` through it;
/// `T[1][b]`: the same followed by one zero byte (slicing by two).
const TABLES: [[u32; 256]; 2] = {
    let mut t = [[0u32; 256]; 2];
    let mut b = 0;
    while b < 256 {
        let mut c = b as u32;
        let mut k = 0;
        while k < 8 {
            c = if c & 1 != 0 { (c >> 1) ^ POLY } else { c >> 1 };
            k += 1;
        }
        t[0][b] = c;
        b += 1;
    }
    let mut b = 0;
    while b < 256 {
        let c = t[0][b];
        t[1][b] = (c >> 8) ^ t[0][(c & 0xFF) as usize];
        b += 1;
    }
    t
};

/// A running CRC-32/ISO-HDLC.
#[derive(Clone, Copy, Debug)]
pub struct Crc32 {
    /// The register (before the final XOR).
    state: u32,
}

impl Crc32 {
    /// The CRC of no bytes so far.
    pub const fn new() -> Self {
        Self { state: !0 }
    }

    /// Adds the two bytes of `v`, most significant first.
    #[inline]
    pub fn push_u16_be(&mut self, v: u16) {
        // Byte-swapped into the reflected register: the high byte enters first.
        let x = self.state ^ u32::from(v.swap_bytes());
        self.state =
            TABLES[1][(x & 0xFF) as usize] ^ TABLES[0][((x >> 8) & 0xFF) as usize] ^ (x >> 16);
    }

    /// The CRC of everything pushed so far.
    pub const fn value(&self) -> u32 {
        !self.state
    }
}

impl Default for Crc32 {
    fn default() -> Self {
        Self::new()
    }
}

/// Why a [`CrcDisplay`] refused a drawing operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrcError {
    /// A single pixel or an iterator of pixels: only whole rows are accepted.
    NotRowOrder,
    /// A rectangle that is not full width, or does not start at the next row
    /// to be written.
    OutOfOrder {
        /// The row the display expected next.
        expected_row: u32,
        /// The area it was given.
        area: Rectangle,
    },
    /// More or fewer colours than the rectangle has pixels.
    WrongLength,
}

/// A display of `size` pixels that keeps the CRC-32 of what it is sent in
/// row order (see the module doc).
#[derive(Clone, Copy, Debug)]
pub struct CrcDisplay {
    size: Size,
    next_row: u32,
    crc: Crc32,
}

impl CrcDisplay {
    /// An empty display of `size` pixels.
    pub const fn new(size: Size) -> Self {
        Self {
            size,
            next_row: 0,
            crc: Crc32::new(),
        }
    }

    /// The CRC of the frame, once every row has been written; `None` before.
    pub fn frame_crc(&self) -> Option<u32> {
        (self.next_row == self.size.height).then(|| self.crc.value())
    }
}

impl OriginDimensions for CrcDisplay {
    fn size(&self) -> Size {
        self.size
    }
}

impl DrawTarget for CrcDisplay {
    type Color = Rgb565;
    type Error = CrcError;

    fn draw_iter<I>(&mut self, _pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        Err(CrcError::NotRowOrder)
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Self::Color>,
    {
        let full_width = area.top_left.x == 0 && area.size.width == self.size.width;
        let in_order = i64::from(area.top_left.y) == i64::from(self.next_row);
        let rows = area.size.height;
        if !full_width || !in_order || rows > self.size.height - self.next_row {
            return Err(CrcError::OutOfOrder {
                expected_row: self.next_row,
                area: *area,
            });
        }
        let pixels = area.size.width.saturating_mul(rows);
        let mut colors = colors.into_iter();
        let mut count = 0u32;
        for color in colors.by_ref().take(pixels as usize) {
            self.crc.push_u16_be(RawU16::from(color).into_inner());
            count += 1;
        }
        if count != pixels || colors.next().is_some() {
            return Err(CrcError::WrongLength);
        }
        self.next_row += rows;
        Ok(())
    }
}
