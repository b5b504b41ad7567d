//! Built-in meshes: UV sphere, icosphere, torus and torus knot.
//!
//! Every shape here follows the same rules:
//!
//! - y is up, it is centred at the origin and fits in the unit ball;
//! - triangles are counter-clockwise seen from outside, vertex normals are
//!   unit and point outwards, and they are analytic: the normalised position
//!   on the spheres, the tube direction on the torus and the knot;
//! - it is closed and watertight: every edge is used by exactly two triangles,
//!   once in each direction, because each point of a seam or a shared edge is
//!   a single vertex (computed once, then referenced by index), and no
//!   triangle repeats an index;
//! - the generator checks its parameters ([`MeshError::InvalidShape`]), then
//!   reserves its whole size in the builder before writing anything, so on
//!   any error the builder is unchanged; a `const fn` `*_size` gives that size
//!   as `(vertices, triangles)` for sizing buffers or a
//!   [`MeshStorage`](crate::mesh::MeshStorage). Shapes can be appended to a
//!   builder that already holds vertices: indices are offset accordingly.
//!
//! Accuracy: angles are multiples of a full turn divided by a segment count,
//! rounded to 1/65536 turn ([`Angle::from_turns`], at most 4.8e-5 rad), and
//! their sine and cosine come from [`Angle::sin_cos`] (within 4e-9); the
//! single precision arithmetic after that adds below 1e-6. Positions are then
//! rounded to 16.16 (0.5 LSB = 7.6e-6 per coordinate), so every vertex is
//! within 2e-5 of the exact surface (the rounded angle moves a vertex *along*
//! the surface, not off it). All arithmetic is integer or basic `f32`
//! operations, so the bits are the same on every target.

use crate::math::trig::Angle;
use crate::math::{Normal, Vec3};
use crate::mesh::{MAX_VERTICES, MeshBuilder, MeshError, Triangle};

use super::normals::{add, length, scale, unit_normal};
use crate::math::float::round;

/// Vertices and triangles of [`uv_sphere`]: `(slices * (stacks - 1) + 2,
/// 2 * slices * (stacks - 1))`, saturating at `usize::MAX` (only meaningful
/// for parameters [`uv_sphere`] accepts).
pub const fn uv_sphere_size(slices: u16, stacks: u16) -> (usize, usize) {
    let ring = slices as u64 * (stacks as u64).saturating_sub(1);
    (saturate(ring + 2), saturate(2 * ring))
}

/// A unit UV sphere: `slices` meridians (at least 3) and `stacks` bands from
/// pole to pole (at least 2).
///
/// Vertex `0` is the north pole `(0, 1, 0)`, then come `stacks - 1` rings of
/// `slices` vertices from north to south, then the south pole. Ring `r`
/// (from 1) is at polar angle `theta = pi * r / stacks` and vertex `j` of it
/// at azimuth `phi = 2 pi * j / slices`, at
/// `(sin theta cos phi, cos theta, sin theta sin phi)`; the seam at `phi = 0`
/// is shared (the last slice connects back to vertex `j = 0`). The poles are
/// single vertices with a fan of `slices` triangles each. The normal of each
/// vertex is its rounded position normalised exactly
/// ([`Normal::from_direction`]).
///
/// ```
/// use glisten::mesh::MeshStorage;
/// use glisten::setup::shapes::{uv_sphere, uv_sphere_size};
///
/// // The coarse sphere: 12 slices, 6 stacks.
/// const SIZE: (usize, usize) = uv_sphere_size(12, 6);
/// let mut storage = MeshStorage::<{ SIZE.0 }, { SIZE.1 }>::new();
/// let mut builder = storage.builder();
/// uv_sphere(&mut builder, 12, 6)?;
/// let mesh = builder.finish()?;
/// assert_eq!((mesh.vertex_count(), mesh.triangle_count()), (62, 120));
/// # Ok::<(), glisten::mesh::MeshError>(())
/// ```
pub fn uv_sphere(builder: &mut MeshBuilder<'_>, slices: u16, stacks: u16) -> Result<(), MeshError> {
    if slices < 3 {
        return Err(MeshError::InvalidShape {
            reason: "a UV sphere needs at least 3 slices",
        });
    }
    if stacks < 2 {
        return Err(MeshError::InvalidShape {
            reason: "a UV sphere needs at least 2 stacks",
        });
    }
    let (vertices, triangles) = uv_sphere_size(slices, stacks);
    reserve(builder, vertices, triangles)?;
    let base = builder.vertex_count();
    let (slices, stacks) = (usize::from(slices), usize::from(stacks));
    // reserve() checked that every index fits a u16.
    let north = base as u16;
    let south = (base + vertices - 1) as u16;
    let ring = |r: usize, j: usize| (base + 1 + (r - 1) * slices + j % slices) as u16;

    push_on_sphere(builder, [0.0, 1.0, 0.0])?;
    for r in 1..stacks {
        let (sin_theta, cos_theta) = sin_cos(r, 2 * stacks);
        for j in 0..slices {
            let (sin_phi, cos_phi) = sin_cos(j, slices);
            push_on_sphere(
                builder,
                [sin_theta * cos_phi, cos_theta, sin_theta * sin_phi],
            )?;
        }
    }
    push_on_sphere(builder, [0.0, -1.0, 0.0])?;

    // With phi growing, (phi, theta) -> (phi + 1, theta) -> (phi + 1,
    // theta + 1) turns counter-clockwise seen from outside.
    for j in 0..slices {
        builder.push_triangle([north, ring(1, j + 1), ring(1, j)])?;
    }
    for r in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b) = (ring(r, j), ring(r, j + 1));
            let (c, d) = (ring(r + 1, j), ring(r + 1, j + 1));
            builder.push_triangle([a, b, d])?;
            builder.push_triangle([a, d, c])?;
        }
    }
    for j in 0..slices {
        builder.push_triangle([ring(stacks - 1, j), ring(stacks - 1, j + 1), south])?;
    }
    Ok(())
}

