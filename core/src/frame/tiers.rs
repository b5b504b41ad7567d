//! Choosing each triangle's tier per mode: which lights its pixels evaluate
//! the specular term for (the classifier call), whether it is shaded
//! Gouraud, and drawing a piece with its tier's inner loop.

use crate::classify::{Test, TriangleNormals};
use crate::math::Normal;
use crate::mesh::Triangle;
use crate::raster::{EXACT_WEIGHTS_AREA2, RasterTriangle, direction_error_holds};
use crate::shade::{PixelCounts, PixelShader, ShadingMode, SpecularPolicy};
use crate::stats::Stats;
use crate::target::{BandBuffer, OutputColor};

use super::counting::{count_pixels, count_significant};
use super::memo::{ClassMemo, MemoSlot, Memoized};
use super::{Frame, RenderOptions, TierTint};

/// In adaptive mode, the least doubled area (sub-pixels^2) of a triangle
/// that is classified: 2 x 8 pixels^2, measured on the firmware's scenes
/// (see `firmware/README.md`). Smaller ones use the per-pixel early-out.
pub const CLASSIFY_MIN_AREA2: i32 = 2 * 8 * 256;

/// How one triangle is shaded, per light.
#[derive(Clone, Copy, Debug)]
pub(super) struct Classes {
    /// Lights whose specular term the pixels evaluate (or test).
    pub mask: u8,
    /// Lights the exact classifier calls Blinn, when auditing.
    pub audit: Option<u8>,
    /// For a triangle of the Gouraud tier: its vertex codes and their
    /// fraction bits.
    pub gouraud: Option<([[i32; 3]; 3], u32)>,
}

impl Classes {
    /// What the counters keep of these classes.
    #[inline(always)]
    pub fn tier(&self) -> Tier {
        Tier {
            specular: self.mask != 0,
            gouraud: self.gouraud.is_some(),
        }
    }
}

/// The tier a drawn triangle was shaded in, for [`super::counting`]: the
/// two bits of its [`Classes`] the counters read (the classes themselves,
/// with the Gouraud codes, are 44 bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Tier {
    /// Some light's specular term is evaluated or tested.
    pub specular: bool,
    /// Shaded Gouraud.
    pub gouraud: bool,
}

