//! The `convert` fuzz target's second half (see `fuzz/src/main.rs`): this
//! program compiles only if every source `convert` wrote does (each `MESH`
//! is validated at compile time), and it renders each included mesh and its
//! OBJ file through the simulator's renderer, in two modes, in bands, over
//! a short turntable, and fails on any difference.
//!
//! `glisten-fuzz-convert-check [DIR]`: the directory of `case0.obj` ..
//! `case3.obj` (default: the one the sources were included from).

use std::path::PathBuf;
use std::process::ExitCode;

use embedded_graphics::pixelcolor::Rgb565;
use glisten::{Mesh, ShadingMode};
use glisten_sim::cli::Cli;
use glisten_sim::meshes::load_obj;
use glisten_sim::run::{RenderSettings, compare, render_turntable};
use glisten_sim::stage::Stage;

mod case0 {
    include!(concat!(env!("GLISTEN_FUZZ_CASES_DIR"), "/case0.rs"));
}
mod case1 {
    include!(concat!(env!("GLISTEN_FUZZ_CASES_DIR"), "/case1.rs"));
}
mod case2 {
    include!(concat!(env!("GLISTEN_FUZZ_CASES_DIR"), "/case2.rs"));
}
mod case3 {
    include!(concat!(env!("GLISTEN_FUZZ_CASES_DIR"), "/case3.rs"));
}

const MESHES: [Mesh<'static>; 4] = [case0::MESH, case1::MESH, case2::MESH, case3::MESH];

fn main() -> ExitCode {
    let dir = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("GLISTEN_FUZZ_CASES_DIR")),
        PathBuf::from,
    );
    let compiled = PathBuf::from(env!("GLISTEN_FUZZ_CASES_DIR"));
    if std::fs::canonicalize(&dir).ok() != std::fs::canonicalize(&compiled).ok() {
        eprintln!(
            "compiled with the cases of {}, not {}: rebuild with GLISTEN_FUZZ_CASES={}",
            compiled.display(),
            dir.display(),
            dir.display()
        );
        return ExitCode::FAILURE;
    }
    let cli = Cli::try_parse_from(["glisten-sim", "--size", "40x32", "--frames", "3"])
        .expect("fixed options parse");
    let scene = Stage::from_args(&cli.render).expect("fixed scene");
    let mut failed = false;
    for (k, included) in MESHES.into_iter().enumerate() {
        let obj = dir.join(format!("case{k}.obj"));
        let loaded = match load_obj(&obj) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("case{k}: {e}");
                failed = true;
                continue;
            }
        };
        let from_file = loaded.mesh().expect("a loaded mesh validates");
        if included.positions() != from_file.positions()
            || included.normals() != from_file.normals()
            || included.triangles() != from_file.triangles()
        {
            eprintln!("case{k}: the included mesh differs from {}", obj.display());
            failed = true;
            continue;
        }
        for mode in [ShadingMode::Adaptive, ShadingMode::Blinn] {
            let settings = RenderSettings {
                mode,
                band: Some(7),
                compare: false,
            };
            let a = render_turntable::<Rgb565>(included, &scene, settings, |_| {});
            let b = render_turntable::<Rgb565>(from_file, &scene, settings, |_| {});
            match (a, b) {
                (Ok(a), Ok(b)) if a.totals == b.totals && compare(&a.image, &b.image) == (0, 0) => {
                }
                (a, b) => {
                    eprintln!(
                        "case{k} ({}): the included mesh renders differently: {:?} vs {:?}",
                        mode.name(),
                        a.map(|o| o.totals),
                        b.map(|o| o.totals)
                    );
                    failed = true;
                }
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        println!(
            "convert-check: {} included meshes render like their OBJ files",
            MESHES.len()
        );
        ExitCode::SUCCESS
    }
}
