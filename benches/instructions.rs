//! Instruction counts under callgrind, through gungraun: the whole 36-frame
//! turntable of each scene in each mode (setup excluded), and the
//! per-triangle classifier alone.
//!
//! Needs `gungraun-runner` of the same version as the `gungraun` library on
//! the `PATH` (`benches/run.sh` installs it when missing). Run with
//! `cargo bench --bench instructions`; `benches/run.sh` turns the summaries
//! into the instruction table of `BENCHMARKS.md`.

// gungraun's `#[library_benchmark]` turns each function into a public module
// and accepts no other attribute on it (not even a doc comment), so the
// workspace's `missing_docs` cannot be met item by item in this file.
#![allow(
    missing_docs,
    reason = "gungraun's macros generate public modules that cannot carry docs"
)]

use std::hint::black_box;

use embedded_graphics::pixelcolor::Rgb565;
use glisten::classify::{HighlightCone, Test, TriangleNormals};
use glisten::{ShadingMode, Stats};
use gungraun::Callgrind;
use gungraun::prelude::*;

mod scenes;

use scenes::{BAND_ROWS, Case, FRAMES, Fixture, SHININESS};

/// The fixture for row `row` of `Case::instruction_rows()` (the `row_K`
/// benchmarks below list its indices), or `None` when its mesh is absent
/// (the benchmark then renders nothing and the report leaves the row out).
fn scene(row: usize) -> Option<Fixture> {
    Fixture::new(Case::instruction_rows()[row], BAND_ROWS)
}

/// The turntable in `mode`.
fn turntable(r: Option<Fixture>, mode: ShadingMode) -> Option<Stats> {
    r.map(|mut r| r.turntable(black_box(mode)))
}

#[library_benchmark(setup = scene)]
#[benches::row(args = [0, 1, 2, 3, 4, 5, 6, 7, 8])]
fn blinn(r: Option<Fixture>) -> Option<Stats> {
    black_box(turntable(r, ShadingMode::Blinn))
}

#[library_benchmark(setup = scene)]
#[benches::row(args = [0, 1, 2, 3, 4, 5, 6, 7, 8])]
fn lambert(r: Option<Fixture>) -> Option<Stats> {
    black_box(turntable(r, ShadingMode::Lambert))
}

#[library_benchmark(setup = scene)]
#[benches::row(args = [0, 1, 2, 3, 4, 5, 6, 7, 8])]
fn cutoff(r: Option<Fixture>) -> Option<Stats> {
    black_box(turntable(r, ShadingMode::Cutoff))
}

#[library_benchmark(setup = scene)]
#[benches::row(args = [0, 1, 2, 3, 4, 5, 6, 7, 8])]
fn adaptive(r: Option<Fixture>) -> Option<Stats> {
    black_box(turntable(r, ShadingMode::Adaptive))
}

#[library_benchmark(setup = scene)]
#[benches::row(args = [0, 1, 2, 3, 4, 5, 6, 7, 8])]
fn paper(r: Option<Fixture>) -> Option<Stats> {
    black_box(turntable(r, ShadingMode::Paper))
}

/// The classifier's inputs for the teapot at shininess `n`: every
/// triangle's vertex normals, and the highlight cone of the demo light in
/// model space for each turntable frame (as `Frame::new` builds it).
#[derive(Debug)]
struct ClassifierInput {
    normals: Vec<[glisten::math::Normal; 3]>,
    triangles: Vec<TriangleNormals>,
    cones: Vec<HighlightCone>,
}

fn classifier_input(n: u16) -> ClassifierInput {
    let case = Case::new(scenes::Model::Teapot, n, scenes::Lights::One);
    let r = Fixture::new(case, BAND_ROWS).expect("the built-in teapot");
    let shading = r.stage.shading::<Rgb565>();
    let light = &shading.lights()[0];
    let cones = (0..FRAMES as usize)
        .map(|f| {
            let pose = r.pose(f);
            let l = pose.to_model(light.direction()).expect("a light direction");
            let v = pose.viewer_in_model().expect("a viewer direction");
            let h = l.halfway(v).expect("L != -V");
            let cut = light.cutoff();
            HighlightCone::new(h, cut.cos_q30(), cut.margin_q30())
        })
        .collect();
    let normals: Vec<_> = r
        .mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| r.mesh.normals[usize::from(i)]))
        .collect();
    ClassifierInput {
        triangles: normals.iter().map(|&n| TriangleNormals::new(n)).collect(),
        normals,
        cones,
    }
}

/// The per-light half of the test over every (triangle, frame) pair.
fn classify_all(input: &ClassifierInput, test: Test) -> u32 {
    let mut blinn = 0;
    for cone in &input.cones {
        for tri in &input.triangles {
            blinn += u32::from(black_box(tri).needs_specular(cone, test));
        }
    }
    blinn
}

// The baseline: the same loop over (triangle, frame) pairs, no test.
#[library_benchmark(setup = classifier_input)]
#[benches::n(args = [SHININESS[0], SHININESS[1], SHININESS[2]])]
fn classify_loop(input: ClassifierInput) -> u32 {
    let mut touched = 0;
    for cone in &input.cones {
        for tri in &input.triangles {
            black_box((tri, cone));
            touched += 1;
        }
    }
    black_box(touched)
}

// `needs_specular(.., Test::Exact)` per (triangle, light).
#[library_benchmark(setup = classifier_input)]
#[benches::n(args = [SHININESS[0], SHININESS[1], SHININESS[2]])]
fn classify_exact(input: ClassifierInput) -> u32 {
    black_box(classify_all(&input, Test::Exact))
}

// `needs_specular(.., Test::EdgesOnly)` (the paper's test) per
// (triangle, light).
#[library_benchmark(setup = classifier_input)]
#[benches::n(args = [SHININESS[0], SHININESS[1], SHININESS[2]])]
fn classify_edges(input: ClassifierInput) -> u32 {
    black_box(classify_all(&input, Test::EdgesOnly))
}

// `TriangleNormals::new` per triangle (shared by all lights), once per
// frame.
#[library_benchmark(setup = classifier_input)]
#[benches::n(args = [SHININESS[1]])]
fn classify_setup(input: ClassifierInput) -> u32 {
    let mut wide = 0;
    for _ in &input.cones {
        for &n in &input.normals {
            let tri = TriangleNormals::new(black_box(n));
            black_box(&tri);
            wide += 1;
        }
    }
    black_box(wide)
}

library_benchmark_group!(
    name = frames,
    benchmarks = [blinn, lambert, cutoff, adaptive, paper]
);

library_benchmark_group!(
    name = classifier,
    benchmarks = [
        classify_loop,
        classify_exact,
        classify_edges,
        classify_setup
    ]
);

// Only instructions are reported: no cache simulation (it triples the run
// time).
main!(
    config = LibraryBenchmarkConfig::default().tool(Callgrind::with_args(["--cache-sim=no"]));
    library_benchmark_groups = frames,
    classifier
);
