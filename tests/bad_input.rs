//! Bad input gets a clear error value or a documented fallback, never a
//! panic or an overflow (these tests run with overflow checks on).

use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
use glisten::frame::RenderError;
use glisten::math::trig::Angle;
use glisten::math::{I16F16, Normal, Vec3};
use glisten::mesh::{MAX_COORDINATE, MeshError, MeshStorage};
use glisten::setup::{Budget, DirectionalLight, Lighting, Material, SetupError};
use glisten::target::BufferError;
use glisten::transform::PoseError;
use glisten::{
    BandBuffer, Camera, Frame, Mesh, Pose, ProjectedVertex, RenderOptions, RenderStorage, Scene,
    Shading, ShadingMode, Viewport,
};
use glisten_tests::image::Image;
use glisten_tests::scene::{check_stats, render};

const ONE: i32 = 1 << 16;

fn positions() -> Vec<Vec3> {
    vec![
        Vec3::from_bits(-ONE, -ONE, 0),
        Vec3::from_bits(ONE, -ONE, 0),
        Vec3::from_bits(0, ONE, 0),
    ]
}

fn shading() -> Shading<Rgb565> {
    let lighting = Lighting::new([0.2; 3])
        .with_light(DirectionalLight::white([0.0, 0.0, 1.0], 1.0))
        .unwrap();
    Shading::new(&Material::PLASTIC, &lighting, Budget::default()).unwrap()
}

fn camera() -> Camera {
    Camera::perspective(Viewport::new(32, 32).unwrap(), 40.0, 1.0, 10.0).unwrap()
}

fn pose() -> Pose {
    Pose::turntable(
        Vec3::ZERO,
        I16F16::ONE,
        Angle::ZERO,
        Angle::ZERO,
        I16F16::from_num(4),
    )
}

#[test]
fn mesh_errors_name_the_problem() {
    let p = positions();
    let n = vec![Normal::PLUS_Z; 3];
    let zero = vec![Normal::PLUS_Z, Normal::from_bits(0, 0, 0), Normal::PLUS_Z];
    assert_eq!(
        Mesh::new(&p, &zero, &[[0, 1, 2]]).unwrap_err(),
        MeshError::NonUnitNormal { vertex: 1 }
    );
    let short = vec![Normal::from_bits(0, 0, 1000); 3];
    assert!(matches!(
        Mesh::new(&p, &short, &[]),
        Err(MeshError::NonUnitNormal { vertex: 0 })
    ));
    let e = Mesh::new(&p, &n, &[[0, 1, 2], [0, 9, 1]]).unwrap_err();
    assert_eq!(
        e,
        MeshError::IndexOutOfRange {
            triangle: 1,
            index: 9
        }
    );
    assert_eq!(e.to_string(), "triangle 1 refers to missing vertex 9");
    let far = vec![p[0], p[1], Vec3::from_bits(0, 0, -MAX_COORDINATE)];
    assert_eq!(
        Mesh::new(&far, &n, &[]).unwrap_err(),
        MeshError::PositionOutOfRange { vertex: 2 }
    );
    let many = vec![Vec3::ZERO; 70_000];
    let many_n = vec![Normal::PLUS_Z; 70_000];
    let e = Mesh::new(&many, &many_n, &[]).unwrap_err();
    assert_eq!(e, MeshError::TooManyVertices { count: 70_000 });
    assert!(e.to_string().contains("65536"), "{e}");
}

#[test]
fn meshes_larger_than_their_buffers_are_refused_before_writing() {
    let mut storage = MeshStorage::<10, 10>::new();
    let b = storage.builder();
    let e = b.reserve(11, 1).unwrap_err();
    assert_eq!(
        e,
        MeshError::BufferTooSmall {
            what: "vertices",
            needed: 11,
            available: 10
        }
    );
    assert!(b.reserve(10, 11).is_err());
    assert_eq!(b.vertex_count(), 0);
}

#[test]
fn degenerate_triangles_are_culled() {
    let p = vec![
        Vec3::from_bits(-ONE, -ONE, 0),
        Vec3::from_bits(ONE, ONE, 0),
        Vec3::from_bits(0, 0, 0), // on the line through the other two
    ];
    let n = vec![Normal::PLUS_Z; 3];
    let tris = [[0, 1, 2], [0, 0, 1], [2, 2, 2]];
    let mesh = Mesh::new(&p, &n, &tris).unwrap();
    for mode in ShadingMode::ALL {
        let r = render(mesh, &shading(), &camera(), &pose(), mode, 0);
        assert_eq!(r.stats.triangles_culled, 3, "{mode:?}");
        assert_eq!(r.stats.pixels_shaded, 0);
        assert!(r.image.pixels.iter().all(|&c| c == Rgb565::BLACK));
    }
}

