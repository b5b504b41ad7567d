//! The adaptive image stays within 1 LSB per channel of full per-pixel
//! Blinn shading, on every test mesh, over many poses and light directions,
//! for n in {1, 8, 64, 512, 2048}, in Rgb565 and Rgb888; and in Blinn mode
//! no significant specular term ever falls in a triangle the classifier
//! calls Lambert. `shared_meshes` reads `../shared/meshes/` beside the
//! clone and is ignored by default: `cargo test --workspace -- --ignored`
//! runs it (CI does).

use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use glisten::math::trig::Angle;
use glisten::setup::{DirectionalLight, Material, demo};
use glisten::{OutputColor, ShadingMode};
use glisten_tests::image::max_difference;
use glisten_tests::meshes::{self, OwnedMesh};
use glisten_tests::scene::{Stage, check_stats, render};

const SHININESS: [u16; 5] = [1, 8, 64, 512, 2048];

/// Light directions (view space, towards the light) cycled through the
/// poses: front, grazing, from behind the model, from below, and two and
/// three coloured lights at once.
fn lights(i: usize) -> Vec<DirectionalLight> {
    let white = |d: [f32; 3]| DirectionalLight::white(d, 1.0);
    match i % 6 {
        0 => vec![demo::LIGHT],
        1 => vec![white([1.0, 0.1, 0.05])],
        2 => vec![white([0.3, 0.5, -1.0])],
        3 => vec![white([-0.2, -1.0, 0.4])],
        4 => vec![
            DirectionalLight::new([-0.5, 0.6, 0.8], [0.9, 0.8, 0.7]),
            DirectionalLight::new([0.7, -0.2, 0.6], [0.3, 0.4, 0.9]),
        ],
        _ => vec![
            DirectionalLight::new([0.0, 0.0, 1.0], [0.5, 0.5, 0.5]),
            DirectionalLight::new([1.0, 1.0, 0.3], [0.8, 0.2, 0.2]),
            DirectionalLight::new([-1.0, 0.2, 0.5], [0.2, 0.8, 0.3]),
        ],
    }
}

fn check<C: OutputColor + RgbColor>(mesh: &OwnedMesh, size: u16, poses: u32) -> (i32, u64, u64) {
    let (mut worst, mut evaluated, mut blinn_evaluated) = (0, 0u64, 0u64);
    for &n in &SHININESS {
        for pose_index in 0..poses {
            let ls = lights(pose_index as usize + usize::from(n));
            let stage = Stage::demo(size, Material::PLASTIC.with_shininess(n)).with_lights(&ls);
            let shading = stage.shading::<C>();
            let camera = stage.camera();
            let m = mesh.mesh().expect("valid mesh");
            let pose = demo::pose(
                &m,
                Angle::from_degrees(7 * n as i32),
                pose_index,
                poses,
                stage.distance,
            );
            let blinn = render(m, &shading, &camera, &pose, ShadingMode::Blinn, 16);
            let lights = ls.len() as u32;
            check_stats(&blinn.stats, lights);
            assert_eq!(
                blinn.stats.specular_missed,
                Some(0),
                "{} n={n} pose {pose_index}: a significant term in a Lambert triangle",
                mesh.name
            );
            for mode in [ShadingMode::Adaptive, ShadingMode::Cutoff] {
                let r = render(m, &shading, &camera, &pose, mode, 16);
                check_stats(&r.stats, lights);
                let (d, _) = max_difference(&blinn.image, &r.image);
                assert!(
                    d <= 1,
                    "{} n={n} pose {pose_index} {mode:?}: {d} LSB",
                    mesh.name
                );
                assert_eq!(
                    Some(r.stats.specular_evaluated),
                    blinn.stats.specular_significant
                );
                worst = worst.max(d);
                if mode == ShadingMode::Adaptive {
                    evaluated += u64::from(r.stats.specular_tested);
                    blinn_evaluated += u64::from(blinn.stats.specular_evaluated);
                }
            }
        }
    }
    (worst, evaluated, blinn_evaluated)
}

fn check_both(mesh: &OwnedMesh, size: u16, poses: u32) {
    let (d565, t, b) = check::<Rgb565>(mesh, size, poses);
    let (d888, _, _) = check::<Rgb888>(mesh, size, poses);
    eprintln!(
        "{}: max difference {d565} LSB (Rgb565), {d888} LSB (Rgb888); adaptive tested {:.1}% of blinn's terms",
        mesh.name,
        100.0 * t as f64 / b as f64
    );
}

#[test]
fn uv_spheres() {
    check_both(&meshes::sphere(32, 16), 96, 6);
    check_both(&meshes::sphere(12, 6), 96, 6);
}

#[test]
fn icosphere() {
    check_both(&meshes::icosphere(6), 96, 6);
}

#[test]
fn torus_and_knot() {
    check_both(&meshes::torus(48, 24), 96, 6);
    check_both(&meshes::knot(), 96, 6);
}

#[test]
fn teapot() {
    check_both(&meshes::teapot(), 128, 6);
}

#[test]
#[ignore = "needs ../shared/meshes"]
fn shared_meshes() {
    for file in ["teapot.obj", "suzanne.obj", "spot.obj"] {
        if let Some(mesh) = meshes::shared_obj(file) {
            check_both(&mesh, 128, 6);
        }
    }
}
