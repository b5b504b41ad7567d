//! Properties of the highlight classifier (`glisten::classify`) on random
//! triangles of normals: it never calls a triangle Lambert when some
//! normal of it (dense barycentric sampling, renormalised) reaches the
//! cut-off, and it is tight: it rarely calls Blinn when nothing does.

use glisten::classify::{HighlightCone, Test, TriangleNormals};
use glisten::math::{Direction, Normal};
use glisten_tests::rng::Rng;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

const ONE_Q30: f64 = (1u64 << 30) as f64;

fn to_normal(v: [f64; 3]) -> Option<Normal> {
    Normal::from_direction(v.map(|c| (c * (1u64 << 40) as f64) as i64))
}

fn to_h(v: [f64; 3]) -> Option<Direction> {
    Direction::normalize(v.map(|c| (c * (1u64 << 40) as f64) as i64))
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Largest `n.H / |n|` over a barycentric grid of `k` steps per side, with
/// the quantised normals and the quantised (unnormalised) H, as the
/// renderer computes it.
fn sampled_max(n: &[[f64; 3]; 3], h: [f64; 3], k: usize) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for i in 0..=k {
        for j in 0..=(k - i) {
            let (a, b) = (i as f64 / k as f64, j as f64 / k as f64);
            let c = 1.0 - a - b;
            let m: [f64; 3] = core::array::from_fn(|d| a * n[0][d] + b * n[1][d] + c * n[2][d]);
            let len = norm(m);
            if len > 0.0 {
                best = best.max(dot(m, h) / len);
            }
        }
    }
    best
}

/// The exact maximum of `n.H / |n|` over the spherical triangle, in f64:
/// `|H|` if H is inside, else the best vertex or edge foot point.
fn exact_max(n: &[[f64; 3]; 3], h: [f64; 3]) -> f64 {
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let d = dot(n[0], cross(n[1], n[2]));
    let t: Vec<f64> = [(0, 1), (1, 2), (2, 0)]
        .iter()
        .map(|&(i, j)| dot(cross(n[i], n[j]), h))
        .collect();
    if (d > 0.0 && t.iter().all(|&x| x >= 0.0)) || (d < 0.0 && t.iter().all(|&x| x <= 0.0)) {
        return norm(h);
    }
    let mut best = n
        .iter()
        .map(|v| dot(*v, h) / norm(*v))
        .fold(f64::NEG_INFINITY, f64::max);
    for &(i, j) in &[(0, 1), (1, 2), (2, 0)] {
        let (a, b) = (n[i], n[j]);
        let (aa, bb, ab) = (dot(a, a), dot(b, b), dot(a, b));
        let (ha, hb) = (dot(h, a), dot(h, b));
        let det = aa * bb - ab * ab;
        if det <= 0.0 {
            continue;
        }
        let alpha = (ha * bb - hb * ab) / det;
        let beta = (hb * aa - ha * ab) / det;
        if alpha > 0.0 && beta > 0.0 {
            let p: [f64; 3] = core::array::from_fn(|k| alpha * a[k] + beta * b[k]);
            best = best.max(norm(p));
        }
    }
    best
}

/// Three unit normals around `centre`, spread by `spread`.
fn triangle(
    centre: [f64; 3],
    offsets: [[f64; 3]; 3],
    spread: f64,
) -> Option<([Normal; 3], [[f64; 3]; 3])> {
    let mut q = [Normal::PLUS_Z; 3];
    let mut f = [[0.0; 3]; 3];
    for k in 0..3 {
        let v: [f64; 3] = core::array::from_fn(|d| centre[d] + spread * offsets[k][d]);
        q[k] = to_normal(v)?;
        f[k] = q[k].to_i32().map(|c| f64::from(c) / 16384.0);
    }
    Some((q, f))
}

fn unit3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0f64..1.0).prop_filter("non-zero", |v| norm(*v) > 0.1)
}

