//! The Utah teapot, tessellated from Martin Newell's 32 bicubic Bezier
//! patches (1975; the data is in `teapot_data.rs`).
//!
//! Each patch `S(u, v) = sum_{r, c} B_r(u) B_c(v) P_rc` (Bernstein
//! polynomials `B_0 = (1-t)^3`, `B_1 = 3t(1-t)^2`, `B_2 = 3t^2(1-t)`,
//! `B_3 = t^3`) is sampled on the `(s + 1) x (s + 1)` grid `u = i / s`,
//! `v = j / s` (`s` = `subdivisions`) and each grid cell becomes two
//! triangles.
//!
//! # Placement
//!
//! Newell's z-up axes become y-up (`(x, y, z) -> (x, z, -y)`, a rotation),
//! and the bounding box of the exact surface is centred on the origin with
//! its longest side, from the handle (`x = -3`) to the spout tip
//! (`x = 3.434075`, the maximum of the lip's outer profile), scaled to
//! `[-1, 1]`: `p' = (p - c) * k` with `c = (0.2170375, 1.575, 0)` and
//! `k = 2 / 6.434075`. The model then spans `y` in `[-0.4896, 0.4896]`
//! (bottom to lid knob) and `z` in `[-0.6216, 0.6216]`; its farthest point
//! (on the spout lip) is 1.04 from the origin. As the patches are affine
//! invariant, the control points are transformed and the surface evaluated
//! in place.
//!
//! # Welding
//!
//! The patches form four sheets that meet along whole edges: rim, body and
//! bottom; lid knob and lid; handle; spout. Vertices are welded only within
//! a sheet. (The handle's lower end touches the body exactly at one of the
//! body's patch corners, Newell's point 69 at `(-2, 0, 0.9)`, but it is a
//! separate sheet passing into the body there: joining the two at one
//! vertex would mix their normals.) Within a sheet, neighbouring patches
//! share their boundary control points exactly (as numbers, not always as
//! point numbers), so their common edges are the same cubic curves. A boundary grid point is computed from the four control
//! points of its edge curve alone, in a canonical direction (the
//! lexicographically smaller of the point sequence and its reverse; for a
//! palindrome, the parameter nearer the start), so both patches get the same
//! bits and the vertex is found again by exact comparison with the vertices
//! already written. An edge whose four points coincide (the lid top and the
//! bottom centre, where four patches each collapse a whole edge to one
//! point) is that point, one vertex. The resulting counts are
//!
//! ```text
//! vertices  = 32 (s-1)^2 + 68 (s-1) + 38
//! triangles = 64 s^2 - 8 s
//! ```
//!
//! (`(s-1)^2` inner points per patch, `s-1` inner points on each of the 68
//! distinct edges that do not collapse, 38 distinct corners; two triangles
//! per cell, less the `s` cells along each of the 8 collapsed edges that
//! degenerate to one triangle.) The surface is watertight wherever Newell's
//! is closed: what stays open is the gap between the lid (radius 1.3) and the
//! rim (radius 1.4), both ends of the spout and both ends of the handle (they
//! pass into the body without meeting it), `16 s` edges in all.
//!
//! # Normals
//!
//! At each grid point of each patch the unit normal is
//! `S_v x S_u / |S_v x S_u|`, which points outwards for Newell's patch
//! orientation (and cells are wound accordingly, counter-clockwise seen from
//! outside). A welded vertex gets the normalised sum of the unit normals of
//! all its patch grid points. Where `|S_v x S_u|` is below 1e-5 (only at the
//! two collapsed points: elsewhere on the grid it is at least 3.7e-3), the
//! normal is taken 1e-3 further inside the patch in both parameters instead;
//! the fan of those normals around a pole is symmetric, so their sum lies
//! along the axis.
//!
//! From 6 subdivisions up every face agrees with the normals of its corners
//! (their dot product is positive). Below that the spout's lip, which curls
//! over within one patch, is undersampled and some of its faces tilt away
//! from their corners' normals; the winding stays consistent everywhere.
//!
//! Everything is basic `f32` arithmetic and exact comparisons, so the mesh
//! has the same bits on every target.

