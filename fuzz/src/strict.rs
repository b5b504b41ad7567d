//! A draw target that panics on a pixel out of bounds or written twice, and
//! the one place the fuzz targets call the core's rendering API.

use core::convert::Infallible;

use embedded_graphics::Pixel;
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, PointsIter, Size};
use embedded_graphics::primitives::Rectangle;
use glisten::{
    OutputColor, Pose, ProjectedVertex, RenderBuffers, RenderError, RenderOptions, Scene, Stats,
};

/// A `width x height` image that accepts each pixel exactly once.
#[derive(Debug)]
pub struct StrictDisplay<C> {
    width: u32,
    height: u32,
    pixels: Vec<Option<C>>,
}

impl<C: Copy> StrictDisplay<C> {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![None; (width * height) as usize],
        }
    }

    fn put(&mut self, x: i32, y: i32, color: C) {
        assert!(
            x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height,
            "pixel ({x}, {y}) outside the {}x{} target",
            self.width,
            self.height
        );
        let slot = &mut self.pixels[y as usize * self.width as usize + x as usize];
        assert!(slot.is_none(), "pixel ({x}, {y}) written twice");
        *slot = Some(color);
    }

    /// Every pixel, which must all have been written.
    fn finish(self) -> Vec<C> {
        let width = self.width as usize;
        self.pixels
            .into_iter()
            .enumerate()
            .map(|(k, p)| {
                p.unwrap_or_else(|| panic!("pixel ({}, {}) never written", k % width, k / width))
            })
            .collect()
    }
}

impl<C> OriginDimensions for StrictDisplay<C> {
    fn size(&self) -> Size {
        Size::new(self.width, self.height)
    }
}

impl<C: OutputColor> DrawTarget for StrictDisplay<C> {
    type Color = C;
    type Error = Infallible;

    fn draw_iter<I: IntoIterator<Item = Pixel<C>>>(&mut self, pixels: I) -> Result<(), Infallible> {
        for Pixel(p, c) in pixels {
            self.put(p.x, p.y, c);
        }
        Ok(())
    }

    /// Exactly one colour per point of `area`.
    fn fill_contiguous<I: IntoIterator<Item = C>>(
        &mut self,
        area: &Rectangle,
        colors: I,
    ) -> Result<(), Infallible> {
        let mut colors = colors.into_iter();
        for p in area.points() {
            let c = colors.next().unwrap_or_else(|| {
                panic!("fill_contiguous of {area:?} ran out of colours at {p:?}")
            });
            self.put(p.x, p.y, c);
        }
        assert!(
            colors.next().is_none(),
            "fill_contiguous of {area:?} got too many colours"
        );
        Ok(())
    }
}

/// One frame and its counters.
#[derive(Debug)]
pub struct Rendered<C> {
    pub pixels: Vec<C>,
    pub stats: Stats,
}

/// Renders one frame of `scene` at `pose` in bands of `rows` rows into a
/// [`StrictDisplay`] through [`RenderBuffers`], with `bins` bytes of bins
/// when given, else none (every band walks every triangle). `None` if the pose is out of the core's range
/// (a documented refusal, not a failure); any other error is a failure.
pub fn render<C: OutputColor>(
    scene: &Scene<'_, C>,
    pose: &Pose,
    options: RenderOptions<C>,
    rows: u16,
    bins: Option<usize>,
) -> Result<Option<Rendered<C>>, String> {
    let viewport = scene.camera.viewport();
    let (w, h) = (viewport.width(), viewport.height());
    let pixels = usize::from(w) * usize::from(rows.clamp(1, h));
    let mut colors = vec![options.background; pixels];
    let mut depths = vec![0u16; pixels];
    let mut vertices = vec![ProjectedVertex::default(); scene.mesh.vertex_count()];
    let mut bins = vec![0u8; bins.unwrap_or(0)];
    let mut display = StrictDisplay::new(u32::from(w), u32::from(h));
    let stats = match RenderBuffers::new(&mut vertices, &mut colors, &mut depths, &mut bins).render(
        scene,
        pose,
        options,
        &mut display,
    ) {
        Ok(s) => s,
        Err(RenderError::Pose(_)) => return Ok(None),
        Err(e) => return Err(format!("render: {e}")),
    };
    Ok(Some(Rendered {
        pixels: display.finish(),
        stats,
    }))
}
