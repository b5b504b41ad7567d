//! Per-pixel shading: the lighting model, the shading modes, and the
//! precomputed per-light terms and cut-offs they use.
//!
//! Per colour channel, with the renormalised interpolated normal `N`, the
//! direction towards light `l` `L`, the viewer at infinity `V` (so for a
//! directional light the half vector `H = (L + V) / |L + V|` is constant per
//! light and frame; point and spot lights and a local viewer make `L`, `V`
//! and `H` vary per pixel and scale `Il` by an attenuation and a spot
//! factor, see [`local`]):
//!
//! ```text
//! I = Ia ka C + sum_l Il ( kd C max(0, N.L) + ks S(N.H) )
//! S(c) = c^n  if c > 0 and N.L > 0,  else 0          (Blinn; Lambert drops it)
//! ```
//!
//! Intensities are Q16 ([`Intensity`], `65536` = full scale) and saturate at
//! full scale; each channel is then rounded to its code,
//! `code = (I (2^bits - 1) + 2^15) >> 16` ([`Intensity::to_code`]). The
//! diffuse and specular factors are Q12 ([`Q12`], up to 16x full scale), so
//! each light's terms are `(max(0, cos)_q16 * factor_q12) >> 12`
//! ([`Intensity::scale`]). The light, half and viewer vectors are Q15
//! [`Direction`]s; their dot products with the interpolated normal (Q15)
//! are Q30 cosines ([`Direction::dot_q15`]).
//!
//! # The error budget and the cut-off
//!
//! A specular term `t` (Q16) moves a channel's code by at most 1 when
//! `t (2^bits - 1) < 2^16`, whatever the rest of the sum. With `k` lights the
//! budget of 1 LSB is split evenly, so a light's term is *significant* when
//! `t (2^bits - 1) k >= 2^16 E` on some channel (`E` = 1 LSB by default).
//! Because [`pow_q30`] is monotone, the terms below the budget are exactly
//! those whose computed cosine is below a cut-off: [`Cutoff::cos_q30`], the
//! smallest Q30 cosine whose term, computed exactly as the shader computes
//! it, is significant. It is found once per material and light by bisection
//! over [`pow_q30`] itself ([`Shading::new`], [`Cutoff`]), so skipping
//! every term below it changes no channel by more than 1 LSB in total. The
//! closed form `2^(-q/n)`, `q = log2(Il ks (2^bits - 1) k / E)`, is kept
//! alongside for reference ([`Cutoff::q`]).
//!
//! # Modes
//!
//! See [`ShadingMode`]. All modes compute the diffuse term identically (with
//! the coarse reciprocal square root, relative error below 2^-14) and, where
//! they evaluate the specular term, compute it identically (refined, below
//! 2^-26), so two modes differ only by the specular terms one skips.

use core::marker::PhantomData;

use heapless::Vec;
use micromath::F32Ext;

use crate::SetupError;
use crate::classify::HighlightCone;
use crate::math::float::round;
use crate::math::pow::{MAX_SHININESS, pow_q30};
use crate::math::rsqrt::InvLength;
use crate::math::wide::mul_u32;
use crate::math::{Direction, I16F16, Intensity, Normal, PixelNormal, Q12};
use crate::target::OutputColor;
use crate::transform::Pose;

mod cutoff;
mod lighting;
pub mod local;

pub use cutoff::{COS_NEVER, COS_ONE, Cutoff};
pub use lighting::{
    Budget, DirectionalLight, Light, Lighting, Material, PointLight, SpotLight, Viewer,
};
pub use local::{LEVELS, LocalClass, classify_local};
use local::{LocalFrame, LocalTerms};

/// Most lights (of every kind) a [`Shading`] can have.
pub const MAX_LIGHTS: usize = 4;

/// Which specular test the renderer runs; see the crate documentation for
/// what each costs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ShadingMode {
    /// Specular on every pixel, for every light: the reference.
    Blinn,
    /// Never specular: the cost floor.
    Lambert,
    /// Per-pixel early-out only: the specular is evaluated where the pixel's
    /// cosine reaches the cut-off (`N.H > 0` and `(N.H)^2 >= c^2 N.N` in
    /// sqrt-free form; here, with the renormalisation already paid for by the
    /// diffuse term, one multiply against `c`).
    Cutoff,
    /// The exact per-triangle, per-light classification of
    /// [`crate::classify`], with the per-pixel early-out inside triangles
    /// classed Blinn.
    #[default]
    Adaptive,
    /// The seed paper's edges-only test ([`crate::classify::Test::EdgesOnly`]),
    /// kept to show what it misses; early-out inside as in `Adaptive`.
    Paper,
}

impl ShadingMode {
    /// All modes, in the order the tables list them.
    pub const ALL: [Self; 5] = [
        Self::Blinn,
        Self::Lambert,
        Self::Cutoff,
        Self::Adaptive,
        Self::Paper,
    ];

    /// The lower-case name (`"blinn"`, `"lambert"`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Blinn => "blinn",
            Self::Lambert => "lambert",
            Self::Cutoff => "cutoff",
            Self::Adaptive => "adaptive",
            Self::Paper => "paper",
        }
    }

    /// The mode with this lower-case name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// One directional light's precomputed terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LightTerms {
    /// Direction towards the light, view space.
    pub(crate) direction: Direction,
    /// `Il kd C` per channel.
    pub(crate) diffuse: [Q12; 3],
    /// `Il ks` per channel.
    pub(crate) specular: [Q12; 3],
    /// The cut-off.
    pub(crate) cutoff: Cutoff,
}

