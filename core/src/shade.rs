//! Per-pixel shading: the lighting model, the shading modes, and the
//! precomputed per-light terms and cut-offs they use.
//!
//! Per colour channel, with the renormalised interpolated normal `N`, the
//! direction towards light `l` `L`, the viewer at infinity `V` (so the half
//! vector `H = (L + V) / |L + V|` is constant per light and frame):
//!
//! ```text
//! I = Ia ka C + sum_l Il ( kd C max(0, N.L) + ks S(N.H) )
//! S(c) = c^n  if c > 0 and N.L > 0,  else 0          (Blinn; Lambert drops it)
//! ```
//!
//! Intensities are Q16 (`65536` = full scale) and saturate at full scale;
//! each channel is then rounded to its code, `code = (I (2^bits - 1) + 2^15) >> 16`.
//! The diffuse and specular factors are Q12 (up to 16x full scale), so each
//! light's terms are `(max(0, cos)_q16 * factor_q12) >> 12`.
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
//! over [`pow_q30`] itself (`Shading::new` in [`crate::setup`]), so skipping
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

use crate::classify::HighlightCone;
use crate::math::pow::pow_q30;
use crate::math::rsqrt::InvLength;
use crate::math::{I16F16, Q30_ONE};
use crate::target::OutputColor;

/// Most directional lights a [`Shading`] can have.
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

/// The cut-off of one material and light: which computed cosines give a
/// significant specular term. See the module doc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cutoff {
    /// Smallest Q30 cosine with a significant term; [`Cutoff::NEVER`] when
    /// even `cos = 1` is below the budget (for example `ks = 0`).
    pub(crate) cos_q30: i32,
    /// What the classifier subtracts from the cut-off to cover the
    /// renderer's per-pixel rounding, Q30 (see `Shading::new`).
    pub(crate) margin_q30: i32,
    /// `q` of the closed form `cos = 2^(-q/n)`, 16.16.
    pub(crate) q: I16F16,
}

#[cfg(feature = "defmt")]
impl defmt::Format for Cutoff {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(
            f,
            "Cutoff {{ cos_q30: {=i32}, margin_q30: {=i32}, q: {=i32} (16.16) }}",
            self.cos_q30,
            self.margin_q30,
            self.q.to_bits()
        );
    }
}

impl Cutoff {
    /// The cosine of a light whose specular term never reaches the budget.
    pub const NEVER: i32 = i32::MAX;

    /// Smallest Q30 cosine whose specular term is significant, or
    /// [`Cutoff::NEVER`].
    pub const fn cos_q30(&self) -> i32 {
        self.cos_q30
    }

    /// The classifier's margin, Q30.
    pub const fn margin_q30(&self) -> i32 {
        self.margin_q30
    }

    /// `q` in the closed form `cos(gamma_n) = 2^(-q/n)`.
    pub const fn q(&self) -> I16F16 {
        self.q
    }
}

/// One directional light's precomputed terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LightTerms {
    /// Direction towards the light, view space, Q15 unit.
    pub(crate) direction: [i32; 3],
    /// `Il kd C` per channel, Q12.
    pub(crate) diffuse: [u32; 3],
    /// `Il ks` per channel, Q12.
    pub(crate) specular: [u32; 3],
    /// The cut-off.
    pub(crate) cutoff: Cutoff,
}

impl LightTerms {
    /// The cut-off of this light.
    pub const fn cutoff(&self) -> &Cutoff {
        &self.cutoff
    }

    /// Direction towards the light (view space, Q15).
    pub const fn direction(&self) -> [i32; 3] {
        self.direction
    }
}

/// A material lit by up to [`MAX_LIGHTS`] directional lights, precomputed in
/// fixed point for output colour format `C`: built once in [`crate::setup`]
/// (`Shading::new`), used every frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Shading<C> {
    /// `Ia ka C` per channel, Q16.
    pub(crate) ambient: [u32; 3],
    pub(crate) lights: Vec<LightTerms, MAX_LIGHTS>,
    /// Shininess `n`, 1..=2048.
    pub(crate) shininess: u16,
    pub(crate) _color: PhantomData<C>,
}

impl<C: OutputColor> Shading<C> {
    /// The precomputed lights.
    pub fn lights(&self) -> &[LightTerms] {
        &self.lights
    }

    /// The shininess exponent.
    pub const fn shininess(&self) -> u16 {
        self.shininess
    }

