//! Golden images: a few small scenes rendered by the binary must match the
//! PNGs committed in `tests/golden/` pixel for pixel (the core is integer
//! arithmetic, so the pixels are the same on every machine).
//!
//! After an intended change of the rendering, regenerate them with
//!
//! ```text
//! GLISTEN_BLESS=1 cargo test -p glisten-sim --test sim golden::
//! ```
//!
//! and look at the new images before committing them.

use crate::common;

use std::path::Path;

use common::{TempDir, data, package_dir, run_ok};
use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::{OriginDimensions, Point};
use embedded_graphics_simulator::SimulatorDisplay;

/// Each golden image: its name and the options that render it.
const SCENES: &[(&str, &[&str])] = &[
    // The demo scene, small.
    ("teapot", &["--size", "64x64"]),
    // Two lights, rgb888, blinn mode, in bands of 5 rows.
    (
        "torus-blinn-rgb888",
        &[
            "--mesh",
            "torus",
            "--size",
            "64x48",
            "--format",
            "rgb888",
            "--mode",
            "blinn",
            "--light",
            "0.3,0.8,0.5",
            "--light",
            "-0.7,0.1,0.4",
            "--shininess",
            "16",
            "--yaw",
            "30",
            "--band",
            "5",
        ],
    ),
    // Cutoff mode, a coloured material, tilted away, enlarged.
    (
        "icosphere-cutoff",
        &[
            "--mesh",
            "icosphere:3",
            "--size",
            "40x40",
            "--mode",
            "cutoff",
            "--pitch",
            "-20",
            "--yaw",
            "45",
            "--color",
            "0.2,0.5,0.9",
            "--scale",
            "2",
        ],
    ),
    // Paper mode on the coarse sphere with a sharp highlight.
    (
        "sphere-paper",
        &[
            "--mesh",
            "sphere:12x6",
            "--size",
            "48x48",
            "--mode",
            "paper",
            "--shininess",
            "1000",
        ],
    ),
    // The built-in scene: five objects of their own materials, two lights.
    ("gems", &["--scene", "gems", "--size", "96x64"]),
    // The other: the teapot on a floor clipped at the near plane, under a
    // point light.
    ("floor", &["--scene", "floor", "--size", "96x64"]),
];

/// The OBJ fixtures, rendered from `tests/data/`.
const OBJ_SCENES: &[(&str, &str, &[&str])] = &[
    // Quads, one normal per face: split vertices, flat faces.
    (
        "box",
        "box.obj",
        &["--size", "48x48", "--yaw", "30", "--pitch", "25"],
    ),
    // No normals, a repeated vertex: merged, smooth normals; lambert mode.
    (
        "gem",
        "gem.obj",
        &["--size", "48x48", "--yaw", "20", "--mode", "lambert"],
    ),
];

fn load(path: &Path) -> SimulatorDisplay<Rgb888> {
    SimulatorDisplay::load_png(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

fn check(name: &str, args: &[&str]) {
    let dir = TempDir::new(&format!("golden-{name}"));
    let mut all = args.to_vec();
    all.extend(["--out", "out.png"]);
    run_ok(dir.path(), &all);
    let rendered = dir.join("out.png");
    let golden = package_dir()
        .join("tests/golden")
        .join(format!("{name}.png"));
    if std::env::var_os("GLISTEN_BLESS").is_some() {
        std::fs::copy(&rendered, &golden).unwrap();
        println!("blessed {}", golden.display());
        return;
    }
    assert!(
        golden.exists(),
        "{} is missing: run GLISTEN_BLESS=1 cargo test -p glisten-sim --test sim golden::",
        golden.display()
    );
    let (got, want) = (load(&rendered), load(&golden));
    assert_eq!(got.size(), want.size(), "{name}: size");
    let size = want.size();
    let differing: Vec<Point> = (0..size.height as i32)
        .flat_map(|y| (0..size.width as i32).map(move |x| Point::new(x, y)))
        .filter(|&p| got.get_pixel(p) != want.get_pixel(p))
        .collect();
    assert!(
        differing.is_empty(),
        "{name}: {} pixels differ from {} (first at {:?}); if the change is intended, \
         regenerate with GLISTEN_BLESS=1 cargo test -p glisten-sim --test sim golden::",
        differing.len(),
        golden.display(),
        differing[0]
    );
}

#[test]
fn built_in_scenes_match_their_golden_images() {
    for (name, args) in SCENES {
        check(name, args);
    }
}

#[test]
fn obj_scenes_match_their_golden_images() {
    for (name, file, args) in OBJ_SCENES {
        let path = data(file);
        let mut all = vec!["--mesh", path.to_str().unwrap()];
        all.extend_from_slice(args);
        check(name, &all);
    }
}
