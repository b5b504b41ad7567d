//! The CRCs of the board example's frames, computed on the host.
//!
//! `boards/pico-st7789` draws the demo turntable (`boards/pico-st7789/
//! turntable.rs`: frames per turn, band height, bins) of the scene
//! `firmware/scenes.rs` calls `MAIN`, with the same demo setup. This test
//! renders its first frames here, checksums each with the firmware's own
//! display (`firmware/src/crc.rs`) and asserts the values in
//! `boards/pico-st7789/expected-crc.txt`, which the board's emulator harness
//! (`boards/pico-st7789/run.sh`) compares with the frames it rebuilds from
//! the SPI stream. Its last line is the board's clipping check (scene,
//! `clipped`, pose, CRC: turntable pose `turntable::CLIPPED_POSE` with the
//! mesh moved so that the near plane cuts it), which the test asserts
//! really clips.
//!
//! After a change to the core's output: `GLISTEN_BLESS=1 cargo test --test
//! integration board_crc::` rewrites the file.

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::Size;
use glisten::math::I16F16;
use glisten::math::trig::Angle;
use glisten::setup::{Budget, Material, demo};
use glisten::{Bins, Mesh, ProjectedVertex, RenderBuffers, RenderOptions, Scene, Shading, Stats};

// The firmware's checksum target and scenes: modules of the test binary
// (tests/main.rs), shared with `firmware_crc`.
use crate::{crc, scenes};

#[allow(dead_code)]
mod turntable {
    include!("../boards/pico-st7789/turntable.rs");
}

const EXPECTED_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/boards/pico-st7789/expected-crc.txt"
);

const HEADER: &str = "\
# CRC-32 (ISO-HDLC, pixels as big-endian Rgb565) of the first frames of the
# board example's turntable: scene, turntable, frame, CRC; then the
# clipping check (`clipped`: the mesh cut by the near plane, which the
# firmware draws before it measures its stack): scene, clipped, pose, CRC.
# Written and asserted by the host test tests/board_crc.rs;
# boards/pico-st7789/run.sh compares the frames the emulated firmware draws
# with them. After a change to the core's output:
# `GLISTEN_BLESS=1 cargo test --test integration board_crc::`.
";

/// What a board frame shows: turntable frame `n`, or the clipping check.
#[derive(Clone, Copy, Debug)]
enum Shot {
    Turntable(u32),
    Clipped,
}

/// CRC and counters of `shot`, rendered as the board does (its band height
/// and bins; `boards/pico-st7789/src/render.rs` makes the same pose).
fn frame_crc(data: &glisten_mesh::OwnedMesh, shot: Shot) -> (u32, Stats) {
    let spec = scenes::MAIN;
    let mesh = Mesh::new(&data.positions, &data.normals, &data.triangles).expect("valid mesh");
    let viewport = glisten::Viewport::new(spec.width, spec.height).expect("viewport");
    let camera = demo::camera(viewport, demo::DISTANCE).expect("camera");
    let shading = Shading::<Rgb565>::new(&Material::PLASTIC, &demo::lighting(), Budget::default())
        .expect("shading");
    let turntable = |n| demo::pose(&mesh, Angle::ZERO, n, turntable::FRAMES, demo::DISTANCE);
    let pose = match shot {
        Shot::Turntable(n) => turntable(n),
        // The pivot half the mesh's unit radius beyond the near plane.
        Shot::Clipped => {
            let mut pose = turntable(turntable::CLIPPED_POSE);
            let beyond = I16F16::from_bits(turntable::CLIPPED_BEYOND_NEAR_BITS);
            pose.position.z = -(camera.near() + beyond);
            pose
        }
    };
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let [r, g, b] = spec.background;
    let options = RenderOptions::new(Rgb565::new(r, g, b));
    let mut vertices = vec![ProjectedVertex::default(); mesh.vertex_count()];
    let pixels = usize::from(spec.width) * turntable::BAND_ROWS;
    let mut colors = vec![Rgb565::new(0, 0, 0); pixels];
    let mut depths = vec![0u16; pixels];
    let mut bins = vec![0u8; turntable::CHUNK_BYTES + Bins::memo_bytes(mesh.triangle_count())];
    let mut display = crc::CrcDisplay::new(Size::new(spec.width.into(), spec.height.into()));
    let stats = RenderBuffers::new(&mut vertices, &mut colors, &mut depths, &mut bins)
        .render(&scene, &pose, options, &mut display)
        .expect("render");
    (display.frame_crc().expect("whole frame written"), stats)
}

#[test]
fn board_crcs_match_the_host() {
    let text = std::fs::read_to_string(EXPECTED_PATH).unwrap_or_default();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = scenes::MAIN.mesh.load(root).expect("the demo mesh");
    let name = format!("{} turntable{}", scenes::MAIN.name, turntable::FRAMES);
    let mut lines: Vec<String> = (0..turntable::HOST_FRAMES)
        .map(|n| {
            let (crc, stats) = frame_crc(&data, Shot::Turntable(n));
            assert_eq!(stats.triangles_clipped, 0, "turntable frame {n} clips");
            format!("{name} {n} {crc:#010x}")
        })
        .collect();
    // The clipping check: it must clip, or the firmware's stack figure
    // would not cover the clipper.
    let (crc, stats) = frame_crc(&data, Shot::Clipped);
    assert!(
        stats.triangles_clipped > 0,
        "the board's clipping check clips nothing: {stats:?}"
    );
    println!(
        "{} {} {}: {crc:#010x}, {} triangles clipped, {} rasterized, {} pixels",
        scenes::MAIN.name,
        scenes::CLIPPED,
        turntable::CLIPPED_POSE,
        stats.triangles_clipped,
        stats.triangles_rasterized,
        stats.pixels_shaded
    );
    lines.push(format!(
        "{} {} {} {crc:#010x}",
        scenes::MAIN.name,
        scenes::CLIPPED,
        turntable::CLIPPED_POSE
    ));
    let body = lines.join("\n") + "\n";
    if std::env::var_os("GLISTEN_BLESS").is_some() {
        std::fs::write(EXPECTED_PATH, format!("{HEADER}{body}")).expect("write");
        return;
    }
    let recorded: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .collect();
    assert_eq!(
        recorded,
        lines.iter().map(String::as_str).collect::<Vec<_>>(),
        "boards/pico-st7789/expected-crc.txt is stale \
         (after an intended change to the output: \
         GLISTEN_BLESS=1 cargo test --test integration board_crc::)"
    );
}
