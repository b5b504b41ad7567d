//! Materials and lights, and their precomputation into a fixed-point
//! [`Shading`]: per-channel factors, light directions, and for each light
//! the cut-off of the specular term and the classifier's margin.

use core::marker::PhantomData;

use heapless::Vec;
use micromath::F32Ext;

use super::{SetupError, round, sqrt};
use crate::math::pow::{MAX_SHININESS, pow_q30};
use crate::math::{I16F16, Q30_ONE, normalize_q15};
use crate::shade::{Cutoff, GouraudBound, LightTerms, MAX_LIGHTS, Shading};
use crate::target::OutputColor;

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

/// Bound on how far the renderer's per-pixel direction can be from the
/// exact interpolated direction, as a chord: `2^-9`.
///
/// The interpolated normal `n` (Q15, see `raster`) is a sum of the vertex
/// normals weighted by the scaled edge functions and perspective weights.
/// Its components are off by at most 1 LSB from the final shift, plus, for
/// triangles above 256 pixels^2, up to 1.5 LSB times the angle between the
/// vertex normals from the weights' truncation (at most 2.4 LSB for angles
/// up to 90 degrees); the vertex normals' premultiplication by their
/// perspective weights rounds each by at most 1 LSB of Q14, which moves its
/// direction by at most `2^-13.3`. So `|eps| <= sqrt(3) * 3.4 * 2^-15`. In the
/// triangles the classifier decides (vertex normals at most 90 degrees
/// apart, depth ratio at most 5/4; the frame sends the others to Blinn),
/// `|n| >= 2^-1 * 4/5 * 1/sqrt(3) = 0.23` of full scale: the weights are
/// scaled so `|n| >= 2^14 |m'|`, the perspective weights differ by at most
/// 5/4, and a convex combination `m` of unit vectors at most 90 degrees
/// apart has `|m|^2 >= 1/3`. The direction is then off by a chord of at
/// most `2 |eps| / |n| + 2^-13.3 = 1.65e-3 < 2^-9`; the tests
/// (`specular_missed` in blinn mode, over every test scene) confirm that no
/// significant term falls in a triangle classed Lambert.
pub const DIRECTION_ERROR: f32 = 1.0 / 512.0;

/// The classifier's margin for cut-off `c`: a direction off by a chord `e`
/// changes `n.H` by at most `e sin(gamma) + e^2/2`, and at the pixels that
/// matter (cosine between `c - 2e` and `c`) `sin(gamma) <= sqrt(1 - (c - 2e)^2)`;
/// plus the refined reciprocal square root's `2^-26` and 2 units of rounding.
/// About `e sin(gamma_n)`: the cone widens by `e` = 0.11 degrees at most.
fn margin_q30(c: f32) -> i32 {
    let e = DIRECTION_ERROR;
    let lo = (c - 2.0 * e).max(0.0);
    let sin = sqrt(1.0 - lo * lo);
    let m = e * sin + e * e + 1.0 / 67_108_864.0;
    (round(m * Q30_ONE as f32) + 2) as i32
}

