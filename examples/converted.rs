//! A mesh made by `glisten-sim convert`: `data/drop.obj` (a teardrop with
//! no normals), converted with
//!
//! ```sh
//! cargo run -p glisten-sim -- convert examples/data/drop.obj --out examples/data/drop.rs
//! ```
//!
//! into `const` data that firmware keeps in flash: `POSITIONS`, `NORMALS`,
//! `TRIANGLES` and `MESH`, checked when it compiles. CI converts it again
//! and fails if the committed file differs. Run with
//!
//! ```sh
//! cargo run --release --example converted              # writes converted.png
//! cargo run --release --example converted -- out.png
//! ```

use embedded_graphics::{pixelcolor::Rgb565, prelude::*};
use embedded_graphics_simulator::{OutputSettings, SimulatorDisplay};
use glisten::math::trig::Angle;
use glisten::setup::{Budget, Material, demo};
use glisten::{BandStorage, Frame, ProjectedVertex, RenderOptions, Scene, Shading, Viewport};

mod model {
    include!("data/drop.rs");
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mesh = model::MESH;
    let camera = demo::camera(Viewport::new(160, 160).unwrap(), demo::DISTANCE)?;
    let shading = Shading::<Rgb565>::new(&Material::PLASTIC, &demo::lighting(), Budget::default())?;
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let pose = demo::pose(&mesh, Angle::from_degrees(0), 0, 1, demo::DISTANCE);

    // The vertex pass needs one entry per vertex of the converted mesh.
    let mut vertices = [ProjectedVertex::default(); model::POSITIONS.len()];
    let mut band = BandStorage::<Rgb565, { 160 * 10 }>::new(Rgb565::BLACK);
    let mut display = SimulatorDisplay::<Rgb565>::new(Size::new(160, 160));
    let mut frame = Frame::new(
        &scene,
        &pose,
        RenderOptions::new(Rgb565::BLACK),
        &mut vertices,
    )?;
    let stats = frame.draw(&mut band.band(160)?, &mut display)?;
    println!(
        "{} triangles, {} rasterized, {} classed Lambert",
        model::TRIANGLES.len(),
        stats.triangles_rasterized,
        stats.triangles_lambert
    );

    let png = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "converted.png".into());
    display
        .to_rgb_output_image(&OutputSettings::default())
        .save_png(&png)?;
    println!("wrote {png}");
    Ok(())
}
