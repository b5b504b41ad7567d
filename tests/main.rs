//! The workspace's cross-crate tests, one module per file of `tests/`, in
//! one test binary, `integration`: each file of its own was a binary that
//! compiled glisten's renderer again and linked again, most of a cold
//! `cargo test --workspace`. A file's tests are named by its module, so
//! one file's run is a filter: `cargo test --test integration
//! firmware_crc::`. The test support they share is the package's library,
//! `glisten_tests` (`tests/support/`).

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
