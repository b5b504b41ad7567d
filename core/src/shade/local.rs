//! Point lights, spot lights and a viewer at a finite distance: `L`, `V` and
//! so `H` vary per pixel.
//!
//! # Per pixel (the reference, and every mode's diffuse)
//!
//! With the surface point `p` (interpolated perspective-correctly from the
//! vertex positions, see `raster::PositionPlane`),
//! for a point or spot light at `P` and the eye at `E`:
//!
//! ```text
//! L = (P - p) / |P - p|,  V = (E - p) / |E - p|  (or +z at infinity),  H = (L + V) / |L + V|
//! s = A(d) S(-L.D),  A(d) = a / (a + b d + c d^2),  d = |P - p| (view-space units)
//! I += s Il / a ( kd C max(0, N.L) + ks S(N.H) )
//! ```
//!
//! with `S` the spot's smoothstep (1 for a point light). Each unit vector
//! comes from one reciprocal square root ([`InvLength`], table and Newton
//! step, relative error below `2^-26`) and is rounded to Q15, so its
//! direction is within `2^-14.2` of exact; the distance from the same
//! reciprocal; `A(d)` from one table-and-Newton [`Reciprocal`] (below
//! `2^-28`). No division per pixel. `s` is Q16, at most 1, and scales each
//! light's Q16 cosine before its factor: `(cos s) >> 16`.
//!
//! # The cut-off of a triangle
//!
//! A term `s t` is significant exactly when `t` is at the cut-off of the
//! light's intensity times `s`. Those cut-offs are found at set-up by the
//! same bisection as [`super::Cutoff`], for `s = 2^-j`, `j = 0 ..`
//! [`LEVELS`] (`LocalTerms::levels`). A triangle inside the bounding sphere
//! `(o, r)` gets, per light, the level of the largest `s` any of its pixels
//! can have: `A` at the nearest point of the sphere, `max(|P - o| - r, 0)`
//! (less the per-pixel distance's error), times 1, or 0 when the sphere is
//! wholly outside the spot's outer cone (then the light gives the triangle
//! no term at all). Every pixel's `s` is at most that, so every term below
//! the triangle's cut-off is below the budget's share: the blinn, cutoff
//! and adaptive modes all use it, as they use the frame's one cut-off for a
//! directional light.
//!
//! # The cone for H
//!
//! Over the sphere the directions to the light are within `beta_L`
//! (`sin beta_L = r / |P - o|`) of `L0`, the direction from `o`; so `L` is
//! within a chord `2 sin(beta_L / 2)` of `L0`, and likewise `V` of `V0`.
//! Then `L + V` is within `e = chord_L + chord_V` (plus the per-pixel
//! rounding) of `L0 + V0`, so `H` is within `beta_H`, `sin beta_H = e / |L0 +
//! V0|`, of `H0 = normalize(L0 + V0)`. A normal whose angle to `H0` exceeds
//! `gamma + beta_H` has an angle to every `H` above `gamma`, the cut-off's
//! angle: the classifier tests the triangle's normals against `H0` with the
//! cosine `cos(gamma + beta_H) >= c (1 - sin^2 beta_H) - sin gamma sin beta_H`.
//! The bound is only used where it is tight and simple: the light and the
//! eye at least `2 r` from `o` (then `beta <= 30` degrees and `chord <= 1.036
//! r / d`), `sin beta_H < 1` and the lowered cosine positive; elsewhere the
//! triangle is Blinn for that light.

use heapless::Vec;
use micromath::F32Ext;

use super::lighting::{Light, Viewer};
use super::{LightTerms, MAX_LIGHTS, PixelShader, Shading};
use crate::SetupError;
use crate::classify::HighlightCone;
use crate::math::float::round;
use crate::math::pow::pow_q30;
use crate::math::recip::Reciprocal;
use crate::math::rsqrt::InvLength;
use crate::math::{Direction, Intensity, PixelNormal, Q30_ONE, Vec3};
use crate::shade::cutoff::first_significant;
use crate::shade::{Budget, COS_NEVER};
use crate::target::OutputColor;
use crate::transform::Pose;

/// How many intensity levels `s = 2^-j` have a cut-off of their own: down to
/// `2^-15`. A triangle whose bound is below the last level uses the last.
pub const LEVELS: usize = 16;

/// Largest view-space coordinate of a light's position, units.
const MAX_POSITION: f32 = 4096.0;

/// The spot's cone, set-up form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SpotTerms {
    /// Where the spot points, view space.
    pub direction: Direction,
    /// `cos outer`, `cos inner`, Q30.
    pub cos_outer: i32,
    pub cos_inner: i32,
    /// `2^46 / (cos inner - cos outer)` (in Q30 units), 0 for a hard edge.
    pub slope: u32,
}

