//! Culling and clipping, between the vertex pass and the rasterizer.
//!
//! - A triangle whose three vertices are beyond the same viewport, near or
//!   far plane ([`Outcode::REJECT`]) is culled without further work.
//! - A triangle with a vertex behind the near plane, beyond the far plane or
//!   outside the guard band ([`Outcode::CLIP`]) is clipped in clip space
//!   (Sutherland-Hodgman), not dropped, and the resulting convex polygon is
//!   fanned into triangles.
//! - Back-facing and zero-area triangles are culled by the rasterizer's
//!   setup, from the sign of the area it computes anyway.
//!
//! Every plane is linear in clip space, `d(v) >= 0` inside:
//!
//! ```text
//! near:  w - near        far:  far - w
//! guard: G w 2^8 -+ K x,   G w 2^8 -+ K y     (K in Q8, G = 16368 sub-pixels)
//! ```
//!
//! and they are applied in that order: near first, so that every point the
//! guard planes see has `w >= near > 0`, where `d >= 0` means
//! `|K x / w| <= G` on the screen.
//!
//! **Which planes.** A vertex in front of the near plane has exact outcode
//! bits for the others, so a triangle whose vertices all are is clipped
//! against the planes its outcodes name. A vertex behind the near plane is
//! only flagged [`Outcode::NEAR`]: its far and guard bits would mean nothing
//! (for `w <= 0`, `x / w` has no screen position), and the vertices the near
//! plane makes on its edges are at `K x / near` sub-pixels, anywhere on the
//! screen. So a triangle with such a vertex is clipped against all six
//! planes. Each new vertex is then inside every plane up to the rounding of
//! its cut (below), and the projection's clamp to the guard band only
//! absorbs that rounding; before, a vertex made on the near plane far outside
//! the band was clamped to it whole, which moved it along the band's edge
//! and bent the triangle's sides (cracks, pixels drawn twice, a floor drawn
//! as a wedge).
//!
//! **The cut.** An edge crossing a plane is cut at
//! `p = p_in + (p_out - p_in) d_in / (d_in - d_out)`, always from the inside
//! vertex, the exact quotient rounded once (with no division: [`Cut`]).
//! On the near and far planes `d` is `w` less a constant, so `(w_out -
//! w_in) d_in / (d_in - d_out)` is exactly `-d_in` and the new `w` is
//! exactly `near` or `far`; on a guard
//! plane each coordinate is within half a 16.16 unit of the exact cut, so
//! the new vertex projects within `K / (2^17 w)` sub-pixels (per coordinate)
//! of the band's edge and the clamp moves it by no more.
//!
//! **Shared edges.** Two triangles sharing an edge cut it at the same
//! points: the cut depends only on the edge's two ends (from the inside one,
//! whichever way the triangle runs), and both triangles cut it against the
//! same planes. If an end is behind the near plane both are clipped against
//! all six; otherwise both ends have exact outcodes, every plane the edge
//! crosses is named by one of them and so by both triangles, and a plane only
//! one triangle names has both ends of the edge inside it and leaves the edge
//! alone. (An unclipped triangle's edges are inside every plane, and a vertex
//! shared with one projects in the clipper as in the vertex pass. The guard
//! bits come from the rounded screen position, the cuts from the exact
//! plane: the two can disagree only within a sub-pixel of the band's edge,
//! 1023 pixels from the centre, where no pixel centre is.)
//!
//! **What rounding still does.** The polygon's vertices are rounded to the
//! sub-pixel grid when projected. Where the near plane cuts a triangle just
//! behind one of its vertices, the near edge between the two new vertices
//! can be a sub-pixel long, at a shallow angle to the edges it joins; then
//! rounding can twist the polygon (the near edge points the wrong way), and
//! a fan piece crosses the edge shared with the neighbour, so a pixel there
//! may be drawn twice. No fan of snapped vertices avoids it: the two shared
//! edges then cross between sub-pixels. It takes the rasterizer drawing the
//! clipped polygon from its edge lines to remove it (`tests/clipping.rs`,
//! `twisted_near_edge`, keeps the case).
//!
//! The normal of a new vertex is the same blend of the two vertex normals
//! (not renormalised: it stays a positive combination, which is all the
//! shading needs).