use core::cmp::Ordering;

use crate::math::{Normal, Vec3};
use crate::mesh::{MeshBuilder, MeshError};

use super::normals::{add, dot, scale, unit_normal};
use super::shapes::{position, reserve, saturate};
use super::teapot_data::{PATCH_COUNT, PATCHES, POINTS};
use crate::math::float::sqrt;

/// The resolution of the demo model: 6 cells per patch side,
/// [`DEFAULT_SIZE`] = 1,178 vertices and 2,256 triangles (35 KB as a mesh,
/// 12 KB of per-frame vertex state in the renderer). Sampled at 10 cells per
/// side, the exact surface is within 0.62% of the model's size (its largest
/// side) of these triangles, the worst place being the spout just outside
/// the body (`tests/teapot.rs`); 7 cells give 0.42% with 1,598 vertices and
/// 3,080 triangles. It is also the coarsest resolution at which every face
/// agrees with its corners' normals (see the module documentation).
pub const DEFAULT_SUBDIVISIONS: u16 = 6;

/// `(vertices, triangles)` of the teapot at [`DEFAULT_SUBDIVISIONS`].
pub const DEFAULT_SIZE: (usize, usize) = teapot_size(DEFAULT_SUBDIVISIONS);

/// The coarsest resolution: with one cell per patch side the spout and the
/// handle would collapse to flat sheets (both halves of each tube share all
/// four corners).
pub const MIN_SUBDIVISIONS: u16 = 2;

/// The finest resolution: 45 gives 64,982 vertices, 46 would pass the
/// 65,536 vertex limit.
pub const MAX_SUBDIVISIONS: u16 = 45;

/// Vertices and triangles of [`teapot`] (see the module documentation);
/// `(0, 0)` for zero subdivisions (which, like 1, [`teapot`] rejects).
pub const fn teapot_size(subdivisions: u16) -> (usize, usize) {
    if subdivisions == 0 {
        return (0, 0);
    }
    let s = subdivisions as u64;
    let inner = s - 1;
    (
        saturate(PATCH_COUNT as u64 * inner * inner + DISTINCT_EDGES * inner + DISTINCT_CORNERS),
        saturate(2 * PATCH_COUNT as u64 * s * s - COLLAPSED_EDGES * s),
    )
}

