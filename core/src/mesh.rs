//! Meshes: positions, unit vertex normals and triangles, borrowed from slices
//! so a mesh can live in flash as `const` or `static` data.
//!
//! [`Mesh::new`] checks everything the renderer relies on once, up front:
//! matching lengths, at most 65,536 vertices (indices are `u16`), every index
//! in range, every normal of unit length (Q1.14, within
//! [`Normal::UNIT_TOLERANCE`]) and every coordinate below
//! [`MAX_COORDINATE`]. After that the per-frame code cannot index out of
//! range or overflow. It is a `const fn`, so a mesh in flash is checked at
//! compile time:
//!
//! ```
//! use glisten::mesh::Mesh;
//! use glisten::math::{Normal, Vec3};
//!
//! const ONE: i32 = 1 << 16;
//! static POSITIONS: [Vec3; 3] = [
//!     Vec3::from_bits(0, 0, 0),
//!     Vec3::from_bits(ONE, 0, 0),
//!     Vec3::from_bits(0, ONE, 0),
//! ];
//! static NORMALS: [Normal; 3] = [Normal::PLUS_Z; 3];
//! static TRIANGLES: [[u16; 3]; 1] = [[0, 1, 2]];
//! const MESH: Mesh<'static> = match Mesh::new(&POSITIONS, &NORMALS, &TRIANGLES) {
//!     Ok(mesh) => mesh,
//!     Err(_) => panic!("invalid mesh"),
//! };
//! assert_eq!(MESH.triangle_count(), 1);
//! ```
//!
//! Generated meshes (the shapes in [`crate::setup::shapes`], a mesh loaded
//! from a file) are written into caller buffers through a [`MeshBuilder`].

use core::fmt;

use crate::math::{I16F16, Normal, Vec3};

/// A triangle: three vertex indices, counter-clockwise when seen from the
/// front (the side its normals point to).
pub type Triangle = [u16; 3];

/// Most vertices a mesh can have: indices are `u16`.
pub const MAX_VERTICES: usize = 1 << 16;

/// Every coordinate must be below this in magnitude (4096 model units, in
/// 16.16 bits), which bounds the products in the vertex transform. Meshes
/// are normally fitted to about one unit.
pub const MAX_COORDINATE: i32 = 4096 << 16;

/// Why a mesh was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum MeshError {
    /// `positions` and `normals` have different lengths.
    LengthMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of normals.
        normals: usize,
    },
    /// More than [`MAX_VERTICES`] vertices.
    TooManyVertices {
        /// Number of vertices given.
        count: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// The offending vertex index.
        index: u16,
    },
    /// A normal is not of unit length (for example a zero normal).
    NonUnitNormal {
        /// Index of the vertex.
        vertex: usize,
    },
    /// A coordinate is at least [`MAX_COORDINATE`] in magnitude.
    PositionOutOfRange {
        /// Index of the vertex.
        vertex: usize,
    },
    /// A caller-provided buffer is too small for what is written into it.
    BufferTooSmall {
        /// What the buffer holds ("vertices", "triangles", ...).
        what: &'static str,
        /// Entries needed.
        needed: usize,
        /// Entries available.
        available: usize,
    },
    /// A shape was asked for with parameters it cannot be built with.
    InvalidShape {
        /// What is wrong.
        reason: &'static str,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::LengthMismatch { positions, normals } => {
                write!(f, "mesh has {positions} positions but {normals} normals")
            }
            Self::TooManyVertices { count } => write!(
                f,
                "mesh has {count} vertices; at most {MAX_VERTICES} are supported (u16 indices)"
            ),
            Self::IndexOutOfRange { triangle, index } => {
                write!(f, "triangle {triangle} refers to missing vertex {index}")
            }
            Self::NonUnitNormal { vertex } => {
                write!(f, "normal of vertex {vertex} is not of unit length")
            }
            Self::PositionOutOfRange { vertex } => write!(
                f,
                "vertex {vertex} has a coordinate beyond +-4096 model units"
            ),
            Self::BufferTooSmall {
                what,
                needed,
                available,
            } => write!(
                f,
                "buffer for {what} too small: {needed} needed, {available} available"
            ),
            Self::InvalidShape { reason } => write!(f, "invalid shape: {reason}"),
        }
    }
}

