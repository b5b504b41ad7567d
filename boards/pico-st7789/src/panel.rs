//! The ST7789 behind SPI0, fed by DMA one band at a time.
//!
//! After `mipidsi` has initialised the panel (and drawn the first frame
//! itself), [`install`] moves the SPI bus, the DC pin, DMA channel 0 and two
//! byte buffers of one band each into [`LINK`], shared by both cores and the
//! DMA interrupt. A renderer hands over a band with [`send_band`]: it waits
//! until its buffer is back (the band it sent two bands ago has left),
//! writes the band's pixels into it in the panel's byte order (Rgb565, high
//! byte first) and queues it. Bands leave in order of their first row: when
//! the channel is idle and the next band is queued, [`Link::pump`] sends its
//! window (`CASET`, `RASET`, `RAMWR`, a few bytes of blocking SPI) and starts
//! the DMA transfer of its pixels, then returns; the end-of-transfer
//! interrupt pumps the next one. So while DMA sends band k, the CPU renders
//! band k+1, and on two cores each core's band waits in the queue, not on
//! the wire.

use core::cell::RefCell;
use core::sync::atomic::{AtomicU32, Ordering};

use critical_section::Mutex;
use embedded_graphics::pixelcolor::{IntoStorage, Rgb565};
use embedded_hal::digital::OutputPin;
use embedded_hal::spi::SpiBus;
use rp2040_hal as hal;

use hal::dma::{CH0, Channel, SingleChannel, single_buffer};
use hal::gpio::bank0::{Gpio16, Gpio18, Gpio19};
use hal::gpio::{FunctionSioOutput, FunctionSpi, Pin, PullDown};
use hal::pac::{self, interrupt};

use crate::render::{BAND_PIXELS, HEIGHT, WIDTH};

/// SPI0 with MOSI on GP19 and SCK on GP18, 8-bit words.
pub type Spi = hal::Spi<
    hal::spi::Enabled,
    pac::SPI0,
    (
        Pin<Gpio19, FunctionSpi, PullDown>,
        Pin<Gpio18, FunctionSpi, PullDown>,
    ),
    8,
>;
/// The panel's data/command pin.
pub type Dc = Pin<Gpio16, FunctionSioOutput, PullDown>;
/// The DMA channel that feeds SPI0.
pub type Dma = Channel<CH0>;
/// Bytes of one band in the panel's byte order.
pub const BAND_BYTES: usize = 2 * BAND_PIXELS;
/// One band of pixels in the panel's byte order.
pub type Buf = &'static mut [u8; BAND_BYTES];

/// ST7789 (MIPI DCS) commands.
const CASET: u8 = 0x2A;
const RASET: u8 = 0x2B;
const RAMWR: u8 = 0x2C;

/// The link to the panel and its queue of bands.
pub struct Link {
    /// The channel and bus while no transfer runs.
    idle: Option<(Dma, Spi)>,
    /// The transfer on the wire and whose buffer it is.
    busy: Option<(single_buffer::Transfer<Dma, Buf, Spi>, usize)>,
    /// A band queued by each owner: buffer, first row, rows.
    pending: [Option<(Buf, u16, u16)>; 2],
    /// Each owner's buffer, once free.
    returned: [Option<Buf>; 2],
    /// First row of the next band to send.
    next_row: u16,
    dc: Dc,
}

/// The link, shared by both cores and the DMA interrupt (behind the
/// HAL's spinlock-based critical section, safe across cores).
static LINK: Mutex<RefCell<Option<Link>>> = Mutex::new(RefCell::new(None));

/// Runs `f` on the link, if installed.
fn with<R>(f: impl FnOnce(&mut Link) -> R) -> Option<R> {
    critical_section::with(|cs| LINK.borrow_ref_mut(cs).as_mut().map(f))
}

/// Moves the bus, DC pin, channel and the two buffers (owners 0 and 1)
/// into the shared link and enables the end-of-transfer interrupt.
pub fn install(spi: Spi, dc: Dc, mut dma: Dma, buffers: [Buf; 2]) {
    dma.enable_irq0();
    let [a, b] = buffers;
    let link = Link {
        idle: Some((dma, spi)),
        busy: None,
        pending: [None, None],
        returned: [Some(a), Some(b)],
        next_row: 0,
        dc,
    };
    critical_section::with(|cs| LINK.borrow(cs).replace(Some(link)));
    // SAFETY: unmasking an interrupt can break a critical section that
    // relies on it being masked; none does here: the handler only takes
    // the link through `critical_section::with`, like every other user.
    #[allow(unsafe_code)]
    unsafe {
        pac::NVIC::unmask(pac::Interrupt::DMA_IRQ_0);
    }
}