impl LightTerms {
    /// The cut-off of this light.
    pub const fn cutoff(&self) -> &Cutoff {
        &self.cutoff
    }

    /// Direction towards the light (view space).
    pub const fn direction(&self) -> Direction {
        self.direction
    }
}

/// A material lit by up to [`MAX_LIGHTS`] lights, precomputed in
/// fixed point for output colour format `C`: built once by [`Shading::new`],
/// used every frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Shading<C> {
    /// `Ia ka C` per channel.
    pub(crate) ambient: [Intensity; 3],
    pub(crate) lights: Vec<LightTerms, MAX_LIGHTS>,
    /// Shininess `n`, 1..=2048.
    pub(crate) shininess: u16,
    /// The Gouraud tier's test, when the budget has a share for it.
    pub(crate) gouraud: Option<GouraudBound>,
    /// The point and spot lights' own terms (their `lights` entries hold
    /// the factors and the full-intensity cut-off).
    pub(crate) local: Vec<LocalTerms, MAX_LIGHTS>,
    /// Where the viewer is.
    pub(crate) viewer: Viewer,
    /// The classifier's margin for any cut-off (the largest), for the cones
    /// of local lighting.
    pub(crate) local_margin: i32,
    pub(crate) _color: PhantomData<C>,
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
    #[allow(clippy::float_arithmetic)] // set-up, once per material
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
        let q16 = |x: f32| Intensity::from_bits(round(x * 65536.0).clamp(0, 16 << 16) as u32);
        let q12 = |x: f32, index: usize| -> Result<Q12, SetupError> {
            let v = round(x * 4096.0);
            if v > 0xFFFF {
                return Err(SetupError::Light {
                    index,
                    reason: "intensity times coefficient must stay below 16",
                });
            }
            Ok(Q12::from_checked_bits(v.max(0) as u32))
        };
        let ambient = core::array::from_fn(|ch| q16(lighting.ambient[ch] * m.ka * m.color[ch]));
        let mut shading = Self {
            ambient,
            lights: Vec::new(),
            shininess: m.shininess,
            gouraud: None,
            local: Vec::new(),
            viewer: lighting.viewer(),
            local_margin: cutoff::margin_q30(0.0),
            _color: PhantomData,
        };
        let count = lighting.count();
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
            let direction = Direction::normalize(d.map(|c| round(c / scale * (1 << 24) as f32)))
                .ok_or(SetupError::Light {
                    index,
                    reason: "direction must be finite and non-zero",
                })?;
            let mut diffuse = [Q12::ZERO; 3];
            let mut specular = [Q12::ZERO; 3];
            for ch in 0..3 {
                diffuse[ch] = q12(light.intensity[ch] * m.kd * m.color[ch], index)?;
                specular[ch] = q12(light.intensity[ch] * m.ks, index)?;
            }
            let mut terms = LightTerms {
                direction,
                diffuse,
                specular,
                cutoff: Cutoff {
                    cos_q30: COS_NEVER,
                    margin_q30: 0,
                    q: I16F16::ZERO,
                },
            };
            terms.cutoff = Cutoff::new(&shading, &terms, light, m.ks, count as u32, budget);
            // At most MAX_LIGHTS lights: Lighting's Vec has the same capacity.
            let _ = shading.lights.push(terms);
        }
        let first = lighting.lights().len();
        for (k, light) in lighting.local_lights().iter().enumerate() {
            let (terms, local) =
                LocalTerms::new(&shading, light, first + k, count as u32, budget, m, &q12)?;
            let _ = shading.lights.push(terms);
            let _ = shading.local.push(local);
        }
        // The Gouraud tier's bound assumes each light's L is constant over
        // a triangle: not under a point or spot light.
        if let (Budget::Split { gouraud, .. }, true) = (budget, shading.local.is_empty()) {
            shading.gouraud = GouraudBound::new::<C>(&shading.lights, gouraud);
        }
        Ok(shading)
    }

    /// The precomputed lights.
    pub fn lights(&self) -> &[LightTerms] {
        &self.lights
    }

    /// The shininess exponent.
    pub const fn shininess(&self) -> u16 {
        self.shininess
    }

    /// The specular term of `light` at a computed cosine, per channel,
    /// exactly as the shader computes it (`N.L > 0` assumed).
    pub fn specular_term(&self, light: &LightTerms, cos_q30: i32) -> [Intensity; 3] {
        let p = Intensity::from_bits(pow_q30(cos_q30.max(0) as u32, self.shininess) >> 14);
        light.specular.map(|k| p.scale(k))
    }

    /// Whether the term of `light` at this cosine, scaled by `s` (Q16, at
    /// most 1: a point or spot light's attenuation), is significant with `k`
    /// lights sharing a budget of `budget_q16 / 2^16` LSB: as
    /// [`Self::is_significant`], with the power scaled as the shader scales
    /// it, `(p s) >> 16`.
    pub fn is_significant_scaled(
        &self,
        light: &LightTerms,
        cos_q30: i32,
        k: u32,
        budget_q16: u32,
        s: u32,
    ) -> bool {
        let p = pow_q30(cos_q30.max(0) as u32, self.shininess) >> 14;
        let p = Intensity::from_bits(((u64::from(p) * u64::from(s.min(1 << 16))) >> 16) as u32);
        exceeds_budget::<C>(light.specular.map(|f| p.scale(f)), k, budget_q16)
    }

    /// The point and spot lights' own terms.
    pub(crate) fn local_terms(&self) -> &[LocalTerms] {
        &self.local
    }

    /// Where the viewer is.
    pub const fn viewer(&self) -> Viewer {
        self.viewer
    }

    /// Whether a point or spot light or a local viewer makes `L` or `V` vary
    /// per pixel.
    pub fn is_local(&self) -> bool {
        !self.local.is_empty() || self.viewer == Viewer::Local
    }

    /// The cut-off (Q30, rounded down to a multiple of `2^-16`) of light
    /// `index` (a point or spot light) at intensity level `j` (its terms
    /// times `2^-j`, `j < LEVELS`); `None` for a directional light.
    pub fn level_cutoff(&self, index: usize, j: usize) -> Option<i32> {
        let t = self.local.iter().find(|t| usize::from(t.index) == index)?;
        t.levels.get(j).copied().map(local::level_cut)
    }

    /// Whether a term of `light` at this cosine is significant with `k`
    /// lights sharing a budget of `budget_q16 / 2^16` LSB (see the module
    /// doc). This is the predicate the cut-off is the threshold of.
    pub fn is_significant(
        &self,
        light: &LightTerms,
        cos_q30: i32,
        k: u32,
        budget_q16: u32,
    ) -> bool {
        exceeds_budget::<C>(self.specular_term(light, cos_q30), k, budget_q16)
    }
}