#[test]
fn opposite_normals_on_one_triangle_fall_back_without_panicking() {
    // The interpolated normal passes through zero inside this triangle: the
    // classifier calls it Blinn (normals more than 90 degrees apart) and a
    // pixel whose normal is exactly zero gets the ambient term only.
    let n = vec![
        Normal::PLUS_Z,
        Normal::from_bits(0, 0, -16384),
        Normal::from_bits(16384, 0, 0),
    ];
    let p = positions();
    let mesh = Mesh::new(&p, &n, &[[0, 1, 2]]).unwrap();
    for mode in ShadingMode::ALL {
        let r = render(mesh, &shading(), &camera(), &pose(), mode, 3);
        check_stats(&r.stats, 1);
        assert!(r.stats.pixels_shaded > 0);
        if mode == ShadingMode::Adaptive {
            assert_eq!(r.stats.triangles_blinn, 1);
        }
    }
}

#[test]
fn buffers_too_small_are_errors() {
    let p = positions();
    let n = vec![Normal::PLUS_Z; 3];
    let mesh = Mesh::new(&p, &n, &[[0, 1, 2]]).unwrap();
    let shading = shading();
    let camera = camera();
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let opts = RenderOptions::new(Rgb565::BLACK);
    let mut few = vec![ProjectedVertex::default(); 2];
    let e = Frame::new(&scene, &pose(), opts, &mut few).unwrap_err();
    assert_eq!(
        e,
        RenderError::Buffer(BufferError::VertexBufferTooSmall {
            needed: 3,
            available: 2
        })
    );
    let (mut c, mut d) = (vec![Rgb565::BLACK; 31], vec![0u16; 31]);
    assert_eq!(
        BandBuffer::new(&mut c, &mut d, 32).unwrap_err(),
        BufferError::BandTooSmall {
            width: 32,
            available: 31
        }
    );
    // A band of the wrong width.
    let (mut c, mut d) = (vec![Rgb565::BLACK; 40], vec![0u16; 40]);
    let mut band = BandBuffer::new(&mut c, &mut d, 20).unwrap();
    let mut v = vec![ProjectedVertex::default(); 3];
    let mut frame = Frame::new(&scene, &pose(), opts, &mut v).unwrap();
    let mut image = Image::<Rgb565>::new(32, 32);
    assert_eq!(
        frame.draw(&mut band, &mut image).unwrap_err(),
        RenderError::BandWidth {
            viewport: 32,
            band: 20
        }
    );
    assert_eq!(image.writes, 0, "nothing drawn");
}

#[test]
fn storage_too_small_for_the_scene_is_an_error() {
    let p = positions();
    let n = vec![Normal::PLUS_Z; 3];
    let mesh = Mesh::new(&p, &n, &[[0, 1, 2]]).unwrap();
    let shading = shading();
    let camera = camera();
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let opts = RenderOptions::new(Rgb565::BLACK);
    let mut image = Image::<Rgb565>::new(32, 32);
    // Two vertices for three; 31 pixels for rows of 32; one byte of bins.
    let mut few = RenderStorage::<Rgb565, 2, 64, 8>::new(Rgb565::BLACK);
    assert_eq!(
        few.render(&scene, &pose(), opts, &mut image).unwrap_err(),
        RenderError::Buffer(BufferError::VertexBufferTooSmall {
            needed: 3,
            available: 2
        })
    );
    let mut narrow = RenderStorage::<Rgb565, 3, 31, 8>::new(Rgb565::BLACK);
    assert_eq!(
        narrow
            .render(&scene, &pose(), opts, &mut image)
            .unwrap_err(),
        RenderError::Buffer(BufferError::BandTooSmall {
            width: 32,
            available: 31
        })
    );
    let mut one_byte = RenderStorage::<Rgb565, 3, 64, 1>::new(Rgb565::BLACK);
    assert_eq!(
        one_byte
            .render(&scene, &pose(), opts, &mut image)
            .unwrap_err(),
        RenderError::Buffer(BufferError::BinsTooSmall {
            needed: 2,
            available: 1
        })
    );
    assert_eq!(image.writes, 0, "nothing drawn");
    // Enough: 2-row bands, with and without bins.
    let mut fits = RenderStorage::<Rgb565, 3, 64, 2>::new(Rgb565::BLACK);
    let stats = fits.render(&scene, &pose(), opts, &mut image).unwrap();
    assert_eq!(image.writes, 32 * 32);
    let mut image = Image::<Rgb565>::new(32, 32);
    let mut unbinned = RenderStorage::<Rgb565, 3, 64, 0>::new(Rgb565::BLACK);
    assert_eq!(
        unbinned.render(&scene, &pose(), opts, &mut image),
        Ok(stats)
    );
}