/// One point or spot light's set-up terms: where it is, its attenuation
/// and its cut-off per intensity level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LocalTerms {
    /// Its index among [`Shading::lights`].
    pub index: u8,
    /// View space, 16.16 bits.
    pub position: [i32; 3],
    /// `b / a` and `c / a`, Q16.
    pub attenuation: [u32; 2],
    pub spot: Option<SpotTerms>,
    /// The cut-off of the light's terms times `2^-j`, `j` in `0..LEVELS`,
    /// in Q16 rounded down (see [`level_cut`]): 32 bytes a light.
    pub levels: [u16; LEVELS],
}

/// A cut-off stored in a level: [`COS_NEVER`] as `u16::MAX`, others in Q16
/// rounded down (at most 65534), which only ever lowers it.
fn store_level(cut_q30: i32) -> u16 {
    if cut_q30 == COS_NEVER {
        u16::MAX
    } else {
        (cut_q30 >> 14).clamp(0, 65534) as u16
    }
}

/// The Q30 cut-off of a stored level.
#[inline]
pub(crate) fn level_cut(level: u16) -> i32 {
    if level == u16::MAX {
        COS_NEVER
    } else {
        i32::from(level) << 14
    }
}

/// `cos(deg)` for `deg` in `[0, 90]` by its Taylor series (to `x^18`,
/// error below 1e-7), basic operations only.
#[allow(clippy::float_arithmetic)] // set-up
fn cos_degrees(deg: f32) -> f32 {
    let x = deg * (core::f32::consts::PI / 180.0);
    let (mut term, mut sum) = (1.0f32, 1.0f32);
    for k in 1..10 {
        term = -term * x * x / ((2 * k - 1) * (2 * k)) as f32;
        sum += term;
    }
    sum.clamp(0.0, 1.0)
}

impl LocalTerms {
    /// Checks and quantises `light` (light `index` of `count`, a point or a
    /// spot) for `shading`: fills in `terms`' diffuse and specular factors
    /// (the intensity over `a`, times the material's) through `q12`.
    #[allow(clippy::float_arithmetic)] // set-up, once per light
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new<C: OutputColor>(
        shading: &Shading<C>,
        light: &Light,
        index: usize,
        count: u32,
        budget: Budget,
        material: &super::Material,
        q12: &dyn Fn(f32, usize) -> Result<crate::math::Q12, SetupError>,
    ) -> Result<(LightTerms, Self), SetupError> {
        let err = |reason| SetupError::Light { index, reason };
        let (point, spot) = match light {
            Light::Directional(_) => return Err(err("not a point or spot light")),
            Light::Point(p) => (*p, None),
            Light::Spot(s) => (s.point(), Some(s)),
        };
        if !point
            .position
            .iter()
            .all(|c| c.is_finite() && F32Ext::abs(*c) <= MAX_POSITION)
        {
            return Err(err("position must be finite and within +-4096"));
        }
        if !point
            .intensity
            .iter()
            .all(|&i| i.is_finite() && (0.0..=16.0).contains(&i))
        {
            return Err(err("intensity must be within 0..=16"));
        }
        let [a, b, c] = point.attenuation;
        if !(a.is_finite() && b.is_finite() && c.is_finite()) || a <= 0.0 || b < 0.0 || c < 0.0 {
            return Err(err(
                "attenuation [a, b, c] must be finite, a > 0, b >= 0, c >= 0",
            ));
        }
        let (b, c) = (b / a, c / a);
        if b > 32767.0 || c > 32767.0 {
            return Err(err("attenuation b / a and c / a must be below 32768"));
        }
        let spot = match spot {
            None => None,
            Some(s) => {
                let d = s.direction;
                let scale = d.iter().fold(0f32, |m, &x| m.max(F32Ext::abs(x)));
                if !d.iter().all(|x| x.is_finite()) || scale == 0.0 {
                    return Err(err("spot direction must be finite and non-zero"));
                }
                let direction =
                    Direction::normalize(d.map(|x| round(x / scale * (1 << 24) as f32)))
                        .ok_or(err("spot direction must be finite and non-zero"))?;
                let (inner, outer) = (s.inner, s.outer);
                if !(inner.is_finite() && outer.is_finite()) {
                    return Err(err("spot angles must be finite"));
                }
                if !(0.0..=90.0).contains(&inner) || !(0.0..=90.0).contains(&outer) {
                    return Err(err("spot angles must be within 0..=90 degrees"));
                }
                if inner > outer {
                    return Err(err("spot inner angle must not exceed the outer"));
                }
                let cos_outer = round(cos_degrees(outer) * Q30_ONE as f32) as i32;
                let cos_inner = round(cos_degrees(inner) * Q30_ONE as f32) as i32;
                let range = cos_inner - cos_outer;
                let slope = if range < 1 << 16 {
                    0
                } else {
                    ((1u64 << 46) / range as u64) as u32
                };
                Some(SpotTerms {
                    direction,
                    cos_outer,
                    cos_inner: if slope == 0 { cos_outer } else { cos_inner },
                    slope,
                })
            }
        };
        let m = material;
        let mut diffuse = [crate::math::Q12::ZERO; 3];
        let mut specular = [crate::math::Q12::ZERO; 3];
        for ch in 0..3 {
            let il = point.intensity[ch] / a;
            diffuse[ch] = q12(il * m.kd * m.color[ch], index)?;
            specular[ch] = q12(il * m.ks, index)?;
        }
        let mut terms = LightTerms {
            direction: Direction::ZERO,
            diffuse,
            specular,
            cutoff: super::Cutoff {
                cos_q30: COS_NEVER,
                margin_q30: 0,
                q: crate::math::I16F16::ZERO,
            },
        };
        // The cut-off at full intensity, as for a directional light of
        // intensity `Il / a`.
        let brightest =
            super::DirectionalLight::new([0.0, 0.0, 1.0], point.intensity.map(|i| i / a));
        terms.cutoff = super::Cutoff::new(shading, &terms, &brightest, m.ks, count, budget);
        let mut levels = [store_level(terms.cutoff.cos_q30); LEVELS];
        if let Budget::Lsb(e) | Budget::Split { specular: e, .. } = budget {
            let budget_q16 = (round(e * 65536.0).max(1)) as u32;
            for (j, level) in levels.iter_mut().enumerate().skip(1) {
                let s = 65536u32 >> j;
                *level = store_level(first_significant(|cos| {
                    shading.is_significant_scaled(&terms, cos, count, budget_q16, s)
                }));
            }
        }
        let q16 = |x: f32| round(x * 65536.0).clamp(0, i64::from(u32::MAX)) as u32;
        let local = Self {
            index: index as u8,
            position: point.position.map(|x| round(x * 65536.0) as i32),
            attenuation: [q16(b), q16(c)],
            spot,
            levels,
        };
        Ok((terms, local))
    }
}