impl core::error::Error for MeshError {}

/// A validated triangle mesh borrowed from three slices.
#[derive(Clone, Copy, Debug)]
pub struct Mesh<'a> {
    positions: &'a [Vec3],
    normals: &'a [Normal],
    triangles: &'a [Triangle],
    /// Bounding sphere, computed once by [`Mesh::new`].
    centre: Vec3,
    radius: I16F16,
}

impl<'a> Mesh<'a> {
    /// Checks the slices (see the module doc) and wraps them.
    pub const fn new(
        positions: &'a [Vec3],
        normals: &'a [Normal],
        triangles: &'a [Triangle],
    ) -> Result<Self, MeshError> {
        if positions.len() != normals.len() {
            return Err(MeshError::LengthMismatch {
                positions: positions.len(),
                normals: normals.len(),
            });
        }
        if positions.len() > MAX_VERTICES {
            return Err(MeshError::TooManyVertices {
                count: positions.len(),
            });
        }
        let mut v = 0;
        while v < positions.len() {
            if !normals[v].is_unit() {
                return Err(MeshError::NonUnitNormal { vertex: v });
            }
            let [x, y, z] = positions[v].to_bits();
            if !coordinate_ok(x) || !coordinate_ok(y) || !coordinate_ok(z) {
                return Err(MeshError::PositionOutOfRange { vertex: v });
            }
            v += 1;
        }
        let mut t = 0;
        while t < triangles.len() {
            let mut k = 0;
            while k < 3 {
                let index = triangles[t][k];
                if index as usize >= positions.len() {
                    return Err(MeshError::IndexOutOfRange { triangle: t, index });
                }
                k += 1;
            }
            t += 1;
        }
        let (centre, radius) = bounding_sphere(positions);
        Ok(Self {
            positions,
            normals,
            triangles,
            centre,
            radius,
        })
    }

    /// Vertex positions.
    pub const fn positions(&self) -> &'a [Vec3] {
        self.positions
    }

    /// Unit vertex normals, one per position.
    pub const fn normals(&self) -> &'a [Normal] {
        self.normals
    }

    /// Triangles.
    pub const fn triangles(&self) -> &'a [Triangle] {
        self.triangles
    }

    /// Number of vertices.
    pub const fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub const fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The axis-aligned bounds `(min, max)` of the positions; both zero for a
    /// mesh with no vertices.
    pub const fn bounds(&self) -> (Vec3, Vec3) {
        bounds(self.positions)
    }

    /// A sphere around every vertex: the centre of the bounds and the largest
    /// distance from it (rounded up), for fitting a mesh to the view.
    /// Computed once, when the mesh is made.
    pub const fn bounding_sphere(&self) -> (Vec3, I16F16) {
        (self.centre, self.radius)
    }
}

