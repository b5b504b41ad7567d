//! The adaptive image stays within 1 LSB per channel of full per-pixel
//! Blinn shading, on every test mesh, over many poses and light directions,
//! for n in {1, 8, 64, 512, 2048}, in Rgb565 and Rgb888; and in Blinn mode
//! no significant specular term ever falls in a triangle the classifier
//! calls Lambert. `shared_meshes` reads `../shared/meshes/` beside the
//! clone and is ignored by default: `cargo test --workspace -- --ignored`
//! runs it (CI does).

use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use glisten::math::trig::Angle;
use glisten::setup::{
    DirectionalLight, Light, Lighting, Material, PointLight, SpotLight, Viewer, demo,
};
use glisten::{OutputColor, ShadingMode};
use glisten_tests::image::max_difference;
use glisten_tests::meshes::{self, OwnedMesh};
use glisten_tests::scene::{Rendered, Stage, check_stats, render};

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

/// A mode's render and its largest difference from blinn's, LSB.
type ModeRender<C> = (ShadingMode, Rendered<C>, i32);

/// One pose of `mesh` in `stage` (shininess `n`, pose `pose_index` of
/// `poses`) in blinn mode and in adaptive and cutoff: blinn's audit finds
/// no significant term in a triangle classed Lambert, and each other mode
/// is within 1 LSB of blinn and evaluates exactly the terms blinn finds
/// significant. Returns blinn's render and each other mode's with its
/// largest difference.
fn compare_modes<C: OutputColor + RgbColor>(
    mesh: &OwnedMesh,
    stage: &Stage,
    n: u16,
    pose_index: u32,
    poses: u32,
    lights: u32,
) -> (Rendered<C>, [ModeRender<C>; 2]) {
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
    check_stats(&blinn.stats, lights);
    assert_eq!(
        blinn.stats.specular_missed,
        Some(0),
        "{} n={n} pose {pose_index}: a significant term in a Lambert triangle",
        mesh.name
    );
    let others = [ShadingMode::Adaptive, ShadingMode::Cutoff].map(|mode| {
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
            blinn.stats.specular_significant,
            "{} n={n} pose {pose_index} {mode:?}",
            mesh.name
        );
        (mode, r, d)
    });
    (blinn, others)
}

