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
//! Attributes (depth, and the three components of the perspective-weighted
//! normal) are planes in screen space: `A(p) = A0 + gx (p.x - x0) + gy (p.y - y0)`
//! with `gx = (dy1 dA2 - dy2 dA1) / 2area` and `gy = (dx2 dA1 - dx1 dA2) / 2area`,
//! computed with one reciprocal of `2area` per triangle (30 significant
//! bits). Each row starts from the plane evaluated directly at that row, so
//! the value at a pixel does not depend on where a band starts, and steps
//! along the row with a per-pixel increment rounded to the value's unit:
//! after `k` pixels the drift is at most `k/2` units (below 2^-20 of a unit
//! normal across the widest viewport). The wrapping arithmetic is
//! deliberate: outside the triangle the planes extrapolate freely, and at
//! covered pixels the result is exact modulo 2^32 of an in-range value.

use crate::target::BandBuffer;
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

/// Fraction bits the attribute planes carry beyond the attribute's unit.
const PLANE_FRACTION: u32 = 8;

/// A front-facing triangle ready to rasterize: its pixel bounding box and
/// its edge and attribute planes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Setup {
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
    /// Attribute planes (depth in Q14 fraction, normal in Q30) at the centre
    /// of `(x_min, y_min)` with [`PLANE_FRACTION`] extra bits, and their
    /// per-pixel gradients in the same units.
    a: [i64; 4],
    a_dx: [i64; 4],
    a_dy: [i64; 4],
}

/// `2^PLANE_FRACTION / a` for a triangle's doubled area `a` (1 to 2^31),
/// as a 31-bit mantissa and a shift, built without a 64-bit division: the
/// area is normalised to `m` in `[2^30, 2^31)`, a 32-bit division gives
/// `2^61 / m` to 16 bits, and one Newton step `r += r (2^61 - m r) / 2^61`
/// brings it to within 2^-29.
#[derive(Clone, Copy, Debug)]
struct Reciprocal {
    /// `2^61 / m`, in `(2^30, 2^31]`.
    r: i64,
    /// `61 - PLANE_FRACTION - (s - 1)`, with `a = m / 2^(s-1)`.
    shift: u32,
}

impl Reciprocal {
    fn new(area2: i32) -> Self {
        let s = (area2 as u32).leading_zeros(); // area2 > 0, so s <= 31
        let m = i64::from((area2 as u32) << (s - 1));
        // 2^31 / (m >> 15) is 2^46 / m to 16 bits; times 2^15 it is 2^61 / m.
        let r0 = i64::from((1u32 << 31) / ((m >> 15) as u32)) << 15;
        let e = (1i64 << 61) - m * r0; // |e| < 2^47
        let r = r0 + ((r0 * (e >> 16)) >> 45);
        Self {
            r,
            shift: 61 - PLANE_FRACTION - (s - 1),
        }
    }

    /// `v * 2^PLANE_FRACTION / a`, floored, for `|v| < 2^47`: `v r` in two
    /// 64-bit products of its 24-bit halves.
    fn scale(self, v: i64) -> i64 {
        let (hi, lo) = (v >> 24, v & 0xFF_FFFF);
        let shift = self.shift as i64;
        if shift >= 24 {
            ((hi * self.r) >> (shift - 24)) + ((lo * self.r) >> shift)
        } else {
            // Only for a = 1 (s = 31): the products are small.
            ((hi * self.r) << (24 - shift)) + ((lo * self.r) >> shift)
        }
    }
}

/// The perspective weights of a triangle, scaled so the largest is in
/// `[2^15, 2^16)`: the interpolated normal is `sum b_i f_i N_i`, which the
/// renormalisation turns into the perspective-correct direction.
pub(crate) fn perspective_factors(inv_w: [i32; 3]) -> [i32; 3] {
    let max = inv_w.iter().copied().max().unwrap_or(1).max(1) as u32;
    let shift = max.leading_zeros().saturating_sub(16);
    inv_w.map(|w| w << shift)
}

/// The first and last pixel index whose centre lies in `[lo, hi]` (sub-pixel
/// coordinates from the centre of a viewport `size` pixels across), not
/// clamped: pixel `i` has its centre at `16 i + 8 - 8 size`, so they are
/// `ceil((lo - 8 + 8 size) / 16)` and `floor((hi - 8 + 8 size) / 16)`.
pub(crate) fn pixel_rows(lo: i32, hi: i32, size: i32) -> (i32, i32) {
    let first = (lo - 8 + 8 * size + SUBPIXELS - 1).div_euclid(SUBPIXELS);
    let last = (hi - 8 + 8 * size).div_euclid(SUBPIXELS);
    (first, last)
}

