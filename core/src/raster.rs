//! The rasterizer: edge functions with a top-left fill rule, attribute
//! planes, and the span loop that depth-tests and shades each covered pixel.
//!
//! Coordinates are sub-pixels (4 bits) from the viewport centre, +y down;
//! pixel `(i, j)` has its centre at `(16 i + 8 - 8 W, 16 j + 8 - 8 H)`. For the
//! directed edge `a -> b` and a point `p`,
//!
//! ```text
//! E_ab(p) = (b.y - a.y)(p.x - a.x) - (b.x - a.x)(p.y - a.y)
//! ```
//!
//! and a front-facing triangle (counter-clockwise in a y-up view) has
//! `E_01(v2) = 2 area > 0`; a pixel is covered when all three `E` are
//! non-negative, counting a pixel centre exactly on an edge only for *top*
//! edges (horizontal, interior below) and *left* edges (interior to the
//! right). Two triangles sharing an edge see the same `E` with opposite
//! sign, so each pixel along it is drawn exactly once: no cracks, no double
//! writes. All coordinates are within the guard band (`|x|, |y| <= 16368`),
//! so each product in `E` is below 2^30 and `E` fits an `i32` exactly.
//!
//! The normal is interpolated with barycentric weights taken straight from
//! the edge functions, which the walk steps anyway: at a covered pixel the
//! (unbiased) edge values `E_k >= 0` are the weights of the vertex opposite
//! each edge, times `2 area`. Each vertex normal is premultiplied by its
//! perspective weight `f_k` (proportional to `1 / w_k`), so
//!
//! ```text
//! n = sum_k E_k f_k N_k          (up to a positive factor)
//! ```
//!
//! is the perspective-correct interpolated direction; the positive factor
//! is irrelevant because the shader renormalises. The `E_k` are first
//! scaled by a power of two so their sum (`2 area`) is in `[2^15, 2^16)`,
//! which keeps the three products per component in 32 bits (nine single-cycle
//! multiplies a pixel on a Cortex-M0) and `|n|` within `[2^14, 2^15] |m|` of
//! Q15, where `m` is the weighted mean of the unit normals. The weights are
//! exact for triangles of up to 2^16 sub-pixels^2 (256 pixels^2); larger
//! ones lose at most 2^-15 of each weight, which moves the direction by at
//! most 2^-15 of the angle between the vertex normals.
//!
//! Depth is a plane in screen space, `z(p) = z0 + gx (p.x - x0) + gy (p.y - y0)`
//! with `gx = (dy1 dz2 - dy2 dz1) / 2area` and `gy = (dx2 dz1 - dx1 dz2) / 2area`,
//! from one reciprocal of `2area` per triangle (30 significant bits). Each
//! band's first row is evaluated from the plane and later rows advance it
//! exactly (integers), so a pixel's depth does not depend on where a band
//! starts; along a row it steps by an increment rounded to 2^-14 of a depth
//! unit. The wrapping arithmetic is deliberate: outside the triangle the
//! plane extrapolates freely, and at covered pixels the result is exact
//! modulo 2^32 of an in-range value.

use crate::math::PixelNormal;
use crate::math::clz::leading_zeros;
use crate::math::recip::Reciprocal;
use crate::math::wide::{mul_i32, mul_i64_i32_wrapping, shr_i64};
use crate::target::{BandBuffer, OutputColor};
use crate::transform::{SUBPIXELS, Viewport};

/// A vertex as the rasterizer sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ScreenVertex {
    /// Sub-pixels from the viewport centre (within the guard band).
    pub x: i32,
    pub y: i32,
    /// Depth, `0..=65535`.
    pub depth: i32,
    /// Perspective weight `near / w` in Q16, `1..=65535`.
    pub inv_w: i32,
    /// Vertex normal, Q14 (unit for mesh vertices; shorter for vertices made
    /// by clipping).
    pub normal: [i32; 3],
}

/// The three corners of a triangle as [`RasterTriangle::new`] reads them:
/// either [`ScreenVertex`]es (a clipped polygon's) or a mesh triangle's
/// projected vertices and normals, read in place, so that an unclipped
/// triangle is set up with no copy of its corners and a culled one never
/// loads its normals.
pub(crate) trait Corners {
    /// Sub-pixel `x` and `y` of corner `k` (within the guard band).
    fn xy(&self, k: usize) -> (i32, i32);
    /// Depth of corner `k`, `0..=65535`.
    fn depth(&self, k: usize) -> i32;
    /// Perspective weight of corner `k` (see [`ScreenVertex::inv_w`]).
    fn inv_w(&self, k: usize) -> i32;
    /// Normal of corner `k`, Q14.
    fn normal(&self, k: usize) -> [i32; 3];
}

impl Corners for [ScreenVertex; 3] {
    #[inline(always)]
    fn xy(&self, k: usize) -> (i32, i32) {
        (self[k].x, self[k].y)
    }
    #[inline(always)]
    fn depth(&self, k: usize) -> i32 {
        self[k].depth
    }
    #[inline(always)]
    fn inv_w(&self, k: usize) -> i32 {
        self[k].inv_w
    }
    #[inline(always)]
    fn normal(&self, k: usize) -> [i32; 3] {
        self[k].normal
    }
}

/// Triangles of doubled area below this (2^16 sub-pixels^2, 256 pixels^2)
/// have exactly affine barycentric weights: `2 area` is scaled up into
/// `[2^15, 2^16)`, never down, so a [`Blend`] steps along a row with no loss.
pub(crate) const EXACT_WEIGHTS_AREA2: i32 = 1 << 16;

/// Whether the Phong tiers step the interpolated normal along a run
/// ([`SteppedNormal`], for triangles with exact weights) rather than
/// evaluate it at each pixel, and the walk finds the end of each run of a
/// varying whose state holds no edge values (the stepped normal and the
/// Gouraud [`Blend`]) before going along it ([`Varying::SPLIT`]). Only on
/// ARM cores with Thumb-2 (ARMv7-M and up: the ARM profiles with 32-bit
/// atomics, as [`crate::math::wide`] tells them from ARMv6-M), where it
/// was measured to pay (`firmware/README.md`). On ARMv6-M, with eight low
/// registers, the three sums and their steps go through the stack, and
/// the split and the stepping cost more than the nine single-cycle
/// multiplies a pixel they save; on the x86-64 host (`BENCHMARKS.md`) they
/// cost 1 to 2% more instructions in every mode.
const SPLIT_RUNS: bool = cfg!(all(target_arch = "arm", target_has_atomic = "32"));

/// Bound on how far the renderer's per-pixel direction can be from the
/// exact interpolated direction, as a chord: `2^-9`.
///
/// The interpolated normal `n` (Q15, see the module doc) is a sum of the vertex
/// normals weighted by the scaled edge functions and perspective weights.
/// Its components are off by at most 1 LSB from the final shift, plus, for
/// triangles above 256 pixels^2, up to 1.5 LSB times the angle between the
/// vertex normals from the weights' truncation (at most 2.4 LSB for angles
/// up to 90 degrees); the vertex normals' premultiplication by their
/// perspective weights rounds each by at most 1 LSB of Q14, which moves its
/// direction by at most `2^-13.3`. So `|eps| <= sqrt(3) * 3.4 * 2^-15`. In the
/// triangles the classifier decides (vertex normals at most 90 degrees
/// apart and a depth ratio at most 5/4, which `direction_error_holds`
/// tests; the frame sends the others to Blinn),
/// `|n| >= 2^-1 * 4/5 * 1/sqrt(3) = 0.23` of full scale: the weights are
/// scaled so `|n| >= 2^14 |m'|`, the perspective weights differ by at most
/// 5/4, and a convex combination `m` of unit vectors at most 90 degrees
/// apart has `|m|^2 >= 1/3`. The direction is then off by a chord of at
/// most `2 |eps| / |n| + 2^-13.3 = 1.65e-3 < 2^-9`; the tests
/// (`specular_missed` in blinn mode, over every test scene) confirm that no
/// significant term falls in a triangle classed Lambert.
pub const DIRECTION_ERROR: f32 = 1.0 / 512.0;

