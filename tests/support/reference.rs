//! An f64 reference renderer, to measure the fixed-point renderer's error.
//!
//! It takes the fixed renderer's own projected vertex positions (so both
//! cover exactly the same pixels, with the same top-left rule) and does
//! everything else exactly in f64: barycentric weights, perspective-correct
//! interpolation with the exact `w` of each vertex, renormalisation, the
//! light and half vectors rotated into the model, `cos^n`, and the final
//! rounding to codes. The inputs it shares with the fixed renderer are the
//! scene's definition: the quantised mesh (16.16 positions, Q1.14 normals),
//! the pose, the camera's near and far planes, the material and lights.

use glisten::setup::{Light, Lighting, Material, Viewer};
use glisten::transform::Outcode;
use glisten::{Camera, Mesh, OutputColor, Pose, ProjectedVertex};

/// The output codes per pixel (`None`: background).
#[derive(Debug)]
pub struct ReferenceImage {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// The output code of each pixel, row by row (`None`: background).
    pub codes: Vec<Option<[i32; 3]>>,
    /// Pixels whose result is a tie rather than a shading question: another
    /// triangle is within [`AMBIGUOUS_DEPTH`] of the nearest one (which
    /// surface a 16-bit depth buffer shows is then arbitrary: the teapot's
    /// spout and handle pass through its body), or the pixel is within
    /// [`AMBIGUOUS_COSINE`] of a light's terminator while that light's
    /// specular term is visible (Blinn's `S = 0 where N.L <= 0` makes the
    /// term jump there, so any rounding of the normal flips it).
    pub ambiguous: Vec<bool>,
}

/// `|N.L|` below which a pixel is on a light's terminator.
pub const AMBIGUOUS_COSINE: f64 = 2e-3;

/// Depth gap (in the renderer's depth units, 1/65535 of near-to-far) below
/// which the visible surface at a pixel is ambiguous.
pub const AMBIGUOUS_DEPTH: f64 = 4.0 / 65535.0;

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalize(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    a.map(|c| c / n)
}

