//! The highlight test: can any pixel of a triangle have a specular term
//! above the error budget? A pure function of the three vertex normals, the
//! half vector `H` and the cut-off `c`; this is the method of the seed paper,
//! corrected (see `docs/method.md` in the repository, sections 3 and 4).
//!
//! # Why it is exact
//!
//! Phong shading interpolates the vertex normals `NA, NB, NC` with
//! non-negative weights and renormalises. The directions it produces are
//! exactly the spherical triangle spanned by the three normals (perspective
//! weights are non-negative too), so a triangle can be shaded with Lambert
//! iff the maximum of `n.H` over that spherical triangle is below `c`. On the
//! sphere `n.H` has no critical point but `+-H`, so the maximum is 1 when `H`
//! lies inside the triangle and on its boundary otherwise:
//!
//! ```text
//! per triangle:   G_ij = Ni x Nj,  p_ij = Ni.Nj,  g2_ij = G_ij.G_ij,  D = NA.(NB x NC)
//! per light:      a_i = Ni.H,  t_ij = G_ij.H
//! Blinn  iff  some vertex:         a_i >= c |Ni|
//!         or  H inside:            D != 0 and every t_ij has the sign of D (or is 0)
//!         or  some edge interior:  u = |Nj|^2 a_i - p_ij a_j > 0  and  v = |Ni|^2 a_j - p_ij a_i > 0
//!                                  (the point of the great circle closest to H lies inside the arc)
//!                                  and  t_ij^2 <= (|H|^2 - c^2) g2_ij   (its cosine |H - (H.G^)G^| >= c)
//! ```
//!
//! No square root, division or trigonometry. Writing `|Ni|^2` where unit
//! normals would have 1 keeps the test exact for the quantised Q1.14
//! normals, which are unit only to within rounding, and `|H|^2` does the same
//! for the quantised `H`: the renderer's cosine is `n.H / |n|`, so the test
//! bounds exactly that.
//!
//! Every product is formed exactly in integers (`i64`, and `i128` for the two
//! squared edge terms), so the only approximation is the margin subtracted
//! from `c` ([`HighlightCone::new`]), which covers the renderer's own
//! per-pixel rounding. The seed paper tests only the vertices and edges
//! ([`Test::EdgesOnly`]): it misses highlights inside a triangle.
//!
//! # Cost
//!
//! The vertex test exits early for triangles that hold a highlight. For the
//! rest, a bounding cone rejects most triangles far from `H` before the edge
//! and inside tests: with `d` the longest chord between vertex normals, every
//! normal of the triangle is within `d` of each vertex normal, so
//! `max n.H <= max_i a_i/|Ni| + d |H|`; if that is below `c` the triangle is
//! Lambert. Per triangle and light this costs 9 multiplies for the `a_i`
//! plus a few for the bound; the 9 for the `p_ij` are shared by all lights.
//!
//! # Degenerate cases
//!
//! - Two equal normals: `G = 0`, so `u = v = 0` and that edge defers to its
//!   vertices; `D = 0` skips the inside test.
//! - All normals equal (a flat triangle): vertices only.
//! - Normals more than 90 degrees apart (`p_ij < 0`): the interpolated
//!   normal can get arbitrarily short, and the renderer's error bound
//!   assumes `|m| >= 1/sqrt(3)` (see `raster::DIRECTION_ERROR`), so
//!   the triangle is classed Blinn.

use crate::math::wide::mul_i32;
use crate::math::{Direction, Normal};

/// Which test to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Test {
    /// Vertices, edge interiors and the inside of the triangle: exact.
    Exact,
    /// Vertices and edge interiors only, as in the seed paper (with its
    /// formulas corrected): misses highlights inside a triangle.
    EdgesOnly,
}

/// The per-light, per-frame half of the test: `H` and the cut-off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HighlightCone {
    /// `H`.
    h: Direction,
    /// The cut-off `c`, Q29, at least 1.
    c: i64,
    /// `c^2`, Q58.
    c2: i64,
    /// `|H|^2 - c^2`, Q58 (negative when `c > |H|`: nothing reaches `c`).
    s2: i64,
    /// `c` is 0 or less after the margin: every triangle is Blinn.
    always: bool,
}