use heapless::Vec;

use crate::math::Vec3;
use crate::math::clz::leading_zeros;
use crate::math::recip::Reciprocal;
use crate::math::wide::{mul_i32, mul_u32};
use crate::raster::ScreenVertex;
use crate::transform::{ClipVertex, GUARD, Outcode, Transform};

/// Most vertices a triangle can have after clipping by six planes.
pub(crate) const MAX_CLIPPED: usize = 9;

/// A polygon vertex while clipping. `P`: 3 to carry its model-space
/// position, 0 not to (only local lighting reads it; without it a polygon
/// takes 108 B less stack).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Point<const P: usize> {
    c: ClipVertex,
    normal: [i32; 3],
    /// Model space, 16.16 bits (for local lighting).
    position: [i32; P],
}

/// The clip planes, in the order they are applied, with their outcode bits.
const PLANES: [Outcode; 6] = [
    Outcode::NEAR,
    Outcode::FAR,
    Outcode::GUARD_X,
    Outcode::GUARD_X,
    Outcode::GUARD_Y,
    Outcode::GUARD_Y,
];

/// Signed distance of `c` to plane `k` (see the module doc), exactly.
///
/// Below 2^60 in magnitude, so an `i64` holds it: `|w|, |x|, |y| < 2^31`,
/// `G 2^8 < 2^23` and `K < 2^28` (in Q8, [`crate::Camera::perspective`]
/// bounds it by 2^20), so `G w 2^8` is below 2^53 and `K x` below 2^59.
/// Both factors of each product fit an `i32`: one 32 x 32 multiply each
/// ([`mul_i32`]; as 128-bit products they took about 25 instructions each
/// on the M4F, with the registers spilled around them).
fn distance(t: &Transform, k: usize, c: &ClipVertex) -> i64 {
    let cam = t.camera();
    match k {
        0 => i64::from(c.w) - i64::from(cam.near),
        1 => i64::from(cam.far) - i64::from(c.w),
        _ => {
            let g = mul_i32(GUARD << 8, c.w);
            let v = if k < 4 { c.x } else { c.y };
            let kv = mul_i32(cam.focal_q8 as i32, v);
            if k & 1 == 0 { g - kv } else { g + kv }
        }
    }
}

/// The cut of one edge by a plane: the point at `num / den` of the way
/// from the inside vertex (`num = d_in`, `den = d_in - d_out`, so `0 <= num
/// < den`), for each coordinate of the new vertex ([`Self::lerp`]).
///
/// Every distance is below 2^60 in magnitude ([`distance`]), so `den` is
/// below 2^61 and `num` and `den` fit a `u64` with room to spare.
#[derive(Clone, Copy, Debug)]
struct Cut {
    num: u64,
    den: u64,
    /// `floor(den / 2)`, the rounding term.
    half: u64,
    /// `floor(num 2^32 / den)`, below 2^32 as `num < den`.
    fraction: u32,
}

