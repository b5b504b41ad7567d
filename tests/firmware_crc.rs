//! The CRCs the firmware must print, computed on the host.
//!
//! Renders each scene of `firmware/scenes.rs` (the same file the firmware's
//! build script bakes into flash) in each firmware mode, and its clipping
//! check (`clipped`: an adaptive frame with the mesh cut by the near plane,
//! `View::clipped_pose`), with the same setup code
//! (`firmware/src/view.rs`), checksums the frame with the firmware's
//! own display (`firmware/src/crc.rs`), and asserts the values in
//! `firmware/expected-crc.txt`, which the firmware embeds and `firmware/run.sh`
//! compares with what QEMU prints. The core is integer arithmetic, so the
//! values are the same on every target. The peer scene's mesh is
//! `../shared/meshes/teapot.obj` beside the repository, so its checks are
//! tests of their own, `#[ignore]`d like every test that needs
//! `../shared/meshes` (CI runs them with `-- --ignored`); the other tests
//! keep its lines in `expected-crc.txt` as they are. The floor scene (a
//! teapot and a floor, two objects, the floor clipped at the near plane)
//! also has its pixels checked against blinn mode in every measured frame
//! (cutoff and adaptive within 1 LSB, evaluating exactly the significant
//! terms) and for every mode against the band height and the bins.
//!
//! After a change to the core's output: `GLISTEN_BLESS=1 cargo test --test
//! integration firmware_crc:: -- --include-ignored` rewrites the file
//! (without `--include-ignored`, all but the peer scene's lines).

use std::path::Path;
use std::sync::Mutex;

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::{DrawTarget, Size};
use glisten::setup::Budget;
use glisten::{
    Bins, Object, ProjectedVertex, RenderBuffers, RenderOptions, Scene, Shading, ShadingMode, Stats,
};

// The firmware's checksum target, scenes and views: modules of the test
// binary (tests/main.rs), shared with `board_crc`.
use crate::{crc, scenes, view};

use crc::{Crc32, CrcDisplay};
use glisten_mesh::OwnedMesh;
use glisten_tests::image::{Image, max_difference};
use scenes::FirmwareScene;

const EXPECTED_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/firmware/expected-crc.txt");

/// The repository, beside which `../shared/meshes/` is looked for.
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The firmware's modes, in its order.
const MODES: [ShadingMode; 4] = [
    ShadingMode::Blinn,
    ShadingMode::Lambert,
    ShadingMode::Cutoff,
    ShadingMode::Adaptive,
];

/// A scene's meshes: its mesh, and its floor if it has one.
struct Meshes {
    mesh: OwnedMesh,
    floor: Option<OwnedMesh>,
}

impl Meshes {
    /// The bytes of bins the firmware's build gives `spec` (if binned): its
    /// chunks' pairs, and each mesh's classification memo and, if the scene
    /// has one, drawable list.
    fn firmware_bins(&self, spec: &FirmwareScene) -> Option<usize> {
        let per_mesh = [Some(&self.mesh), self.floor.as_ref()]
            .into_iter()
            .flatten()
            .map(|m| {
                let t = m.mesh().expect("valid mesh").triangle_count();
                let list = if spec.drawable_list {
                    Bins::list_bytes(t)
                } else {
                    0
                };
                Bins::memo_bytes(t) + list
            })
            .sum::<usize>();
        spec.binned.then_some(spec.bin_bytes + per_mesh)
    }
}

/// `spec`'s meshes, as the firmware's build script makes them.
fn load(spec: &FirmwareScene) -> Meshes {
    Meshes {
        mesh: spec.mesh.load(root()).expect("mesh"),
        floor: spec.floor.map(|f| f.mesh().expect("floor")),
    }
}