impl HighlightCone {
    /// The test for half vector `h` (unit to within rounding) and a
    /// cut-off `cos_q30` (Q30) lowered by `margin_q30` (Q30, see
    /// [`crate::shade::Cutoff`]), rounded down: both only ever make the test
    /// say Blinn more often.
    pub fn new(h: Direction, cos_q30: i32, margin_q30: i32) -> Self {
        let hh = h.length_squared(); // Q30
        let c = (i64::from(cos_q30) - i64::from(margin_q30)) >> 1; // Q29, floor
        let always = c <= 0;
        let c = c.clamp(1, 1 << 29);
        let c2 = c * c;
        Self {
            h,
            c,
            c2,
            s2: (hh << 28) - c2,
            always,
        }
    }

    /// The half vector.
    pub fn half_vector(&self) -> Direction {
        self.h
    }

    /// Whether some vertex of a triangle with these normals is within the
    /// cut-off for certain, so that [`TriangleNormals::needs_specular`] says
    /// Blinn for this light (it tests the same first): the cheap half of the
    /// test, with no [`TriangleNormals`] to build. `true` also when every
    /// triangle is Blinn. The normals by reference, as the mesh holds them:
    /// a triangle decided here is never copied.
    #[inline(always)]
    pub fn has_vertex_within(&self, normals: [&Normal; 3]) -> bool {
        self.always
            || normals
                .iter()
                .any(|n| self.clearly_within(i64::from(self.h.dot_q14(n.to_i32()))))
    }

    /// Whether a vertex with `a = N.H` (Q29) is within the cut-off for
    /// certain: `a >= c (1 + 2^-11) > c |N|`, with `|N|` within `2^-12` of 1.
    #[inline(always)]
    fn clearly_within(&self, a: i64) -> bool {
        a - (a.abs() >> 11) >= self.c
    }
}

/// The per-triangle half of the test: the vertex normals and what all lights
/// share. Building it costs 9 multiplies (the `|Ni|^2`) plus 9 (the `p_ij`).
#[derive(Clone, Copy, Debug)]
pub struct TriangleNormals {
    n: [[i32; 3]; 3],
    /// `|Ni|^2`, Q28.
    nn: [i32; 3],
    /// `p_ij` for the edges (0,1), (1,2), (2,0), Q28.
    p: [i32; 3],
    /// Upper bound of the largest squared chord between two vertex
    /// directions, Q58.
    chord2: i64,
    /// Some pair of normals is more than 90 degrees apart.
    wide: bool,
}

/// The edge pairs, in the order of [`TriangleNormals::p`].
const EDGES: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

impl TriangleNormals {
    /// The per-triangle quantities for three unit Q1.14 normals.
    pub fn new(normals: [Normal; 3]) -> Self {
        let n = normals.map(Normal::to_i32);
        let nn = n.map(|v| dot(v, v));
        let p = EDGES.map(|(i, j)| dot(n[i], n[j]));
        let p_min = p.iter().copied().min().unwrap_or(0);
        // chord^2 = 2 - 2 p / (|Ni||Nj|) <= 2 - 2 p (1 - 2^-11) for unit
        // normals within Normal::UNIT_TOLERANCE; round up by 2 units.
        let p_lo = i64::from(p_min) - (i64::from(p_min).max(0) >> 11) - 2;
        let chord2 = ((2i64 << 28) - 2 * p_lo).max(0) << 30;
        Self {
            n,
            nn,
            p,
            chord2,
            wide: p_min < 0,
        }
    }

    /// The least `N_i.N_j` over the three edges, Q28.
    pub fn min_dot(&self) -> i32 {
        self.p.iter().copied().min().unwrap_or(0)
    }

    /// Whether any pixel of the triangle can have `n.H / |n| >= c` for this
    /// light (`true`: shade it with Blinn).
    pub fn needs_specular(&self, cone: &HighlightCone, test: Test) -> bool {
        if cone.always || self.wide {
            return true;
        }
        let a = self.n.map(|v| cone.h.dot_q14(v)); // Q29
        // Vertices: a_i >= c |Ni|, with |Ni| within 2^-12 of 1.
        let mut upper = i64::MIN;
        for (i, &ai) in a.iter().enumerate() {
            let ai = i64::from(ai);
            if cone.clearly_within(ai) {
                return true;
            }
            let slack = ai.abs() >> 11;
            if ai + slack >= cone.c && vertex_exact(ai, self.nn[i], cone) {
                return true;
            }
            upper = upper.max(ai + slack);
        }
        // Bounding cone: max n.H <= max a_i/|Ni| + chord |H|, |H| <= 1 + 2^-15.
        let gap = cone.c - upper; // Q29, at most 2^30
        if gap > 0 && self.chord2 + (self.chord2 >> 13) < mul_i32(gap as i32, gap as i32) {
            return false;
        }
        self.exact_boundary_and_inside(&a, cone, test)
    }

