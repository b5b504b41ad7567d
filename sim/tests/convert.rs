//! `glisten-sim convert`: the generated Rust compiles (the fixtures'
//! outputs in `tests/data/*.rs` are `include!`d below, so this file only
//! builds if they do, with the mesh validated at compile time), is exactly
//! what `convert` writes today, holds exactly the mesh `--mesh FILE.obj`
//! loads, and renders the same pixels; with materials (`pair.obj` and
//! `pair.mtl`), its `MATERIALS` and `MESHES` rendered with `render_objects`
//! give exactly the simulator's pixels and counters.
//!
//! After an intended change of the loader or the output format, regenerate
//! the sources with
//!
//! ```text
//! GLISTEN_BLESS=1 cargo test -p glisten-sim --test sim convert::
//! ```

use crate::common;

use common::{TempDir, data, run_in, run_ok};
use embedded_graphics::pixelcolor::{Rgb565, RgbColor};
use embedded_graphics::prelude::{OriginDimensions, Point};
use glisten::setup::Budget;
use glisten::{Mesh, Object, ProjectedVertex, RenderBuffers, RenderOptions, Shading, ShadingMode};
use glisten_sim::cli::Cli;
use glisten_sim::meshes::{load_obj, load_obj_with_warnings};
use glisten_sim::run::{
    RenderSettings, Totals, compare, new_display, render_turntable, render_turntable_with_materials,
};
use glisten_sim::stage::Stage;

mod box_mesh {
    include!("data/box.rs");
}

mod gem_mesh {
    include!("data/gem.rs");
}

mod pair_mesh {
    include!("data/pair.rs");
}

/// The fixtures: OBJ file, committed conversion, and the included mesh.
fn fixtures() -> [(&'static str, &'static str, Mesh<'static>); 3] {
    [
        ("box.obj", "box.rs", box_mesh::MESH),
        ("gem.obj", "gem.rs", gem_mesh::MESH),
        ("pair.obj", "pair.rs", pair_mesh::MESH),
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
            "{rs} is stale: regenerate with GLISTEN_BLESS=1 cargo test -p glisten-sim --test sim convert::"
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

#[test]
fn included_materials_render_like_the_obj_file() {
    const FRAMES: u32 = 6;
    let cli = Cli::try_parse_from([
        "glisten-sim",
        "--size",
        "64x40",
        "--frames",
        &FRAMES.to_string(),
    ])
    .unwrap();
    let scene = Stage::from_args(&cli.render).unwrap();
    let loaded = load_obj_with_warnings(&data("pair.obj")).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    // The generated data holds the loader's materials and ranges.
    assert_eq!(loaded.materials.len(), pair_mesh::MATERIALS.len());
    for (k, range) in loaded.materials.iter().enumerate() {
        assert_eq!(
            range.material,
            Some(pair_mesh::MATERIALS[k]),
            "{}",
            range.name
        );
        let (start, end) = pair_mesh::RANGES[k];
        assert_eq!(range.triangles, start as usize..end as usize);
        assert_eq!(
            pair_mesh::MESHES[k].triangles(),
            &pair_mesh::TRIANGLES[start as usize..end as usize]
        );
    }
    let camera = scene.camera().unwrap();
    let shadings = pair_mesh::MATERIALS
        .map(|m| Shading::<Rgb565>::new(&m, &scene.lighting, Budget::default()).unwrap());
    let (w, h) = (64usize, 40usize);
    for (mode, band) in [(ShadingMode::Adaptive, Some(8)), (ShadingMode::Blinn, None)] {
        let settings = RenderSettings {
            mode,
            band,
            compare: false,
        };
        let simulated = render_turntable_with_materials::<Rgb565>(
            loaded.mesh.mesh().unwrap(),
            &loaded.materials,
            &scene,
            settings,
            |_| {},
        )
        .unwrap();
        // As firmware would: one object per range, one pose for all.
        let rows = usize::from(band.unwrap_or(h as u16));
        let mut vertices =
            vec![ProjectedVertex::default(); pair_mesh::MESHES.len() * pair_mesh::POSITIONS.len()];
        let mut colors = vec![Rgb565::BLACK; w * rows];
        let mut depths = vec![0u16; w * rows];
        let mut bins = vec![0u8; 2 * pair_mesh::TRIANGLES.len()];
        let mut image = new_display::<Rgb565>(&scene);
        let mut totals = Totals::default();
        for frame in 0..FRAMES {
            let pose = scene.pose(&pair_mesh::MESH, frame);
            let objects: Vec<Object<'_, Rgb565>> = pair_mesh::MESHES
                .iter()
                .zip(&shadings)
                .map(|(&mesh, shading)| Object {
                    mesh,
                    shading,
                    pose,
                })
                .collect();
            let stats = RenderBuffers::new(&mut vertices, &mut colors, &mut depths, &mut bins)
                .render_objects(
                    &camera,
                    &objects,
                    RenderOptions::new(Rgb565::BLACK).with_mode(mode),
                    &mut image,
                )
                .unwrap();
            totals.add(&stats);
        }
        assert_eq!(simulated.totals, totals, "{mode:?}");
        assert_eq!(compare(&simulated.image, &image), (0, 0), "{mode:?}");
        assert!(totals.stats.pixels_shaded > 0);
    }
}

#[test]
fn each_box_of_the_pair_shows_its_own_material() {
    let cli = Cli::try_parse_from(["glisten-sim", "--size", "96x64"]).unwrap();
    let scene = Stage::from_args(&cli.render).unwrap();
    let loaded = load_obj_with_warnings(&data("pair.obj")).unwrap();
    let names: Vec<&str> = loaded.materials.iter().map(|m| m.name.as_str()).collect();
    // Red comes first: the file's first face uses it.
    assert_eq!(names, ["red", "blue"]);
    let settings = RenderSettings {
        mode: ShadingMode::Adaptive,
        band: None,
        compare: false,
    };
    let out = render_turntable_with_materials::<Rgb565>(
        loaded.mesh.mesh().unwrap(),
        &loaded.materials,
        &scene,
        settings,
        |_| {},
    )
    .unwrap();
    // Sums of the channels (in 8-bit terms) of the lit pixels of each half.
    let size = out.image.size();
    let mut halves = [[0u64; 3]; 2];
    for y in 0..size.height as i32 {
        for x in 0..size.width as i32 {
            let c = out.image.get_pixel(Point::new(x, y));
            let half = usize::from(x >= size.width as i32 / 2);
            let rgb = [
                u64::from(c.r()) * 8,
                u64::from(c.g()) * 4,
                u64::from(c.b()) * 8,
            ];
            for k in 0..3 {
                halves[half][k] += rgb[k];
            }
        }
    }
    let [left, right] = halves;
    // Red box on the left (Kd 0.8 0.1 0.1), blue box on the right (Kd 0.1 0.2 0.9).
    assert!(
        left[0] > 4 * left[2] && left[0] > 4 * left[1],
        "left {left:?}"
    );
    assert!(
        right[2] > 3 * right[0] && right[2] > 2 * right[1],
        "right {right:?}"
    );
    // The same mesh in the demo material alone is red on both sides.
    let plain =
        render_turntable::<Rgb565>(loaded.mesh.mesh().unwrap(), &scene, settings, |_| {}).unwrap();
    assert!(compare(&plain.image, &out.image).1 > 0);
}