/// Whether [`DIRECTION_ERROR`] holds for the pixels of an unclipped triangle
/// with perspective weights `inv_w`: the depth ratio, the largest weight
/// over the smallest, is at most 5/4. (Its other condition, vertex normals
/// at most 90 degrees apart, is the classifier's to check.)
#[inline(always)]
pub(crate) fn direction_error_holds(inv_w: [u16; 3]) -> bool {
    let (lo, hi) = (
        inv_w[0].min(inv_w[1]).min(inv_w[2]),
        inv_w[0].max(inv_w[1]).max(inv_w[2]),
    );
    4 * u32::from(hi) <= 5 * u32::from(lo)
}

/// Fraction bits the depth plane carries beyond its Q14 fraction.
const PLANE_FRACTION: u32 = 8;

/// Where a triangle lands on the viewport: twice its area and the pixels
/// whose centres its bounding box holds, clamped to the viewport.
///
/// This is the cull test of the set-up and of the binning pass, so the two
/// agree on which triangles are drawn: a triangle is culled when it is
/// back-facing, has zero area, its box holds no pixel centre (a sliver
/// between two rows or columns of centres), or it is small (doubled area
/// below [`SCANNED_AREA2`], a box of at most [`SCANNED_CENTRES`] centres)
/// and covers none of its box's centres, by the walk's own fill rule. A
/// dense mesh has many of those: on the peer scene, a fifth of the
/// front-facing triangles whose box holds a centre cover none, and each
/// cost a set-up, a tier choice and a call of the piece drawer that drew
/// nothing. The binning pass that lists the drawable triangles makes the
/// whole test, so that the band walk never visits them; the one that makes
/// no list leaves the scan to the set-up, where the walk visits the
/// triangle anyway (see [`Culled`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Footprint {
    /// Twice the signed area, positive (front-facing), sub-pixels^2.
    pub area2: i32,
    /// Inclusive pixel bounds, clamped to the viewport, not empty.
    pub x_min: i32,
    pub x_max: i32,
    pub y_min: i32,
    pub y_max: i32,
}

impl Footprint {
    /// The footprint of a triangle with sub-pixel vertices `p` (within the
    /// guard band), or `None` if it is culled.
    #[inline(always)]
    pub fn new(p: [(i32, i32); 3], viewport: Viewport) -> Option<Self> {
        let footprint = Self::bounds(p, viewport)?;
        if footprint.scanned() {
            let centre = footprint.first_centre(viewport);
            let edges = directed_edges(p).map(|(a, b)| Edge::new(a, b, centre));
            let covered = footprint.covers_a_centre(
                edges.map(|e| e.value),
                edges.map(|e| e.step_x),
                edges.map(|e| e.step_y),
            );
            if !covered {
                return None;
            }
        }
        Some(footprint)
    }

    /// [`Self::new`] without the scan of a small box's centres: `None` only
    /// for a triangle that is back-facing, has zero area or a box with no
    /// centre. For the set-up, which scans with its own edge functions, and
    /// for the binning pass that makes no list, which leaves it the scan.
    #[inline(always)]
    pub fn bounds(p: [(i32, i32); 3], viewport: Viewport) -> Option<Self> {
        let area2 = doubled_area(p);
        if area2 <= 0 {
            return None;
        }
        let footprint = Self::with_area(p, area2, viewport);
        (footprint.x_min <= footprint.x_max && footprint.y_min <= footprint.y_max)
            .then_some(footprint)
    }

    /// The footprint of a triangle known to pass [`Self::bounds`]'s tests
    /// (one of the drawable list's), without them.
    #[inline(always)]
    pub fn of_drawn(p: [(i32, i32); 3], viewport: Viewport) -> Self {
        Self::with_area(p, doubled_area(p), viewport)
    }

    /// The footprint of a triangle with doubled area `area2`, its box not
    /// tested for being empty.
    #[inline(always)]
    fn with_area(p: [(i32, i32); 3], area2: i32, viewport: Viewport) -> Self {
        let [(x0, y0), (x1, y1), (x2, y2)] = p;
        let (w, h) = (i32::from(viewport.width()), i32::from(viewport.height()));
        let (y_min, y_max) = pixel_range(y0.min(y1).min(y2), y0.max(y1).max(y2), h);
        let (y_min, y_max) = (y_min.max(0), y_max.min(h - 1));
        let (x_min, x_max) = pixel_range(x0.min(x1).min(x2), x0.max(x1).max(x2), w);
        let (x_min, x_max) = (x_min.max(0), x_max.min(w - 1));
        Self {
            area2,
            x_min,
            x_max,
            y_min,
            y_max,
        }
    }

    /// The centre of the box's first pixel, `(x_min, y_min)`, in sub-pixels
    /// from the viewport's centre: where the edge functions are evaluated
    /// first (pixel `i`'s centre is at `16 i + 8 - 8 size`).
    #[inline(always)]
    fn first_centre(&self, viewport: Viewport) -> (i32, i32) {
        let (w, h) = (i32::from(viewport.width()), i32::from(viewport.height()));
        (
            SUBPIXELS * self.x_min + 8 - 8 * w,
            SUBPIXELS * self.y_min + 8 - 8 * h,
        )
    }

    /// Whether [`Self::new`] tests the box's centres: the triangle and its
    /// box are small enough.
    #[inline(always)]
    fn scanned(&self) -> bool {
        self.area2 < SCANNED_AREA2
            && (self.x_max - self.x_min + 1) * (self.y_max - self.y_min + 1) <= SCANNED_CENTRES
    }

    /// Whether a centre of the box is covered, by the walk's test (all
    /// three biased edge functions non-negative), for the biased edge
    /// functions `e` at its first centre and their steps per pixel.
    #[inline(always)]
    fn covers_a_centre(&self, e: [i32; 3], step_x: [i32; 3], step_y: [i32; 3]) -> bool {
        let mut row = e;
        for _ in self.y_min..=self.y_max {
            let mut e = row;
            for _ in self.x_min..=self.x_max {
                if (e[0] | e[1] | e[2]) >= 0 {
                    return true;
                }
                for (ek, dx) in e.iter_mut().zip(step_x) {
                    *ek += dx;
                }
            }
            for (rk, dy) in row.iter_mut().zip(step_y) {
                *rk += dy;
            }
        }
        false
    }
}

/// Why a triangle is culled: which part of [`Footprint::new`]'s test it
/// fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Culled {
    /// Back-facing, zero area, or a box with no pixel centre
    /// ([`Footprint::bounds`]): every binning pass culls it as well.
    Bounds,
    /// Small, and covering none of its box's centres: only the binning
    /// pass that lists the drawable triangles scans for that, so in the
    /// other walks the set-up finds it, and the walk counts it.
    Centres,
}

/// The most pixel centres a triangle's bounding box may hold for
/// [`Footprint::new`] to test them all: 8, which costs at most eight steps
/// of the edge functions.
pub(crate) const SCANNED_CENTRES: i32 = 8;

/// The doubled area (sub-pixels^2) below which [`Footprint::new`] tests a
/// small box's centres: 3 pixels^2, a triangle of 1.5 pixels.
///
/// Measured on the firmware's scenes, over the triangles with a box of at
/// most [`SCANNED_CENTRES`]: 95% of the peer scene's empty ones are below
/// it, against 64% of those that cover a centre (whose scan is wasted); on
/// the demo scene, 96% against 42%. 2 pixels^2 caught fewer (89% on the
/// peer scene) and cost more: peer adaptive 0.4% (M4F), 0.1% (v6-M).
pub(crate) const SCANNED_AREA2: i32 = 3 * 256;

/// Twice the signed area of the triangle with sub-pixel vertices `p`
/// (within the guard band: each product is below 2^30, so the difference
/// fits), positive when it is front-facing.
#[inline(always)]
fn doubled_area(p: [(i32, i32); 3]) -> i32 {
    let [(x0, y0), (x1, y1), (x2, y2)] = p;
    (y1 - y0) * (x2 - x0) - (x1 - x0) * (y2 - y0)
}

/// The three directed edges of a triangle with vertices `p`, edge `k`
/// opposite vertex `k`: `p1 -> p2`, `p2 -> p0`, `p0 -> p1`.
#[inline(always)]
fn directed_edges<T: Copy>(p: [T; 3]) -> [(T, T); 3] {
    [(p[1], p[2]), (p[2], p[0]), (p[0], p[1])]
}

/// The edge function of the directed edge `a -> b` at a pixel centre, with
/// the fill-rule bias taken off, and its steps per pixel in x and y.
#[derive(Clone, Copy, Debug)]
struct Edge {
    value: i32,
    /// What the bias took off (0 or 1; see [`fill_bias`]).
    unbias: i32,
    step_x: i32,
    step_y: i32,
}

