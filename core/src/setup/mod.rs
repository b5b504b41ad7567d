//! Everything built once, before the first frame besides the camera and
//! the shading: the built-in meshes (procedural shapes and the Utah teapot),
//! smooth normals for any mesh, and the demo scene. Its code may use floats
//! (`clippy::float_arithmetic` is denied everywhere else in the crate but in
//! the constructors [`Camera::perspective`](crate::Camera::perspective) and
//! [`Shading::new`](crate::Shading::new)); what it produces is fixed point,
//! and the per-frame code never sees a float.
//!
//! Floats here are IEEE single precision, computed with `micromath`'s
//! software routines and the basic operations only (no fused multiply-add),
//! so the same setup gives the same bits on every target.

use core::fmt;

pub mod demo;
pub mod normals;
pub mod shapes;
pub mod teapot;
mod teapot_data;

pub use crate::shade::{
    Budget, DirectionalLight, Light, Lighting, Material, PointLight, SpotLight, Viewer,
};

/// The old home of the materials, lights and budget (now in
/// [`crate::shade`]) and of [`DIRECTION_ERROR`](lighting::DIRECTION_ERROR)
/// (now the rasterizer's); these paths are kept.
pub mod lighting {
    pub use crate::raster::DIRECTION_ERROR;
    pub use crate::shade::{
        Budget, DirectionalLight, Light, Lighting, Material, PointLight, SpotLight, Viewer,
    };
}

/// Why a camera, material or light was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SetupError {
    /// The field of view is not in `[1, 170]` degrees, or makes the focal
    /// constant too large for the viewport.
    FieldOfView,
    /// `near` and `far` are not finite with `2^-8 <= near < far <= 32767`
    /// and `far / near <= 4096`.
    DepthRange,
    /// A material parameter is out of range.
    Material(&'static str),
    /// A light parameter is out of range.
    Light {
        /// Index of the light.
        index: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// More than [`crate::shade::MAX_LIGHTS`] lights.
    TooManyLights,
    /// The error budget or the explicit `q` is not positive and finite.
    Budget,
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::FieldOfView => f.write_str("field of view must be within 1..=170 degrees"),
            Self::DepthRange => f.write_str(
                "near and far must satisfy 1/256 <= near < far <= 32767 and far/near <= 4096",
            ),
            Self::Material(reason) => write!(f, "invalid material: {reason}"),
            Self::Light { index, reason } => write!(f, "invalid light {index}: {reason}"),
            Self::TooManyLights => write!(f, "at most {} lights", crate::shade::MAX_LIGHTS),
            Self::Budget => f.write_str("error budget and q must be positive and finite"),
        }
    }
}

impl core::error::Error for SetupError {}