impl<C: OutputColor> Shading<C> {
    /// Precomputes `material` under `lighting` for output format `C`: the
    /// factors in fixed point, the light directions, and each light's cut-off
    /// under `budget` (see [`crate::shade`]).
    ///
    /// The cut-off is found by bisection over the renderer's own
    /// [`pow_q30`]: the smallest Q30 cosine whose term, computed exactly as
    /// the shader does, is significant. `q` of the closed form
    /// `2^(-q/n)` is computed alongside with `micromath` for reference.
    ///
    /// Not inlined: it runs once, and inlined into a firmware's `main` its
    /// float temporaries would stay on the stack for the whole program.
    #[inline(never)]
    pub fn new(
        material: &Material,
        lighting: &Lighting,
        budget: Budget,
    ) -> Result<Self, SetupError> {
        let m = material;
        let unit = |x: f32| x.is_finite() && (0.0..=1.0).contains(&x);
        let coefficient = |x: f32| x.is_finite() && (0.0..=16.0).contains(&x);
        if !m.color.iter().all(|&c| unit(c)) {
            return Err(SetupError::Material("colour channels must be within 0..=1"));
        }
        if !coefficient(m.ka) || !coefficient(m.kd) || !coefficient(m.ks) {
            return Err(SetupError::Material("ka, kd and ks must be within 0..=16"));
        }
        if m.shininess == 0 || m.shininess > MAX_SHININESS {
            return Err(SetupError::Material("shininess must be within 1..=2048"));
        }
        let positive = |e: f32| e.is_finite() && e > 0.0;
        match budget {
            Budget::Lsb(e) | Budget::ExplicitQ(e) if !positive(e) => {
                return Err(SetupError::Budget);
            }
            Budget::Split { specular, gouraud }
                if !(positive(specular) && gouraud.is_finite() && gouraud >= 0.0) =>
            {
                return Err(SetupError::Budget);
            }
            Budget::ExplicitQ(q) if q >= 30.0 => return Err(SetupError::Budget),
            _ => {}
        }
        if !lighting.ambient.iter().all(|&a| coefficient(a)) {
            return Err(SetupError::Material(
                "ambient intensity must be within 0..=16",
            ));
        }
        // Q16 ambient, Q12 per-light factors, each below 16x full scale.
        let q16 = |x: f32| round(x * 65536.0).clamp(0, 16 << 16) as u32;
        let q12 = |x: f32, index: usize| -> Result<u32, SetupError> {
            let v = round(x * 4096.0);
            if v > 0xFFFF {
                return Err(SetupError::Light {
                    index,
                    reason: "intensity times coefficient must stay below 16",
                });
            }
            Ok(v.max(0) as u32)
        };
        let ambient = core::array::from_fn(|ch| q16(lighting.ambient[ch] * m.ka * m.color[ch]));
        let mut shading = Self {
            ambient,
            lights: Vec::new(),
            shininess: m.shininess,
            gouraud: None,
            _color: PhantomData,
        };
        let count = lighting.lights().len();
        for (index, light) in lighting.lights().iter().enumerate() {
            if !light.intensity.iter().all(|&i| coefficient(i)) {
                return Err(SetupError::Light {
                    index,
                    reason: "intensity must be within 0..=16",
                });
            }
            let d = light.direction;
            let scale = d.iter().fold(0f32, |a, &c| a.max(F32Ext::abs(c)));
            if !d.iter().all(|c| c.is_finite()) || scale == 0.0 {
                return Err(SetupError::Light {
                    index,
                    reason: "direction must be finite and non-zero",
                });
            }
            let direction = normalize_q15(d.map(|c| round(c / scale * (1 << 24) as f32))).ok_or(
                SetupError::Light {
                    index,
                    reason: "direction must be finite and non-zero",
                },
            )?;
            let mut diffuse = [0; 3];
            let mut specular = [0; 3];
            for ch in 0..3 {
                diffuse[ch] = q12(light.intensity[ch] * m.kd * m.color[ch], index)?;
                specular[ch] = q12(light.intensity[ch] * m.ks, index)?;
            }
            let mut terms = LightTerms {
                direction,
                diffuse,
                specular,
                cutoff: Cutoff {
                    cos_q30: Cutoff::NEVER,
                    margin_q30: 0,
                    q: I16F16::ZERO,
                },
            };
            terms.cutoff = shading.cutoff(&terms, light, m.ks, count as u32, budget);
            // At most MAX_LIGHTS lights: Lighting's Vec has the same capacity.
            let _ = shading.lights.push(terms);
        }
        if let Budget::Split { gouraud, .. } = budget {
            shading.gouraud = GouraudBound::new::<C>(&shading.lights, gouraud);
        }
        Ok(shading)
    }

    /// The cut-off of one light (`ks` the material's) with `lights` lights
    /// sharing the budget.
    fn cutoff(
        &self,
        terms: &LightTerms,
        light: &DirectionalLight,
        ks: f32,
        lights: u32,
        budget: Budget,
    ) -> Cutoff {
        let n = self.shininess;
        let (q, cos_q30) = match budget {
            Budget::Lsb(e) | Budget::Split { specular: e, .. } => {
                let budget_q16 = (round(e * 65536.0).max(1)) as u32;
                // q = log2(max over channels of Il ks (2^bits - 1), times k / E).
                let scale = (0..3).fold(0f32, |a, ch| {
                    a.max(light.intensity[ch] * ks * C::MAX_CODE[ch] as f32)
                });
                let q = F32Ext::log2((scale * lights as f32 / e).max(1e-30));
                let cos = first_significant(|c| self.is_significant(terms, c, lights, budget_q16));
                (q, cos)
            }
            Budget::ExplicitQ(q) => {
                let threshold = round(exp2(30.0 - q)).max(1) as u32;
                (q, first_significant(|c| pow_q30(c as u32, n) >= threshold))
            }
        };
        let margin = if cos_q30 == Cutoff::NEVER {
            0
        } else {
            margin_q30(cos_q30 as f32 / Q30_ONE as f32)
        };
        Cutoff {
            cos_q30,
            margin_q30: margin,
            q: I16F16::saturating_from_num(q),
        }
    }
}

/// `2^x` for `x` in `[0, 31)`: the integer part exactly, the fraction by its
/// Taylor series `e^(f ln 2)` to the 9th power (relative error below 1e-7).
fn exp2(x: f32) -> f32 {
    let whole = x as u32; // x >= 0: truncation is the floor
    let t = (x - whole as f32) * core::f32::consts::LN_2;
    let (mut term, mut sum) = (1.0f32, 1.0f32);
    for k in 1..10 {
        term = term * t / k as f32;
        sum += term;
    }
    sum * (1u32 << whole.min(30)) as f32
}

