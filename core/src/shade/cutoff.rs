//! The cut-off of one material and light ([`Cutoff`]), found once, when the
//! [`Shading`] is built, by bisection over the shader's own [`pow_q30`]; and
//! the classifier's margin around it. See the module doc of
//! [`crate::shade`] for the budget it keeps.

use micromath::F32Ext;

use super::{Budget, DirectionalLight, LightTerms, Shading};
use crate::math::I16F16;
use crate::math::Q30_ONE;
use crate::math::float::{round, sqrt};
use crate::math::pow::pow_q30;
use crate::target::OutputColor;

/// The cut-off of one material and light: which computed cosines give a
/// significant specular term. See the module doc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cutoff {
    /// Smallest Q30 cosine with a significant term; [`COS_NEVER`] when
    /// even `cos = 1` is below the budget (for example `ks = 0`).
    pub(crate) cos_q30: i32,
    /// What the classifier subtracts from the cut-off to cover the
    /// renderer's per-pixel rounding, Q30 (see `margin_q30`).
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
    /// Smallest Q30 cosine whose specular term is significant, or
    /// [`COS_NEVER`].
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

    /// The cut-off of `terms`, one light of `shading` (`light` as given,
    /// `ks` the material's), with `lights` lights sharing the budget: the
    /// smallest Q30 cosine whose term is significant, by bisection over the
    /// shader's own [`pow_q30`] (see the module doc of [`crate::shade`]).
    #[allow(clippy::float_arithmetic)] // set-up, once per light
    pub(super) fn new<C: OutputColor>(
        shading: &Shading<C>,
        terms: &LightTerms,
        light: &DirectionalLight,
        ks: f32,
        lights: u32,
        budget: Budget,
    ) -> Self {
        let n = shading.shininess;
        let (q, cos_q30) = match budget {
            Budget::Lsb(e) | Budget::Split { specular: e, .. } => {
                let budget_q16 = (round(e * 65536.0).max(1)) as u32;
                // q = log2(max over channels of Il ks (2^bits - 1), times k / E).
                let scale = (0..3).fold(0f32, |a, ch| {
                    a.max(light.intensity[ch] * ks * C::MAX_CODE[ch] as f32)
                });
                let q = F32Ext::log2((scale * lights as f32 / e).max(1e-30));
                let cos =
                    first_significant(|c| shading.is_significant(terms, c, lights, budget_q16));
                (q, cos)
            }
            Budget::ExplicitQ(q) => {
                let threshold = round(exp2(30.0 - q)).max(1) as u32;
                (q, first_significant(|c| pow_q30(c as u32, n) >= threshold))
            }
        };
        let margin = if cos_q30 == COS_NEVER {
            0
        } else {
            margin_q30(cos_q30 as f32 / Q30_ONE as f32)
        };
        Self {
            cos_q30,
            margin_q30: margin,
            q: I16F16::saturating_from_num(q),
        }
    }
}

/// 1.0 as a Q30 cosine, for callers comparing with [`Cutoff::cos_q30`].
pub const COS_ONE: i32 = Q30_ONE as i32;

/// The [`Cutoff::cos_q30`] of a light whose specular term never reaches the
/// budget (for example `ks = 0`): above every Q30 cosine.
pub const COS_NEVER: i32 = i32::MAX;

/// The classifier's margin for cut-off `c`: a direction off by a chord `e`
/// changes `n.H` by at most `e sin(gamma) + e^2/2`, and at the pixels that
/// matter (cosine between `c - 2e` and `c`) `sin(gamma) <= sqrt(1 - (c - 2e)^2)`;
/// plus the refined reciprocal square root's `2^-26` and 2 units of rounding.
/// About `e sin(gamma_n)`: the cone widens by `e` = 0.11 degrees at most.
#[allow(clippy::float_arithmetic)] // set-up, once per light
pub(super) fn margin_q30(c: f32) -> i32 {
    let e = crate::raster::DIRECTION_ERROR;
    let lo = (c - 2.0 * e).max(0.0);
    let sin = sqrt(1.0 - lo * lo);
    let m = e * sin + e * e + 1.0 / 67_108_864.0;
    (round(m * Q30_ONE as f32) + 2) as i32
}

/// `2^x` for `x` in `[0, 31)`: the integer part exactly, the fraction by its
/// Taylor series `e^(f ln 2)` to the 9th power (relative error below 1e-7).
#[allow(clippy::float_arithmetic)] // set-up, once per light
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
/// [`pow_q30`]), or [`COS_NEVER`] if even `c = 1` is not.
pub(super) fn first_significant(significant: impl Fn(i32) -> bool) -> i32 {
    let (mut lo, mut hi) = (0i32, Q30_ONE as i32);
    if !significant(hi) {
        return COS_NEVER;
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
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;
    use crate::math::pow::MAX_SHININESS;
    use crate::shade::{Lighting, Material};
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
        assert_eq!(s.lights()[0].cutoff().cos_q30(), COS_NEVER);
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
