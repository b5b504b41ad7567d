//! Per-frame counters, cheap enough to leave on: they are counted per
//! triangle and per span, and per pixel only where the specular term is
//! evaluated (which costs far more than the increment).

use core::ops::AddAssign;

/// What one frame did. Totals over several frames are sums
/// ([`AddAssign`]); counts saturate at `u32::MAX`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Stats {
    /// Triangles in the mesh.
    pub triangles: u32,
    /// Triangles dropped before rasterization: back-facing, zero area,
    /// covering no pixel centre (a box between rows or columns of centres),
    /// or wholly outside the view (including after clipping).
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
    /// no method within the budget can go under. `None` in other modes.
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

impl AddAssign for Stats {
    fn add_assign(&mut self, o: Self) {
        self.triangles = self.triangles.saturating_add(o.triangles);
        self.triangles_culled = self.triangles_culled.saturating_add(o.triangles_culled);
        self.triangles_clipped = self.triangles_clipped.saturating_add(o.triangles_clipped);
        self.triangles_rasterized = self
            .triangles_rasterized
            .saturating_add(o.triangles_rasterized);
        self.triangles_blinn = self.triangles_blinn.saturating_add(o.triangles_blinn);
        self.triangles_lambert = self.triangles_lambert.saturating_add(o.triangles_lambert);
        self.triangles_gouraud = self.triangles_gouraud.saturating_add(o.triangles_gouraud);
        self.pixels_shaded = self.pixels_shaded.saturating_add(o.pixels_shaded);
        self.pixels_gouraud = self.pixels_gouraud.saturating_add(o.pixels_gouraud);
        self.specular_evaluated = self.specular_evaluated.saturating_add(o.specular_evaluated);
        self.specular_skipped = self.specular_skipped.saturating_add(o.specular_skipped);
        self.specular_tested = self.specular_tested.saturating_add(o.specular_tested);
        self.specular_significant = add_opt(self.specular_significant, o.specular_significant);
        self.specular_missed = add_opt(self.specular_missed, o.specular_missed);
    }
}