    fn exact_boundary_and_inside(&self, a: &[i32; 3], cone: &HighlightCone, test: Test) -> bool {
        // H can be inside only if it is within the triangle's diameter of
        // every vertex: a_k >= |Nk| |H| cos(diameter), where cos(diameter) >=
        // p_min / (|Ni| |Nj|) >= p_min (1 - 2^-11) / 2^28. In Q29, with |Nk| and
        // |H| at least 1 - 2^-12 and 1 - 2^-15: a_k >= 2 p_min (1 - 2^-10). For
        // the small triangles of a smooth mesh this rules the inside test out
        // whenever some vertex is not already within the cut-off.
        let p_min = self.p.iter().copied().min().unwrap_or(0);
        let inside_floor = 2 * p_min - (p_min >> 9) - 1;
        if test == Test::Exact && a.iter().all(|&ak| ak >= inside_floor) {
            let g = EDGES.map(|(i, j)| cross(self.n[i], self.n[j])); // Q28
            let t = g.map(|gi| cone.h.dot_wide(gi)); // Q43
            // D = NA . (NB x NC), Q42.
            let d = dot_wide(g[1], self.n[0]);
            let inside =
                (d > 0 && t.iter().all(|&x| x >= 0)) || (d < 0 && t.iter().all(|&x| x <= 0));
            if inside {
                // The maximum is |H| itself.
                return cone.s2 >= 0;
            }
        }
        for (e, &(i, j)) in EDGES.iter().enumerate() {
            let (ai, aj, p) = (a[i], a[j], self.p[e]);
            // Foot of H on the great circle inside the arc: u > 0 and v > 0.
            if !foot_in_arc(self.nn[j], ai, p, aj) || !foot_in_arc(self.nn[i], aj, p, ai) {
                continue;
            }
            // Its cosine >= c:  t^2 <= (|H|^2 - c^2) g2.
            let g = cross(self.n[i], self.n[j]); // Q28
            let t = cone.h.dot_wide(g); // Q43
            let g2 = dot_wide(g, g); // Q56
            let lhs = (i128::from(t) * i128::from(t)) << 28; // Q114
            let rhs = i128::from(cone.s2) * i128::from(g2); // Q114
            if lhs <= rhs {
                return true;
            }
        }
        false
    }
}

/// Whether `nn a - p b > 0` (Q28 times Q29), exactly, for `nn, p` in
/// `[0, 2^28 (1 + 2^-11)]` and `|a|, |b| <= 2^29 (1 + 2^-12)`. The products of
/// the top bits of each factor (`>> 14`, 32-bit, a Cortex-M0's single-cycle
/// multiply) are each off by less than `2^15 + 2^14 + 1` from the exact
/// product over 2^28, so their difference is off by less than 2^17 and
/// decides the sign unless it is within `2^18` of zero, where the exact
/// 64-bit products do.
#[inline(always)]
fn foot_in_arc(nn: i32, a: i32, p: i32, b: i32) -> bool {
    let quick = (nn >> 14) * (a >> 14) - (p >> 14) * (b >> 14);
    if quick > 1 << 18 {
        true
    } else if quick < -(1 << 18) {
        false
    } else {
        mul_i32(nn, a) - mul_i32(p, b) > 0
    }
}

/// `a_i >= c |Ni|` exactly: `a_i > 0` and `a_i^2 >= c^2 |Ni|^2` (Q86).
fn vertex_exact(ai: i64, nn: i32, cone: &HighlightCone) -> bool {
    ai > 0 && (i128::from(ai * ai) << 28) >= i128::from(cone.c2) * i128::from(nn)
}