/// Renders `spec`'s first frame in `mode` in bands of `band_rows` rows
/// (with that many bytes of bins if `bins` is given) to `target`, as the
/// firmware renders it: the mesh alone with `render`, or the mesh and then
/// the floor with `render_objects`. `audit`: run blinn mode's audit of the
/// classifier too (`RenderOptions::audit`; the firmware does not).
/// `clipped`: the firmware's clipping check instead (`View::clipped_pose`).
fn render_to<D: DrawTarget<Color = Rgb565>>(
    spec: &FirmwareScene,
    data: &Meshes,
    (mode, audit): (ShadingMode, bool),
    clipped: bool,
    band_rows: usize,
    bins: Option<usize>,
    target: &mut D,
) -> Stats
where
    D::Error: std::fmt::Debug,
{
    let mesh = data.mesh.mesh().expect("valid mesh");
    let viewport = glisten::Viewport::new(spec.width, spec.height).expect("viewport");
    let camera = spec.view.camera(viewport).expect("camera");
    let lighting = spec.view.lighting();
    let shading = Shading::<Rgb565>::new(&spec.view.material(), &lighting, Budget::default())
        .expect("shading");
    let pose = if clipped {
        spec.view
            .clipped_pose(&mesh, spec.frame, spec.frames, &camera)
    } else {
        spec.view.pose(&mesh, spec.frame, spec.frames)
    };
    let [r, g, b] = spec.background;
    let mut options = RenderOptions::new(Rgb565::new(r, g, b)).with_mode(mode);
    options.audit = audit;
    let floor = data.floor.as_ref().map(|f| f.mesh().expect("valid floor"));
    let vertex_count = mesh.vertex_count() + floor.map_or(0, |f| f.vertex_count());
    let mut vertices = vec![ProjectedVertex::default(); vertex_count];
    let pixels = usize::from(spec.width) * band_rows;
    let mut colors = vec![Rgb565::new(0, 0, 0); pixels];
    let mut depths = vec![0u16; pixels];
    let mut bins = vec![0u8; bins.unwrap_or(0)];
    let mut buffers = RenderBuffers::new(&mut vertices, &mut colors, &mut depths, &mut bins);
    match floor {
        None => {
            let scene = Scene {
                mesh,
                shading: &shading,
                camera: &camera,
            };
            buffers.render(&scene, &pose, options, target)
        }
        Some(floor) => {
            let floor_shading =
                Shading::<Rgb565>::new(&view::FLOOR_FLOOR_MATERIAL, &lighting, Budget::default())
                    .expect("floor shading");
            let objects = [
                Object {
                    mesh,
                    shading: &shading,
                    pose,
                },
                Object {
                    mesh: floor,
                    shading: &floor_shading,
                    pose: view::floor_pose(),
                },
            ];
            buffers.render_objects(&camera, &objects, options, target)
        }
    }
    .expect("render")
}

/// CRC of `spec`'s first frame rendered in `mode` in bands of `band_rows`
/// rows (with that many bytes of bins if `bins` is given), as the firmware
/// renders it, and the number of shaded pixels.
fn render(
    spec: &FirmwareScene,
    data: &Meshes,
    mode: ShadingMode,
    band_rows: usize,
    bins: Option<usize>,
) -> (u32, u32) {
    let mut display = CrcDisplay::new(Size::new(spec.width.into(), spec.height.into()));
    let stats = render_to(
        spec,
        data,
        (mode, false),
        false,
        band_rows,
        bins,
        &mut display,
    );
    (
        display.frame_crc().expect("whole frame written"),
        stats.pixels_shaded,
    )
}

/// Whether `spec`'s mesh is read from `../shared/meshes` (the peer scene).
fn needs_shared(spec: &FirmwareScene) -> bool {
    spec.mesh.file(root()).is_some()
}

/// Whether every scene that needs `../shared/meshes` has its file there;
/// if not, says which is absent (the `#[ignore]`d tests then skip).
fn shared_meshes_present() -> bool {
    let absent: Vec<_> = scenes::SCENES
        .iter()
        .filter_map(|spec| spec.mesh.file(root()))
        .filter(|file| !file.exists())
        .collect();
    for file in &absent {
        println!("skipped: {} is absent", file.display());
    }
    absent.is_empty()
}