/// A spot's cone for one frame: its axis in model space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameSpot {
    /// Model space.
    pub axis: Direction,
    pub cos_outer: i32,
    pub cos_inner: i32,
    pub slope: u32,
}

/// One point or spot light for one frame, in model space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameLocal {
    /// Its index among the frame's lights.
    pub index: u8,
    /// Model space, 16.16 bits.
    pub position: [i64; 3],
    /// `b / a` and `c / a` per model-space unit (the pose's scale taken in),
    /// Q16.
    pub attenuation: [u64; 2],
    /// A spot's axis, model space (zero for a point light); its cone and
    /// the cut-off levels are read from the [`LocalTerms`].
    pub axis: Direction,
}

/// The cone of light `t` for a frame, with its axis `axis` in model space.
#[inline(always)]
fn spot_of(t: &LocalTerms, axis: Direction) -> Option<FrameSpot> {
    t.spot.map(|s| FrameSpot {
        axis,
        cos_outer: s.cos_outer,
        cos_inner: s.cos_inner,
        slope: s.slope,
    })
}

/// What a frame with point or spot lights or a local viewer adds to the
/// per-frame shader.
#[derive(Clone, Debug)]
pub(crate) struct LocalFrame {
    /// The eye, model space (16.16 bits), for a local viewer.
    pub eye: Option<[i64; 3]>,
    pub lights: Vec<FrameLocal, MAX_LIGHTS>,
    /// The classifier's margin for any cut-off: its largest.
    pub margin: i32,
    /// Each directional light's cut-off (Q30): with a local viewer, also
    /// for a light opposite the viewer at infinity.
    pub cuts: [i32; MAX_LIGHTS],
}

/// A view-space point (16.16 bits) in model space (16.16 bits):
/// `pivot + R^T (v - position) / scale`.
fn point_to_model(pose: &Pose, v: [i64; 3]) -> [i64; 3] {
    let pos = pose.position.to_bits();
    let d: [i32; 3] = core::array::from_fn(|k| {
        (v[k] - i64::from(pos[k])).clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
    });
    let r = pose.rotation.transpose_apply(d);
    let scale = i64::from(pose.scale.to_bits().max(1));
    let pivot = pose.pivot.to_bits();
    core::array::from_fn(|k| i64::from(pivot[k]) + (i64::from(r[k]) << 16) / scale)
}