#[test]
fn bad_poses_cameras_materials_and_lights_are_errors() {
    let p = positions();
    let n = vec![Normal::PLUS_Z; 3];
    let mesh = Mesh::new(&p, &n, &[[0, 1, 2]]).unwrap();
    let shading = shading();
    let camera = camera();
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let mut bad = pose();
    bad.scale = I16F16::from_num(-1);
    let mut v = vec![ProjectedVertex::default(); 3];
    let e = Frame::new(&scene, &bad, RenderOptions::new(Rgb565::BLACK), &mut v).unwrap_err();
    assert_eq!(e, RenderError::Pose(PoseError::ScaleOutOfRange));

    assert_eq!(Viewport::new(0, 10), None);
    assert_eq!(Viewport::new(3000, 10), None);
    let vp = Viewport::new(32, 32).unwrap();
    assert_eq!(
        Camera::perspective(vp, 200.0, 1.0, 2.0),
        Err(SetupError::FieldOfView)
    );
    assert_eq!(
        Camera::perspective(vp, 40.0, 2.0, 1.0),
        Err(SetupError::DepthRange)
    );

    let lighting = Lighting::new([0.1; 3]);
    let check = |m: Material| Shading::<Rgb565>::new(&m, &lighting, Budget::default());
    assert!(matches!(
        check(Material::PLASTIC.with_shininess(0)),
        Err(SetupError::Material(_))
    ));
    assert!(matches!(
        check(Material::PLASTIC.with_shininess(4096)),
        Err(SetupError::Material(_))
    ));
    let mut m = Material::PLASTIC;
    m.ks = f32::NAN;
    assert!(matches!(check(m), Err(SetupError::Material(_))));
    m = Material::PLASTIC;
    m.color[1] = 1.5;
    assert!(matches!(check(m), Err(SetupError::Material(_))));

    let light = |dir: [f32; 3], i: f32| {
        Lighting::new([0.1; 3])
            .with_light(DirectionalLight::white(dir, i))
            .unwrap()
    };
    let s = |l: Lighting| Shading::<Rgb565>::new(&Material::PLASTIC, &l, Budget::default());
    assert!(matches!(
        s(light([0.0; 3], 1.0)),
        Err(SetupError::Light { index: 0, .. })
    ));
    assert!(matches!(
        s(light([f32::INFINITY, 0.0, 1.0], 1.0)),
        Err(SetupError::Light { .. })
    ));
    assert!(matches!(
        s(light([0.0, 0.0, 1.0], -1.0)),
        Err(SetupError::Light { .. })
    ));
    assert!(matches!(
        s(light([0.0, 0.0, 1.0], 100.0)),
        Err(SetupError::Light { .. })
    ));
    let mut five = Lighting::new([0.1; 3]);
    for _ in 0..4 {
        five = five
            .with_light(DirectionalLight::white([0.0, 0.0, 1.0], 0.2))
            .unwrap();
    }
    assert_eq!(
        five.with_light(DirectionalLight::white([0.0, 0.0, 1.0], 0.2))
            .unwrap_err(),
        SetupError::TooManyLights
    );
    let l = light([0.0, 0.0, 1.0], 1.0);
    for b in [
        Budget::Lsb(0.0),
        Budget::Lsb(f32::NAN),
        Budget::ExplicitQ(-1.0),
        Budget::ExplicitQ(99.0),
    ] {
        assert_eq!(
            Shading::<Rgb565>::new(&Material::PLASTIC, &l, b).unwrap_err(),
            SetupError::Budget
        );
    }
}