impl Link {
    /// Retires a finished transfer and starts the next band if it is queued.
    fn pump(&mut self) {
        if let Some((mut transfer, owner)) = self.busy.take() {
            transfer.check_irq0();
            if !transfer.is_done() {
                self.busy = Some((transfer, owner));
                return;
            }
            let (dma, buf, spi) = transfer.wait();
            self.returned[owner] = Some(buf);
            self.idle = Some((dma, spi));
        }
        let Some((mut dma, mut spi)) = self.idle.take() else {
            return;
        };
        // Clears a flag raised between the check above and the end.
        dma.check_irq0();
        let next = self.next_row;
        let owner = (0..2).find(|&o| matches!(self.pending[o], Some((_, row, _)) if row == next));
        let Some((buf, row, rows)) = owner.and_then(|o| self.pending[o].take()) else {
            self.idle = Some((dma, spi));
            return;
        };
        window(&mut spi, &mut self.dc, row, rows);
        let transfer = single_buffer::Config::new(dma, buf, spi).start();
        self.busy = owner.map(|o| (transfer, o));
        self.next_row = row + rows;
    }
}

/// Sends `command` and its `args` (DC low for the command byte, high
/// after), waiting for each to leave the shift register.
fn command(spi: &mut Spi, dc: &mut Dc, command: u8, args: &[u8]) {
    // The bus and the pin are infallible.
    let _ = spi.flush();
    let _ = dc.set_low();
    let _ = spi.write(&[command]);
    let _ = spi.flush();
    let _ = dc.set_high();
    let _ = spi.write(args);
    let _ = spi.flush();
}

/// Sets the panel's window to the full-width band of `rows` rows from `row`
/// and starts a memory write; DC stays high for the pixels.
fn window(spi: &mut Spi, dc: &mut Dc, row: u16, rows: u16) {
    let [x1h, x1l] = (WIDTH - 1).to_be_bytes();
    let [y0h, y0l] = row.to_be_bytes();
    let [y1h, y1l] = (row + rows - 1).to_be_bytes();
    command(spi, dc, CASET, &[0, 0, x1h, x1l]);
    command(spi, dc, RASET, &[y0h, y0l, y1h, y1l]);
    command(spi, dc, RAMWR, &[]);
}

/// Queues the band of `rows` rows from `row` with the pixels of `colors`
/// in `owner`'s buffer, once that buffer is back. Returns `false` if the
/// link is not installed.
pub fn send_band(
    owner: usize,
    row: u16,
    rows: u16,
    colors: impl IntoIterator<Item = Rgb565>,
) -> bool {
    let buf = loop {
        match with(|link| {
            link.pump();
            link.returned[owner].take()
        }) {
            None => return false,
            Some(Some(buf)) => break buf,
            Some(None) => core::hint::spin_loop(),
        }
    };
    for (bytes, color) in buf.chunks_exact_mut(2).zip(colors) {
        bytes.copy_from_slice(&color.into_storage().to_be_bytes());
    }
    with(|link| {
        link.pending[owner] = Some((buf, row, rows));
        link.pump();
    })
    .is_some()
}

/// Waits until the whole frame has left, then starts the next one at row 0.
pub fn end_frame() {
    while with(|link| {
        link.pump();
        link.next_row >= HEIGHT && link.busy.is_none()
    }) == Some(false)
    {
        core::hint::spin_loop();
    }
    with(|link| {
        // The last bytes out of the FIFO and the shift register, so that
        // the frame is on the panel when this returns.
        if let Some((_, spi)) = link.idle.as_mut() {
            let _ = spi.flush();
        }
        link.next_row = 0;
    });
}

/// End-of-transfer interrupts taken (core 0 only writes it: the
/// interrupt is unmasked there alone).
static IRQS: AtomicU32 = AtomicU32::new(0);

/// End-of-transfer interrupts taken so far.
pub fn interrupts() -> u32 {
    IRQS.load(Ordering::Relaxed)
}

#[interrupt]
fn DMA_IRQ_0() {
    // thumbv6m has no atomic read-modify-write; only this handler writes.
    IRQS.store(
        IRQS.load(Ordering::Relaxed).wrapping_add(1),
        Ordering::Relaxed,
    );
    with(Link::pump);
}