impl Edge {
    /// The edge `a -> b` at the pixel centre `centre` (sub-pixels).
    #[inline(always)]
    fn new(a: (i32, i32), b: (i32, i32), centre: (i32, i32)) -> Self {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let unbias = fill_bias(dx, dy);
        Self {
            value: dy * (centre.0 - a.0) - dx * (centre.1 - a.1) - unbias,
            unbias,
            step_x: dy * SUBPIXELS,
            step_y: -dx * SUBPIXELS,
        }
    }
}

/// A front-facing triangle ready to rasterize: its pixel bounding box, its
/// edge functions, the weighted vertex normals and the depth plane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RasterTriangle {
    /// Inclusive pixel bounds, clamped to the viewport (may be empty:
    /// `x_min > x_max`).
    pub x_min: i32,
    pub x_max: i32,
    pub y_min: i32,
    pub y_max: i32,
    /// Edge functions (with the fill-rule bias) at the centre of pixel
    /// `(x_min, y_min)`, and their steps per pixel in x and y.
    e: [i32; 3],
    e_dx: [i32; 3],
    e_dy: [i32; 3],
    /// What the fill-rule bias took off each edge function (0 or 1), added
    /// back for the barycentric weights.
    unbias: [i32; 3],
    /// Twice the area, sub-pixels^2.
    area2: i32,
    /// Shifts that bring `2 area` into `[2^15, 2^16)` (one of them is 0).
    weight_shl: u32,
    weight_shr: u32,
    /// Vertex normals times their perspective weight, below 2^14.
    normals: [[i32; 3]; 3],
    /// 14 or 15: brings `sum_k w_k N_k` to Q15 with `|n| <= 2^15`.
    normal_shift: u32,
    /// Depth plane (Q14 fraction plus [`PLANE_FRACTION`] bits) at the centre
    /// of `(x_min, y_min)`, and its gradients per pixel.
    z: i64,
    z_dx: i64,
    z_dy: i64,
    /// `1 / 2area`, for planes of other attributes.
    area_scale: AreaScale,
}

/// What the span walk interpolates: a value per covered pixel, from a
/// state started at a row's first covered pixel and stepped along its run.
pub(crate) trait Varying {
    /// Carried from pixel to pixel along a run.
    type State: Copy;
    /// What each pixel gets.
    type Value: Copy;
    /// The state at a row's first covered pixel, with edge values `e`.
    fn start(&self, raster: &RasterTriangle, e: &[i32; 3]) -> Self::State;
    /// The value at the pixel whose state is `state`.
    fn value(&self, raster: &RasterTriangle, state: &Self::State) -> Self::Value;
    /// The state one pixel to the right.
    fn step(&self, raster: &RasterTriangle, state: &mut Self::State);
    /// Whether the walk finds each run's end before going along it with
    /// this state alone (see [`RasterTriangle::walk_varying`]): for a
    /// varying whose state does not hold the edge values.
    const SPLIT: bool = false;
}

/// The perspective-correct interpolated normal (Q15), evaluated at each
/// pixel from its edge values (the state, stepped with the walk's own):
/// nine 32-bit multiplies. For every triangle but on ARMv7-M and up, where
/// that costs less than carrying three more sums through the shading
/// code's registers (see [`SPLIT_RUNS`]); there for the triangles whose
/// weights are not exact.
#[derive(Clone, Copy, Debug)]
struct InterpolatedNormal;

impl Varying for InterpolatedNormal {
    /// The edge values at the pixel.
    type State = [i32; 3];
    type Value = PixelNormal;

    #[inline(always)]
    fn start(&self, _: &RasterTriangle, e: &[i32; 3]) -> [i32; 3] {
        *e
    }

    #[inline(always)]
    fn value(&self, raster: &RasterTriangle, e: &[i32; 3]) -> PixelNormal {
        raster.normal_at(&raster.weights(e))
    }

    #[inline(always)]
    fn step(&self, raster: &RasterTriangle, e: &mut [i32; 3]) {
        raster.step_edges(e);
    }
}

/// `S = sum_k w_k v_k + bias` per component, for three per-vertex vectors
/// `v_k`, as an affine function of two of a pixel's edge values: for a
/// triangle with exact weights (doubled area below
/// [`EXACT_WEIGHTS_AREA2`], `weight_shr` 0) the weights are `w_k = (e_k +
/// u_k) 2^shl` with the fill-rule unbias `u_k`, and the unbiased edge values
/// sum to `2 area` at every point, so `w_2 = A - w_0 - w_1` with `A = 2 area
/// 2^shl`, and
///
/// ```text
/// S = e_0 P + e_1 Q + R,   P = (v_0 - v_2) 2^shl,   Q = (v_1 - v_2) 2^shl,
///                          R = u_0 P + u_1 Q + A v_2 + bias
/// ```
///
/// six multiplies instead of the nine of `sum_k w_k v_k` and the three
/// weights. (The edge values sum to a constant, as their terms in `x` and
/// `y` cancel, and at vertex `k` only `E_k` is non-zero, `2 area`.) Every
/// operation wraps, and the identity holds modulo 2^32: at a covered pixel,
/// where `S` is in range, it is the same integer. A run's start, where the
/// stepped normal and the Gouraud blend evaluate it, is once a row: on the
/// M4F this took 1.0% off the demo's adaptive frame and 0.8% off the peer
/// scene's.
#[derive(Clone, Copy, Debug)]
struct AffineSums {
    p: [i32; 3],
    q: [i32; 3],
    r: [i32; 3],
}

impl AffineSums {
    /// The sums of `raster` (whose `weight_shr` must be 0) over vertex
    /// vectors `v`, plus `bias`.
    #[inline(always)]
    fn new(raster: &RasterTriangle, v: &[[i32; 3]; 3], bias: i32) -> Self {
        debug_assert_eq!(raster.weight_shr, 0);
        let shl = raster.weight_shl;
        let [u0, u1, _] = raster.unbias;
        let whole = raster.area2.wrapping_shl(shl);
        let p: [i32; 3] = core::array::from_fn(|c| v[0][c].wrapping_sub(v[2][c]).wrapping_shl(shl));
        let q: [i32; 3] = core::array::from_fn(|c| v[1][c].wrapping_sub(v[2][c]).wrapping_shl(shl));
        let r = core::array::from_fn(|c| {
            u0.wrapping_mul(p[c])
                .wrapping_add(u1.wrapping_mul(q[c]))
                .wrapping_add(whole.wrapping_mul(v[2][c]))
                .wrapping_add(bias)
        });
        Self { p, q, r }
    }

    /// `S` at a pixel with (biased) edge values `e`.
    #[inline(always)]
    fn at(&self, e: &[i32; 3]) -> [i32; 3] {
        core::array::from_fn(|c| {
            e[0].wrapping_mul(self.p[c])
                .wrapping_add(e[1].wrapping_mul(self.q[c]))
                .wrapping_add(self.r[c])
        })
    }

    /// What `S` gains when the edge values gain `d`.
    #[inline(always)]
    fn step(&self, d: &[i32; 3]) -> [i32; 3] {
        core::array::from_fn(|c| {
            d[0].wrapping_mul(self.p[c])
                .wrapping_add(d[1].wrapping_mul(self.q[c]))
        })
    }
}

/// The interpolated normal of a triangle with exact weights, stepped along
/// a run: the sums `S_c = sum_k w_k N'_k[c]` of
/// [`RasterTriangle::normal_at`] are exactly affine in screen space there
/// ([`AffineSums`]), so the walk evaluates them at a run's first pixel and
/// adds `dx` per pixel: three additions instead of nine multiplies, and
/// the same integers. The additions wrap; at covered pixels each sum is
/// exact modulo 2^32 of an in-range value, as the [`Blend`]'s.
#[derive(Clone, Copy, Debug)]
struct SteppedNormal {
    sums: AffineSums,
    /// `S` one pixel to the right minus `S`.
    dx: [i32; 3],
}

impl SteppedNormal {
    /// For `raster`, whose `weight_shr` must be 0.
    #[inline(always)]
    fn new(raster: &RasterTriangle) -> Self {
        let sums = AffineSums::new(raster, &raster.normals, 0);
        Self {
            sums,
            dx: sums.step(&raster.e_dx),
        }
    }
}

