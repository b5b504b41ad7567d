//! Build script: picks the machine's `memory.x`, bakes the scene's mesh into
//! `static` arrays (flash) and the expected CRCs into constants.
//!
//! The scene is the machine's own (`scenes::MAIN` or `scenes::MICROBIT`), or
//! with the `peer` feature `scenes::PEER`, whose mesh is read here from
//! `../shared/meshes/teapot.obj` beside the repository, or with the `floor`
//! feature `scenes::FLOOR`, whose floor grid (`scenes::FloorGrid`) is baked
//! too, as module `floor`. The mesh is made on the host by the workspace's
//! mesh crate, `glisten-mesh`, as the host test makes it (`scenes.rs`), so
//! both render the same triangles, and written as
//! Rust by that crate's one generator (`glisten_mesh::rust`, which
//! `glisten-sim convert` uses too). Everything is written to `OUT_DIR`
//! (build output, never committed).

use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

// `scenes.rs` names each scene's `view::View`.
#[path = "src/view.rs"]
#[allow(dead_code, reason = "the build script only names the views")]
mod view;

mod scenes {
    include!("scenes.rs");
}

use glisten_mesh::OwnedMesh;
use scenes::FirmwareScene;

/// The modes the firmware renders, in order, with their names in
/// `expected-crc.txt`.
const MODES: [&str; 4] = ["blinn", "lambert", "cutoff", "adaptive"];


/// A machine: its feature, its QEMU name, its memory map and its own scene
/// (the one it renders without the `peer` or `floor` feature).
struct Machine {
    feature: &'static str,
    name: &'static str,
    memory: &'static str,
    scene: FirmwareScene,
    /// Whether it can hold the peer scene and the floor scene.
    peer: bool,
}

const MACHINES: [Machine; 3] = [
    Machine {
        feature: "MICROBIT",
        name: "microbit",
        memory: "memory/microbit.x",
        scene: scenes::MICROBIT,
        peer: false,
    },
    Machine {
        feature: "AN385",
        name: "mps2-an385",
        memory: "memory/mps2.x",
        scene: scenes::MAIN,
        peer: true,
    },
    Machine {
        feature: "AN386",
        name: "mps2-an386",
        memory: "memory/mps2.x",
        scene: scenes::MAIN,
        peer: true,
    },
];

