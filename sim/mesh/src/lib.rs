#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]

use std::ops::Range;

use glisten::Mesh;
use glisten::math::{Normal, Vec3};
use glisten::mesh::{MAX_VERTICES, MeshBuilder, MeshError, Triangle};
use glisten::setup::Material;

pub mod obj;
pub mod rust;
pub mod shapes;

/// A mesh that owns its data, for meshes built or loaded at run time. The
/// default is empty and unnamed (fill in the fields).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OwnedMesh {
    /// What the mesh is (a built-in name or the file name), for reports.
    pub name: String,
    /// Vertex positions, 16.16.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, Q1.14.
    pub normals: Vec<Normal>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<Triangle>,
}

/// A loaded mesh and the loader's warnings (one line each).
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The mesh.
    pub mesh: OwnedMesh,
    /// The mesh's triangles by material, in contiguous ranges that cover
    /// them all in order (see [`obj`]'s step 3). Empty when no face has a
    /// material of the file's own (no `mtllib`, or no `usemtl` naming one
    /// of its materials): then the whole mesh takes the caller's material,
    /// as every mesh did before materials were read.
    pub materials: Vec<MaterialRange>,
    /// Lines of the file that were ignored, and why.
    pub warnings: Vec<String>,
}

/// A run of a mesh's triangles that share one material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialRange {
    /// The material's name in its MTL file (`newmtl`); empty for the faces
    /// without a material.
    pub name: String,
    /// The material, as [`obj`] maps it from the MTL file; `None` for the
    /// faces without one (before any `usemtl`, or after a `usemtl` naming
    /// no material that was read): they take the caller's default material
    /// (the simulator's is the demo's, [`Material::PLASTIC`], with its
    /// options).
    pub material: Option<Material>,
    /// The triangles, as indices into [`OwnedMesh::triangles`].
    pub triangles: Range<usize>,
}

impl OwnedMesh {
    /// The validated core mesh borrowing this data.
    pub fn mesh(&self) -> Result<Mesh<'_>, MeshError> {
        Mesh::new(&self.positions, &self.normals, &self.triangles)
    }

    /// The validated core mesh of the triangles `triangles` (indices into
    /// [`Self::triangles`], as a [`MaterialRange`] holds them) over all of
    /// this mesh's positions and normals. A range beyond the triangles is
    /// refused as [`MeshError::BufferTooSmall`].
    pub fn sub_mesh(&self, triangles: Range<usize>) -> Result<Mesh<'_>, MeshError> {
        let available = self.triangles.len();
        let needed = triangles.end;
        let part = self
            .triangles
            .get(triangles)
            .ok_or(MeshError::BufferTooSmall {
                what: "triangles",
                needed,
                available,
            })?;
        Mesh::new(&self.positions, &self.normals, part)
    }

    /// The mesh a shape generator of the core writes into buffers of
    /// `(vertices, triangles)` entries (the sizes its `*_size` function
    /// gives), trimmed to what it wrote, named `name`. Sizes beyond the
    /// vertex limit are rejected by the generator before it writes anything,
    /// so no more than `MAX_VERTICES + 1` vertices and `8 * MAX_VERTICES`
    /// triangles are allocated.
    pub fn build(
        name: &str,
        (vertices, triangles): (usize, usize),
        generate: impl FnOnce(&mut MeshBuilder<'_>) -> Result<(), MeshError>,
    ) -> Result<Self, MeshError> {
        let vertices = vertices.min(MAX_VERTICES + 1);
        let triangles = triangles.min(8 * MAX_VERTICES);
        let mut positions = vec![Vec3::ZERO; vertices];
        let mut normals = vec![Normal::PLUS_Z; vertices];
        let mut tris = vec![[0u16; 3]; triangles];
        let mut builder = MeshBuilder::new(&mut positions, &mut normals, &mut tris);
        generate(&mut builder)?;
        let (v, t) = (builder.vertex_count(), builder.triangle_count());
        positions.truncate(v);
        normals.truncate(v);
        tris.truncate(t);
        Ok(Self {
            name: name.to_string(),
            positions,
            normals,
            triangles: tris,
        })
    }
}