impl<C: OutputColor> Frame<'_, '_, C> {
    /// Which lights each pixel of a triangle with these normals evaluates,
    /// and whether it is shaded Gouraud. `inv_w`: the perspective weights of
    /// an unclipped triangle; `None` for a clipped one. A clipped triangle,
    /// or one whose depth ratio exceeds 5/4, is classed Blinn: the
    /// classifier's margin assumes the rasterizer's `DIRECTION_ERROR`, which
    /// holds for neither (`raster::direction_error_holds`). `area2`: twice
    /// its area, sub-pixels^2.
    ///
    /// In adaptive mode a triangle of fewer than [`CLASSIFY_MIN_AREA2`]
    /// sub-pixels^2 is not classified: like every triangle in cutoff mode,
    /// its pixels run the per-pixel early-out, which on a few pixels costs
    /// less than the per-triangle test and the Gouraud set-up would save.
    /// Larger ones below [`EXACT_WEIGHTS_AREA2`] can be shaded Gouraud.
    ///
    /// Inlined into the visit: most calls (every one outside adaptive mode,
    /// and the small triangles in it) decide in a few compares, and the
    /// exact test ([`TriangleNormals::needs_specular`]) and the Gouraud
    /// codes stay out of line. Measured at 9b83081: 0.5-1.2% fewer
    /// instructions a frame in adaptive mode, 3% in the micro:bit's cutoff
    /// mode, for 80-140 B more stack.
    ///
    /// `memo`: the frame's [`ClassMemo`] and the triangle, if the frame has
    /// one (see [`Self::adaptive_classes`]).
    #[inline(always)]
    pub(super) fn classify(
        &self,
        normals: [&Normal; 3],
        inv_w: Option<[u16; 3]>,
        area2: i32,
        memo: Option<(ClassMemo<'_>, &Triangle)>,
    ) -> Classes {
        let lights = &self.shader.lights;
        let all = ((1u16 << lights.len()) - 1) as u8;
        let live = self.shader.live;
        let classes = |mask, audit| Classes {
            mask,
            audit,
            gouraud: None,
        };
        // The fallback is tested here, not before the match: most calls
        // never run the classifier.
        let run = |tri: &TriangleNormals, test: Test| -> u8 {
            if inv_w.is_none_or(|w| !direction_error_holds(w)) {
                return live;
            }
            lights
                .iter()
                .enumerate()
                .filter(|(i, l)| live & (1 << i) != 0 && tri.needs_specular(&l.cone, test))
                .fold(0u8, |m, (i, _)| m | 1 << i)
        };
        match self.options.mode {
            ShadingMode::Blinn => classes(
                all,
                self.options
                    .audit
                    .then(|| run(&TriangleNormals::new(copied(normals)), Test::Exact)),
            ),
            ShadingMode::Lambert => classes(0, None),
            ShadingMode::Cutoff => classes(live, None),
            ShadingMode::Adaptive if inv_w.is_some() && area2 < CLASSIFY_MIN_AREA2 => {
                classes(live, None)
            }
            ShadingMode::Adaptive => {
                let sure = || sure_blinn(&self.shader, live, normals);
                self.adaptive_classes(
                    normals,
                    inv_w,
                    area2,
                    live,
                    true,
                    memo,
                    (sure, |tri| run(tri, Test::Exact)),
                )
            }
            ShadingMode::Paper => classes(
                run(&TriangleNormals::new(copied(normals)), Test::EdgesOnly),
                None,
            ),
        }
    }

    /// The adaptive tier of a triangle large enough to classify, for both
    /// paths: `run` is the exact test (the lights of `live` whose specular
    /// term some pixel needs), and `sure` its cheap half (lights that some
    /// vertex is within the cut-off of for certain, which `run` would name
    /// too; when that is every live light, `run` and the `TriangleNormals`
    /// it needs are skipped). A triangle that needs none for any light
    /// is shaded Gouraud if `gouraud_allowed`, `inv_w` (unclipped) and
    /// its area qualify and the tier's bound holds. Through `memo` (the
    /// frame's memo and the triangle) when there is one: a triangle
    /// classified in an earlier band takes its tier from there, with no
    /// exact test (a Gouraud one computes its vertex codes again, but not
    /// its bound); one with a mix of Blinn and Lambert lights is classified
    /// again.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn adaptive_classes(
        &self,
        normals: [&Normal; 3],
        inv_w: Option<[u16; 3]>,
        area2: i32,
        live: u8,
        gouraud_allowed: bool,
        memo: Option<(ClassMemo<'_>, &Triangle)>,
        (sure, run): (impl Fn() -> u8, impl Fn(&TriangleNormals) -> u8),
    ) -> Classes {
        let memo = memo.map(|(m, tri)| m.slot(self.mesh.triangles(), tri));
        let gouraud_codes = |tri: &TriangleNormals| match inv_w {
            Some(w) if gouraud_allowed && area2 < EXACT_WEIGHTS_AREA2 => {
                self.shader.gouraud_codes(copied(normals), tri.min_dot(), w)
            }
            _ => None,
        };
        let (mask, gouraud) = match memo.map_or(Memoized::Unknown, MemoSlot::get) {
            Memoized::Blinn => (live, None),
            Memoized::Lambert => (0, None),
            Memoized::Gouraud => (0, self.shader.gouraud_codes_again(copied(normals))),
            Memoized::Unknown => {
                let (mask, gouraud) = if live != 0 && sure() == live {
                    (live, None)
                } else {
                    let tri = TriangleNormals::new(copied(normals));
                    let mask = run(&tri);
                    (mask, if mask == 0 { gouraud_codes(&tri) } else { None })
                };
                if let Some(slot) = memo {
                    slot.set(match (mask, gouraud) {
                        (0, Some(_)) => Memoized::Gouraud,
                        (0, None) => Memoized::Lambert,
                        (m, _) if m == live => Memoized::Blinn,
                        _ => Memoized::Unknown,
                    });
                }
                (mask, gouraud)
            }
        };
        Classes {
            mask,
            audit: None,
            gouraud,
        }
    }
}

/// A triangle's vertex normals, copied out of the mesh: the classifier
/// takes them by reference and copies them only where a test reads them
/// (most pieces are decided without them, and the cheap Blinn test reads
/// them in place). Written out: as `normals.map(..)` it stayed a call on
/// the x86-64 host, where it cost adaptive frames 0.1% of their
/// instructions.
#[inline(always)]
fn copied(normals: [&Normal; 3]) -> [Normal; 3] {
    [*normals[0], *normals[1], *normals[2]]
}

/// The lights of `live` whose cut-off some vertex of a triangle with these
/// `normals` is within for certain
/// ([`crate::classify::HighlightCone::has_vertex_within`]): Blinn for those
/// lights, with no exact test. Out of line, as the exact test is.
#[inline(never)]
fn sure_blinn(shader: &PixelShader, live: u8, normals: [&Normal; 3]) -> u8 {
    shader
        .lights
        .iter()
        .enumerate()
        .filter(|(i, l)| live & (1 << i) != 0 && l.cone.has_vertex_within(normals))
        .fold(0u8, |m, (i, _)| m | 1 << i)
}

/// Rasterizes one piece of a triangle into `band` and adds what it did to
/// `stats`. The tiers get their own inner loops: Gouraud pixels step colour
/// codes, Lambert pixels do no specular work at all. The Lambert and the
/// early-out Blinn loops have a copy for a frame of one light
/// ([`PixelShader::one_light`]), whose loops over the lights unroll: at
/// 83e839b, adaptive -3.6% (demo M4F) and -2.8% (peer v6-M) a frame, cutoff
/// up to -6.1%, for 8.5 KB of flash.
#[allow(clippy::too_many_arguments)]
pub(super) fn rasterize<C: OutputColor>(
    shader: &PixelShader,
    options: &RenderOptions<C>,
    stats: &mut Stats,
    raster: &RasterTriangle,
    classes: &Classes,
    band: &mut BandBuffer<'_, C>,
    y0: i32,
    rows: i32,
) {
    let policy = specular_policy(options.mode);
    let mut counts = PixelCounts::default();
    // The overlay (`RenderOptions::tier_tint`): off, no tier's loop changes.
    let tint = options.tier_tint;
    let shaded = if let Some((codes, shift)) = classes.gouraud {
        draw_gouraud(raster, codes, shift, tint, band, y0, rows, stats)
    } else if classes.mask == 0 && classes.audit.is_none() {
        let lights = &shader.lights;
        match (tint.map(|t| t.lambert.to_codes()), shader.one_light()) {
            (None, Some(one)) => raster.rasterize(band, y0, rows, |n| {
                C::from_codes(shader.shade_lambert(one, n))
            }),
            (None, None) => raster.rasterize(band, y0, rows, |n| {
                C::from_codes(shader.shade_lambert(lights, n))
            }),
            (Some(t), _) => raster.rasterize(band, y0, rows, |n| {
                C::from_codes(halfway(shader.shade_lambert(lights, n), t))
            }),
        }
    } else if policy == SpecularPolicy::EarlyOut && classes.audit.is_none() && tint.is_none() {
        // The Blinn tier of cutoff and adaptive frames, with no audit and
        // no overlay, in its own copy, where the policy and the audit are
        // constants that the shader's per-light loop folds. Measured at
        // 1031078 (`firmware/ablation.sh`, two build paths): adaptive per
        // frame, demo M4F -2.3%, peer M4F -1.7%, v6-M -0.3% to -0.7%;
        // cutoff gains more. The point-light loop done so cost +13%.
        let mask = classes.mask;
        let early_out = SpecularPolicy::EarlyOut;
        match shader.one_light() {
            Some(one) => raster.rasterize(band, y0, rows, |n| {
                C::from_codes(shader.shade(one, n, mask, early_out, None, &mut counts))
            }),
            None => raster.rasterize(band, y0, rows, |n| {
                C::from_codes(shader.shade(&shader.lights, n, mask, early_out, None, &mut counts))
            }),
        }
    } else {
        let tint = tint.map(|t| t.blinn.to_codes());
        let shaded = raster.rasterize(band, y0, rows, |n| {
            let lights = &shader.lights;
            let codes = shader.shade(lights, n, classes.mask, policy, classes.audit, &mut counts);
            C::from_codes(match tint {
                None => codes,
                Some(t) => halfway(codes, t),
            })
        });
        // The only loop here whose policy or audit counts significant terms.
        count_significant(stats, &counts);
        shaded
    };
    count_pixels(
        stats,
        shader.lights.len() as u32,
        shaded,
        classes.mask,
        &counts,
    );
}

/// How a frame in `mode` treats the specular terms of its Blinn-tier pixels.
#[inline(always)]
pub(super) fn specular_policy(mode: ShadingMode) -> SpecularPolicy {
    if mode == ShadingMode::Blinn {
        SpecularPolicy::Always
    } else {
        SpecularPolicy::EarlyOut
    }
}

/// Draws a Gouraud-tier piece from its vertex codes (`shift` fraction
/// bits), tinted if the overlay is on, and counts its pixels; returns them.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn draw_gouraud<C: OutputColor>(
    raster: &RasterTriangle,
    mut codes: [[i32; 3]; 3],
    shift: u32,
    tint: Option<TierTint<C>>,
    band: &mut BandBuffer<'_, C>,
    y0: i32,
    rows: i32,
    stats: &mut Stats,
) -> u32 {
    if let Some(t) = tint {
        // Blending is linear: tint the vertex codes, not each pixel.
        let t = t.gouraud.to_codes().map(|c| (c << shift) as i32);
        codes = codes.map(|v| core::array::from_fn(|ch| (v[ch] + t[ch]) / 2));
    }
    let blend = raster.gouraud_blend(codes, shift);
    let shaded = raster.rasterize_gouraud(band, y0, rows, &blend, shift);
    stats.pixels_gouraud += shaded;
    shaded
}

/// The overlay's 50/50 blend of a pixel's codes with a tint's.
#[inline(always)]
pub(super) fn halfway(codes: [u32; 3], tint: [u32; 3]) -> [u32; 3] {
    core::array::from_fn(|ch| (codes[ch] + tint[ch]) / 2)
}