/// How the firmware names the core it runs on, from the target.
fn core_name(machine: &Machine, target: &str) -> String {
    let core = match target.split('-').next().unwrap_or("") {
        "thumbv6m" if machine.name == "microbit" => "Cortex-M0",
        "thumbv6m" => "thumbv6m build",
        "thumbv7m" => "Cortex-M3, thumbv7m",
        "thumbv7em" => "Cortex-M4F, thumbv7em",
        other => other,
    };
    format!("{} ({core})", machine.name)
}

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=scenes.rs");
    println!("cargo:rerun-if-changed=src/view.rs");
    println!("cargo:rerun-if-changed=expected-crc.txt");
    println!("cargo:rerun-if-changed=memory");
    println!("cargo:rerun-if-env-changed=GLISTEN_BAND_ROWS");
    println!("cargo:rerun-if-env-changed=GLISTEN_BINNED");
    println!("cargo:rerun-if-env-changed=GLISTEN_BIN_BYTES");
    println!("cargo:rerun-if-env-changed=GLISTEN_FRAME_COUNT");

    let chosen: Vec<&Machine> = MACHINES
        .iter()
        .filter(|m| env::var_os(format!("CARGO_FEATURE_{}", m.feature)).is_some())
        .collect();
    let machine = match chosen.as_slice() {
        [m] => *m,
        _ => panic!("enable exactly one machine feature: microbit, an385 or an386"),
    };
    let peer = env::var_os("CARGO_FEATURE_PEER").is_some();
    assert!(
        !peer || machine.peer,
        "{} cannot hold the peer scene: build it for an385 or an386",
        machine.name
    );
    let floor = env::var_os("CARGO_FEATURE_FLOOR").is_some();
    assert!(
        !floor || machine.peer,
        "{} cannot hold the floor scene: build it for an385 or an386",
        machine.name
    );
    assert!(
        !(peer && floor),
        "enable at most one scene feature: peer or floor"
    );
    let mut scene = match (peer, floor) {
        (true, _) => scenes::PEER,
        (_, true) => scenes::FLOOR,
        _ => machine.scene,
    };
    // Fewer frames, for profile.sh: the figures are then the mean over them.
    if let Ok(v) = env::var("GLISTEN_FRAME_COUNT") {
        scene.frame_count = v
            .parse()
            .expect("GLISTEN_FRAME_COUNT must be a number of frames");
    }
    let target = env::var("TARGET").expect("cargo sets TARGET");

    fs::copy(machine.memory, out.join("memory.x")).expect("copy memory.x");
    println!("cargo:rustc-link-search={}", out.display());

    let band_rows = match env::var("GLISTEN_BAND_ROWS") {
        Ok(v) => v
            .parse()
            .expect("GLISTEN_BAND_ROWS must be a number of rows"),
        Err(_) => scene.band_rows,
    };
    let binned = match env::var("GLISTEN_BINNED").as_deref() {
        Ok("1") => true,
        Ok("0") => false,
        Ok(_) => panic!("GLISTEN_BINNED must be 0 or 1"),
        Err(_) => scene.binned,
    };
    let bin_bytes = match env::var("GLISTEN_BIN_BYTES") {
        Ok(v) => v
            .parse()
            .ok()
            .filter(|&b: &usize| b >= 2)
            .expect("GLISTEN_BIN_BYTES must be a number of bytes, at least 2"),
        Err(_) => scene.bin_bytes,
    };
    assert!(
        scenes::SCENES.iter().any(|s| s.name == scene.name),
        "scene {} is not in SCENES, so the host test would not check it",
        scene.name
    );
    assert!(
        scene.frame_count >= 1,
        "scene {} renders no frame",
        scene.name
    );
    assert!(
        (1..=usize::from(scene.height)).contains(&band_rows),
        "band height must be 1..={} rows",
        scene.height
    );

    let expected = fs::read_to_string("expected-crc.txt").expect("read expected-crc.txt");
    let crcs: Vec<u32> = MODES
        .iter()
        .chain([&scenes::CLIPPED])
        .map(|mode| {
            scenes::expected_crc(&expected, scene.name, mode).unwrap_or_else(|| {
                panic!(
                    "expected-crc.txt has no CRC for {} {mode}: run `GLISTEN_BLESS=1 \
                     cargo test --test integration firmware_crc::` in the repository root",
                    scene.name
                )
            })
        })
        .collect();

    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the firmware is a folder of the repository");
    if let Some(file) = scene.mesh.file(root) {
        println!("cargo:rerun-if-changed={}", file.display());
    }
    let mesh = scene
        .mesh
        .load(root)
        .unwrap_or_else(|e| panic!("scene {}: {e}", scene.name));
    let floor_mesh = scene.floor.map(|f| {
        f.mesh()
            .unwrap_or_else(|e| panic!("scene {}: {e}", scene.name))
    });
    assert_eq!(
        floor_mesh.is_some(),
        floor,
        "the `floor` feature renders the scenes with a floor, and only those"
    );
    // The classification memo of each object, and its drawable list if the
    // scene has one (the bins are shared between them by triangle count,
    // which leaves each its memo, its list and a few pairs).
    let per_mesh_bytes = [Some(&mesh), floor_mesh.as_ref()]
        .into_iter()
        .flatten()
        .map(|m| {
            let t = m.triangles.len();
            let list = if scene.drawable_list {
                glisten::Bins::list_bytes(t)
            } else {
                0
            };
            glisten::Bins::memo_bytes(t) + list
        })
        .sum::<usize>();
    let machine_name = core_name(machine, &target);
    fs::write(
        out.join("baked.rs"),
        scene_source(
            &scene,
            &machine_name,
            &mesh,
            floor_mesh.as_ref(),
            band_rows,
            binned.then(|| bin_bytes + per_mesh_bytes),
            &crcs,
        ),
    )
    .expect("write baked.rs");
}