impl LocalFrame {
    /// The frame's local terms of `shading` at `pose`, or `None` when the
    /// lights are all directional and the viewer at infinity.
    pub(super) fn new<C: OutputColor>(shading: &Shading<C>, pose: &Pose) -> Option<Self> {
        if shading.local.is_empty() && shading.viewer == Viewer::Infinite {
            return None;
        }
        let scale = u64::from(pose.scale.to_bits().max(1) as u32);
        let mut lights = Vec::new();
        for t in &shading.local {
            let axis = t
                .spot
                .and_then(|s| pose.to_model(s.direction))
                .unwrap_or(Direction::ZERO);
            let [b, c] = t.attenuation.map(u64::from);
            let light = FrameLocal {
                index: t.index,
                position: point_to_model(pose, t.position.map(i64::from)),
                attenuation: [
                    (b * scale) >> 16,
                    ((c * scale) >> 16).saturating_mul(scale) >> 16,
                ],
                axis,
            };
            let _ = lights.push(light);
        }
        let eye = (shading.viewer == Viewer::Local).then(|| point_to_model(pose, [0, 0, 0]));
        let mut cuts = [COS_NEVER; MAX_LIGHTS];
        for (cut, terms) in cuts.iter_mut().zip(shading.lights()) {
            *cut = terms.cutoff().cos_q30();
        }
        if eye.is_none() {
            // At infinity, a light opposite the viewer has no highlight.
            let viewer = pose.viewer_in_model().unwrap_or(Direction::ZERO);
            for (cut, terms) in cuts.iter_mut().zip(shading.lights()) {
                let l = pose.to_model(terms.direction()).unwrap_or(Direction::ZERO);
                if l.halfway(viewer).is_none() {
                    *cut = COS_NEVER;
                }
            }
        }
        Some(Self {
            eye,
            lights,
            margin: shading.local_margin,
            cuts,
        })
    }
}

/// The unit vector along `v` in Q30 and `|v| 2^13`, from one reciprocal
/// square root: `v` is shifted so its largest component is in `[2^29,
/// 2^30)` (30 significant bits), its squared length (below `2^62`) taken to
/// its top 32 bits for [`InvLength`]. Each component is within `2^-26`
/// relative of exact (the reciprocal's error; the truncations are below
/// `2^-28`), and so is the length. `None` for zero. [`unit`] rounds it to
/// a Q15 [`Direction`].
#[inline]
pub(crate) fn unit30(v: [i64; 3]) -> Option<([i32; 3], u64)> {
    let max = v[0]
        .unsigned_abs()
        .max(v[1].unsigned_abs())
        .max(v[2].unsigned_abs());
    if max == 0 {
        return None;
    }
    let bits = 64 - max.leading_zeros() as i32; // 1..=64
    let sh = bits - 30;
    let s: [i64; 3] = if sh >= 0 {
        v.map(|c| c >> sh)
    } else {
        v.map(|c| c << -sh)
    };
    // Below 3 2^60; its top bits, below 3 2^30 and at least 2^28.
    let nn = s.iter().map(|&c| (c * c) as u64).sum::<u64>();
    let top = (nn >> 30) as u32;
    let inv = InvLength::coarse(top)?.refined();
    // c / |s| in Q30 = c 2^15 / sqrt(top): the cosine of a "dot" c.
    let u = s.map(|c| inv.cosine(c as i32));
    // |s| 2^13 = sqrt(top) 2^28 = cosine(top / 4) 2^15.
    let len = (inv.cosine((top >> 2) as i32).max(0) as u64) << 15;
    let len = if sh >= 0 { len << sh } else { len >> -sh };
    Some((u, len))
}

/// [`unit30`] rounded to Q15: each component within 1 unit of exact.
#[inline]
pub(crate) fn unit(v: [i64; 3]) -> Option<(Direction, u64)> {
    unit30(v).map(|(u, len)| (Direction::from_q30(u), len))
}

/// `A(d) = 1 / (1 + b d + c d^2)` in Q16 for a distance `d` (16.16 bits)
/// and `[b, c]` per unit of `d` (Q16), through one [`Reciprocal`]: within
/// `2^-28` relative plus the floor; non-increasing in `d` up to that error.
#[inline]
pub(crate) fn attenuation(d: u64, bc: [u64; 2]) -> u32 {
    let d = d.min(u64::from(u32::MAX));
    let lin = bc[0].saturating_mul(d) >> 16;
    let sq = bc[1].saturating_mul((d * d) >> 16) >> 16;
    let den = (65536u64 + lin + sq).min((1 << 31) - 1) as u32;
    (Reciprocal::new(den).ratio(1, 32) as u32).min(1 << 16)
}

/// The spot factor `S` (Q16) at `cos theta = cos_q30` (Q30).
#[inline]
pub(crate) fn spot_factor(cos_q30: i32, s: &FrameSpot) -> u32 {
    if cos_q30 <= s.cos_outer {
        return 0;
    }
    if cos_q30 >= s.cos_inner {
        return 1 << 16;
    }
    // (cos - cos_outer) < 2^31 and slope <= 2^30: the product fits.
    let t = ((u64::from((cos_q30 - s.cos_outer) as u32) * u64::from(s.slope)) >> 30).min(1 << 16);
    let t2 = (t * t) >> 16;
    ((t2 * ((3 << 16) - 2 * t)) >> 16) as u32
}