impl Varying for SteppedNormal {
    type State = [i32; 3];
    type Value = PixelNormal;
    const SPLIT: bool = SPLIT_RUNS;

    #[inline(always)]
    fn start(&self, _: &RasterTriangle, e: &[i32; 3]) -> [i32; 3] {
        self.sums.at(e)
    }

    #[inline(always)]
    fn value(&self, raster: &RasterTriangle, s: &[i32; 3]) -> PixelNormal {
        PixelNormal::from_bits(s.map(|c| c >> raster.normal_shift))
    }

    #[inline(always)]
    fn step(&self, _: &RasterTriangle, s: &mut [i32; 3]) {
        for (sc, d) in s.iter_mut().zip(self.dx) {
            *sc = sc.wrapping_add(d);
        }
    }
}

/// The Gouraud tier's colour codes: three per-vertex vectors `a_k` blended
/// with the triangle's barycentric weights, `S = sum_k w_k a_k + bias` per
/// channel, where `w_k` are the scaled edge values (`sum_k w_k = 2 area`,
/// scaled into `[2^15, 2^16)`), made by [`RasterTriangle::gouraud_blend`].
///
/// For a triangle of doubled area below [`EXACT_WEIGHTS_AREA2`]
/// the weights are the edge functions times a power of two, exactly affine
/// in screen space, so `S` steps along a row by the constant `dx` with no
/// loss: the walk evaluates it once per row, from two edge values
/// ([`AffineSums`]), and adds `dx` per pixel (three additions), and gets
/// the same integers as evaluating it at every pixel.
/// The arithmetic wraps: past the ends of a covered run `S` extrapolates
/// freely, and at covered pixels it is exact modulo 2^32 of an in-range
/// value.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Blend {
    /// `S` from two edge values.
    sums: AffineSums,
    /// `S` one pixel to the right minus `S`.
    dx: [i32; 3],
}

impl Varying for Blend {
    type State = [i32; 3];
    type Value = [i32; 3];
    const SPLIT: bool = SPLIT_RUNS;

    #[inline(always)]
    fn start(&self, _: &RasterTriangle, e: &[i32; 3]) -> [i32; 3] {
        self.sums.at(e)
    }

    #[inline(always)]
    fn value(&self, _: &RasterTriangle, s: &[i32; 3]) -> [i32; 3] {
        *s
    }

    #[inline(always)]
    fn step(&self, _: &RasterTriangle, s: &mut [i32; 3]) {
        for (sc, d) in s.iter_mut().zip(self.dx) {
            *sc = sc.wrapping_add(d);
        }
    }
}

/// The surface point of local lighting, interpolated perspective-correctly
/// like the normal: each vertex position `P_k` (in a triangle's own units,
/// below `2^14`) is premultiplied by its perspective weight `f_k`, and at a
/// pixel with weights `w_k`
///
/// ```text
/// p = sum_k w_k f_k P_k / sum_k w_k f_k
/// ```
///
/// from the two sums and one table-and-Newton [`Reciprocal`] of the second
/// (no division). The products are rounded to a unit, so `p` is within a
/// few units (about `2^-12` of the triangle's size) of exact.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PositionPlane {
    /// `(P_k f_k) >> 16`, below 2^14.
    g: [[i32; 3]; 3],
    /// `f_k >> 1`, below 2^15.
    f: [i32; 3],
}

impl PositionPlane {
    /// The plane of vertex positions `p` (units, below 2^14) and perspective
    /// weights `inv_w`.
    pub fn new(p: [[i32; 3]; 3], inv_w: [i32; 3]) -> Self {
        let f = perspective_factors(inv_w);
        Self {
            g: core::array::from_fn(|k| p[k].map(|c| (c * f[k]) >> 16)),
            f: f.map(|x| x >> 1),
        }
    }
}

/// The interpolated normal (as [`InterpolatedNormal`]) and the surface
/// point (see [`PositionPlane`]), in the triangle's units.
#[derive(Clone, Copy, Debug)]
struct NormalAndPoint<'a>(&'a PositionPlane);

impl Varying for NormalAndPoint<'_> {
    /// The edge values at the pixel.
    type State = [i32; 3];
    type Value = (PixelNormal, [i64; 3]);

    #[inline(always)]
    fn start(&self, _: &RasterTriangle, e: &[i32; 3]) -> [i32; 3] {
        *e
    }

    #[inline(always)]
    fn value(&self, raster: &RasterTriangle, e: &[i32; 3]) -> (PixelNormal, [i64; 3]) {
        let w = raster.weights(e);
        let n = raster.normal_at(&w);
        let [g0, g1, g2] = &self.0.g;
        let f = &self.0.f;
        // sum w_k < 2^16 and each factor below 2^15: both sums fit.
        let s = (w[0] * f[0] + w[1] * f[1] + w[2] * f[2]).max(1);
        let r = Reciprocal::new(s as u32);
        // p = q 2^15 / s: q / s = (sum w f P / 2^16) / (sum w f / 2).
        let p = core::array::from_fn(|c| r.ratio(w[0] * g0[c] + w[1] * g1[c] + w[2] * g2[c], 15));
        (n, p)
    }

    #[inline(always)]
    fn step(&self, raster: &RasterTriangle, e: &mut [i32; 3]) {
        raster.step_edges(e);
    }
}

/// `v 2^PLANE_FRACTION / a` for a triangle's doubled area `a`, through one
/// [`Reciprocal`] per triangle.
#[derive(Clone, Copy, Debug)]
struct AreaScale {
    r: i32,
    /// `exponent - PLANE_FRACTION`.
    shift: u32,
}

impl AreaScale {
    /// Inlined on ARMv6-M (recognised as in [`crate::math::wide`]), where
    /// the compiler left it and [`Self::scale`] calls: 0.9% of the v6-M
    /// frame (demo and peer scene); inlined on the M4F as well they cost
    /// its demo 0.1%.
    #[cfg_attr(
        all(target_arch = "arm", not(target_has_atomic = "32")),
        inline(always)
    )]
    fn new(area2: i32) -> Self {
        let rc = Reciprocal::new(area2 as u32);
        Self {
            r: rc.mantissa(),
            shift: rc.exponent() - PLANE_FRACTION,
        }
    }

    /// `v 2^PLANE_FRACTION / a`, floored, for `|v| < 2^47`: `v r` in two
    /// 32 x 32 products of its 24-bit halves (each below 2^55).
    #[cfg_attr(
        all(target_arch = "arm", not(target_has_atomic = "32")),
        inline(always)
    )]
    fn scale(self, v: i64) -> i64 {
        let (hi, lo) = ((v >> 24) as i32, (v & 0xFF_FFFF) as i32);
        let shift = self.shift;
        if shift >= 24 {
            shr_i64(mul_i32(hi, self.r), shift - 24) + shr_i64(mul_i32(lo, self.r), shift)
        } else {
            // Only for a = 1: the products are small.
            (mul_i32(hi, self.r) << (24 - shift)) + (mul_i32(lo, self.r) >> shift)
        }
    }
}

/// The perspective weights of a triangle, scaled so the largest is in
/// `[2^15, 2^16)`: the interpolated normal is `sum b_i f_i N_i`, which the
/// renormalisation turns into the perspective-correct direction.
pub(crate) fn perspective_factors(inv_w: [i32; 3]) -> [i32; 3] {
    let max = inv_w.iter().copied().max().unwrap_or(1).max(1) as u32;
    let shift = leading_zeros(max).saturating_sub(16);
    inv_w.map(|w| w << shift)
}

/// What the fill rule takes off the edge function of a directed edge
/// `(dx, dy)` (`|dx|, |dy| < 2^15`, as within the guard band): 0 for a top
/// or left edge (`dy > 0`, or `dy = 0` and `dx < 0`), which keeps the pixel
/// centres exactly on it, else 1.
///
/// Top or left is `(dy, -dx)` above `(0, 0)` in lexicographic order, which
/// for `|dx| < 2^15` is `2^16 dy - dx > 0`; the bias is the sign bit of
/// `2^16 dy - dx - 1`, with no branch. Written as the two compares, the
/// three edges' flags were spilled to the stack: the set-up cost 1.5% of
/// the demo frame more on the M4F.
#[inline(always)]
fn fill_bias(dx: i32, dy: i32) -> i32 {
    (((dy << 16) - dx - 1) as u32 >> 31) as i32
}

