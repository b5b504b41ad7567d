//! What a [`Shading`] is built from: materials, directional lights and
//! ambient light, and how the error budget is spent. Plain floats, checked
//! and quantised by [`Shading::new`].

use heapless::Vec;

use super::MAX_LIGHTS;
#[cfg(doc)]
use super::Shading;
use crate::SetupError;

/// A surface: colour (linear, 0..=1 per channel), ambient, diffuse and
/// specular coefficients, and the Blinn shininess exponent `n` (1..=2048).
/// The specular highlight takes the light's colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Linear RGB colour, each channel in `[0, 1]`.
    pub color: [f32; 3],
    /// Ambient coefficient `ka`.
    pub ka: f32,
    /// Diffuse coefficient `kd`.
    pub kd: f32,
    /// Specular coefficient `ks`.
    pub ks: f32,
    /// Shininess `n`, 1..=2048.
    pub shininess: u16,
}

impl Material {
    /// A material from its parts.
    pub const fn new(color: [f32; 3], ka: f32, kd: f32, ks: f32, shininess: u16) -> Self {
        Self {
            color,
            ka,
            kd,
            ks,
            shininess,
        }
    }

    /// Red plastic with a sharp white highlight: the demo teapot.
    pub const PLASTIC: Self = Self::new([0.85, 0.22, 0.15], 0.12, 0.75, 0.6, 64);
    /// Dull grey clay: a wide, faint highlight.
    pub const CLAY: Self = Self::new([0.6, 0.6, 0.6], 0.15, 0.8, 0.15, 8);
    /// Polished metal-like gold: a tight highlight.
    pub const GOLD: Self = Self::new([0.9, 0.7, 0.25], 0.1, 0.6, 0.9, 512);

    /// The same material with another shininess.
    pub const fn with_shininess(mut self, shininess: u16) -> Self {
        self.shininess = shininess;
        self
    }
}

/// A directional light: the direction *towards* the light in view space
/// (the camera looks down -z, +y is up; any length but zero), and its RGB
/// intensity (1.0 = full scale; up to 16).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    /// Direction towards the light.
    pub direction: [f32; 3],
    /// Intensity per channel.
    pub intensity: [f32; 3],
}

impl DirectionalLight {
    /// A light from its parts.
    pub const fn new(direction: [f32; 3], intensity: [f32; 3]) -> Self {
        Self {
            direction,
            intensity,
        }
    }

    /// A white light of the given intensity.
    pub const fn white(direction: [f32; 3], intensity: f32) -> Self {
        Self::new(direction, [intensity; 3])
    }
}

/// Ambient light plus up to [`MAX_LIGHTS`] directional lights.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// Ambient intensity per channel.
    pub ambient: [f32; 3],
    lights: Vec<DirectionalLight, MAX_LIGHTS>,
}

impl Lighting {
    /// Ambient light only.
    pub const fn new(ambient: [f32; 3]) -> Self {
        Self {
            ambient,
            lights: Vec::new(),
        }
    }

    /// Adds a light; [`SetupError::TooManyLights`] beyond [`MAX_LIGHTS`].
    pub fn with_light(mut self, light: DirectionalLight) -> Result<Self, SetupError> {
        self.lights
            .push(light)
            .map_err(|_| SetupError::TooManyLights)?;
        Ok(self)
    }

    /// The directional lights.
    pub fn lights(&self) -> &[DirectionalLight] {
        &self.lights
    }
}

/// How the error budget of 1 LSB (or another) is spent: on skipped specular
/// terms, and on the Gouraud tier's diffuse approximation.
///
/// Both approximations change a channel's intensity before it is rounded to
/// its code, so when their errors add up to less than 1 LSB the code differs
/// from full per-pixel Blinn shading by at most 1 (see [`crate::shade`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Skip every specular term below this many output LSBs in total (split
    /// evenly between the lights), and shade no triangle Gouraud.
    /// `Lsb(1.0)` keeps the image within 1 LSB per channel of full Blinn
    /// shading.
    Lsb(f32),
    /// `specular` LSBs for the skipped specular terms (as `Lsb`) and
    /// `gouraud` LSBs for the Gouraud tier: a triangle classed Lambert whose
    /// per-pixel Phong diffuse is provably within `gouraud` LSBs of the
    /// intensities interpolated from its vertices is shaded with those.
    /// The default, `Split { specular: 0.5, gouraud: 0.5 }`, keeps the
    /// image within 1 LSB per channel of full Blinn shading.
    Split {
        /// LSBs for the skipped specular terms.
        specular: f32,
        /// LSBs for the Gouraud tier's diffuse approximation.
        gouraud: f32,
    },
    /// The paper's explicit `q`: a term is significant when `c^n >= 2^-q`,
    /// whatever the light and the output. No Gouraud tier.
    ExplicitQ(f32),
}

impl Budget {
    /// The default split: half an LSB for each approximation.
    pub const HALVES: Self = Self::Split {
        specular: 0.5,
        gouraud: 0.5,
    };
}

impl Default for Budget {
    fn default() -> Self {
        Self::HALVES
    }
}