/// One triangle's local lighting: its bounding sphere, where the lights and
/// the eye are in the triangle's own fixed-point units (16.16 bits shifted
/// right by `shift`, so its vertices are within `2^14` units of the centre),
/// and each light's cut-off for it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriangleLocal {
    /// The sphere's centre, model space, 16.16 bits.
    pub origin: [i64; 3],
    /// Its radius, 16.16 bits, rounded up.
    pub radius: i64,
    /// Units: 16.16 bits `>> shift` (a left shift when negative).
    pub shift: i32,
    /// Per light (frame numbering), the cut-off for this triangle, Q30.
    pub cut: [i32; MAX_LIGHTS],
    /// Per light, `s` at the sphere's nearest point (Q16, 65536 for a
    /// directional light), rounded up.
    pub bound: [u32; MAX_LIGHTS],
    /// Per local light (the frame's order), its position in units.
    pub light: [[i64; 3]; MAX_LIGHTS],
    /// The eye in units (local viewer).
    pub eye: [i64; 3],
}

/// `isqrt(x) + 1`: an upper bound of `sqrt(x)`.
fn sqrt_up(x: u128) -> i64 {
    (x.isqrt() + 1).min(i64::MAX as u128) as i64
}

/// `sqrt(1 - x^2)` in Q30 for `x` in Q30, rounded up (at most 1).
fn complement(x: i64) -> i64 {
    let x = x.clamp(-(1 << 30), 1 << 30);
    sqrt_up((1u128 << 60).saturating_sub((x * x) as u128)).min(1 << 30)
}

/// `n / d` for `n >= 0` and `d > 0` (a ratio below 2^63): in 64 bits
/// whenever `n` fits them, as it does for every sphere of a mesh within the
/// 16.16 range. The same quotient as the 128-bit division, whose library
/// routine costs about three times the 64-bit one on a Cortex-M.
fn ratio(n: i128, d: i64) -> i64 {
    match (u64::try_from(n), u64::try_from(d)) {
        (Ok(n), Ok(d)) if d > 0 => (n / d) as i64,
        _ => (n / i128::from(d)) as i64,
    }
}

fn sub(a: [i64; 3], b: [i64; 3]) -> [i64; 3] {
    core::array::from_fn(|k| a[k] - b[k])
}

fn len2(v: [i64; 3]) -> u128 {
    v.iter()
        .map(|&c| (i128::from(c) * i128::from(c)) as u128)
        .sum()
}

impl TriangleLocal {
    /// The bounds of a triangle with model-space vertices `p` under
    /// `shader`'s lights.
    /// `terms`: the shading's point and spot lights, in the frame's order.
    pub fn new(
        shader: &PixelShader,
        local: &LocalFrame,
        terms: &[LocalTerms],
        p: [Vec3; 3],
    ) -> Self {
        let p = p.map(|v| v.to_bits().map(i64::from));
        let origin: [i64; 3] = core::array::from_fn(|k| {
            let lo = p[0][k].min(p[1][k]).min(p[2][k]);
            let hi = p[0][k].max(p[1][k]).max(p[2][k]);
            (lo + hi) >> 1
        });
        let radius = p
            .iter()
            .map(|v| sqrt_up(len2(sub(*v, origin))))
            .max()
            .unwrap_or(1);
        let max = p
            .iter()
            .flat_map(|v| sub(*v, origin))
            .map(i64::unsigned_abs)
            .max()
            .unwrap_or(0);
        let shift = (64 - max.leading_zeros() as i32 - 14).max(-14);
        let to_units = |v: [i64; 3]| -> [i64; 3] {
            let d = sub(v, origin);
            if shift >= 0 {
                d.map(|c| c >> shift)
            } else {
                d.map(|c| c << -shift)
            }
        };
        let mut tri = Self {
            origin,
            radius,
            shift,
            cut: [COS_NEVER; MAX_LIGHTS],
            bound: [1 << 16; MAX_LIGHTS],
            light: [[0; 3]; MAX_LIGHTS],
            eye: local.eye.map(to_units).unwrap_or([0; 3]),
        };
        tri.cut[..shader.lights.len()].copy_from_slice(&local.cuts[..shader.lights.len()]);
        for (k, l) in local.lights.iter().enumerate() {
            tri.light[k] = to_units(l.position);
            let d = sqrt_up(len2(sub(l.position, origin)));
            // The per-pixel distance is within 2^-10 r + 2^-12 d of exact
            // (position and length rounding): take that off too.
            let near = (d - radius - (radius >> 10) - (d >> 12) - 4).max(0) as u64;
            let mut s = attenuation(near, l.attenuation)
                .saturating_add(2)
                .min(1 << 16);
            if let Some(spot) = &spot_of(&terms[k], l.axis)
                && outside_cone(spot, sub(origin, l.position), d, radius)
            {
                s = 0;
            }
            tri.bound[usize::from(l.index)] = s;
            tri.cut[usize::from(l.index)] = if s == 0 {
                COS_NEVER
            } else {
                // The largest j with s <= 2^(16 - j).
                let j = (s.leading_zeros() as usize)
                    .saturating_sub(15)
                    .min(LEVELS - 1);
                let j = if s > (1 << 16) >> j { j - 1 } else { j };
                level_cut(terms[k].levels[j])
            };
        }
        tri
    }

