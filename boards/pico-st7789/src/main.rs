//! glisten on a Raspberry Pi Pico with a 240x240 ST7789 on SPI0.
//!
//! Wiring (SPI0): SCK GP18, MOSI GP19, CS GP17, DC GP16, RST GP20; the log
//! on UART0 TX GP0 at 115200 baud.
//!
//! Boots at 133 MHz, initialises the panel with `mipidsi`, draws frame 0 of
//! the demo turntable through `mipidsi`'s own `DrawTarget` (the simplest
//! way to connect glisten to a display: blocking SPI, one window per band),
//! then hands SPI0 to DMA ([`panel`]) and draws the turntable for ever,
//! alternating a frame on one core (`draw_binned`, DMA sending band k while
//! the core renders band k+1) and a frame on both cores (each rendering
//! alternate bands, [`dual`]). After each frame it prints one line: the
//! frame, the path, and each core's cycles (from its SysTick, [`clock`]).
//! After frame 2 it draws the clipping check, a frame with the mesh cut by
//! the near plane ([`render::Shot::Clipped`]), on both cores, and then
//! prints the stack core 0 has used.
//!
//! All calls into glisten are in [`render`].

#![no_std]
#![no_main]
// `unsafe` only where the HAL requires it, each with its SAFETY comment.
#![deny(unsafe_code)]
#![deny(missing_docs, missing_debug_implementations)]

mod clock;
mod dual;
mod panel;
mod render;

use core::fmt::Write as _;
use core::panic::PanicInfo;

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::{DrawTarget, OriginDimensions, Pixel, Size};
use embedded_graphics::primitives::Rectangle;
use embedded_hal::digital::OutputPin;
use embedded_hal_bus::spi::ExclusiveDevice;
use fugit::RateExtU32;
use mipidsi::interface::SpiInterface;
use mipidsi::models::ST7789;
use mipidsi::options::ColorInversion;
use rp2040_hal as hal;

use hal::clocks::{Clock as _, ClocksManager};
use hal::pac;
use hal::pll::{PLLConfig, common_configs::PLL_USB_48MHZ, setup_pll_blocking};
use hal::uart::{DataBits, StopBits, UartConfig, UartPeripheral};

use clock::Cycles;
use render::{BAND_ROWS, HEIGHT, Prepared, Shot, Storage, WIDTH, turntable};

/// The second-stage bootloader for the Pico's W25Q080 flash, first in the
/// image (the bootrom copies it to RAM and runs it; it sets up XIP and
/// jumps to the vector table after it).
#[allow(unsafe_code)] // `link_section` is an unsafe attribute in Rust 2024.
#[unsafe(link_section = ".boot2")]
#[used]
pub static BOOT2: [u8; 256] = rp2040_boot2::BOOT_LOADER_W25Q080;

/// Where the RP2040's SRAM starts (`memory.x`'s `RAM`, whose end is the
/// top of core 0's stack).
const SRAM: usize = 0x2000_0000;

/// The Pico's crystal.
const XOSC_HZ: u32 = 12_000_000;
/// The system PLL at 133 MHz: 12 MHz x 133 = 1,596 MHz VCO, / 6 / 2.
const PLL_SYS_133MHZ: PLLConfig = PLLConfig {
    vco_freq: fugit::HertzU32::MHz(1596),
    refdiv: 1,
    post_div1: 6,
    post_div2: 2,
};
/// The SPI clock asked for: the HAL takes the fastest divider of the
/// 133 MHz peripheral clock at or below it (33.25 MHz: 133 / 4; the next,
/// 66.5 MHz, is over the ST7789's 62.5 MHz write clock).
const SPI_HZ: u32 = 62_500_000;

/// The UART log.
type Uart = UartPeripheral<
    hal::uart::Enabled,
    pac::UART0,
    (
        hal::gpio::Pin<hal::gpio::bank0::Gpio0, hal::gpio::FunctionUart, hal::gpio::PullDown>,
        hal::gpio::Pin<hal::gpio::bank0::Gpio1, hal::gpio::FunctionUart, hal::gpio::PullDown>,
    ),
>;

