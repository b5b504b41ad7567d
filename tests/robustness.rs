//! Random scenes, including absurd ones (huge coordinates, tiny and huge
//! scales, the camera inside or behind the model): every mode renders
//! without a panic or an overflow, the counters add up, the adaptive image
//! stays within 1 LSB of blinn, and no significant specular term falls in a
//! triangle the classifier calls Lambert.

use embedded_graphics::pixelcolor::Rgb565;
use glisten::math::trig::Angle;
use glisten::math::{I16F16, Normal, Rotation, Vec3};
use glisten::mesh::MAX_COORDINATE;
use glisten::setup::{Budget, DirectionalLight, Lighting, Material};
use glisten::{Camera, Mesh, Pose, Shading, ShadingMode, Viewport};
use glisten_tests::image::max_difference;
use glisten_tests::scene::{check_stats, render, render_with};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn coordinate() -> impl Strategy<Value = i32> {
    prop_oneof![
        -(1i32 << 17)..(1 << 17),
        -(1i32 << 20)..(1 << 20),
        (-MAX_COORDINATE + 1)..MAX_COORDINATE,
    ]
}

fn normal() -> impl Strategy<Value = Normal> {
    prop::array::uniform3(-1000i64..1000).prop_filter_map("non-zero", Normal::from_direction)
}

proptest! {
    // Failing cases are saved beside this file (`*.regressions`): proptest's
    // default looks for a lib.rs, which a tests/ directory lacks.
    #![proptest_config(ProptestConfig {
        cases: 300,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_scenes(
        positions in prop::collection::vec(prop::array::uniform3(coordinate()), 3..24),
        normals in prop::collection::vec(normal(), 24),
        tris in prop::collection::vec(prop::array::uniform3(0u16..24), 1..24),
        yaw in any::<u16>(),
        pitch in any::<u16>(),
        scale in prop_oneof![1i32..1000, 1000i32..(1 << 17), (1i32 << 17)..(127 << 16)],
        z in -(8i32 << 16)..(40 << 16),
        shininess in prop_oneof![Just(1u16), Just(8), Just(64), Just(512), Just(2048), 1u16..2049],
        light in prop::array::uniform3(-1.0f32..1.0),
        band in prop_oneof![Just(0usize), 1usize..9],
    ) {
        let v = positions.len();
        let p: Vec<Vec3> = positions.iter().map(|c| Vec3::from_bits(c[0], c[1], c[2])).collect();
        let n = normals[..v].to_vec();
        let t: Vec<[u16; 3]> = tris.iter().map(|t| t.map(|i| i % v as u16)).collect();
        let mesh = Mesh::new(&p, &n, &t).unwrap();
        let pose = Pose {
            rotation: Rotation::about_x(Angle(pitch)).then_after(Rotation::about_y(Angle(yaw))),
            scale: I16F16::from_bits(scale),
            pivot: Vec3::ZERO,
            position: Vec3::from_bits(0, 0, -z),
        };
        let lighting = Lighting::new([0.2; 3]);
        let lighting = if light.iter().any(|c| c.abs() > 0.01) {
            lighting.with_light(DirectionalLight::white(light, 1.0)).unwrap()
        } else {
            lighting
        };
        let lights = lighting.lights().len() as u32;
        let material = Material::PLASTIC.with_shininess(shininess);
        let shading: Shading<Rgb565> = Shading::new(&material, &lighting, Budget::default()).unwrap();
        let camera = Camera::perspective(Viewport::new(32, 24).unwrap(), 50.0, 0.25, 100.0).unwrap();
        let blinn = render(mesh, &shading, &camera, &pose, ShadingMode::Blinn, band);
        for bins in [None, Some(4)] {
            let other = render_with(mesh, &shading, &camera, &pose, ShadingMode::Blinn, band, bins);
            prop_assert_eq!(&blinn.image, &other.image);
            prop_assert_eq!(blinn.stats, other.stats);
        }
        check_stats(&blinn.stats, lights);
        prop_assert_eq!(blinn.stats.specular_missed, Some(0));
        for mode in [ShadingMode::Lambert, ShadingMode::Cutoff, ShadingMode::Adaptive, ShadingMode::Paper] {
            let r = render(mesh, &shading, &camera, &pose, mode, band);
            check_stats(&r.stats, lights);
            prop_assert_eq!(r.stats.triangles_rasterized, blinn.stats.triangles_rasterized);
            prop_assert_eq!(r.stats.pixels_shaded, blinn.stats.pixels_shaded);
            if matches!(mode, ShadingMode::Cutoff | ShadingMode::Adaptive) {
                let (d, _) = max_difference(&blinn.image, &r.image);
                prop_assert!(d <= 1, "{:?}: {} LSB", mode, d);
                prop_assert_eq!(Some(r.stats.specular_evaluated), blinn.stats.specular_significant);
            }
        }
    }
}