    /// A point of the triangle (model space) in its units.
    pub fn units_of(&self, v: Vec3) -> [i32; 3] {
        let d = sub(v.to_bits().map(i64::from), self.origin);
        let s = self.shift;
        d.map(|c| if s >= 0 { c >> s } else { c << -s } as i32)
    }

    /// 16.16 bits of a length `len` given as `units 2^13`.
    #[inline]
    pub fn length_q16(&self, len: u64) -> u64 {
        let s = self.shift - 13;
        if s >= 0 { len << s } else { len >> -s }
    }

    /// The classifier's cone for light `i` over this triangle's sphere (see
    /// the module doc), or `None` where the bound does not apply (the light
    /// or the eye within `2 r`, a cone too wide): Blinn for that light.
    pub fn cone(
        &self,
        shader: &PixelShader,
        local: &LocalFrame,
        i: usize,
    ) -> Option<HighlightCone> {
        let cut = self.cut[i];
        if cut == COS_NEVER {
            return None;
        }
        let r = self.radius;
        // e in Q30, and L0, V0 (Q15 units) with their chords.
        let mut e: i64 = 0;
        let chord = |d: i64| -> Option<i64> {
            // sin beta = r / d <= 1/2; chord <= 1.036 sin beta (< 1.0625).
            if d < 2 * r + 2 {
                return None;
            }
            let sin = ratio(i128::from(r) << 30, d) + 1;
            Some(sin + (sin >> 4))
        };
        let l0 = match local.lights.iter().find(|l| usize::from(l.index) == i) {
            None => shader.lights[i].l,
            Some(l) => {
                let v = sub(l.position, self.origin);
                e += chord(sqrt_up(len2(v)) - 1)?;
                // Per pixel: L is within 2^-10 r / (d - r) <= 2^-10 of the
                // exact direction from the rounded position, plus Q15 rounding.
                e += (1 << 20) + (1 << 17);
                unit(v)?.0
            }
        };
        let v0 = match local.eye {
            None => shader.viewer,
            Some(eye) => {
                let v = sub(eye, self.origin);
                e += chord(sqrt_up(len2(v)) - 1)?;
                e += (1 << 20) + (1 << 17);
                unit(v)?.0
            }
        };
        let (l0, v0) = (l0.to_bits(), v0.to_bits());
        let sum: [i64; 3] = core::array::from_fn(|k| i64::from(l0[k]) + i64::from(v0[k]));
        let h0 = Direction::normalize(sum)?;
        // |L0 + V0| in Q15, less the rounding of L0 and V0 (2 units each).
        let m = sqrt_up(len2(sum)) - 1 - 4;
        if m <= 0 {
            return None;
        }
        // sin beta_H (Q30) = e / m (Q15), plus 2^-13 for the rounding of H.
        let sin_b = ratio(i128::from(e) << 15, m) + 1 + (1 << 17);
        if sin_b >= 1 << 30 {
            return None;
        }
        let c = i64::from(cut);
        let sin_g = complement(c);
        // c (1 - s^2) - sin(gamma) s, rounded down.
        let lowered = c - ((c * ((sin_b * sin_b) >> 30)) >> 30) - ((sin_g * sin_b) >> 30) - 2;
        if lowered <= 0 {
            return None;
        }
        Some(HighlightCone::new(h0, lowered as i32, local.margin))
    }
}

/// Whether the sphere (centre at `w` from the light, `|w| <= d`, radius
/// `r`) is wholly outside the spot's outer cone, with a margin of `2^-12`
/// for the per-pixel cosine's rounding: the angle from the axis to the
/// centre exceeds the outer angle plus `beta = asin(r / d)`.
fn outside_cone(spot: &FrameSpot, w: [i64; 3], d: i64, r: i64) -> bool {
    if d <= 2 * r + 2 {
        return false;
    }
    let Some((u, _)) = unit(w) else {
        return false;
    };
    // cos of the angle from the axis, Q30 (less the rounding of u).
    let cw = spot.axis.dot_wide(u.to_bits()) + (1 << 17);
    let sin_b = ratio(i128::from(r) << 30, d) + 1;
    let cos_b = complement(sin_b);
    if cw >= cos_b {
        return false; // the axis is within beta of the centre
    }
    let cwc = cw.clamp(-(1 << 30), 1 << 30);
    let sw = complement(cwc);
    // cos(angle - beta) = cw cos_b + sw sin_b, rounded up; outside when it is
    // below cos outer by the margin.
    let cos_near = ((cwc * cos_b) >> 30) + ((sw * sin_b) >> 30) + 2;
    cos_near < i64::from(spot.cos_outer) - (1 << 21)
}