/// Whether a specular term, in some channel, is `budget_q16 / 2^16` LSB of
/// colour format `C` or more when `k` lights share that budget: `term
/// (2^bits - 1) k >= budget` (Q16 on both sides). The significance test of
/// [`Shading::is_significant`] and [`Shading::is_significant_scaled`].
fn exceeds_budget<C: OutputColor>(term: [Intensity; 3], k: u32, budget_q16: u32) -> bool {
    (0..3).any(|ch| {
        u64::from(term[ch].to_bits()) * u64::from(C::MAX_CODE[ch]) * u64::from(k)
            >= u64::from(budget_q16)
    })
}

/// The Gouraud tier's per-material test: whether the intensities
/// interpolated from a triangle's vertices are within the budget's Gouraud
/// share of its per-pixel Phong diffuse.
///
/// # The bound
///
/// Take a triangle classed Lambert for every light, with vertex normals
/// `N_k` (Q1.14: unit to within `2^-12`), perspective-correct barycentric
/// weights `b'_k` and screen-space ones `b_k`. Per-pixel Phong shades the
/// direction of `m = sum_k b'_k N_k`; Gouraud interpolates the vertex
/// intensities `I_k` with `b_k`. Per channel, in output LSBs, with
/// `A = sum_l Il kd C (2^bits - 1)` over the lights:
///
/// 1. *Renormalisation.* If every vertex faces light `l` (`N_k.L > 0`), its
///    per-pixel diffuse is `kd (m.L) / |m|` and the perspective-correct
///    interpolation of the vertex values `kd (m.L)`: they differ by
///    `kd (m.L / |m|)(1 - |m|) <= kd (1 - |m|)`. A light that no vertex faces
///    gives 0 to both; a triangle whose vertices straddle a light's
///    terminator is not linear there and stays Phong. With
///    `p = min N_i.N_j`, `|m|^2 = sum_ij b'_i b'_j N_i.N_j >= p + (1 - p)
///    sum_i b'_i^2 >= (1 + 2p) / 3`, less `2^-11` for the quantised normals:
///    `|m|^2 >= 1 - x` with `x = 2 (1 - p) / 3 + 2^-11`, and
///    `1 - |m| = x / (1 + |m|) <= x / (2 - x)`. So this term is at most
///    `A x / (2 - x)`.
/// 2. *Perspective.* Both values are convex combinations of the same
///    `I_k`, and `b'_k / b_k = f_k / sum_j b_j f_j` with the perspective
///    weights `f`, so they differ by at most `(max I - min I)(f_max / f_min - 1)`.
/// 3. *Rounding*, taken off the share once per material: for normals within
///    `acos(0.85)` (the tier's floor on `p`), depth ratios within 5/4 and the
///    exact weights of small triangles, the renderer's per-pixel direction is
///    within a chord of `2 sqrt(3) 2^-15 / 0.38 + 2^-13.3 = 3.8e-4` of the
///    exact one (the derivation of `DIRECTION_ERROR` in `raster`
///    with `|m| >= 0.95`), its coarse reciprocal square root within `2^-14`,
///    and `|m| - 1 <= 2^-12` when the quantised normals are long: below
///    `A 2^-10` in all. Each light's Q16 product truncates by a unit on
///    either side: `2 (lights + 1) (2^bits - 1) 2^-16`. The colour plane
///    rounds each vertex code per unit weight: `2^(16 - shift)`.
///
/// Saturation is monotone and 1-Lipschitz, and the tier asks every vertex
/// to be below full scale, so the interpolated intensity never saturates.
/// A triangle is shaded Gouraud when terms 1 and 2 add up to at most the
/// share less term 3. With the tier's floor `p >= 0.85`, `x <= 0.101`, so
/// `x / (2 - x) <= x / 1.899`; in integers, with `A' = A / 1.899`:
///
/// ```text
/// A' x f_min + (f_max - f_min)(max I - min I)  <=  share f_min
/// ```
///
/// three 32 x 32 -> 64-bit products (four 16-bit ones on a Cortex-M0).
///
/// Its skipped specular terms stay below their own share (it is classed
/// Lambert), so the two approximations add up to less than the budget and
/// no code moves by more than 1 LSB from full per-pixel Blinn shading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GouraudBound {
    /// `A' = A / (2 - 0.101)` in units of `2^-4` LSB, rounded up (below
    /// 2^18).
    pub diffuse: u32,
    /// The share less the rounding, in units of `2^-20` LSB.
    pub share: u32,
    /// Fraction bits of the interpolated codes: `30 - bits` of the widest
    /// channel, so a code times `2^shift` stays below 2^30.
    pub shift: u32,
}

