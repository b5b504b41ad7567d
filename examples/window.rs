//! The smallest program that shows a shaded model: the Utah teapot in an
//! `embedded-graphics-simulator` window (needs SDL2, `libsdl2-dev`):
//!
//! ```sh
//! cargo run --release --example window --features window
//! cargo run --release --example window --features window -- teapot.png   # a PNG instead
//! ```

use embedded_graphics::{pixelcolor::Rgb565, prelude::*};
use embedded_graphics_simulator::{OutputSettings, SimulatorDisplay, Window};
use glisten::setup::{Budget, Material, demo, teapot};
use glisten::{BandStorage, Frame, ProjectedVertex, RenderOptions, Scene, Shading, Viewport};
use glisten::{math::trig::Angle, mesh::MeshStorage};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    const SIZE: (usize, usize) = teapot::DEFAULT_SIZE;
    let mut storage = Box::new(MeshStorage::<{ SIZE.0 }, { SIZE.1 }>::new());
    let mut builder = storage.builder();
    let mut scratch = vec![[0.0; 3]; SIZE.0];
    teapot::teapot(&mut builder, teapot::DEFAULT_SUBDIVISIONS, &mut scratch)?;
    let mesh = builder.finish()?;

    let camera = demo::camera(Viewport::new(240, 240).unwrap(), demo::DISTANCE)?;
    let shading = Shading::<Rgb565>::new(&Material::PLASTIC, &demo::lighting(), Budget::default())?;
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let pose = demo::pose(&mesh, Angle::from_degrees(30), 0, 1, demo::DISTANCE);

    let mut display = SimulatorDisplay::<Rgb565>::new(Size::new(240, 240));
    let mut vertices = vec![ProjectedVertex::default(); SIZE.0];
    let mut band = BandStorage::<Rgb565, { 240 * 16 }>::new(Rgb565::BLACK);
    let options = RenderOptions::new(Rgb565::BLACK);
    Frame::new(&scene, &pose, options, &mut vertices)?.draw(&mut band.band(240)?, &mut display)?;

    match std::env::args().nth(1) {
        Some(png) => display
            .to_rgb_output_image(&OutputSettings::default())
            .save_png(png)?,
        None => Window::new("glisten", &OutputSettings::default()).show_static(&display),
    }
    Ok(())
}