/// Appends the teapot at `subdivisions` cells per patch side
/// ([`MIN_SUBDIVISIONS`]..=[`MAX_SUBDIVISIONS`]; [`DEFAULT_SUBDIVISIONS`]
/// for the demo model) to `builder`, using `scratch` (at least [`teapot_size`]`.0` entries) to
/// sum the normals of welded vertices.
///
/// Errors, before anything is written: [`MeshError::InvalidShape`] for a
/// resolution out of range, [`MeshError::BufferTooSmall`] for a short
/// builder or `scratch` (`what` is `"normal accumulator"`).
///
/// ```
/// use glisten::mesh::MeshStorage;
/// use glisten::setup::teapot::{DEFAULT_SIZE, DEFAULT_SUBDIVISIONS, teapot};
///
/// let mut storage = Box::new(MeshStorage::<{ DEFAULT_SIZE.0 }, { DEFAULT_SIZE.1 }>::new());
/// let mut scratch = vec![[0.0f32; 3]; DEFAULT_SIZE.0];
/// let mut builder = storage.builder();
/// teapot(&mut builder, DEFAULT_SUBDIVISIONS, &mut scratch)?;
/// let mesh = builder.finish()?;
/// assert_eq!((mesh.vertex_count(), mesh.triangle_count()), (1178, 2256));
/// # Ok::<(), glisten::mesh::MeshError>(())
/// ```
pub fn teapot(
    builder: &mut MeshBuilder<'_>,
    subdivisions: u16,
    scratch: &mut [[f32; 3]],
) -> Result<(), MeshError> {
    if !(MIN_SUBDIVISIONS..=MAX_SUBDIVISIONS).contains(&subdivisions) {
        return Err(MeshError::InvalidShape {
            reason: "teapot subdivisions must be 2..=45",
        });
    }
    let (vertices, triangles) = teapot_size(subdivisions);
    reserve(builder, vertices, triangles)?;
    if scratch.len() < vertices {
        return Err(MeshError::BufferTooSmall {
            what: "normal accumulator",
            needed: vertices,
            available: scratch.len(),
        });
    }
    let base = builder.vertex_count();
    let scratch = &mut scratch[..vertices];
    let s = usize::from(subdivisions);
    // Vertex indices of the previous and the current grid row of a patch.
    let mut previous = [0u16; MAX_SUBDIVISIONS as usize + 1];
    let mut current = [0u16; MAX_SUBDIVISIONS as usize + 1];
    for sheet in SHEETS {
        let sheet_start = builder.vertex_count();
        for &patch in sheet {
            let net = PATCHES[usize::from(patch)].map(|k| to_model(POINTS[usize::from(k) - 1]));
            for i in 0..=s {
                for (j, slot) in current[..=s].iter_mut().enumerate() {
                    let (point, on_boundary) = grid_point(&net, i, j, s);
                    let normal = patch_normal(&net, i, j, s);
                    let (positions, _, _) = builder.parts_mut();
                    let welded = if on_boundary {
                        positions[sheet_start..].iter().position(|&q| q == point)
                    } else {
                        None
                    };
                    let index = match welded {
                        Some(k) => {
                            let index = sheet_start + k;
                            scratch[index - base] = add(scratch[index - base], normal);
                            index
                        }
                        None => {
                            let index = usize::from(builder.push_vertex(point, Normal::PLUS_Z)?);
                            scratch[index - base] = normal;
                            index
                        }
                    };
                    // reserve() checked that every index fits a u16.
                    *slot = index as u16;
                }
                if i > 0 {
                    push_cells(builder, &previous[..=s], &current[..=s])?;
                }
                core::mem::swap(&mut previous, &mut current);
            }
        }
    }
    let (_, normals, _) = builder.parts_mut();
    for (normal, sum) in normals[base..].iter_mut().zip(scratch.iter()) {
        // A sum of outward unit normals of one smooth point is never zero.
        *normal = unit_normal(*sum).unwrap_or(Normal::PLUS_Z);
    }
    Ok(())
}

/// Grid point `(i, j)` of the patch with control net `net` (rounded to
/// 16.16), and whether it is on the patch's boundary, where it is computed
/// from the edge curve alone so that the neighbouring patch gets the same
/// bits.
fn grid_point(net: &[[f32; 3]; 16], i: usize, j: usize, s: usize) -> (Vec3, bool) {
    let point = if i == 0 || i == s {
        let r = if i == 0 { 0 } else { 12 };
        curve_point([net[r], net[r + 1], net[r + 2], net[r + 3]], j, s)
    } else if j == 0 || j == s {
        let c = if j == 0 { 0 } else { 3 };
        curve_point([net[c], net[4 + c], net[8 + c], net[12 + c]], i, s)
    } else {
        evaluate(net, parameter(i, s), parameter(j, s)).point
    };
    (position(point), i == 0 || i == s || j == 0 || j == s)
}

/// Pushes the two triangles of each cell between two grid rows, less any
/// that repeat an index (along a collapsed edge).
fn push_cells(
    builder: &mut MeshBuilder<'_>,
    previous: &[u16],
    current: &[u16],
) -> Result<(), MeshError> {
    for j in 0..previous.len() - 1 {
        // (u, v) -> (u, v + 1) -> (u + 1, v + 1) turns about S_v x S_u, the
        // outward normal.
        let (a, b) = (previous[j], previous[j + 1]);
        let (c, d) = (current[j + 1], current[j]);
        for triangle in [[a, b, c], [a, c, d]] {
            let [x, y, z] = triangle;
            if x != y && y != z && x != z {
                builder.push_triangle(triangle)?;
            }
        }
    }
    Ok(())
}

/// `k / s`.
fn parameter(k: usize, s: usize) -> f32 {
    k as f32 / s as f32
}

