//! Which triangles a frame classes Blinn, for the live window's overlay.
//!
//! The core counts the classes ([`glisten::Stats::triangles_blinn`]) but
//! does not report them per triangle, so this module repeats the frame's
//! decision with the core's public pieces: the exact classifier
//! ([`glisten::classify`]), the lights' cut-offs and margins from the
//! [`Shading`], the half vectors in model space from the [`Pose`], and the
//! projected vertices of the vertex pass. As in the core, a triangle that is
//! clipped, or whose depth ratio exceeds 2, is classed Blinn for every light
//! with a cut-off (the classifier's margin does not cover it); in blinn and
//! cutoff modes every triangle counts as Blinn, in lambert mode none.

use glisten::classify::{HighlightCone, Test, TriangleNormals};
use glisten::math::normalize_q15;
use glisten::shade::Cutoff;
use glisten::transform::Outcode;
use glisten::{Mesh, OutputColor, Pose, ProjectedVertex, Shading, ShadingMode};

/// For each triangle of `mesh`, whether the frame at `pose` in `mode` classes
/// it Blinn; `vertices` is that frame's vertex pass. Triangles outside the
/// view are `false`.
pub fn blinn_triangles<C: OutputColor>(
    mesh: &Mesh<'_>,
    shading: &Shading<C>,
    pose: &Pose,
    vertices: &[ProjectedVertex],
    mode: ShadingMode,
) -> Vec<bool> {
    let viewer = pose.viewer_in_model().unwrap_or([0; 3]);
    let cones: Vec<Option<HighlightCone>> = shading
        .lights()
        .iter()
        .map(|terms| {
            let l = pose.to_model(terms.direction()).unwrap_or([0; 3]);
            let sum = std::array::from_fn(|k| i64::from(l[k]) + i64::from(viewer[k]));
            let cut = terms.cutoff().cos_q30();
            match normalize_q15(sum) {
                Some(h) if cut != Cutoff::NEVER => {
                    Some(HighlightCone::new(h, cut, terms.cutoff().margin_q30()))
                }
                _ => None,
            }
        })
        .collect();
    let test = match mode {
        ShadingMode::Blinn | ShadingMode::Cutoff => return vec![true; mesh.triangle_count()],
        ShadingMode::Lambert => return vec![false; mesh.triangle_count()],
        ShadingMode::Adaptive => Test::Exact,
        ShadingMode::Paper => Test::EdgesOnly,
    };
    mesh.triangles()
        .iter()
        .map(|tri| {
            let pv = tri.map(|i| vertices[usize::from(i)]);
            let and = pv[0].outcode.0 & pv[1].outcode.0 & pv[2].outcode.0;
            let or = pv[0].outcode.0 | pv[1].outcode.0 | pv[2].outcode.0;
            if and & Outcode::REJECT != 0 {
                return false;
            }
            let lo = pv.iter().map(|v| v.inv_w).min().unwrap_or(0);
            let hi = pv.iter().map(|v| v.inv_w).max().unwrap_or(0);
            let fallback = or & Outcode::CLIP != 0 || u32::from(hi) > 2 * u32::from(lo);
            let live = cones.iter().flatten();
            if fallback {
                return live.count() > 0;
            }
            let normals = TriangleNormals::new(tri.map(|i| mesh.normals()[usize::from(i)]));
            live.into_iter()
                .any(|cone| normals.needs_specular(cone, test))
        })
        .collect()
}