impl PixelShader {
    /// Shades one pixel of a triangle `tri` under local lighting (`terms`:
    /// the shading's point and spot lights): normal `n`
    /// (a [`PixelNormal`]) at point `p` (the triangle's units). As
    /// [`Self::shade`] otherwise; `mask` bit `i` means light `i`'s specular
    /// term is evaluated (or tested) under `policy`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn shade_local(
        &self,
        local: &LocalFrame,
        terms: &[LocalTerms],
        tri: &TriangleLocal,
        n: PixelNormal,
        p: [i64; 3],
        mask: u8,
        policy: super::SpecularPolicy,
        audit_mask: Option<u8>,
        counts: &mut super::PixelCounts,
    ) -> [u32; 3] {
        let mut acc = self.ambient;
        let nn = n.length_squared();
        let Some(inv) = InvLength::coarse(nn) else {
            return self.to_codes(acc);
        };
        // V and each L in Q30, so that H = normalize(L + V) is rounded to
        // Q15 once.
        let v30 = match local.eye {
            None => self.viewer.to_q30(),
            Some(_) => unit30(sub(tri.eye, p)).map_or([0, 0, 0], |(u, _)| u),
        };
        let mut k = 0;
        // Counted by index, as in `PixelShader::diffuse`: the iterator's
        // trip count was found per pixel. Floor scene M4F -1.3%, v6-M +0.2%.
        #[allow(clippy::needless_range_loop)]
        for i in 0..self.lights.len() {
            let light = &self.lights[i];
            let (l30, s, directional) = match local.lights.get(k) {
                Some(fl) if usize::from(fl.index) == i => {
                    k += 1;
                    let (l30, len) = unit30(sub(tri.light[k - 1], p)).unwrap_or(([0; 3], 0));
                    let l = Direction::from_q30(l30);
                    let att = attenuation(tri.length_q16(len), fl.attenuation);
                    let s = match &spot_of(&terms[k - 1], fl.axis) {
                        None => att,
                        Some(spot) => {
                            let cos = -spot.axis.dot(l);
                            ((u64::from(att) * u64::from(spot_factor(cos, spot))) >> 16) as u32
                        }
                    };
                    (l30, s, false)
                }
                _ => (light.l.to_q30(), 1 << 16, true),
            };
            let l = if directional {
                light.l
            } else {
                Direction::from_q30(l30)
            };
            let dl = n.dot(l);
            let cos_l = inv.cosine_q16(dl);
            if cos_l > 0 {
                let d = (((cos_l as u32).min(1 << 16) as u64 * u64::from(s)) >> 16) as u32;
                let d = Intensity::from_bits(d);
                for (a, f) in acc.iter_mut().zip(light.diffuse) {
                    *a += d.scale(f);
                }
            }
            if mask & (1 << i) == 0 {
                continue;
            }
            let h = if directional && local.eye.is_none() {
                light.h
            } else {
                let sum = core::array::from_fn(|c| i64::from(l30[c]) + i64::from(v30[c]));
                unit(sum).map_or(Direction::ZERO, |(u, _)| u)
            };
            let cut = tri.cut[i];
            let nh = n.dot(h);
            let cos_h = match policy {
                super::SpecularPolicy::Always => {
                    let cos_h = inv.refined().cosine(nh);
                    let lit = dl > 0;
                    counts.evaluated += 1;
                    if lit && cos_h >= cut {
                        counts.significant += 1;
                        if audit_mask.is_some_and(|m| m & (1 << i) == 0) {
                            counts.significant_unclassed += 1;
                        }
                    }
                    if !lit {
                        continue;
                    }
                    cos_h
                }
                super::SpecularPolicy::EarlyOut => {
                    let coarse = inv.cosine_q16(nh);
                    if coarse < (cut >> 14) - super::COARSE_GUARD_Q16 || dl <= 0 {
                        continue;
                    }
                    let cos_h = inv.refined().cosine(nh);
                    if cos_h < cut {
                        continue;
                    }
                    counts.evaluated += 1;
                    cos_h
                }
            };
            let pw = pow_q30(cos_h.max(0) as u32, self.shininess) >> 14;
            let pw = Intensity::from_bits(((u64::from(pw) * u64::from(s)) >> 16) as u32);
            for (a, f) in acc.iter_mut().zip(light.specular) {
                *a += pw.scale(f);
            }
        }
        self.to_codes(acc)
    }
}

