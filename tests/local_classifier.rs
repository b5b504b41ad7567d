//! Properties of the local-lighting classification
//! (`glisten::shade::classify_local`): for random triangles under random
//! point lights, spot lights and a near viewer, a triangle classed Lambert
//! for a light has no point (a barycentric grid, evaluated exactly in f64:
//! the interpolated normal, `L`, `V`, `H`, the attenuation and the spot
//! factor at that point) whose specular term reaches 1 LSB; and the
//! classification does decide (classes a fair share of triangles Lambert),
//! so the property is not vacuous.

use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use glisten::OutputColor;
use glisten::Pose;
use glisten::math::trig::Angle;
use glisten::math::{I16F16, Normal, Vec3};
use glisten::setup::{Budget, Lighting, Material, PointLight, SpotLight, Viewer};
use glisten::shade::{COS_NEVER, Shading, classify_local};
use glisten_tests::rng::Rng;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    a.map(|c| c / n)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|k| a[k] - b[k])
}

/// One random case: where the triangle is, its normals, the light and the
/// viewer.
#[derive(Clone, Debug)]
struct Case {
    /// Model-space centre and vertex offsets (times `size`).
    centre: [f64; 3],
    offsets: [[f64; 3]; 3],
    size: f64,
    /// Base normal and perturbations (times `spread`).
    normal: [f64; 3],
    bends: [[f64; 3]; 3],
    spread: f64,
    /// View space.
    light: [f64; 3],
    /// The spot's axis and (inner, outer) in degrees, if a spot.
    spot: Option<([f64; 3], f64, f64)>,
    attenuation: [f64; 3],
    local_viewer: bool,
    shininess: u16,
    yaw: i32,
    distance: f64,
}

/// What the renderer would be given for a case, and the f64 model of it.
struct Built<C> {
    shading: Shading<C>,
    pose: Pose,
    positions: [Vec3; 3],
    normals: [Normal; 3],
    /// f64 versions of the quantised inputs (model space).
    p: [[f64; 3]; 3],
    n: [[f64; 3]; 3],
    light_m: [f64; 3],
    eye_m: Option<[f64; 3]>,
    viewer_m: [f64; 3],
    axis_m: Option<[f64; 3]>,
}

fn build<C: OutputColor>(case: &Case) -> Option<Built<C>> {
    let positions: [Vec3; 3] = core::array::from_fn(|k| {
        let v: [f64; 3] = core::array::from_fn(|d| case.centre[d] + case.size * case.offsets[k][d]);
        Vec3::from_bits(
            (v[0] * 65536.0) as i32,
            (v[1] * 65536.0) as i32,
            (v[2] * 65536.0) as i32,
        )
    });
    let mut normals = [Normal::PLUS_Z; 3];
    for (k, n) in normals.iter_mut().enumerate() {
        let d: [f64; 3] = core::array::from_fn(|c| case.normal[c] + case.spread * case.bends[k][c]);
        *n = Normal::from_direction(d.map(|c| (c * (1u64 << 40) as f64) as i64))?;
    }
    let light = PointLight::new(
        case.light.map(|c| c as f32),
        [1.0, 0.8, 0.9],
        case.attenuation.map(|c| c as f32),
    );
    let mut lighting = Lighting::new([0.1; 3]);
    lighting = match case.spot {
        None => lighting.with_light(light).ok()?,
        Some((axis, inner, outer)) => lighting
            .with_light(SpotLight::new(
                light,
                axis.map(|c| c as f32),
                inner as f32,
                outer as f32,
            ))
            .ok()?,
    };
    if case.local_viewer {
        lighting = lighting.with_viewer(Viewer::Local);
    }
    let material = Material::new([0.8, 0.5, 0.3], 0.1, 0.6, 0.9, case.shininess);
    let shading = Shading::<C>::new(&material, &lighting, Budget::default()).ok()?;
    let pose = Pose::turntable(
        Vec3::ZERO,
        I16F16::ONE,
        Angle::from_degrees(case.yaw),
        Angle::from_degrees(20),
        I16F16::from_num(case.distance),
    );
    let rot: [[f64; 3]; 3] = pose
        .rotation
        .0
        .map(|row| row.map(|r| f64::from(r) / f64::from(1u32 << 30)));
    let position = pose.position.to_bits().map(|b| f64::from(b) / 65536.0);
    // Model = R^T (view - position) (pivot 0, scale 1).
    let to_model_dir = |v: [f64; 3]| -> [f64; 3] {
        core::array::from_fn(|j| (0..3).map(|k| rot[k][j] * v[k]).sum())
    };
    let to_model = |v: [f64; 3]| to_model_dir(sub(v, position));
    let light_q = case
        .light
        .map(|c| f64::from((c as f32 * 65536.0).round()) / 65536.0);
    Some(Built {
        p: positions.map(|v| v.to_bits().map(|b| f64::from(b) / 65536.0)),
        n: normals.map(|n| n.to_i32().map(|c| f64::from(c) / 16384.0)),
        light_m: to_model(light_q),
        eye_m: case.local_viewer.then(|| to_model([0.0; 3])),
        viewer_m: to_model_dir([0.0, 0.0, 1.0]),
        axis_m: case.spot.map(|(a, _, _)| normalize(to_model_dir(a))),
        shading,
        pose,
        positions,
        normals,
    })
}

fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    if x <= lo {
        return 0.0;
    }
    if x >= hi {
        return 1.0;
    }
    let t = (x - lo) / (hi - lo);
    t * t * (3.0 - 2.0 * t)
}

/// The largest specular term (in output LSBs, over the channels) at any
/// point of a `k`-step barycentric grid, exactly in f64.
fn largest_term<C: OutputColor>(case: &Case, b: &Built<C>, k: usize) -> f64 {
    let [a, lin, quad] = case.attenuation;
    let ks = 0.9;
    let intensity = [1.0, 0.8, 0.9];
    let mut best = 0f64;
    for i in 0..=k {
        for j in 0..=(k - i) {
            let w = [i as f64 / k as f64, j as f64 / k as f64];
            let w = [w[0], w[1], 1.0 - w[0] - w[1]];
            let p: [f64; 3] = core::array::from_fn(|c| (0..3).map(|v| w[v] * b.p[v][c]).sum());
            let n = normalize(core::array::from_fn(|c| {
                (0..3).map(|v| w[v] * b.n[v][c]).sum()
            }));
            let to_light = sub(b.light_m, p);
            let d = norm(to_light);
            let l = normalize(to_light);
            let v = match b.eye_m {
                Some(e) => normalize(sub(e, p)),
                None => b.viewer_m,
            };
            let sum: [f64; 3] = core::array::from_fn(|c| l[c] + v[c]);
            if norm(sum) < 1e-9 || dot(n, l) <= 0.0 {
                continue;
            }
            let h = normalize(sum);
            let cos_h = dot(n, h);
            if cos_h <= 0.0 {
                continue;
            }
            let mut s = 1.0 / (1.0 + lin / a * d + quad / a * d * d);
            if let (Some(axis), Some((_, inner, outer))) = (b.axis_m, case.spot) {
                let cos = -dot(l, axis);
                let (ci, co) = (inner.to_radians().cos(), outer.to_radians().cos());
                s *= if inner == outer {
                    f64::from(u8::from(cos > co))
                } else {
                    smoothstep(co, ci, cos)
                };
            }
            for (il, code) in intensity.iter().zip(C::MAX_CODE) {
                let term = s * il / a * ks * cos_h.powi(i32::from(case.shininess));
                best = best.max(term * f64::from(code));
            }
        }
    }
    best
}

/// Classifies a case and, if Lambert, checks the grid: returns whether it
/// was classed Lambert (for a live light) and the largest term then.
fn check<C: OutputColor>(case: &Case) -> Option<(bool, f64)> {
    let b = build::<C>(case)?;
    let class = classify_local(&b.shading, &b.pose, b.positions, b.normals, 0);
    if class.needs_specular {
        return Some((false, 0.0));
    }
    let worst = largest_term(case, &b, 24);
    let live = class.cut_q30 != COS_NEVER;
    Some((live, worst))
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0f64..1.0).prop_filter("non-zero", |v| norm(*v) > 0.1)
}

