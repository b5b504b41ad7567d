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
//! vertex, in exact `i128` products rounded once. On the near and far planes
//! `d` is `w` less a constant, so `(w_out - w_in) d_in / (d_in - d_out)` is
//! exactly `-d_in` and the new `w` is exactly `near` or `far`; on a guard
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
use crate::raster::ScreenVertex;
use crate::transform::{ClipVertex, GUARD, Outcode, Transform};

/// Most vertices a triangle can have after clipping by six planes.
pub(crate) const MAX_CLIPPED: usize = 9;

#[derive(Clone, Copy, Debug)]
struct Point {
    c: ClipVertex,
    normal: [i32; 3],
    /// Model space, 16.16 bits (for local lighting).
    position: [i32; 3],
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

/// Signed distance of `c` to plane `k` (see the module doc).
fn distance(t: &Transform, k: usize, c: &ClipVertex) -> i128 {
    let cam = t.camera();
    let g = i128::from(GUARD) * (i128::from(c.w) << 8);
    let focal = i128::from(cam.focal_q8);
    match k {
        0 => i128::from(i64::from(c.w) - i64::from(cam.near)),
        1 => i128::from(i64::from(cam.far) - i64::from(c.w)),
        2 => g - focal * i128::from(c.x),
        3 => g + focal * i128::from(c.x),
        4 => g - focal * i128::from(c.y),
        _ => g + focal * i128::from(c.y),
    }
}

/// `a + (b - a) num / den`, rounded half away from zero, for
/// `0 <= num <= den`: between `a` and `b`, so it fits an `i32`.
fn lerp(a: i32, b: i32, num: i128, den: i128) -> i32 {
    let d = i128::from(i64::from(b) - i64::from(a)) * num;
    let q = if d >= 0 {
        (d + den / 2) / den
    } else {
        -((-d + den / 2) / den)
    };
    (i64::from(a) + q as i64) as i32
}

/// Clips a triangle (model-space positions, Q14 normals) against the planes
/// in `clip_bits` (the OR of its vertices' outcodes; all six planes if it
/// holds [`Outcode::NEAR`], see the module doc) and projects the result: a
/// convex polygon of up to [`MAX_CLIPPED`] screen vertices in the
/// triangle's winding, or fewer than three if nothing is left. With
/// `model` given, the polygon's model-space positions (16.16 bits, for local
/// lighting) are pushed to it, one per screen vertex.
pub(crate) fn clip_triangle(
    t: &Transform,
    positions: [Vec3; 3],
    normals: [[i32; 3]; 3],
    clip_bits: Outcode,
    mut model: Option<&mut Vec<[i32; 3], MAX_CLIPPED>>,
) -> Vec<ScreenVertex, MAX_CLIPPED> {
    let mut poly: Vec<Point, MAX_CLIPPED> = Vec::new();
    for (p, n) in positions.into_iter().zip(normals) {
        // Capacity 9 > 3: cannot fail.
        let _ = poly.push(Point {
            c: t.clip_coords(p),
            normal: n,
            position: p.to_bits(),
        });
    }
    // Behind the near plane, a vertex's other bits mean nothing and the new
    // vertices on the near plane can be anywhere: clip against every plane.
    let clip_bits = if clip_bits.intersects(Outcode::NEAR) {
        Outcode::CLIP
    } else {
        clip_bits
    };
    for (k, &bit) in PLANES.iter().enumerate() {
        if !clip_bits.intersects(bit) || poly.len() < 3 {
            continue;
        }
        let mut out: Vec<Point, MAX_CLIPPED> = Vec::new();
        for i in 0..poly.len() {
            let a = poly[i];
            let b = poly[(i + 1) % poly.len()];
            let (da, db) = (distance(t, k, &a.c), distance(t, k, &b.c));
            if da >= 0 {
                let _ = out.push(a);
            }
            if (da >= 0) != (db >= 0) {
                let (inside, outside, d_in, d_out) = if da >= 0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let den = d_in - d_out;
                let c = ClipVertex {
                    x: lerp(inside.c.x, outside.c.x, d_in, den),
                    y: lerp(inside.c.y, outside.c.y, d_in, den),
                    w: lerp(inside.c.w, outside.c.w, d_in, den),
                };
                let normal: [i32; 3] =
                    core::array::from_fn(|j| lerp(inside.normal[j], outside.normal[j], d_in, den));
                let position: [i32; 3] = core::array::from_fn(|j| {
                    lerp(inside.position[j], outside.position[j], d_in, den)
                });
                // A convex polygon gains at most one vertex per plane.
                let _ = out.push(Point {
                    c,
                    normal,
                    position,
                });
            }
        }
        poly = out;
    }
    let mut screen = Vec::new();
    if poly.len() < 3 {
        return screen;
    }
    for p in &poly {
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
