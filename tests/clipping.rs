//! Clipping at the near plane: planes that cross it (a floor under the
//! camera, reaching behind it, and random planar grids in random poses)
//! cover exactly the pixels an exact reference says they cover, with no
//! pixel drawn twice (`MockDisplay` panics on overdraw) and no crack.
//!
//! The reference is the visible part of the plane, computed in f64: the
//! grid's outer boundary (its interior vertices are jittered within the
//! plane, so the union of its triangles is the boundary's inside) in view
//! space, clipped to `near <= w <= far`, projected with the camera's focal
//! constant and tested at each pixel centre. A pixel centre closer to the
//! boundary than the renderer's rounding can move it is left out of the
//! comparison; every other pixel must match.
//!
//! The random cases leave out two kinds of scene that are not about
//! clipping's cuts: grids so close to edge-on that snapping vertices to the
//! sub-pixel grid folds the mesh itself, and clipped polygons with a
//! corner within 2 sub-pixels of the chord of its neighbours, which
//! rounding can twist (a limitation the clipper cannot remove alone; the
//! test `twisted_near_edge` keeps the case the property found, and expects
//! its one pixel drawn twice).
//! About 2% of the cases that cross the near plane are of the second kind.

use embedded_graphics::mock_display::MockDisplay;
use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use embedded_graphics::prelude::Point;
use glisten::math::trig::Angle;
use glisten::math::{I16F16, Normal, Rotation, Vec3};
use glisten::setup::{Budget, DirectionalLight, Lighting, Material};
use glisten::{
    Camera, Frame, Mesh, Pose, ProjectedVertex, RenderOptions, Scene, Shading, ShadingMode,
    Viewport,
};
use glisten_tests::scene::{check_stats, render};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// `MockDisplay`'s fixed size.
const SIZE: u16 = 64;

fn bits(v: f64) -> i32 {
    (v * 65536.0).round() as i32
}

fn vec3(p: [f64; 3]) -> Vec3 {
    Vec3::from_bits(bits(p[0]), bits(p[1]), bits(p[2]))
}

