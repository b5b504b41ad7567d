//! Per-frame counters, cheap enough to leave on: they are counted per
//! triangle and per span, and per pixel only where the specular term is
//! evaluated (which costs far more than the increment).

use core::ops::AddAssign;

/// What one frame did. Totals over several frames are sums
/// ([`Stats::add`], or `+=`); counts saturate at `u32::MAX`.
///
/// `#[non_exhaustive]`, so that a new counter is not a breaking change:
/// outside this crate, start from [`Stats::default`] and sum with
/// [`Stats::add`], which sums every counter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub struct Stats {
    /// Triangles in the mesh.
    pub triangles: u32,
    /// Triangles dropped before rasterization: back-facing, zero area,
    /// covering no pixel centre (a box between rows or columns of centres,
    /// or a triangle of doubled area below 3 pixels^2 whose box's at most
    /// 8 centres it all misses), or wholly outside the view (including
    /// after clipping).
    pub triangles_culled: u32,
    /// Triangles that crossed the near or far plane or the guard band and
    /// were clipped (they are also counted as rasterized).
    pub triangles_clipped: u32,
    /// Triangles set up for rasterization: `triangles - triangles_culled`.
    pub triangles_rasterized: u32,
    /// Rasterized triangles where some light's specular term is evaluated
    /// (every one in `Blinn` and `Cutoff` modes).
    pub triangles_blinn: u32,
    /// Rasterized triangles shaded with Lambert only.
    pub triangles_lambert: u32,
    /// Of `triangles_lambert`, those shaded Gouraud: their diffuse
    /// interpolated from the vertices within the budget's Gouraud share.
    pub triangles_gouraud: u32,
    /// Pixels that passed the depth test and were shaded.
    pub pixels_shaded: u32,
    /// Of `pixels_shaded`, those of triangles shaded Gouraud.
    pub pixels_gouraud: u32,
    /// (pixel, light) pairs whose specular term was computed: every pair in
    /// `Blinn` mode; with an early-out, the pairs whose cosine reached the
    /// cut-off.
    pub specular_evaluated: u32,
    /// (pixel, light) pairs whose specular term was not computed:
    /// `pixels_shaded * lights - specular_evaluated`.
    pub specular_skipped: u32,
    /// (pixel, light) pairs that ran the per-pixel early-out test (the
    /// cosine against the cut-off).
    pub specular_tested: u32,
    /// In `Blinn` mode, the (pixel, light) pairs whose specular term is at
    /// least the light's share of the budget (1 LSB for one light): the floor
    /// no method within the budget can go under. For a point or spot light
    /// the test is against the triangle's cut-off (that of the light's
    /// largest intensity over the triangle), which cutoff and adaptive use
    /// too. `None` in other modes.
    pub specular_significant: Option<u32>,
    /// With auditing on (`Blinn` mode only), significant (pixel, light)
    /// pairs in triangles the exact classifier calls Lambert for that light:
    /// must be zero.
    pub specular_missed: Option<u32>,
}

fn add_opt(a: Option<u32>, b: Option<u32>) -> Option<u32> {
    match (a, b) {
        (None, None) => None,
        (a, b) => Some(a.unwrap_or(0).saturating_add(b.unwrap_or(0))),
    }
}

impl Stats {
    /// Adds `other`'s counters to these: every counter, saturating; an
    /// optional one is `None` only if both are.
    pub fn add(&mut self, other: &Self) {
        // Destructured, so that a new counter cannot be left out.
        let Self {
            triangles,
            triangles_culled,
            triangles_clipped,
            triangles_rasterized,
            triangles_blinn,
            triangles_lambert,
            triangles_gouraud,
            pixels_shaded,
            pixels_gouraud,
            specular_evaluated,
            specular_skipped,
            specular_tested,
            specular_significant,
            specular_missed,
        } = *other;
        let add = |a: &mut u32, b: u32| *a = a.saturating_add(b);
        add(&mut self.triangles, triangles);
        add(&mut self.triangles_culled, triangles_culled);
        add(&mut self.triangles_clipped, triangles_clipped);
        add(&mut self.triangles_rasterized, triangles_rasterized);
        add(&mut self.triangles_blinn, triangles_blinn);
        add(&mut self.triangles_lambert, triangles_lambert);
        add(&mut self.triangles_gouraud, triangles_gouraud);
        add(&mut self.pixels_shaded, pixels_shaded);
        add(&mut self.pixels_gouraud, pixels_gouraud);
        add(&mut self.specular_evaluated, specular_evaluated);
        add(&mut self.specular_skipped, specular_skipped);
        add(&mut self.specular_tested, specular_tested);
        self.specular_significant = add_opt(self.specular_significant, specular_significant);
        self.specular_missed = add_opt(self.specular_missed, specular_missed);
    }
}

/// [`Stats::add`].
impl AddAssign for Stats {
    fn add_assign(&mut self, other: Self) {
        self.add(&other);
    }
}

/// [`Stats::add`].
impl AddAssign<&Stats> for Stats {
    fn add_assign(&mut self, other: &Stats) {
        self.add(other);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn add_sums_every_counter_and_saturates() {
        let one = Stats {
            triangles: 1,
            triangles_culled: 2,
            triangles_clipped: 3,
            triangles_rasterized: 4,
            triangles_blinn: 5,
            triangles_lambert: 6,
            triangles_gouraud: 7,
            pixels_shaded: 8,
            pixels_gouraud: 9,
            specular_evaluated: 10,
            specular_skipped: 11,
            specular_tested: 12,
            specular_significant: Some(13),
            specular_missed: None,
        };
        let mut sum = one;
        sum += one;
        let mut twice = one;
        for n in [
            &mut twice.triangles,
            &mut twice.triangles_culled,
            &mut twice.triangles_clipped,
            &mut twice.triangles_rasterized,
            &mut twice.triangles_blinn,
            &mut twice.triangles_lambert,
            &mut twice.triangles_gouraud,
            &mut twice.pixels_shaded,
            &mut twice.pixels_gouraud,
            &mut twice.specular_evaluated,
            &mut twice.specular_skipped,
            &mut twice.specular_tested,
        ] {
            *n *= 2;
        }
        twice.specular_significant = Some(26);
        assert_eq!(sum, twice);
        assert_eq!(sum.specular_missed, None, "None plus None");
        sum.add(&Stats {
            specular_missed: Some(0),
            ..Stats::default()
        });
        assert_eq!(sum.specular_missed, Some(0));
        let mut full = Stats {
            pixels_shaded: u32::MAX,
            ..Stats::default()
        };
        full += &one;
        assert_eq!(full.pixels_shaded, u32::MAX, "saturates");
    }
}
