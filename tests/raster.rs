//! The rasterizer: watertight shared edges (no cracks, no pixel drawn twice:
//! `MockDisplay` panics on overdraw), coverage of small and sliver
//! triangles, nothing outside the target for triangles far off screen or
//! with huge coordinates, clipping at the near plane, and bands that do not
//! change the image.

use embedded_graphics::mock_display::MockDisplay;
use embedded_graphics::pixelcolor::{Rgb565, Rgb888, RgbColor};
use glisten::math::{I16F16, Normal, Rotation, Vec3};
use glisten::setup::{Budget, DirectionalLight, Lighting, Material};
use glisten::{
    Camera, Frame, Mesh, Pose, ProjectedVertex, RenderOptions, Scene, Shading, ShadingMode,
    Viewport,
};
use glisten_mesh::OwnedMesh;
use glisten_tests::image::{Image, max_difference};
use glisten_tests::scene::{check_stats, render, render_with};

fn bits(v: f64) -> i32 {
    (v * 65536.0).round() as i32
}

fn vec3(p: [f64; 3]) -> Vec3 {
    Vec3::from_bits(bits(p[0]), bits(p[1]), bits(p[2]))
}

/// An `n` x `n` grid of quads in the z = 0 plane over [-s, s]^2 facing +z,
/// interior vertices jittered by up to `jitter` of a cell (xorshift seed).
fn grid(n: usize, s: f64, jitter: f64, seed: u64) -> OwnedMesh {
    let mut state = seed | 1;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let cell = 2.0 * s / n as f64;
    let mut positions = vec![];
    for j in 0..=n {
        for i in 0..=n {
            let interior = i > 0 && j > 0 && i < n && j < n;
            let (dx, dy) = if interior {
                (rnd() * jitter * cell, rnd() * jitter * cell)
            } else {
                (0.0, 0.0)
            };
            positions.push(vec3([
                -s + i as f64 * cell + dx,
                -s + j as f64 * cell + dy,
                0.0,
            ]));
        }
    }
    let mut triangles = vec![];
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u16;
    for j in 0..n {
        for i in 0..n {
            // Counter-clockwise seen from +z (y up).
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    OwnedMesh {
        name: format!("grid {n}x{n}"),
        normals: vec![Normal::PLUS_Z; positions.len()],
        positions,
        triangles,
    }
}

fn shading<C: glisten::OutputColor>() -> Shading<C> {
    let lighting = Lighting::new([0.2; 3])
        .with_light(DirectionalLight::white([0.3, 0.4, 1.0], 1.0))
        .unwrap();
    Shading::new(&Material::PLASTIC, &lighting, Budget::default()).unwrap()
}

fn camera(size: u16) -> Camera {
    Camera::perspective(Viewport::new(size, size).unwrap(), 40.0, 0.5, 20.0).unwrap()
}

fn facing(distance: f64) -> Pose {
    Pose {
        rotation: Rotation::IDENTITY,
        scale: I16F16::ONE,
        pivot: Vec3::ZERO,
        position: vec3([0.0, 0.0, -distance]),
    }
}

/// Draws each triangle's coverage into a `MockDisplay` (which panics if a
/// pixel is drawn twice or outside it) and returns the covered pixels.
fn coverage(mesh: Mesh<'_>, pose: &Pose) -> Vec<bool> {
    let shading = shading::<Rgb888>();
    let camera = camera(64);
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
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
    frame
        .draw_coverage(&mut display, |i, _| Rgb888::new((i % 251) as u8, 255, 0))
        .unwrap();
    let mut covered = vec![false; 64 * 64];
    for y in 0..64 {
        for x in 0..64 {
            covered[y * 64 + x] = display
                .get_pixel(embedded_graphics::prelude::Point::new(x as i32, y as i32))
                .is_some();
        }
    }
    covered
}

#[test]
fn shared_edges_are_watertight() {
    for seed in 1..=20u64 {
        // 1.2 units at distance 4 fill most of the 64 px view.
        let g = grid(8, 1.2, 0.8, seed);
        let covered = coverage(g.mesh().unwrap(), &facing(4.0));
        // The grid's outer boundary projects to about +-26 px: everything
        // within 22 px of the centre must be covered (no cracks).
        for y in 10..54 {
            for x in 10..54 {
                assert!(covered[y * 64 + x], "seed {seed}: hole at ({x}, {y})");
            }
        }
    }
}

#[test]
fn fans_around_a_vertex_are_watertight() {
    // 37 thin triangles around the centre, which sits exactly on a pixel
    // corner and then on a pixel centre.
    for centre in [[0.0, 0.0], [0.004, 0.004]] {
        let k = 37;
        let mut positions = vec![vec3([centre[0], centre[1], 0.0])];
        for i in 0..k {
            let a = std::f64::consts::TAU * i as f64 / k as f64;
            positions.push(vec3([centre[0] + a.cos(), centre[1] + a.sin(), 0.0]));
        }
        let triangles = (0..k)
            .map(|i| [0, 1 + i as u16, 1 + ((i + 1) % k) as u16])
            .collect();
        let fan = OwnedMesh {
            normals: vec![Normal::PLUS_Z; positions.len()],
            positions,
            triangles,
            ..OwnedMesh::default()
        };
        let covered = coverage(fan.mesh().unwrap(), &facing(3.0));
        for y in 24..40 {
            for x in 24..40 {
                assert!(covered[y * 64 + x], "hole at ({x}, {y})");
            }
        }
    }
}

/// Counts covered pixels directly from the snapped vertices with exact
/// integer edge functions and the top-left rule, as a cross-check.
fn expected_coverage(v: &[ProjectedVertex; 3], size: i64) -> usize {
    let (x, y) = (v.map(|p| i64::from(p.x)), v.map(|p| i64::from(p.y)));
    let mut count = 0;
    for py in 0..size {
        for px in 0..size {
            let (cx, cy) = (16 * px + 8 - 8 * size, 16 * py + 8 - 8 * size);
            let inside = [(1, 2), (2, 0), (0, 1)].iter().all(|&(a, b)| {
                let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
                let e = dy * (cx - x[a]) - dx * (cy - y[a]);
                e > 0 || (e == 0 && ((dy == 0 && dx < 0) || dy > 0))
            });
            count += usize::from(inside);
        }
    }
    count
}

#[test]
fn small_and_sliver_triangles_cover_exactly_their_pixel_centres() {
    let cases: [[[f64; 3]; 3]; 5] = [
        // Tiny: smaller than a pixel.
        [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0]],
        [[0.003, 0.003, 0.0], [0.02, 0.004, 0.0], [0.004, 0.021, 0.0]],
        // Slivers: long and thin, in several directions.
        [[-1.0, -0.01, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        [[-0.9, -0.9, 0.0], [0.9, 0.9, 0.0], [-0.9, -0.89, 0.0]],
        [[0.0, -1.0, 0.0], [0.02, 1.0, 0.0], [0.0, 1.0, 0.0]],
    ];
    for tri in cases {
        let mesh = OwnedMesh {
            positions: tri.iter().map(|&p| vec3(p)).collect(),
            normals: vec![Normal::PLUS_Z; 3],
            triangles: vec![[0, 1, 2]],
            ..OwnedMesh::default()
        };
        let pose = facing(4.0);
        let covered = coverage(mesh.mesh().unwrap(), &pose)
            .iter()
            .filter(|&&c| c)
            .count();
        // The same count from the projected vertices.
        let shading = shading::<Rgb888>();
        let camera = camera(64);
        let scene = Scene {
            mesh: mesh.mesh().unwrap(),
            shading: &shading,
            camera: &camera,
        };
        let mut vertices = vec![ProjectedVertex::default(); 3];
        drop(
            Frame::new(
                &scene,
                &pose,
                RenderOptions::new(Rgb888::BLACK),
                &mut vertices,
            )
            .unwrap(),
        );
        let v = [vertices[0], vertices[1], vertices[2]];
        assert_eq!(covered, expected_coverage(&v, 64), "{tri:?}");
    }
}

#[test]
fn fill_rule_pattern() {
    // A 16x16 view; a right triangle with its corners on the pixel corners
    // (4, 4), (12, 4) and (4, 12). Pixel i spans sub-pixels [16 i - 128,
    // 16 i - 112] from the centre, so the corners are at +-64. The focal
    // constant is read back by projecting a probe point 40 units out.
    let shading = shading::<Rgb888>();
    let camera = camera(16);
    let probe = OwnedMesh {
        positions: vec![vec3([40.0 / 16.0, 0.0, 0.0])],
        normals: vec![Normal::PLUS_Z],
        triangles: vec![],
        ..OwnedMesh::default()
    };
    let mut v = vec![ProjectedVertex::default(); 1];
    let scene = Scene {
        mesh: probe.mesh().unwrap(),
        shading: &shading,
        camera: &camera,
    };
    drop(
        Frame::new(
            &scene,
            &facing(4.0),
            RenderOptions::new(Rgb888::BLACK),
            &mut v,
        )
        .unwrap(),
    );
    // x = K * (40/16) / 4, so one sub-pixel is 4 / K model units.
    let unit = 4.0 * 40.0 / 16.0 / 4.0 / f64::from(v[0].x);
    let corner = |x: f64, y: f64| vec3([x * unit, -y * unit, 0.0]);
    let tri = OwnedMesh {
        // Screen (x, y down) (-64, -64), (-64, 64), (64, -64): counter-clockwise
        // in the y-up model.
        positions: vec![
            corner(-64.0, -64.0),
            corner(-64.0, 64.0),
            corner(64.0, -64.0),
        ],
        normals: vec![Normal::PLUS_Z; 3],
        triangles: vec![[0, 1, 2]],
        ..OwnedMesh::default()
    };
    let scene = Scene {
        mesh: tri.mesh().unwrap(),
        shading: &shading,
        camera: &camera,
    };
    let mut v = vec![ProjectedVertex::default(); 3];
    let frame = Frame::new(
        &scene,
        &facing(4.0),
        RenderOptions::new(Rgb888::BLACK),
        &mut v,
    )
    .unwrap();
    let p = frame.vertices();
    assert_eq!((p[0].x, p[0].y, p[2].x, p[1].y), (-64, -64, 64, 64));
    let mut display = MockDisplay::<Rgb888>::new();
    frame
        .draw_coverage(&mut display, |_, _| Rgb888::GREEN)
        .unwrap();
    // Centres on the top and left edges are in, those on the hypotenuse
    // (a bottom-right edge: i + j = 15) are out.
    display.assert_pattern(&[
        "           ",
        "           ",
        "           ",
        "           ",
        "    GGGGGGG",
        "    GGGGGG ",
        "    GGGGG  ",
        "    GGGG   ",
        "    GGG    ",
        "    GG     ",
        "    G      ",
    ]);
}

#[test]
fn far_off_screen_and_huge_triangles_stay_inside_the_target() {
    let cases: [[[f64; 3]; 3]; 4] = [
        // Entirely off to the right and above.
        [[50.0, 50.0, 0.0], [60.0, 50.0, 0.0], [50.0, 60.0, 0.0]],
        // Huge, covering the view with vertices far outside the guard band.
        [
            [-4000.0, -4000.0, 0.0],
            [4000.0, -4000.0, 0.0],
            [0.0, 4000.0, 0.0],
        ],
        // Huge and skewed.
        [
            [-3000.0, 2.0, 0.0],
            [4000.0, -3900.0, 0.0],
            [100.0, 3999.0, 0.0],
        ],
        // Reaching far beyond the sides but not covering the centre.
        [[1.5, -4000.0, 0.0], [1.6, 4000.0, 0.0], [-3000.0, 0.0, 0.0]],
    ];
    for tri in cases {
        let mesh = OwnedMesh {
            positions: tri.iter().map(|&p| vec3(p)).collect(),
            normals: vec![Normal::PLUS_Z; 3],
            triangles: vec![[0, 1, 2]],
            ..OwnedMesh::default()
        };
        // MockDisplay panics on any pixel outside it.
        coverage(mesh.mesh().unwrap(), &facing(4.0));
        let shading = shading::<Rgb565>();
        let camera = camera(64);
        let r = render(
            mesh.mesh().unwrap(),
            &shading,
            &camera,
            &facing(4.0),
            ShadingMode::Adaptive,
            5,
        );
        check_stats(&r.stats, 1);
    }
}

#[test]
fn triangles_crossing_the_near_plane_are_clipped_not_dropped() {
    // A wall receding from behind the camera on the left to far away on the
    // right: its left part crosses the near plane.
    let g = grid(6, 3.0, 0.5, 7);
    let pose = Pose {
        rotation: Rotation::about_y(glisten::math::trig::Angle::from_degrees(75)),
        scale: I16F16::ONE,
        pivot: Vec3::ZERO,
        position: vec3([0.0, 0.0, -1.0]),
    };
    let shading = shading::<Rgb565>();
    let camera = camera(64);
    let r = render(
        g.mesh().unwrap(),
        &shading,
        &camera,
        &pose,
        ShadingMode::Adaptive,
        0,
    );
    check_stats(&r.stats, 1);
    assert!(r.stats.triangles_clipped > 0, "{:?}", r.stats);
    // The near plane (0.5) cuts the wall at x = -0.515 in its own frame,
    // i.e. 0.134 left of the axis at depth 0.5: 8.4 px from the left edge;
    // its far end (x = 3) is at 49.6 px. Everything between is covered,
    // top to bottom: the clipped triangles were drawn up to the cut.
    let column = |x: u32| {
        (0..64)
            .filter(|&y| r.image.at(x, y) != Rgb565::BLACK)
            .count()
    };
    for x in 10..48 {
        assert_eq!(column(x), 64, "column {x}");
    }
    for x in 0..7 {
        assert_eq!(column(x), 0, "column {x} is nearer than the near plane");
    }
    // The pieces share edges watertightly (MockDisplay panics on
    // overdraw) and cover what the renderer shaded.
    let covered = coverage(g.mesh().unwrap(), &pose);
    let count = covered.iter().filter(|&&c| c).count();
    assert_eq!(r.stats.pixels_shaded as usize, count);
}

#[test]
fn band_height_does_not_change_the_image_or_the_counters() {
    let g = grid(10, 1.0, 0.9, 3);
    let shading = shading::<Rgb888>();
    let camera = camera(64);
    let pose = Pose {
        rotation: Rotation::about_y(glisten::math::trig::Angle::from_degrees(25)),
        ..facing(3.0)
    };
    let full = render_with(
        g.mesh().unwrap(),
        &shading,
        &camera,
        &pose,
        ShadingMode::Adaptive,
        0,
        None,
    );
    for rows in [1, 2, 7, 16, 63, 64] {
        // No bins, a pair per triangle, and coarse chunks of consecutive
        // triangles (two bytes for the whole mesh, then eight chunks).
        for binned in [None, Some(2 * g.triangles.len()), Some(2), Some(16)] {
            let banded = render_with(
                g.mesh().unwrap(),
                &shading,
                &camera,
                &pose,
                ShadingMode::Adaptive,
                rows,
                binned,
            );
            let what = format!("band of {rows}, bins: {binned:?}");
            assert_eq!(max_difference(&full.image, &banded.image), (0, 0), "{what}");
            assert_eq!(full.stats, banded.stats, "{what}");
        }
    }
    let _: Image<Rgb888> = full.image;
}