/// Vertices and triangles of [`icosphere`]: `(10 n^2 + 2, 20 n^2)` for
/// frequency `n`, saturating at `usize::MAX`.
pub const fn icosphere_size(frequency: u16) -> (usize, usize) {
    let f2 = frequency as u64 * frequency as u64;
    (saturate(10 * f2 + 2), saturate(20 * f2))
}

/// A unit geodesic sphere: each face of an icosahedron split into
/// `frequency^2` triangles (frequency at least 1; at most 80, for the 65,536
/// vertex limit), every vertex pushed out onto the unit sphere.
///
/// On a face `(A, B, C)` the points are `((n - i - j) A + i B + j C) / n` for
/// `i, j >= 0`, `i + j <= n`, normalised. Vertices are numbered canonically
/// so that shared points exist once: first the 12 corners, then the `n - 1`
/// inner points of each of the 30 edges, computed from the edge's
/// lower-numbered end (`((n - k) P + k Q) / n` for edge `P < Q`), then the
/// `(n - 1)(n - 2) / 2` inner points of each face; a face finds the points
/// of its edges through the edge table. The normal of each vertex is its
/// rounded position normalised exactly.
pub fn icosphere(builder: &mut MeshBuilder<'_>, frequency: u16) -> Result<(), MeshError> {
    if frequency == 0 {
        return Err(MeshError::InvalidShape {
            reason: "an icosphere needs a frequency of at least 1",
        });
    }
    let (vertices, triangles) = icosphere_size(frequency);
    reserve(builder, vertices, triangles)?;
    let base = builder.vertex_count();
    let n = usize::from(frequency);
    let nf = n as f32;

    for corner in ICOSAHEDRON {
        push_on_sphere(builder, corner)?;
    }
    for [p, q] in ICOSAHEDRON_EDGES {
        let (p, q) = (ICOSAHEDRON[usize::from(p)], ICOSAHEDRON[usize::from(q)]);
        for k in 1..n {
            let k = k as f32;
            push_on_sphere(builder, add(scale(p, nf - k), scale(q, k)))?;
        }
    }
    for face in ICOSAHEDRON_FACES {
        let [a, b, c] = face.map(|v| ICOSAHEDRON[usize::from(v)]);
        for j in 1..n.saturating_sub(1) {
            for i in 1..n - j {
                let (i, j) = (i as f32, j as f32);
                let point = add(add(scale(a, nf - i - j), scale(b, i)), scale(c, j));
                push_on_sphere(builder, point)?;
            }
        }
    }

    let edge_points = 12 + 30 * (n - 1);
    let face_points = (n - 1) * n.saturating_sub(2) / 2;
    // The vertex at (i, j) of face f, as an index into the builder;
    // reserve() checked that every index fits a u16.
    let vertex = |f: usize, i: usize, j: usize| -> u16 {
        let [a, b, c] = ICOSAHEDRON_FACES[f];
        let local = match (i, j) {
            (0, 0) => usize::from(a),
            (_, 0) if i == n => usize::from(b),
            (0, _) if j == n => usize::from(c),
            (_, 0) => edge_point(f, 0, i, n),
            _ if i + j == n => edge_point(f, 1, j, n),
            (0, _) => edge_point(f, 2, n - j, n),
            // Row j (from 1) of the inner points holds n - 1 - j of them.
            _ => edge_points + f * face_points + (j - 1) * (n - 1) - (j - 1) * j / 2 + (i - 1),
        };
        (base + local) as u16
    };
    for f in 0..20 {
        for j in 0..n {
            for i in 0..n - j {
                // The affine map from (i, j) to the face keeps its winding.
                builder.push_triangle([
                    vertex(f, i, j),
                    vertex(f, i + 1, j),
                    vertex(f, i, j + 1),
                ])?;
                if i + j + 2 <= n {
                    builder.push_triangle([
                        vertex(f, i + 1, j),
                        vertex(f, i + 1, j + 1),
                        vertex(f, i, j + 1),
                    ])?;
                }
            }
        }
    }
    Ok(())
}

/// Vertices and triangles of [`torus`]: `(major * minor, 2 * major *
/// minor)`, saturating at `usize::MAX`.
pub const fn torus_size(major_segments: u16, minor_segments: u16) -> (usize, usize) {
    let v = major_segments as u64 * minor_segments as u64;
    (saturate(v), saturate(2 * v))
}