impl Cut {
    /// The cut of an edge whose inside end is `d_in >= 0` from the plane and
    /// its outside end `d_out < 0`. The fraction is the cut's one
    /// division, done without one: [`Self::estimate`] is within 3 of it, and
    /// the remainder `num 2^32 - f den` of that estimate `f`, in `[-3 den, 4
    /// den)` and so below 2^63 in magnitude (`den < 2^61`), is exact
    /// modulo 2^64 (two 32 x 32 products); three steps each way bring it
    /// into `[0, den)` and `f` to the floor. As 32 steps of binary long
    /// division it took about 450 instructions a cut on the M4F, as a
    /// 128-bit division 2,233. Out of line, as [`Self::lerp`] is.
    #[inline(never)]
    fn new(d_in: i64, d_out: i64) -> Self {
        debug_assert!(d_in >= 0 && d_out < 0 && d_in - d_out < 1 << 61);
        let (num, den) = (d_in as u64, (d_in - d_out) as u64);
        let mut fraction = Self::estimate(num, den);
        let step = den as i64;
        let mut rest = (num << 32).wrapping_sub(mul_mod_2_64(fraction, den)) as i64;
        for _ in 0..3 {
            if rest < 0 {
                rest += step;
                fraction -= 1;
            }
        }
        for _ in 0..3 {
            if rest >= step {
                rest -= step;
                fraction += 1;
            }
        }
        Self {
            num,
            den,
            half: den / 2,
            fraction,
        }
    }

    /// `floor(num 2^32 / den)` (for `num < den < 2^61`) within 3, from
    /// 32-bit words and one [`Reciprocal`]:
    ///
    /// - `n` and `d` are the top words of `num` and `den` shifted so that
    ///   `den`'s top bit is bit 63 (`2^31 <= d < 2^32`, `n <= d`). Exact
    ///   for `den < 2^32`; otherwise the dropped words move `n / d` by less
    ///   than `1 / d <= 2^-31`, so `X = n 2^32 / d` is within 2 of `num 2^32
    ///   / den` and its floor within 2 of the fraction.
    /// - `r` is the reciprocal of `m = floor(d / 2)` (`2^30 <= m < 2^31`):
    ///   `2^61 / m - 6 < r <= 2^61 / m`, so `f0 = floor(n r / 2^30)` is in
    ///   `(X - 25, X + 4]` (`r` less than 6 low costs `n 6 / 2^30 < 24`,
    ///   `m` for `d / 2` at most `n 2^31 / (2 m^2) <= 4`), still so when
    ///   capped to `2^32 - 1` (`X <= 2^32`).
    /// - Its remainder `e = n 2^32 - f0 d` is in `[-4 d, 25 d)`, below 2^37
    ///   in magnitude, so an `i64`, and `e / 64` an `i32`; `c = floor((e >>
    ///   6) r / 2^56)` is `e / d` to within 2^-21 (`r / 2^62` is `1 / d`
    ///   within `7 / 2^62`, and the shift drops less than 2^-25), so `f0 +
    ///   c` is within 1 of `floor(X)`, and capped to `0..2^32` within 3 of
    ///   the fraction.
    #[inline(always)]
    fn estimate(num: u64, den: u64) -> u32 {
        let (nh, nl) = ((num >> 32) as u32, num as u32);
        let (dh, dl) = ((den >> 32) as u32, den as u32);
        let (n, d) = if dh == 0 {
            let z = leading_zeros(dl); // num < den < 2^32: nh = 0
            (nl << z, dl << z)
        } else {
            let z = leading_zeros(dh); // 3..=31: den < 2^61
            ((nh << z) | (nl >> (32 - z)), (dh << z) | (dl >> (32 - z)))
        };
        let r = Reciprocal::new(d >> 1).mantissa();
        let f0 = (mul_u32(n, r as u32) >> 30).min(u64::from(u32::MAX)) as u32;
        let e = (u64::from(n) << 32).wrapping_sub(mul_u32(f0, d)) as i64;
        let c = mul_i32((e >> 6) as i32, r) >> 56;
        (i64::from(f0) + c).clamp(0, i64::from(u32::MAX)) as u32
    }