#[hal::entry]
fn main() -> ! {
    // `#[entry]` turns these into `&'static mut` references, once: the
    // buffers are in `.bss`, not on the stack.
    static mut STORAGE: [Storage; 2] = [render::EMPTY_STORAGE; 2];
    static mut DMA_BUFS: [[u8; panel::BAND_BYTES]; 2] = [[0; panel::BAND_BYTES]; 2];
    static mut MIPIDSI_BUF: [u8; 64] = [0; 64];

    let Some(mut p) = pac::Peripherals::take() else {
        panic!("peripherals taken")
    };
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken")
    };
    let mut watchdog = hal::Watchdog::new(p.WATCHDOG);
    let Ok(xosc) = hal::xosc::setup_xosc_blocking(p.XOSC, XOSC_HZ.Hz()) else {
        panic!("xosc")
    };
    watchdog.enable_tick_generation((XOSC_HZ / 1_000_000) as u8);
    let mut clocks = ClocksManager::new(p.CLOCKS);
    let xosc_hz = xosc.operating_frequency();
    let Ok(pll_sys) = setup_pll_blocking(
        p.PLL_SYS,
        xosc_hz,
        PLL_SYS_133MHZ,
        &mut clocks,
        &mut p.RESETS,
    ) else {
        panic!("pll_sys")
    };
    let Ok(pll_usb) = setup_pll_blocking(
        p.PLL_USB,
        xosc_hz,
        PLL_USB_48MHZ,
        &mut clocks,
        &mut p.RESETS,
    ) else {
        panic!("pll_usb")
    };
    if clocks.init_default(&xosc, &pll_sys, &pll_usb).is_err() {
        panic!("clocks");
    }
    clock::start(&mut cp.SYST);

    let mut sio = hal::Sio::new(p.SIO);
    let pins = hal::gpio::Pins::new(p.IO_BANK0, p.PADS_BANK0, sio.gpio_bank0, &mut p.RESETS);
    let uart_pins = (pins.gpio0.into_function(), pins.gpio1.into_function());
    let config = UartConfig::new(115_200.Hz(), DataBits::Eight, None, StopBits::One);
    let Ok(mut uart) = UartPeripheral::new(p.UART0, uart_pins, &mut p.RESETS)
        .enable(config, clocks.peripheral_clock.freq())
    else {
        panic!("uart")
    };
    let mut timer = hal::Timer::new(p.TIMER, &mut p.RESETS, &clocks);

    let spi_pins = (pins.gpio19.into_function(), pins.gpio18.into_function());
    let mut spi: panel::Spi = hal::Spi::new(p.SPI0, spi_pins).init(
        &mut p.RESETS,
        clocks.peripheral_clock.freq(),
        SPI_HZ.Hz(),
        embedded_hal::spi::MODE_0,
    );
    let spi_hz = spi.set_baudrate(clocks.peripheral_clock.freq(), SPI_HZ.Hz());
    let mut cs = pins.gpio17.into_push_pull_output();
    let mut dc: panel::Dc = pins.gpio16.into_push_pull_output();
    let mut rst = pins.gpio20.into_push_pull_output();
    let _ = writeln!(
        uart,
        "glisten on pico-st7789: sys {} Hz, spi {} Hz, scene {} {}x{}, {} triangles, bands of {} rows{}",
        clocks.system_clock.freq().to_Hz(),
        spi_hz.to_Hz(),
        render::baked::NAME,
        WIDTH,
        HEIGHT,
        render::MESH.triangle_count(),
        BAND_ROWS,
        if cfg!(feature = "emulator") {
            ", emulator build"
        } else {
            ""
        }
    );

    let prepared = match Prepared::new() {
        Ok(s) => s,
        Err(e) => fail(&mut uart, e),
    };
    let [storage, storage1] = STORAGE;

    // Frame 0 through mipidsi: the panel's init and its DrawTarget.
    {
        let Ok(device) = ExclusiveDevice::new_no_delay(&mut spi, &mut cs);
        let interface = SpiInterface::new(device, &mut dc, MIPIDSI_BUF);
        let Ok(display) = mipidsi::Builder::new(ST7789, interface)
            .display_size(WIDTH, HEIGHT)
            .invert_colors(ColorInversion::Inverted)
            .reset_pin(&mut rst)
            .init(&mut timer)
        else {
            fail(&mut uart, render::Error("display init"))
        };
        let mut timed = Timed {
            inner: display,
            cycles: Cycles::new(),
            render: 0,
            output: 0,
        };
        let mut vertex = 0;
        let mut lap = Cycles::new();
        let result = render::draw_frame(&prepared, Shot::Turntable(0), storage, &mut timed, || {
            vertex = lap.lap()
        });
        let render = timed.render + timed.cycles.lap();
        match result {
            Ok(stats) => {
                let _ = writeln!(
                    uart,
                    "frame=0 pose=0 path=mipidsi cycles_core0={} cycles_core1=- vertex_pass={} output={} drain=0 pixels={} clipped={}",
                    render + timed.output,
                    vertex,
                    timed.output,
                    stats.pixels_shaded,
                    stats.triangles_clipped
                );
            }
            Err(e) => fail(&mut uart, e),
        }
    }
    // From here on CS stays low: the panel is the only device on SPI0.
    let _ = cs.set_low();
    let dma = hal::dma::DMAExt::split(p.DMA, &mut p.RESETS);
    let [buf0, buf1] = DMA_BUFS;
    panel::install(spi, dc, dma.ch0, [buf0, buf1]);

    let mut core1 = dual::Core1::start(&mut p.PSM, &mut p.PPB, &mut sio.fifo, storage1);
    let mut n = 1u32;
    // After frame 2 (both paths have run), the clipping check: one frame
    // with the mesh cut by the near plane (no turntable frame clips),
    // checked by the harness like the others, and then the stack figure,
    // so that it covers the clipper. It runs on both cores (core 1 runs
    // the band path only, and the two-core frame is core 0's deepest),
    // through the loop's own call: a second call of `Core1::frame` took it
    // out of line in the emulator build, 9,548 B of stack against 8,036 B.
    let mut clipping = false;
    loop {
        let shot = if clipping {
            Shot::Clipped
        } else {
            Shot::Turntable(n)
        };
        let line = if !clipping && n % 2 == 1 {
            single(&prepared, shot, storage)
        } else {
            core1.frame(&prepared, shot, storage)
        };
        match line {
            Ok(line) if clipping => {
                let _ = writeln!(
                    uart,
                    "{} pose={} {}",
                    render::baked::CLIPPED,
                    turntable::CLIPPED_POSE,
                    line
                );
            }
            Ok(line) => {
                let _ = writeln!(uart, "frame={} pose={} {}", n, n % turntable::FRAMES, line);
            }
            Err(e) => fail(&mut uart, e),
        }
        if !clipping {
            clipping = n == 2;
            n = n.wrapping_add(1);
            continue;
        }
        clipping = false;
        // The stack has seen its deepest frames (on core 0; core 1's own
        // stack is a static, `dual.rs`: `CORE1_STACK`).
        let untouched = cortex_m_stack::stack_painted();
        let used = cortex_m_stack::stack_size() - untouched;
        let _ = write!(
            uart,
            "memory: ram {} B, stack {} B of which used {} B, {} B never touched",
            cortex_m_stack::stack().start.addr() - SRAM,
            cortex_m_stack::stack_size(),
            used,
            untouched
        );
        // What the band path (a worker's `next_band` and all beneath it)
        // took below the emulated two-core frame: beneath its `share`,
        // core 1's stack needs no more.
        #[cfg(feature = "emulator")]
        let _ = write!(
            uart,
            ", {} B of them beneath the band call",
            used.saturating_sub(dual::band_call())
        );
        let _ = writeln!(uart, "; dma_irqs={}", panel::interrupts());
    }
}