/// A ring torus around the y axis touching the unit sphere: tube radius
/// `a = minor_radius` in `(0, 0.5)`, major radius `R = 1 - a` (so `R > a`
/// and the torus does not intersect itself); `major_segments` and
/// `minor_segments` (each at least 3) are the vertex counts around the y axis
/// and around the tube.
///
/// Vertex `i * minor_segments + j` is at azimuth `phi = 2 pi i / major` and
/// tube angle `theta = 2 pi j / minor`, at
/// `((R + a cos theta) cos phi, a sin theta, (R + a cos theta) sin phi)`,
/// with the exact tube normal `(cos theta cos phi, sin theta, cos theta sin
/// phi)`. Both seams are shared.
pub fn torus(
    builder: &mut MeshBuilder<'_>,
    major_segments: u16,
    minor_segments: u16,
    minor_radius: f32,
) -> Result<(), MeshError> {
    if major_segments < 3 || minor_segments < 3 {
        return Err(MeshError::InvalidShape {
            reason: "a torus needs at least 3 segments each way",
        });
    }
    let radius_ok = minor_radius > 0.0 && minor_radius < 0.5;
    if !radius_ok {
        return Err(MeshError::InvalidShape {
            reason: "the minor radius of a torus must be in (0, 0.5)",
        });
    }
    let (vertices, triangles) = torus_size(major_segments, minor_segments);
    reserve(builder, vertices, triangles)?;
    let base = builder.vertex_count();
    let (major, minor) = (usize::from(major_segments), usize::from(minor_segments));
    let (a, big_r) = (minor_radius, 1.0 - minor_radius);

    for i in 0..major {
        let (sin_phi, cos_phi) = sin_cos(i, major);
        for j in 0..minor {
            let (sin_theta, cos_theta) = sin_cos(j, minor);
            let rho = big_r + a * cos_theta;
            let position = [rho * cos_phi, a * sin_theta, rho * sin_phi];
            let normal = [cos_theta * cos_phi, sin_theta, cos_theta * sin_phi];
            push_with_normal(builder, position, normal)?;
        }
    }
    // d/dtheta x d/dphi points outwards, so (i, j) -> (i, j + 1) -> (i + 1,
    // j + 1) is counter-clockwise seen from outside.
    let v = |i: usize, j: usize| (base + (i % major) * minor + j % minor) as u16;
    push_grid(builder, major, minor, |i, j| {
        [
            [v(i, j), v(i, j + 1), v(i + 1, j + 1)],
            [v(i, j), v(i + 1, j + 1), v(i + 1, j)],
        ]
    })
}

/// Major radius of the torus a [`torus_knot`] winds on.
pub const KNOT_MAJOR_RADIUS: f32 = 0.5;
/// Minor radius of the torus a [`torus_knot`] winds on; the tube radius is at
/// most this, so the knot fits in the unit ball.
pub const KNOT_MINOR_RADIUS: f32 = 0.25;

/// Vertices and triangles of [`torus_knot`]: `(segments * tube_segments, 2 *
/// segments * tube_segments)`, saturating at `usize::MAX`.
pub const fn torus_knot_size(segments: u16, tube_segments: u16) -> (usize, usize) {
    torus_size(segments, tube_segments)
}

/// A tube of radius `tube_radius` around the `(p, q)` torus knot: the curve
/// that winds `p` times around the y axis and `q` times through the hole of
/// the torus with major radius [`KNOT_MAJOR_RADIUS`] and minor radius
/// [`KNOT_MINOR_RADIUS`]. `(2, 3)` is the trefoil.
///
/// The curve is `C(t) = T(p t, q t)`, `t` in `[0, 2 pi)`, on the torus
/// `T(phi, theta) = ((R + a cos theta) cos phi, a sin theta, (R + a cos
/// theta) sin phi)`. The tube's circles are built in a frame that needs no
/// integration and closes by construction: the torus normal
/// `n = (cos theta cos phi, sin theta, cos theta sin phi)`, which is
/// perpendicular to `C'` because `C` lies on the torus, and
/// `b = n x C' / |C'|`. Vertex `k * tube_segments + j` is at
/// `C(t_k) + r (cos v_j n + sin v_j b)` with `t_k = 2 pi k / segments`,
/// `v_j = 2 pi j / tube_segments`, and its normal is the tube direction
/// `cos v_j n + sin v_j b`, exact for a tube around a curve.
///
/// Checked: `p, q >= 1` and coprime (otherwise the curve would close after
/// a fraction of `t` and the tube would cover itself), `segments` and
/// `tube_segments` at least 3, and `0 < tube_radius <= KNOT_MINOR_RADIUS`.
/// The tube does not fold over on the inside of a bend because the curve's
/// radius of curvature, `|C'|^3 / |C' x C''|`, is never below 0.25 on this
/// torus (it tends to 0.25 as `p` or `q` grows: the radius of the inner
/// equator, and of the tube; a test checks every coprime pair up to 60).
///
/// Not checked: whether the tube passes through a neighbouring strand, which
/// happens once `tube_radius` exceeds half the strand spacing (about 0.21 for
/// the trefoil), and whether `segments` is enough to follow the curve: the
/// mesh is closed and watertight for any count, but with too few segments
/// its faces stray from the tube and can tilt away from the vertex normals.
/// `8 max(p, q)` segments are enough (for every knot tried up to `(7, 3)`,
/// any tube radius and up to 16 tube segments, 5 max(p, q) were).
pub fn torus_knot(
    builder: &mut MeshBuilder<'_>,
    p: u16,
    q: u16,
    segments: u16,
    tube_segments: u16,
    tube_radius: f32,
) -> Result<(), MeshError> {
    if p == 0 || q == 0 {
        return Err(MeshError::InvalidShape {
            reason: "a torus knot needs p and q of at least 1",
        });
    }
    if gcd(p, q) != 1 {
        return Err(MeshError::InvalidShape {
            reason: "p and q of a torus knot must be coprime",
        });
    }
    if segments < 3 || tube_segments < 3 {
        return Err(MeshError::InvalidShape {
            reason: "a torus knot needs at least 3 segments along and around the tube",
        });
    }
    let radius_ok = tube_radius > 0.0 && tube_radius <= KNOT_MINOR_RADIUS;
    if !radius_ok {
        return Err(MeshError::InvalidShape {
            reason: "the tube radius of a torus knot must be in (0, 0.25]",
        });
    }
    let (along, around) = (usize::from(segments), usize::from(tube_segments));
    let (vertices, triangles) = torus_knot_size(segments, tube_segments);
    reserve(builder, vertices, triangles)?;
    let base = builder.vertex_count();

    for k in 0..along {
        let frame = KnotFrame::new(p, q, k, along);
        for j in 0..around {
            let (sin_v, cos_v) = sin_cos(j, around);
            let direction = add(scale(frame.n, cos_v), scale(frame.b, sin_v));
            let position = add(frame.point, scale(direction, tube_radius));
            push_with_normal(builder, position, direction)?;
        }
    }
    // d/dt x d/dv = r |C'| (1 - r k_v) (cos v n + sin v b), with k_v the
    // curve's curvature towards that side, below 1 / r: it points outwards,
    // so (k, j) -> (k + 1, j) -> (k + 1, j + 1) is counter-clockwise seen
    // from outside.
    let v = |k: usize, j: usize| (base + (k % along) * around + j % around) as u16;
    push_grid(builder, along, around, |k, j| {
        [
            [v(k, j), v(k + 1, j), v(k + 1, j + 1)],
            [v(k, j), v(k + 1, j + 1), v(k, j + 1)],
        ]
    })
}

