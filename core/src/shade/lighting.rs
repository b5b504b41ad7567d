//! What a [`Shading`] is built from: materials, lights (directional, point
//! and spot) and ambient light, where the viewer is, and how the error
//! budget is spent. Plain floats, checked and quantised by [`Shading::new`].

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

/// A point light: a position in view space (the camera at the origin,
/// looking down -z, +y up; within +-4096 units), its RGB intensity (as for
/// [`DirectionalLight`]) and its attenuation `[a, b, c]`: at distance `d`
/// (view-space units) the intensity is
///
/// ```text
/// Il(d) = intensity / (a + b d + c d^2),   a > 0, b >= 0, c >= 0
/// ```
///
/// so the brightest it gets, at `d = 0`, is `intensity / a` (which must stay
/// within 16, like a directional light's intensity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Where the light is, view space.
    pub position: [f32; 3],
    /// Intensity per channel at `a + b d + c d^2 = 1`.
    pub intensity: [f32; 3],
    /// `[a, b, c]` of `1 / (a + b d + c d^2)`.
    pub attenuation: [f32; 3],
}

impl PointLight {
    /// A light from its parts.
    pub const fn new(position: [f32; 3], intensity: [f32; 3], attenuation: [f32; 3]) -> Self {
        Self {
            position,
            intensity,
            attenuation,
        }
    }

    /// A white light of the given intensity.
    pub const fn white(position: [f32; 3], intensity: f32, attenuation: [f32; 3]) -> Self {
        Self::new(position, [intensity; 3], attenuation)
    }
}

/// A spot light: a [`PointLight`] that shines only within a cone about
/// `direction` (view space, the way the spot points; any length but zero).
/// At angle `theta` from the axis its intensity is the point light's times
///
/// ```text
/// S(theta) = smoothstep(cos outer, cos inner, cos theta)
///          = t^2 (3 - 2 t),  t = clamp((cos theta - cos outer) / (cos inner - cos outer), 0, 1)
/// ```
///
/// full inside `inner`, zero outside `outer` (degrees, `0 <= inner <= outer
/// <= 90`; `inner == outer` is a hard edge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    /// Where the light is, view space.
    pub position: [f32; 3],
    /// Where the spot points, view space.
    pub direction: [f32; 3],
    /// Intensity per channel (see [`PointLight`]).
    pub intensity: [f32; 3],
    /// `[a, b, c]` of `1 / (a + b d + c d^2)`.
    pub attenuation: [f32; 3],
    /// Half-angle of the full-intensity cone, degrees.
    pub inner: f32,
    /// Half-angle beyond which the spot gives nothing, degrees.
    pub outer: f32,
}

impl SpotLight {
    /// A spot of `light`'s position, intensity and attenuation pointing along
    /// `direction`, with cone half-angles `inner` and `outer` (degrees).
    pub const fn new(light: PointLight, direction: [f32; 3], inner: f32, outer: f32) -> Self {
        Self {
            position: light.position,
            direction,
            intensity: light.intensity,
            attenuation: light.attenuation,
            inner,
            outer,
        }
    }

    /// The point light it is a cone of.
    pub const fn point(&self) -> PointLight {
        PointLight::new(self.position, self.intensity, self.attenuation)
    }
}

/// Any light [`Lighting::with_light`] takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// At infinity: one direction for the whole frame.
    Directional(DirectionalLight),
    /// At a point, attenuated with distance.
    Point(PointLight),
    /// At a point, attenuated, within a cone.
    Spot(SpotLight),
}

impl From<DirectionalLight> for Light {
    fn from(l: DirectionalLight) -> Self {
        Self::Directional(l)
    }
}

impl From<PointLight> for Light {
    fn from(l: PointLight) -> Self {
        Self::Point(l)
    }
}

impl From<SpotLight> for Light {
    fn from(l: SpotLight) -> Self {
        Self::Spot(l)
    }
}

/// Where the viewer is, for the specular term's `V`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Viewer {
    /// At infinity along +z (view space): `V` and so each directional
    /// light's `H` are constant over the frame. The default, and the
    /// cheapest.
    #[default]
    Infinite,
    /// At the camera (the view-space origin): `V = normalize(eye - p)` and
    /// `H` vary per pixel.
    Local,
}

/// Ambient light plus up to [`MAX_LIGHTS`] lights, and the viewer.
///
/// The renderer numbers the lights directional ones first, in the order they
/// were added, then the point and spot lights in theirs.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// Ambient intensity per channel.
    pub ambient: [f32; 3],
    lights: Vec<DirectionalLight, MAX_LIGHTS>,
    local: Vec<Light, MAX_LIGHTS>,
    viewer: Viewer,
}

impl Lighting {
    /// Ambient light only, the viewer at infinity.
    pub const fn new(ambient: [f32; 3]) -> Self {
        Self {
            ambient,
            lights: Vec::new(),
            local: Vec::new(),
            viewer: Viewer::Infinite,
        }
    }

    /// Adds a light (a [`DirectionalLight`], [`PointLight`], [`SpotLight`]
    /// or [`Light`]); [`SetupError::TooManyLights`] beyond [`MAX_LIGHTS`]
    /// in all. Its values are checked by [`Shading::new`].
    pub fn with_light(mut self, light: impl Into<Light>) -> Result<Self, SetupError> {
        if self.count() >= MAX_LIGHTS {
            return Err(SetupError::TooManyLights);
        }
        let pushed = match light.into() {
            Light::Directional(d) => self.lights.push(d).is_ok(),
            local => self.local.push(local).is_ok(),
        };
        if !pushed {
            return Err(SetupError::TooManyLights);
        }
        Ok(self)
    }

    /// The same lighting seen by `viewer`.
    pub const fn with_viewer(mut self, viewer: Viewer) -> Self {
        self.viewer = viewer;
        self
    }

    /// The directional lights.
    pub fn lights(&self) -> &[DirectionalLight] {
        &self.lights
    }

    /// The point and spot lights (never [`Light::Directional`]).
    pub fn local_lights(&self) -> &[Light] {
        &self.local
    }

    /// How many lights, of every kind.
    pub fn count(&self) -> usize {
        self.lights.len() + self.local.len()
    }

    /// Where the viewer is.
    pub const fn viewer(&self) -> Viewer {
        self.viewer
    }

    /// Whether some pixel's `L` or `V` varies over the frame: a point or
    /// spot light, or a local viewer.
    pub fn is_local(&self) -> bool {
        !self.local.is_empty() || self.viewer == Viewer::Local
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