fn to_f64(v: Vec3) -> [f64; 3] {
    v.to_bits().map(|b| f64::from(b) / 65536.0)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A planar grid: `n` x `n` quads spanning `origin + a u + b v` for `a`, `b`
/// in `[0, 1]`, interior vertices moved within the plane by up to half of
/// `jitter` of a cell along each side (xorshift `seed`): below 0.5 no
/// triangle folds over (at a quarter of a cell, a corner of one can reach
/// the diagonal). Its front is `u x v`, or the back if `flip`.
struct Grid {
    positions: Vec<Vec3>,
    normals: Vec<Normal>,
    triangles: Vec<[u16; 3]>,
    /// Indices of the corners at `a, b` = (0, 0), (1, 0), (1, 1), (0, 1).
    corners: [usize; 4],
}

impl Grid {
    fn new(
        origin: [f64; 3],
        u: [f64; 3],
        v: [f64; 3],
        n: usize,
        jitter: f64,
        seed: u64,
        flip: bool,
    ) -> Self {
        let mut state = seed | 1;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut positions = vec![];
        for j in 0..=n {
            for i in 0..=n {
                let interior = i > 0 && j > 0 && i < n && j < n;
                let (da, db) = if interior {
                    (rnd() * jitter, rnd() * jitter)
                } else {
                    (0.0, 0.0)
                };
                let a = (i as f64 + da) / n as f64;
                let b = (j as f64 + db) / n as f64;
                positions.push(vec3(core::array::from_fn(|k| {
                    origin[k] + a * u[k] + b * v[k]
                })));
            }
        }
        let at = |i: usize, j: usize| (j * (n + 1) + i) as u16;
        let mut triangles = vec![];
        for j in 0..n {
            for i in 0..n {
                // Counter-clockwise seen from the side u x v points to.
                let mut t = [
                    [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                    [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                ];
                if flip {
                    t.iter_mut().for_each(|t| t.swap(1, 2));
                }
                triangles.extend(t);
            }
        }
        let mut front = cross(u, v);
        if flip {
            front = front.map(|c| -c);
        }
        let scale = 16384.0 / dot(front, front).sqrt();
        let normal = Normal::from_direction(front.map(|c| (c * scale).round() as i64)).unwrap();
        Self {
            normals: vec![normal; positions.len()],
            corners: [
                usize::from(at(0, 0)),
                usize::from(at(n, 0)),
                usize::from(at(n, n)),
                usize::from(at(0, n)),
            ],
            positions,
            triangles,
        }
    }

    fn mesh(&self) -> Mesh<'_> {
        Mesh::new(&self.positions, &self.normals, &self.triangles).unwrap()
    }
}

fn shading<C: glisten::OutputColor>() -> Shading<C> {
    let lighting = Lighting::new([0.2; 3])
        .with_light(DirectionalLight::white([0.3, 0.4, 1.0], 1.0))
        .unwrap();
    Shading::new(&Material::PLASTIC, &lighting, Budget::default()).unwrap()
}

fn identity() -> Pose {
    Pose {
        rotation: Rotation::IDENTITY,
        scale: I16F16::ONE,
        pivot: Vec3::ZERO,
        position: Vec3::ZERO,
    }
}

/// The camera's focal constant `K` (sub-pixels per unit at depth 1), read
/// back from a probe vertex projected 500 to 1000 pixels from the centre.
fn focal(camera: &Camera) -> f64 {
    let shading = shading::<Rgb888>();
    let w = 1.0;
    // Start small (K is at most 2^20) and move out to about 16000 sub-pixels.
    let mut x = 1.0 / 1024.0;
    loop {
        let probe = [vec3([x, 0.0, -w])];
        let mesh = Mesh::new(&probe, &[Normal::PLUS_Z], &[]).unwrap();
        let scene = Scene {
            mesh,
            shading: &shading,
            camera,
        };
        let mut v = [ProjectedVertex::default()];
        drop(
            Frame::new(
                &scene,
                &identity(),
                RenderOptions::new(Rgb888::BLACK),
                &mut v,
            )
            .unwrap(),
        );
        let s = f64::from(v[0].x);
        let clipped = v[0].outcode.intersects(glisten::transform::Outcode::CLIP);
        if s >= 8000.0 || clipped {
            assert!(s >= 8000.0 && !clipped, "probe at {x}: {v:?}");
            return s * w / (f64::from(bits(x)) / 65536.0);
        }
        x *= (12000.0 / s.max(1.0)).min(2.0);
    }
}

/// Which pixels of a `SIZE` x `SIZE` view the pieces of `grid` at `pose`
/// cover, drawn into a `MockDisplay` that panics on a pixel drawn twice.
fn coverage(grid: &Grid, pose: &Pose, camera: &Camera) -> Vec<bool> {
    let shading = shading::<Rgb888>();
    let mesh = grid.mesh();
    let scene = Scene {
        mesh,
        shading: &shading,
        camera,
    };
    let mut vertices = vec![ProjectedVertex::default(); mesh.vertex_count()];
    let frame = Frame::new(
        &scene,
        pose,
        RenderOptions::new(Rgb888::BLACK),
        &mut vertices,
    )
    .unwrap();
    let mut display = MockDisplay::<Rgb888>::new();
    display.set_allow_overdraw(false);
    display.set_allow_out_of_bounds_drawing(false);
    frame
        .draw_coverage(&mut display, |i, _| Rgb888::new((i % 251) as u8, 255, 0))
        .unwrap();
    let size = usize::from(SIZE);
    let mut covered = vec![false; size * size];
    for y in 0..size {
        for x in 0..size {
            covered[y * size + x] = display.get_pixel(Point::new(x as i32, y as i32)).is_some();
        }
    }
    covered
}

/// The reference's verdict on one pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Truth {
    In,
    Out,
    /// Within the margin of the boundary.
    Close,
}

/// Model space to view space as the pose places it (in f64), as
/// `(x, y, w)` with `w = -z`.
fn to_view(pose: &Pose) -> impl Fn(Vec3) -> [f64; 3] {
    let rot = pose
        .rotation
        .0
        .map(|r| r.map(|e| f64::from(e) / f64::from(1u32 << 30)));
    let scale = pose.scale.to_num::<f64>();
    let (pivot, position) = (to_f64(pose.pivot), to_f64(pose.position));
    move |p| {
        let p = to_f64(p);
        let v: [f64; 3] = core::array::from_fn(|r| {
            position[r] + scale * (0..3).map(|c| rot[r][c] * (p[c] - pivot[c])).sum::<f64>()
        });
        [v[0], v[1], -v[2]]
    }
}

/// Sutherland-Hodgman in f64: the part of the convex polygon `poly` where
/// `d >= 0`.
fn clip(poly: Vec<[f64; 3]>, d: impl Fn(&[f64; 3]) -> f64) -> Vec<[f64; 3]> {
    let mut out = vec![];
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (da, db) = (d(&a), d(&b));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(core::array::from_fn(|j| a[j] + t * (b[j] - a[j])));
        }
    }
    out
}

