//! The core's built-in shapes (`glisten::setup::{shapes, teapot}`) as
//! [`OwnedMesh`]es, and the names the simulator's `--mesh` gives them.

use glisten::math::{I16F16, Normal, Q14_ONE, Vec3};
use glisten::mesh::{MAX_VERTICES, MeshError};
use glisten::setup::{shapes, teapot};

use crate::OwnedMesh;

/// The names `--mesh` accepts for the built-in meshes.
pub const BUILT_IN: [&str; 5] = ["teapot", "sphere", "icosphere", "torus", "grid"];

/// The built-in meshes' resolutions when none is given: the teapot at the
/// core's demo resolution, a 32x16 UV sphere, an icosphere of frequency 8,
/// a 48x24 torus and a grid of 8x8 cells.
pub const DEFAULT_RESOLUTIONS: [&str; 5] = ["6", "32x16", "8", "48x24", "8"];

/// The most cells per side of the built-in grid (`(n + 1)^2` vertices must
/// fit the core's 16-bit indices).
pub const MAX_GRID_CELLS: u16 = 255;

/// Tube radius of the built-in torus (the core's torus touches the unit
/// sphere).
pub const TORUS_MINOR_RADIUS: f32 = 0.3;

/// Whether `name_or_path` names a built-in mesh (a name of [`BUILT_IN`],
/// with or without a resolution after a colon).
pub fn is_built_in(name_or_path: &str) -> bool {
    let base = name_or_path
        .split_once(':')
        .map_or(name_or_path, |(b, _)| b);
    BUILT_IN.contains(&base)
}

/// A built-in mesh by name, with an optional resolution after a colon:
/// `teapot[:CELLS]` (cells per patch side, 2..=45), `sphere[:SLICESxSTACKS]`,
/// `icosphere[:FREQUENCY]`, `torus[:MAJORxMINOR]` (segments),
/// `grid[:CELLS]` (cells per side, 1..=[`MAX_GRID_CELLS`]); defaults in
/// [`DEFAULT_RESOLUTIONS`]. The mesh is named `spec`. The error is one line.
pub fn built_in(spec: &str) -> Result<OwnedMesh, String> {
    let (name, res) = spec.split_once(':').unwrap_or((spec, ""));
    let kind = BUILT_IN
        .iter()
        .position(|&n| n == name)
        .ok_or_else(|| format!("unknown built-in mesh '{name}'"))?;
    let res = if res.is_empty() {
        DEFAULT_RESOLUTIONS[kind]
    } else {
        res
    };
    let bad = |expected: &str| format!("bad resolution '{res}' for {name}: expected {expected}");
    let one = |expected: &str| res.parse::<u16>().map_err(|_| bad(expected));
    let two = |expected: &str| -> Result<(u16, u16), String> {
        let (a, b) = res.split_once('x').ok_or_else(|| bad(expected))?;
        match (a.parse(), b.parse()) {
            (Ok(a), Ok(b)) => Ok((a, b)),
            _ => Err(bad(expected)),
        }
    };
    let mesh = match kind {
        0 => OwnedMesh::teapot(one("CELLS, e.g. teapot:6")?),
        1 => {
            let (slices, stacks) = two("SLICESxSTACKS, e.g. sphere:12x6")?;
            OwnedMesh::uv_sphere(slices, stacks)
        }
        2 => OwnedMesh::icosphere(one("FREQUENCY, e.g. icosphere:4")?),
        4 => OwnedMesh::grid(one("CELLS, e.g. grid:8")?),
        _ => {
            let (major, minor) = two("MAJORxMINOR, e.g. torus:48x24")?;
            OwnedMesh::torus(major, minor)
        }
    };
    mesh.map(|mesh| OwnedMesh {
        name: spec.to_string(),
        ..mesh
    })
    .map_err(|e| format!("{spec}: {e}"))
}

impl OwnedMesh {
    /// The Utah teapot (`teapot::teapot`) at `cells` cells per patch side,
    /// named `teapot:CELLS`.
    pub fn teapot(cells: u16) -> Result<Self, MeshError> {
        let size = teapot::teapot_size(cells);
        // The generator checks the size before it uses the scratch; do not
        // allocate for sizes beyond the vertex limit.
        let mut scratch = vec![[0.0f32; 3]; size.0.min(MAX_VERTICES + 1)];
        Self::build(&format!("teapot:{cells}"), size, |b| {
            teapot::teapot(b, cells, &mut scratch)
        })
    }

    /// A UV sphere (`shapes::uv_sphere`), named `sphere:SLICESxSTACKS`.
    pub fn uv_sphere(slices: u16, stacks: u16) -> Result<Self, MeshError> {
        Self::build(
            &format!("sphere:{slices}x{stacks}"),
            shapes::uv_sphere_size(slices, stacks),
            |b| shapes::uv_sphere(b, slices, stacks),
        )
    }

    /// An icosphere (`shapes::icosphere`), named `icosphere:FREQUENCY`.
    pub fn icosphere(frequency: u16) -> Result<Self, MeshError> {
        Self::build(
            &format!("icosphere:{frequency}"),
            shapes::icosphere_size(frequency),
            |b| shapes::icosphere(b, frequency),
        )
    }