/// See [`Mesh::bounds`].
const fn bounds(positions: &[Vec3]) -> (Vec3, Vec3) {
    if positions.is_empty() {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    let mut lo = [i32::MAX; 3];
    let mut hi = [i32::MIN; 3];
    let mut v = 0;
    while v < positions.len() {
        let c = positions[v].to_bits();
        let mut k = 0;
        while k < 3 {
            if c[k] < lo[k] {
                lo[k] = c[k];
            }
            if c[k] > hi[k] {
                hi[k] = c[k];
            }
            k += 1;
        }
        v += 1;
    }
    (
        Vec3::from_bits(lo[0], lo[1], lo[2]),
        Vec3::from_bits(hi[0], hi[1], hi[2]),
    )
}

/// See [`Mesh::bounding_sphere`]. Coordinates are below 2^28 in magnitude,
/// so the centre's sums fit an `i32` and the squared distances a `u64`.
const fn bounding_sphere(positions: &[Vec3]) -> (Vec3, I16F16) {
    let (lo, hi) = bounds(positions);
    let (lo, hi) = (lo.to_bits(), hi.to_bits());
    let c = [
        lo[0] + (hi[0] - lo[0]) / 2,
        lo[1] + (hi[1] - lo[1]) / 2,
        lo[2] + (hi[2] - lo[2]) / 2,
    ];
    let mut r2: u64 = 0;
    let mut v = 0;
    while v < positions.len() {
        let d = positions[v].to_bits();
        let mut s = 0u64;
        let mut k = 0;
        while k < 3 {
            let e = (d[k] - c[k]) as i64;
            s += (e * e) as u64;
            k += 1;
        }
        if s > r2 {
            r2 = s;
        }
        v += 1;
    }
    let mut r = r2.isqrt();
    if r * r < r2 {
        r += 1;
    }
    let r = if r > i32::MAX as u64 {
        i32::MAX
    } else {
        r as i32
    };
    (Vec3::from_bits(c[0], c[1], c[2]), I16F16::from_bits(r))
}

const fn coordinate_ok(bits: i32) -> bool {
    -MAX_COORDINATE < bits && bits < MAX_COORDINATE
}

/// Writes a mesh into caller-provided buffers, for generated or loaded
/// meshes; [`MeshBuilder::finish`] validates it into a [`Mesh`].
#[derive(Debug)]
pub struct MeshBuilder<'b> {
    positions: &'b mut [Vec3],
    normals: &'b mut [Normal],
    triangles: &'b mut [Triangle],
    vertex_count: usize,
    triangle_count: usize,
}

impl<'b> MeshBuilder<'b> {
    /// A builder writing into these buffers (capacity: the shorter of
    /// `positions` and `normals`, and `triangles`).
    pub fn new(
        positions: &'b mut [Vec3],
        normals: &'b mut [Normal],
        triangles: &'b mut [Triangle],
    ) -> Self {
        Self {
            positions,
            normals,
            triangles,
            vertex_count: 0,
            triangle_count: 0,
        }
    }

    /// Vertices written so far; the index the next vertex will get.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Triangles written so far.
    pub fn triangle_count(&self) -> usize {
        self.triangle_count
    }

    /// Fails with [`MeshError::BufferTooSmall`] unless `vertices` more
    /// vertices and `triangles` more triangles fit, so a shape can check its
    /// whole size before writing anything.
    pub fn reserve(&self, vertices: usize, triangles: usize) -> Result<(), MeshError> {
        let vertex_capacity = self.positions.len().min(self.normals.len());
        let needed = self.vertex_count.saturating_add(vertices);
        if needed > vertex_capacity.min(MAX_VERTICES) {
            return Err(if needed > MAX_VERTICES {
                MeshError::TooManyVertices { count: needed }
            } else {
                MeshError::BufferTooSmall {
                    what: "vertices",
                    needed,
                    available: vertex_capacity,
                }
            });
        }
        let needed = self.triangle_count.saturating_add(triangles);
        if needed > self.triangles.len() {
            return Err(MeshError::BufferTooSmall {
                what: "triangles",
                needed,
                available: self.triangles.len(),
            });
        }
        Ok(())
    }

    /// Appends a vertex and returns its index.
    pub fn push_vertex(&mut self, position: Vec3, normal: Normal) -> Result<u16, MeshError> {
        self.reserve(1, 0)?;
        let index = self.vertex_count;
        self.positions[index] = position;
        self.normals[index] = normal;
        self.vertex_count += 1;
        // reserve() bounds vertex_count by MAX_VERTICES, so index fits a u16.
        Ok(index as u16)
    }

    /// Appends a triangle (indices are checked by [`Self::finish`]).
    pub fn push_triangle(&mut self, triangle: Triangle) -> Result<(), MeshError> {
        self.reserve(0, 1)?;
        self.triangles[self.triangle_count] = triangle;
        self.triangle_count += 1;
        Ok(())
    }

    /// The normal of vertex `index`, if it has been written.
    pub fn normal(&self, index: usize) -> Option<Normal> {
        self.normals[..self.vertex_count].get(index).copied()
    }

    /// The positions, normals and triangles written so far, mutably (for
    /// computing normals after the positions are in place).
    pub fn parts_mut(&mut self) -> (&mut [Vec3], &mut [Normal], &mut [Triangle]) {
        (
            &mut self.positions[..self.vertex_count],
            &mut self.normals[..self.vertex_count],
            &mut self.triangles[..self.triangle_count],
        )
    }

