//! The simulator's integration tests, one module per file of `tests/`, in
//! one test binary, `sim`: each file of its own was a binary that compiled
//! and linked the renderer and the simulator's library again. A file's
//! tests are named by its module, so one file's run is a filter:
//! `cargo test -p glisten-sim --test sim golden::`. The helpers they share
//! (running the binary, temporary directories) are in `common`.

mod common;

mod bad_input;
mod cli;
mod convert;
mod files;
mod golden;
mod inputs;
mod scenes;