/// What one frame cost, for its log line.
#[derive(Debug)]
pub struct FrameLine {
    /// `dma-1core` or `dma-2core`.
    pub path: &'static str,
    /// Cycles of the frame on core 0, from its vertex pass to the last
    /// band's DMA transfer.
    pub core0: u32,
    /// Cycles of core 1's share, if it took part.
    pub core1: Option<u32>,
    /// Core 0's vertex pass.
    pub vertex_pass: u32,
    /// Core 0's cycles handing bands to the DMA (conversion to the panel's
    /// byte order, and any wait for a free buffer).
    pub output: u32,
    /// Core 0's wait for the last band to leave (and, on two cores, for
    /// core 1).
    pub drain: u32,
    /// Pixels shaded (both cores).
    pub pixels: u32,
    /// Triangles clipped (both cores).
    pub clipped: u32,
}

impl core::fmt::Display for FrameLine {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "path={} cycles_core0={} cycles_core1=",
            self.path, self.core0
        )?;
        match self.core1 {
            Some(c) => write!(f, "{c}")?,
            None => f.write_str("-")?,
        }
        write!(
            f,
            " vertex_pass={} output={} drain={} pixels={} clipped={}",
            self.vertex_pass, self.output, self.drain, self.pixels, self.clipped
        )
    }
}

