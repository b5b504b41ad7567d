//! Smooth vertex normals from positions and triangles, and the single
//! precision helpers the setup generators share.
//!
//! For every vertex `v` the normal is
//!
//! ```text
//! N(v) = normalize( sum over triangles t = (a, b, c) that use v of  w(t, v) * n(t) )
//! n(t) = (b - a) x (c - a) / |(b - a) x (c - a)|
//! ```
//!
//! `n(t)` points to the side from which `t` is counter-clockwise (the front),
//! and the weight is, by [`NormalWeighting`]:
//!
//! - [`Area`](NormalWeighting::Area): `w = area(t)`, so each triangle adds
//!   half its unnormalised cross product. Cheap, and big faces dominate.
//! - [`Angle`](NormalWeighting::Angle): `w` is the interior angle of `t` at
//!   `v` (Thurmer and Wuthrich, 1998). The result does not change when a face
//!   around `v` is split into more triangles, so it suits meshes with
//!   irregular triangulations.
//!
//! The cross product is computed exactly in `i64` from the 16.16 coordinates
//! (every edge is below 2^29 in each component, so each product is below
//! 2^58), then scaled by 2^-32 and converted to `f32` (relative error
//! 2^-24). Angles come from [`corner_angle`] (error below 3e-7 rad). The sum
//! is normalised by [`unit_normal`], which rounds each component of the exact
//! unit vector to within 0.5 LSB of Q1.14.
//!
//! Triangles with a repeated index or three collinear corners (a zero cross
//! product) have no normal and are skipped. A vertex whose sum is zero, because
//! no triangle uses it, only skipped triangles use it, or the contributions
//! cancel exactly (a sheet folded back onto itself), gets the documented
//! fallback [`Normal::PLUS_Z`].

use crate::math::float::{round, sqrt};

use crate::math::{Normal, Vec3};
use crate::mesh::{MAX_COORDINATE, MeshBuilder, MeshError, Triangle};

/// How the faces around a vertex are weighted in its normal (see the module
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NormalWeighting {
    /// Each face by its area.
    Area,
    /// Each face by its interior angle at the vertex.
    Angle,
}

/// Computes smooth unit normals for `positions` from `triangles` into
/// `normals[..positions.len()]`, using `accumulator[..positions.len()]` as
/// scratch.
///
/// Everything is checked before anything is written: a buffer shorter than
/// `positions` gives [`MeshError::BufferTooSmall`] (`what` is `"normals"` or
/// `"normal accumulator"`), a coordinate a [`Mesh`](crate::mesh::Mesh)
/// would reject (`|c| >=` [`MAX_COORDINATE`]) gives
/// [`MeshError::PositionOutOfRange`], an index that is not a vertex gives
/// [`MeshError::IndexOutOfRange`]. Never panics.
///
/// ```
/// use glisten::math::{Normal, Vec3};
/// use glisten::setup::normals::{NormalWeighting, vertex_normals};
///
/// const ONE: i32 = 1 << 16;
/// // A unit square in the z = 0 plane, counter-clockwise seen from +z, plus
/// // a vertex no triangle uses.
/// let positions = [
///     Vec3::from_bits(0, 0, 0),
///     Vec3::from_bits(ONE, 0, 0),
///     Vec3::from_bits(ONE, ONE, 0),
///     Vec3::from_bits(0, ONE, 0),
///     Vec3::from_bits(5 * ONE, 0, 0),
/// ];
/// let triangles = [[0, 1, 2], [0, 2, 3]];
/// let mut accumulator = [[0.0; 3]; 5];
/// let mut normals = [Normal::default(); 5];
/// vertex_normals(&positions, &triangles, NormalWeighting::Angle, &mut accumulator, &mut normals)?;
/// assert!(normals.iter().all(|n| *n == Normal::PLUS_Z));
/// # Ok::<(), glisten::mesh::MeshError>(())
/// ```
pub fn vertex_normals(
    positions: &[Vec3],
    triangles: &[Triangle],
    weighting: NormalWeighting,
    accumulator: &mut [[f32; 3]],
    normals: &mut [Normal],
) -> Result<(), MeshError> {
    let n = positions.len();
    if normals.len() < n {
        return Err(MeshError::BufferTooSmall {
            what: "normals",
            needed: n,
            available: normals.len(),
        });
    }
    if accumulator.len() < n {
        return Err(MeshError::BufferTooSmall {
            what: "normal accumulator",
            needed: n,
            available: accumulator.len(),
        });
    }
    // In range, edges are below 2^29 and the i64 cross products cannot
    // overflow.
    let in_range = |p: &Vec3| {
        p.to_bits()
            .iter()
            .all(|c| c.unsigned_abs() < MAX_COORDINATE as u32)
    };
    if let Some(vertex) = positions.iter().position(|p| !in_range(p)) {
        return Err(MeshError::PositionOutOfRange { vertex });
    }
    for (t, triangle) in triangles.iter().enumerate() {
        if let Some(&index) = triangle.iter().find(|&&i| usize::from(i) >= n) {
            return Err(MeshError::IndexOutOfRange { triangle: t, index });
        }
    }
    let accumulator = &mut accumulator[..n];
    accumulator.fill([0.0; 3]);
    for triangle in triangles {
        let [a, b, c] = triangle.map(usize::from);
        if a == b || b == c || a == c {
            continue;
        }
        let corners = [a, b, c].map(|i| positions[i].to_bits());
        let cross = cross_exact(edge(corners[0], corners[1]), edge(corners[0], corners[2]));
        if cross == [0; 3] {
            continue;
        }
        let face = cross.map(scaled);
        match weighting {
            NormalWeighting::Area => {
                for i in [a, b, c] {
                    accumulator[i] = add(accumulator[i], face);
                }
            }
            NormalWeighting::Angle => {
                let sin = length(face);
                let unit = scale(face, 1.0 / sin);
                for k in 0..3 {
                    let e1 = edge(corners[k], corners[(k + 1) % 3]);
                    let e2 = edge(corners[k], corners[(k + 2) % 3]);
                    let cos = scaled(e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2]);
                    let i = [a, b, c][k];
                    accumulator[i] = add(accumulator[i], scale(unit, corner_angle(sin, cos)));
                }
            }
        }
    }
    for (normal, sum) in normals.iter_mut().zip(accumulator.iter()) {
        *normal = unit_normal(*sum).unwrap_or(Normal::PLUS_Z);
    }
    Ok(())
}

