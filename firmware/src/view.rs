//! How each firmware scene is seen, lit and turned: the camera, the lighting,
//! the material and the pose of every frame. Shared, like `crc.rs`, by the
//! firmware and the host test `tests/firmware_crc.rs` (which includes this
//! file), so both set up the same scene with the same code; `scenes.rs`
//! names a scene's [`View`] and its mesh.

use glisten::math::trig::Angle;
use glisten::math::{I16F16, Vec3};
use glisten::setup::{DirectionalLight, Lighting, Material, SetupError, demo};
use glisten::{Camera, Mesh, Pose, Viewport};

/// The camera, lights, material and turntable of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The simulator's demo scene (`glisten::setup::demo`): a 40 degree
    /// camera 3.3 units from the model fitted to the unit sphere, the demo
    /// light and ambient, `Material::PLASTIC`, the turntable tilted 15
    /// degrees.
    Demo,
    /// The scene other renderers were measured on (issue 8): a mesh already
    /// centred on its bounding-box centre and scaled to bounding radius 1
    /// (`scenes.rs` does that), a 60 degree camera at (0, 0, 2.2) looking at
    /// the origin with near 0.5 and far 10, one white light of intensity 1
    /// towards (-1, 1, 1)/sqrt(3), ambient 1, colour (1, 0.6, 0.2) with
    /// ka 0.1, kd 0.7, ks 0.5 and n = 32, and frame `i` turned `i * 9`
    /// degrees about y (a 40-frame turn) without pitch.
    Peer,
}

/// The peer scene's vertical field of view, degrees.
pub const PEER_FOV_Y_DEGREES: f32 = 60.0;
/// The peer scene's camera distance from the origin.
pub const PEER_DISTANCE: f32 = 2.2;
/// The peer scene's near and far clipping distances.
pub const PEER_DEPTH_RANGE: (f32, f32) = (0.5, 10.0);
/// The peer scene's light: towards (-1, 1, 1)/sqrt(3) (the core normalises
/// the direction, so its length does not matter), white, intensity 1.
pub const PEER_LIGHT: DirectionalLight = DirectionalLight::white([-1.0, 1.0, 1.0], 1.0);
/// The peer scene's ambient intensity.
pub const PEER_AMBIENT: [f32; 3] = [1.0; 3];
/// The peer scene's material.
pub const PEER_MATERIAL: Material = Material::new([1.0, 0.6, 0.2], 0.1, 0.7, 0.5, 32);

impl View {
    /// The camera for `viewport`.
    pub fn camera(self, viewport: Viewport) -> Result<Camera, SetupError> {
        match self {
            Self::Demo => demo::camera(viewport, demo::DISTANCE),
            Self::Peer => {
                let (near, far) = PEER_DEPTH_RANGE;
                Camera::perspective(viewport, PEER_FOV_Y_DEGREES, near, far)
            }
        }
    }

    /// The ambient light and the directional lights.
    pub fn lighting(self) -> Lighting {
        match self {
            Self::Demo => demo::lighting(),
            // One light: cannot exceed MAX_LIGHTS.
            Self::Peer => Lighting::new(PEER_AMBIENT)
                .with_light(PEER_LIGHT)
                .unwrap_or_else(|_| Lighting::new(PEER_AMBIENT)),
        }
    }

    /// The material.
    pub fn material(self) -> Material {
        match self {
            Self::Demo => Material::PLASTIC,
            Self::Peer => PEER_MATERIAL,
        }
    }

    /// The pose of frame `frame` of a turntable of `frames` frames per turn.
    pub fn pose(self, mesh: &Mesh<'_>, frame: u32, frames: u32) -> Pose {
        match self {
            Self::Demo => demo::pose(mesh, Angle::ZERO, frame, frames, demo::DISTANCE),
            // The mesh is centred and scaled already: pivot at the origin,
            // scale 1.
            Self::Peer => Pose::turntable(
                Vec3::ZERO,
                I16F16::ONE,
                Angle::from_turns(frame, frames),
                Angle::ZERO,
                I16F16::from_num(PEER_DISTANCE),
            ),
        }
    }
}
