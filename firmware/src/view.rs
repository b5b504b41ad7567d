//! How each firmware scene is seen, lit and turned: the camera, the lighting,
//! the material and the pose of every frame. Shared, like `crc.rs`, by the
//! firmware and the host test `tests/firmware_crc.rs` (which includes this
//! file), so both set up the same scene with the same code; `scenes.rs`
//! names a scene's [`View`] and its mesh.

use glisten::math::trig::Angle;
use glisten::math::{I16F16, Rotation, Vec3};
use glisten::setup::{DirectionalLight, Lighting, Material, PointLight, SetupError, demo};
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
    /// The floor scene (issue 9): the mesh (the teapot, as built, 2 units
    /// long) standing on a floor (`scenes.rs` makes the grid, centred on
    /// the origin in the plane y = 0, normals +y) under one point light,
    /// seen from a camera [`FLOOR_EYE`] low over the floor and pitched
    /// [`FLOOR_PITCH_DEGREES`] down, near 0.1, so that the floor under and
    /// behind the camera crosses the near plane. World space has y up, the
    /// teapot's bottom centre at the origin; frame `i` turns the teapot
    /// `i / frames` of a turn about its vertical axis (camera, light and
    /// floor stay). The viewer is at infinity.
    Floor,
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

/// The floor scene's vertical field of view, degrees.
pub const FLOOR_FOV_Y_DEGREES: f32 = 55.0;
/// The floor scene's near and far clipping distances.
pub const FLOOR_DEPTH_RANGE: (f32, f32) = (0.1, 20.0);
/// The floor scene's eye, world space (16.16 bits: (0, 0.5, 2.9)): 0.1
/// in front of the floor's last row of vertices (z = 3), so that the
/// triangles between it and the next (z = 2, 0.9 in front and in view)
/// cross the near plane.
pub const FLOOR_EYE: Vec3 = Vec3::from_bits(0, 32_768, 190_054);
/// How far the floor scene's camera looks down, degrees.
pub const FLOOR_PITCH_DEGREES: i32 = 7;
/// The floor scene's point light, world space (16.16 bits: (1.4, 2.1,
/// 1.0)): above the teapot, to the right and in front of it. Warm white,
/// attenuated `1 / (1 + 0.05 d + 0.08 d^2)` (0.64 of its intensity at the
/// teapot's centre, 2.36 away).
pub const FLOOR_LIGHT_POSITION: Vec3 = Vec3::from_bits(91_750, 137_626, 65_536);
/// The floor scene's light intensity per channel (at distance 0).
pub const FLOOR_LIGHT_INTENSITY: [f32; 3] = [1.5, 1.4, 1.25];
/// The floor scene's light attenuation `[a, b, c]`.
pub const FLOOR_LIGHT_ATTENUATION: [f32; 3] = [1.0, 0.05, 0.08];
/// The floor scene's ambient intensity.
pub const FLOOR_AMBIENT: [f32; 3] = [0.18, 0.18, 0.22];
/// The floor scene's teapot: red plastic.
pub const FLOOR_MATERIAL: Material = Material::new([0.85, 0.22, 0.15], 0.12, 0.75, 0.6, 64);
/// The floor's material: grey-blue, broad dim highlights.
pub const FLOOR_FLOOR_MATERIAL: Material = Material::new([0.55, 0.6, 0.7], 0.2, 0.8, 0.25, 12);

/// The floor scene's camera rotation, world to view: the look down.
fn floor_rotation() -> Rotation {
    Rotation::about_x(Angle::from_degrees(FLOOR_PITCH_DEGREES))
}

/// `rotation * (p - FLOOR_EYE)`, 16.16 bits, rounded: where the world point
/// `p` is in view space.
fn floor_to_view(rotation: Rotation, p: Vec3) -> Vec3 {
    let (p, eye) = (p.to_bits(), FLOOR_EYE.to_bits());
    let d: [i64; 3] = core::array::from_fn(|k| i64::from(p[k]) - i64::from(eye[k]));
    let v: [i32; 3] = core::array::from_fn(|i| {
        let sum: i64 = (0..3).map(|k| i64::from(rotation.0[i][k]) * d[k]).sum();
        ((sum + (1 << 29)) >> 30) as i32
    });
    Vec3::from_bits(v[0], v[1], v[2])
}

/// The floor's pose in the floor scene: the grid as made (world space)
/// seen by the camera.
pub fn floor_pose() -> Pose {
    let rotation = floor_rotation();
    Pose {
        rotation,
        scale: I16F16::ONE,
        pivot: Vec3::ZERO,
        position: floor_to_view(rotation, Vec3::ZERO),
    }
}

impl View {
    /// The camera for `viewport`.
    pub fn camera(self, viewport: Viewport) -> Result<Camera, SetupError> {
        match self {
            Self::Demo => demo::camera(viewport, demo::DISTANCE),
            Self::Peer => {
                let (near, far) = PEER_DEPTH_RANGE;
                Camera::perspective(viewport, PEER_FOV_Y_DEGREES, near, far)
            }
            Self::Floor => {
                let (near, far) = FLOOR_DEPTH_RANGE;
                Camera::perspective(viewport, FLOOR_FOV_Y_DEGREES, near, far)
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
            // The light's view-space position, exactly (16.16 bits below
            // 2^24 are exact in f32).
            Self::Floor => {
                let p = floor_to_view(floor_rotation(), FLOOR_LIGHT_POSITION).to_bits();
                let position = p.map(|c| c as f32 / 65536.0);
                let light =
                    PointLight::new(position, FLOOR_LIGHT_INTENSITY, FLOOR_LIGHT_ATTENUATION);
                Lighting::new(FLOOR_AMBIENT)
                    .with_light(light)
                    .unwrap_or_else(|_| Lighting::new(FLOOR_AMBIENT))
            }
        }
    }

    /// The material.
    pub fn material(self) -> Material {
        match self {
            Self::Demo => Material::PLASTIC,
            Self::Peer => PEER_MATERIAL,
            Self::Floor => FLOOR_MATERIAL,
        }
    }

    /// The pose of the clipping check: frame `frame`'s pose with the mesh's
    /// pivot half its unit radius beyond `camera`'s near plane, so that
    /// the near plane cuts off its front (none of a scene's own frames clips
    /// the mesh; the floor scene's floor is clipped in every frame).
    pub fn clipped_pose(self, mesh: &Mesh<'_>, frame: u32, frames: u32, camera: &Camera) -> Pose {
        let mut pose = self.pose(mesh, frame, frames);
        pose.position.z = -(camera.near() + I16F16::from_num(0.5));
        pose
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
            // Turned about the vertical through its bottom centre, which
            // stands on the world origin.
            Self::Floor => {
                let (low, high) = mesh.bounds();
                let (low, high) = (low.to_bits(), high.to_bits());
                let mid = |k: usize| ((i64::from(low[k]) + i64::from(high[k])) / 2) as i32;
                let rotation = floor_rotation();
                Pose {
                    rotation: rotation
                        .then_after(Rotation::about_y(Angle::from_turns(frame, frames.max(1)))),
                    scale: I16F16::ONE,
                    pivot: Vec3::from_bits(mid(0), low[1], mid(2)),
                    position: floor_to_view(rotation, Vec3::ZERO),
                }
            }
        }
    }
}