/// The smallest Q30 cosine `c` in `0..=2^30` with `significant(c)`, by
/// bisection (`significant` must be monotone, as it is through
/// [`pow_q30`]), or [`Cutoff::NEVER`] if even `c = 1` is not.
fn first_significant(significant: impl Fn(i32) -> bool) -> i32 {
    let (mut lo, mut hi) = (0i32, Q30_ONE as i32);
    if !significant(hi) {
        return Cutoff::NEVER;
    }
    if significant(lo) {
        return lo;
    }
    // Invariant: !significant(lo), significant(hi).
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if significant(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_graphics::pixelcolor::{Rgb565, Rgb888};

    /// The cut-off is exactly the threshold of the shader's own specular
    /// term, for every shininess: the term at the cut-off is significant,
    /// the term one Q30 step below it is not (and by monotonicity nothing
    /// below is). The closed form `2^(-q/n)` agrees to within the
    /// quantisation of the factors.
    fn check_every_shininess<C: OutputColor>(intensity: f32, ks: f32, lights: usize) {
        let mut lighting = Lighting::new([0.1; 3]);
        for _ in 0..lights {
            lighting = lighting
                .with_light(DirectionalLight::white([0.0, 0.3, 1.0], intensity))
                .unwrap();
        }
        for n in 1..=MAX_SHININESS {
            let m = Material::new([0.5; 3], 0.1, 0.5, ks, n);
            let shading = Shading::<C>::new(&m, &lighting, Budget::Lsb(1.0)).unwrap();
            let light = &shading.lights()[0];
            let c = light.cutoff().cos_q30();
            let k = lights as u32;
            assert!(shading.is_significant(light, c, k, 1 << 16), "n={n}");
            assert!(!shading.is_significant(light, c - 1, k, 1 << 16), "n={n}");
            let q = f64::from(light.cutoff().q().to_num::<f32>());
            let closed = 2f64.powf(-q / f64::from(n));
            let exact = f64::from(c) / f64::from(Q30_ONE);
            let ratio = (exact / closed).powi(i32::from(n));
            assert!((ratio - 1.0).abs() < 0.02, "n={n}: c^n off by {ratio}");
        }
    }

    #[test]
    fn cutoff_is_the_threshold_of_the_shader_for_every_shininess() {
        check_every_shininess::<Rgb565>(1.0, 1.0, 1);
        check_every_shininess::<Rgb888>(1.0, 1.0, 1);
        check_every_shininess::<Rgb888>(0.7, 0.6, 3);
        check_every_shininess::<Rgb565>(4.0, 0.9, 2);
    }

    #[test]
    fn q_matches_the_table_of_method_md() {
        let l = Lighting::new([0.0; 3])
            .with_light(DirectionalLight::white([0.0, 0.0, 1.0], 1.0))
            .unwrap();
        let m = Material::new([1.0; 3], 0.0, 1.0, 1.0, 64);
        let q = |s: &Shading<Rgb888>| s.lights()[0].cutoff().q().to_num::<f32>();
        // 8-bit output, full-scale light, ks = 1: q = log2(255) = 7.99.
        let s8 = Shading::<Rgb888>::new(&m, &l, Budget::Lsb(1.0)).unwrap();
        assert!((q(&s8) - 255f32.log2()).abs() < 0.01, "{}", q(&s8));
        // RGB565: the 6-bit green channel decides: log2(63) = 5.98.
        let s6 = Shading::<Rgb565>::new(&m, &l, Budget::Lsb(1.0)).unwrap();
        let q6 = s6.lights()[0].cutoff().q().to_num::<f32>();
        assert!((q6 - 63f32.log2()).abs() < 0.01, "{q6}");
        // The default budget gives the specular half an LSB: one more bit of q.
        let half = Shading::<Rgb888>::new(&m, &l, Budget::default()).unwrap();
        assert!((q(&half) - q(&s8) - 1.0).abs() < 0.01, "{}", q(&half));
        assert!(half.gouraud.is_some() && s8.gouraud.is_none());
        // An explicit q: c^n >= 2^-q.
        let s = Shading::<Rgb888>::new(&m, &l, Budget::ExplicitQ(9.0)).unwrap();
        let c = f64::from(s.lights()[0].cutoff().cos_q30()) / f64::from(Q30_ONE);
        assert!((c.powi(64) - 2f64.powi(-9)).abs() < 1e-6, "{c}");
        // ks = 0: never significant.
        let dull = Material::new([1.0; 3], 0.0, 1.0, 0.0, 64);
        let s = Shading::<Rgb888>::new(&dull, &l, Budget::Lsb(1.0)).unwrap();
        assert_eq!(s.lights()[0].cutoff().cos_q30(), Cutoff::NEVER);
    }

    #[test]
    fn exp2_is_accurate() {
        for i in 0..300 {
            let x = i as f32 * 0.1;
            let exact = 2f64.powf(f64::from(x));
            let got = f64::from(exp2(x));
            assert!((got - exact).abs() / exact < 3e-7, "{x}: {got} vs {exact}");
        }
    }
}