    /// `a + (b - a) num / den`, the quotient rounded half away from zero:
    /// `sign(b - a) Q`, `Q = floor((|b - a| num + floor(den / 2)) / den)`.
    /// Between `a` and `b`, so it fits an `i32`.
    ///
    /// With no division: `g = floor(|b - a| fraction / 2^32)` is at most
    /// `|b - a| num / den` (the fraction is floored) and more than it less
    /// 1 (`|b - a| < 2^32`), and the rounding term adds less than 1, so `Q`
    /// is `g`, `g + 1` or `g + 2`. The remainder `|b - a| num + floor(den /
    /// 2) - g den` is then in `[0, 3 den)`, below 2^63, so it is exact
    /// modulo 2^64: three 32 x 32 products ([`mul_u32`]) and 32-bit ones
    /// give it, and two compares with `den` give `Q`. Each of the nine
    /// coordinates of a new vertex had its own 128-bit division before: on
    /// the floor scene's M4F frame, 652 instructions a coordinate, 13% of
    /// the frame.
    #[inline(never)]
    fn lerp(&self, a: i32, b: i32) -> i32 {
        let diff = i64::from(b) - i64::from(a);
        let mag = diff.unsigned_abs() as u32; // below 2^32
        let mut q = (mul_u32(mag, self.fraction) >> 32) as u32; // g <= Q <= mag
        let mut rest = mul_mod_2_64(mag, self.num)
            .wrapping_add(self.half)
            .wrapping_sub(mul_mod_2_64(q, self.den));
        for _ in 0..2 {
            if rest >= self.den {
                rest -= self.den;
                q += 1;
            }
        }
        let q = i64::from(q);
        (i64::from(a) + if diff < 0 { -q } else { q }) as i32
    }
}

/// `x y` modulo 2^64: the low word's product exactly ([`mul_u32`]) plus the
/// high word's low word, shifted.
#[inline(always)]
fn mul_mod_2_64(x: u32, y: u64) -> u64 {
    mul_u32(x, y as u32).wrapping_add(u64::from(x.wrapping_mul((y >> 32) as u32)) << 32)
}

/// Sutherland-Hodgman against plane `k`, in place: `poly` (a convex
/// polygon of at most `MAX_CLIPPED - 1` vertices) becomes its part inside
/// the plane.
///
/// In place, because at most one edge of a convex polygon leaves the
/// plane, and only such an edge emits two vertices: after edge `i` (from
/// vertex `i` to `i + 1`) at most `i + 2` vertices are out, written over
/// entries up to `i + 1`, all of which that edge has read. The last edge
/// ends at the first vertex, kept from before any write. Out of line, so
/// that one copy of the cut arithmetic is on the stack (unrolled over the
/// six planes, with a polygon buffer each, the clipper took 2 KB).
#[inline(never)]
fn clip_by_plane<const P: usize>(t: &Transform, k: usize, poly: &mut Vec<Point<P>, MAX_CLIPPED>) {
    let n = poly.len();
    let Some(&first) = poly.first() else {
        return;
    };
    let d_first = distance(t, k, &first.c);
    let (mut a, mut da) = (first, d_first);
    let mut out = 0;
    let emit = |poly: &mut Vec<Point<P>, MAX_CLIPPED>, out: &mut usize, p: Point<P>| {
        match poly.get_mut(*out) {
            Some(slot) => *slot = p,
            // A convex polygon gains at most one vertex per plane, and it
            // has at most MAX_CLIPPED - 1: cannot fail.
            None => {
                let _ = poly.push(p);
            }
        }
        *out += 1;
    };
    for i in 0..n {
        let (b, db) = match poly.get(i + 1) {
            Some(&b) => (b, distance(t, k, &b.c)),
            None => (first, d_first),
        };
        if da >= 0 {
            // Until a vertex is dropped or added, `a` is still in its slot.
            if out == i {
                out += 1;
            } else {
                emit(poly, &mut out, a);
            }
        }
        if (da >= 0) != (db >= 0) {
            let (inside, outside, d_in, d_out) = if da >= 0 {
                (a, b, da, db)
            } else {
                (b, a, db, da)
            };
            let cut = Cut::new(d_in, d_out);
            let c = ClipVertex {
                x: cut.lerp(inside.c.x, outside.c.x),
                y: cut.lerp(inside.c.y, outside.c.y),
                w: cut.lerp(inside.c.w, outside.c.w),
            };
            let normal: [i32; 3] =
                core::array::from_fn(|j| cut.lerp(inside.normal[j], outside.normal[j]));
            let position: [i32; P] =
                core::array::from_fn(|j| cut.lerp(inside.position[j], outside.position[j]));
            emit(
                poly,
                &mut out,
                Point {
                    c,
                    normal,
                    position,
                },
            );
        }
        (a, da) = (b, db);
    }
    poly.truncate(out);
}