fn check<C: OutputColor + RgbColor>(mesh: &OwnedMesh, size: u16, poses: u32) -> (i32, u64, u64) {
    let (mut worst, mut evaluated, mut blinn_evaluated) = (0, 0u64, 0u64);
    for &n in &SHININESS {
        for pose_index in 0..poses {
            let ls = lights(pose_index as usize + usize::from(n));
            let stage = Stage::demo(size, Material::PLASTIC.with_shininess(n)).with_lights(&ls);
            let lights = ls.len() as u32;
            let (blinn, others) = compare_modes::<C>(mesh, &stage, n, pose_index, poses, lights);
            for (mode, r, d) in others {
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

/// Local lighting cycled through the poses (view space; the model's centre
/// is at `z = -3.3`, radius 1): a point light near the model, a point light
/// with a near viewer, a spot on the model with a near viewer, a spot whose
/// cone misses part of the model beside a directional light, a point and a
/// directional light with the viewer near, and a directional light alone
/// with the viewer near (which keeps the Gouraud tier).
fn local_lighting(i: usize) -> Lighting {
    let point = PointLight::white([1.2, 1.5, -1.6], 1.0, [1.0, 0.2, 0.3]);
    let spot = SpotLight::new(
        PointLight::new([-0.8, 1.8, -1.5], [1.0, 0.9, 0.8], [0.6, 0.0, 0.15]),
        [0.35, -0.8, -0.9],
        12.0,
        28.0,
    );
    let narrow = SpotLight::new(
        PointLight::white([0.0, 0.3, -0.6], 1.0, [1.0, 0.0, 0.0]),
        [0.3, -0.2, -1.0],
        5.0,
        9.0,
    );
    let ambient = Lighting::new(demo::AMBIENT);
    let with = |l: Lighting, x: Light| l.with_light(x).expect("at most 4 lights");
    match i % 6 {
        0 => with(ambient, point.into()),
        1 => with(ambient, point.into()).with_viewer(Viewer::Local),
        2 => with(ambient, spot.into()).with_viewer(Viewer::Local),
        3 => with(with(ambient, narrow.into()), demo::LIGHT.into()),
        _ => with(
            with(
                ambient,
                DirectionalLight::white([1.0, 0.2, 0.4], 0.6).into(),
            ),
            PointLight::new([-1.0, -0.8, -1.4], [0.9, 0.5, 0.3], [0.5, 0.5, 0.0]).into(),
        )
        .with_viewer(Viewer::Local),
    }
}

/// As [`check`], under [`local_lighting`]: the adaptive and cutoff images
/// within 1 LSB of blinn, evaluating exactly the terms blinn finds
/// significant, and no significant term in a triangle the classifier calls
/// Lambert. Returns the worst difference, how many triangles adaptive
/// classed Lambert and Blinn over the frames with `n >= 64`, and how many
/// it shaded Gouraud (only ever without point or spot lights).
fn check_local<C: OutputColor + RgbColor>(
    mesh: &OwnedMesh,
    size: u16,
    poses: u32,
) -> (i32, u64, u64, u64) {
    let (mut worst, mut lambert, mut blinn_tris) = (0, 0u64, 0u64);
    let mut gouraud = 0u64;
    for &n in &SHININESS {
        for pose_index in 0..poses {
            let mut stage = Stage::demo(size, Material::PLASTIC.with_shininess(n));
            stage.lighting = local_lighting(pose_index as usize + usize::from(n));
            let lights = stage.lighting.count() as u32;
            let (_, others) = compare_modes::<C>(mesh, &stage, n, pose_index, poses, lights);
            for (mode, r, d) in others {
                worst = worst.max(d);
                if mode == ShadingMode::Adaptive {
                    gouraud += u64::from(r.stats.triangles_gouraud);
                    // Gouraud only without point or spot lights.
                    if !stage.lighting.local_lights().is_empty() {
                        assert_eq!(r.stats.triangles_gouraud, 0);
                    }
                }
                if mode == ShadingMode::Adaptive && n >= 64 {
                    lambert += u64::from(r.stats.triangles_lambert);
                    blinn_tris += u64::from(r.stats.triangles_blinn);
                }
            }
        }
    }
    (worst, lambert, blinn_tris, gouraud)
}

/// [`check_local`] in both formats; with `share`, at least that share of
/// the triangles (`n >= 64`) must be classed Lambert.
fn check_local_both(mesh: &OwnedMesh, size: u16, poses: u32, share: Option<f64>) {
    let (d565, lambert, blinn, gouraud) = check_local::<Rgb565>(mesh, size, poses);
    let (d888, _, _, _) = check_local::<Rgb888>(mesh, size, poses);
    eprintln!(
        "{} (local lights): max difference {d565} LSB (Rgb565), {d888} LSB (Rgb888); adaptive classed {lambert} triangles Lambert, {blinn} Blinn; {gouraud} Gouraud (Rgb565)",
        mesh.name
    );
    // The cones must decide: with a sharp highlight, many triangles of a
    // smooth mesh are far from it (the small ones are never classified, so
    // count as Blinn). Under directional lights the shares are about the
    // same: 10% on the teapot at 128 pixels.
    if let Some(share) = share {
        let got = lambert as f64 / (lambert + blinn) as f64;
        assert!(got >= share, "{lambert} Lambert, {blinn} Blinn");
    }
}

#[test]
fn local_lights_and_viewer() {
    check_local_both(&meshes::sphere(32, 16), 96, 5, Some(0.5));
    check_local_both(&meshes::torus(48, 24), 96, 5, None);
    check_local_both(&meshes::teapot(), 128, 5, Some(0.08));
}

/// A near viewer alone keeps the Gouraud tier (the diffuse term does not
/// depend on the viewer): on a sphere fine and large enough for it, the
/// adaptive frame shades triangles Gouraud and stays within 1 LSB of blinn,
/// evaluating exactly its significant terms.
#[test]
fn a_near_viewer_keeps_the_gouraud_tier() {
    let mesh = meshes::sphere(48, 24);
    let m = mesh.mesh().expect("valid mesh");
    let mut stage = Stage::demo(192, Material::PLASTIC);
    stage.lighting = Lighting::new(demo::AMBIENT)
        .with_light(demo::LIGHT)
        .unwrap()
        .with_viewer(Viewer::Local);
    let shading = stage.shading::<Rgb565>();
    let camera = stage.camera();
    let pose = demo::pose(&m, Angle::from_degrees(10), 0, 1, stage.distance);
    let blinn = render(m, &shading, &camera, &pose, ShadingMode::Blinn, 16);
    let adaptive = render(m, &shading, &camera, &pose, ShadingMode::Adaptive, 16);
    check_stats(&adaptive.stats, 1);
    assert_eq!(blinn.stats.specular_missed, Some(0));
    assert!(adaptive.stats.triangles_gouraud > 0, "{:?}", adaptive.stats);
    let (d, _) = max_difference(&blinn.image, &adaptive.image);
    assert!(d <= 1, "{d} LSB");
    assert_eq!(
        Some(adaptive.stats.specular_evaluated),
        blinn.stats.specular_significant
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

/// Exact special cases of local lighting: without a specular term a near
/// viewer changes nothing; a spot pointing away from the model, or a point
/// light attenuated to nothing, leaves the ambient term alone; a point
/// light far away in one direction is, to within 1 LSB of diffuse, a
/// directional light along it; and a spot that covers the model differs
/// from its point light only outside its inner cone.
#[test]
fn local_lighting_special_cases() {
    let mesh = meshes::sphere(32, 16);
    let m = mesh.mesh().expect("valid mesh");
    let image = |material: Material, lighting: Lighting, mode: ShadingMode| {
        let mut stage = Stage::demo(64, material);
        stage.lighting = lighting;
        let shading = stage.shading::<Rgb888>();
        let pose = demo::pose(&m, Angle::from_degrees(30), 0, 1, stage.distance);
        render(m, &shading, &stage.camera(), &pose, mode, 16)
    };
    let ambient = || Lighting::new(demo::AMBIENT);
    let matte = Material::new([0.7, 0.5, 0.3], 0.2, 0.8, 0.0, 16);
    for mode in ShadingMode::ALL {
        let infinite = image(matte, ambient().with_light(demo::LIGHT).unwrap(), mode);
        let local = image(
            matte,
            ambient()
                .with_light(demo::LIGHT)
                .unwrap()
                .with_viewer(Viewer::Local),
            mode,
        );
        assert_eq!(infinite.image.pixels, local.image.pixels, "{mode:?}");
        let dark = image(Material::PLASTIC, ambient(), mode);
        let away = SpotLight::new(
            PointLight::white([0.0, 0.0, -1.5], 1.0, [1.0, 0.0, 0.0]),
            [0.0, 0.0, 1.0],
            10.0,
            20.0,
        );
        let spot_away = image(Material::PLASTIC, ambient().with_light(away).unwrap(), mode);
        assert_eq!(dark.image.pixels, spot_away.image.pixels, "{mode:?}");
        let faint = PointLight::white([0.0, 3.0, -3.3], 1.0, [1.0, 0.0, 3e4]);
        let faint = image(
            Material::PLASTIC,
            ambient().with_light(faint).unwrap(),
            mode,
        );
        assert_eq!(dark.image.pixels, faint.image.pixels, "{mode:?}");
    }
    // Far away along the demo light: L is within 1e-3 of its direction.
    let d = demo::LIGHT.direction;
    let far = PointLight::white(
        [
            2000.0 * d[0] / 1.118,
            2000.0 * d[1] / 1.118,
            2000.0 * d[2] / 1.118 - 3.3,
        ],
        1.0,
        [1.0, 0.0, 0.0],
    );
    let directional = image(
        matte,
        ambient().with_light(demo::LIGHT).unwrap(),
        ShadingMode::Blinn,
    );
    let point = image(
        matte,
        ambient().with_light(far).unwrap(),
        ShadingMode::Blinn,
    );
    let (diff, _) = max_difference(&directional.image, &point.image);
    assert!(diff <= 1, "{diff} LSB");
    // A wide spot over a point light: equal inside its inner cone, darker
    // outside, never brighter.
    let point = PointLight::white([0.0, 0.0, -1.2], 1.0, [1.0, 0.0, 0.0]);
    let spot = SpotLight::new(point, [0.0, 0.0, -1.0], 15.0, 25.0);
    let p = image(
        Material::PLASTIC,
        ambient().with_light(point).unwrap(),
        ShadingMode::Blinn,
    );
    let s = image(
        Material::PLASTIC,
        ambient().with_light(spot).unwrap(),
        ShadingMode::Blinn,
    );
    let (mut same, mut darker) = (0, 0);
    for (a, b) in p.image.pixels.iter().zip(&s.image.pixels) {
        let (a, b) = (
            glisten_tests::image::channels(*a),
            glisten_tests::image::channels(*b),
        );
        assert!((0..3).all(|c| b[c] <= a[c]), "{a:?} {b:?}");
        if a == b {
            same += 1;
        } else {
            darker += 1;
        }
    }
    assert!(same > 100 && darker > 100, "{same} equal, {darker} darker");
}

/// Clipped triangles under local lighting: the camera 0.3 outside a unit
/// sphere, its near plane at 0.35 cutting a hole in the front, a point
/// light and the viewer near. The clipped pieces carry their model positions through the
/// clipper; adaptive stays within 1 LSB of blinn at the floor, and the
/// image is lit (the point light shows).
#[test]
fn clipped_triangles_under_a_point_light() {
    use glisten::{Camera, Viewport};
    let mesh = meshes::sphere(48, 24);
    let m = mesh.mesh().expect("valid mesh");
    let lighting = Lighting::new(demo::AMBIENT)
        .with_light(PointLight::white([0.4, 0.5, -0.3], 1.0, [1.0, 0.5, 0.5]))
        .unwrap()
        .with_viewer(Viewer::Local);
    let shading = glisten::Shading::<Rgb565>::new(
        &Material::PLASTIC,
        &lighting,
        glisten::setup::Budget::default(),
    )
    .unwrap();
    let camera = Camera::perspective(Viewport::new(96, 96).unwrap(), 90.0, 0.35, 10.0).unwrap();
    let dark = glisten::Shading::<Rgb565>::new(
        &Material::PLASTIC,
        &Lighting::new(demo::AMBIENT),
        glisten::setup::Budget::default(),
    )
    .unwrap();
    for i in 0..4 {
        let pose = demo::pose_with_pitch(&m, Angle::from_degrees(20), Angle::ZERO, i, 4, 1.3);
        let blinn = render(m, &shading, &camera, &pose, ShadingMode::Blinn, 16);
        assert!(blinn.stats.triangles_clipped > 0, "{:?}", blinn.stats);
        assert_eq!(blinn.stats.specular_missed, Some(0));
        for mode in [ShadingMode::Adaptive, ShadingMode::Cutoff] {
            let r = render(m, &shading, &camera, &pose, mode, 16);
            check_stats(&r.stats, 1);
            let (d, _) = max_difference(&blinn.image, &r.image);
            assert!(d <= 1, "pose {i} {mode:?}: {d} LSB");
            assert_eq!(
                Some(r.stats.specular_evaluated),
                blinn.stats.specular_significant
            );
        }
        let unlit = render(m, &dark, &camera, &pose, ShadingMode::Blinn, 16);
        let (d, _) = max_difference(&blinn.image, &unlit.image);
        assert!(d > 8, "pose {i}: the light adds only {d} LSB");
    }
}