proptest! {
    // Failing cases are saved beside this file (`*.regressions`): proptest's
    // default looks for a lib.rs, which a tests/ directory lacks.
    #![proptest_config(ProptestConfig {
        cases: 2000,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    /// Never false-Lambert: a triangle classed Lambert has no sampled
    /// normal with `n.H / |n| >= c`, under either test's Lambert verdict for
    /// `Exact`.
    #[test]
    fn lambert_means_no_point_reaches_the_cutoff(
        centre in unit3(),
        offsets in prop::array::uniform3(unit3()),
        spread in prop_oneof![0.001f64..0.02, 0.02f64..0.2, 0.2f64..1.0],
        towards in unit3(),
        near in 0.0f64..1.5,
        c in prop_oneof![0.3f64..0.9, 0.9f64..0.999, 0.999f64..0.999_99],
    ) {
        let Some((q, f)) = triangle(centre, offsets, spread) else { return Ok(()) };
        // H near the triangle often, so that the interesting cases happen.
        let h: [f64; 3] = core::array::from_fn(|d| centre[d] + near * towards[d]);
        let Some(hq) = to_h(h) else { return Ok(()) };
        let hf = hq.to_bits().map(|c| f64::from(c) / 32768.0);
        let cone = HighlightCone::new(hq, (c * ONE_Q30) as i32, 0);
        let cq = (((c * ONE_Q30) as i64) >> 1) as f64 / (1u64 << 29) as f64;
        let tri = TriangleNormals::new(q);
        if !tri.needs_specular(&cone, Test::Exact) {
            let best = sampled_max(&f, hf, 48);
            prop_assert!(best < cq + 1e-12, "Lambert but a sample reaches {best} >= {cq}");
            let exact = exact_max(&f, hf);
            prop_assert!(exact < cq + 1e-12, "Lambert but the exact max is {exact} >= {cq}");
        }
    }
}

/// Tightness: over many random cases near the decision boundary, how often
/// the exact test says Blinn while nothing reaches the cut-off. The only
/// sources are the conservative fast paths (the `|N|` slack on the vertex
/// test, and normals more than 90 degrees apart, which are always Blinn),
/// so for triangles within 90 degrees it must be rare. Also shows what the
/// paper's edges-only test gets wrong.
#[test]
fn tightness_and_the_paper_test() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut cases, mut blinn, mut false_blinn, mut false_blinn_sampled) = (0, 0, 0, 0);
    let (mut paper_misses, mut inside_cases) = (0, 0);
    while cases < 20_000 {
        let centre = rng.vec();
        let offsets = [rng.vec(), rng.vec(), rng.vec()];
        let spread = [0.01, 0.05, 0.2, 0.5][cases % 4];
        let Some((q, f)) = triangle(centre, offsets, spread) else {
            continue;
        };
        let tri = TriangleNormals::new(q);
        // Skip normals more than 90 degrees apart: always Blinn by design.
        if (0..3).any(|i| dot(f[i], f[(i + 1) % 3]) < 1e-3) {
            continue;
        }
        let towards = rng.vec();
        let h: [f64; 3] = core::array::from_fn(|d| centre[d] + spread * 1.5 * towards[d]);
        let Some(hq) = to_h(h) else { continue };
        let hf = hq.to_bits().map(|c| f64::from(c) / 32768.0);
        let exact = exact_max(&f, hf);
        // A cut-off just around the exact maximum, where mistakes would be.
        let c = (exact + (rng.uniform() - 0.5) * 0.02).clamp(0.05, 0.999_999);
        let cone = HighlightCone::new(hq, (c * ONE_Q30) as i32, 0);
        let cq = (((c * ONE_Q30) as i64) >> 1) as f64 / (1u64 << 29) as f64;
        cases += 1;
        let says_blinn = tri.needs_specular(&cone, Test::Exact);
        assert!(
            says_blinn || exact < cq + 1e-12,
            "false Lambert: exact max {exact} >= {cq}"
        );
        if says_blinn {
            blinn += 1;
            if exact < cq - 1e-9 {
                false_blinn += 1;
                if false_blinn <= 3 {
                    eprintln!(
                        "false Blinn: exact {exact} c {cq} spread {spread} normals {f:?} h {hf:?}"
                    );
                }
            }
            if sampled_max(&f, hf, 24) < cq {
                false_blinn_sampled += 1;
            }
        }
        if says_blinn && !tri.needs_specular(&cone, Test::EdgesOnly) {
            paper_misses += 1;
        }
        if exact >= norm(hf) - 1e-12 {
            inside_cases += 1;
        }
    }
    let rate = false_blinn as f64 / blinn as f64;
    eprintln!(
        "classifier tightness: {cases} cases near the threshold, {blinn} classed Blinn, \
         {false_blinn} of them with an exact maximum below c ({:.3}%), {false_blinn_sampled} \
         with no sample (24 steps) reaching c; the edges-only test missed {paper_misses} \
         (H inside the triangle in {inside_cases} cases)",
        100.0 * rate
    );
    assert!(rate < 0.005, "false-Blinn rate {rate}");
    assert!(
        paper_misses > 0,
        "the edges-only test should miss highlights inside triangles"
    );
}
