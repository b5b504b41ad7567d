//! Fidelity of the built-in Utah teapot (`glisten::setup::teapot`) against
//! an independent tessellation of the same surface, `teapot.obj` in the
//! shared meshes folder beside the clone. The tests that read it are ignored
//! by default (`cargo test --workspace -- --ignored` runs them; CI does) and
//! still pass with a message when the file is absent.
//!
//! `teapot.obj` is read by the one OBJ loader (`glisten_mesh::obj`) with the
//! firmware peer scene's fit, `Fit::PEER`, which keeps the file's positions
//! (seams not welded) and rounds them to 16.16 on the unit sphere, as the
//! built-in teapot's are. Both meshes are then normalised alike before
//! comparing: moved so the centre of their vertices' bounding box is the
//! origin and scaled so the largest side of that box is 1 ([`normalize`]). Distances are then
//! fractions of the model's size; the bound is 1%. Distances are exact
//! point-to-triangle distances, found through a uniform grid of cells, each
//! listing the triangles within reach of it.
//!
//! What `teapot.obj` is: 3,644 vertices and 6,320 triangles, spanning
//! x in [-3, 3.434], y in [0, 3.15], z in [-2, 2], so Newell's original
//! proportions (not the teapot stretched 1.3x vertically) with the bottom.
//! Its vertices lie within 1e-5 of the built-in teapot at 10 subdivisions and
//! vice versa, and `teapot_size(10).1` is 6,320: it is the same 32 patches
//! sampled at 10 cells per side (seams not welded, hence more vertices).
//! At the default resolution the farthest of its vertices is 0.62% of the
//! size from the built-in teapot's triangles, on the spout just outside the
//! body, the most tightly curved part that 6 cells per patch must follow.

use glisten::math::{Normal, Vec3};
use glisten::mesh::MeshBuilder;
use glisten::setup::teapot::{DEFAULT_SUBDIVISIONS, teapot, teapot_size};
use glisten_mesh::obj::Fit;

/// Largest allowed distance, as a fraction of the model's size.
const TOLERANCE: f64 = 0.01;

/// The reference mesh, normalised, or `None` (after saying so) if the file
/// is not there.
fn reference() -> Option<ObjMesh> {
    let mesh = glisten_tests::meshes::shared_obj_with("teapot.obj", Fit::PEER)?;
    Some(ObjMesh {
        positions: normalize(
            &mesh
                .positions
                .iter()
                .map(|p| unfixed(*p))
                .collect::<Vec<_>>(),
        ),
        triangles: mesh.triangles.iter().map(|t| t.map(u32::from)).collect(),
    })
}

/// A triangle mesh in `f64`, for the distances.
#[derive(Clone, Debug, PartialEq)]
struct ObjMesh {
    /// Vertex positions.
    positions: Vec<[f64; 3]>,
    /// Triangles, indices into `positions`.
    triangles: Vec<[u32; 3]>,
}

/// A 16.16 position in `f64`.
fn unfixed(p: Vec3) -> [f64; 3] {
    p.to_bits().map(|c| f64::from(c) / 65536.0)
}

/// The axis-aligned bounds `(min, max)` of `points`.
fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// `points` moved so the centre of their bounding box is the origin and
/// scaled so its largest side is 1 (so distances are fractions of the
/// model's size).
fn normalize(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let (lo, hi) = bounds(points);
    let centre: [f64; 3] = std::array::from_fn(|k| (lo[k] + hi[k]) / 2.0);
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    points
        .iter()
        .map(|p| std::array::from_fn(|k| (p[k] - centre[k]) / size))
        .collect()
}

/// The built-in teapot at `subdivisions`, normalised.
fn ours(subdivisions: u16) -> ObjMesh {
    let (v, t) = teapot_size(subdivisions);
    let mut positions = vec![Vec3::ZERO; v];
    let mut normals = vec![Normal::PLUS_Z; v];
    let mut triangles = vec![[0u16; 3]; t];
    let mut scratch = vec![[0.0f32; 3]; v];
    let mut builder = MeshBuilder::new(&mut positions, &mut normals, &mut triangles);
    teapot(&mut builder, subdivisions, &mut scratch).expect("teapot builds");
    let mesh = builder.finish().expect("teapot is a valid mesh");
    let points: Vec<[f64; 3]> = mesh.positions().iter().map(|p| unfixed(*p)).collect();
    ObjMesh {
        positions: normalize(&points),
        triangles: mesh.triangles().iter().map(|t| t.map(u32::from)).collect(),
    }
}

/// The largest distance from a vertex of `points` to the surface of
/// `surface`, and that vertex; `f64::INFINITY` if some vertex has no
/// triangle within `reach`.
fn farthest_vertex(points: &ObjMesh, surface: &ObjMesh, reach: f64) -> (f64, [f64; 3]) {
    let grid = Grid::new(surface, reach);
    points
        .positions
        .iter()
        .map(|&p| (grid.distance(p), p))
        .fold((0.0, [0.0; 3]), |a, b| if b.0 > a.0 { b } else { a })
}

#[test]
#[ignore = "needs ../shared/meshes"]
fn every_obj_vertex_is_within_one_percent_of_the_tessellated_surface() {
    let Some(reference) = reference() else { return };
    let ours = ours(DEFAULT_SUBDIVISIONS);
    let (max, at) = farthest_vertex(&reference, &ours, 2.0 * TOLERANCE);
    println!(
        "{} teapot.obj vertices: farthest from the built-in teapot (s = {DEFAULT_SUBDIVISIONS}) \
         is {:.4}% of the model's size, at {at:.4?}",
        reference.positions.len(),
        100.0 * max
    );
    assert!(max <= TOLERANCE, "{:.4}% > 1%", 100.0 * max);
}