    /// A torus (`shapes::torus`) with tube radius [`TORUS_MINOR_RADIUS`],
    /// named `torus:MAJORxMINOR`.
    pub fn torus(major: u16, minor: u16) -> Result<Self, MeshError> {
        Self::build(
            &format!("torus:{major}x{minor}"),
            shapes::torus_size(major, minor),
            |b| shapes::torus(b, major, minor, TORUS_MINOR_RADIUS),
        )
    }

    /// A flat square floor, named `grid:CELLS`: `[-1, 1]` in x and z at
    /// y = 0, facing +y (normals +y, counter-clockwise seen from above), of
    /// `cells` x `cells` square cells of two triangles each:
    /// `(cells + 1)^2` vertices and `2 cells^2` triangles, `cells` in
    /// 1..=[`MAX_GRID_CELLS`]. Its bounding sphere is centred at the origin
    /// with radius sqrt 2, so a scene's `fit` scales it by 1 / sqrt 2.
    pub fn grid(cells: u16) -> Result<Self, MeshError> {
        if !(1..=MAX_GRID_CELLS).contains(&cells) {
            return Err(MeshError::InvalidShape {
                reason: "a grid needs 1 to 255 cells per side",
            });
        }
        let n = usize::from(cells);
        let side = n + 1;
        // Each coordinate is -1 + 2 k / n in 16.16, rounded.
        let at =
            |k: usize| I16F16::from_bits(((2 * k as i64 - n as i64) * 65536 / n as i64) as i32);
        let mut positions = Vec::with_capacity(side * side);
        for j in 0..side {
            for i in 0..side {
                positions.push(Vec3::new(at(i), I16F16::ZERO, at(j)));
            }
        }
        let up = Normal::from_bits(0, Q14_ONE as i16, 0);
        // Vertex (i, j) is at x = at(i), z = at(j); every index fits a u16
        // (at most 256^2 vertices, the last 65535).
        let index = |i: usize, j: usize| (j * side + i) as u16;
        let mut triangles = Vec::with_capacity(2 * n * n);
        for j in 0..n {
            for i in 0..n {
                let (a, b) = (index(i, j), index(i + 1, j));
                let (c, d) = (index(i, j + 1), index(i + 1, j + 1));
                // (x, z) -> (x, z + 1) -> (x + 1, z) turns counter-clockwise
                // seen from +y: (b - a) x (c - a) points up.
                triangles.push([a, c, b]);
                triangles.push([b, c, d]);
            }
        }
        Ok(Self {
            name: format!("grid:{cells}"),
            normals: vec![up; positions.len()],
            positions,
            triangles,
        })
    }

    /// A `(p, q)` torus knot (`shapes::torus_knot`) of `segments` along the
    /// curve and `tube_segments` around a tube of radius `tube_radius`,
    /// named `knot:PxQ`.
    pub fn torus_knot(
        p: u16,
        q: u16,
        segments: u16,
        tube_segments: u16,
        tube_radius: f32,
    ) -> Result<Self, MeshError> {
        Self::build(
            &format!("knot:{p}x{q}"),
            shapes::torus_knot_size(segments, tube_segments),
            |b| shapes::torus_knot(b, p, q, segments, tube_segments, tube_radius),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_a_flat_square_facing_up() {
        for cells in [1u16, 2, 7, 8, MAX_GRID_CELLS] {
            let g = OwnedMesh::grid(cells).unwrap();
            let n = usize::from(cells);
            assert_eq!(g.positions.len(), (n + 1) * (n + 1));
            assert_eq!(g.triangles.len(), 2 * n * n);
            assert_eq!(g.name, format!("grid:{cells}"));
            let mesh = g.mesh().unwrap();
            assert_eq!(mesh.triangle_count(), 2 * n * n);
            let one = I16F16::from_num(1);
            for p in &g.positions {
                assert_eq!(p.y, I16F16::ZERO);
                assert!(p.x.abs() <= one && p.z.abs() <= one);
            }
            assert_eq!(g.positions[0], Vec3::new(-one, I16F16::ZERO, -one));
            assert_eq!(
                *g.positions.last().unwrap(),
                Vec3::new(one, I16F16::ZERO, one)
            );
            // Every triangle faces +y, and they cover the square: 4 units^2.
            let mut area = 0.0;
            for t in &g.triangles {
                let [a, b, c] = t.map(|k| {
                    let p = g.positions[usize::from(k)];
                    [p.x.to_num::<f64>(), p.z.to_num::<f64>()]
                });
                // The y of (b - a) x (c - a), with (x, z) as the plane.
                let up = (b[1] - a[1]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[1] - a[1]);
                assert!(up > 0.0, "grid:{cells}: {t:?} faces down");
                area += up / 2.0;
            }
            assert!((area - 4.0).abs() < 1e-6, "grid:{cells}: area {area}");
            assert!(g.normals.iter().all(|n| n.to_i32() == [0, Q14_ONE, 0]));
        }
    }

    #[test]
    fn the_grid_is_built_in_by_name() {
        assert!(is_built_in("grid") && is_built_in("grid:4"));
        assert_eq!(built_in("grid").unwrap().triangles.len(), 2 * 8 * 8);
        assert_eq!(built_in("grid:3").unwrap().name, "grid:3");
        for bad in ["grid:0", "grid:256", "grid:x"] {
            let e = built_in(bad).unwrap_err();
            assert!(e.contains("grid"), "{bad}: {e}");
        }
    }
}
