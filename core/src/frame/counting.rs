//! The counters, in one place: each triangle once, in its home band
//! ([`count_triangle`]), and each rasterized piece's pixels
//! ([`count_pixels`], and [`count_significant`] where the pixel loop
//! counts those). See [`Stats`] for what each counter means.

use crate::shade::{MAX_LIGHTS, PixelCounts, ShadingMode};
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
        ShadingMode::Adaptive | ShadingMode::Paper => visited.tier.is_some_and(|t| t.specular),
    };
    if blinn {
        stats.triangles_blinn += 1;
    } else {
        stats.triangles_lambert += 1;
        stats.triangles_gouraud += u32::from(visited.tier.is_some_and(|t| t.gouraud));
    }
}

/// Counts the `shaded` pixels of one piece with `lights` lights, of which
/// `mask` run the early-out test, and the specular terms the shader
/// evaluated (`counts`): `specular_skipped = shaded * lights -
/// specular_evaluated`. The significant ones: [`count_significant`].
#[inline(always)]
pub(super) fn count_pixels(
    stats: &mut Stats,
    lights: u32,
    shaded: u32,
    mask: u8,
    counts: &PixelCounts,
) {
    stats.pixels_shaded += shaded;
    stats.specular_tested += shaded * lights_in(mask);
    stats.specular_evaluated += counts.evaluated;
    stats.specular_skipped += shaded * lights - counts.evaluated;
}

/// Counts a piece's significant terms (`Blinn` mode) and the significant
/// terms the audit found outside the classes. Only the pixel loops whose
/// policy or audit counts them call this: in the other loops both counts
/// stay zero, and each piece's two tests of the options cost 0.2% of the
/// peer scene's adaptive frame (M4F and v6-M).
#[inline(always)]
pub(super) fn count_significant(stats: &mut Stats, counts: &PixelCounts) {
    if let Some(sig) = stats.specular_significant.as_mut() {
        *sig += counts.significant;
    }
    if let Some(missed) = stats.specular_missed.as_mut() {
        *missed += counts.significant_unclassed;
    }
}

/// The lights in a mask of at most [`MAX_LIGHTS`] lights: a table rather
/// than `count_ones`, which Cortex-M has no instruction for (17
/// instructions a piece on v6-M, from a 16-entry byte table's 3).
#[inline(always)]
fn lights_in(mask: u8) -> u32 {
    const _: () = assert!(MAX_LIGHTS <= 4);
    const COUNT: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];
    u32::from(COUNT[usize::from(mask & 15)])
}

#[cfg(test)]
mod tests {
    #[test]
    fn lights_in_is_count_ones() {
        for mask in 0..16u8 {
            assert_eq!(super::lights_in(mask), mask.count_ones());
        }
    }
}
