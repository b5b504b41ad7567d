//! The core's built-in shapes (`glisten::setup::{shapes, teapot}`) as
//! [`OwnedMesh`]es, and the names the simulator's `--mesh` gives them.

use glisten::mesh::{MAX_VERTICES, MeshError};
use glisten::setup::{shapes, teapot};

use crate::OwnedMesh;

/// The names `--mesh` accepts for the built-in meshes.
pub const BUILT_IN: [&str; 4] = ["teapot", "sphere", "icosphere", "torus"];

/// The built-in meshes' resolutions when none is given: the teapot at the
/// core's demo resolution, a 32x16 UV sphere, an icosphere of frequency 8
/// and a 48x24 torus.
pub const DEFAULT_RESOLUTIONS: [&str; 4] = ["6", "32x16", "8", "48x24"];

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
/// `icosphere[:FREQUENCY]`, `torus[:MAJORxMINOR]` (segments); defaults in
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