/// Clips a triangle (model-space positions, Q14 normals) against the planes
/// in `clip_bits` (the OR of its vertices' outcodes; all six planes if it
/// holds [`Outcode::NEAR`], see the module doc) and projects the result: a
/// convex polygon of up to [`MAX_CLIPPED`] screen vertices in the
/// triangle's winding, or fewer than three if nothing is left.
pub(crate) fn clip_triangle(
    t: &Transform,
    positions: [Vec3; 3],
    normals: [[i32; 3]; 3],
    clip_bits: Outcode,
) -> Vec<ScreenVertex, MAX_CLIPPED> {
    clip::<0>(t, positions, normals, clip_bits, None)
}

/// [`clip_triangle`], also pushing the polygon's model-space positions
/// (16.16 bits, for local lighting) to `model`, one per screen vertex.
pub(crate) fn clip_triangle_in_model(
    t: &Transform,
    positions: [Vec3; 3],
    normals: [[i32; 3]; 3],
    clip_bits: Outcode,
    model: &mut Vec<[i32; 3], MAX_CLIPPED>,
) -> Vec<ScreenVertex, MAX_CLIPPED> {
    clip::<3>(t, positions, normals, clip_bits, Some(model))
}

/// [`clip_triangle`] with `P`-element positions carried along, pushed to
/// `model` if given. Out of line: its polygon is not in its caller's frame
/// while the caller draws the pieces.
#[inline(never)]
fn clip<const P: usize>(
    t: &Transform,
    positions: [Vec3; 3],
    normals: [[i32; 3]; 3],
    clip_bits: Outcode,
    model: Option<&mut Vec<[i32; P], MAX_CLIPPED>>,
) -> Vec<ScreenVertex, MAX_CLIPPED> {
    let mut poly: Vec<Point<P>, MAX_CLIPPED> = Vec::new();
    for (p, n) in positions.into_iter().zip(normals) {
        // Capacity 9 > 3: cannot fail.
        let _ = poly.push(clip_point(t, p, n));
    }
    // Behind the near plane, a vertex's other bits mean nothing and the new
    // vertices on the near plane can be anywhere: clip against every plane.
    let clip_bits = if clip_bits.intersects(Outcode::NEAR) {
        Outcode::CLIP
    } else {
        clip_bits
    };
    for (k, &bit) in PLANES.iter().enumerate() {
        if clip_bits.intersects(bit) && poly.len() >= 3 {
            clip_by_plane(t, k, &mut poly);
        }
    }
    if poly.len() < 3 {
        return Vec::new();
    }
    project_polygon(t, &poly, model)
}

/// A vertex of the triangle to clip: in clip space, with its normal and
/// model-space position. Out of line, as [`clip_by_plane`] is: inlined
/// three times, the transform's temporaries took 370 B of stack.
#[inline(never)]
fn clip_point<const P: usize>(t: &Transform, p: Vec3, normal: [i32; 3]) -> Point<P> {
    let bits = p.to_bits();
    Point {
        c: t.clip_coords(p),
        normal,
        position: core::array::from_fn(|j| bits[j]),
    }
}

