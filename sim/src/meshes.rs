//! The meshes the simulator renders: the built-in shapes of the core, and OBJ
//! files, through the workspace's one mesh crate, `glisten-mesh`.
//!
//! An OBJ file is loaded with [`glisten_mesh::obj`]'s loader and its
//! simulator fit, [`Fit::SIMULATOR`]: checked, centred on the middle of its
//! bounding box and scaled so the farthest vertex is 1 away, quantised to
//! the core's formats, with one vertex per distinct position and file
//! normal, and angle-weighted smooth normals when the file gives none (the
//! steps are in that module's documentation). The tests and benchmarks load
//! the shared meshes with the same fit, so their figures are of the meshes
//! `--mesh FILE.obj` renders.
//!
//! An OBJ file's materials (its `mtllib` files) come with it as
//! [`MaterialRange`]s; the simulator renders each range as one object of
//! `render_objects`, so a file may use at most [`MAX_MATERIALS`] (the
//! core's `MAX_OBJECTS`) ranges: more is an error, not a silent merge that
//! would render some faces in another face's material.

use std::path::{Path, PathBuf};

use glisten::Mesh;
use glisten_mesh::obj::Fit;
pub use glisten_mesh::obj::{MAX_OBJ_BYTES, MAX_OBJ_COORDINATE, MIN_OBJ_EXTENT};
pub use glisten_mesh::shapes::{BUILT_IN, DEFAULT_RESOLUTIONS, TORUS_MINOR_RADIUS};
pub use glisten_mesh::{Loaded, MaterialRange, OwnedMesh};

/// The most material ranges of a mesh (the faces without a material
/// counting as one): one object each in a frame, `glisten::MAX_OBJECTS`.
pub const MAX_MATERIALS: usize = glisten::MAX_OBJECTS;

use crate::Error;

/// The validated core mesh borrowing `owned`'s data; the error names the
/// mesh.
pub fn core_mesh(owned: &OwnedMesh) -> Result<Mesh<'_>, Error> {
    owned
        .mesh()
        .map_err(|e| Error::input(format!("{}: {e}", owned.name)))
}

/// The mesh `--mesh` names: a built-in one ([`built_in`]), or else an OBJ
/// file.
pub fn load(name_or_path: &str) -> Result<OwnedMesh, Error> {
    load_with_warnings(name_or_path).map(|l| l.mesh)
}

/// The file `--mesh` reads, if it names one.
pub fn input_path(name_or_path: &str) -> Option<PathBuf> {
    (!glisten_mesh::shapes::is_built_in(name_or_path)).then(|| PathBuf::from(name_or_path))
}

/// [`load`], with the loader's warnings.
pub fn load_with_warnings(name_or_path: &str) -> Result<Loaded, Error> {
    if glisten_mesh::shapes::is_built_in(name_or_path) {
        return built_in(name_or_path).map(|mesh| Loaded {
            mesh,
            materials: Vec::new(),
            warnings: Vec::new(),
        });
    }
    let path = Path::new(name_or_path);
    if !path.exists() && path.symlink_metadata().is_err() && path.extension().is_none() {
        return Err(Error::input(format!(
            "unknown mesh '{name_or_path}': expected {} or the path of an OBJ file",
            BUILT_IN.join(", ")
        )));
    }
    load_obj_with_warnings(path)
}

/// A built-in mesh by name, with an optional resolution after a colon
/// (`glisten_mesh::shapes::built_in`): `teapot[:CELLS]` (cells per patch
/// side, 2..=45), `sphere[:SLICESxSTACKS]`, `icosphere[:FREQUENCY]`,
/// `torus[:MAJORxMINOR]` (segments), `grid[:CELLS]` (a flat floor, cells
/// per side); defaults in [`DEFAULT_RESOLUTIONS`].
pub fn built_in(spec: &str) -> Result<OwnedMesh, Error> {
    glisten_mesh::shapes::built_in(spec).map_err(Error::input)
}

/// Loads, fits and quantises an OBJ file with the simulator's fit.
pub fn load_obj(path: &Path) -> Result<OwnedMesh, Error> {
    load_obj_with_warnings(path).map(|l| l.mesh)
}

/// [`load_obj`], with the loader's warnings and the file's materials. More
/// than [`MAX_MATERIALS`] material ranges is an error naming the file.
pub fn load_obj_with_warnings(path: &Path) -> Result<Loaded, Error> {
    let loaded = glisten_mesh::obj::load_obj(path, Fit::SIMULATOR).map_err(Error::input)?;
    check_materials(&loaded.materials)
        .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
    Ok(loaded)
}

/// At most [`MAX_MATERIALS`] material ranges.
pub fn check_materials(materials: &[MaterialRange]) -> Result<(), String> {
    if materials.len() > MAX_MATERIALS {
        let without = materials.iter().any(|m| m.material.is_none());
        return Err(format!(
            "the faces use {} materials{}; at most {MAX_MATERIALS} are rendered in one frame \
             (one object each): give faces of the same look one material",
            materials.len(),
            if without {
                " (counting the faces without one)"
            } else {
                ""
            }
        ));
    }
    Ok(())
}

/// Parses, fits and quantises the text of an OBJ file named `name` with the
/// simulator's fit. The error is one line, without the file name.
pub fn parse_obj(bytes: &[u8], name: String) -> Result<Loaded, String> {
    let loaded = glisten_mesh::obj::parse_obj(bytes, name, Fit::SIMULATOR)?;
    check_materials(&loaded.materials)?;
    Ok(loaded)
}
