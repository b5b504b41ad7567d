//! glisten on Cortex-M under QEMU.
//!
//! Renders the scene of `scenes.rs` (the mesh baked into flash by
//! `build.rs`, set up by [`view::View`]) in each mode (blinn, lambert,
//! cutoff, adaptive), [`baked::FRAME_COUNT`] frames of its turntable from
//! [`baked::FRAME`] on, in bands of [`baked::BAND_ROWS`] rows, into a display
//! that only checksums the pixels ([`crc::CrcDisplay`]), and prints one line
//! per mode with the CRC of the first frame, and the renderer's counters and
//! the instructions a frame took, both as means over the frames (see
//! [`clock`] for how SysTick counts instructions under QEMU). Then the
//! clipping check: one adaptive frame with the mesh cut by the near plane
//! ([`view::View::clipped_pose`]; the scenes' own frames clip nothing but
//! the floor), whose line gives its CRC and the triangles it clipped, so
//! that the clipper runs on every core and the stack figure that follows
//! covers it. Exits through semihosting with status 0 if every CRC is the
//! one the host computes (`expected-crc.txt`), 1 otherwise, and 1 on a
//! panic.
//!
//! With the `floor` feature the scene has a second object, the floor
//! ([`baked::floor`]), drawn after the mesh with its own material and pose
//! by `RenderStorage::render_objects`; that call has no hook between the
//! vertex passes and the bands, so its mode lines give `vertex_pass=-` and
//! `bands=-` and only the sum, `instructions=`.

#![no_std]
#![no_main]
// The micro:bit's timer needs four volatile register accesses (see
// `clock`); every other build has no `unsafe` at all.
#![cfg_attr(not(feature = "microbit"), forbid(unsafe_code))]
#![cfg_attr(feature = "microbit", deny(unsafe_code))]
#![deny(missing_docs, missing_debug_implementations, trivial_numeric_casts)]

mod clock;
mod crc;
// Shared with the host test, which sets up every view; a build renders one.
#[allow(dead_code, reason = "each build renders one of the views")]
mod view;

/// The scene of `scenes.rs` this image renders, baked in by `build.rs`: its
/// constants, mesh and expected CRCs.
mod baked {
    use crate::view::View;
    include!(concat!(env!("OUT_DIR"), "/baked.rs"));
}

use core::fmt::Debug;
use core::panic::PanicInfo;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug::{self, EXIT_FAILURE, EXIT_SUCCESS};
use cortex_m_semihosting::hprintln;
use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Pixel, Size};
use embedded_graphics::primitives::Rectangle;
use glisten::setup::{Budget, Material, SetupError};
use glisten::transform::ProjectedVertex;
use glisten::{Mesh, RenderOptions, RenderStorage, Scene, Shading, ShadingMode, Stats, Viewport};
#[cfg(feature = "floor")]
use glisten::{Object, Pose};

use clock::Clock;
use crc::CrcDisplay;
use view::View;

/// The modes rendered, in order (the order of [`baked::EXPECTED_CRC`]).
const MODES: [ShadingMode; 4] = [
    ShadingMode::Blinn,
    ShadingMode::Lambert,
    ShadingMode::Cutoff,
    ShadingMode::Adaptive,
];

/// The mesh, validated at compile time (in the generated source).
const MESH: Mesh<'static> = baked::MESH;

/// Pixels in one band.
const BAND_PIXELS: usize = baked::WIDTH as usize * baked::BAND_ROWS;

/// Vertices of the vertex buffer: the mesh's and the floor's.
const VERTEX_STATE: usize = baked::VERTICES + baked::FLOOR_VERTICES;

/// The renderer's buffers: the vertex pass's (the mesh's and the
/// floor's), one band of [`baked::BAND_ROWS`] rows, and the bins (none
/// unless the scene is binned).
type Storage = RenderStorage<Rgb565, VERTEX_STATE, BAND_PIXELS, { baked::BIN_BYTES }>;

/// Whether the mode lines split the frame into vertex pass and bands
/// (not with a floor: see the crate documentation).
const SPLIT: bool = !cfg!(feature = "floor");

/// Background colour of the frame.
const BACKGROUND: Rgb565 = Rgb565::new(
    baked::BACKGROUND[0],
    baked::BACKGROUND[1],
    baked::BACKGROUND[2],
);

/// Iterations of the calibration delay loop (about 4 M instructions).
const CALIBRATION_LOOPS: u32 = 2_000_000;