/// `shot` on core 0 alone, through the DMA link.
fn single(
    prepared: &Prepared,
    shot: Shot,
    storage: &mut Storage,
) -> Result<FrameLine, render::Error> {
    let mut target = DmaTarget {
        cycles: Cycles::new(),
        band: 0,
        output: 0,
        render: 0,
    };
    let mut vertex = 0;
    let stats = {
        let target = &mut target;
        let mut lap = Cycles::new();
        let result = render::draw_frame(prepared, shot, storage, target, || {
            vertex = lap.lap();
        });
        result?
    };
    let render = target.render + target.cycles.lap();
    panel::end_frame();
    let drain = target.cycles.lap();
    Ok(FrameLine {
        path: "dma-1core",
        core0: render + target.output + drain,
        core1: None,
        vertex_pass: vertex,
        output: target.output,
        drain,
        pixels: stats.pixels_shaded,
        clipped: stats.triangles_clipped,
    })
}

/// The renderer's target on one core: each band goes to [`panel::send_band`]
/// (owners 0 and 1 in turn, so that two buffers alternate), timed.
#[derive(Debug)]
struct DmaTarget {
    cycles: Cycles,
    band: u16,
    /// Cycles rendering (up to each band's hand-over).
    render: u32,
    /// Cycles handing bands over.
    output: u32,
}

/// The band was not a whole number of full-width rows in order, or the
/// link was not installed.
#[derive(Debug)]
struct NotABand;

impl OriginDimensions for DmaTarget {
    fn size(&self) -> Size {
        Size::new(WIDTH.into(), HEIGHT.into())
    }
}

impl DrawTarget for DmaTarget {
    type Color = Rgb565;
    type Error = NotABand;

    fn draw_iter<I>(&mut self, _: I) -> Result<(), NotABand>
    where
        I: IntoIterator<Item = Pixel<Rgb565>>,
    {
        Err(NotABand)
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), NotABand>
    where
        I: IntoIterator<Item = Rgb565>,
    {
        self.render += self.cycles.lap();
        let row = u16::try_from(area.top_left.y).map_err(|_| NotABand)?;
        let rows = u16::try_from(area.size.height).map_err(|_| NotABand)?;
        if area.top_left.x != 0 || area.size.width != u32::from(WIDTH) || rows != BAND_ROWS {
            return Err(NotABand);
        }
        let owner = usize::from(self.band % 2);
        self.band += 1;
        let sent = panel::send_band(owner, row, rows, colors);
        self.output += self.cycles.lap();
        if sent { Ok(()) } else { Err(NotABand) }
    }
}

/// A display whose `fill_contiguous` calls are timed (each call is one
/// band, so no lap comes near SysTick's wrap).
#[derive(Debug)]
struct Timed<D> {
    inner: D,
    cycles: Cycles,
    /// Cycles outside the display (rendering).
    render: u32,
    /// Cycles in the display's `fill_contiguous`.
    output: u32,
}

impl<D: OriginDimensions> OriginDimensions for Timed<D> {
    fn size(&self) -> Size {
        self.inner.size()
    }
}

impl<D: DrawTarget<Color = Rgb565> + OriginDimensions> DrawTarget for Timed<D> {
    type Color = Rgb565;
    type Error = D::Error;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), D::Error>
    where
        I: IntoIterator<Item = Pixel<Rgb565>>,
    {
        self.inner.draw_iter(pixels)
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), D::Error>
    where
        I: IntoIterator<Item = Rgb565>,
    {
        self.render += self.cycles.lap();
        let result = self.inner.fill_contiguous(area, colors);
        self.output += self.cycles.lap();
        result
    }
}

/// Prints `what` and stops.
fn fail(uart: &mut Uart, what: render::Error) -> ! {
    let _ = writeln!(uart, "error: {}", what.0);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    // No UART here (it may be what panicked); the harness sees the core
    // stop in this loop, a debugger sees the location.
    loop {
        cortex_m::asm::bkpt();
    }
}
