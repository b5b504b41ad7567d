//! The triangle path of a frame with point or spot lights or a local viewer
//! (`crate::shade::local`): per triangle its bounding sphere and each
//! light's cut-off for it, the tier per mode with the cones for `H`, and a
//! span loop that interpolates the surface point with the normal.
//!
//! A frame takes this path or the directional one as a whole (one test per
//! triangle, in [`Frame::draw_triangle`]): the directional path's code is
//! not touched.

use crate::classify::{Test, TriangleNormals};
use crate::clip::{MAX_CLIPPED, clip_triangle_in_model};
use crate::math::{Normal, Vec3};
use crate::mesh::Triangle;
use crate::raster::{PositionPlane, RasterTriangle, direction_error_holds};
use crate::shade::local::{LocalFrame, LocalTerms, TriangleLocal};
use crate::shade::{PixelCounts, PixelShader, ShadingMode};
use crate::stats::Stats;
use crate::target::{BandBuffer, OutputColor};
use crate::transform::Outcode;

use super::bands::BandRange;
use super::counting::{count_pixels, count_significant};
use super::memo::ClassMemo;
use super::tiers::{CLASSIFY_MIN_AREA2, Classes, draw_gouraud, halfway, specular_policy};
use super::triangle::Visited;
use super::{Frame, RenderOptions};

impl<C: OutputColor> Frame<'_, '_, C> {
    /// [`Self::visit`] and the drawing of its pieces, for a frame with local
    /// lighting `local` (classified through `memo` as there). Out of line
    /// (unlike `visit`, which is inlined into the directional path's
    /// triangle walk): its bounds, planes and clipping buffers stay out of
    /// that walk's stack frame.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub(super) fn draw_local(
        &self,
        tri: &Triangle,
        clip_bits: Outcode,
        band: &BandRange,
        memo: Option<ClassMemo<'_>>,
        buffer: &mut BandBuffer<'_, C>,
        stats: &mut Stats,
        local: &LocalFrame,
    ) -> Visited {
        let idx = tri.map(usize::from);
        let normals = idx.map(|i| self.mesh.normals()[i]);
        let positions = idx.map(|i| self.mesh.positions()[i]);
        // The triangle's local terms, built only once it is known to be
        // drawn (clipped, or past the set-up's cull).
        let lit = || TriangleLocal::new(&self.shader, local, self.local_terms, positions);
        let draw = |lit: &TriangleLocal,
                    raster: &RasterTriangle,
                    classes: Classes,
                    plane: &PositionPlane,
                    stats: &mut Stats,
                    buffer: &mut BandBuffer<'_, C>| {
            rasterize_local(
                &self.shader,
                local,
                self.local_terms,
                lit,
                &self.options,
                stats,
                raster,
                plane,
                classes,
                buffer,
                band.y0,
                band.rows,
            );
        };
        if !clip_bits.is_none() {
            let lit = lit();
            let mut model = heapless::Vec::<[i32; 3], MAX_CLIPPED>::new();
            let poly = clip_triangle_in_model(
                &self.transform,
                positions,
                normals.map(Normal::to_i32),
                clip_bits,
                &mut model,
            );
            let home = match poly.iter().map(|v| v.y).min() {
                Some(y) if poly.len() >= 3 => band.is_home(y),
                _ => band.y0 == 0,
            };
            let classes = self.classify_local(normals, None, 0, &lit, local, None);
            let mut rasterized = false;
            for i in 1..poly.len().saturating_sub(1) {
                let piece = [poly[0], poly[i], poly[i + 1]];
                if let Ok(raster) = RasterTriangle::new(&piece, self.viewport) {
                    let p = [0, i, i + 1].map(|k| {
                        lit.units_of(Vec3::from_bits(model[k][0], model[k][1], model[k][2]))
                    });
                    let plane = PositionPlane::new(p, piece.map(|v| v.inv_w));
                    rasterized = true;
                    draw(&lit, &raster, classes, &plane, stats, buffer);
                }
            }
            return Visited {
                rasterized,
                clipped: true,
                tier: rasterized.then(|| classes.tier()),
                home: Some(home),
                missed_centres: false,
            };
        }
        let corners = self.mesh_corners(idx);
        let pv = corners.projected;
        let raster = match RasterTriangle::new(&corners, self.viewport) {
            Ok(raster) => raster,
            Err(why) => return Visited::culled(why),
        };
        let lit = lit();
        let inv_w = pv.map(|v| v.inv_w);
        let classes = self.classify_local(
            normals,
            Some(inv_w),
            raster.area2(),
            &lit,
            local,
            memo.map(|m| (m, tri)),
        );
        let plane = PositionPlane::new(
            positions.map(|p| lit.units_of(p)),
            pv.map(|v| i32::from(v.inv_w)),
        );
        draw(&lit, &raster, classes, &plane, stats, buffer);
        Visited {
            rasterized: true,
            clipped: false,
            tier: Some(classes.tier()),
            home: None,
            missed_centres: false,
        }
    }

    /// Whether [`Self::draw_local`] classes `tri` Blinn for some light
    /// (`clipped`: it crosses a clip plane; `area2` that of its raster, for
    /// an unclipped one), for [`Self::draw_coverage`].
    pub(super) fn local_mask(
        &self,
        tri: &Triangle,
        local: &LocalFrame,
        clipped: bool,
        area2: i32,
    ) -> u8 {
        let idx = tri.map(usize::from);
        let normals = idx.map(|i| self.mesh.normals()[i]);
        let lit = TriangleLocal::new(
            &self.shader,
            local,
            self.local_terms,
            idx.map(|i| self.mesh.positions()[i]),
        );
        let inv_w = (!clipped).then(|| idx.map(|i| self.vertices[i].inv_w));
        self.classify_local(normals, inv_w, area2, &lit, local, None)
            .mask
    }

    /// [`Self::classify`] under local lighting: the same tiers per mode, the
    /// classifier run with each light's cone for `H` over the triangle's
    /// sphere (`TriangleLocal::cone`; Blinn for a light where it does not
    /// apply), and each light live only where its cut-off for this
    /// triangle is reachable. The Gouraud tier only without point or spot
    /// lights (the viewer does not enter the diffuse term).
    #[allow(clippy::too_many_arguments)]
    fn classify_local(
        &self,
        normals: [Normal; 3],
        inv_w: Option<[u16; 3]>,
        area2: i32,
        lit: &TriangleLocal,
        local: &LocalFrame,
        memo: Option<(ClassMemo<'_>, &Triangle)>,
    ) -> Classes {
        let lights = &self.shader.lights;
        let all = ((1u16 << lights.len()) - 1) as u8;
        let live = (0..lights.len())
            .filter(|&i| lit.cut[i] != crate::shade::COS_NEVER)
            .fold(0u8, |m, i| m | 1 << i);
        let fallback = inv_w.is_none_or(|w| !direction_error_holds(w));
        let classes = |mask, audit| Classes {
            mask,
            audit,
            gouraud: None,
        };
        let run = |tri: &TriangleNormals, test: Test| -> u8 {
            if fallback {
                return live;
            }
            (0..lights.len())
                .filter(|&i| live & (1 << i) != 0)
                .filter(|&i| match lit.cone(&self.shader, local, i) {
                    None => true,
                    Some(cone) => tri.needs_specular(&cone, test),
                })
                .fold(0u8, |m, i| m | 1 << i)
        };
        match self.options.mode {
            ShadingMode::Blinn => classes(
                all,
                self.options
                    .audit
                    .then(|| run(&TriangleNormals::new(normals), Test::Exact)),
            ),
            ShadingMode::Lambert => classes(0, None),
            ShadingMode::Cutoff => classes(live, None),
            ShadingMode::Adaptive if inv_w.is_some() && area2 < CLASSIFY_MIN_AREA2 => {
                classes(live, None)
            }
            ShadingMode::Adaptive => self.adaptive_classes(
                normals.each_ref(),
                inv_w,
                area2,
                live,
                local.lights.is_empty(),
                memo,
                (|| 0, |tri| run(tri, Test::Exact)),
            ),
            ShadingMode::Paper => {
                classes(run(&TriangleNormals::new(normals), Test::EdgesOnly), None)
            }
        }
    }
}