/// How [`classify_local`] classed one triangle for one light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LocalClass {
    /// The triangle's cut-off for the light (Q30; [`COS_NEVER`]: no pixel
    /// of it can have a significant term, e.g. wholly outside a spot's
    /// outer cone).
    pub cut_q30: i32,
    /// The bound on the light's `s` (attenuation times spot factor, Q16)
    /// over the triangle's sphere.
    pub bound_q16: u32,
    /// The cone's bound applied (the light and the eye at least `2 r` from
    /// the sphere's centre, the cone narrow enough): otherwise the triangle
    /// is Blinn for this light.
    pub bounded: bool,
    /// Some pixel may have a significant term: the triangle is Blinn for
    /// this light. `false` only when the cut-off is unreachable or the cone
    /// test says Lambert.
    pub needs_specular: bool,
}

/// The local-lighting classification the renderer runs for light `light`
/// of `shading` on one unclipped triangle (model-space vertices `positions`,
/// unit `normals`) at `pose`, with the exact classifier: for tests and
/// tools. In a frame, triangles that are clipped, small, or whose depth
/// ratio exceeds 5/4 skip it and are Blinn.
pub fn classify_local<C: OutputColor>(
    shading: &Shading<C>,
    pose: &Pose,
    positions: [Vec3; 3],
    normals: [crate::math::Normal; 3],
    light: usize,
) -> LocalClass {
    let shader = PixelShader::for_frame(shading, pose);
    let local = shader.local.clone().unwrap_or(LocalFrame {
        eye: None,
        lights: Vec::new(),
        margin: shading.local_margin,
        cuts: core::array::from_fn(|i| shader.lights.get(i).map_or(COS_NEVER, |l| l.cut)),
    });
    let tri = TriangleLocal::new(&shader, &local, &shading.local, positions);
    let cut = tri.cut[light];
    let cone = tri.cone(&shader, &local, light);
    let needs = cut != COS_NEVER
        && cone.is_none_or(|c| {
            crate::classify::TriangleNormals::new(normals)
                .needs_specular(&c, crate::classify::Test::Exact)
        });
    LocalClass {
        cut_q30: cut,
        bound_q16: tri.bound[light],
        bounded: cone.is_some(),
        needs_specular: needs,
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    #[test]
    fn unit_vectors_and_lengths_against_f64() {
        let cases: [[i64; 3]; 7] = [
            [1, 0, 0],
            [3, -4, 12],
            [1 << 40, 7, -(1 << 39)],
            [-12_345, 67_890, 3],
            [65_535, 65_535, 65_535],
            [(1 << 30) + 17, -(1 << 29), 5],
            [-1_000_000_007, 3, 999_999_999],
        ];
        for v in cases {
            let (u, len) = unit30(v).unwrap();
            let f = v.map(|c| c as f64);
            let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            for k in 0..3 {
                let exact = f[k] / n * f64::from(1u32 << 30);
                assert!(
                    (f64::from(u[k]) - exact).abs() <= 64.0 + exact.abs() * 2e-8,
                    "{v:?}: {u:?}"
                );
            }
            let l = len as f64 / 8192.0;
            assert!(
                (l - n).abs() <= n * 1e-7 + 1.0 / 8192.0,
                "{v:?}: {l} vs {n}"
            );
        }
        assert_eq!(unit30([0; 3]), None);
    }

    #[test]
    fn ratio_is_the_128_bit_quotient() {
        let mut next = crate::math::xorshift64(0x9E37_79B9_7F4A_7C15);
        for _ in 0..10_000 {
            let bits = next();
            let n = i128::from(bits >> (bits % 64)) << (bits % 40);
            let d = (next() >> (1 + bits % 63)).max(1) as i64;
            if n / i128::from(d) < 1 << 63 {
                assert_eq!(ratio(n, d) as i128, n / i128::from(d), "{n} / {d}");
            }
        }
        // Past 64 bits: the 128-bit division.
        assert_eq!(ratio(i128::from(u64::MAX) + 10, 1 << 40), 1 << 24);
    }

    #[test]
    fn attenuation_and_spot_factor() {
        assert!(attenuation(0, [0, 0]) >= 65535);
        // 1 / (1 + 0.5 d + 0.25 d^2) at d = 2: 1/3.
        let a = attenuation(2 << 16, [1 << 15, 1 << 14]);
        assert!((f64::from(a) / 65536.0 - 1.0 / 3.0).abs() < 2e-5, "{a}");
        let far = attenuation(u64::MAX, [1 << 16, 1 << 16]);
        assert!(far <= 2, "{far}");
        let s = FrameSpot {
            axis: Direction::PLUS_Z,
            cos_outer: 1 << 29,
            cos_inner: 3 << 28,
            slope: ((1u64 << 46) / (1 << 28)) as u32,
        };
        assert_eq!(spot_factor(1 << 29, &s), 0);
        assert_eq!(spot_factor(3 << 28, &s), 1 << 16);
        // Halfway: t = 1/2, smoothstep 1/2.
        assert_eq!(spot_factor((1 << 29) + (1 << 27), &s), 1 << 15);
    }
}