/// [`vertex_normals`] for everything written into `builder` so far: replaces
/// the normal of each of its vertices, for a mesh whose positions and
/// triangles are in place (one loaded from a file, say). `accumulator` needs
/// one entry per vertex.
pub fn smooth_builder_normals(
    builder: &mut MeshBuilder<'_>,
    weighting: NormalWeighting,
    accumulator: &mut [[f32; 3]],
) -> Result<(), MeshError> {
    let (positions, normals, triangles) = builder.parts_mut();
    vertex_normals(positions, triangles, weighting, accumulator, normals)
}

/// The unit normal along `d`, rounded to Q1.14 (each component within 0.5 LSB
/// of the exact unit vector along the `f32` input, so it always satisfies
/// [`Normal::is_unit`]); `None` if `d` is zero or not finite.
///
/// `d` is divided by its largest component (in magnitude), scaled to 2^30
/// and normalised exactly by [`Normal::from_direction`], so any magnitude
/// works, from subnormal to `f32::MAX`.
pub fn unit_normal(d: [f32; 3]) -> Option<Normal> {
    if !d.iter().all(|c| c.is_finite()) {
        return None;
    }
    let max = d[0].abs().max(d[1].abs()).max(d[2].abs());
    if max == 0.0 {
        return None;
    }
    // |d[k] / max| <= 1, so the integers are at most 2^30 in magnitude.
    Normal::from_direction(d.map(|c| round(c / max * (1u32 << 30) as f32)))
}

/// The interior angle between two edges from `sin = |e1 x e2|` and
/// `cos = e1 . e2` (any common positive scale), in radians, `[0, pi]`.
///
/// `atan2(sin, cos)`: reduced to an argument `z` with `|z| <= tan(pi/8)`
/// by `atan(y/x) = pi/2 - atan(x/y)` and `atan(t) = pi/4 + atan((t-1)/(t+1))`,
/// then the Taylor series to the `z^15` term (truncation below
/// `tan(pi/8)^17 / 17 < 2e-8`). With `f32` rounding the result is within
/// 3e-7 rad of exact. Zero for two zero edges.
pub fn corner_angle(sin: f32, cos: f32) -> f32 {
    use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    // tan(pi/8) = sqrt(2) - 1.
    const TAN_PI_8: f32 = 0.414_213_57;
    let (y, x) = (sin.abs(), cos.abs());
    if y == 0.0 && x == 0.0 {
        return 0.0;
    }
    let atan_unit = |t: f32| {
        // t in [0, 1]
        let (z, offset) = if t > TAN_PI_8 {
            ((t - 1.0) / (t + 1.0), FRAC_PI_4)
        } else {
            (t, 0.0)
        };
        let z2 = z * z;
        let mut series = 1.0 / 15.0;
        for k in [13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0f32] {
            series = 1.0 / k - z2 * series;
        }
        offset + z * series
    };
    let base = if y <= x {
        atan_unit(y / x)
    } else {
        FRAC_PI_2 - atan_unit(x / y)
    };
    if cos < 0.0 { PI - base } else { base }
}

