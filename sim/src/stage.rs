//! The stage from the command line: material, lights, camera and the poses
//! of a turntable. Every default is the shared demo scene of
//! `glisten::setup::demo`, so the simulator renders exactly what the
//! firmware and the benchmarks render.

use glisten::math::trig::Angle;
use glisten::setup::{DirectionalLight, Lighting, Material, demo};
use glisten::{Camera, Mesh, Pose, Viewport};

use crate::Error;
use crate::cli::{MAX_LIGHTS, RenderArgs};

/// Smallest camera distance: the demo camera's near plane is
/// [`demo::CLIP_MARGIN`] in front of the model's centre, and must stay at
/// least 1/256 in front of the camera.
pub const MIN_DISTANCE: f32 = demo::CLIP_MARGIN + 1.0 / 128.0;
/// Largest camera distance (the far plane must stay below 32767).
pub const MAX_DISTANCE: f32 = 30000.0;

/// Everything about a render but the mesh and the colour format.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    /// The material (the demo's [`Material::PLASTIC`] with the overrides).
    pub material: Material,
    /// Ambient and directional lights.
    pub lighting: Lighting,
    /// The viewport.
    pub viewport: Viewport,
    /// Where the turntable starts.
    pub yaw: Angle,
    /// Tilt of the turntable; `None` for the demo's.
    pub pitch: Option<Angle>,
    /// Camera distance from the model's centre.
    pub distance: f32,
    /// Frames over one turn.
    pub frames: u32,
}

impl Stage {
    /// The scene the options describe.
    pub fn from_args(args: &RenderArgs) -> Result<Self, Error> {
        let mut material = Material::PLASTIC;
        if let Some(n) = args.shininess {
            material.shininess = n;
        }
        if let Some(ks) = args.ks {
            material.ks = ks;
        }
        if let Some(kd) = args.kd {
            material.kd = kd;
        }
        if let Some(ka) = args.ka {
            material.ka = ka;
        }
        if let Some(color) = args.color {
            material.color = color;
        }
        if args.light.len() > MAX_LIGHTS {
            return Err(Error::input(format!(
                "{} lights given with --light; at most {MAX_LIGHTS} are supported",
                args.light.len()
            )));
        }
        let intensity = args.light_intensity.unwrap_or(demo::LIGHT.intensity[0]);
        let directions = if args.light.is_empty() {
            vec![demo::LIGHT.direction]
        } else {
            args.light.clone()
        };
        let lighting = if args.light.is_empty() && args.light_intensity.is_none() {
            demo::lighting()
        } else {
            let mut lighting = Lighting::new(demo::AMBIENT);
            for d in directions {
                lighting = lighting
                    .with_light(DirectionalLight::white(d, intensity))
                    .map_err(|e| Error::input(e.to_string()))?;
            }
            lighting
        };
        let (w, h) = args.size;
        let viewport = Viewport::new(w, h)
            .ok_or_else(|| Error::input(format!("--size {w}x{h} is out of range")))?;
        let distance = args.distance.unwrap_or(demo::DISTANCE);
        if !(MIN_DISTANCE..=MAX_DISTANCE).contains(&distance) {
            return Err(Error::input(format!(
                "--distance {distance} is out of range: it must be within {MIN_DISTANCE}..={MAX_DISTANCE} \
                 (the model is fitted to the unit sphere and the near plane is {} in front of it)",
                demo::CLIP_MARGIN
            )));
        }
        Ok(Self {
            material,
            lighting,
            viewport,
            yaw: angle(args.yaw),
            pitch: args.pitch.map(angle),
            distance,
            frames: args.frames,
        })
    }

    /// The camera.
    pub fn camera(&self) -> Result<Camera, Error> {
        demo::camera(self.viewport, self.distance).map_err(|e| Error::input(format!("camera: {e}")))
    }

    /// The pose of turntable frame `frame` (of [`Self::frames`]).
    pub fn pose(&self, mesh: &Mesh<'_>, frame: u32) -> Pose {
        let (yaw, frames, distance) = (self.yaw, self.frames, self.distance);
        match self.pitch {
            None => demo::pose(mesh, yaw, frame, frames, distance),
            Some(pitch) => demo::pose_with_pitch(mesh, yaw, pitch, frame, frames, distance),
        }
    }
}

/// Degrees (any real number) to binary angle units, rounded to nearest, ties
/// away from zero: the same as `Angle::from_degrees` for whole degrees.
pub fn angle(degrees: f64) -> Angle {
    let units = (degrees.rem_euclid(360.0) * 65536.0 / 360.0).round() as i64;
    Angle(units.rem_euclid(65536) as u16)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_degrees_match_the_core() {
        for d in -720..=720 {
            assert_eq!(angle(f64::from(d)), Angle::from_degrees(d), "{d}");
        }
        assert_eq!(angle(0.5), Angle(91));
    }
}