impl Setup {
    /// Sets up a triangle for a `viewport`; `None` if it is back-facing or
    /// has zero area.
    pub fn new(v: &[ScreenVertex; 3], viewport: Viewport) -> Option<Self> {
        let [v0, v1, v2] = v;
        let (dx1, dy1) = (v1.x - v0.x, v1.y - v0.y);
        let (dx2, dy2) = (v2.x - v0.x, v2.y - v0.y);
        // Each product is below 2^30 (guard band): the difference fits.
        let area2 = dy1 * dx2 - dx1 * dy2;
        if area2 <= 0 {
            return None;
        }
        let (w, h) = (i32::from(viewport.width()), i32::from(viewport.height()));
        let x_lo = v0.x.min(v1.x).min(v2.x);
        let x_hi = v0.x.max(v1.x).max(v2.x);
        let y_lo = v0.y.min(v1.y).min(v2.y);
        let y_hi = v0.y.max(v1.y).max(v2.y);
        let (x_min, x_max) = pixel_rows(x_lo, x_hi, w);
        let (x_min, x_max) = (x_min.max(0), x_max.min(w - 1));
        let (y_min, y_max) = pixel_rows(y_lo, y_hi, h);
        let (y_min, y_max) = (y_min.max(0), y_max.min(h - 1));
        let cx = SUBPIXELS * x_min + 8 - 8 * w;
        let cy = SUBPIXELS * y_min + 8 - 8 * h;

        let mut e = [0; 3];
        let mut e_dx = [0; 3];
        let mut e_dy = [0; 3];
        for (k, (a, b)) in [(v1, v2), (v2, v0), (v0, v1)].into_iter().enumerate() {
            let (dx, dy) = (b.x - a.x, b.y - a.y);
            let top_left = (dy == 0 && dx < 0) || dy > 0;
            let bias = if top_left { 0 } else { -1 };
            e[k] = dy * (cx - a.x) - dx * (cy - a.y) + bias;
            e_dx[k] = dy * SUBPIXELS;
            e_dy[k] = -dx * SUBPIXELS;
        }

        let recip = Reciprocal::new(area2);
        let f = perspective_factors([v0.inv_w, v1.inv_w, v2.inv_w]);
        let values = |k: usize| -> [i64; 3] {
            let vk = |vx: &ScreenVertex, fk: i32| -> i64 {
                if k == 0 {
                    i64::from(vx.depth) << 14
                } else {
                    i64::from(vx.normal[k - 1]) * i64::from(fk)
                }
            };
            [vk(v0, f[0]), vk(v1, f[1]), vk(v2, f[2])]
        };
        let mut a = [0i64; 4];
        let mut a_dx = [0i64; 4];
        let mut a_dy = [0i64; 4];
        for k in 0..4 {
            let [a0, a1, a2] = values(k);
            let (da1, da2) = (a1 - a0, a2 - a0);
            let gx_num = i64::from(dy1) * da2 - i64::from(dy2) * da1;
            let gy_num = i64::from(dx2) * da1 - i64::from(dx1) * da2;
            // Per sub-pixel, with PLANE_FRACTION extra bits.
            let gx = recip.scale(gx_num);
            let gy = recip.scale(gy_num);
            a[k] = (a0 << PLANE_FRACTION)
                .wrapping_add(gx.wrapping_mul(i64::from(cx - v0.x)))
                .wrapping_add(gy.wrapping_mul(i64::from(cy - v0.y)));
            a_dx[k] = gx.wrapping_mul(i64::from(SUBPIXELS));
            a_dy[k] = gy.wrapping_mul(i64::from(SUBPIXELS));
        }
        Some(Self {
            x_min,
            x_max,
            y_min,
            y_max,
            e,
            e_dx,
            e_dy,
            a,
            a_dx,
            a_dy,
        })
    }