/// The tier's floor on `min N_i.N_j`: 0.85 in Q28 (normals within 31.8
/// degrees), which the rounding term assumes.
const GOURAUD_MIN_DOT_Q28: i32 = 228_170_138;

impl GouraudBound {
    /// The test for `lights` (of a material) in colour format `C` with
    /// `share` LSBs of the budget (at most 16); `None` if the rounding alone
    /// takes the share.
    #[allow(clippy::float_arithmetic)] // set-up, once per material
    pub(crate) fn new<C: OutputColor>(lights: &[LightTerms], share: f32) -> Option<Self> {
        let widest = C::MAX_CODE.iter().copied().max().unwrap_or(1);
        let shift = 30 - (32 - widest.leading_zeros());
        let diffuse_q12 = (0..3)
            .map(|ch| lights.iter().map(|l| l.diffuse[ch].to_bits()).sum::<u32>() * C::MAX_CODE[ch])
            .max()
            .unwrap_or(0);
        let a = diffuse_q12 as f32 / 4096.0;
        let rounding = a / 1024.0
            + 2.0 * (lights.len() as f32 + 1.0) * widest as f32 / 65536.0
            + (1u32 << 16) as f32 / (1u32 << shift) as f32;
        let share =
            crate::math::float::round((share.min(16.0) - rounding) * (1u32 << 20) as f32 - 1.0);
        (share > 0).then_some(Self {
            diffuse: crate::math::float::round(a * 16.0 / (2.0 - 0.101) + 1.0) as u32,
            share: share as u32,
            shift,
        })
    }

    /// Whether a triangle with `min N_i.N_j = p_min` (Q28), vertex codes
    /// spanning `spread` (with `shift` fraction bits, largest over the
    /// channels) and perspective weights between `f_lo` and `f_hi` meets the
    /// bound.
    #[inline]
    fn holds(&self, p_min: i32, spread: u32, f_lo: u32, f_hi: u32) -> bool {
        if p_min < GOURAUD_MIN_DOT_Q28 {
            return false;
        }
        // x in Q16, rounded up: 2/3 of 1 - p (43691 / 2^16 > 2/3), plus 2^-11;
        // at most 6,620 (0.101) above the floor on p.
        let one_minus_p = (1u32 << 28).saturating_sub(p_min as u32).div_ceil(1 << 12); // < 2^14
        let x = ((one_minus_p * 43_691) >> 16) + 1 + (1 << 5);
        // In units of 2^-20 LSB: A' x below 2^18 2^13, the spread below 2^28.
        let spread = spread.div_ceil(1 << (self.shift - 20));
        let lhs = mul_u32(self.diffuse * x, f_lo) + mul_u32(f_hi - f_lo, spread);
        lhs <= mul_u32(self.share, f_lo)
    }
}

/// One light for one frame: directions rotated into model space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameLight {
    /// Towards the light, model space.
    pub l: Direction,
    /// Half vector, model space (zero when `L = -V`: no highlight).
    pub h: Direction,
    /// `2^30 / |h| - 2^30`, for [`FrameLight::cos_numerator`]: the rounded
    /// Q15 `h` is within `sqrt(3) 2^-16` of unit length, so this is below
    /// 2^15 in magnitude.
    pub h_fix: i32,
    pub diffuse: [Q12; 3],
    pub specular: [Q12; 3],
    /// Cut-off cosine, Q30 ([`COS_NEVER`] if none).
    pub cut: i32,
    /// The classifier's half of the test.
    pub cone: HighlightCone,
}

impl FrameLight {
    /// `n.H / |h|` in Q30 for a Q15 normal `n`: the dot product with the
    /// unit half vector rather than with its rounding. Without the factor a
    /// cosine near 1 is off by `|h| - 1`, up to `sqrt(3) 2^-16`, which
    /// `cos^n` multiplies by `n`: 5% of the highlight at `n = 2048`, several
    /// LSB. With it, `n.h (1 + h_fix / 2^30)` is within 3 Q30 units: `n.h`
    /// (below 2^31) loses its low 16 bits before the 32-bit product with
    /// `h_fix` (below 2^15), which costs at most `2^16 2^15 / 2^30 = 2`
    /// units, and the shift one more.
    #[inline(always)]
    pub fn cos_numerator(&self, n: PixelNormal) -> i32 {
        let nh = n.dot(self.h);
        nh + (((nh >> 16) * self.h_fix) >> 14)
    }
}

/// The early-out's first look uses the 32-bit coarse cosine: the coarse
/// reciprocal length is within 2^-14 (4 Q16 units) of the refined one and
/// the 32-bit product truncates by up to 8 more, so a pixel whose coarse
/// cosine is more than this many Q16 units below the cut-off is below it
/// for certain; only the others are refined.
const COARSE_GUARD_Q16: i32 = 16;

