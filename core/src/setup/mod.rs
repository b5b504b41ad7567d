//! Everything built once, before the first frame: meshes, normals, the camera
//! and the lighting. This is the only module where floats are allowed
//! (`clippy::float_arithmetic` is denied everywhere else in the crate); what
//! it produces is fixed point, and the per-frame code never sees a float.
//!
//! Floats here are IEEE single precision, computed with `micromath`'s
//! software routines and the basic operations only (no fused multiply-add),
//! so the same setup gives the same bits on every target.

pub mod normals;
pub mod shapes;
pub mod teapot;
mod teapot_data;