/// The point and tube frame of a torus knot at `t = 2 pi k / segments`.
struct KnotFrame {
    point: [f32; 3],
    n: [f32; 3],
    b: [f32; 3],
}

impl KnotFrame {
    fn new(p: u16, q: u16, k: usize, segments: usize) -> Self {
        let (pf, qf) = (f32::from(p), f32::from(q));
        let (a, big_r) = (KNOT_MINOR_RADIUS, KNOT_MAJOR_RADIUS);
        // p * k and q * k are below 2^32; sin_cos reduces them mod segments.
        let (sp, cp) = sin_cos(usize::from(p) * k, segments);
        let (st, ct) = sin_cos(usize::from(q) * k, segments);
        let rho = big_r + a * ct;
        let n = [ct * cp, st, ct * sp];
        let e_phi = [-sp, 0.0, cp];
        let e_theta = [-st * cp, ct, -st * sp];
        // C' = p dT/dphi + q dT/dtheta = (p rho) e_phi + (q a) e_theta.
        let (alpha, beta) = (pf * rho, qf * a);
        let speed = length([alpha, beta, 0.0]);
        // b = n x C' / |C'|, using n x e_phi = -e_theta, n x e_theta = e_phi.
        let b = scale(add(scale(e_phi, beta), scale(e_theta, -alpha)), 1.0 / speed);
        Self {
            point: [rho * cp, a * st, rho * sp],
            n,
            b,
        }
    }
}

/// The 12 corners of an icosahedron, cyclic permutations of `(0, +-1,
/// +-phi)` (pushed onto the unit sphere when used).
const ICOSAHEDRON: [[f32; 3]; 12] = {
    const G: f32 = 1.618_034; // the golden ratio, (1 + sqrt 5) / 2
    [
        [-1.0, G, 0.0],
        [1.0, G, 0.0],
        [-1.0, -G, 0.0],
        [1.0, -G, 0.0],
        [0.0, -1.0, G],
        [0.0, 1.0, G],
        [0.0, -1.0, -G],
        [0.0, 1.0, -G],
        [G, 0.0, -1.0],
        [G, 0.0, 1.0],
        [-G, 0.0, -1.0],
        [-G, 0.0, 1.0],
    ]
};