/// `expected-crc.txt` is read and (when blessing) rewritten by two tests.
static EXPECTED_FILE: Mutex<()> = Mutex::new(());

/// Checks the CRCs of the scenes that need `../shared/meshes` (`shared`) or
/// of the others against `expected-crc.txt`; with `GLISTEN_BLESS` rewrites
/// their lines, keeping the other scenes' lines as they are.
fn check_crcs(shared: bool) {
    let _file = EXPECTED_FILE.lock().unwrap_or_else(|e| e.into_inner());
    let text = std::fs::read_to_string(EXPECTED_PATH).expect("read expected-crc.txt");
    let bless = std::env::var_os("GLISTEN_BLESS").is_some();
    let mut lines = Vec::new();
    let mut wrong = Vec::new();
    for spec in scenes::SCENES {
        if needs_shared(&spec) != shared {
            lines.extend(
                text.lines()
                    .filter(|l| l.split_whitespace().next() == Some(spec.name))
                    .map(str::to_string),
            );
            continue;
        }
        let data = load(&spec);
        for mode in MODES {
            let bins = data.firmware_bins(&spec);
            let (crc, pixels) = render(&spec, &data, mode, spec.band_rows, bins);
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
        // The firmware's clipping check, after the modes.
        let mut display = CrcDisplay::new(Size::new(spec.width.into(), spec.height.into()));
        let bins = data.firmware_bins(&spec);
        let (mode, name) = (ShadingMode::Adaptive, scenes::CLIPPED);
        let stats = render_to(
            &spec,
            &data,
            (mode, false),
            true,
            spec.band_rows,
            bins,
            &mut display,
        );
        assert!(
            stats.triangles_clipped > 0,
            "{}: the clipping check clips nothing: {stats:?}",
            spec.name
        );
        let crc = display.frame_crc().expect("whole frame written");
        println!(
            "{} {name} {crc:#010x} ({} triangles clipped)",
            spec.name, stats.triangles_clipped
        );
        lines.push(format!("{} {name} {crc:#010x}", spec.name));
        let expected = scenes::expected_crc(&text, spec.name, name);
        if expected != Some(crc) {
            wrong.push(format!(
                "{} {name}: host {crc:#010x}, expected-crc.txt {expected:#010x?}",
                spec.name
            ));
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
        "{}\n(after an intended change to the output: GLISTEN_BLESS=1 cargo test --test integration \
         firmware_crc:: -- --include-ignored)",
        wrong.join("\n")
    );
}

#[test]
fn firmware_crcs_match_the_host() {
    check_crcs(false);
}

/// The peer scene's CRCs (`../shared/meshes/teapot.obj`).
#[test]
#[ignore = "needs ../shared/meshes"]
fn peer_scene_crcs_match_the_host() {
    if shared_meshes_present() {
        check_crcs(true);
    }
}

/// Every frame the firmware renders (`frame_count` frames from `frame` on)
/// of the scenes that need `../shared/meshes` (`shared`) or of the others
/// renders whole on the host too; prints the mean number of shaded pixels,
/// which the firmware's mode lines give as `pixels=`.
fn measured_frames_render_whole(shared: bool) {
    for spec in scenes::SCENES
        .into_iter()
        .filter(|s| needs_shared(s) == shared)
    {
        let data = load(&spec);
        let frames = spec.frame..spec.frame + spec.frame_count;
        let pixels: u32 = frames
            .clone()
            .map(|frame| {
                let spec = FirmwareScene { frame, ..spec };
                let bins = data.firmware_bins(&spec);
                render(&spec, &data, ShadingMode::Adaptive, spec.band_rows, bins).1
            })
            .sum();
        println!(
            "{}: frames {}..{}, {:.1} pixels shaded a frame",
            spec.name,
            frames.start,
            frames.end - 1,
            f64::from(pixels) / f64::from(spec.frame_count)
        );
    }
}

#[test]
fn measured_frames_render_whole_on_the_host() {
    measured_frames_render_whole(false);
}

/// [`measured_frames_render_whole_on_the_host`] for the peer scene.
#[test]
#[ignore = "needs ../shared/meshes"]
fn peer_scene_measured_frames_render_whole() {
    if shared_meshes_present() {
        measured_frames_render_whole(true);
    }
}

/// The pixels of `spec` do not depend on the band height or the bins.
fn pixels_do_not_depend_on_bands(spec: &FirmwareScene) {
    let data = load(spec);
    let rows = usize::from(spec.height);
    let whole = render(spec, &data, ShadingMode::Adaptive, rows, None);
    // No bins, the firmware's bins, and bins that cover several triangles.
    for rows in [1, 7, 8, 12, 16] {
        for bins in [None, data.firmware_bins(spec), Some(64)] {
            assert_eq!(
                render(spec, &data, ShadingMode::Adaptive, rows, bins),
                whole,
                "{}: {rows} rows, bins {bins:?}",
                spec.name
            );
        }
    }
}

#[test]
fn band_height_and_binning_do_not_change_the_pixels() {
    pixels_do_not_depend_on_bands(&scenes::MAIN);
}

/// The floor scene, two objects in a shared depth buffer with the floor
/// clipped at the near plane, in every mode and every measured frame.
#[test]
fn floor_scene_pixels_do_not_depend_on_bands() {
    let spec = scenes::FLOOR;
    for mode in MODES {
        let data = load(&spec);
        for frame in spec.frame..spec.frame + spec.frame_count {
            let spec = FirmwareScene { frame, ..spec };
            let whole = render(&spec, &data, mode, usize::from(spec.height), None);
            for rows in [1, 7, 16] {
                for bins in [None, data.firmware_bins(&spec), Some(64)] {
                    assert_eq!(
                        render(&spec, &data, mode, rows, bins),
                        whole,
                        "{} frame {frame} {}: {rows} rows, bins {bins:?}",
                        spec.name,
                        mode.name()
                    );
                }
            }
        }
    }
    pixels_do_not_depend_on_bands(&spec);
}

/// On the floor scene (every measured frame) cutoff and adaptive stay
/// within 1 LSB per channel of blinn and evaluate exactly the specular
/// terms blinn finds significant, and blinn's audit finds no significant
/// term in a triangle classed Lambert; the floor is clipped at the near
/// plane.
#[test]
fn floor_scene_adaptive_is_within_1_lsb_of_blinn() {
    let spec = scenes::FLOOR;
    let data = load(&spec);
    let (w, h) = (u32::from(spec.width), u32::from(spec.height));
    for frame in spec.frame..spec.frame + spec.frame_count {
        let spec = FirmwareScene { frame, ..spec };
        let bins = data.firmware_bins(&spec);
        let mut blinn = Image::new(w, h);
        let b = render_to(
            &spec,
            &data,
            (ShadingMode::Blinn, true),
            false,
            spec.band_rows,
            bins,
            &mut blinn,
        );
        assert_eq!(b.specular_missed, Some(0), "frame {frame}: {b:?}");
        assert!(b.triangles_clipped > 0, "frame {frame}: nothing clipped");
        assert!(
            b.specular_significant > Some(0),
            "frame {frame}: no highlight"
        );
        for mode in [ShadingMode::Cutoff, ShadingMode::Adaptive] {
            let mut image = Image::new(w, h);
            let s = render_to(
                &spec,
                &data,
                (mode, false),
                false,
                spec.band_rows,
                bins,
                &mut image,
            );
            let (d, _) = max_difference(&blinn, &image);
            assert!(d <= 1, "frame {frame} {}: {d} LSB", mode.name());
            assert_eq!(
                Some(s.specular_evaluated),
                b.specular_significant,
                "frame {frame} {}",
                mode.name()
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
    use embedded_graphics::prelude::Point;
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