/// How a triangle's pixels treat one light's specular term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SpecularPolicy {
    /// Evaluate everywhere (`Blinn`), and count the significant terms.
    Always,
    /// Evaluate where the pixel's cosine reaches the cut-off.
    EarlyOut,
}

/// Counters the span loop accumulates in registers and adds once per span.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PixelCounts {
    pub evaluated: u32,
    pub significant: u32,
    pub significant_unclassed: u32,
}

/// The per-frame shader: lights in model space plus the per-material terms.
#[derive(Clone, Debug)]
pub(crate) struct PixelShader {
    pub ambient: [Intensity; 3],
    pub lights: Vec<FrameLight, MAX_LIGHTS>,
    pub shininess: u16,
    pub max_code: [u32; 3],
    pub gouraud: Option<GouraudBound>,
    /// Towards the viewer at infinity, model space.
    pub viewer: Direction,
    /// The lights that can show a highlight (a cut-off), bit `i` for light
    /// `i`: what cutoff mode tests, per frame rather than per triangle.
    pub live: u8,
    /// Point and spot lights and a local viewer; `None`: the frame takes
    /// the directional path, untouched.
    pub local: Option<LocalFrame>,
}

impl PixelShader {
    /// The shader of one frame of `shading` at `pose`: for each light, `L` in
    /// model space and the half vector `H = normalize(L + V)` towards the
    /// viewer `V` (a light exactly opposite the viewer, `L = -V`, has no half
    /// vector and never a highlight). Out of line, once a frame: the light
    /// list it builds before moving it into the shader is then off the
    /// stack again before the bands.
    #[inline(never)]
    pub(crate) fn for_frame<C: OutputColor>(shading: &Shading<C>, pose: &Pose) -> Self {
        let viewer = pose.viewer_in_model().unwrap_or(Direction::ZERO);
        let mut lights = Vec::<FrameLight, MAX_LIGHTS>::new();
        for terms in shading.lights() {
            let l = pose.to_model(terms.direction()).unwrap_or(Direction::ZERO);
            // L = -V: no half vector, no highlight from this light.
            let (h, cut) = match l.halfway(viewer) {
                Some(h) => (h, terms.cutoff().cos_q30()),
                None => (Direction::ZERO, COS_NEVER),
            };
            // |h| in Q30, within 2^-15 of 1 (zero for no half vector).
            let hh = h.length_squared() as u64;
            let length = (hh << 30).isqrt();
            let h_fix = match length {
                0 => 0,
                _ => (((1u64 << 60) + length / 2) / length) as i64 - (1 << 30),
            } as i32;
            // The classifier tests n.h / |n| >= c |h| (exactly what the
            // pixels test through h_fix), rounded down: Blinn more often.
            let cone_cut = match cut {
                COS_NEVER => COS_NEVER,
                _ => ((i64::from(cut) * length as i64) >> 30) as i32,
            };
            let light = FrameLight {
                l,
                h,
                h_fix,
                diffuse: terms.diffuse,
                specular: terms.specular,
                cut,
                cone: HighlightCone::new(h, cone_cut, terms.cutoff().margin_q30()),
            };
            // Shading holds at most MAX_LIGHTS lights.
            let _ = lights.push(light);
        }
        let live = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| l.cut != COS_NEVER)
            .fold(0, |m, (i, _)| m | 1 << i);
        Self {
            ambient: shading.ambient,
            lights,
            shininess: shading.shininess(),
            max_code: C::MAX_CODE,
            gouraud: shading.gouraud,
            viewer,
            live,
            local: LocalFrame::new(shading, pose),
        }
    }

    /// The vertex codes of a triangle for the Gouraud tier (see
    /// [`GouraudBound`]), `codes[k][ch]` with `shift` fraction bits, or
    /// `None` if the tier's bound does not hold for it. `p_min` is the least
    /// `N_i.N_j` (Q28) and `inv_w` the perspective weights; the triangle
    /// must be classed Lambert for every light.
    #[inline]
    pub fn gouraud_codes(
        &self,
        normals: [Normal; 3],
        p_min: i32,
        inv_w: [u16; 3],
    ) -> Option<([[i32; 3]; 3], u32)> {
        let bound = self.gouraud?;
        if p_min < GOURAUD_MIN_DOT_Q28 {
            return None;
        }
        let (codes, spread) = self.vertex_codes(normals, bound.shift)?;
        let f_lo = u32::from(inv_w[0].min(inv_w[1]).min(inv_w[2]));
        let f_hi = u32::from(inv_w[0].max(inv_w[1]).max(inv_w[2]));
        if !bound.holds(p_min, spread, f_lo, f_hi) {
            return None;
        }
        Some((codes, bound.shift))
    }

    /// [`Self::gouraud_codes`] for a triangle it accepted before in this
    /// frame (the classification memo's): the same codes, without the
    /// bound's inputs and test.
    #[inline]
    pub fn gouraud_codes_again(&self, normals: [Normal; 3]) -> Option<([[i32; 3]; 3], u32)> {
        let bound = self.gouraud?;
        let (codes, _) = self.vertex_codes(normals, bound.shift)?;
        Some((codes, bound.shift))
    }

    /// The Gouraud tier's codes at the vertices, `shift` fraction bits, and
    /// their largest spread over the three vertices in any channel; `None`
    /// where interpolating them is not linear in the normal: a light lit at
    /// some vertices and not at others (the clamp of `N.L`), or a vertex
    /// whose intensity saturates.
    #[inline(always)]
    fn vertex_codes(&self, normals: [Normal; 3], shift: u32) -> Option<([[i32; 3]; 3], u32)> {
        match self.one_light() {
            Some(one) => self.vertex_codes_over(one, normals, shift),
            None => self.vertex_codes_over(&self.lights, normals, shift),
        }
    }

    /// [`Self::vertex_codes`] with the frame's `lights` (see
    /// [`Self::diffuse`]).
    #[inline(always)]
    fn vertex_codes_over(
        &self,
        lights: &[FrameLight],
        normals: [Normal; 3],
        shift: u32,
    ) -> Option<([[i32; 3]; 3], u32)> {
        let n = normals.map(Normal::to_i32);
        let mut acc = [self.ambient; 3];
        for light in lights {
            let d = n.map(|v| light.l.dot_q14(v)); // Q29
            let lit = u8::from(d[0] > 0) + u8::from(d[1] > 0) + u8::from(d[2] > 0);
            match lit {
                0 => continue,
                3 => {}
                _ => return None, // straddles the terminator
            }
            for (a, dk) in acc.iter_mut().zip(d) {
                let cos = Intensity::from_bits(((dk >> 13) as u32).min(1 << 16));
                for (ac, k) in a.iter_mut().zip(light.diffuse) {
                    *ac += cos.scale(k);
                }
            }
        }
        let mut codes = [[0i32; 3]; 3];
        let mut spread = 0;
        for ch in 0..3 {
            let (mut lo, mut hi) = (u32::MAX, 0);
            for (ck, ak) in codes.iter_mut().zip(&acc) {
                if ak[ch] > Intensity::FULL {
                    return None; // saturates: not linear
                }
                let c = (ak[ch].to_bits() * self.max_code[ch]) << (shift - 16);
                ck[ch] = c as i32;
                lo = lo.min(c);
                hi = hi.max(c);
            }
            spread = spread.max(hi - lo);
        }
        Some((codes, spread))
    }

    /// Ambient plus diffuse for every light: the whole of Lambert shading,
    /// and the first half of every other tier. Returns the intensities
    /// and the reciprocal length, `None` for a zero normal (which gets
    /// the ambient term only: the documented fallback).
    ///
    /// `lights` is the frame's [`Self::lights`], all of them: as a slice,
    /// or, for a frame of one light, as an array of one, whose loops the
    /// compiler unrolls ([`Self::one_light`]).
    #[inline(always)]
    fn diffuse(
        &self,
        lights: &[FrameLight],
        n: PixelNormal,
    ) -> ([Intensity; 3], Option<InvLength>) {
        let mut acc = self.ambient;
        let nn = n.length_squared();
        let Some(inv) = InvLength::coarse(nn) else {
            return (acc, None);
        };
        // Counted by index: the slice iterator's loop worked out its trip
        // count from the byte length (a division by the light's 96 bytes)
        // at every pixel. Per frame, M4F -0.5 to -2.0% (demo), -0.2 to -1.7%
        // (peer) by build path; M3 -1.7 to -2.4%; v6-M 0; x86 host +1.2%.
        #[allow(clippy::needless_range_loop)]
        for i in 0..lights.len() {
            let light = &lights[i];
            let cos_l = inv.cosine_q16(n.dot(light.l));
            if cos_l > 0 {
                // Q16, at most 1.0 (the coarse cosine can round above it).
                let d = Intensity::from_bits((cos_l as u32).min(1 << 16));
                for (a, k) in acc.iter_mut().zip(light.diffuse) {
                    *a += d.scale(k);
                }
            }
        }
        (acc, Some(inv))
    }

    /// The frame's light as an array of one, if it has exactly one: the
    /// `lights` to give [`Self::shade`] and [`Self::shade_lambert`], whose
    /// loops over the lights then unroll.
    #[inline(always)]
    pub fn one_light(&self) -> Option<&[FrameLight; 1]> {
        self.lights.as_slice().try_into().ok()
    }

    /// Shades a pixel of a triangle with no specular work (Lambert), with
    /// the frame's `lights` (see [`Self::diffuse`]).
    #[inline(always)]
    pub fn shade_lambert(&self, lights: &[FrameLight], n: PixelNormal) -> [u32; 3] {
        self.to_codes(self.diffuse(lights, n).0)
    }

    /// Shades one pixel with the interpolated normal `n` (a [`PixelNormal`]: not
    /// renormalised, length at most 1).
    /// Lights in `mask` get their specular term under `policy`; in audit mode
    /// (`audit_mask` given) significant terms of lights outside it are
    /// counted. `lights`: the frame's (see [`Self::diffuse`]).
    #[inline(always)]
    pub fn shade(
        &self,
        lights: &[FrameLight],
        n: PixelNormal,
        mask: u8,
        policy: SpecularPolicy,
        audit_mask: Option<u8>,
        counts: &mut PixelCounts,
    ) -> [u32; 3] {
        let (mut acc, inv) = self.diffuse(lights, n);
        let Some(inv) = inv else {
            return self.to_codes(acc);
        };
        for (l, light) in lights.iter().enumerate() {
            if mask & (1 << l) == 0 {
                continue;
            }
            let nh = light.cos_numerator(n);
            let cos_h = match policy {
                SpecularPolicy::Always => {
                    let cos_h = inv.refined().cosine(nh);
                    let lit = n.dot(light.l) > 0;
                    counts.evaluated += 1;
                    if lit && cos_h >= light.cut {
                        counts.significant += 1;
                        if audit_mask.is_some_and(|m| m & (1 << l) == 0) {
                            counts.significant_unclassed += 1;
                        }
                    }
                    if !lit {
                        continue; // S = 0 where the light is behind the surface
                    }
                    cos_h
                }
                SpecularPolicy::EarlyOut => {
                    let coarse = inv.cosine_q16(nh);
                    if coarse < (light.cut >> 14) - COARSE_GUARD_Q16 || n.dot(light.l) <= 0 {
                        continue;
                    }
                    let cos_h = inv.refined().cosine(nh);
                    if cos_h < light.cut {
                        continue;
                    }
                    counts.evaluated += 1;
                    cos_h
                }
            };
            let p = Intensity::from_bits(pow_q30(cos_h.max(0) as u32, self.shininess) >> 14);
            for (a, k) in acc.iter_mut().zip(light.specular) {
                *a += p.scale(k);
            }
        }
        self.to_codes(acc)
    }

    /// Saturates at full scale and rounds each channel to its code.
    #[inline(always)]
    fn to_codes(&self, acc: [Intensity; 3]) -> [u32; 3] {
        core::array::from_fn(|ch| acc[ch].to_code(self.max_code[ch]))
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;
    use crate::classify::TriangleNormals;
    use crate::raster::{RasterTriangle, ScreenVertex};
    use crate::setup::{Budget, DirectionalLight, Lighting, Material};
    use crate::transform::Viewport;
    use embedded_graphics::pixelcolor::{Rgb565, Rgb888};

    /// A small deterministic generator (xorshift64*), uniform in `[0, 1)`.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        }

        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// The per-frame shader of `shading` with the model unrotated, so the
    /// lights' model-space directions are their view-space ones.
    fn shader_of<C: OutputColor>(shading: &Shading<C>) -> PixelShader {
        let pose = Pose::turntable(
            crate::math::Vec3::ZERO,
            I16F16::ONE,
            crate::math::trig::Angle::ZERO,
            crate::math::trig::Angle::ZERO,
            I16F16::from_num(3),
        );
        PixelShader::for_frame(shading, &pose)
    }

    /// Random small triangles with nearby normals under random lights: at
    /// every pixel of every triangle the Gouraud tier accepts, its
    /// interpolated codes (before rounding) are within the Gouraud share of
    /// the per-pixel Phong diffuse the renderer computes there, and of the
    /// exact (f64) per-pixel Phong diffuse. Returns how
    /// many triangles were accepted, and the largest difference seen as a
    /// fraction of the share.
    fn gouraud_within_its_share<C: OutputColor>(seed: u64, share: f32) -> (u32, f64) {
        let mut rng = Rng(seed);
        let viewport = Viewport::new(64, 64).unwrap();
        let (mut accepted, mut worst) = (0, 0f64);
        for _ in 0..4000 {
            let mut lighting = Lighting::new([rng.range(0.0, 0.4) as f32; 3]);
            for _ in 0..1 + (rng.next() * 4.0) as usize {
                let d = [
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(0.2, 1.0),
                ];
                let i = rng.range(0.2, 1.6) as f32;
                lighting = lighting
                    .with_light(DirectionalLight::white(d.map(|c| c as f32), i))
                    .unwrap();
            }
            let color = [rng.next() as f32, rng.next() as f32, rng.next() as f32];
            let material = Material::new(color, 0.1, rng.range(0.2, 1.0) as f32, 0.5, 32);
            let budget = Budget::Split {
                specular: 0.5,
                gouraud: share,
            };
            let shading = Shading::<C>::new(&material, &lighting, budget).unwrap();
            let shader = shader_of(&shading);
            // A base normal and three perturbed ones, up to ~25 degrees apart.
            let base = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(0.1, 1.0),
            ];
            let spread = rng.range(0.0, 0.25);
            let normals: [Normal; 3] = core::array::from_fn(|_| {
                let d = base.map(|c| c + rng.range(-spread, spread));
                Normal::from_direction(d.map(|c| (c * 1e6) as i64)).unwrap()
            });
            let mut sv: [ScreenVertex; 3] = core::array::from_fn(|k| ScreenVertex {
                x: rng.range(-200.0, 200.0) as i32,
                y: rng.range(-200.0, 200.0) as i32,
                depth: rng.range(0.0, 65535.0) as i32,
                inv_w: rng.range(40_000.0, 50_000.0) as i32,
                normal: normals[k].to_i32(),
            });
            let mut normals = normals;
            let area = (sv[1].y - sv[0].y) * (sv[2].x - sv[0].x)
                - (sv[1].x - sv[0].x) * (sv[2].y - sv[0].y);
            if area < 0 {
                sv.swap(1, 2);
                normals.swap(1, 2);
            }
            let Ok(raster) = RasterTriangle::new(&sv, viewport) else {
                continue;
            };
            if raster.area2() >= crate::raster::EXACT_WEIGHTS_AREA2 {
                continue;
            }
            let p_min = TriangleNormals::new(normals).min_dot();
            let inv_w = sv.map(|v| v.inv_w as u16);
            let Some((codes, shift)) = shader.gouraud_codes(normals, p_min, inv_w) else {
                continue;
            };
            accepted += 1;
            let blend = raster.gouraud_blend(codes, shift);
            let mut gouraud = [[0f64; 3]; 1024];
            let mut count = 0;
            raster.walk_blend(0, 63, &blend, |_, _, _, s| {
                let bias = f64::from(1u32 << (shift - 1));
                gouraud[count] = s.map(|c| (f64::from(c) - bias) / f64::from(1u32 << shift));
                count += 1;
            });
            // The exact per-pixel Phong diffuse, in f64: perspective-correct
            // barycentric weights at the pixel centre, the quantised vertex
            // normals and lights, no rounding.
            let exact_phong = |x: i32, y: i32| -> [f64; 3] {
                let (px, py) = (
                    f64::from(16 * x + 8 - 8 * 64),
                    f64::from(16 * y + 8 - 8 * 64),
                );
                let p = sv.map(|v| (f64::from(v.x), f64::from(v.y)));
                let edge = |a: (f64, f64), b: (f64, f64)| {
                    (b.1 - a.1) * (px - a.0) - (b.0 - a.0) * (py - a.1)
                };
                let b = [edge(p[1], p[2]), edge(p[2], p[0]), edge(p[0], p[1])];
                let f: [f64; 3] = core::array::from_fn(|k| b[k] * f64::from(sv[k].inv_w));
                let m: [f64; 3] = core::array::from_fn(|c| {
                    (0..3)
                        .map(|k| f[k] * f64::from(sv[k].normal[c]))
                        .sum::<f64>()
                });
                let len = m.iter().map(|c| c * c).sum::<f64>().sqrt();
                core::array::from_fn(|ch| {
                    let mut i = f64::from(shader.ambient[ch].to_bits()) / 65536.0;
                    for light in &shader.lights {
                        let l = light.l.to_bits();
                        let cos =
                            (0..3).map(|c| m[c] * f64::from(l[c])).sum::<f64>() / len / 32768.0;
                        i += cos.max(0.0) * f64::from(light.diffuse[ch].to_bits()) / 4096.0;
                    }
                    i.min(1.0) * f64::from(C::MAX_CODE[ch])
                })
            };
            let mut index = 0;
            raster.walk(0, 63, |x, y, _, n| {
                let acc = shader.diffuse(&shader.lights, n).0;
                let exact = exact_phong(x, y);
                for ch in 0..3 {
                    let phong = f64::from(acc[ch].min(Intensity::FULL).to_bits() * C::MAX_CODE[ch])
                        / 65536.0;
                    let g = gouraud[index][ch];
                    let (diff, diff_exact) = ((phong - g).abs(), (exact[ch] - g).abs());
                    assert!(
                        diff < f64::from(share) && diff_exact < f64::from(share),
                        "pixel {index} channel {ch}: Phong {phong}, exact {}, Gouraud {g}",
                        exact[ch]
                    );
                    worst = worst.max(diff.max(diff_exact) / f64::from(share));
                }
                index += 1;
            });
            assert_eq!(index, count);
        }
        (accepted, worst)
    }

    /// A frame of exactly one light gets the array of one, which shades
    /// every pixel as the frame's slice does (both policies, lit, unlit
    /// and zero normals); a frame of several gets none.
    #[test]
    fn one_light_shades_as_the_slice() {
        let material = Material::new([0.9, 0.5, 0.2], 0.1, 0.7, 0.5, 64);
        let mut lighting = Lighting::new([0.2; 3]);
        for (k, d) in [[-1.0, 1.0, 1.0], [1.0, 0.2, 0.5], [0.0, -1.0, 0.3]]
            .iter()
            .enumerate()
        {
            lighting = lighting
                .with_light(DirectionalLight::white(*d, 1.0))
                .unwrap();
            let shading = Shading::<Rgb565>::new(&material, &lighting, Budget::HALVES).unwrap();
            let shader = shader_of(&shading);
            let Some(one) = shader.one_light() else {
                assert!(k > 0, "one light, no array of one");
                continue;
            };
            assert_eq!(k, 0, "{} lights, an array of one", k + 1);
            let mut rng = Rng(7);
            let (mut a, mut b) = (PixelCounts::default(), PixelCounts::default());
            for i in 0..20_000 {
                let c = [0; 3].map(|_| rng.range(-23_000.0, 23_000.0) as i32);
                let n = PixelNormal::from_bits(if i % 1000 == 0 { [0; 3] } else { c });
                assert_eq!(
                    shader.shade_lambert(one, n),
                    shader.shade_lambert(&shader.lights, n)
                );
                for policy in [SpecularPolicy::Always, SpecularPolicy::EarlyOut] {
                    assert_eq!(
                        shader.shade(one, n, 1, policy, None, &mut a),
                        shader.shade(&shader.lights, n, 1, policy, None, &mut b),
                        "{n:?}"
                    );
                }
            }
            assert_eq!((a.evaluated, a.significant), (b.evaluated, b.significant));
            assert!(a.evaluated > 0);
        }
    }

    #[test]
    fn gouraud_tier_stays_within_its_share() {
        for (seed, share) in [(1, 0.5), (2, 0.25), (3, 0.75)] {
            let (n, worst) = gouraud_within_its_share::<Rgb565>(seed, share);
            assert!(n > 300, "only {n} triangles shaded Gouraud");
            assert!(worst < 1.0, "{worst}");
            let (n, worst) = gouraud_within_its_share::<Rgb888>(seed + 10, share);
            assert!(n > 100, "only {n} triangles shaded Gouraud");
            assert!(worst < 1.0, "{worst}");
        }
    }
}
