//! The counters, in one place: each triangle once, in its home band
//! ([`count_triangle`]), and each rasterized piece's pixels
//! ([`count_pixels`]). See [`Stats`] for what each counter means.

use crate::shade::{PixelCounts, ShadingMode};
use crate::stats::Stats;

use super::triangle::Visited;

/// Counts a triangle in its home band: culled if no piece of it was
/// rasterized, else rasterized (and clipped), in the Blinn or the Lambert
/// tier (and of those, Gouraud).
pub(super) fn count_triangle(stats: &mut Stats, mode: ShadingMode, visited: Visited) {
    if !visited.rasterized {
        stats.triangles_culled += 1;
        return;
    }
    stats.triangles_rasterized += 1;
    stats.triangles_clipped += u32::from(visited.clipped);
    let blinn = match mode {
        ShadingMode::Blinn | ShadingMode::Cutoff => true,
        ShadingMode::Lambert => false,
        ShadingMode::Adaptive | ShadingMode::Paper => visited.classes.is_some_and(|c| c.mask != 0),
    };
    if blinn {
        stats.triangles_blinn += 1;
    } else {
        stats.triangles_lambert += 1;
        stats.triangles_gouraud += u32::from(visited.classes.is_some_and(|c| c.gouraud.is_some()));
    }
}

/// Counts the `shaded` pixels of one piece with `lights` lights, of which
/// `mask` run the early-out test, and what the shader did (`counts`):
/// `specular_skipped = shaded * lights - specular_evaluated`.
#[inline(always)]
pub(super) fn count_pixels(
    stats: &mut Stats,
    lights: u32,
    shaded: u32,
    mask: u8,
    counts: &PixelCounts,
) {
    stats.pixels_shaded += shaded;
    stats.specular_tested += shaded * mask.count_ones();
    stats.specular_evaluated += counts.evaluated;
    stats.specular_skipped += shaded * lights - counts.evaluated;
    if let Some(sig) = stats.specular_significant.as_mut() {
        *sig += counts.significant;
    }
    if let Some(missed) = stats.specular_missed.as_mut() {
        *missed += counts.significant_unclassed;
    }
}
