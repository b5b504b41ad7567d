//! Support code shared by glisten's cross-crate tests and benchmarks: an
//! in-memory draw target, scene helpers, and an f64 reference renderer.

pub mod image;
pub mod meshes;
pub mod obj;
pub mod reference;
pub mod scene;

/// Path of a mesh in the shared mesh folder beside the project
/// (`../shared/meshes/NAME`), or `None` (with a line on stderr saying the
/// test is skipped) when that folder is absent, as in a user's clone.
pub fn shared_mesh(name: &str) -> Option<std::path::PathBuf> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(name);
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
