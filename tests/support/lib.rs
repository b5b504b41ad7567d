//! Support code shared by glisten's tests and benchmarks (the root
//! package's `tests/` and `benches/`, and `glisten-sim`'s tests): an
//! in-memory draw target, scene helpers, an f64 reference renderer, the
//! meshes they render, and where the shared meshes are.

use std::path::{Path, PathBuf};

pub mod image;
pub mod meshes;
pub mod reference;
pub mod rng;
pub mod scene;

/// The shared mesh folder beside the repository (`../shared/meshes/`: real
/// OBJ files, absent from a user's clone), whether or not it exists.
pub fn shared_meshes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes")
}

/// Path of a mesh in the shared mesh folder ([`shared_meshes_dir`]), or
/// `None` (with a line on stderr saying the test is skipped) when it is
/// absent, as in a user's clone.
pub fn shared_mesh(name: &str) -> Option<PathBuf> {
    let path = shared_meshes_dir().join(name);
    if path.is_file() {
        Some(path)
    } else {
        eprintln!(
            "skipped: {} not found (../shared is absent)",
            path.display()
        );
        None
    }
}

/// The top-level README's code, compiled and run as a doctest of this
/// library (the crate documentation of `glisten` is `core/README.md`, which
/// has its own copy of the example).
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
