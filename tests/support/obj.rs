//! A test-only OBJ reader: positions and triangles of a Wavefront OBJ file,
//! through `tobj`, with polygons triangulated (as fans) and point and line
//! elements ignored. Normals, texture coordinates and materials are dropped:
//! the tests compare geometry.

use std::path::Path;

/// The triangles of every object in an OBJ file, in one vertex list.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMesh {
    /// Vertex positions, as in the file.
    pub positions: Vec<[f64; 3]>,
    /// Triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads `path`.
pub fn load(path: impl AsRef<Path>) -> Result<ObjMesh, tobj::LoadError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj(path.as_ref(), &options)?;
    let mut mesh = ObjMesh {
        positions: Vec::new(),
        triangles: Vec::new(),
    };
    for model in models {
        let first = u32::try_from(mesh.positions.len()).expect("fewer than 2^32 vertices");
        mesh.positions.extend(
            model
                .mesh
                .positions
                .chunks_exact(3)
                .map(|p| [p[0], p[1], p[2]]),
        );
        mesh.triangles.extend(
            model
                .mesh
                .indices
                .chunks_exact(3)
                .map(|t| [first + t[0], first + t[1], first + t[2]]),
        );
    }
    Ok(mesh)
}

impl ObjMesh {
    /// The axis-aligned bounds `(min, max)` of the positions (infinite for
    /// an empty mesh).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        bounds(&self.positions)
    }

    /// The same mesh moved and scaled by [`normalize`].
    pub fn normalized(&self) -> ObjMesh {
        ObjMesh {
            positions: normalize(&self.positions),
            triangles: self.triangles.clone(),
        }
    }
}

/// The axis-aligned bounds `(min, max)` of `points`.
pub fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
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
pub fn normalize(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let (lo, hi) = bounds(points);
    let centre: [f64; 3] = std::array::from_fn(|k| (lo[k] + hi[k]) / 2.0);
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    points
        .iter()
        .map(|p| std::array::from_fn(|k| (p[k] - centre[k]) / size))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quads_are_triangulated_and_objects_merged() {
        let path = std::env::temp_dir().join(format!("glisten-obj-{}.obj", std::process::id()));
        std::fs::write(
            &path,
            "o a\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n\
             o b\nv 0 0 4\nv 1 0 4\nv 0 1 4\nf 5 6 7\nl 5 6\n",
        )
        .unwrap();
        let mesh = load(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(mesh.positions.len(), 7);
        assert_eq!(mesh.triangles.len(), 3);
        assert_eq!(mesh.triangles[2], [4, 5, 6]);
        assert_eq!(mesh.bounds(), ([0.0; 3], [2.0, 1.0, 4.0]));
        let n = mesh.normalized();
        assert_eq!(n.bounds(), ([-0.25, -0.125, -0.5], [0.25, 0.125, 0.5]));
    }
}