/// The generated module: scene constants, the expected CRCs, and the mesh
/// as `glisten_mesh::rust` writes it (`static` arrays `POSITIONS`,
/// `NORMALS`, `TRIANGLES` and the `const MESH`, validated when it is
/// compiled), and with a floor the same for the floor in module `floor`.
fn scene_source(
    scene: &FirmwareScene,
    machine: &str,
    mesh: &OwnedMesh,
    floor: Option<&OwnedMesh>,
    band_rows: usize,
    bins: Option<usize>,
    crcs: &[u32],
) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "// Generated by build.rs from scenes.rs and expected-crc.txt."
    );
    let _ = writeln!(w, "/// The machine and core this build is for.");
    let _ = writeln!(w, "pub const MACHINE: &str = {machine:?};");
    let _ = writeln!(w, "/// Scene name, as in `expected-crc.txt`.");
    let _ = writeln!(w, "pub const NAME: &str = {:?};", scene.name);
    let _ = writeln!(w, "/// Viewport width, pixels.");
    let _ = writeln!(w, "pub const WIDTH: u16 = {};", scene.width);
    let _ = writeln!(w, "/// Viewport height, pixels.");
    let _ = writeln!(w, "pub const HEIGHT: u16 = {};", scene.height);
    let _ = writeln!(w, "/// Camera, lights, material and turntable.");
    let _ = writeln!(w, "pub const VIEW: View = View::{:?};", scene.view);
    let _ = writeln!(
        w,
        "/// First turntable frame rendered (its CRC is checked)."
    );
    let _ = writeln!(w, "pub const FRAME: u32 = {};", scene.frame);
    let _ = writeln!(
        w,
        "/// Frames rendered from `FRAME` on (the figures are means)."
    );
    let _ = writeln!(w, "pub const FRAME_COUNT: u32 = {};", scene.frame_count);
    let _ = writeln!(w, "/// Turntable frames per turn.");
    let _ = writeln!(w, "pub const FRAMES: u32 = {};", scene.frames);
    let _ = writeln!(w, "/// Background colour, Rgb565 channel codes.");
    let _ = writeln!(w, "pub const BACKGROUND: [u8; 3] = {:?};", scene.background);
    let _ = writeln!(w, "/// Rows per band.");
    let _ = writeln!(w, "pub const BAND_ROWS: usize = {band_rows};");
    let _ = writeln!(w, "/// Render with `Frame::draw_binned`.");
    let _ = writeln!(w, "pub const BINNED: bool = {};", bins.is_some());
    let _ = writeln!(w, "/// Bytes of `draw_binned`'s bins (0 unless binned).");
    let _ = writeln!(w, "pub const BIN_BYTES: usize = {};", bins.unwrap_or(0));
    let _ = writeln!(w, "/// Mesh vertices.");
    let _ = writeln!(w, "pub const VERTICES: usize = {};", mesh.positions.len());
    let _ = writeln!(w, "/// Floor vertices (0: no floor).");
    let _ = writeln!(
        w,
        "pub const FLOOR_VERTICES: usize = {};",
        floor.map_or(0, |f| f.positions.len())
    );
    let _ = writeln!(
        w,
        "/// Expected CRC of each mode, in the order of `MODES`, then of the clipping check."
    );
    let _ = writeln!(w, "pub const EXPECTED_CRC: [u32; 5] = {:#010x?};", crcs);
    let _ = writeln!(w);
    s.push_str(&glisten_mesh::rust::rust_source(
        mesh,
        &format!(
            "The mesh of scene {}: {} vertices, {} triangles.",
            scene.name,
            mesh.positions.len(),
            mesh.triangles.len()
        ),
    ));
    if let Some(floor) = floor {
        s.push_str("\n/// The floor, drawn after the mesh.\npub mod floor {\n");
        s.push_str(&glisten_mesh::rust::rust_source(
            floor,
            &format!(
                "The floor of scene {}: {} vertices, {} triangles.",
                scene.name,
                floor.positions.len(),
                floor.triangles.len()
            ),
        ));
        s.push_str("}\n");
    }
    s
}