/// The first and last pixel index whose centre lies in `[lo, hi]` (sub-pixel
/// coordinates from the centre of a viewport `size` pixels across), not
/// clamped: pixel `i` has its centre at `16 i + 8 - 8 size`, so they are
/// `ceil((lo - 8 + 8 size) / 16)` and `floor((hi - 8 + 8 size) / 16)`.
pub(crate) fn pixel_range(lo: i32, hi: i32, size: i32) -> (i32, i32) {
    let first = (lo - 8 + 8 * size + SUBPIXELS - 1).div_euclid(SUBPIXELS);
    let last = (hi - 8 + 8 * size).div_euclid(SUBPIXELS);
    (first, last)
}

impl RasterTriangle {
    /// A triangle with no pixels, to be [`Self::set_up`].
    pub const EMPTY: Self = Self {
        x_min: 0,
        x_max: -1,
        y_min: 0,
        y_max: -1,
        e: [0; 3],
        e_dx: [0; 3],
        e_dy: [0; 3],
        unbias: [0; 3],
        area2: 1,
        weight_shl: 0,
        weight_shr: 0,
        normals: [[0; 3]; 3],
        normal_shift: 14,
        z: 0,
        z_dx: 0,
        z_dy: 0,
        area_scale: AreaScale { r: 1, shift: 0 },
    };

    /// Sets up a triangle for a `viewport`, or says why it is culled (see
    /// [`Footprint`]).
    #[inline(always)]
    pub fn new(v: &impl Corners, viewport: Viewport) -> Result<Self, Culled> {
        let mut t = Self::EMPTY;
        t.set_up(v, viewport, false).map(|()| t)
    }

    /// [`Self::new`] into `self`: `Ok` if the triangle was set up (else it
    /// is culled, and `self`, which may hold part of its set-up, is not to
    /// be drawn). Each value is written to `self` as it is found:
    /// a set-up keeps about 40 words, and built in registers and moved into
    /// place at the end, most of them went through the stack twice.
    ///
    /// `known_drawn`: the triangle is known to pass [`Footprint::new`] (the
    /// binning pass's drawable list holds only such triangles), which
    /// spares the scan of a small box's centres (that second scan cost 0.9%
    /// of the peer scene's frame) and the tests of [`Footprint::bounds`]
    /// (0.6% of the peer scene's M4F frame, 0.8% of its M3 one).
    #[inline(always)]
    pub fn set_up(
        &mut self,
        v: &impl Corners,
        viewport: Viewport,
        known_drawn: bool,
    ) -> Result<(), Culled> {
        let p = [v.xy(0), v.xy(1), v.xy(2)];
        let footprint = if known_drawn {
            Footprint::of_drawn(p, viewport)
        } else {
            Footprint::bounds(p, viewport).ok_or(Culled::Bounds)?
        };
        debug_assert!(!known_drawn || Footprint::bounds(p, viewport).is_some());
        let Footprint {
            area2,
            x_min,
            x_max,
            y_min,
            y_max,
        } = footprint;
        (self.x_min, self.x_max, self.y_min, self.y_max) = (x_min, x_max, y_min, y_max);
        self.area2 = area2;
        let [(x0, y0), (x1, y1), (x2, y2)] = p;
        let (dx1, dy1) = (x1 - x0, y1 - y0);
        let (dx2, dy2) = (x2 - x0, y2 - y0);
        let (cx, cy) = footprint.first_centre(viewport);

        for (k, (a, b)) in directed_edges(p).into_iter().enumerate() {
            let edge = Edge::new(a, b, (cx, cy));
            self.unbias[k] = edge.unbias;
            self.e[k] = edge.value;
            self.e_dx[k] = edge.step_x;
            self.e_dy[k] = edge.step_y;
        }
        // The rest of Footprint::new's test, with these edge functions.
        if !known_drawn
            && footprint.scanned()
            && !footprint.covers_a_centre(self.e, self.e_dx, self.e_dy)
        {
            return Err(Culled::Centres);
        }

        // The depth plane, in Q14 depth units plus PLANE_FRACTION bits per
        // sub-pixel. Depths are below 2^16 and |dx|, |dy| < 32768, so each
        // product fits an i32, and their difference shifted by 14 is below
        // 2^47 as `scale` needs.
        let scale = AreaScale::new(area2);
        self.area_scale = scale;
        let z0 = v.depth(0);
        let (dz1, dz2) = (v.depth(1) - z0, v.depth(2) - z0);
        let gx = scale.scale((i64::from(dy1 * dz2) - i64::from(dy2 * dz1)) << 14);
        let gy = scale.scale((i64::from(dx2 * dz1) - i64::from(dx1 * dz2)) << 14);
        self.z = (i64::from(z0) << (14 + PLANE_FRACTION))
            .wrapping_add(mul_i64_i32_wrapping(gx, cx - x0))
            .wrapping_add(mul_i64_i32_wrapping(gy, cy - y0));
        self.z_dx = gx.wrapping_mul(i64::from(SUBPIXELS));
        self.z_dy = gy.wrapping_mul(i64::from(SUBPIXELS));

        // Barycentric weights: 2 area scaled into [2^15, 2^16).
        let bits = 32 - leading_zeros(area2 as u32);
        let (weight_shl, weight_shr) = if bits > 16 {
            (0, bits - 16)
        } else {
            (16 - bits, 0)
        };
        (self.weight_shl, self.weight_shr) = (weight_shl, weight_shr);
        // The vertex normals the Phong tiers interpolate, each premultiplied
        // by its perspective weight (the Gouraud tier does not read them, but
        // setting them here costs less than the zeroing a later fill would
        // need), and the shift that brings their blend to Q15.
        let f = perspective_factors([v.inv_w(0), v.inv_w(1), v.inv_w(2)]);
        let f_max = f[0].max(f[1]).max(f[2]) as u32;
        for (k, n) in self.normals.iter_mut().enumerate() {
            *n = v.normal(k).map(|c| (c * f[k]) >> 16);
        }
        // sum_k w_k |N_k| <= (2 area)' 2^14 f_max / 2^16: shift by 14 when
        // that is below 2^29, else by 15, so |n| <= 2^15 and >= 2^14 |m|.
        let scaled_area = (area2 as u32) << weight_shl >> weight_shr;
        self.normal_shift = if scaled_area * f_max < 1 << 31 {
            14
        } else {
            15
        };
        Ok(())
    }

    /// Twice the triangle's area, sub-pixels^2.
    pub fn area2(&self) -> i32 {
        self.area2
    }

    /// The Gouraud tier's colour blend for vertex codes `codes[k][ch]` in
    /// fixed point with `shift` fraction bits (each below 2^30; the
    /// triangle's doubled area must be below [`EXACT_WEIGHTS_AREA2`]): the pixel's codes are
    /// `S >> shift`, the screen-space linear interpolation of the vertex
    /// codes, rounded to nearest.
    ///
    /// Each vertex code is divided by `2 area` once (`c_k / W`, floored
    /// through the triangle's reciprocal, within 1 unit), so `S` differs
    /// from the exact interpolation `sum_k b_k c_k` by less than `W <= 2^16`
    /// units: `2^(16 - shift)` of a code.
    pub fn gouraud_blend(&self, codes: [[i32; 3]; 3], shift: u32) -> Blend {
        // 1 / W = r / 2^(exponent + shl), and W in [2^15, 2^16) makes that
        // exponent 46 whatever the area: a shift by a constant.
        debug_assert_eq!(self.area_scale.shift + PLANE_FRACTION + self.weight_shl, 46);
        let r = self.area_scale.r;
        let a = codes.map(|c| c.map(|v| (mul_i32(v, r) >> 46) as i32));
        let sums = AffineSums::new(self, &a, 1 << (shift - 1));
        Blend {
            sums,
            dx: sums.step(&self.e_dx),
        }
    }

    /// The interpolated normal at a pixel with scaled weights `w` (see the
    /// module doc): `sum_k w_k N'_k >> normal_shift`, Q15, length at most 1.
    #[inline(always)]
    fn normal_at(&self, w: &[i32; 3]) -> PixelNormal {
        PixelNormal::from_bits(self.normal_sums(w).map(|c| c >> self.normal_shift))
    }

    /// `sum_k w_k N'_k`, per component, wrapping (in range at a covered
    /// pixel: below 2^31 in magnitude, see the module doc).
    #[inline(always)]
    fn normal_sums(&self, w: &[i32; 3]) -> [i32; 3] {
        let [n0, n1, n2] = &self.normals;
        core::array::from_fn(|c| {
            w[0].wrapping_mul(n0[c])
                .wrapping_add(w[1].wrapping_mul(n1[c]))
                .wrapping_add(w[2].wrapping_mul(n2[c]))
        })
    }

