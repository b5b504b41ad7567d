//! `glisten-sim convert`: the generated Rust compiles (the two fixtures'
//! outputs in `tests/data/*.rs` are `include!`d below, so this file only
//! builds if they do, with the mesh validated at compile time), is exactly
//! what `convert` writes today, holds exactly the mesh `--mesh FILE.obj`
//! loads, and renders the same pixels.
//!
//! After an intended change of the loader or the output format, regenerate
//! the sources with
//!
//! ```text
//! GLISTEN_BLESS=1 cargo test -p glisten-sim --test convert
//! ```

mod common;

use common::{TempDir, data, run_in, run_ok};
use embedded_graphics::pixelcolor::Rgb565;
use glisten::Mesh;
use glisten_sim::cli::Cli;
use glisten_sim::meshes::load_obj;
use glisten_sim::run::{RenderSettings, compare, render_turntable};
use glisten_sim::stage::Stage;

mod box_mesh {
    include!("data/box.rs");
}

mod gem_mesh {
    include!("data/gem.rs");
}

/// The fixtures: OBJ file, committed conversion, and the included mesh.
fn fixtures() -> [(&'static str, &'static str, Mesh<'static>); 2] {
    [
        ("box.obj", "box.rs", box_mesh::MESH),
        ("gem.obj", "gem.rs", gem_mesh::MESH),
    ]
}

#[test]
fn committed_conversions_are_current() {
    let dir = TempDir::new("convert-current");
    for (obj, rs, _) in fixtures() {
        let source = run_ok(dir.path(), &["convert", data(obj).to_str().unwrap()]);
        let committed = data(rs);
        if std::env::var_os("GLISTEN_BLESS").is_some() {
            std::fs::write(&committed, &source).unwrap();
            continue;
        }
        assert_eq!(
            std::fs::read_to_string(&committed).unwrap(),
            source,
            "{rs} is stale: regenerate with GLISTEN_BLESS=1 cargo test -p glisten-sim --test convert"
        );
    }
}

#[test]
fn out_writes_the_same_source() {
    let dir = TempDir::new("convert-out");
    let source = run_ok(dir.path(), &["convert", data("gem.obj").to_str().unwrap()]);
    let out = run_in(
        dir.path(),
        &[
            "convert",
            data("gem.obj").to_str().unwrap(),
            "--out",
            "gem.rs",
        ],
    );
    assert!(out.status.success());
    assert_eq!(std::fs::read_to_string(dir.join("gem.rs")).unwrap(), source);
}

#[test]
fn included_meshes_hold_what_the_loader_loads() {
    for (obj, _, mesh) in fixtures() {
        let loaded = load_obj(&data(obj)).unwrap();
        assert_eq!(mesh.positions(), loaded.positions.as_slice(), "{obj}");
        assert_eq!(mesh.normals(), loaded.normals.as_slice(), "{obj}");
        assert_eq!(mesh.triangles(), loaded.triangles.as_slice(), "{obj}");
    }
    // The box's 8 corners split into 3 vertices each (one per face normal);
    // the gem's repeated top vertex is merged.
    assert_eq!(box_mesh::MESH.vertex_count(), 24);
    assert_eq!(box_mesh::MESH.triangle_count(), 12);
    assert_eq!(gem_mesh::MESH.vertex_count(), 6);
}

#[test]
fn included_meshes_render_like_the_obj_files() {
    use clap::Parser;
    let cli = Cli::try_parse_from(["glisten-sim", "--size", "48x40", "--frames", "6"]).unwrap();
    let scene = Stage::from_args(&cli.render).unwrap();
    let settings = RenderSettings {
        mode: glisten::ShadingMode::Adaptive,
        band: Some(8),
        compare: false,
    };
    for (obj, _, mesh) in fixtures() {
        let loaded = load_obj(&data(obj)).unwrap();
        let a = render_turntable::<Rgb565>(mesh, &scene, settings, |_| {}).unwrap();
        let b =
            render_turntable::<Rgb565>(loaded.mesh().unwrap(), &scene, settings, |_| {}).unwrap();
        assert_eq!(a.totals, b.totals, "{obj}");
        assert_eq!(compare(&a.image, &b.image), (0, 0), "{obj}");
        assert!(a.totals.stats.pixels_shaded > 0);
    }
}