/// The screen vertices of a clipped polygon (and, with `model` given, its
/// model-space positions). Out of line, as [`clip_by_plane`] is: the
/// projection's temporaries and the planes' are not on the stack at once.
#[inline(never)]
fn project_polygon<const P: usize>(
    t: &Transform,
    poly: &Vec<Point<P>, MAX_CLIPPED>,
    mut model: Option<&mut Vec<[i32; P], MAX_CLIPPED>>,
) -> Vec<ScreenVertex, MAX_CLIPPED> {
    let mut screen = Vec::new();
    for p in poly {
        let v = t.project(&p.c, Outcode::NONE);
        let _ = screen.push(ScreenVertex {
            x: i32::from(v.x),
            y: i32::from(v.y),
            depth: i32::from(v.depth),
            inv_w: i32::from(v.inv_w),
            normal: p.normal,
        });
        if let Some(model) = model.as_deref_mut() {
            let _ = model.push(p.position);
        }
    }
    screen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Viewport;
    use crate::math::{I16F16, trig::Angle};
    use crate::transform::{Camera, Pose};

    /// The mesh unrotated and unscaled, 3 units in front of the camera.
    fn unrotated_pose() -> Pose {
        Pose::turntable(
            Vec3::ZERO,
            I16F16::ONE,
            Angle::ZERO,
            Angle::ZERO,
            I16F16::from_num(3),
        )
    }

    /// `a + (b - a) num / den`, rounded half away from zero, by one 128-bit
    /// division: the cut as [`Cut::lerp`] must give it.
    fn lerp_by_division(a: i32, b: i32, num: i128, den: i128) -> i32 {
        let d = i128::from(i64::from(b) - i64::from(a)) * num;
        let q = if d >= 0 {
            (d + den / 2) / den
        } else {
            -((-d + den / 2) / den)
        };
        (i64::from(a) + q as i64) as i32
    }

    /// The cut's fraction is the division's, and its coordinates without a
    /// division are the division's, over
    /// the distances' whole range (below 2^60 in magnitude), the ends of
    /// the `i32` range and the ties of the rounding. A mutant that corrects
    /// the first guess once instead of twice fails it.
    #[test]
    fn the_cut_is_the_division() {
        let mut next = crate::math::xorshift64(0x2545_F491_4F6C_DD1D);
        let ends = [i32::MIN, i32::MIN + 1, -1, 0, 1, i32::MAX - 1, i32::MAX];
        let check = |a: i32, b: i32, d_in: i64, d_out: i64| {
            let cut = Cut::new(d_in, d_out);
            let (d_in, d_out) = (i128::from(d_in), i128::from(d_out));
            let fraction = (d_in << 32) / (d_in - d_out);
            assert_eq!(i128::from(cut.fraction), fraction, "{d_in} {d_out}");
            let want = lerp_by_division(a, b, d_in, d_in - d_out);
            assert_eq!(cut.lerp(a, b), want, "{a} {b} {d_in} {d_out}");
        };
        for &a in &ends {
            for &b in &ends {
                for (d_in, d_out) in [
                    (0, -1),
                    (1, -1),
                    (1, -2),
                    (3, -1),
                    (1 << 54, -1),
                    (1, -(1 << 54)),
                    ((1 << 60) - 1, -1),
                    (1, -(1 << 60)),
                    ((1 << 60) - 1, -(1 << 60)),
                ] {
                    check(a, b, d_in, d_out);
                }
            }
        }
        for _ in 0..1_000_000 {
            let (r, s) = (next(), next());
            let bits = 1 + (r % 60) as u32;
            let d_in = (s >> (64 - bits)) as i64;
            let d_out = -1 - (next() >> (64 - 1 - (r >> 8) % 60)) as i64;
            check(next() as i32, next() as i32, d_in, d_out);
            // Small distances, where the rounding's ties are frequent.
            check(
                next() as i32 % 1000,
                next() as i32 % 1000,
                (r % 8) as i64,
                -1 - (s % 8) as i64,
            );
        }
    }

    /// [`Cut::estimate`] is within 3 of the fraction and [`Cut::new`]
    /// corrects it, where dropping the low words moves the estimate most
    /// (the divisor's top word near 2^31 or 2^32, the dividend's just below
    /// it, each low word at its ends) and at random. The estimate is 3 below
    /// there (so all three upward steps are needed) and 2 above (the bound
    /// allows 3).
    #[test]
    fn the_estimate_is_within_three() {
        let mut next = crate::math::xorshift64(0x1234_5678_9ABC_DEF1);
        let (mut low, mut high) = (0, 0);
        let mut check = |num: u64, den: u64| {
            let fraction = ((u128::from(num) << 32) / u128::from(den)) as i64;
            let off = i64::from(Cut::estimate(num, den)) - fraction;
            assert!(off.abs() <= 3, "{num} {den} {off}");
            (low, high) = (off.min(low), off.max(high));
            let cut = Cut::new(num as i64, num as i64 - den as i64);
            assert_eq!(i64::from(cut.fraction), fraction, "{num} {den}");
        };
        for s in 1..=29 {
            let m = (1u64 << s) - 1;
            let ends = [0, 1, m / 2, m - 1, m];
            for d in (1u64 << 31..(1 << 31) + 64).chain((1 << 32) - 64..1 << 32) {
                for n in d - 8..d {
                    for a in ends {
                        for b in ends {
                            check(n << s | a, d << s | b);
                        }
                    }
                }
            }
        }
        for _ in 0..1_000_000 {
            let den = next() >> (3 + next() % 61);
            if den > 0 {
                check(next() % den, den);
            }
        }
        assert_eq!((low, high), (-3, 2));
    }

    /// [`distance`] in 128-bit arithmetic, the module doc's formula with
    /// nothing to overflow.
    fn distance_wide(t: &Transform, k: usize, c: &ClipVertex) -> i128 {
        let cam = t.camera();
        let g = i128::from(GUARD) * (i128::from(c.w) << 8);
        let focal = i128::from(cam.focal_q8);
        match k {
            0 => i128::from(c.w) - i128::from(cam.near),
            1 => i128::from(cam.far) - i128::from(c.w),
            2 => g - focal * i128::from(c.x),
            3 => g + focal * i128::from(c.x),
            4 => g - focal * i128::from(c.y),
            _ => g + focal * i128::from(c.y),
        }
    }

    /// [`distance`] in 64 bits is the 128-bit one for every plane, at the
    /// ends of the `i32` range of each coordinate and at random, with the
    /// smallest `K`, the demo's, the largest a camera accepts (a 1-degree
    /// field of view can ask for more: refused) and `2^28 - 1`, the bound
    /// [`distance`] assumes. Narrower products (a 32-bit `G w 2^8`, or `K`
    /// cut to 27 bits) fail it.
    #[test]
    fn the_distance_fits_an_i64() {
        let wide = Viewport::new(2046, 2046).unwrap();
        let largest = (1..1000)
            .find_map(|i| Camera::perspective(wide, 1.0 + i as f32 / 100.0, 0.5, 10.0).ok())
            .unwrap();
        assert!(largest.focal_q8 > 1 << 27, "{}", largest.focal_q8);
        let pose = unrotated_pose();
        let mut next = crate::math::xorshift64(0xD1B5_4A32_D192_ED03);
        let ends = [i32::MIN, i32::MIN + 1, -1, 0, 1, i32::MAX - 1, i32::MAX];
        let demo = Camera::perspective(Viewport::new(240, 240).unwrap(), 60.0, 0.5, 10.0).unwrap();
        for focal in [1 << 7, demo.focal_q8, largest.focal_q8, (1 << 28) - 1] {
            let camera = Camera {
                focal_q8: focal,
                far: i32::MAX,
                ..largest
            };
            let t = Transform::new(&camera, &pose);
            let check = |c: ClipVertex| {
                for k in 0..PLANES.len() {
                    assert_eq!(
                        i128::from(distance(&t, k, &c)),
                        distance_wide(&t, k, &c),
                        "{focal} {k} {c:?}"
                    );
                }
            };
            for &x in &ends {
                for &y in &ends {
                    for &w in &ends {
                        check(ClipVertex { x, y, w });
                    }
                }
            }
            for _ in 0..100_000 {
                let [x, y, w] = [next(), next(), next()].map(|r| r as i32);
                check(ClipVertex { x, y, w });
            }
        }
    }

    /// Sutherland-Hodgman into a second buffer, the textbook way: what
    /// [`clip_by_plane`] does in place. It restates the distance in 128
    /// bits and the cut by the division, so that it shares no arithmetic
    /// with the code it checks.
    fn clip_by_plane_into<const P: usize>(
        t: &Transform,
        k: usize,
        poly: &Vec<Point<P>, MAX_CLIPPED>,
    ) -> Vec<Point<P>, MAX_CLIPPED> {
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (da, db) = (distance_wide(t, k, &a.c), distance_wide(t, k, &b.c));
            if da >= 0 {
                out.push(a).unwrap();
            }
            if (da >= 0) != (db >= 0) {
                let (inside, outside, d_in, d_out) = if da >= 0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let den = d_in - d_out;
                let cut = |p: i32, q: i32| lerp_by_division(p, q, d_in, den);
                out.push(Point {
                    c: ClipVertex {
                        x: cut(inside.c.x, outside.c.x),
                        y: cut(inside.c.y, outside.c.y),
                        w: cut(inside.c.w, outside.c.w),
                    },
                    normal: core::array::from_fn(|j| cut(inside.normal[j], outside.normal[j])),
                    position: core::array::from_fn(|j| {
                        cut(inside.position[j], outside.position[j])
                    }),
                })
                .unwrap();
            }
        }
        out
    }

    /// The in-place clip gives the textbook clip's polygon exactly, plane
    /// after plane, on triangles that straddle every plane in turn (the
    /// near and far planes and both sides of the guard band), with and
    /// without positions.
    #[test]
    fn clipping_in_place_matches_clipping_into_a_second_polygon() {
        let viewport = Viewport::new(240, 240).unwrap();
        let camera = Camera::perspective(viewport, 60.0, 0.5, 10.0).unwrap();
        let pose = unrotated_pose();
        let t = Transform::new(&camera, &pose);
        let mut next = crate::math::xorshift64(0x9E37_79B9_7F4A_7C15);
        let mut grown = 0;
        for _ in 0..20_000 {
            // w from behind the camera to beyond the far plane, x and y up
            // to 40 times w: far outside the guard band.
            let mut vertex = || {
                let w = (next() % (12 << 16)) as i32 - (1 << 16);
                let side = |r: u64| ((r % 81) as i32 - 40) * (w.abs().max(1 << 12) / 2);
                Point::<3> {
                    c: ClipVertex {
                        x: side(next()),
                        y: side(next()),
                        w,
                    },
                    normal: [next() as i16, next() as i16, next() as i16].map(i32::from),
                    position: [next() as i16, next() as i16, next() as i16].map(i32::from),
                }
            };
            let mut poly: Vec<Point<3>, MAX_CLIPPED> = Vec::new();
            for _ in 0..3 {
                poly.push(vertex()).unwrap();
            }
            let mut flat: Vec<Point<0>, MAX_CLIPPED> = poly
                .iter()
                .map(|p| Point {
                    c: p.c,
                    normal: p.normal,
                    position: [],
                })
                .collect();
            for k in 0..PLANES.len() {
                if poly.len() < 3 {
                    break;
                }
                let want = clip_by_plane_into(&t, k, &poly);
                let want_flat = clip_by_plane_into(&t, k, &flat);
                grown += usize::from(want.len() > poly.len());
                clip_by_plane(&t, k, &mut poly);
                clip_by_plane(&t, k, &mut flat);
                assert_eq!(poly, want, "plane {k}");
                assert_eq!(flat, want_flat, "plane {k}");
            }
        }
        // The case the in-place order exists for: a plane adding a vertex.
        assert!(grown > 1000, "{grown} polygons grew");
    }
}
