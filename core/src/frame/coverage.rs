//! The coverage drawer: each triangle's pixels in a colour of its own, with
//! no depth test and no shading, for looking at the fill rule and at the
//! classifier's choices.

use embedded_graphics::Pixel;
use embedded_graphics::prelude::{DrawTarget, Point};

use crate::raster::RasterTriangle;
use crate::target::OutputColor;

use super::Frame;
use super::bands::BandRange;
use super::triangle::Locate;

impl<C: OutputColor> Frame<'_, '_, C> {
    /// Draws the pixels each triangle covers, with no depth test, as
    /// `color(triangle index, classed Blinn)` through `target.draw_iter`:
    /// a tool for looking at the fill rule (with `MockDisplay`, which panics
    /// when a pixel is drawn twice) and at the classifier's choices. Does
    /// not touch the counters.
    pub fn draw_coverage<D: DrawTarget<Color = C>>(
        &self,
        target: &mut D,
        mut color: impl FnMut(usize, bool) -> C,
    ) -> Result<(), D::Error> {
        let height = i32::from(self.viewport.height());
        let range = BandRange::new(0, height, height);
        let mut result = Ok(());
        let mut scratch = RasterTriangle::EMPTY;
        for (index, tri) in self.mesh.triangles().iter().enumerate() {
            let Locate::Visit { clip_bits, .. } = self.locate(tri, &range, true) else {
                continue;
            };
            self.visit(
                tri,
                clip_bits,
                &range,
                None,
                &mut scratch,
                false,
                &mut |raster, classes| {
                    // Under local lighting the classes are those of its own path.
                    let mask = match &self.shader.local {
                        None => classes.mask,
                        Some(local) => {
                            self.local_mask(tri, local, !clip_bits.is_none(), raster.area2())
                        }
                    };
                    let c = color(index, mask != 0);
                    raster.walk(0, height - 1, |x, y, _, _| {
                        if result.is_ok() {
                            result = target.draw_iter(core::iter::once(Pixel(Point::new(x, y), c)));
                        }
                    });
                },
            );
        }
        result
    }
}