/// [`super::tiers::rasterize`] under local lighting: the Gouraud tier as
/// there, the per-pixel tiers through [`PixelShader::shade_local`] (with no
/// specular work where the mask is empty and nothing is audited).
#[allow(clippy::too_many_arguments)]
fn rasterize_local<C: OutputColor>(
    shader: &PixelShader,
    local: &LocalFrame,
    terms: &[LocalTerms],
    lit: &TriangleLocal,
    options: &RenderOptions<C>,
    stats: &mut Stats,
    raster: &RasterTriangle,
    plane: &PositionPlane,
    classes: Classes,
    band: &mut BandBuffer<'_, C>,
    y0: i32,
    rows: i32,
) {
    let policy = specular_policy(options.mode);
    let mut counts = PixelCounts::default();
    let tint = options.tier_tint;
    let shaded = if let Some((codes, shift)) = classes.gouraud {
        draw_gouraud(raster, codes, shift, tint, band, y0, rows, stats)
    } else {
        let tint = tint.map(|t| {
            if classes.mask == 0 && classes.audit.is_none() {
                t.lambert.to_codes()
            } else {
                t.blinn.to_codes()
            }
        });
        raster.rasterize_local(band, y0, rows, plane, |(n, p)| {
            let codes = shader.shade_local(
                local,
                terms,
                lit,
                n,
                p,
                classes.mask,
                policy,
                classes.audit,
                &mut counts,
            );
            C::from_codes(match tint {
                None => codes,
                Some(t) => halfway(codes, t),
            })
        })
    };
    count_significant(stats, &counts);
    count_pixels(
        stats,
        shader.lights.len() as u32,
        shaded,
        classes.mask,
        &counts,
    );
}