/// The other way round, which would catch a wrong control point as well as
/// a part the reference lacks.
#[test]
#[ignore = "needs ../shared/meshes"]
fn every_tessellated_vertex_is_within_one_percent_of_the_obj_surface() {
    let Some(reference) = reference() else { return };
    let ours = ours(DEFAULT_SUBDIVISIONS);
    let (max, at) = farthest_vertex(&ours, &reference, 2.0 * TOLERANCE);
    println!(
        "{} built-in teapot vertices: farthest from teapot.obj is {:.4}% of the model's size, \
         at {at:.4?}",
        ours.positions.len(),
        100.0 * max
    );
    assert!(max <= TOLERANCE, "{:.4}% > 1%", 100.0 * max);
}

/// The reference is the same surface: at its own resolution the two meshes
/// agree to rounding, which checks every control point of the built-in data.
#[test]
#[ignore = "needs ../shared/meshes"]
fn teapot_obj_is_the_same_surface_at_ten_subdivisions() {
    let Some(reference) = reference() else { return };
    let ours = ours(10);
    assert_eq!(ours.triangles.len(), reference.triangles.len());
    let (there, _) = farthest_vertex(&reference, &ours, 2.0 * TOLERANCE);
    let (back, _) = farthest_vertex(&ours, &reference, 2.0 * TOLERANCE);
    println!(
        "at 10 subdivisions: {:.5}% and {:.5}% of the size",
        100.0 * there,
        100.0 * back
    );
    assert!(there < 1e-4 && back < 1e-4);
}

/// Triangles bucketed in cubic cells of side `reach`: a cell lists every
/// triangle whose bounding box, grown by `reach`, overlaps it, so every
/// triangle within `reach` of a point is listed in the point's cell.
struct Grid<'m> {
    mesh: &'m ObjMesh,
    origin: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    cells: Vec<Vec<u32>>,
}

impl<'m> Grid<'m> {
    fn new(mesh: &'m ObjMesh, reach: f64) -> Self {
        let (lo, hi) = bounds(&mesh.positions);
        let origin = lo.map(|c| c - reach);
        let dims: [usize; 3] =
            std::array::from_fn(|k| ((hi[k] - lo[k] + 2.0 * reach) / reach).ceil() as usize + 1);
        let mut cells = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
        for (index, t) in mesh.triangles.iter().enumerate() {
            let corners = t.map(|i| mesh.positions[i as usize]);
            let (tlo, thi) = bounds(&corners);
            let first: [usize; 3] = std::array::from_fn(|k| {
                ((tlo[k] - reach - origin[k]) / reach).floor().max(0.0) as usize
            });
            let last: [usize; 3] = std::array::from_fn(|k| {
                (((thi[k] + reach - origin[k]) / reach).floor() as usize).min(dims[k] - 1)
            });
            for x in first[0]..=last[0] {
                for y in first[1]..=last[1] {
                    for z in first[2]..=last[2] {
                        cells[(x * dims[1] + y) * dims[2] + z].push(index as u32);
                    }
                }
            }
        }
        Self {
            mesh,
            origin,
            cell: reach,
            dims,
            cells,
        }
    }

    /// The exact distance from `p` to the nearest triangle if one is within
    /// reach (otherwise at least `reach`, or infinite).
    fn distance(&self, p: [f64; 3]) -> f64 {
        let mut index = [0usize; 3];
        for k in 0..3 {
            let c = ((p[k] - self.origin[k]) / self.cell).floor();
            if c < 0.0 || c as usize >= self.dims[k] {
                return f64::INFINITY;
            }
            index[k] = c as usize;
        }
        self.cells[(index[0] * self.dims[1] + index[1]) * self.dims[2] + index[2]]
            .iter()
            .map(|&t| {
                let [a, b, c] =
                    self.mesh.triangles[t as usize].map(|i| self.mesh.positions[i as usize]);
                point_triangle_distance(p, a, b, c)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Distance from `p` to the segment `ab` (a point if `a == b`).
fn point_segment_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = sub(p, [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]]);
    dot(d, d).sqrt()
}

/// Distance from `p` to the triangle `abc`: to its plane if `p` projects
/// inside it, else to the nearest edge; degenerate triangles are their
/// edges.
fn point_triangle_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let n = cross(sub(b, a), sub(c, a));
    let nn = dot(n, n);
    let edges = || {
        point_segment_distance(p, a, b)
            .min(point_segment_distance(p, b, c))
            .min(point_segment_distance(p, c, a))
    };
    if nn == 0.0 {
        return edges();
    }
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(u, v)| dot(cross(sub(v, u), sub(p, u)), n) >= 0.0);
    if inside {
        dot(sub(p, a), n).abs() / nn.sqrt()
    } else {
        edges()
    }
}

#[test]
fn point_triangle_distance_cases() {
    let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    assert_eq!(point_triangle_distance([0.25, 0.25, 2.0], a, b, c), 2.0);
    assert_eq!(point_triangle_distance([0.25, 0.25, -2.0], a, b, c), 2.0);
    assert_eq!(point_triangle_distance([2.0, 0.0, 0.0], a, b, c), 1.0);
    assert_eq!(point_triangle_distance([-3.0, -4.0, 0.0], a, b, c), 5.0);
    let d = point_triangle_distance([1.0, 1.0, 0.0], a, b, c);
    assert!((d - 0.5f64.sqrt()).abs() < 1e-12);
    // Degenerate: all on the x axis.
    assert_eq!(
        point_triangle_distance([0.5, 3.0, 4.0], a, b, [0.5, 0.0, 0.0]),
        5.0
    );
    assert_eq!(
        point_triangle_distance([0.5, 3.0, 4.0], b, b, b),
        (0.25f64 + 25.0).sqrt()
    );
}