    /// Walks the covered pixels of frame rows `y_from..=y_to` (clamped to
    /// the triangle), calling `pixel(x, y, z, n)` with the depth `z` and the
    /// interpolated normal `n` (Q15) of each. This is the inner loop of the
    /// renderer. Along a row the covered pixels are one run (the triangle
    /// is convex), so the walk steps only the edge functions up to the run,
    /// jumps the attributes there, and stops at its end; per covered pixel it
    /// costs seven additions and a sign test, plus `pixel`.
    #[inline(always)]
    pub fn walk(&self, y_from: i32, y_to: i32, mut pixel: impl FnMut(i32, i32, u16, [i32; 3])) {
        let y_from = self.y_min.max(y_from);
        let y_to = self.y_max.min(y_to);
        if self.x_min > self.x_max || y_from > y_to {
            return;
        }
        let step: [i32; 4] = self
            .a_dx
            .map(|g| ((g + (1 << (PLANE_FRACTION - 1))) >> PLANE_FRACTION) as i32);
        let first = i64::from(y_from - self.y_min);
        let mut e_row: [i32; 3] =
            core::array::from_fn(|k| self.e[k] + self.e_dy[k] * (y_from - self.y_min));
        // The planes advance exactly (integers) from row to row, so the value
        // at a pixel does not depend on the band the walk starts in.
        let mut a_row: [i64; 4] =
            core::array::from_fn(|k| self.a[k].wrapping_add(self.a_dy[k].wrapping_mul(first)));
        for y in y_from..=y_to {
            let mut e = e_row;
            let mut x = self.x_min;
            while x <= self.x_max && (e[0] | e[1] | e[2]) < 0 {
                for (ek, dx) in e.iter_mut().zip(self.e_dx) {
                    *ek += dx;
                }
                x += 1;
            }
            let skipped = x - self.x_min;
            let mut a: [i32; 4] = core::array::from_fn(|k| {
                ((a_row[k] >> PLANE_FRACTION) as i32).wrapping_add(step[k].wrapping_mul(skipped))
            });
            while x <= self.x_max && (e[0] | e[1] | e[2]) >= 0 {
                pixel(
                    x,
                    y,
                    (a[0] >> 14) as u16,
                    [a[1] >> 15, a[2] >> 15, a[3] >> 15],
                );
                for (ek, dx) in e.iter_mut().zip(self.e_dx) {
                    *ek += dx;
                }
                for (ak, sk) in a.iter_mut().zip(step) {
                    *ak = ak.wrapping_add(sk);
                }
                x += 1;
            }
            for (ek, dy) in e_row.iter_mut().zip(self.e_dy) {
                *ek += dy;
            }
            for (ak, dy) in a_row.iter_mut().zip(self.a_dy) {
                *ak = ak.wrapping_add(dy);
            }
        }
    }

    /// Rasterizes the rows of the triangle inside `band` (whose first row is
    /// frame row `band_y0`, `band_rows` rows): for each covered pixel nearer
    /// than the depth buffer, stores its depth and `shade(n)`. Returns the
    /// number of pixels shaded.
    #[inline(always)]
    pub fn rasterize<C: Copy>(
        &self,
        band: &mut BandBuffer<'_, C>,
        band_y0: i32,
        band_rows: i32,
        mut shade: impl FnMut([i32; 3]) -> C,
    ) -> u32 {
        let width = band.width;
        let mut shaded = 0;
        let (colors, depths) = (&mut *band.color, &mut *band.depth);
        self.walk(band_y0, band_y0 + band_rows - 1, |x, y, z, n| {
            let i = (y - band_y0) as usize * width + x as usize;
            if z < depths[i] {
                depths[i] = z;
                colors[i] = shade(n);
                shaded += 1;
            }
        });
        shaded
    }
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    #[test]
    fn reciprocal_within_2_pow_minus_28() {
        let mut a = 1i64;
        while a < 1 << 31 {
            for area2 in [
                a,
                a + 1,
                a * 3 / 2 + 7,
                (2 * a - 1).min(i64::from(i32::MAX)),
            ] {
                let area2 = area2 as i32;
                let rc = Reciprocal::new(area2);
                let s = (area2 as u32).leading_zeros();
                let got = rc.r as f64 * 2f64.powi(s as i32 - 1) / 2f64.powi(61);
                let exact = 1.0 / f64::from(area2);
                assert!(
                    (got / exact - 1.0).abs() < 2f64.powi(-28),
                    "{area2}: {got} vs {exact}"
                );
                // scale() against exact division, for small and large values.
                for v in [1i64, -1, 12345, -(1 << 40) + 3, (1 << 46) + 99] {
                    let want = (v as f64) * 256.0 / f64::from(area2);
                    let got = rc.scale(v) as f64;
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
