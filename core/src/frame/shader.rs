//! The per-frame shader: the lights rotated into model space, each with its
//! half vector, cut-off and highlight cone, plus the material's terms.
//!
//! This belongs with [`PixelShader`] in `shade` (a constructor there); it is
//! kept here, in one function, until it moves.

use heapless::Vec;

use crate::classify::HighlightCone;
use crate::math::normalize_q15;
use crate::shade::{Cutoff, FrameLight, MAX_LIGHTS, PixelShader, Shading};
use crate::target::OutputColor;
use crate::transform::Pose;

/// The shader of one frame of `shading` at `pose`: for each light, `L` in
/// model space and the half vector `H = normalize(L + V)` towards the
/// viewer `V` (a light exactly opposite the viewer, `L = -V`, has no half
/// vector and never a highlight).
pub(super) fn frame_shader<C: OutputColor>(shading: &Shading<C>, pose: &Pose) -> PixelShader {
    let viewer = pose.viewer_in_model().unwrap_or([0, 0, 0]);
    let mut lights = Vec::<FrameLight, MAX_LIGHTS>::new();
    for terms in shading.lights() {
        let l = pose.to_model(terms.direction()).unwrap_or([0, 0, 0]);
        let sum = core::array::from_fn(|k| i64::from(l[k]) + i64::from(viewer[k]));
        // L = -V: no half vector, no highlight from this light.
        let (h, cut) = match normalize_q15(sum) {
            Some(h) => (h, terms.cutoff().cos_q30()),
            None => ([0, 0, 0], Cutoff::NEVER),
        };
        let light = FrameLight {
            l,
            h,
            diffuse: terms.diffuse,
            specular: terms.specular,
            cut,
            cone: HighlightCone::new(h, cut, terms.cutoff().margin_q30()),
        };
        // Shading holds at most MAX_LIGHTS lights.
        let _ = lights.push(light);
    }
    PixelShader {
        ambient: shading.ambient,
        lights,
        shininess: shading.shininess(),
        max_code: C::MAX_CODE,
        gouraud: shading.gouraud,
    }
}