    /// The scaled barycentric weights at a covered pixel with (biased) edge
    /// values `e`.
    #[inline(always)]
    fn weights(&self, e: &[i32; 3]) -> [i32; 3] {
        core::array::from_fn(|k| ((e[k] + self.unbias[k]) << self.weight_shl) >> self.weight_shr)
    }

    /// The edge values one pixel to the right.
    #[inline(always)]
    fn step_edges(&self, e: &mut [i32; 3]) {
        for (ek, dx) in e.iter_mut().zip(self.e_dx) {
            *ek += dx;
        }
    }

    /// Walks the covered pixels of frame rows `y_from..=y_to` (clamped to
    /// the triangle), calling `pixel(x, y, z, v)` with the depth `z` and the
    /// value `v` of `varying` at each. This is the inner loop of the
    /// renderer. Along a row the covered pixels are one run (the triangle is
    /// convex), so the walk steps the edge functions alone to the run's
    /// start and starts the varying and the depth there. For a varying
    /// that is [`Varying::SPLIT`] it then steps the edges on to the run's
    /// end ([`Self::run_end`]: three additions and a sign test a pixel) and
    /// goes along the run with only the varying's state and the depth, so
    /// that the shading code, which needs most of the registers, does not
    /// carry the edge values; for the others it goes along the run testing
    /// the edges at each pixel.
    #[inline(always)]
    fn walk_varying<V: Varying>(
        &self,
        y_from: i32,
        y_to: i32,
        varying: &V,
        mut pixel: impl FnMut(i32, i32, u16, V::Value),
    ) {
        let y_from = self.y_min.max(y_from);
        let y_to = self.y_max.min(y_to);
        if self.x_min > self.x_max || y_from > y_to {
            return;
        }
        let z_step = ((self.z_dx + (1 << (PLANE_FRACTION - 1))) >> PLANE_FRACTION) as i32;
        let first = y_from - self.y_min;
        let mut e_row: [i32; 3] = core::array::from_fn(|k| self.e[k] + self.e_dy[k] * first);
        // The plane advances exactly (integers) from row to row, so the depth
        // at a pixel does not depend on the band the walk starts in.
        let mut z_row = self.z.wrapping_add(mul_i64_i32_wrapping(self.z_dy, first));
        // A `while` rather than a `RangeInclusive`, whose end flag costs a
        // test a row.
        let mut y = y_from;
        while y <= y_to {
            let mut e = e_row;
            let mut x = self.x_min;
            while x <= self.x_max && (e[0] | e[1] | e[2]) < 0 {
                self.step_edges(&mut e);
                x += 1;
            }
            let mut z = ((z_row >> PLANE_FRACTION) as i32)
                .wrapping_add(z_step.wrapping_mul(x - self.x_min));
            let mut state = varying.start(self, &e);
            if V::SPLIT {
                for x in x..self.run_end(x, e) {
                    pixel(x, y, (z >> 14) as u16, varying.value(self, &state));
                    varying.step(self, &mut state);
                    z = z.wrapping_add(z_step);
                }
            } else {
                while x <= self.x_max && (e[0] | e[1] | e[2]) >= 0 {
                    pixel(x, y, (z >> 14) as u16, varying.value(self, &state));
                    self.step_edges(&mut e);
                    varying.step(self, &mut state);
                    z = z.wrapping_add(z_step);
                    x += 1;
                }
            }
            for (ek, dy) in e_row.iter_mut().zip(self.e_dy) {
                *ek += dy;
            }
            z_row = z_row.wrapping_add(self.z_dy);
            y += 1;
        }
    }

    /// The row loop of [`Self::rasterize_runs`]: for each row of
    /// `y_from..=y_to` (clamped to the triangle) with a covered pixel, steps
    /// the edge functions alone from the box's left end to the row's first
    /// covered pixel `x` and calls `row(y, x, e, z, z_step)` with the edge
    /// values `e` there, the depth `z` there (Q14 fraction) and its step
    /// per pixel. The same loop as [`Self::walk_varying`]'s, kept apart:
    /// built on this one, `walk_varying` cost the M4F demo's adaptive frame
    /// 1.7% and the v6-M demo's 0.9%; sharing only the two loops' set-up
    /// and row step (a cursor struct and four helpers) made both cheaper
    /// (M4F demo -0.6%, v6-M -1.0%) but put the micro:bit's adaptive 0.06%
    /// above its cutoff (11,770,688 against 11,763,250).
    ///
    /// Each row's edge values and depth are found from its offset `j` from
    /// the box's top (`e + j e_dy`, and the plane's `z + j z_dy` for a
    /// covered row), not carried from row to row: the same integers, and
    /// the row loop carries five values fewer through the shading call.
    /// On the M4F that took 0.8% off the demo's and the peer scene's
    /// adaptive frames; on the M3 it moved them by +0.05% and 0%
    /// (`walk_varying`, done so, cost the v6-M demo 1.4%).
    #[inline(always)]
    fn walk_rows(&self, y_from: i32, y_to: i32, mut row: impl FnMut(i32, i32, [i32; 3], i32, i32)) {
        let y_from = self.y_min.max(y_from);
        let y_to = self.y_max.min(y_to);
        if self.x_min > self.x_max || y_from > y_to {
            return;
        }
        let z_step = ((self.z_dx + (1 << (PLANE_FRACTION - 1))) >> PLANE_FRACTION) as i32;
        // A `while` rather than a `RangeInclusive`, whose end flag costs a
        // test a row.
        let mut y = y_from;
        while y <= y_to {
            let j = y - self.y_min;
            let mut e: [i32; 3] = core::array::from_fn(|k| self.e[k] + self.e_dy[k] * j);
            let mut x = self.x_min;
            while x <= self.x_max && (e[0] | e[1] | e[2]) < 0 {
                self.step_edges(&mut e);
                x += 1;
            }
            if x <= self.x_max {
                // The plane at the row's start, exactly (integers), so the
                // depth at a pixel does not depend on the band the walk
                // starts in.
                let z_row = self.z.wrapping_add(mul_i64_i32_wrapping(self.z_dy, j));
                let z = ((z_row >> PLANE_FRACTION) as i32)
                    .wrapping_add(z_step.wrapping_mul(x - self.x_min));
                row(y, x, e, z, z_step);
            }
            y += 1;
        }
    }

    /// The end (exclusive) of the run of covered pixels that starts at `x`
    /// with edge values `e`: the edges stepped alone, three additions and a
    /// sign test a pixel.
    #[inline(always)]
    fn run_end(&self, mut x: i32, mut e: [i32; 3]) -> i32 {
        while x <= self.x_max && (e[0] | e[1] | e[2]) >= 0 {
            self.step_edges(&mut e);
            x += 1;
        }
        x
    }

    /// [`Self::walk_varying`] with the interpolated normal (Q15):
    /// `pixel(x, y, z, n)`.
    #[inline(always)]
    pub fn walk(&self, y_from: i32, y_to: i32, pixel: impl FnMut(i32, i32, u16, PixelNormal)) {
        self.walk_varying(y_from, y_to, &InterpolatedNormal, pixel);
    }

    /// [`Self::walk_varying`] with a Gouraud colour blend, `pixel(x, y, z, S)`.
    #[cfg(test)]
    pub fn walk_blend(
        &self,
        y_from: i32,
        y_to: i32,
        blend: &Blend,
        pixel: impl FnMut(i32, i32, u16, [i32; 3]),
    ) {
        self.walk_varying(y_from, y_to, blend, pixel);
    }

    /// Rasterizes the rows of the triangle inside `band` (whose first row is
    /// frame row `band_y0`, `band_rows` rows): for each covered pixel nearer
    /// than the depth buffer, stores its depth and `shade(n)` for the
    /// interpolated normal `n`. Returns the number of pixels shaded.
    #[inline(always)]
    pub fn rasterize<C: Copy>(
        &self,
        band: &mut BandBuffer<'_, C>,
        band_y0: i32,
        band_rows: i32,
        mut shade: impl FnMut(PixelNormal) -> C,
    ) -> u32 {
        if SPLIT_RUNS && self.weight_shr == 0 {
            let stepped = SteppedNormal::new(self);
            self.rasterize_runs(band, band_y0, band_rows, &stepped, &mut shade)
        } else {
            self.rasterize_varying(band, band_y0, band_rows, &InterpolatedNormal, shade)
        }
    }