/// Renders `mesh` in f64 (Blinn everywhere) using the fixed renderer's
/// `vertices` for coverage; see the module doc.
pub fn render_reference<C: OutputColor>(
    mesh: Mesh<'_>,
    pose: &Pose,
    camera: &Camera,
    material: &Material,
    lighting: &Lighting,
    vertices: &[ProjectedVertex],
) -> ReferenceImage {
    let vp = camera.viewport();
    let (w, h) = (usize::from(vp.width()), usize::from(vp.height()));
    let rot: [[f64; 3]; 3] = pose
        .rotation
        .0
        .map(|row| row.map(|r| f64::from(r) / f64::from(1u32 << 30)));
    let scale = pose.scale.to_num::<f64>();
    let pivot = pose.pivot.to_bits().map(|b| f64::from(b) / 65536.0);
    let position = pose.position.to_bits().map(|b| f64::from(b) / 65536.0);
    let to_model = |v: [f64; 3]| -> [f64; 3] {
        core::array::from_fn(|j| (0..3).map(|k| rot[k][j] * v[k]).sum())
    };
    let viewer = to_model([0.0, 0.0, 1.0]);
    // A view-space point in model space: pivot + R^T (v - position) / scale.
    let point_to_model = |v: [f64; 3]| -> [f64; 3] {
        let d = to_model(core::array::from_fn(|k| v[k] - position[k]));
        core::array::from_fn(|k| pivot[k] + d[k] / scale)
    };
    let eye = (lighting.viewer() == Viewer::Local).then(|| point_to_model([0.0; 3]));
    // Point and spot lights in model space: position, intensity / a,
    // [b / a, c / a] per view-space unit, and the spot's axis with
    // (cos outer, cos inner).
    #[allow(clippy::type_complexity)]
    let locals: Vec<([f64; 3], [f64; 3], [f64; 2], Option<([f64; 3], f64, f64)>)> = lighting
        .local_lights()
        .iter()
        .map(|l| {
            let (point, spot) = match l {
                Light::Point(p) => (*p, None),
                Light::Spot(s) => (s.point(), Some(s)),
                Light::Directional(_) => unreachable!("local lights only"),
            };
            let [a, b, c] = point.attenuation.map(f64::from);
            let spot = spot.map(|s| {
                let axis = normalize(to_model(normalize(s.direction.map(f64::from))));
                let cos = |deg: f32| f64::from(deg).to_radians().cos();
                (axis, cos(s.outer), cos(s.inner))
            });
            (
                point_to_model(point.position.map(f64::from)),
                point.intensity.map(|i| f64::from(i) / a),
                [b / a, c / a],
                spot,
            )
        })
        .collect();
    let model_positions: Vec<[f64; 3]> = mesh
        .positions()
        .iter()
        .map(|p| p.to_bits().map(|b| f64::from(b) / 65536.0))
        .collect();
    let lights: Vec<([f64; 3], [f64; 3], [f64; 3])> = lighting
        .lights()
        .iter()
        .map(|l| {
            let dir = normalize(l.direction.map(f64::from));
            let lm = normalize(to_model(dir));
            let hm = normalize(core::array::from_fn(|k| lm[k] + viewer[k]));
            (lm, hm, l.intensity.map(f64::from))
        })
        .collect();
    let color = material.color.map(f64::from);
    let (ka, kd, ks) = (
        f64::from(material.ka),
        f64::from(material.kd),
        f64::from(material.ks),
    );
    let n_exp = i32::from(material.shininess);
    let ambient: [f64; 3] =
        core::array::from_fn(|c| f64::from(lighting.ambient[c]) * ka * color[c]);
    let (near, far) = (camera.near().to_num::<f64>(), camera.far().to_num::<f64>());

    let wv: Vec<f64> = mesh
        .positions()
        .iter()
        .map(|p| {
            let d: [f64; 3] =
                core::array::from_fn(|k| f64::from(p.to_bits()[k]) / 65536.0 - pivot[k]);
            let vz = position[2] + scale * (0..3).map(|k| rot[2][k] * d[k]).sum::<f64>();
            -vz
        })
        .collect();
    let normals: Vec<[f64; 3]> = mesh
        .normals()
        .iter()
        .map(|n| n.to_i32().map(|c| f64::from(c) / 16384.0))
        .collect();

    let mut depth = vec![f64::INFINITY; w * h];
    let mut second = vec![f64::INFINITY; w * h];
    let mut codes = vec![None; w * h];
    let mut terminator = vec![false; w * h];
    for tri in mesh.triangles() {
        let idx = tri.map(usize::from);
        let pv = idx.map(|i| vertices[i]);
        let or = pv.iter().fold(0, |a, v| a | v.outcode.bits());
        assert_eq!(
            or & Outcode::CLIP.bits(),
            0,
            "the reference renders unclipped scenes only"
        );
        let x = pv.map(|v| i64::from(v.x));
        let y = pv.map(|v| i64::from(v.y));
        let area2 = (y[1] - y[0]) * (x[2] - x[0]) - (x[1] - x[0]) * (y[2] - y[0]);
        if area2 <= 0 {
            continue;
        }
        let edges = [(1, 2), (2, 0), (0, 1)];
        // Pixel i has its centre at 16 i + 8 - 8 size: the bounding box.
        let range = |lo: i64, hi: i64, size: usize| {
            let s = size as i64;
            let first = (lo - 8 + 8 * s + 15).div_euclid(16).max(0);
            let last = (hi - 8 + 8 * s).div_euclid(16).min(s - 1);
            first as usize..=last.max(first - 1) as usize
        };
        let ys = range(*y.iter().min().unwrap(), *y.iter().max().unwrap(), h);
        let xs = range(*x.iter().min().unwrap(), *x.iter().max().unwrap(), w);
        for py in ys {
            let cy = 16 * py as i64 + 8 - 8 * h as i64;
            for px in xs.clone() {
                let cx = 16 * px as i64 + 8 - 8 * w as i64;
                let mut e = [0i64; 3];
                let mut inside = true;
                for (k, &(a, b)) in edges.iter().enumerate() {
                    let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
                    e[k] = dy * (cx - x[a]) - dx * (cy - y[a]);
                    let top_left = (dy == 0 && dx < 0) || dy > 0;
                    inside &= e[k] > 0 || (e[k] == 0 && top_left);
                }
                if !inside {
                    continue;
                }
                let lambda = e.map(|v| v as f64 / area2 as f64);
                let mu: [f64; 3] = core::array::from_fn(|k| lambda[k] / wv[idx[k]]);
                let inv_w: f64 = mu.iter().sum();
                let wp = 1.0 / inv_w;
                let z = far * (wp - near) / ((far - near) * wp);
                let i = py * w + px;
                if z >= depth[i] {
                    second[i] = second[i].min(z);
                    continue;
                }
                second[i] = depth[i];
                depth[i] = z;
                let n = normalize(core::array::from_fn(|c| {
                    (0..3).map(|k| mu[k] * normals[idx[k]][c]).sum::<f64>()
                }));
                let mut intensity = ambient;
                terminator[i] = false;
                // The surface point, perspective-correct, and what varies
                // with it: V, and each point or spot light's L and factor.
                let p: [f64; 3] = core::array::from_fn(|c| {
                    (0..3)
                        .map(|k| mu[k] * model_positions[idx[k]][c])
                        .sum::<f64>()
                        / inv_w
                });
                let v = eye.map_or(viewer, |e| normalize(core::array::from_fn(|k| e[k] - p[k])));
                let half = |l: [f64; 3]| {
                    let sum: [f64; 3] = core::array::from_fn(|k| l[k] + v[k]);
                    if dot(sum, sum) < 1e-18 {
                        [0.0; 3]
                    } else {
                        normalize(sum)
                    }
                };
                let mut shaded: Vec<([f64; 3], [f64; 3], [f64; 3])> = lights
                    .iter()
                    .map(|&(l, hv, il)| (l, if eye.is_some() { half(l) } else { hv }, il))
                    .collect();
                for &(lp, il, [b, c], spot) in &locals {
                    let to: [f64; 3] = core::array::from_fn(|k| lp[k] - p[k]);
                    let d = dot(to, to).sqrt();
                    let l = normalize(to);
                    let dv = d * scale;
                    let mut s = 1.0 / (1.0 + b * dv + c * dv * dv);
                    if let Some((axis, co, ci)) = spot {
                        let cos = -dot(l, axis);
                        s *= if cos <= co {
                            0.0
                        } else if cos >= ci {
                            1.0
                        } else {
                            let t = (cos - co) / (ci - co);
                            t * t * (3.0 - 2.0 * t)
                        };
                    }
                    shaded.push((l, half(l), il.map(|x| x * s)));
                }
                for &(l, hv, il) in &shaded {
                    let cl = dot(n, l);
                    let ch = dot(n, hv);
                    let visible = ch > 0.0 && ks * ch.powi(n_exp) * 255.0 >= 0.5;
                    terminator[i] |= cl.abs() < AMBIGUOUS_COSINE && visible;
                    for c in 0..3 {
                        if cl > 0.0 {
                            intensity[c] += il[c] * kd * color[c] * cl;
                            if ch > 0.0 {
                                intensity[c] += il[c] * ks * ch.powi(n_exp);
                            }
                        }
                    }
                }
                codes[i] = Some(core::array::from_fn(|c| {
                    let max = f64::from(C::MAX_CODE[c]);
                    (intensity[c].min(1.0) * max).round() as i32
                }));
            }
        }
    }
    let ambiguous = (0..w * h)
        .map(|i| second[i] - depth[i] < AMBIGUOUS_DEPTH || terminator[i])
        .collect();
    ReferenceImage {
        width: w,
        height: h,
        codes,
        ambiguous,
    }
}
