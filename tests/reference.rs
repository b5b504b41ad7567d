//! The fixed-point renderer against the f64 reference renderer of
//! `tests/support/reference.rs`, which shares its coverage and does the
//! shading exactly. The stated maximum error per channel is asserted.

use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use glisten::math::trig::Angle;
use glisten::setup::{Material, demo};
use glisten::{OutputColor, ShadingMode};
use glisten_tests::image::channels;
use glisten_tests::meshes::{self, OwnedMesh};
use glisten_tests::reference::render_reference;
use glisten_tests::scene::{Stage, render};

/// Largest per-channel error against the reference, a histogram of errors
/// 0, 1, 2, 3+ over covered pixels, and the number of pixels left out
/// because their visible surface is a tie (see [`errors_of`]), for the demo
/// stage with shininess `n`.
fn errors<C: OutputColor + RgbColor>(mesh: &OwnedMesh, n: u16, poses: u32) -> (i32, [u64; 4], u64) {
    errors_of::<C>(
        mesh,
        &Stage::demo(160, Material::PLASTIC.with_shininess(n)),
        poses,
    )
}

/// Stated bound: at most 1 LSB per channel from the exact result, for
/// every n, on at most 5% of the pixels (the rest are exact). Ties are left
/// out, at most 0.5% of the pixels: depth ties (another triangle within 4
/// depth units: where the teapot's spout and handle pass through its body)
/// and terminator ties (`|N.L| < 0.002` where the specular term shows; see
/// `tests/support/reference.rs`). The 1 LSB is
/// rounding: the fixed-point intensity is within about 2^-12 of exact
/// (the Q15 normal and light vectors, the Q12 factors, the reciprocal
/// square root within 2^-14 for diffuse and 2^-26 for specular, `pow`
/// within 2n Q30 units), so a channel whose exact value is within that of
/// a rounding boundary can round the other way.
/// Poses per mesh, a turn apart divided evenly. Three were too few: with
/// the half vector's length left uncorrected (see
/// `FrameLight::cos_numerator`) the highlight of the 48x24 sphere at
/// n = 2048 was up to 6 LSB too bright in poses other than those three.
const POSES: u32 = 16;

#[test]
fn within_one_lsb_of_the_f64_reference() {
    let meshes = [
        meshes::sphere(48, 24),
        meshes::torus(48, 24),
        meshes::teapot(),
    ];
    for mesh in &meshes {
        for n in [1u16, 8, 64, 512, 2048] {
            for (format, (worst, hist, ties)) in [
                ("rgb888", errors::<Rgb888>(mesh, n, POSES)),
                ("rgb565", errors::<Rgb565>(mesh, n, POSES)),
            ] {
                let total: u64 = hist.iter().sum();
                eprintln!(
                    "{} n={n} {format}: max {worst} LSB, histogram {hist:?}, {ties} ties left out",
                    mesh.name
                );
                assert!(
                    ties * 200 <= total,
                    "{} n={n} {format}: {ties} ties",
                    mesh.name
                );
                assert!(worst <= 1, "{} n={n} {format}: {worst} LSB", mesh.name);
                assert!(
                    hist[1] * 20 <= total,
                    "{} n={n} {format}: {hist:?}",
                    mesh.name
                );
            }
        }
    }
}

/// Point and spot lights and a near viewer: blinn mode against the f64
/// reference, which computes the surface point, `L`, `V`, `H`, the
/// attenuation and the spot factor exactly at each pixel. The same bound
/// as for directional lights: at most 1 LSB per channel, on at most 5% of
/// the pixels; ties at most 1% (two lights have two terminators). Up to
/// n = 512: at n = 2048 the term near a highlight's peak moves by 2048
/// times the cosine's error, and the per-pixel half vector's rounding is
/// then worth 2 LSB at a few pixels (3 on the 48x24 sphere under the point
/// light). Directional lights hold at n = 2048 since their cosine is
/// divided by `|H|` (`FrameLight::cos_numerator`).
#[test]
fn local_lights_within_one_lsb_of_the_f64_reference() {
    use glisten::setup::{DirectionalLight, Lighting, PointLight, SpotLight, Viewer};
    let point = PointLight::white([1.2, 1.5, -1.6], 1.0, [1.0, 0.2, 0.3]);
    let spot = SpotLight::new(
        PointLight::new([-0.8, 1.8, -1.5], [1.0, 0.9, 0.8], [0.6, 0.0, 0.15]),
        [0.35, -0.8, -0.9],
        12.0,
        28.0,
    );
    let scenes = [
        Lighting::new(demo::AMBIENT).with_light(point).unwrap(),
        Lighting::new(demo::AMBIENT)
            .with_light(point)
            .unwrap()
            .with_viewer(Viewer::Local),
        Lighting::new(demo::AMBIENT)
            .with_light(spot)
            .unwrap()
            .with_light(DirectionalLight::white([1.0, 0.2, 0.4], 0.5))
            .unwrap()
            .with_viewer(Viewer::Local),
    ];
    for mesh in [meshes::sphere(48, 24), meshes::teapot()] {
        for n in [1u16, 64, 512] {
            for (s, lighting) in scenes.iter().enumerate() {
                let mut stage = Stage::demo(160, Material::PLASTIC.with_shininess(n));
                stage.lighting = lighting.clone();
                let (worst, hist, ties) = errors_of::<Rgb888>(&mesh, &stage, 3);
                let total: u64 = hist.iter().sum();
                eprintln!(
                    "{} n={n} scene {s}: max {worst} LSB, histogram {hist:?}, {ties} ties left out",
                    mesh.name
                );
                assert!(
                    ties * 100 <= total,
                    "{} n={n} scene {s}: {ties} ties",
                    mesh.name
                );
                assert!(worst <= 1, "{} n={n} scene {s}: {worst} LSB", mesh.name);
                assert!(
                    hist[1] * 20 <= total,
                    "{} n={n} scene {s}: {hist:?}",
                    mesh.name
                );
            }
        }
    }
}

/// The errors of blinn mode against the reference over `poses` poses of
/// `mesh` in `stage` (a turn divided evenly, from 13 degrees).
fn errors_of<C: OutputColor + RgbColor>(
    mesh: &OwnedMesh,
    stage: &Stage,
    poses: u32,
) -> (i32, [u64; 4], u64) {
    let mut worst = 0;
    let mut hist = [0u64; 4];
    let mut ties = 0;
    for i in 0..poses {
        let shading = stage.shading::<C>();
        let camera = stage.camera();
        let m = mesh.mesh().expect("valid mesh");
        let pose = demo::pose(&m, Angle::from_degrees(13), i, poses, stage.distance);
        let fixed = render(m, &shading, &camera, &pose, ShadingMode::Blinn, 0);
        let reference = render_reference::<C>(
            m,
            &pose,
            &camera,
            &stage.material,
            &stage.lighting,
            &fixed.vertices,
        );
        for (k, r) in reference.codes.iter().enumerate() {
            let Some(r) = r else { continue };
            if reference.ambiguous[k] {
                ties += 1;
                continue;
            }
            let f = channels(fixed.image.pixels[k]);
            let e = (0..3).map(|c| (f[c] - r[c]).abs()).max().unwrap();
            worst = worst.max(e);
            hist[e.min(3) as usize] += 1;
        }
    }
    (worst, hist, ties)
}