#[test]
fn bad_point_and_spot_lights_are_errors() {
    use glisten::setup::{PointLight, SpotLight};
    let shading = |l: glisten::setup::Light| {
        let lighting = Lighting::new([0.2; 3])
            .with_light(DirectionalLight::white([0.0, 0.0, 1.0], 1.0))
            .unwrap()
            .with_light(l)
            .unwrap();
        Shading::<Rgb565>::new(&Material::PLASTIC, &lighting, Budget::default()).map(|_| ())
    };
    let point = PointLight::white([0.0, 1.0, -3.0], 1.0, [1.0, 0.0, 0.5]);
    let spot = |inner: f32, outer: f32| SpotLight::new(point, [0.0, -1.0, 0.0], inner, outer);
    assert_eq!(shading(point.into()), Ok(()));
    assert_eq!(shading(spot(10.0, 20.0).into()), Ok(()));
    assert_eq!(shading(spot(20.0, 20.0).into()), Ok(()), "a hard edge");
    let reason = |r: Result<(), SetupError>| match r {
        Err(SetupError::Light { index: 1, reason }) => reason,
        other => panic!("{other:?}"),
    };
    for attenuation in [
        [0.0, 1.0, 1.0],
        [-1.0, 0.0, 0.0],
        [1.0, -0.1, 0.0],
        [1.0, 0.0, -0.1],
        [f32::NAN, 0.0, 0.0],
        [1.0, f32::INFINITY, 0.0],
        [1e-6, 1.0, 0.0],
    ] {
        let p = PointLight {
            attenuation,
            ..point
        };
        assert!(
            reason(shading(p.into())).contains("attenuation"),
            "{attenuation:?}"
        );
    }
    let far = PointLight {
        position: [5000.0, 0.0, 0.0],
        ..point
    };
    assert!(reason(shading(far.into())).contains("position"));
    let nan = PointLight {
        position: [0.0, f32::NAN, 0.0],
        ..point
    };
    assert!(reason(shading(nan.into())).contains("position"));
    // The brightest intensity, at d = 0, is intensity / a: within 16.
    let bright = PointLight::white([0.0; 3], 1.0, [0.01, 0.0, 1.0]);
    assert!(reason(shading(bright.into())).contains("below 16"));
    let dark = PointLight {
        intensity: [-1.0, 0.0, 0.0],
        ..point
    };
    assert!(reason(shading(dark.into())).contains("intensity"));
    assert!(reason(shading(spot(30.0, 20.0).into())).contains("inner"));
    assert!(reason(shading(spot(-1.0, 20.0).into())).contains("angles"));
    assert!(reason(shading(spot(10.0, 95.0).into())).contains("angles"));
    assert!(reason(shading(spot(f32::NAN, 20.0).into())).contains("angles"));
    let aimless = SpotLight::new(point, [0.0; 3], 10.0, 20.0);
    assert!(reason(shading(aimless.into())).contains("direction"));
    // Five lights of any kinds are too many.
    let mut lighting = Lighting::new([0.0; 3]);
    for _ in 0..4 {
        lighting = lighting.with_light(point).unwrap();
    }
    assert_eq!(
        lighting.clone().with_light(point).unwrap_err(),
        SetupError::TooManyLights
    );
    assert_eq!(
        lighting
            .with_light(DirectionalLight::white([0.0, 0.0, 1.0], 1.0))
            .unwrap_err(),
        SetupError::TooManyLights
    );
}

#[test]
fn a_light_or_the_eye_on_the_surface_does_not_panic() {
    use glisten::setup::{PointLight, SpotLight, Viewer};
    // The triangle is at z = -4 in view space, spanning +-1: lights on it,
    // behind it and at the eye, a spot pointing away, and the viewer local.
    let lights: [glisten::setup::Light; 5] = [
        PointLight::white([0.0, 0.0, -4.0], 1.0, [1.0, 0.0, 0.0]).into(),
        PointLight::white([0.3, -0.2, -4.0], 1.0, [1.0, 1.0, 1.0]).into(),
        PointLight::white([0.0, 0.0, -6.0], 1.0, [1.0, 0.0, 0.0]).into(),
        PointLight::white([0.0, 0.0, 0.0], 1.0, [1.0, 0.0, 0.0]).into(),
        SpotLight::new(
            PointLight::white([0.0, 0.0, -3.0], 1.0, [1.0, 0.0, 0.0]),
            [0.0, 0.0, 1.0],
            0.0,
            0.0,
        )
        .into(),
    ];
    for light in lights {
        let lighting = Lighting::new([0.2; 3])
            .with_light(light)
            .unwrap()
            .with_viewer(Viewer::Local);
        let shading =
            Shading::<Rgb565>::new(&Material::PLASTIC, &lighting, Budget::default()).unwrap();
        let p = positions();
        let n = vec![Normal::PLUS_Z; 3];
        let mesh = Mesh::new(&p, &n, &[[0, 1, 2]]).unwrap();
        for mode in ShadingMode::ALL {
            let r = render(mesh, &shading, &camera(), &pose(), mode, 8);
            check_stats(&r.stats, 1);
            assert!(r.stats.pixels_shaded > 0);
        }
    }
}