    /// [`Self::rasterize`] with the Gouraud tier's colour blend (see
    /// [`Self::gouraud_blend`]): each pixel's codes are `S >> shift`.
    #[inline(always)]
    pub fn rasterize_gouraud<C: OutputColor>(
        &self,
        band: &mut BandBuffer<'_, C>,
        band_y0: i32,
        band_rows: i32,
        blend: &Blend,
        shift: u32,
    ) -> u32 {
        self.rasterize_varying(band, band_y0, band_rows, blend, |s| {
            C::from_codes(s.map(|c| (c >> shift) as u32))
        })
    }

    /// [`Self::rasterize`] with the surface point as well: `shade(n, p)`
    /// with `p` in the units of `plane` (see [`PositionPlane`]).
    #[inline(always)]
    pub fn rasterize_local<C: Copy>(
        &self,
        band: &mut BandBuffer<'_, C>,
        band_y0: i32,
        band_rows: i32,
        plane: &PositionPlane,
        shade: impl FnMut((PixelNormal, [i64; 3])) -> C,
    ) -> u32 {
        self.rasterize_varying(band, band_y0, band_rows, &NormalAndPoint(plane), shade)
    }

    /// The depth test and store of all: `shade` runs only for the pixels
    /// that pass.
    #[inline(always)]
    fn rasterize_varying<C: Copy, V: Varying>(
        &self,
        band: &mut BandBuffer<'_, C>,
        band_y0: i32,
        band_rows: i32,
        varying: &V,
        mut shade: impl FnMut(V::Value) -> C,
    ) -> u32 {
        let width = band.width;
        let mut shaded = 0;
        // Of one length, so that one bounds check a pixel covers both.
        let n = band.color.len().min(band.depth.len());
        let (colors, depths) = (&mut band.color[..n], &mut band.depth[..n]);
        self.walk_varying(band_y0, band_y0 + band_rows - 1, varying, |x, y, z, v| {
            let i = (y - band_y0) as usize * width + x as usize;
            if z < depths[i] {
                depths[i] = z;
                colors[i] = shade(v);
                shaded += 1;
            }
        });
        shaded
    }

