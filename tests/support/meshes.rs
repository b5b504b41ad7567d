//! Owned meshes for tests and benchmarks: the built-in shapes, and the OBJ
//! files of `../shared/meshes/` fitted to the unit cube with smooth
//! area-weighted normals.

use glisten::Mesh;
use glisten::math::{Normal, Vec3};
use glisten::mesh::{MeshBuilder, MeshError};
use glisten::setup::{normals, shapes, teapot};

/// A mesh in `Vec`s.
#[derive(Clone, Debug)]
pub struct OwnedMesh {
    /// What the mesh is, for messages.
    pub name: String,
    /// Vertex positions, 16.16.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, Q1.14.
    pub normals: Vec<Normal>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u16; 3]>,
}

impl OwnedMesh {
    /// The core mesh borrowing this data.
    pub fn mesh(&self) -> Mesh<'_> {
        Mesh::new(&self.positions, &self.normals, &self.triangles).expect("valid mesh")
    }

    fn build(
        name: &str,
        (v, t): (usize, usize),
        make: impl FnOnce(&mut MeshBuilder<'_>) -> Result<(), MeshError>,
    ) -> Self {
        let mut positions = vec![Vec3::ZERO; v];
        let mut normals = vec![Normal::PLUS_Z; v];
        let mut triangles = vec![[0u16; 3]; t];
        let (nv, nt) = {
            let mut b = MeshBuilder::new(&mut positions, &mut normals, &mut triangles);
            make(&mut b).expect("shape");
            (b.vertex_count(), b.triangle_count())
        };
        positions.truncate(nv);
        normals.truncate(nv);
        triangles.truncate(nt);
        Self {
            name: name.to_string(),
            positions,
            normals,
            triangles,
        }
    }

    /// A UV sphere.
    pub fn sphere(slices: u16, stacks: u16) -> Self {
        Self::build(
            &format!("sphere {slices}x{stacks}"),
            shapes::uv_sphere_size(slices, stacks),
            |b| shapes::uv_sphere(b, slices, stacks),
        )
    }

    /// An icosphere.
    pub fn icosphere(frequency: u16) -> Self {
        Self::build(
            &format!("icosphere {frequency}"),
            shapes::icosphere_size(frequency),
            |b| shapes::icosphere(b, frequency),
        )
    }

    /// A torus.
    pub fn torus(major: u16, minor: u16) -> Self {
        Self::build(
            &format!("torus {major}x{minor}"),
            shapes::torus_size(major, minor),
            |b| shapes::torus(b, major, minor, 0.3),
        )
    }

    /// The (2, 3) torus knot.
    pub fn knot() -> Self {
        Self::build("torus knot (2,3)", shapes::torus_knot_size(96, 12), |b| {
            shapes::torus_knot(b, 2, 3, 96, 12, 0.1)
        })
    }

    /// The Utah teapot at the default resolution.
    pub fn teapot() -> Self {
        let size = teapot::DEFAULT_SIZE;
        let mut scratch = vec![[0.0f32; 3]; size.0];
        Self::build("teapot", size, |b| {
            teapot::teapot(b, teapot::DEFAULT_SUBDIVISIONS, &mut scratch)
        })
    }

    /// An OBJ file from `../shared/meshes/`, or `None` when it is absent.
    pub fn shared_obj(file: &str) -> Option<Self> {
        let path = crate::shared_mesh(file)?;
        let obj = crate::obj::load(&path).expect("readable OBJ").normalized();
        let positions: Vec<Vec3> = obj
            .positions
            .iter()
            .map(|p| {
                let b = p.map(|c| (c * 2.0 * 65536.0).round() as i32);
                Vec3::from_bits(b[0], b[1], b[2])
            })
            .collect();
        let triangles: Vec<[u16; 3]> = obj
            .triangles
            .iter()
            .map(|t| t.map(|i| u16::try_from(i).expect("fewer than 65536 vertices")))
            .collect();
        let mut acc = vec![[0.0f32; 3]; positions.len()];
        let mut nrm = vec![Normal::PLUS_Z; positions.len()];
        normals::vertex_normals(
            &positions,
            &triangles,
            normals::NormalWeighting::Area,
            &mut acc,
            &mut nrm,
        )
        .expect("normals");
        Some(Self {
            name: file.to_string(),
            positions,
            normals: nrm,
            triangles,
        })
    }
}