/// `a + b`.
pub(crate) fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a * s`.
pub(crate) fn scale(a: [f32; 3], s: f32) -> [f32; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a . b`.
pub(crate) fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `|a|`.
pub(crate) fn length(a: [f32; 3]) -> f32 {
    sqrt(dot(a, a))
}

/// `to - from` of two 16.16 positions, exact (each component of a valid
/// position is below 2^28 in magnitude).
fn edge(from: [i32; 3], to: [i32; 3]) -> [i64; 3] {
    core::array::from_fn(|k| i64::from(to[k]) - i64::from(from[k]))
}

/// `a x b`, exact for components below 2^29 in magnitude.
fn cross_exact(a: [i64; 3], b: [i64; 3]) -> [i64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `x * 2^-32` as `f32`: keeps the squares of cross products (below 2^120
/// unscaled) far from the `f32` range limit.
fn scaled(x: i64) -> f32 {
    x as f32 * (1.0 / 4_294_967_296.0)
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;

    const ONE: i32 = 1 << 16;

    fn run(
        positions: &[Vec3],
        triangles: &[Triangle],
        weighting: NormalWeighting,
    ) -> std::vec::Vec<Normal> {
        let mut acc = std::vec![[0.0; 3]; positions.len()];
        let mut normals = std::vec![Normal::default(); positions.len()];
        vertex_normals(positions, triangles, weighting, &mut acc, &mut normals).unwrap();
        normals
    }

    fn as_f64(n: Normal) -> [f64; 3] {
        n.to_i32().map(|c| f64::from(c) / 16384.0)
    }

    #[test]
    fn corner_angle_against_exact_values() {
        let mut worst = 0f64;
        for k in 0..=2000 {
            let a = f64::from(k) / 2000.0 * core::f64::consts::PI;
            for r in [1e-30f64, 1e-3, 1.0, 1e6, 1e30] {
                let got = corner_angle((a.sin() * r) as f32, (a.cos() * r) as f32);
                worst = worst.max((f64::from(got) - a).abs());
            }
        }
        assert!(worst < 3e-7, "worst {worst}");
        assert_eq!(corner_angle(0.0, 0.0), 0.0);
        assert_eq!(corner_angle(0.0, 1.0), 0.0);
        assert_eq!(corner_angle(1.0, 0.0), core::f32::consts::FRAC_PI_2);
        assert_eq!(corner_angle(0.0, -2.0), core::f32::consts::PI);
    }

    #[test]
    fn unit_normal_handles_any_scale() {
        for d in [
            [3.0f32, -4.0, 12.0],
            [1e-40, 0.0, 0.0],
            [f32::MAX, f32::MAX, 0.0],
        ] {
            let n = unit_normal(d).unwrap();
            assert!(n.is_unit(), "{d:?}");
        }
        assert_eq!(
            unit_normal([3.0, -4.0, 12.0]),
            Normal::from_direction([3, -4, 12])
        );
        assert_eq!(unit_normal([0.0; 3]), None);
        assert_eq!(unit_normal([f32::NAN, 1.0, 0.0]), None);
        assert_eq!(unit_normal([f32::INFINITY, 1.0, 0.0]), None);
    }

    /// A regular tetrahedron: every vertex normal is its direction from the
    /// centre, under both weightings.
    #[test]
    fn tetrahedron_normals_point_from_the_centre() {
        let positions = [
            Vec3::from_bits(ONE, ONE, ONE),
            Vec3::from_bits(ONE, -ONE, -ONE),
            Vec3::from_bits(-ONE, ONE, -ONE),
            Vec3::from_bits(-ONE, -ONE, ONE),
        ];
        let triangles = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
        for w in [NormalWeighting::Area, NormalWeighting::Angle] {
            for (n, p) in run(&positions, &triangles, w).into_iter().zip(positions) {
                assert_eq!(Some(n), Normal::from_direction(p.to_bits().map(i64::from)));
            }
        }
    }

    /// Where a vertex joins a big face and a small one, area weighting leans
    /// towards the big face and angle weighting does not care about size.
    #[test]
    fn weightings_differ_as_documented() {
        // Two faces meeting at a right angle along the z axis: a big one in
        // the y = 0 plane, normal +y, and a small one in the x = 0 plane,
        // normal +x.
        let positions = [
            Vec3::from_bits(0, 0, 0),
            Vec3::from_bits(0, 0, ONE),
            Vec3::from_bits(8 * ONE, 0, 0),
            Vec3::from_bits(0, ONE, 0),
        ];
        // [0, 1, 2]: (b - a) x (c - a) = z x 8x = 8y; [0, 3, 1]: y x z = x.
        let triangles = [[0, 1, 2], [0, 3, 1]];
        let area = as_f64(run(&positions, &triangles, NormalWeighting::Area)[0]);
        let angle = as_f64(run(&positions, &triangles, NormalWeighting::Angle)[0]);
        // Area: the cross products add up to x + 8y.
        let r = 65f64.sqrt();
        let expect = [1.0 / r, 8.0 / r, 0.0];
        for k in 0..3 {
            assert!((area[k] - expect[k]).abs() < 1e-3, "{area:?}");
        }
        // Angle: both corners at vertex 0 are right angles -> (x + y) / sqrt 2.
        let h = core::f64::consts::FRAC_1_SQRT_2;
        for (got, want) in angle.iter().zip([h, h, 0.0]) {
            assert!((got - want).abs() < 1e-4, "{angle:?}");
        }
    }

    #[test]
    fn fallback_for_vertices_without_a_usable_triangle() {
        let positions = [
            Vec3::from_bits(0, 0, 0),
            Vec3::from_bits(ONE, 0, 0),
            Vec3::from_bits(2 * ONE, 0, 0), // collinear with 0 and 1
            Vec3::from_bits(0, 0, ONE),     // unreferenced
            Vec3::from_bits(0, ONE, 0),
        ];
        // Vertices 0..3 are used only by degenerate triangles (collinear
        // corners, repeated indices); vertex 3 by none.
        let triangles = [[0, 1, 2], [1, 1, 4], [4, 4, 4]];
        for w in [NormalWeighting::Area, NormalWeighting::Angle] {
            assert!(
                run(&positions, &triangles, w)
                    .iter()
                    .all(|&n| n == Normal::PLUS_Z)
            );
        }
        // Two copies of one triangle facing opposite ways cancel exactly.
        let folded = [[0, 1, 4], [0, 4, 1]];
        for w in [NormalWeighting::Area, NormalWeighting::Angle] {
            assert!(
                run(&positions, &folded, w)
                    .iter()
                    .all(|&n| n == Normal::PLUS_Z)
            );
        }
    }

    #[test]
    fn errors_come_before_any_write() {
        let positions = [Vec3::ZERO; 3];
        let mut acc = [[7.0f32; 3]; 3];
        let mut normals = [Normal::from_bits(1, 2, 3); 3];
        assert_eq!(
            vertex_normals(
                &positions,
                &[[0, 1, 3]],
                NormalWeighting::Area,
                &mut acc,
                &mut normals
            ),
            Err(MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3
            })
        );
        assert_eq!(normals, [Normal::from_bits(1, 2, 3); 3]);
        assert_eq!(acc, [[7.0f32; 3]; 3]);
        let far = [Vec3::ZERO, Vec3::from_bits(0, i32::MIN, 0), Vec3::ZERO];
        assert_eq!(
            vertex_normals(
                &far,
                &[[0, 1, 2]],
                NormalWeighting::Area,
                &mut acc,
                &mut normals
            ),
            Err(MeshError::PositionOutOfRange { vertex: 1 })
        );
        // The largest coordinates a mesh accepts work.
        let m = MAX_COORDINATE - 1;
        let big = [
            Vec3::from_bits(-m, -m, -m),
            Vec3::from_bits(m, -m, m),
            Vec3::from_bits(-m, m, m),
        ];
        for w in [NormalWeighting::Area, NormalWeighting::Angle] {
            vertex_normals(&big, &[[0, 1, 2]], w, &mut acc, &mut normals).unwrap();
            assert!(normals.iter().all(|n| n.is_unit() && n.to_i32()[0] < 0));
        }
        assert_eq!(
            vertex_normals(
                &positions,
                &[],
                NormalWeighting::Area,
                &mut acc[..2],
                &mut normals
            ),
            Err(MeshError::BufferTooSmall {
                what: "normal accumulator",
                needed: 3,
                available: 2
            })
        );
        assert_eq!(
            vertex_normals(
                &positions,
                &[],
                NormalWeighting::Angle,
                &mut acc,
                &mut normals[..1]
            ),
            Err(MeshError::BufferTooSmall {
                what: "normals",
                needed: 3,
                available: 1
            })
        );
    }

    #[test]
    fn builder_normals_replace_the_placeholders() {
        let mut storage = crate::mesh::MeshStorage::<3, 1>::new();
        let mut builder = storage.builder();
        for p in [
            Vec3::from_bits(0, 0, 0),
            Vec3::from_bits(0, 0, ONE),
            Vec3::from_bits(ONE, 0, 0),
        ] {
            builder.push_vertex(p, Normal::PLUS_Z).unwrap();
        }
        builder.push_triangle([0, 1, 2]).unwrap();
        let mut acc = [[0.0; 3]; 3];
        smooth_builder_normals(&mut builder, NormalWeighting::Angle, &mut acc).unwrap();
        let mesh = builder.finish().unwrap();
        assert!(
            mesh.normals()
                .iter()
                .all(|&n| n == Normal::from_bits(0, 16384, 0))
        );
    }
}