/// The 20 faces, counter-clockwise seen from outside.
const ICOSAHEDRON_FACES: [[u8; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

/// The 30 edges as `[low, high]`, in order of first appearance. Each edge
/// is in two faces, once in each direction, so taking the increasing ones
/// lists it once (with an inconsistent face list this would overrun the
/// array and fail to compile).
const ICOSAHEDRON_EDGES: [[u8; 2]; 30] = {
    let mut edges = [[0u8; 2]; 30];
    let mut count = 0;
    let mut f = 0;
    while f < 20 {
        let mut k = 0;
        while k < 3 {
            let (a, b) = (ICOSAHEDRON_FACES[f][k], ICOSAHEDRON_FACES[f][(k + 1) % 3]);
            if a < b {
                edges[count] = [a, b];
                count += 1;
            }
            k += 1;
        }
        f += 1;
    }
    edges
};

/// For each face and each of its edges `k` (from corner `k` to corner
/// `k + 1`): the index of the edge in [`ICOSAHEDRON_EDGES`] and whether it
/// runs the same way. A face edge missing from the table fails to compile.
const ICOSAHEDRON_FACE_EDGES: [[(u8, bool); 3]; 20] = {
    let mut table = [[(0u8, false); 3]; 20];
    let mut f = 0;
    while f < 20 {
        let mut k = 0;
        while k < 3 {
            let (a, b) = (ICOSAHEDRON_FACES[f][k], ICOSAHEDRON_FACES[f][(k + 1) % 3]);
            let mut e = 0;
            while !(ICOSAHEDRON_EDGES[e][0] == a && ICOSAHEDRON_EDGES[e][1] == b)
                && !(ICOSAHEDRON_EDGES[e][0] == b && ICOSAHEDRON_EDGES[e][1] == a)
            {
                e += 1;
            }
            table[f][k] = (e as u8, a < b);
            k += 1;
        }
        f += 1;
    }
    table
};

/// The local index of the point `m / n` of the way along edge `k` of face
/// `f` (from its corner `k` to corner `k + 1`), `0 < m < n`.
fn edge_point(f: usize, k: usize, m: usize, n: usize) -> usize {
    let (e, forward) = ICOSAHEDRON_FACE_EDGES[f][k];
    let m = if forward { m } else { n - m };
    12 + usize::from(e) * (n - 1) + (m - 1)
}

/// [`MeshBuilder::reserve`], after rejecting more than [`MAX_VERTICES`]
/// vertices (so a saturated size never reaches the builder's arithmetic).
pub(crate) fn reserve(
    builder: &MeshBuilder<'_>,
    vertices: usize,
    triangles: usize,
) -> Result<(), MeshError> {
    if vertices > MAX_VERTICES {
        return Err(MeshError::TooManyVertices { count: vertices });
    }
    builder.reserve(vertices, triangles)
}

/// Pushes the two triangles of each cell of a `rows x columns` grid that
/// wraps both ways.
fn push_grid(
    builder: &mut MeshBuilder<'_>,
    rows: usize,
    columns: usize,
    cell: impl Fn(usize, usize) -> [Triangle; 2],
) -> Result<(), MeshError> {
    for i in 0..rows {
        for j in 0..columns {
            for triangle in cell(i, j) {
                builder.push_triangle(triangle)?;
            }
        }
    }
    Ok(())
}

/// Pushes the point of the unit sphere along `direction` (nonzero), with its
/// rounded position normalised exactly as the normal.
fn push_on_sphere(builder: &mut MeshBuilder<'_>, direction: [f32; 3]) -> Result<(), MeshError> {
    let position = position(scale(direction, 1.0 / length(direction)));
    let normal = Normal::from_direction(position.to_bits().map(i64::from))
        // A point of the unit sphere is never rounded to the origin.
        .unwrap_or(Normal::PLUS_Z);
    builder.push_vertex(position, normal).map(drop)
}

/// Pushes a vertex with the normal along `normal` (nonzero).
fn push_with_normal(
    builder: &mut MeshBuilder<'_>,
    position: [f32; 3],
    normal: [f32; 3],
) -> Result<(), MeshError> {
    let normal = unit_normal(normal).unwrap_or(Normal::PLUS_Z);
    builder
        .push_vertex(self::position(position), normal)
        .map(drop)
}

/// A position with each coordinate rounded to the nearest 16.16 value
/// (coordinates are far inside the `i32` range here).
pub(crate) fn position(p: [f32; 3]) -> Vec3 {
    let [x, y, z] = p.map(|c| round(c * 65536.0) as i32);
    Vec3::from_bits(x, y, z)
}

/// `(sin, cos)` of `numerator / denominator` of a turn, rounded to 1/65536
/// turn and evaluated by [`Angle::sin_cos`], as `f32`. The arguments are
/// below 2^32 here.
fn sin_cos(numerator: usize, denominator: usize) -> (f32, f32) {
    let (s, c) = Angle::from_turns(numerator as u32, denominator as u32).sin_cos();
    const Q30: f32 = 1.0 / (1u32 << 30) as f32;
    (s as f32 * Q30, c as f32 * Q30)
}

/// Greatest common divisor.
const fn gcd(mut a: u16, mut b: u16) -> u16 {
    while b != 0 {
        let r = a % b;
        a = b;
        b = r;
    }
    a
}

/// `x` as `usize`, or `usize::MAX` if it does not fit.
pub(crate) const fn saturate(x: u64) -> usize {
    if x > usize::MAX as u64 {
        usize::MAX
    } else {
        x as usize
    }
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;

    use std::collections::HashMap;
    use std::vec::Vec;

    use super::*;
    use crate::mesh::Mesh;

    /// Owned buffers for one generated mesh.
    pub(crate) struct Buffers {
        pub positions: Vec<Vec3>,
        pub normals: Vec<Normal>,
        pub triangles: Vec<Triangle>,
    }

    impl Buffers {
        pub fn new((vertices, triangles): (usize, usize)) -> Self {
            Self {
                positions: std::vec![Vec3::ZERO; vertices],
                normals: std::vec![Normal::PLUS_Z; vertices],
                triangles: std::vec![[0; 3]; triangles],
            }
        }

        pub fn builder(&mut self) -> MeshBuilder<'_> {
            MeshBuilder::new(&mut self.positions, &mut self.normals, &mut self.triangles)
        }
    }

    pub(crate) fn to_f64(p: Vec3) -> [f64; 3] {
        p.to_bits().map(|c| f64::from(c) / 65536.0)
    }

    pub(crate) fn normal_f64(n: Normal) -> [f64; 3] {
        n.to_i32().map(|c| f64::from(c) / 16384.0)
    }

    fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }

    fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    /// Directed edge counts: `(a, b)` -> how often some triangle runs a -> b.
    pub(crate) fn directed_edges(mesh: &Mesh<'_>) -> HashMap<(u16, u16), u32> {
        let mut edges = HashMap::new();
        for t in mesh.triangles() {
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        edges
    }

    /// Every edge used exactly twice, once in each direction; no triangle
    /// repeats an index; every vertex used.
    pub(crate) fn assert_watertight(mesh: &Mesh<'_>) {
        let edges = directed_edges(mesh);
        for (&(a, b), &count) in &edges {
            assert_eq!(count, 1, "edge {a}->{b} used {count} times");
            assert_eq!(edges.get(&(b, a)), Some(&1), "edge {a}->{b} has no twin");
        }
        assert_no_degenerate_triangles(mesh);
        let mut used = std::vec![false; mesh.vertex_count()];
        for t in mesh.triangles() {
            for &i in t {
                used[usize::from(i)] = true;
            }
        }
        assert!(used.iter().all(|&u| u), "unused vertex");
    }

    pub(crate) fn assert_no_degenerate_triangles(mesh: &Mesh<'_>) {
        for t in mesh.triangles() {
            assert!(
                t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
                "degenerate {t:?}"
            );
        }
    }

    /// Unit normals, and each face normal agrees with its vertex normals:
    /// returns the smallest cosine between a face normal and one of its
    /// vertex normals.
    pub(crate) fn assert_normals_agree_with_winding(mesh: &Mesh<'_>) -> f64 {
        assert!(mesh.normals().iter().all(|n| n.is_unit()));
        let mut worst = f64::INFINITY;
        for t in mesh.triangles() {
            let [a, b, c] = t.map(|i| to_f64(mesh.positions()[usize::from(i)]));
            let face = cross3(sub3(b, a), sub3(c, a));
            let len = dot3(face, face).sqrt();
            assert!(len > 0.0, "zero-area triangle {t:?}");
            for &i in t {
                let n = normal_f64(mesh.normals()[usize::from(i)]);
                let cos = dot3(face, n) / len;
                assert!(
                    cos > 0.0,
                    "triangle {t:?} faces away from the normal of {i}"
                );
                worst = worst.min(cos);
            }
        }
        worst
    }

    /// Checks everything the module promises for a closed shape built by
    /// `build` into a builder that already holds one vertex (so the index
    /// offset is exercised); `outward(p)` is a direction the normal at `p`
    /// must lean towards.
    fn check_closed_shape(
        size: (usize, usize),
        build: impl Fn(&mut MeshBuilder<'_>) -> Result<(), MeshError>,
        outward: impl Fn([f64; 3]) -> [f64; 3],
    ) {
        let mut buffers = Buffers::new((size.0 + 1, size.1));
        let mut builder = buffers.builder();
        builder.push_vertex(Vec3::ZERO, Normal::PLUS_Z).unwrap();
        build(&mut builder).unwrap();
        assert_eq!(
            (builder.vertex_count() - 1, builder.triangle_count()),
            size,
            "counts differ from the _size function"
        );
        let (positions, normals, triangles) = builder.parts_mut();
        // Back to the shape's own numbering (vertex 0 must not be used).
        let shifted: Vec<Triangle> = triangles.iter().map(|t| t.map(|i| i - 1)).collect();
        let mesh = Mesh::new(&positions[1..], &normals[1..], &shifted).unwrap();
        assert_watertight(&mesh);
        assert_normals_agree_with_winding(&mesh);
        for (p, n) in mesh.positions().iter().zip(mesh.normals()) {
            let p = to_f64(*p);
            assert!(dot3(p, p) <= 1.0 + 1e-4, "{p:?} outside the unit ball");
            let out = outward(p);
            let cos = dot3(out, normal_f64(*n)) / dot3(out, out).sqrt();
            assert!(cos > 0.999, "normal at {p:?} is not outward ({cos})");
        }
    }

    fn radial(p: [f64; 3]) -> [f64; 3] {
        p
    }

    /// The direction from the nearest point of the circle of radius `big_r`
    /// in the y = 0 plane: outward for a torus, and for a knot tube when the
    /// point on the curve is known.
    fn from_circle(p: [f64; 3], big_r: f64) -> [f64; 3] {
        let h = (p[0] * p[0] + p[2] * p[2]).sqrt();
        [p[0] - p[0] / h * big_r, p[1], p[2] - p[2] / h * big_r]
    }

    #[test]
    fn uv_spheres() {
        for (slices, stacks) in [(3, 2), (12, 6), (32, 16), (7, 3)] {
            let size = uv_sphere_size(slices, stacks);
            check_closed_shape(size, |b| uv_sphere(b, slices, stacks), radial);
        }
        assert_eq!(uv_sphere_size(12, 6), (62, 120));
    }

    #[test]
    fn uv_sphere_vertices_are_on_the_sphere_and_normals_are_positions() {
        let mut buffers = Buffers::new(uv_sphere_size(12, 6));
        let mut builder = buffers.builder();
        uv_sphere(&mut builder, 12, 6).unwrap();
        let mesh = builder.finish().unwrap();
        assert_eq!(mesh.positions()[0], Vec3::from_bits(0, 1 << 16, 0));
        assert_eq!(mesh.positions()[61], Vec3::from_bits(0, -(1 << 16), 0));
        for (p, n) in mesh.positions().iter().zip(mesh.normals()) {
            let p = to_f64(*p);
            let r = dot3(p, p).sqrt();
            assert!((r - 1.0).abs() < 2e-5, "radius {r}");
            for (pc, nc) in p.iter().zip(normal_f64(*n)) {
                assert!((pc / r - nc).abs() <= 0.5 / 16384.0 + 1e-9);
            }
        }
    }

    #[test]
    fn icospheres() {
        for frequency in [1, 2, 3, 4, 7] {
            let size = icosphere_size(frequency);
            check_closed_shape(size, |b| icosphere(b, frequency), radial);
        }
        assert_eq!(icosphere_size(1), (12, 20));
        assert_eq!(icosphere_size(80), (64_002, 128_000));
    }

    #[test]
    fn icosphere_edges_are_short_and_even() {
        // Frequency 1 is the icosahedron itself: all 30 edges the same length
        // (4 / sqrt(10 + 2 sqrt 5) on the unit sphere).
        let mut buffers = Buffers::new(icosphere_size(1));
        let mut builder = buffers.builder();
        icosphere(&mut builder, 1).unwrap();
        let mesh = builder.finish().unwrap();
        let expected = 4.0 / (10.0 + 2.0 * 5f64.sqrt()).sqrt();
        for t in mesh.triangles() {
            for k in 0..3 {
                let a = to_f64(mesh.positions()[usize::from(t[k])]);
                let b = to_f64(mesh.positions()[usize::from(t[(k + 1) % 3])]);
                let d = sub3(a, b);
                assert!((dot3(d, d).sqrt() - expected).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn tori() {
        for (major, minor, a) in [(3, 3, 0.25f32), (24, 12, 0.3), (48, 16, 0.1), (5, 40, 0.49)] {
            let size = torus_size(major, minor);
            let big_r = 1.0 - f64::from(a);
            check_closed_shape(
                size,
                |b| torus(b, major, minor, a),
                |p| from_circle(p, big_r),
            );
        }
    }

    #[test]
    fn torus_knots() {
        for (p, q, segments, tube, r) in [
            (2, 3, 96, 12, 0.1f32),
            (3, 2, 64, 8, 0.15),
            (3, 5, 200, 10, 0.05),
            (1, 1, 16, 3, 0.25),
            // 8 max(p, q) segments, as the documentation promises.
            (3, 5, 40, 16, 0.25),
            (2, 7, 56, 16, 0.25),
            (7, 3, 56, 16, 0.25),
            (1, 1, 8, 16, 0.25),
        ] {
            let size = torus_knot_size(segments, tube);
            let mut buffers = Buffers::new(size);
            let mut builder = buffers.builder();
            torus_knot(&mut builder, p, q, segments, tube, r).unwrap();
            assert_eq!((builder.vertex_count(), builder.triangle_count()), size);
            let mesh = builder.finish().unwrap();
            assert_watertight(&mesh);
            assert_normals_agree_with_winding(&mesh);
            // Outward: the normal is the direction from the curve point, at
            // distance r from the vertex.
            for (k, ring) in mesh.positions().chunks(usize::from(tube)).enumerate() {
                let centre = KnotFrame::new(p, q, k, usize::from(segments))
                    .point
                    .map(f64::from);
                for (j, v) in ring.iter().enumerate() {
                    let d = sub3(to_f64(*v), centre);
                    let len = dot3(d, d).sqrt();
                    assert!((len - f64::from(r)).abs() < 1e-4);
                    let n = normal_f64(mesh.normals()[k * usize::from(tube) + j]);
                    assert!(dot3(d, n) / len > 0.9999);
                    assert!(dot3(to_f64(*v), to_f64(*v)) <= 1.0 + 1e-4);
                }
            }
        }
    }

    /// The radius of curvature of every coprime `(p, q)` knot up to 60 is at
    /// least 0.25, the largest tube radius, so the tube never folds. With
    /// `t` in radians: `C' = alpha e_phi + beta e_theta` and
    /// `C'' = -2 p q a sin(theta) e_phi + p^2 rho sin(theta) e_theta
    ///        - (p^2 rho cos(theta) + q^2 a) n`, `rho = R + a cos(theta)`.
    #[test]
    fn knots_never_bend_tighter_than_the_largest_tube() {
        let (big_r, a) = (f64::from(KNOT_MAJOR_RADIUS), f64::from(KNOT_MINOR_RADIUS));
        let mut tightest = f64::INFINITY;
        for p in 1..=60u16 {
            for q in (1..=60u16).filter(|&q| gcd(p, q) == 1) {
                let (p, q) = (f64::from(p), f64::from(q));
                // The curvature depends on theta only.
                for k in 0..2000 {
                    let theta = f64::from(k) / 2000.0 * core::f64::consts::TAU;
                    let (st, ct) = theta.sin_cos();
                    let rho = big_r + a * ct;
                    let d1 = [p * rho, q * a, 0.0];
                    let d2 = [
                        -2.0 * p * q * a * st,
                        p * p * rho * st,
                        -(p * p * rho * ct + q * q * a),
                    ];
                    let c = cross3(d1, d2);
                    let radius = dot3(d1, d1).powf(1.5) / dot3(c, c).sqrt();
                    tightest = tightest.min(radius);
                }
            }
        }
        assert!(tightest >= 0.25, "{tightest}");
    }

    /// The fewest segments still give a closed, consistently wound tube.
    #[test]
    fn coarsest_torus_knot_is_closed() {
        let mut buffers = Buffers::new(torus_knot_size(3, 3));
        let mut builder = buffers.builder();
        torus_knot(&mut builder, 1, 1, 3, 3, 0.1).unwrap();
        let mesh = builder.finish().unwrap();
        assert_eq!((mesh.vertex_count(), mesh.triangle_count()), (9, 18));
        assert_watertight(&mesh);
    }

    /// The frame is orthonormal and b is perpendicular to the curve's
    /// tangent, checked against a finite difference of the curve.
    #[test]
    fn knot_frame_is_orthonormal() {
        // 4096 segments: every angle is exact in 1/65536 turns.
        for k in (0..4096).step_by(80) {
            let f = KnotFrame::new(2, 3, k, 4096);
            let g = KnotFrame::new(2, 3, k + 1, 4096);
            let h = KnotFrame::new(2, 3, k + 4095, 4096);
            let tangent = sub3(g.point.map(f64::from), h.point.map(f64::from));
            let (n, b) = (f.n.map(f64::from), f.b.map(f64::from));
            assert!((dot3(n, n) - 1.0).abs() < 1e-6 && (dot3(b, b) - 1.0).abs() < 1e-6);
            assert!(dot3(n, b).abs() < 1e-6);
            let t_len = dot3(tangent, tangent).sqrt();
            assert!(dot3(n, tangent).abs() / t_len < 1e-3);
            assert!(dot3(b, tangent).abs() / t_len < 1e-3);
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        let mut buffers = Buffers::new((10_000, 20_000));
        let mut builder = buffers.builder();
        let invalid = |r: Result<(), MeshError>| matches!(r, Err(MeshError::InvalidShape { .. }));
        assert!(invalid(uv_sphere(&mut builder, 2, 6)));
        assert!(invalid(uv_sphere(&mut builder, 12, 1)));
        assert!(invalid(icosphere(&mut builder, 0)));
        assert!(invalid(torus(&mut builder, 2, 8, 0.25)));
        assert!(invalid(torus(&mut builder, 8, 2, 0.25)));
        for a in [0.0, -0.1, 0.5, 0.7, f32::NAN, f32::INFINITY] {
            assert!(invalid(torus(&mut builder, 8, 8, a)), "{a}");
        }
        assert!(invalid(torus_knot(&mut builder, 0, 3, 64, 8, 0.1)));
        assert!(invalid(torus_knot(&mut builder, 2, 0, 64, 8, 0.1)));
        assert!(invalid(torus_knot(&mut builder, 2, 4, 64, 8, 0.1)));
        assert!(invalid(torus_knot(&mut builder, 2, 3, 2, 8, 0.1)));
        assert!(invalid(torus_knot(&mut builder, 2, 3, 64, 2, 0.1)));
        for r in [0.0, -0.1, 0.26, f32::NAN] {
            assert!(invalid(torus_knot(&mut builder, 2, 3, 64, 8, r)), "{r}");
        }
        builder.finish().unwrap();
    }

    /// A generator with its parameters bound.
    type Generator = dyn Fn(&mut MeshBuilder<'_>) -> Result<(), MeshError>;

    #[test]
    fn small_buffers_are_errors_and_nothing_is_written() {
        let cases: [(&Generator, (usize, usize)); 4] = [
            (&|b| uv_sphere(b, 12, 6), uv_sphere_size(12, 6)),
            (&|b| icosphere(b, 3), icosphere_size(3)),
            (&|b| torus(b, 12, 8, 0.3), torus_size(12, 8)),
            (&|b| torus_knot(b, 2, 3, 64, 8, 0.1), torus_knot_size(64, 8)),
        ];
        for (build, (v, t)) in cases {
            for short in [(v - 1, t), (v, t - 1), (0, 0)] {
                let mut buffers = Buffers::new(short);
                let mut builder = buffers.builder();
                assert!(matches!(
                    build(&mut builder),
                    Err(MeshError::BufferTooSmall { .. })
                ));
                assert_eq!((builder.vertex_count(), builder.triangle_count()), (0, 0));
            }
        }
        // Past the 65,536 vertex limit: reported as such, not as a panic.
        let mut buffers = Buffers::new((0, 0));
        let mut builder = buffers.builder();
        assert_eq!(
            icosphere(&mut builder, 81),
            Err(MeshError::TooManyVertices { count: 65_612 })
        );
        assert!(matches!(
            uv_sphere(&mut builder, u16::MAX, u16::MAX),
            Err(MeshError::TooManyVertices { .. })
        ));
    }

    #[test]
    fn sizes_saturate_instead_of_overflowing() {
        let (v, t) = uv_sphere_size(u16::MAX, u16::MAX);
        assert!(v >= 65_535 * 65_534 && t >= v);
        assert_eq!(uv_sphere_size(0, 0), (2, 0));
        assert_eq!(torus_size(u16::MAX, u16::MAX).0, saturate(65_535 * 65_535));
    }
}