#[entry]
fn main() -> ! {
    // `#[entry]` turns this into a `&'static mut` reference, once: the
    // buffers are in `.bss` (all zero bytes), not on the stack.
    static mut STORAGE: Storage = Storage::new(Rgb565::new(0, 0, 0));
    let ok = match cortex_m::Peripherals::take() {
        Some(p) => run(&start_clock(p), STORAGE),
        None => fail("peripherals already taken"),
    };
    debug::exit(if ok { EXIT_SUCCESS } else { EXIT_FAILURE });
    // Only reached if the debugger resumes the program.
    loop {
        cortex_m::asm::wfi();
    }
}

/// The instruction counter of this machine.
#[cfg(not(feature = "microbit"))]
fn start_clock(p: cortex_m::Peripherals) -> Clock {
    Clock::start(p.SYST)
}

/// The instruction counter of this machine.
#[cfg(feature = "microbit")]
fn start_clock(_: cortex_m::Peripherals) -> Clock {
    Clock::start()
}

/// Prints `what` and returns `false`.
#[inline(never)]
fn fail(what: impl Debug) -> bool {
    hprintln!("error: {:?}", what);
    false
}

/// Prints the header lines and calibrates the clock; `true` if the
/// instruction count conversion holds. Out of line, as the other printing
/// is, so that its formatting is not in the stack frame beneath the
/// renderer's.
#[inline(never)]
fn header(clock: &Clock) -> bool {
    let (executed, measured) = clock::calibrate(clock, CALIBRATION_LOOPS);
    let (num, den) = clock::INSTRUCTIONS_PER_TICK;
    hprintln!(
        "glisten firmware on {}: scene {} {}x{}, {} triangles, {} vertices{}, bands of {} rows{}{}",
        baked::MACHINE,
        baked::NAME,
        baked::WIDTH,
        baked::HEIGHT,
        MESH.triangle_count(),
        MESH.vertex_count(),
        FloorCounts,
        baked::BAND_ROWS,
        if baked::BINNED { ", binned" } else { "" },
        Frames
    );
    hprintln!(
        "clock: 1 timer tick = {}/{} instructions; calibration loop of {} instructions measured {}",
        num,
        den,
        executed,
        measured
    );
    // Within 0.01% plus the call and the readings around it.
    let ok = measured.abs_diff(executed) <= executed / 10_000 + 200;
    if !ok {
        hprintln!("error: the instruction count conversion is off");
    }
    ok
}