/// Distinct patch edges that do not collapse to a point.
const DISTINCT_EDGES: u64 = 68;
/// Distinct patch corners of the four sheets, the two collapsed points
/// included.
const DISTINCT_CORNERS: u64 = 38;

/// Patch numbers (from 0) of each sheet (see the module documentation).
const SHEETS: [&[u8]; 4] = [
    // Rim, body and bottom.
    &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 28, 29, 30, 31],
    // Lid knob and lid.
    &[20, 21, 22, 23, 24, 25, 26, 27],
    // Handle.
    &[12, 13, 14, 15],
    // Spout.
    &[16, 17, 18, 19],
];
/// Patch edges whose four control points coincide (4 at the lid top, 4 at
/// the bottom centre).
const COLLAPSED_EDGES: u64 = 8;

/// Newell x of the handle's outermost point (a patch corner).
const HANDLE_X: f32 = -3.0;
/// Newell x of the spout tip: the maximum of the cubic through 3.3, 3.525,
/// 3.45, 3.2 (the outer lip profile), at `u = 0.4100`.
const SPOUT_TIP_X: f32 = 3.434_075;
/// Newell z of the lid top; the bottom is at 0.
const LID_TOP_Z: f32 = 3.15;
/// Centre of the bounding box, Newell x and z.
const CENTRE_X: f32 = (HANDLE_X + SPOUT_TIP_X) / 2.0;
const CENTRE_Z: f32 = LID_TOP_Z / 2.0;
/// Scale from Newell units to model units.
const SCALE: f32 = 2.0 / (SPOUT_TIP_X - HANDLE_X);

/// Below this `|S_v x S_u|` (model units) a grid point is a pole.
const DEGENERATE: f32 = 1e-5;
/// How far inside the patch the normal of a pole is taken, in parameter.
const OFF_POLE: f32 = 1e-3;

/// A Newell control point in model space (see the module documentation).
fn to_model([x, y, z]: [f32; 3]) -> [f32; 3] {
    [(x - CENTRE_X) * SCALE, (z - CENTRE_Z) * SCALE, -y * SCALE]
}

/// The cubic Bernstein polynomials at `t`.
fn bernstein(t: f32) -> [f32; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
}

/// Their derivatives.
fn bernstein_derivative(t: f32) -> [f32; 4] {
    let s = 1.0 - t;
    [
        -3.0 * s * s,
        3.0 * s * s - 6.0 * t * s,
        6.0 * t * s - 3.0 * t * t,
        3.0 * t * t,
    ]
}

/// `sum_k w_k p_k`, in order.
fn combine(points: [[f32; 3]; 4], w: [f32; 4]) -> [f32; 3] {
    let mut sum = scale(points[0], w[0]);
    for k in 1..4 {
        sum = add(sum, scale(points[k], w[k]));
    }
    sum
}

/// Point `k` of `s` (at `t = k / s`) of the cubic through `points`,
/// evaluated canonically so that two patches sharing the curve, in either
/// direction, get the same bits (see the module documentation).
fn curve_point(points: [[f32; 3]; 4], k: usize, s: usize) -> [f32; 3] {
    if points.iter().all(|p| *p == points[0]) {
        return points[0];
    }
    let reversed = [points[3], points[2], points[1], points[0]];
    let order = points
        .iter()
        .flatten()
        .zip(reversed.iter().flatten())
        .map(|(a, b)| a.total_cmp(b))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal);
    let (points, k) = match order {
        Ordering::Less => (points, k),
        Ordering::Greater => (reversed, s - k),
        Ordering::Equal => (points, k.min(s - k)),
    };
    combine(points, bernstein(parameter(k, s)))
}

/// A point of a patch and its two partial derivatives.
struct Sample {
    point: [f32; 3],
    du: [f32; 3],
    dv: [f32; 3],
}

