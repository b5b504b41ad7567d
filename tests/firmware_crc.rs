//! The CRCs the firmware must print, computed on the host.
//!
//! Renders each scene of `firmware/scenes.rs` (the same file the firmware's
//! build script bakes into flash) in each firmware mode with the same demo
//! setup, checksums the frame with the firmware's own display
//! (`firmware/src/crc.rs`), and asserts the values in
//! `firmware/expected-crc.txt`, which the firmware embeds and `firmware/run.sh`
//! compares with what QEMU prints. The core is integer arithmetic, so the
//! values are the same on every target.
//!
//! After a change to the core's output: `GLISTEN_BLESS=1 cargo test --test
//! firmware_crc` rewrites the file.

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::Size;
use glisten::math::trig::Angle;
use glisten::setup::{Budget, Material, demo};
use glisten::{
    BandBuffer, Frame, Mesh, ProjectedVertex, RenderOptions, Scene, Shading, ShadingMode,
};

#[path = "../firmware/src/crc.rs"]
mod crc;

mod scenes {
    include!("../firmware/scenes.rs");
}

use crc::{Crc32, CrcDisplay};
use scenes::{MeshData, SceneSpec};

const EXPECTED_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/firmware/expected-crc.txt");

/// The firmware's modes, in its order.
const MODES: [ShadingMode; 4] = [
    ShadingMode::Blinn,
    ShadingMode::Lambert,
    ShadingMode::Cutoff,
    ShadingMode::Adaptive,
];

/// CRC of `spec` rendered in `mode` in bands of `band_rows` rows (with
/// `Frame::draw_binned` if `binned`), and the number of shaded pixels.
fn render(
    spec: &SceneSpec,
    data: &MeshData,
    mode: ShadingMode,
    band_rows: usize,
    binned: bool,
) -> (u32, u32) {
    let mesh = Mesh::new(&data.positions, &data.normals, &data.triangles).expect("valid mesh");
    let viewport = glisten::Viewport::new(spec.width, spec.height).expect("viewport");
    let camera = demo::camera(viewport, demo::DISTANCE).expect("camera");
    let lighting = demo::lighting();
    let shading =
        Shading::<Rgb565>::new(&Material::PLASTIC, &lighting, Budget::default()).expect("shading");
    let pose = demo::pose(&mesh, Angle::ZERO, spec.frame, spec.frames, demo::DISTANCE);
    let scene = Scene {
        mesh,
        shading: &shading,
        camera: &camera,
    };
    let [r, g, b] = spec.background;
    let options = RenderOptions::new(Rgb565::new(r, g, b)).with_mode(mode);
    let mut vertices = vec![ProjectedVertex::default(); mesh.vertex_count()];
    let pixels = usize::from(spec.width) * band_rows;
    let mut colors = vec![Rgb565::new(0, 0, 0); pixels];
    let mut depths = vec![0u16; pixels];
    let mut band = BandBuffer::new(&mut colors, &mut depths, spec.width).expect("band");
    let mut display = CrcDisplay::new(Size::new(spec.width.into(), spec.height.into()));
    let mut frame = Frame::new(&scene, &pose, options, &mut vertices).expect("frame");
    let stats = if binned {
        let mut bins = vec![0u8; mesh.triangle_count()];
        frame.draw_binned(&mut band, &mut bins, &mut display)
    } else {
        frame.draw(&mut band, &mut display)
    }
    .expect("draw");
    (
        display.frame_crc().expect("whole frame written"),
        stats.pixels_shaded,
    )
}

#[test]
fn firmware_crcs_match_the_host() {
    let text = std::fs::read_to_string(EXPECTED_PATH).expect("read expected-crc.txt");
    let bless = std::env::var_os("GLISTEN_BLESS").is_some();
    let mut lines = Vec::new();
    let mut wrong = Vec::new();
    for spec in scenes::SCENES {
        let data = MeshData::generate(spec.mesh);
        for mode in MODES {
            let (crc, pixels) = render(&spec, &data, mode, spec.band_rows, spec.binned);
            println!(
                "{} {} {crc:#010x} ({pixels} pixels shaded)",
                spec.name,
                mode.name()
            );
            lines.push(format!("{} {} {crc:#010x}", spec.name, mode.name()));
            let expected = scenes::expected_crc(&text, spec.name, mode.name());
            if expected != Some(crc) {
                wrong.push(format!(
                    "{} {}: host {crc:#010x}, expected-crc.txt {expected:#010x?}",
                    spec.name,
                    mode.name()
                ));
            }
        }
    }
    if bless {
        let header: String = text
            .lines()
            .take_while(|l| l.starts_with('#'))
            .map(|l| format!("{l}\n"))
            .collect();
        std::fs::write(EXPECTED_PATH, header + &lines.join("\n") + "\n").expect("write");
        return;
    }
    assert!(
        wrong.is_empty(),
        "{}\n(after an intended change to the output: GLISTEN_BLESS=1 cargo test --test firmware_crc)",
        wrong.join("\n")
    );
}

#[test]
fn band_height_and_binning_do_not_change_the_pixels() {
    let spec = scenes::MAIN;
    let data = MeshData::generate(spec.mesh);
    let rows = usize::from(spec.height);
    let whole = render(&spec, &data, ShadingMode::Adaptive, rows, false);
    for rows in [1, 7, 8, 12, 16] {
        for binned in [false, true] {
            assert_eq!(
                render(&spec, &data, ShadingMode::Adaptive, rows, binned),
                whole,
                "{rows} rows, binned {binned}"
            );
        }
    }
}

/// The table-driven CRC against a bit-by-bit CRC-32/ISO-HDLC, and the
/// standard check value.
#[test]
fn crc_is_crc32_iso_hdlc() {
    fn bitwise(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    (c >> 1) ^ 0xEDB8_8320
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    assert_eq!(bitwise(b"123456789"), 0xCBF4_3926);
    let words: Vec<u16> = (0..1000u32)
        .map(|i| (i.wrapping_mul(40503) >> 3) as u16)
        .collect();
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_be_bytes()).collect();
    let mut crc = Crc32::new();
    for &w in &words {
        crc.push_u16_be(w);
    }
    assert_eq!(crc.value(), bitwise(&bytes));
}

/// The display refuses anything but whole rows in order.
#[test]
fn display_refuses_out_of_order_writes() {
    use embedded_graphics::prelude::{DrawTarget, Point};
    use embedded_graphics::primitives::Rectangle;
    let mut d = CrcDisplay::new(Size::new(4, 2));
    let row = |y| Rectangle::new(Point::new(0, y), Size::new(4, 1));
    let black = [Rgb565::new(0, 0, 0); 4];
    assert!(d.fill_contiguous(&row(1), black).is_err());
    assert!(
        d.fill_contiguous(&Rectangle::new(Point::zero(), Size::new(3, 1)), black)
            .is_err()
    );
    assert_eq!(
        d.fill_contiguous(&row(0), black[..3].iter().copied()),
        Err(crc::CrcError::WrongLength)
    );
    let mut d = CrcDisplay::new(Size::new(4, 2));
    d.fill_contiguous(&row(0), black).unwrap();
    assert_eq!(d.frame_crc(), None);
    d.fill_contiguous(&row(1), black).unwrap();
    assert!(d.frame_crc().is_some());
}
