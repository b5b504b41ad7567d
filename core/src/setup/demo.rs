//! The built-in demo scene, shared by the simulator, the firmware, the tests
//! and the benchmarks so that they all render the same pixels: one white
//! light from the upper left, front, a soft ambient term, a 40 degree camera
//! 3.3 units from a model fitted to the unit sphere, turning on a turntable
//! tilted 15 degrees towards the camera.

use super::{DirectionalLight, Lighting, SetupError};
use crate::math::I16F16;
use crate::math::trig::Angle;
use crate::mesh::Mesh;
use crate::transform::{Camera, Pose, Viewport};

/// The demo's light: white, full scale, from the upper left, in front.
pub const LIGHT: DirectionalLight = DirectionalLight::white([-0.5, 0.6, 0.8], 1.0);
/// The demo's ambient intensity.
pub const AMBIENT: [f32; 3] = [0.3; 3];
/// Vertical field of view, degrees.
pub const FOV_Y_DEGREES: f32 = 40.0;
/// Camera distance from the model's centre (the model is fitted to radius 1).
pub const DISTANCE: f32 = 3.3;
/// Tilt of the turntable towards the camera, degrees.
pub const PITCH_DEGREES: i32 = 15;

/// Ambient light and [`LIGHT`].
pub fn lighting() -> Lighting {
    // One light: cannot exceed MAX_LIGHTS.
    Lighting::new(AMBIENT)
        .with_light(LIGHT)
        .unwrap_or_else(|_| Lighting::new(AMBIENT))
}

/// How far the demo camera's near and far planes are from the model's
/// centre, in front and behind: just around the unit sphere.
pub const CLIP_MARGIN: f32 = 1.5;

/// The demo camera's near and far planes for a camera `distance` from the
/// model's centre: [`CLIP_MARGIN`] either side of it.
pub const fn clip_planes(distance: f32) -> (f32, f32) {
    (distance - CLIP_MARGIN, distance + CLIP_MARGIN)
}

/// The demo camera for `viewport`, at `distance` ([`DISTANCE`] in the demo)
/// with the [`clip_planes`] just around the unit sphere.
pub fn camera(viewport: Viewport, distance: f32) -> Result<Camera, SetupError> {
    let (near, far) = clip_planes(distance);
    Camera::perspective(viewport, FOV_Y_DEGREES, near, far)
}

/// Frame `frame` of a turntable of `frames` frames over a full turn,
/// starting at `start` yaw, tilted [`PITCH_DEGREES`], for `mesh` fitted to
/// the unit sphere.
pub fn pose(mesh: &Mesh<'_>, start: Angle, frame: u32, frames: u32, distance: f32) -> Pose {
    pose_with_pitch(
        mesh,
        start,
        Angle::from_degrees(PITCH_DEGREES),
        frame,
        frames,
        distance,
    )
}

/// [`pose`] with the turntable tilted `pitch` instead of the demo's.
pub fn pose_with_pitch(
    mesh: &Mesh<'_>,
    start: Angle,
    pitch: Angle,
    frame: u32,
    frames: u32,
    distance: f32,
) -> Pose {
    let yaw = start.wrapping_add(Angle::from_turns(frame, frames.max(1)));
    Pose::fit(mesh, yaw, pitch, I16F16::from_num(distance))
}
