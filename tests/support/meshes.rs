//! The meshes of the tests and benchmarks, from the workspace's one mesh
//! crate, `glisten-mesh`: the built-in shapes at the sizes the tests use, and
//! the OBJ files of `../shared/meshes/` loaded exactly as the simulator
//! loads them (`glisten_mesh::obj::Fit::SIMULATOR`: fitted to the unit
//! sphere, seams welded, angle-weighted normals), so a figure of
//! `teapot.obj` is of the mesh `glisten-sim --mesh teapot.obj` renders.

use glisten::setup::teapot;
pub use glisten_mesh::OwnedMesh;
use glisten_mesh::obj::{self, Fit};

/// A UV sphere of `slices` x `stacks`.
pub fn sphere(slices: u16, stacks: u16) -> OwnedMesh {
    OwnedMesh::uv_sphere(slices, stacks).expect("sphere")
}

/// An icosphere of `frequency`.
pub fn icosphere(frequency: u16) -> OwnedMesh {
    OwnedMesh::icosphere(frequency).expect("icosphere")
}

/// A torus of `major` x `minor` segments (the simulator's tube radius).
pub fn torus(major: u16, minor: u16) -> OwnedMesh {
    OwnedMesh::torus(major, minor).expect("torus")
}

/// The (2, 3) torus knot, 96 segments along it and 12 around a tube of
/// radius 0.1.
pub fn knot() -> OwnedMesh {
    OwnedMesh::torus_knot(2, 3, 96, 12, 0.1).expect("torus knot")
}

/// The Utah teapot at the core's default resolution (the demo's).
pub fn teapot() -> OwnedMesh {
    OwnedMesh::teapot(teapot::DEFAULT_SUBDIVISIONS).expect("teapot")
}

/// An OBJ file of `../shared/meshes/` loaded with the simulator's fit, named
/// by its file name, or `None` when it is absent ([`crate::shared_mesh`]).
pub fn shared_obj(file: &str) -> Option<OwnedMesh> {
    shared_obj_with(file, Fit::SIMULATOR)
}

/// [`shared_obj`] with another fit of the one loader (the firmware's peer
/// scene uses `Fit::PEER`).
pub fn shared_obj_with(file: &str, fit: Fit) -> Option<OwnedMesh> {
    let path = crate::shared_mesh(file)?;
    let loaded = obj::load_obj(&path, fit).unwrap_or_else(|e| panic!("{e}"));
    Some(loaded.mesh)
}