    /// Validates what was written into a [`Mesh`] borrowing the buffers.
    pub fn finish(self) -> Result<Mesh<'b>, MeshError> {
        let positions: &'b [Vec3] = self.positions;
        let normals: &'b [Normal] = self.normals;
        let triangles: &'b [Triangle] = self.triangles;
        Mesh::new(
            &positions[..self.vertex_count],
            &normals[..self.vertex_count],
            &triangles[..self.triangle_count],
        )
    }
}

/// Static storage for a generated mesh of at most `V` vertices and `T`
/// triangles, for targets without a heap: `static`, or on the stack.
#[derive(Debug)]
pub struct MeshStorage<const V: usize, const T: usize> {
    /// Positions.
    pub positions: [Vec3; V],
    /// Normals.
    pub normals: [Normal; V],
    /// Triangles.
    pub triangles: [Triangle; T],
}

impl<const V: usize, const T: usize> MeshStorage<V, T> {
    /// Storage for a builder to fill: zero positions and triangles, and
    /// every normal +Z ([`Normal::PLUS_Z`]).
    pub const fn new() -> Self {
        Self {
            positions: [Vec3::ZERO; V],
            normals: [Normal::PLUS_Z; V],
            triangles: [[0; 3]; T],
        }
    }

    /// A builder writing into this storage.
    pub fn builder(&mut self) -> MeshBuilder<'_> {
        MeshBuilder::new(&mut self.positions, &mut self.normals, &mut self.triangles)
    }
}

impl<const V: usize, const T: usize> Default for MeshStorage<V, T> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: i32 = 1 << 16;
    const P: [Vec3; 3] = [
        Vec3::from_bits(0, 0, 0),
        Vec3::from_bits(ONE, 0, 0),
        Vec3::from_bits(0, ONE, 0),
    ];
    const N: [Normal; 3] = [Normal::PLUS_Z; 3];

    #[test]
    fn rejects_each_kind_of_bad_input() {
        assert_eq!(
            Mesh::new(&P, &N[..2], &[]).unwrap_err(),
            MeshError::LengthMismatch {
                positions: 3,
                normals: 2
            }
        );
        assert_eq!(
            Mesh::new(&P, &N, &[[0, 1, 3]]).unwrap_err(),
            MeshError::IndexOutOfRange {
                triangle: 0,
                index: 3
            }
        );
        let zero = [Normal::PLUS_Z, Normal::from_bits(0, 0, 0), Normal::PLUS_Z];
        assert_eq!(
            Mesh::new(&P, &zero, &[[0, 1, 2]]).unwrap_err(),
            MeshError::NonUnitNormal { vertex: 1 }
        );
        let far = [P[0], P[1], Vec3::from_bits(0, MAX_COORDINATE, 0)];
        assert_eq!(
            Mesh::new(&far, &N, &[[0, 1, 2]]).unwrap_err(),
            MeshError::PositionOutOfRange { vertex: 2 }
        );
        assert!(Mesh::new(&P, &N, &[[0, 1, 2], [2, 2, 2]]).is_ok());
    }

    #[test]
    fn builder_reports_full_buffers() {
        let mut storage = MeshStorage::<3, 1>::new();
        let mut b = storage.builder();
        for p in P {
            b.push_vertex(p, Normal::PLUS_Z).unwrap();
        }
        assert_eq!(
            b.push_vertex(P[0], Normal::PLUS_Z).unwrap_err(),
            MeshError::BufferTooSmall {
                what: "vertices",
                needed: 4,
                available: 3
            }
        );
        b.push_triangle([0, 1, 2]).unwrap();
        assert!(b.push_triangle([0, 1, 2]).is_err());
        let mesh = b.finish().unwrap();
        assert_eq!((mesh.vertex_count(), mesh.triangle_count()), (3, 1));
        let (c, r) = mesh.bounding_sphere();
        assert_eq!(c, Vec3::from_bits(ONE / 2, ONE / 2, 0));
        assert!(r.to_bits() >= 46341 && r.to_bits() <= 46342, "{r}");
    }
}
