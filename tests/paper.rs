//! The seed paper's edges-only test misses highlights inside triangles: on
//! a coarse 12x6 sphere with H through the centre of a face and n = 1000,
//! `Paper` loses the highlight while `Adaptive` matches `Blinn` within
//! 1 LSB (docs/method.md, section 3).

use embedded_graphics::pixelcolor::Rgb888;
use glisten::ShadingMode;
use glisten::math::trig::Angle;
use glisten::setup::{DirectionalLight, Material, demo};
use glisten_tests::image::max_difference;
use glisten_tests::meshes;
use glisten_tests::scene::{Stage, light_for_half_vector, render};

#[test]
fn edges_only_test_loses_a_highlight_inside_a_face() {
    let sphere = meshes::sphere(12, 6);
    let mesh = sphere.mesh().expect("valid mesh");
    let mut stage = Stage::demo(240, Material::PLASTIC.with_shininess(1000));
    let pose = demo::pose(&mesh, Angle::from_degrees(10), 0, 1, stage.distance);
    // The face whose centre normal faces the camera most directly, in view
    // space (rows of the pose's rotation map model to view).
    let rot = pose
        .rotation
        .0
        .map(|r| r.map(|x| f64::from(x) / f64::from(1u32 << 30)));
    let to_view = |v: [f64; 3]| -> [f64; 3] {
        core::array::from_fn(|i| (0..3).map(|k| rot[i][k] * v[k]).sum())
    };
    let centre = |t: &[u16; 3]| -> [f64; 3] {
        let mut c = [0.0; 3];
        for &i in t {
            let n = sphere.normals[usize::from(i)].to_i32();
            for k in 0..3 {
                c[k] += f64::from(n[k]);
            }
        }
        let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        c.map(|x| x / len)
    };
    let h = sphere
        .triangles
        .iter()
        .map(|t| to_view(centre(t)))
        .max_by(|a, b| a[2].total_cmp(&b[2]))
        .unwrap();
    stage = stage.with_lights(&[DirectionalLight::white(light_for_half_vector(h), 1.0)]);
    let shading = stage.shading::<Rgb888>();
    let camera = stage.camera();
    let blinn = render(mesh, &shading, &camera, &pose, ShadingMode::Blinn, 0);
    let adaptive = render(mesh, &shading, &camera, &pose, ShadingMode::Adaptive, 0);
    let paper = render(mesh, &shading, &camera, &pose, ShadingMode::Paper, 0);
    let floor = blinn.stats.specular_significant.unwrap();
    let (d_adaptive, _) = max_difference(&blinn.image, &adaptive.image);
    let (d_paper, paper_pixels) = max_difference(&blinn.image, &paper.image);
    eprintln!(
        "coarse sphere, n = 1000, H at a face centre: {floor} pixels with a significant term; \
         adaptive differs by at most {d_adaptive} LSB; paper by up to {d_paper} LSB on \
         {paper_pixels} pixels, evaluating {} terms",
        paper.stats.specular_evaluated
    );
    assert!(floor > 200, "the highlight covers {floor} pixels");
    assert!(d_adaptive <= 1);
    assert_eq!(adaptive.stats.specular_evaluated, floor);
    // The highlight's peak is ks = 0.6 of full scale: about 150 codes.
    assert!(d_paper >= 100, "paper differs by only {d_paper} LSB");
    assert!(paper_pixels as u32 >= floor / 2);
    assert!(paper.stats.specular_evaluated < floor / 10);
}