/// Renders every mode; `true` if every CRC is as expected.
fn run(clock: &Clock, storage: &mut Storage) -> bool {
    let mut ok = header(clock);
    let Some(viewport) = Viewport::new(baked::WIDTH, baked::HEIGHT) else {
        return fail("viewport");
    };
    let view = baked::VIEW;
    let camera = match view.camera(viewport) {
        Ok(c) => c,
        Err(e) => return fail(e),
    };
    // Borrowed in place: moved out of the `Result`, it was on the stack
    // twice.
    let made = make_shading(view, &view.material());
    let shading = match &made {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    let scene = Scene {
        mesh: MESH,
        shading,
        camera: &camera,
    };
    #[cfg(feature = "floor")]
    let floor_made = make_shading(view, &view::FLOOR_FLOOR_MATERIAL);
    #[cfg(feature = "floor")]
    let floor = Floor {
        shading: match &floor_made {
            Ok(s) => s,
            Err(e) => return fail(e),
        },
        pose: view::floor_pose(),
    };
    #[cfg(not(feature = "floor"))]
    let floor = NoFloor;
    for (mode, expected) in MODES.into_iter().zip(baked::EXPECTED_CRC) {
        // The CRC of the first frame; counters and costs summed over all.
        let mut first_crc = None;
        let mut stats = Stats::default();
        let mut cost = Cost::default();
        for frame in baked::FRAME..baked::FRAME + baked::FRAME_COUNT {
            let pose = view.pose(&MESH, frame, baked::FRAMES);
            let (crc, s, c) = match render(clock, &scene, &floor, &pose, mode, storage) {
                Ok(r) => r,
                Err(()) => return false,
            };
            first_crc.get_or_insert(crc);
            stats += s;
            cost += c;
        }
        let crc = first_crc.unwrap_or(0);
        let matches = crc == expected;
        ok &= matches;
        report(mode, crc, matches, &stats, &cost, baked::FRAME_COUNT);
    }

    // The clipping check, after the measured frames: one adaptive frame with
    // the mesh cut by the near plane (`View::clipped_pose`), so that the
    // clipper runs on this core, its pixels are checked against the host's,
    // and the stack figure below covers it.
    let pose = view.clipped_pose(&MESH, baked::FRAME, baked::FRAMES, &camera);
    match render(clock, &scene, &floor, &pose, ShadingMode::Adaptive, storage) {
        Ok((crc, stats, _)) => {
            let matches = crc == baked::EXPECTED_CRC[MODES.len()] && stats.triangles_clipped > 0;
            ok &= matches;
            hprintln!(
                "clipped crc={:#010x} {} triangles clipped={} rasterized={}",
                crc,
                if matches { "ok" } else { "MISMATCH" },
                stats.triangles_clipped,
                stats.triangles_rasterized
            );
        }
        Err(()) => return false,
    }

    // The stack grows down into RAM left free by the statics; the paint
    // (cortex-m-rt's `paint-stack`) still at its bottom was never touched.
    let untouched = cortex_m_stack::stack_painted();
    hprintln!(
        "memory: vertex buffer {} B, band {} B ({} rows x {} px x 4 B), bins {} B, stack used {} B, {} B never touched",
        VERTEX_STATE * core::mem::size_of::<ProjectedVertex>(),
        BAND_PIXELS * 4,
        baked::BAND_ROWS,
        baked::WIDTH,
        baked::BIN_BYTES,
        cortex_m_stack::stack_size() - untouched,
        untouched
    );
    if untouched == 0 {
        hprintln!("error: the stack reached the statics");
        ok = false;
    }
    hprintln!(
        "{}",
        if ok {
            "all CRCs match the host"
        } else {
            "FAILED"
        }
    );
    ok
}

/// The shading of `material` under `view`'s lights. Out of line, so that
/// the lighting it is made from (368 B) is not in the stack frame of
/// [`run`], beneath the renderer's.
#[inline(never)]
fn make_shading(view: View, material: &Material) -> Result<Shading<Rgb565>, SetupError> {
    Shading::new(material, &view.lighting(), Budget::default())
}

/// The floor drawn after the mesh: its shading and pose.
#[cfg(feature = "floor")]
#[derive(Debug)]
struct Floor<'a> {
    shading: &'a Shading<Rgb565>,
    pose: Pose,
}

/// No floor: the mesh alone.
#[cfg(not(feature = "floor"))]
#[derive(Debug)]
struct NoFloor;

/// Renders one frame in `mode`: its CRC, counters and cost. Errors are
/// printed. Not inlined, so that its stack frame (the renderer's) is not
/// added to the caller's.
#[inline(never)]
fn render(
    clock: &Clock,
    scene: &Scene<'_, Rgb565>,
    #[cfg(feature = "floor")] floor: &Floor<'_>,
    #[cfg(not(feature = "floor"))] _: &NoFloor,
    pose: &glisten::Pose,
    mode: ShadingMode,
    storage: &mut Storage,
) -> Result<(u32, Stats, Cost), ()> {
    let options = RenderOptions::new(BACKGROUND).with_mode(mode);
    let mut display = TimedDisplay {
        display: CrcDisplay::new(Size::new(baked::WIDTH.into(), baked::HEIGHT.into())),
        clock,
        ticks: 0,
    };
    let start = clock.now();
    #[cfg(not(feature = "floor"))]
    let mut vertex_pass = start;
    #[cfg(feature = "floor")]
    let vertex_pass = start;
    #[cfg(not(feature = "floor"))]
    let stats = storage.render_with(scene, pose, options, &mut display, || {
        vertex_pass = clock.now();
    });
    // The mesh first: where the two meet at equal depth, it keeps the
    // pixel. No hook after the vertex passes: all of it counts as bands.
    #[cfg(feature = "floor")]
    let stats = storage.render_objects(
        scene.camera,
        &[
            Object {
                mesh: scene.mesh,
                shading: scene.shading,
                pose: *pose,
            },
            Object {
                mesh: baked::floor::MESH,
                shading: floor.shading,
                pose: floor.pose,
            },
        ],
        options,
        &mut display,
    );
    let stats = stats.map_err(|e| {
        fail(e);
    })?;
    let end = clock.now();
    let crc = display.display.frame_crc().ok_or_else(|| {
        fail("frame incomplete");
    })?;
    let cost = Cost {
        vertex: clock::instructions(vertex_pass - start),
        bands: clock::instructions(end - vertex_pass - display.ticks),
        output: clock::instructions(display.ticks),
    };
    Ok((crc, stats, cost))
}

