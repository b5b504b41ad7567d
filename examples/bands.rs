//! Rendering in bands into your own `DrawTarget`: here a stand-in for an SPI
//! display driver (an ST7789, say), which receives each band of the frame
//! as one rectangle of big-endian Rgb565 pixels, the way it would stream
//! them to the panel. Only the band buffer (240 x 8 pixels of colour and
//! depth: 7.5 KiB) is the renderer's RAM; the frame lives in the "panel".
//!
//! ```sh
//! cargo run --release --example bands               # writes bands.png
//! cargo run --release --example bands -- out.png
//! ```

use core::convert::Infallible;

use embedded_graphics::pixelcolor::raw::{RawU16, ToBytes};
use embedded_graphics::{pixelcolor::Rgb565, prelude::*, primitives::Rectangle};
use embedded_graphics_simulator::{OutputSettings, SimulatorDisplay};
use glisten::setup::{Budget, Material, demo, shapes};
use glisten::{BandStorage, Frame, ProjectedVertex, RenderOptions, Scene, Shading, Viewport};
use glisten::{math::trig::Angle, mesh::MeshStorage};

const WIDTH: u16 = 240;
const HEIGHT: u16 = 240;
const BAND_ROWS: usize = 8;

/// What a display driver does with a rectangle of pixels: set the panel's
/// address window, then send the pixels as bytes. The "panel" is a byte
/// array here; `windows` counts the address-window commands.
struct Panel {
    gram: Vec<u8>,
    windows: u32,
}

impl Dimensions for Panel {
    fn bounding_box(&self) -> Rectangle {
        Rectangle::new(Point::zero(), Size::new(WIDTH.into(), HEIGHT.into()))
    }
}

impl DrawTarget for Panel {
    type Color = Rgb565;
    type Error = Infallible;

    /// Single pixels (the renderer never sends them, but other drawables do).
    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb565>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Infallible> {
        for Pixel(p, color) in pixels {
            self.fill_contiguous(&Rectangle::new(p, Size::new(1, 1)), [color])?;
        }
        Ok(())
    }

    /// A rectangle of pixels in row-major order: one address window, then
    /// the pixel stream. glisten writes each band with one such call.
    fn fill_contiguous<I: IntoIterator<Item = Rgb565>>(
        &mut self,
        area: &Rectangle,
        colors: I,
    ) -> Result<(), Infallible> {
        self.windows += 1;
        let area = area.intersection(&self.bounding_box());
        for (p, color) in area.points().zip(colors) {
            let at = 2 * (p.y as usize * usize::from(WIDTH) + p.x as usize);
            self.gram[at..at + 2].copy_from_slice(&color.to_be_bytes());
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // A trefoil knot (p = 2, q = 3), 96 x 12 segments, tube radius 0.15.
    const SIZE: (usize, usize) = shapes::torus_knot_size(96, 12);
    let mut storage = Box::new(MeshStorage::<{ SIZE.0 }, { SIZE.1 }>::new());
    let mut builder = storage.builder();
    shapes::torus_knot(&mut builder, 2, 3, 96, 12, 0.15)?;
    let mesh = builder.finish()?;
    let camera = demo::camera(Viewport::new(WIDTH, HEIGHT).unwrap(), demo::DISTANCE)?;
    let shading = Shading::<Rgb565>::new(&Material::PLASTIC, &demo::lighting(), Budget::default())?;
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let pose = demo::pose(&mesh, Angle::from_degrees(20), 0, 1, demo::DISTANCE);

    // The renderer's memory: the vertex pass and one band.
    let mut vertices = vec![ProjectedVertex::default(); SIZE.0];
    let mut band = BandStorage::<Rgb565, { WIDTH as usize * BAND_ROWS }>::new(Rgb565::BLACK);
    let mut panel = Panel {
        gram: vec![0; 2 * usize::from(WIDTH) * usize::from(HEIGHT)],
        windows: 0,
    };
    let mut frame = Frame::new(
        &scene,
        &pose,
        RenderOptions::new(Rgb565::BLACK),
        &mut vertices,
    )?;
    let stats = frame.draw(&mut band.band(WIDTH)?, &mut panel)?;
    println!(
        "{} bands of {BAND_ROWS} rows; {} pixels shaded, {} specular terms evaluated, {} skipped",
        panel.windows, stats.pixels_shaded, stats.specular_evaluated, stats.specular_skipped
    );

    // Show what the panel received.
    let mut display = SimulatorDisplay::<Rgb565>::new(Size::new(WIDTH.into(), HEIGHT.into()));
    let pixels = panel
        .gram
        .chunks(2)
        .map(|b| Rgb565::from(RawU16::new(u16::from_be_bytes([b[0], b[1]]))));
    display.fill_contiguous(&display.bounding_box(), pixels)?;
    let png = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "bands.png".into());
    display
        .to_rgb_output_image(&OutputSettings::default())
        .save_png(&png)?;
    println!("wrote {png}");
    Ok(())
}
