//! An in-memory `DrawTarget` and per-channel image comparison.

use embedded_graphics::pixelcolor::RgbColor;
use embedded_graphics::prelude::*;

/// A `width` x `height` image in memory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image<C> {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The pixels, row by row from the top left.
    pub pixels: Vec<C>,
    /// Pixels written more than once per frame would show up here: the
    /// renderer writes every pixel exactly once (one `fill_contiguous` per
    /// band), and `writes` counts them.
    pub writes: usize,
}

impl<C: RgbColor> Image<C> {
    /// A black image, nothing written yet.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![C::BLACK; (width * height) as usize],
            writes: 0,
        }
    }

    /// The pixel at column `x`, row `y`.
    pub fn at(&self, x: u32, y: u32) -> C {
        self.pixels[(y * self.width + x) as usize]
    }
}

impl<C: RgbColor> OriginDimensions for Image<C> {
    fn size(&self) -> Size {
        Size::new(self.width, self.height)
    }
}

impl<C: RgbColor> DrawTarget for Image<C> {
    type Color = C;
    type Error = core::convert::Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<C>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Self::Error> {
        for Pixel(p, c) in pixels {
            assert!(
                p.x >= 0 && p.y >= 0 && (p.x as u32) < self.width && (p.y as u32) < self.height,
                "pixel {p:?} outside the {}x{} target",
                self.width,
                self.height
            );
            self.pixels[(p.y as u32 * self.width + p.x as u32) as usize] = c;
            self.writes += 1;
        }
        Ok(())
    }
}

/// Channel codes of a colour.
pub fn channels<C: RgbColor>(c: C) -> [i32; 3] {
    [i32::from(c.r()), i32::from(c.g()), i32::from(c.b())]
}

/// Largest per-channel difference between two images, in LSBs, and the
/// number of pixels that differ at all.
pub fn max_difference<C: RgbColor>(a: &Image<C>, b: &Image<C>) -> (i32, usize) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut worst = 0;
    let mut differing = 0;
    for (&p, &q) in a.pixels.iter().zip(&b.pixels) {
        let d = channels(p)
            .iter()
            .zip(channels(q))
            .map(|(x, y)| (x - y).abs())
            .max()
            .unwrap_or(0);
        worst = worst.max(d);
        differing += usize::from(d > 0);
    }
    (worst, differing)
}