/// Dot product of two Q14 vectors: Q28, exact.
fn dot(a: [i32; 3], b: [i32; 3]) -> i32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Dot product of a Q`a` and a Q`b` vector: Q`a + b`, exact (the Q28 edge
/// normals with a Q14 normal or with themselves).
fn dot_wide(a: [i32; 3], b: [i32; 3]) -> i64 {
    mul_i32(a[0], b[0]) + mul_i32(a[1], b[1]) + mul_i32(a[2], b[2])
}

/// Cross product of two Q14 vectors: Q28, exact.
fn cross(a: [i32; 3], b: [i32; 3]) -> [i32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
#[allow(clippy::float_arithmetic)] // tests compare against f64 references
mod tests {
    use super::*;

    fn normal(x: f64, y: f64, z: f64) -> Normal {
        let s = (1u64 << 40) as f64;
        Normal::from_direction([(x * s) as i64, (y * s) as i64, (z * s) as i64]).unwrap()
    }

    fn cone(h: [f64; 3], c: f64) -> HighlightCone {
        let s = (1u64 << 40) as f64;
        let h = Direction::normalize(h.map(|x| (x * s) as i64)).unwrap();
        HighlightCone::new(h, (c * f64::from(1u32 << 30)) as i32, 0)
    }

    #[test]
    fn vertex_edge_and_inside_cases() {
        // A small triangle of normals around +z.
        let t = TriangleNormals::new([
            normal(0.1, 0.0, 1.0),
            normal(-0.05, 0.09, 1.0),
            normal(-0.05, -0.09, 1.0),
        ]);
        let c = 0.9999;
        // H at +z: inside the triangle, no vertex or edge reaches it.
        assert!(t.needs_specular(&cone([0.0, 0.0, 1.0], c), Test::Exact));
        assert!(!t.needs_specular(&cone([0.0, 0.0, 1.0], c), Test::EdgesOnly));
        // H at a vertex.
        assert!(t.needs_specular(&cone([0.1, 0.0, 1.0], c), Test::EdgesOnly));
        // H just beyond the middle of edge (1, 2), which is at x = -0.05.
        let h = [-0.052, 0.0, 1.0];
        assert!(t.needs_specular(&cone(h, 0.99999), Test::EdgesOnly));
        // Far away: Lambert under both tests.
        assert!(!t.needs_specular(&cone([1.0, 0.0, 0.2], 0.9), Test::Exact));
        assert!(!t.needs_specular(&cone([0.0, -1.0, 0.0], 0.5), Test::Exact));
    }

    #[test]
    fn a_vertex_within_the_cut_off_is_blinn() {
        // The cheap half of the test names a light only if the whole test
        // does, and it does name some: over a grid of half vectors and
        // cut-offs against one small triangle.
        let normals = [
            normal(0.1, 0.0, 1.0),
            normal(-0.05, 0.09, 1.0),
            normal(-0.05, -0.09, 1.0),
        ];
        let t = TriangleNormals::new(normals);
        let mut sure = 0;
        for i in -10..=10 {
            for j in -10..=10 {
                let h = [f64::from(i) * 0.02, f64::from(j) * 0.02, 1.0];
                for c in [0.9, 0.99, 0.999, 0.9999, 1.0] {
                    let cone = cone(h, c);
                    if cone.has_vertex_within(normals.each_ref()) {
                        sure += 1;
                        assert!(t.needs_specular(&cone, Test::EdgesOnly), "{h:?} {c}");
                    }
                }
            }
        }
        assert!(sure > 100 && sure < 21 * 21 * 5, "{sure}");
        // A cut-off at or below zero: every triangle is Blinn.
        assert!(cone([0.0, -1.0, 0.0], -0.5).has_vertex_within(normals.each_ref()));
    }

    #[test]
    fn degenerate_and_wide_triangles() {
        let z = normal(0.0, 0.0, 1.0);
        let flat = TriangleNormals::new([z, z, z]);
        assert!(!flat.needs_specular(&cone([0.0, 0.2, 1.0], 0.999), Test::Exact));
        assert!(flat.needs_specular(&cone([0.0, 0.01, 1.0], 0.999), Test::Exact));
        let wide = TriangleNormals::new([z, normal(0.0, 0.0, -1.0), normal(1.0, 0.0, 0.0)]);
        assert!(wide.needs_specular(&cone([0.0, 1.0, 0.0], 0.99), Test::Exact));
        // A cut-off at or below zero after the margin: always Blinn.
        let c = HighlightCone::new(Direction::PLUS_Z, 1000, 2000);
        assert!(flat.needs_specular(&c, Test::Exact));
    }
}