/// The floor's triangles and vertices, for the header line: nothing without
/// a floor.
struct FloorCounts;

impl core::fmt::Display for FloorCounts {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        #[cfg(feature = "floor")]
        write!(
            f,
            ", on a floor of {} triangles, {} vertices",
            baked::floor::MESH.triangle_count(),
            baked::floor::MESH.vertex_count()
        )?;
        #[cfg(not(feature = "floor"))]
        let _ = f;
        Ok(())
    }
}

/// The frames rendered, for the header line: nothing for a single frame.
struct Frames;

impl core::fmt::Display for Frames {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if baked::FRAME_COUNT == 1 {
            return Ok(());
        }
        write!(
            f,
            ", frames {}..{} of a {}-frame turn (counters and instructions: means over them; crc: frame {})",
            baked::FRAME,
            baked::FRAME + baked::FRAME_COUNT - 1,
            baked::FRAMES,
            baked::FRAME
        )
    }
}

/// Where one frame's instructions went (or several frames', summed).
#[derive(Debug, Default)]
struct Cost {
    /// The vertex pass and the per-frame light setup (`Frame::new`); 0 when
    /// not [`SPLIT`] (then all in `bands`).
    vertex: u64,
    /// The bands: clearing, walking the triangles, classifying,
    /// rasterizing and shading.
    bands: u64,
    /// The display's `fill_contiguous` (here the CRC; on a device, the
    /// transfer to the panel).
    output: u64,
}

impl core::ops::AddAssign for Cost {
    fn add_assign(&mut self, o: Self) {
        self.vertex += o.vertex;
        self.bands += o.bands;
        self.output += o.output;
    }
}

/// Prints the line of one mode: `s` and `cost` are the sums over `frames`
/// frames, printed as means (rounded to nearest).
#[inline(never)]
fn report(mode: ShadingMode, crc: u32, matches: bool, s: &Stats, cost: &Cost, frames: u32) {
    let n = u64::from(frames.max(1));
    let mean = |total: u64| (total + n / 2) / n;
    let count = |total: u32| mean(u64::from(total));
    let render = cost.vertex + cost.bands;
    // Per shaded pixel: the ratio of the sums (= of the means, unrounded).
    let per_pixel_x10 = (render * 10)
        .checked_div(u64::from(s.pixels_shaded))
        .unwrap_or(0);
    hprintln!(
        "mode={} crc={:#010x} {} instructions={} per_shaded_pixel={}.{} vertex_pass={} bands={} output={} \
         triangles={} culled={} clipped={} rasterized={} blinn={} lambert={} pixels={} \
         spec_evaluated={} spec_skipped={} spec_tested={} spec_significant={}",
        mode.name(),
        crc,
        if matches { "ok" } else { "MISMATCH" },
        mean(render),
        per_pixel_x10 / 10,
        per_pixel_x10 % 10,
        OptionalCount(SPLIT.then(|| mean(cost.vertex))),
        OptionalCount(SPLIT.then(|| mean(cost.bands))),
        mean(cost.output),
        count(s.triangles),
        count(s.triangles_culled),
        count(s.triangles_clipped),
        count(s.triangles_rasterized),
        count(s.triangles_blinn),
        count(s.triangles_lambert),
        count(s.pixels_shaded),
        count(s.specular_evaluated),
        count(s.specular_skipped),
        count(s.specular_tested),
        OptionalCount(s.specular_significant.map(count)),
    );
}

/// An optional counter, printed as `-` when absent.
struct OptionalCount(Option<u64>);

impl core::fmt::Display for OptionalCount {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.0 {
            Some(n) => write!(f, "{n}"),
            None => f.write_str("-"),
        }
    }
}

/// A [`CrcDisplay`] that also counts the ticks spent in it.
#[derive(Debug)]
struct TimedDisplay<'c> {
    display: CrcDisplay,
    clock: &'c Clock,
    ticks: u64,
}

impl OriginDimensions for TimedDisplay<'_> {
    fn size(&self) -> Size {
        self.display.size()
    }
}

impl DrawTarget for TimedDisplay<'_> {
    type Color = Rgb565;
    type Error = crc::CrcError;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<Self::Color>>,
    {
        self.display.draw_iter(pixels)
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Self::Color>,
    {
        let start = self.clock.now();
        let result = self.display.fill_contiguous(area, colors);
        self.ticks += self.clock.now() - start;
        result
    }
}

#[panic_handler]
fn panic(info: &PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    debug::exit(EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}