/// `S(u, v)`, `S_u` and `S_v` of the patch with control net `net`
/// (row-major, rows along `u`).
fn evaluate(net: &[[f32; 3]; 16], u: f32, v: f32) -> Sample {
    let (bu, dbu) = (bernstein(u), bernstein_derivative(u));
    let (bv, dbv) = (bernstein(v), bernstein_derivative(v));
    let mut sample = Sample {
        point: [0.0; 3],
        du: [0.0; 3],
        dv: [0.0; 3],
    };
    for r in 0..4 {
        let row = [net[4 * r], net[4 * r + 1], net[4 * r + 2], net[4 * r + 3]];
        let along_v = combine(row, bv);
        sample.point = add(sample.point, scale(along_v, bu[r]));
        sample.du = add(sample.du, scale(along_v, dbu[r]));
        sample.dv = add(sample.dv, scale(combine(row, dbv), bu[r]));
    }
    sample
}

/// `a x b`.
fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The outward unit normal of the patch at grid point `(i, j)`, taken
/// slightly inside the patch at a pole (see the module documentation).
fn patch_normal(net: &[[f32; 3]; 16], i: usize, j: usize, s: usize) -> [f32; 3] {
    let (u, v) = (parameter(i, s), parameter(j, s));
    let sample = evaluate(net, u, v);
    let mut n = cross(sample.dv, sample.du);
    if dot(n, n) < DEGENERATE * DEGENERATE {
        let inside = |t: f32| if t < 0.5 { t + OFF_POLE } else { t - OFF_POLE };
        let sample = evaluate(net, inside(u), inside(v));
        n = cross(sample.dv, sample.du);
    }
    let length = sqrt(dot(n, n));
    if length > 0.0 {
        scale(n, 1.0 / length)
    } else {
        // Does not happen for Newell's patches; adds nothing to the sum.
        [0.0; 3]
    }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use std::vec::Vec;

    use super::*;
    use crate::mesh::Mesh;
    use crate::setup::shapes::tests::{
        Buffers, assert_no_degenerate_triangles, assert_normals_agree_with_winding, directed_edges,
        normal_f64, to_f64,
    };

    fn build(subdivisions: u16) -> (Buffers, Vec<[f32; 3]>) {
        let size = teapot_size(subdivisions);
        let mut buffers = Buffers::new(size);
        let mut scratch = std::vec![[0.0; 3]; size.0];
        let mut builder = buffers.builder();
        teapot(&mut builder, subdivisions, &mut scratch).unwrap();
        assert_eq!(
            (builder.vertex_count(), builder.triangle_count()),
            size,
            "subdivisions {subdivisions}"
        );
        (buffers, scratch)
    }

    fn mesh(buffers: &Buffers) -> Mesh<'_> {
        Mesh::new(&buffers.positions, &buffers.normals, &buffers.triangles).unwrap()
    }

    #[test]
    fn counts_match_the_formula() {
        for s in (MIN_SUBDIVISIONS..=10).chain([MAX_SUBDIVISIONS]) {
            build(s);
        }
        assert_eq!(DEFAULT_SIZE, (1178, 2256));
        assert_eq!(teapot_size(MAX_SUBDIVISIONS).0, 64_982);
        assert!(teapot_size(MAX_SUBDIVISIONS + 1).0 > crate::mesh::MAX_VERTICES);
    }

    /// Consistent winding across every seam, open only where Newell's
    /// surface is: no edge is used twice in one direction, and exactly the
    /// 16 s edges of the six open rims are used once.
    #[test]
    fn seams_are_welded_and_consistently_wound() {
        for s in [2, 3, 4, 5, DEFAULT_SUBDIVISIONS, 7, 8, 9, 16] {
            let (buffers, _) = build(s);
            let mesh = mesh(&buffers);
            assert_no_degenerate_triangles(&mesh);
            let edges = directed_edges(&mesh);
            let mut open = 0;
            for (&(a, b), &count) in &edges {
                assert_eq!(count, 1, "s = {s}: edge {a}->{b} used {count} times");
                if !edges.contains_key(&(b, a)) {
                    open += 1;
                }
            }
            assert_eq!(open, 16 * usize::from(s), "s = {s}");
            if s >= 6 {
                assert_normals_agree_with_winding(&mesh);
            }
        }
    }

    #[test]
    fn normals_are_unit_smooth_and_outward() {
        let (buffers, _) = build(DEFAULT_SUBDIVISIONS);
        let mesh = mesh(&buffers);
        // The least resolved place is the spout's lip, which curls over
        // within one patch: there a face is up to 78 degrees off the normal
        // of one of its corners at the default resolution.
        let worst = assert_normals_agree_with_winding(&mesh);
        assert!(worst > 0.2, "worst face/vertex normal cosine {worst}");
        let points: Vec<[f64; 3]> = mesh.positions().iter().map(|&p| to_f64(p)).collect();
        let normal = |i: usize| normal_f64(mesh.normals()[i]);
        let extreme = |key: fn(&[f64; 3]) -> f64| {
            (0..points.len())
                .max_by(|&a, &b| key(&points[a]).total_cmp(&key(&points[b])))
                .unwrap()
        };
        // Lid top and bottom centre: one vertex each, normal along the axis.
        let top = extreme(|p| p[1]);
        let bottom = extreme(|p| -p[1]);
        assert!(normal(top)[1] > 0.9999 && normal(bottom)[1] < -0.9999);
        let at = |i: usize, x: f64, y: f64, z: f64| {
            points[i]
                .iter()
                .zip([x, y, z])
                .all(|(a, b)| (a - b).abs() < 1e-4)
        };
        let axis_x = f64::from(-CENTRE_X * SCALE);
        assert!(at(top, axis_x, 0.4896, 0.0) && at(bottom, axis_x, -0.4896, 0.0));
        assert_eq!(points.iter().filter(|p| p[1] > 0.4895).count(), 1);
        assert_eq!(points.iter().filter(|p| p[1] < -0.4895).count(), 1);
        // The handle's back faces -x, the widest points of the body face
        // +-z.
        assert!(normal(extreme(|p| -p[0]))[0] < -0.999);
        assert!(normal(extreme(|p| p[2]))[2] > 0.999);
        assert!(normal(extreme(|p| -p[2]))[2] < -0.999);
        // The enclosed volume (open rims and all) is positive: the surface
        // is wound outwards as a whole.
        let volume: f64 = mesh
            .triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| points[usize::from(i)]);
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum();
        assert!(volume > 0.3, "volume {volume}");
    }

    #[test]
    fn placement_is_as_documented() {
        let (buffers, _) = build(MAX_SUBDIVISIONS);
        let mesh = mesh(&buffers);
        let (lo, hi) = mesh.bounds();
        let (lo, hi) = (to_f64(lo), to_f64(hi));
        for (got, want) in lo
            .iter()
            .chain(&hi)
            .zip([-1.0, -0.4896, -0.6216, 1.0, 0.4896, 0.6216])
        {
            assert!((got - want).abs() < 2e-4, "bounds {lo:?} {hi:?}");
        }
        let radius = mesh
            .positions()
            .iter()
            .map(|&p| {
                let p = to_f64(p);
                (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
            })
            .fold(0.0, f64::max);
        assert!((radius - 1.04).abs() < 0.005, "radius {radius}");
    }

    /// The pole test of `patch_normal` catches exactly the collapsed points,
    /// at every resolution, with a wide margin.
    #[test]
    fn only_the_poles_are_degenerate() {
        let mut smallest = f32::INFINITY;
        for s in usize::from(MIN_SUBDIVISIONS)..=usize::from(MAX_SUBDIVISIONS) {
            for (p, patch) in PATCHES.iter().enumerate() {
                let net = patch.map(|k| to_model(POINTS[usize::from(k) - 1]));
                let collapsed_first_row = (20..24).contains(&p) || (28..32).contains(&p);
                for i in 0..=s {
                    for j in 0..=s {
                        let sample = evaluate(&net, parameter(i, s), parameter(j, s));
                        let n = cross(sample.dv, sample.du);
                        let length = sqrt(dot(n, n));
                        if collapsed_first_row && i == 0 {
                            assert!(length < DEGENERATE, "{p} {s} {j}: {length}");
                        } else {
                            smallest = smallest.min(length);
                        }
                    }
                }
            }
        }
        assert!(smallest > 3.7e-3, "{smallest}");
    }

    /// The spout tip constant is the maximum of the lip profile.
    #[test]
    fn spout_tip_is_the_profile_maximum() {
        let profile = [3.3f64, 3.525, 3.45, 3.2];
        let max = (0..=100_000)
            .map(|k| {
                let t = f64::from(k) / 100_000.0;
                let s = 1.0 - t;
                profile[0] * s * s * s
                    + 3.0 * profile[1] * t * s * s
                    + 3.0 * profile[2] * t * t * s
                    + profile[3] * t * t * t
            })
            .fold(f64::MIN, f64::max);
        assert!((max - f64::from(SPOUT_TIP_X)).abs() < 1e-6, "{max}");
    }

    /// Boundary points come out the same whichever way a patch runs along
    /// the shared curve.
    #[test]
    fn curve_points_do_not_depend_on_direction() {
        let curve = [
            [0.1f32, 0.7, -0.3],
            [0.4, 0.9, 0.2],
            [0.8, 0.1, 0.5],
            [1.3, -0.2, 0.6],
        ];
        let reversed = [curve[3], curve[2], curve[1], curve[0]];
        for s in 1..20 {
            for k in 0..=s {
                assert_eq!(curve_point(curve, k, s), curve_point(reversed, s - k, s));
            }
        }
        let palindrome = [curve[0], curve[1], curve[1], curve[0]];
        assert_eq!(curve_point(palindrome, 2, 7), curve_point(palindrome, 5, 7));
        let point = [curve[2]; 4];
        assert_eq!(curve_point(point, 3, 7), curve[2]);
    }

    /// The mesh's bits, pinned: the same on every target (run this test on
    /// the target to check) and unchanged unless the algorithm changes.
    #[test]
    fn default_teapot_bits_are_pinned() {
        let (buffers, _) = build(DEFAULT_SUBDIVISIONS);
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: i32| {
            for byte in x.to_le_bytes() {
                hash = (hash ^ u64::from(byte)).wrapping_mul(0x100_0000_01b3);
            }
        };
        for (p, n) in buffers.positions.iter().zip(&buffers.normals) {
            p.to_bits().into_iter().for_each(&mut eat);
            n.to_i32().into_iter().for_each(&mut eat);
        }
        for t in &buffers.triangles {
            t.iter().for_each(|&i| eat(i32::from(i)));
        }
        assert_eq!(hash, 0x3004_6ead_2244_6ad8);
    }

    #[test]
    fn bad_resolutions_and_short_buffers_are_errors() {
        let size = DEFAULT_SIZE;
        let mut scratch = std::vec![[0.0; 3]; size.0];
        for s in [0, 1, MAX_SUBDIVISIONS + 1] {
            let mut buffers = Buffers::new(size);
            let mut builder = buffers.builder();
            assert!(matches!(
                teapot(&mut builder, s, &mut scratch),
                Err(MeshError::InvalidShape { .. })
            ));
        }
        for (v, t, k) in [
            (size.0 - 1, size.1, size.0),
            (size.0, size.1 - 1, size.0),
            (size.0, size.1, size.0 - 1),
        ] {
            let mut buffers = Buffers::new((v, t));
            let mut builder = buffers.builder();
            assert!(matches!(
                teapot(&mut builder, DEFAULT_SUBDIVISIONS, &mut scratch[..k]),
                Err(MeshError::BufferTooSmall { .. })
            ));
            assert_eq!((builder.vertex_count(), builder.triangle_count()), (0, 0));
        }
        // A teapot appended after other vertices refers to its own.
        let mut buffers = Buffers::new((size.0 + 1, size.1));
        let mut builder = buffers.builder();
        builder.push_vertex(Vec3::ZERO, Normal::PLUS_Z).unwrap();
        teapot(&mut builder, DEFAULT_SUBDIVISIONS, &mut scratch).unwrap();
        let (_, _, triangles) = builder.parts_mut();
        assert!(triangles.iter().flatten().all(|&i| i >= 1));
        builder.finish().unwrap();
    }
}
