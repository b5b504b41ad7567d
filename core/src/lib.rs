#![doc = include_str!("../README.md")]
#![no_std]
// The rest of the lint header is the workspace's (`[workspace.lints]`).
#![deny(clippy::float_arithmetic)]

pub mod classify;
mod clip;
pub mod frame;
pub mod math;
pub mod mesh;
mod raster;
#[allow(clippy::float_arithmetic)]
pub mod setup;
pub mod shade;
pub mod stats;
pub mod target;
pub mod transform;

pub use frame::{
    Bins, Frame, MAX_OBJECTS, Object, RenderBuffers, RenderError, RenderOptions, RenderParts,
    RenderStorage, Scene, TierTint,
};
pub use mesh::{Mesh, MeshError};
pub use setup::SetupError;
pub use shade::{Shading, ShadingMode};
pub use stats::Stats;
pub use target::{BandBuffer, BandStorage, OutputColor};
pub use transform::{Camera, Pose, ProjectedVertex, Viewport};