/// The visible part of the grid: its boundary in view space, clipped to
/// `near <= w <= far` and projected, as lines `a x + b y + c >= 0` in
/// sub-pixels from the viewport centre (y down), `(a, b)` of unit length.
/// Empty if nothing is left.
fn visible_region(grid: &Grid, pose: &Pose, camera: &Camera, k: f64) -> Vec<[f64; 3]> {
    let view = to_view(pose);
    let poly = grid
        .corners
        .iter()
        .map(|&i| view(grid.positions[i]))
        .collect();
    let (near, far) = (camera.near().to_num::<f64>(), camera.far().to_num::<f64>());
    let poly = clip(clip(poly, |p| p[2] - near), |p| far - p[2]);
    if poly.len() < 3 {
        return vec![];
    }
    let screen: Vec<[f64; 2]> = poly
        .iter()
        .map(|p| [k * p[0] / p[2], -k * p[1] / p[2]])
        .collect();
    let area: f64 = (0..screen.len())
        .map(|i| {
            let (a, b) = (screen[i], screen[(i + 1) % screen.len()]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    let orientation = area.signum();
    (0..screen.len())
        .filter_map(|i| {
            let (p, q) = (screen[i], screen[(i + 1) % screen.len()]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len = (dx * dx + dy * dy).sqrt();
            // Points closer together than this add no pixel to the boundary.
            (len > 1e-9).then(|| {
                let (a, b) = (-dy * orientation / len, dx * orientation / len);
                [a, b, -(a * p[0] + b * p[1])]
            })
        })
        .collect()
}

/// The smallest turn, in sub-pixels, of the polygons the clipper makes
/// of the triangles it clips (computed exactly, in f64): how far a vertex
/// of one is from the chord of its two neighbours. Below a couple of
/// sub-pixels, rounding the vertices to the sub-pixel grid can twist the
/// polygon, and its fan then overlaps a neighbour along a shared edge (see
/// `twisted_near_edge`).
fn smallest_turn(grid: &Grid, pose: &Pose, camera: &Camera, k: f64) -> f64 {
    let view = to_view(pose);
    let (near, far) = (camera.near().to_num::<f64>(), camera.far().to_num::<f64>());
    let g = f64::from(glisten::transform::GUARD);
    // The clipper's planes, `d >= 0` inside (see `core/src/clip.rs`).
    let plane = |i: usize, p: &[f64; 3]| match i {
        0 => p[2] - near,
        1 => far - p[2],
        2 => g * p[2] - k * p[0],
        3 => g * p[2] + k * p[0],
        4 => g * p[2] - k * p[1],
        _ => g * p[2] + k * p[1],
    };
    let mut smallest = f64::INFINITY;
    for tri in &grid.triangles {
        let mut poly: Vec<[f64; 3]> = tri
            .iter()
            .map(|&i| view(grid.positions[usize::from(i)]))
            .collect();
        if poly.iter().all(|p| (0..6).all(|i| plane(i, p) >= 0.0)) {
            continue;
        }
        for i in 0..6 {
            poly = clip(poly, |p| plane(i, p));
        }
        let n = poly.len();
        if n < 3 {
            continue;
        }
        let screen: Vec<[f64; 2]> = poly
            .iter()
            .map(|p| [k * p[0] / p[2], -k * p[1] / p[2]])
            .collect();
        for i in 0..n {
            let (a, p, b) = (screen[(i + n - 1) % n], screen[i], screen[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = (dx * dx + dy * dy).sqrt();
            let turn = if len < 1e-9 {
                0.0
            } else {
                ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx).abs() / len
            };
            smallest = smallest.min(turn);
        }
    }
    smallest
}

/// The reference verdict for every pixel, with `margin` sub-pixels of
/// doubt on each side of the region's boundary.
fn reference(region: &[[f64; 3]], margin: f64) -> Vec<Truth> {
    let size = i32::from(SIZE);
    let mut truth = vec![Truth::Out; (size * size) as usize];
    if region.len() < 3 {
        return truth;
    }
    for y in 0..size {
        for x in 0..size {
            let (cx, cy) = (
                f64::from(16 * x + 8 - 8 * size),
                f64::from(16 * y + 8 - 8 * size),
            );
            let d = region
                .iter()
                .map(|e| e[0] * cx + e[1] * cy + e[2])
                .fold(f64::INFINITY, f64::min);
            truth[(y * size + x) as usize] = if d >= margin {
                Truth::In
            } else if d <= -margin {
                Truth::Out
            } else {
                Truth::Close
            };
        }
    }
    truth
}

/// The pixels where `covered` and `truth` disagree (ignoring `Close`).
fn mismatches(covered: &[bool], truth: &[Truth]) -> Vec<(usize, usize, Truth)> {
    let size = usize::from(SIZE);
    covered
        .iter()
        .zip(truth)
        .enumerate()
        .filter(|&(_, (&c, &t))| (t == Truth::In && !c) || (t == Truth::Out && c))
        .map(|(i, (_, &t))| (i % size, i / size, t))
        .collect()
}

/// The floor from issue 9, as a new user would make it: one quad of two
/// triangles (or `n` x `n` quads) in the plane y = -2 under a camera with
/// the identity pose, 6 units wide, from 5 units behind the camera to 50
/// in front of it.
fn floor(n: usize) -> Grid {
    Grid::new(
        [-3.0, -2.0, 5.0],
        [6.0, 0.0, 0.0],
        [0.0, 0.0, -55.0],
        n,
        0.0,
        1,
        false,
    )
}

/// The pixels of the floor, counted row by row: a pixel centre at
/// (x, y) sub-pixels from the centre (y down) sees the plane y = -2 at
/// depth w = 2 K / y, at x w / K = 2 x / y across, so it sees the floor
/// when y > 2 K / 50 and |x| < 1.5 y. (The near plane cuts the floor at
/// y = 2 K / near, below the bottom row for every near here.)
fn floor_pixels(k: f64) -> usize {
    let centre = |i: i32| f64::from(16 * i + 8 - 512);
    (0..64)
        .map(|r| {
            let y = centre(r);
            (0..64)
                .filter(|&c| y > 2.0 * k / 50.0 && centre(c).abs() < 1.5 * y)
                .count()
        })
        .sum()
}

#[test]
fn a_floor_reaching_behind_the_camera_is_drawn_whole() {
    let viewport = Viewport::new(SIZE, SIZE).unwrap();
    for near in [0.1f32, 0.25, 1.0] {
        let camera = Camera::perspective(viewport, 60.0, near, 100.0).unwrap();
        let k = focal(&camera);
        // K = 8 f H, within the set-up's trigonometry.
        assert!(
            (k / (8.0 * 64.0 * 3f64.sqrt()) - 1.0).abs() < 2e-3,
            "K = {k}"
        );
        // Rows 34 to 52 (y = 40 to 328) in part, 8, 10, 14, 16, ..., 62
        // pixels, and the 11 rows below them in
        // full. No pixel centre is within 2 sub-pixels of the floor's
        // edges: the sides, x = +-1.5 y, miss every centre by
        // |16 i - 24 j - 4| >= 4 sub-pixels across, 4 / sqrt(1 + 1.5^2) =
        // 2.2 from the line, and the far edge, y = 2 K / 50 = 35.5, is
        // between the centres at 24 and 40. A vertex rounded to the
        // sub-pixel moves an edge by less than that, so no pixel is in
        // doubt, and the renderer must cover exactly these.
        let expected = floor_pixels(k);
        let partial: usize = (0..19).map(|i| 8 + 6 * (i / 2) + 2 * (i % 2)).sum();
        assert_eq!(expected, 11 * 64 + partial);
        assert_eq!(expected, 1360);
        for grid in [floor(1), floor(4)] {
            // The general reference agrees, and has no doubtful pixel.
            let region = visible_region(&grid, &identity(), &camera, k);
            let truth = reference(&region, 2.0);
            let close: Vec<usize> = (0..truth.len())
                .filter(|&i| truth[i] == Truth::Close)
                .collect();
            assert!(close.is_empty(), "near = {near}: {close:?} {region:?}");
            assert_eq!(truth.iter().filter(|&&t| t == Truth::In).count(), expected);
            let covered = coverage(&grid, &identity(), &camera);
            let wrong = mismatches(&covered, &truth);
            assert!(
                wrong.is_empty(),
                "near = {near}: {} pixels wrong, {} covered of {expected}; first {:?}",
                wrong.len(),
                covered.iter().filter(|&&c| c).count(),
                &wrong[..wrong.len().min(8)]
            );
            // The shaded render covers the same pixels.
            let shading = shading::<Rgb565>();
            let r = render(
                grid.mesh(),
                &shading,
                &camera,
                &identity(),
                ShadingMode::Adaptive,
                0,
            );
            check_stats(&r.stats, 1);
            assert_eq!(r.stats.pixels_shaded as usize, expected, "near = {near}");
            assert!(r.stats.triangles_clipped > 0);
        }
    }
}

/// One case of the property below.
#[derive(Clone, Copy, Debug)]
struct Case {
    n: usize,
    half: f64,
    jitter: f64,
    seed: u64,
    angles: [u16; 3],
    scale: f64,
    at: [f64; 2],
    toward: [f64; 2],
    depth: f64,
    near: f32,
    fov: f32,
}

fn grid_case(case: Case, twists: bool) -> Result<(), TestCaseError> {
    let Case {
        n,
        half,
        jitter,
        seed,
        angles,
        scale,
        at,
        toward,
        depth,
        near,
        fov,
    } = case;
    let rotation = Rotation::about_z(Angle(angles[2]))
        .then_after(Rotation::about_x(Angle(angles[1])))
        .then_after(Rotation::about_y(Angle(angles[0])));
    let camera = Camera::perspective(Viewport::new(SIZE, SIZE).unwrap(), fov, near, 200.0).unwrap();
    let k = focal(&camera);
    let tan = 8.0 * f64::from(SIZE) / k;
    let w = depth * f64::from(near);
    let anchor_view = [toward[0] * tan * w, -toward[1] * tan * w, -w];
    let anchor_model = [at[0] * half, at[1] * half, 0.0];
    let rot = rotation
        .0
        .map(|r| r.map(|e| f64::from(e) / f64::from(1u32 << 30)));
    let turned: [f64; 3] =
        core::array::from_fn(|r| scale * (0..3).map(|c| rot[r][c] * anchor_model[c]).sum::<f64>());
    let position: [f64; 3] = core::array::from_fn(|r| anchor_view[r] - turned[r]);
    let pose = Pose {
        rotation,
        scale: I16F16::from_num(scale),
        pivot: Vec3::ZERO,
        position: vec3(position),
    };
    // The plane's normal in view space, and which side the camera is on.
    let normal: [f64; 3] = core::array::from_fn(|r| rot[r][2]);
    let side = -dot(normal, anchor_view);
    let grid = Grid::new(
        [-half, -half, 0.0],
        [2.0 * half, 0.0, 0.0],
        [0.0, 2.0 * half, 0.0],
        n,
        jitter,
        seed,
        side < 0.0,
    );
    // It must cross the near plane: a corner on each side.
    let view = to_view(&pose);
    let corners: Vec<[f64; 3]> = grid
        .corners
        .iter()
        .map(|&i| view(grid.positions[i]))
        .collect();
    let near64 = f64::from(near);
    prop_assume!(corners.iter().any(|p| p[2] < near64) && corners.iter().any(|p| p[2] > near64));
    // Not so close to edge-on that snapping the vertices to the sub-pixel
    // grid folds the mesh over itself (a rasterizer matter, not a clipping
    // one): a cell of side c at distance up to r, seen from a height h above
    // the plane, projects to about K c / r by K c h / r^2 sub-pixels; keep
    // the second at 4 or more.
    let r = corners
        .iter()
        .map(|&p| dot(p, p).sqrt())
        .fold(0.0, f64::max);
    let cell = 2.0 * half * scale / n as f64;
    prop_assume!(k * cell * side.abs() >= 4.0 * r * r);
    // And no clipped polygon so thin at a corner that rounding can twist it
    // (the one case left that the clipper cannot make watertight alone).
    prop_assume!(twists || smallest_turn(&grid, &pose, &camera, k) >= 2.0);
    let covered = coverage(&grid, &pose, &camera);
    // Rounding moves a vertex by half a sub-pixel on the screen and by
    // a few 16.16 units in view space, K / (65536 w) sub-pixels each.
    let margin = 1.0 + 4.0 * k / (65536.0 * near64);
    let region = visible_region(&grid, &pose, &camera, k);
    let truth = reference(&region, margin);
    let wrong = mismatches(&covered, &truth);
    prop_assert!(
        wrong.is_empty(),
        "{} pixels wrong (first {:?}), margin {margin}",
        wrong.len(),
        &wrong[..wrong.len().min(8)]
    );
    let shading = shading::<Rgb565>();
    let r = render(
        grid.mesh(),
        &shading,
        &camera,
        &pose,
        ShadingMode::Adaptive,
        0,
    );
    check_stats(&r.stats, 1);
    prop_assert_eq!(
        r.stats.pixels_shaded as usize,
        covered.iter().filter(|&&c| c).count()
    );
    Ok(())
}

proptest! {
    // Failing cases are saved beside this file (`*.regressions`).
    #![proptest_config(ProptestConfig {
        cases: 1000,
        // Most random poses are rejected as too close to edge-on.
        max_global_rejects: 10_000,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    /// A random planar grid through a point a little in front of the
    /// camera, turned any way, so that it crosses the near plane: no pixel
    /// drawn twice, and every pixel the reference decides is covered or
    /// left alone accordingly.
    #[test]
    fn grids_crossing_the_near_plane_are_watertight(
        n in 1usize..7,
        half in 0.25f64..20.0,
        jitter in 0.0f64..0.45,
        seed in any::<u64>(),
        angles in prop::array::uniform3(any::<u16>()),
        scale in prop_oneof![Just(1.0f64), 0.25f64..4.0],
        // Where the grid point at (a, b) in its own square goes: in view at
        // depth `depth` near, in direction (sx, sy) of the view's extent.
        at in prop::array::uniform2(-0.95f64..0.95),
        toward in prop::array::uniform2(-1.2f64..1.2),
        depth in 0.1f64..4.0,
        near in prop_oneof![Just(0.1f32), 0.05f32..1.0],
        fov in 20.0f32..120.0,
    ) {
        grid_case(Case { n, half, jitter, seed, angles, scale, at, toward, depth, near, fov }, false)?;
    }
}

/// The case the property leaves out, found by it: a grid vertex 113 16.16
/// units behind the near plane, so that the two vertices the near plane
/// makes on its edges project 1.4 sub-pixels apart, at a shallow angle to
/// the edges they end. Rounded to the sub-pixel grid, that triangle's
/// polygon is twisted (its near edge points the wrong way), and the fan
/// piece from its first vertex then crosses the edge it shares with its
/// neighbour: pixel (9, 55) is drawn twice. The clipper cannot fix this
/// alone: the two shared edges cross at a point between sub-pixels, so no
/// fan of snapped vertices tiles the polygon exactly; the rasterizer would
/// have to take the polygon's edges as lines (see the report on issue 9).
///
/// A known limitation, kept as a test that expects it: when the rasterizer
/// draws clipped polygons from their edges, this test fails, and the
/// `should_panic` goes (and the property test's exclusion with it).
#[test]
#[should_panic(expected = "tried to draw pixel twice (x: 9, y: 55)")]
fn twisted_near_edge() {
    let case = Case {
        n: 4,
        half: 0.6199491322686029,
        jitter: 0.2939597796285586,
        seed: 7458581529694842406,
        angles: [52052, 6132, 15153],
        scale: 1.5961202695682937,
        at: [-0.8404823758137541, -0.9224694811096383],
        toward: [-0.05486901178062606, 0.3511107663124692],
        depth: 3.588939026648611,
        near: 0.7162955,
        fov: 97.820145,
    };
    grid_case(case, true).unwrap();
}
