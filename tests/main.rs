//! The workspace's cross-crate tests, one module per file of `tests/`, in
//! one test binary, `integration`: each file of its own was a binary that
//! compiled glisten's renderer again and linked again, most of a cold
//! `cargo test --workspace`. A file's tests are named by its module, so
//! one file's run is a filter: `cargo test --test integration
//! firmware_crc::`. The test support they share is the package's library,
//! `glisten_tests` (`tests/support/`).

// The firmware's own files, which `firmware_crc` and `board_crc` render
// with: its checksum target, its scenes and their views (`scenes.rs` names
// `crate::view`). A file is one module of a crate, so they are declared
// here, once.
#[path = "../firmware/src/crc.rs"]
mod crc;
mod scenes {
    include!("../firmware/scenes.rs");
}
#[path = "../firmware/src/view.rs"]
mod view;

mod bad_input;
mod board_crc;
mod classifier;
mod clipping;
mod equivalence;
mod firmware_crc;
mod local_classifier;
mod paper;
mod raster;
mod reference;
mod robustness;
mod teapot;