    /// The specular term of `light` at a computed cosine, Q16 per channel,
    /// exactly as the shader computes it (`N.L > 0` assumed).
    pub fn specular_term(&self, light: &LightTerms, cos_q30: i32) -> [u32; 3] {
        let p = pow_q30(cos_q30.max(0) as u32, self.shininess) >> 14;
        light.specular.map(|k| (p * k) >> 12)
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
        let term = self.specular_term(light, cos_q30);
        (0..3).any(|ch| {
            u64::from(term[ch]) * u64::from(C::MAX_CODE[ch]) * u64::from(k) >= u64::from(budget_q16)
        })
    }
}

/// One light for one frame: directions rotated into model space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameLight {
    /// Towards the light, model space, Q15.
    pub l: [i32; 3],
    /// Half vector, model space, Q15 (zero when `L = -V`: no highlight).
    pub h: [i32; 3],
    pub diffuse: [u32; 3],
    pub specular: [u32; 3],
    /// Cut-off cosine, Q30 ([`Cutoff::NEVER`] if none).
    pub cut: i32,
    /// The classifier's half of the test.
    pub cone: HighlightCone,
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
    pub ambient: [u32; 3],
    pub lights: Vec<FrameLight, MAX_LIGHTS>,
    pub shininess: u16,
    pub max_code: [u32; 3],
}

impl PixelShader {
    /// Ambient plus diffuse for every light: the whole of Lambert shading,
    /// and the first half of every other tier. Returns the intensities
    /// (Q16) and the reciprocal length, `None` for a zero normal (which gets
    /// the ambient term only: the documented fallback).
    #[inline(always)]
    fn diffuse(&self, n: [i32; 3]) -> ([u32; 3], Option<InvLength>) {
        let mut acc = self.ambient;
        let nn = (n[0] * n[0]) as u32 + (n[1] * n[1]) as u32 + (n[2] * n[2]) as u32;
        let Some(inv) = InvLength::coarse(nn) else {
            return (acc, None);
        };
        for light in &self.lights {
            let cos_l = inv.cosine_q16(dot(n, light.l));
            if cos_l > 0 {
                // Q16, at most 1.0 (the coarse cosine can round above it).
                let d = (cos_l as u32).min(1 << 16);
                for (a, k) in acc.iter_mut().zip(light.diffuse) {
                    *a += (d * k) >> 12;
                }
            }
        }
        (acc, Some(inv))
    }

    /// Shades a pixel of a triangle with no specular work (Lambert).
    #[inline(always)]
    pub fn shade_lambert(&self, n: [i32; 3]) -> [u32; 3] {
        self.to_codes(self.diffuse(n).0)
    }

    /// Shades one pixel with the interpolated normal `n` (Q15, any length).
    /// Lights in `mask` get their specular term under `policy`; in audit mode
    /// (`audit_mask` given) significant terms of lights outside it are
    /// counted.
    #[inline(always)]
    pub fn shade(
        &self,
        n: [i32; 3],
        mask: u8,
        policy: SpecularPolicy,
        audit_mask: Option<u8>,
        counts: &mut PixelCounts,
    ) -> [u32; 3] {
        let (mut acc, inv) = self.diffuse(n);
        let Some(inv) = inv else {
            return self.to_codes(acc);
        };
        for (l, light) in self.lights.iter().enumerate() {
            if mask & (1 << l) == 0 {
                continue;
            }
            let nh = dot(n, light.h);
            let cos_h = match policy {
                SpecularPolicy::Always => {
                    let cos_h = inv.refined().cosine(nh);
                    let lit = dot(n, light.l) > 0;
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
                    if coarse < (light.cut >> 14) - COARSE_GUARD_Q16 || dot(n, light.l) <= 0 {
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
            let p = pow_q30(cos_h.max(0) as u32, self.shininess) >> 14;
            for (a, k) in acc.iter_mut().zip(light.specular) {
                *a += (p * k) >> 12;
            }
        }
        self.to_codes(acc)
    }

    /// Saturates at full scale and rounds each channel to its code.
    #[inline(always)]
    fn to_codes(&self, acc: [u32; 3]) -> [u32; 3] {
        core::array::from_fn(|ch| (acc[ch].min(1 << 16) * self.max_code[ch] + (1 << 15)) >> 16)
    }
}

/// `n . v` for a Q15 normal and a Q15 unit vector: Q30.
#[inline(always)]
fn dot(n: [i32; 3], v: [i32; 3]) -> i32 {
    n[0] * v[0] + n[1] * v[1] + n[2] * v[2]
}

/// 1.0 as a Q30 cosine, for callers comparing with [`Cutoff::cos_q30`].
pub const COS_ONE: i32 = Q30_ONE as i32;