fn case() -> impl Strategy<Value = Case> {
    (
        (
            vec3(),
            prop::array::uniform3(vec3()),
            prop_oneof![0.005f64..0.05, 0.05f64..0.3],
        ),
        (vec3(), prop::array::uniform3(vec3()), 0.0f64..0.3),
        (
            prop::array::uniform3(-2.5f64..2.5),
            prop::option::of((vec3(), 0.0f64..30.0, 0.0f64..30.0)),
            prop_oneof![
                Just([1.0, 0.0, 0.0]),
                Just([1.0, 0.3, 0.5]),
                Just([0.25, 0.0, 0.6])
            ],
        ),
        (
            any::<bool>(),
            prop_oneof![Just(1u16), Just(8), Just(64), Just(512), Just(2048)],
            0i32..360,
            1.5f64..4.0,
        ),
    )
        .prop_map(
            |(
                (centre, offsets, size),
                (normal, bends, spread),
                (light, spot, attenuation),
                rest,
            )| {
                let (local_viewer, shininess, yaw, distance) = rest;
                Case {
                    centre: centre.map(|c| c * 0.8),
                    offsets,
                    size,
                    normal,
                    bends,
                    spread,
                    light: [light[0], light[1], light[2] - distance],
                    spot: spot.map(|(axis, a, b)| (axis, a.min(b), a.max(b))),
                    attenuation,
                    local_viewer,
                    shininess,
                    yaw,
                    distance,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 3000,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    /// Never a false Lambert: no grid point of a triangle classed Lambert for
    /// the light has a specular term of 1 LSB or more, in either format.
    #[test]
    fn lambert_means_no_term_reaches_an_lsb(case in case()) {
        if let Some((_, worst)) = check::<Rgb565>(&case) {
            prop_assert!(worst < 1.0, "Rgb565: a term of {worst} LSB in a Lambert triangle");
        }
        if let Some((_, worst)) = check::<Rgb888>(&case) {
            prop_assert!(worst < 1.0, "Rgb888: a term of {worst} LSB in a Lambert triangle");
        }
    }
}

/// The classification decides: over random small triangles with sharp
/// highlights (n >= 64), a good share are classed Lambert for a live light
/// (the bound is not a fallback to Blinn everywhere), every one of them
/// with no term reaching 1 LSB (and the largest seen is reported against
/// the specular share of the budget, half an LSB); and some triangles
/// outside a spot's cone get no term at all.
#[test]
fn the_bound_decides_and_holds() {
    let mut rng = Rng(0x2545_F491_4F6C_DD1D);
    let (mut cases, mut lambert, mut outside, mut worst) = (0usize, 0usize, 0u32, 0f64);
    while cases < 4000 {
        let spot = (rng.uniform() < 0.4).then(|| {
            let a = rng.range(5.0, 30.0);
            (
                [rng.range(-0.3, 0.3), -1.0, rng.range(-0.3, 0.3)],
                a,
                a + rng.range(0.0, 10.0),
            )
        });
        let distance = rng.range(2.0, 4.0);
        let case = Case {
            centre: rng.vec().map(|c| c * 0.8),
            offsets: [rng.vec(), rng.vec(), rng.vec()],
            size: rng.range(0.01, 0.08),
            normal: rng.vec(),
            bends: [rng.vec(), rng.vec(), rng.vec()],
            spread: rng.range(0.0, 0.15),
            light: [
                rng.range(-2.0, 2.0),
                rng.range(0.5, 2.5),
                rng.range(-1.5, 1.5) - distance,
            ],
            spot,
            attenuation: [1.0, rng.range(0.0, 0.5), rng.range(0.0, 0.5)],
            local_viewer: rng.uniform() < 0.5,
            shininess: [64, 512, 2048][cases % 3],
            yaw: (rng.uniform() * 360.0) as i32,
            distance,
        };
        let Some(b) = build::<Rgb888>(&case) else {
            continue;
        };
        cases += 1;
        let class = classify_local(&b.shading, &b.pose, b.positions, b.normals, 0);
        if class.cut_q30 == COS_NEVER {
            outside += u32::from(case.spot.is_some());
        }
        if !class.needs_specular {
            lambert += usize::from(class.cut_q30 != COS_NEVER);
            let t = largest_term(&case, &b, 16);
            assert!(t < 1.0, "a term of {t} LSB in a Lambert triangle: {case:?}");
            worst = worst.max(t);
        }
    }
    eprintln!(
        "local classifier: {cases} cases, {lambert} classed Lambert for a live light, \
         {outside} with no term from a spot; the largest term in a Lambert triangle is \
         {worst:.4} LSB ({:.1}% of the specular share)",
        100.0 * worst / 0.5
    );
    assert!(
        lambert * 3 > cases,
        "only {lambert} of {cases} classed Lambert"
    );
    assert!(outside > 0, "no triangle was found outside a spot");
}