    /// [`Self::rasterize_varying`] for a varying whose state holds no edge
    /// values (the stepped normal), by split runs ([`Self::run_end`]): each
    /// run is one slice of the band's depths and one of its colours, so
    /// one bounds check a run and two pointers stand for the pixel's index
    /// and its check. On the M4F that took 0.7% off the demo's adaptive
    /// frame and 0.5% off the peer scene's; the Gouraud blend, whose pixel
    /// loop is short, was dearer so (demo +0.6%) and keeps the indexed one.
    #[inline(always)]
    fn rasterize_runs<C: Copy, V: Varying>(
        &self,
        band: &mut BandBuffer<'_, C>,
        band_y0: i32,
        band_rows: i32,
        varying: &V,
        mut shade: impl FnMut(V::Value) -> C,
    ) -> u32 {
        let width = band.width;
        let mut shaded = 0;
        let (colors, depths) = (&mut *band.color, &mut *band.depth);
        self.walk_rows(
            band_y0,
            band_y0 + band_rows - 1,
            |y, x, e, mut z, z_step| {
                let first = (y - band_y0) as usize * width + x as usize;
                let run = first..first + (self.run_end(x, e) - x) as usize;
                let (Some(depths), Some(colors)) =
                    (depths.get_mut(run.clone()), colors.get_mut(run))
                else {
                    return;
                };
                let mut state = varying.start(self, &e);
                for (depth, color) in depths.iter_mut().zip(colors) {
                    let z_pixel = (z >> 14) as u16;
                    if z_pixel < *depth {
                        *depth = z_pixel;
                        *color = shade(varying.value(self, &state));
                        shaded += 1;
                    }
                    varying.step(self, &mut state);
                    z = z.wrapping_add(z_step);
                }
            },
        );
        shaded
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    /// The top-left rule written out: an edge `(dx, dy)` keeps the centres
    /// exactly on it when it is a top edge (`dy = 0`, `dx < 0`) or a left
    /// one (`dy > 0`).
    fn is_top_left(dx: i32, dy: i32) -> bool {
        (dy == 0 && dx < 0) || dy > 0
    }

    #[test]
    fn fill_bias_is_the_top_left_rule() {
        let rule = |dx: i32, dy: i32| i32::from(!is_top_left(dx, dy));
        let edges = (-300..=300).chain([-32767, -32736, -16384, 16384, 32736, 32767]);
        for dx in edges.clone() {
            for dy in edges.clone() {
                assert_eq!(fill_bias(dx, dy), rule(dx, dy), "({dx}, {dy})");
            }
        }
    }

    /// A deterministic generator for the tests (a 32-bit LCG from `seed`):
    /// `next(m)` is in `0..m`.
    fn uniform(mut seed: u32) -> impl FnMut(i32) -> i32 {
        move |m| {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            ((seed >> 8) % m as u32) as i32
        }
    }

    /// The pixel centres of a `size` x `size` viewport that the triangle
    /// `p` covers, by the fill rule written out ([`is_top_left`]).
    fn covered_centres(p: [(i32, i32); 3], size: i32) -> usize {
        let edges = directed_edges(p);
        let mut covered = 0;
        for j in 0..size {
            for i in 0..size {
                let q = (16 * i + 8 - 8 * size, 16 * j + 8 - 8 * size);
                covered += usize::from(edges.iter().all(|&(a, b)| {
                    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                    let e = dy * (q.0 - a.0) - dx * (q.1 - a.1);
                    e > 0 || (e == 0 && is_top_left(dx, dy))
                }));
            }
        }
        covered
    }

    #[test]
    fn footprint_culls_exactly_the_small_triangles_that_cover_no_centre() {
        const SIZE: u16 = 12;
        let viewport = Viewport::new(SIZE, SIZE).unwrap();
        let mut next = uniform(0x2545_f491);
        let (mut culled_scanned, mut kept_scanned, mut kept_empty) = (0, 0, 0);
        for round in 0..100_000 {
            // Vertices within 1 to 3 pixels of a point near the viewport.
            let reach = [16, 32, 48][round % 3];
            let (cx, cy) = (next(224) - 112, next(224) - 112);
            let mut p =
                [(); 3].map(|_| (cx + next(reach) - reach / 2, cy + next(reach) - reach / 2));
            if round % 2 == 1 {
                // On the half-pixel grid: edges through centres, for the
                // fill rule.
                p = p.map(|(x, y)| (x & !7, y & !7));
            }
            let covered = covered_centres(p, i32::from(SIZE));
            let footprint = Footprint::new(p, viewport);
            let corners = p.map(|(x, y)| ScreenVertex {
                x,
                y,
                ..ScreenVertex::default()
            });
            let raster = RasterTriangle::new(&corners, viewport);
            assert_eq!(raster.is_ok(), footprint.is_some(), "{p:?}");
            let bounds = Footprint::bounds(p, viewport);
            if let Err(culled) = raster {
                assert_eq!(culled == Culled::Bounds, bounds.is_none(), "{p:?}");
            }
            match footprint {
                None => assert_eq!(covered, 0, "{p:?} culled but covers {covered}"),
                Some(f) if f.scanned() => {
                    assert!(covered > 0, "{p:?} scanned, kept, covers none");
                    kept_scanned += 1;
                }
                Some(_) => kept_empty += usize::from(covered == 0),
            }
            culled_scanned += usize::from(bounds.is_some_and(|b| b.scanned()) && covered == 0);
        }
        // Both outcomes of the scan happen often; unscanned empty triangles
        // (larger slivers) are kept, and drawn as nothing.
        assert!(
            culled_scanned > 2_000 && kept_scanned > 2_000,
            "{culled_scanned} {kept_scanned}"
        );
        assert!(kept_empty > 0);
    }

    /// A varying walked with the split loop, whatever the target's
    /// [`SPLIT_RUNS`].
    struct Split<V>(V);

    /// A varying walked with the fused loop.
    struct Fused<V>(V);

    macro_rules! walk_as {
        ($wrapper:ident, $split:expr) => {
            impl<V: Varying> Varying for $wrapper<V> {
                type State = V::State;
                type Value = V::Value;
                const SPLIT: bool = $split;
                fn start(&self, raster: &RasterTriangle, e: &[i32; 3]) -> V::State {
                    self.0.start(raster, e)
                }
                fn value(&self, raster: &RasterTriangle, state: &V::State) -> V::Value {
                    self.0.value(raster, state)
                }
                fn step(&self, raster: &RasterTriangle, state: &mut V::State) {
                    self.0.step(raster, state);
                }
            }
        };
    }
    walk_as!(Split, true);
    walk_as!(Fused, false);

    /// A random triangle of up to about 20 pixels across near the centre
    /// of `viewport`, with random vertex normals and perspective weights,
    /// if it is drawn and its weights are exact (about half of them).
    fn exact_triangle(
        next: &mut impl FnMut(i32) -> i32,
        viewport: Viewport,
    ) -> Option<([ScreenVertex; 3], RasterTriangle)> {
        let reach = 16 * (1 + next(24));
        let (cx, cy) = (next(480) - 240, next(480) - 240);
        let corners = [(); 3].map(|_| ScreenVertex {
            x: cx + next(reach) - reach / 2,
            y: cy + next(reach) - reach / 2,
            depth: next(65536),
            inv_w: 1 + next(65535),
            normal: [(); 3].map(|_| next(32769) - 16384),
        });
        let raster = RasterTriangle::new(&corners, viewport).ok()?;
        (raster.weight_shr == 0).then_some((corners, raster))
    }

    #[test]
    fn two_edge_values_give_the_three_weight_sums() {
        // At every pixel centre of the box of random triangles with exact
        // weights, and for random vertex vectors and biases, the sums from
        // two edge values are those of the three weights, to the bit
        // (modulo 2^32, as both wrap), and a step of the edge values moves
        // them by `step`.
        const SIZE: u16 = 40;
        let viewport = Viewport::new(SIZE, SIZE).unwrap();
        let mut next = uniform(0x2545_f491);
        let mut checked = 0;
        for _ in 0..5_000 {
            let reach = 16 * (1 + next(24));
            let corners = [(); 3].map(|_| ScreenVertex {
                x: next(reach) - reach / 2,
                y: next(reach) - reach / 2,
                depth: next(65536),
                inv_w: 1 + next(65535),
                normal: [(); 3].map(|_| next(32769) - 16384),
            });
            let Ok(raster) = RasterTriangle::new(&corners, viewport) else {
                continue;
            };
            if raster.weight_shr != 0 {
                continue;
            }
            let v = [(); 3].map(|_| [(); 3].map(|_| next(1 << 20) - (1 << 19)));
            let bias = next(1 << 16);
            let sums = AffineSums::new(&raster, &v, bias);
            let three = |e: &[i32; 3]| -> [i32; 3] {
                let w = raster.weights(e);
                core::array::from_fn(|c| {
                    (0..3).fold(bias, |s, k| s.wrapping_add(w[k].wrapping_mul(v[k][c])))
                })
            };
            let mut e_row = raster.e;
            for _ in raster.y_min..=raster.y_max {
                let mut e = e_row;
                for _ in raster.x_min..=raster.x_max {
                    let right = core::array::from_fn(|k| e[k] + raster.e_dx[k]);
                    assert_eq!(sums.at(&e), three(&e), "{corners:?}");
                    let stepped: [i32; 3] = core::array::from_fn(|c| {
                        sums.at(&e)[c].wrapping_add(sums.step(&raster.e_dx)[c])
                    });
                    assert_eq!(stepped, three(&right), "{corners:?}");
                    e = right;
                    checked += 1;
                }
                for (ek, dy) in e_row.iter_mut().zip(raster.e_dy) {
                    *ek += dy;
                }
            }
        }
        assert!(checked > 100_000, "{checked}");
    }

    #[test]
    fn rasterized_by_runs_as_by_pixels() {
        // The stepped normal rasterized by split runs over the band's slices
        // (the ARMv7-M path) writes the same depths and colours, and counts
        // the same pixels, as the per-pixel indexed path, in bands that cut
        // the triangles, over a depth buffer that already holds random
        // depths (so the depth test both passes and fails).
        const SIZE: u16 = 40;
        let viewport = Viewport::new(SIZE, SIZE).unwrap();
        let mut next = uniform(0x1234_5679);
        let (mut drawn, mut pixels) = (0, 0);
        for _ in 0..20_000 {
            let Some((corners, raster)) = exact_triangle(&mut next, viewport) else {
                continue;
            };
            let (band_y0, band_rows) = (next(40), 1 + next(12));
            let n = usize::from(SIZE) * band_rows as usize;
            let mut depth = [0u16; 12 * SIZE as usize];
            depth.iter_mut().for_each(|d| *d = next(65536) as u16);
            let shade = |n: PixelNormal| {
                let [x, y, z] = n.to_bits();
                x.wrapping_mul(31)
                    .wrapping_add(y)
                    .wrapping_mul(31)
                    .wrapping_add(z)
            };
            let stepped = SteppedNormal::new(&raster);
            let mut by_runs = ([0i32; 12 * SIZE as usize], depth);
            let mut by_pixels = by_runs;
            let runs = raster.rasterize_runs(
                &mut BandBuffer::new(&mut by_runs.0[..n], &mut by_runs.1[..n], SIZE).unwrap(),
                band_y0,
                band_rows,
                &Split(stepped),
                shade,
            );
            let each = raster.rasterize_varying(
                &mut BandBuffer::new(&mut by_pixels.0[..n], &mut by_pixels.1[..n], SIZE).unwrap(),
                band_y0,
                band_rows,
                &InterpolatedNormal,
                shade,
            );
            assert_eq!((runs, &by_runs), (each, &by_pixels), "{corners:?}");
            drawn += usize::from(each > 0);
            pixels += each as usize;
        }
        assert!(drawn > 1_000 && pixels > 10_000, "{drawn} {pixels}");
    }

    #[test]
    fn stepped_normal_is_the_per_pixel_normal() {
        // Random triangles with exact weights: the walk with the stepped
        // normal (started at each run from two edge values) visits the
        // same pixels with the same depth and the same normal, to the bit,
        // as the walk that evaluates the weighted sum of the three vertex
        // normals at each pixel.
        const SIZE: u16 = 40;
        let viewport = Viewport::new(SIZE, SIZE).unwrap();
        let mut next = uniform(0x9e37_79b9);
        let (mut stepped, mut pixels) = (0, 0);
        for _ in 0..20_000 {
            let Some((corners, raster)) = exact_triangle(&mut next, viewport) else {
                continue;
            };
            stepped += 1;
            let mut each = [(0, 0, 0, PixelNormal::default()); 1600];
            let mut count = 0;
            raster.walk_varying(0, 39, &InterpolatedNormal, |x, y, z, n| {
                each[count] = (x, y, z, n);
                count += 1;
            });
            // Both walks of the stepped normal: the fused loop, and the
            // split one that ARMv7-M takes, whatever the host.
            let stepped_normal = SteppedNormal::new(&raster);
            for split in [false, true] {
                let mut index = 0;
                let mut check = |x, y, z, n| {
                    assert_eq!((x, y, z, n), each[index], "{corners:?} split {split}");
                    index += 1;
                };
                if split {
                    raster.walk_varying(0, 39, &Split(stepped_normal), &mut check);
                } else {
                    raster.walk_varying(0, 39, &Fused(stepped_normal), &mut check);
                }
                assert_eq!(index, count, "{corners:?} split {split}");
            }
            pixels += count;
        }
        assert!(stepped > 5_000 && pixels > 100_000, "{stepped} {pixels}");
    }

    #[test]
    fn area_scale_against_exact_division() {
        let mut a = 1i64;
        while a < 1 << 31 {
            for area2 in [
                a,
                a + 1,
                a * 3 / 2 + 7,
                (2 * a - 1).min(i64::from(i32::MAX)),
            ] {
                let sc = AreaScale::new(area2 as i32);
                for v in [1i64, -1, 12345, -(1 << 40) + 3, (1 << 46) + 99] {
                    let want = (v as f64) * 256.0 / area2 as f64;
                    let got = sc.scale(v) as f64;
                    assert!(
                        (got - want).abs() <= want.abs() * 2f64.powi(-27) + 2.0,
                        "{area2} {v}"
                    );
                }
            }
            a *= 2;
        }
    }
}
