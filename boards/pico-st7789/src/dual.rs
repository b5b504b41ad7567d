//! A frame on both cores: core 0 renders the even bands, core 1 the odd
//! ones, each with its own vertex pass, band, bins and DMA buffer (one
//! [`Worker`] each); bands leave for the panel in order through the shared
//! DMA link ([`panel`]). Core 0 starts a frame by writing its number to the
//! SIO FIFO; core 1 answers with its cycles, pixels and clipped triangles.
//!
//! With the `emulator` feature (rp2040js models one core) the same two
//! workers run on core 0, band by band in turn, each worker's cycles
//! counted on its own: what each core would spend, without the cores'
//! contention for the bus (see the README).

use crate::clock::Cycles;
use crate::render::{BAND_ROWS, Error, Prepared, Shot, Storage, Worker};
use crate::{FrameLine, panel};
use rp2040_hal as hal;

#[cfg(feature = "emulator")]
use core::sync::atomic::{AtomicU32, Ordering};

/// One core's share of a frame.
#[derive(Clone, Copy, Debug, Default)]
struct Share {
    cycles: u32,
    vertex_pass: u32,
    output: u32,
    pixels: u32,
    clipped: u32,
}

/// Renders the bands of `parity` of `shot` and sends each to the panel.
#[cfg_attr(feature = "emulator", allow(dead_code))]
fn share(
    prepared: &Prepared,
    shot: Shot,
    parity: u16,
    storage: &mut Storage,
) -> Result<Share, Error> {
    let mut clock = Cycles::new();
    let mut share = Share::default();
    let mut worker = Worker::new(prepared, shot, parity, storage)?;
    share.vertex_pass = clock.lap();
    let mut render = share.vertex_pass;
    while let Some((row, colors)) = worker.next_band()? {
        render += clock.lap();
        if !panel::send_band(usize::from(parity), row, BAND_ROWS, colors.iter().copied()) {
            return Err(Error("link"));
        }
        share.output += clock.lap();
    }
    share.cycles = render + share.output;
    let stats = worker.stats();
    share.pixels = stats.pixels_shaded;
    share.clipped = stats.triangles_clipped;
    Ok(share)
}

/// Core 1, running the odd bands; started at the first two-core frame
/// (so that the board image's first frames, on core 0 alone, also run in
/// rp2040js, which has no core 1).
#[cfg(not(feature = "emulator"))]
#[derive(Debug)]
pub struct Core1<'f> {
    psm: &'f mut hal::pac::PSM,
    ppb: &'f mut hal::pac::PPB,
    fifo: &'f mut hal::sio::SioFifo,
    /// Core 1's buffers, until it starts.
    buffers: Option<&'static mut Storage>,
}

/// Core 1's stack: 8.5 KB. Core 1 runs only the band path. Its deepest
/// chain in the board image (run.sh, with `harness/stack.mjs`, core of
/// cd22056) is 7,608 B with a point or spot light: the HAL's entry with
/// `core1_main` 1,600 B, `share` 2,528 B, `walk_chunks` 832 B and
/// `draw_local` with what it calls 2,648 B. With the board's own scene (a
/// directional light) it is 6,184 B, through a clipped triangle
/// (`visit_clipped`: 2,056 B beneath `share`, which the emulator build
/// measures painted on core 0, 2,068 B). The HAL leaves 8,664 B of the
/// 8,704 (8 B of arguments, a 32 B MPU guard), so the point-light chain
/// has 1,056 B (13.9%) to spare; the 7 KB before left 7,128 B, too few.
/// The guard faults an overflow instead of letting it corrupt what lies
/// below.
#[cfg(not(feature = "emulator"))]
static CORE1_STACK: hal::multicore::Stack<2176> = hal::multicore::Stack::new();

#[cfg(not(feature = "emulator"))]
impl<'f> Core1<'f> {
    /// Keeps what core 1 needs: it starts with the first two-core frame.
    pub fn start(
        psm: &'f mut hal::pac::PSM,
        ppb: &'f mut hal::pac::PPB,
        fifo: &'f mut hal::sio::SioFifo,
        storage: &'static mut Storage,
    ) -> Self {
        Self {
            psm,
            ppb,
            fifo,
            buffers: Some(storage),
        }
    }

    /// Starts core 1 running [`core1_main`], the first time.
    fn spawn(&mut self) -> Result<(), Error> {
        let Some(storage) = self.buffers.take() else {
            return Ok(());
        };
        let mut mc = hal::multicore::Multicore::new(self.psm, self.ppb, self.fifo);
        let stack = CORE1_STACK.take().ok_or(Error("core 1 stack taken"))?;
        mc.cores()[1]
            .spawn(stack, move || core1_main(storage))
            .map_err(|_| Error("core 1 did not start"))
    }

    /// `shot` on both cores.
    pub fn frame(
        &mut self,
        prepared: &Prepared,
        shot: Shot,
        storage: &mut Storage,
    ) -> Result<FrameLine, Error> {
        self.spawn()?;
        self.fifo.write_blocking(shot.to_word());
        let mine = share(prepared, shot, 0, storage)?;
        let mut clock = Cycles::new();
        let core1 = self.fifo.read_blocking();
        let pixels1 = self.fifo.read_blocking();
        let clipped1 = self.fifo.read_blocking();
        if core1 == u32::MAX {
            return Err(Error("core 1"));
        }
        panel::end_frame();
        let drain = clock.lap();
        Ok(FrameLine {
            path: "dma-2core",
            core0: mine.cycles + drain,
            core1: Some(core1),
            vertex_pass: mine.vertex_pass,
            output: mine.output,
            drain,
            pixels: mine.pixels + pixels1,
            clipped: mine.clipped + clipped1,
        })
    }
}

/// Core 1's loop: a shot in ([`Shot::to_word`]), its cycles, pixels and
/// clipped triangles out.
#[cfg(not(feature = "emulator"))]
fn core1_main(storage: &'static mut Storage) {
    // SAFETY: core 1 needs its own handles to two per-core blocks: its end
    // of the SIO FIFO pair (the same registers reach each core's own FIFOs)
    // and its own SysTick. It touches no other peripheral through them;
    // the rest it reaches only through the shared, locked DMA link.
    #[allow(unsafe_code)]
    let (pac, mut core) = unsafe {
        (
            hal::pac::Peripherals::steal(),
            cortex_m::Peripherals::steal(),
        )
    };
    let mut sio = hal::Sio::new(pac.SIO);
    crate::clock::start(&mut core.SYST);
    let prepared = Prepared::new();
    loop {
        let shot = Shot::from_word(sio.fifo.read_blocking());
        let result = match &prepared {
            Ok(prepared) => share(prepared, shot, 1, storage),
            Err(e) => Err(*e),
        };
        let share = result.unwrap_or(Share {
            cycles: u32::MAX,
            ..Share::default()
        });
        sio.fifo.write_blocking(share.cycles);
        sio.fifo.write_blocking(share.pixels);
        sio.fifo.write_blocking(share.clipped);
    }
}

/// Core 0's stack in use where the emulated two-core frame calls a
/// worker's band (`Worker::next_band`), the same at every call: the stack
/// used less this is what the band path took beneath it, which bounds what
/// core 1's band path needs beneath its [`share`] (the same code below
/// `next_band`, without the DMA interrupt, which core 1 does not take).
#[cfg(feature = "emulator")]
static BAND_CALL: AtomicU32 = AtomicU32::new(0);

/// Core 0's stack in use at the emulated frame's band calls ([`BAND_CALL`];
/// 0 before the first two-core frame).
#[cfg(feature = "emulator")]
pub fn band_call() -> u32 {
    BAND_CALL.load(Ordering::Relaxed)
}

/// Core 1's share, run on core 0 after each of core 0's bands (emulator).
#[cfg(feature = "emulator")]
#[derive(Debug)]
pub struct Core1 {
    storage: &'static mut Storage,
}

#[cfg(feature = "emulator")]
impl Core1 {
    /// Keeps core 1's buffers; core 1 is not started.
    pub fn start(
        _: &mut hal::pac::PSM,
        _: &mut hal::pac::PPB,
        _: &mut hal::sio::SioFifo,
        storage: &'static mut Storage,
    ) -> Self {
        Self { storage }
    }

    /// `shot` as the two cores would render it, interleaved on one.
    pub fn frame(
        &mut self,
        prepared: &Prepared,
        shot: Shot,
        storage: &mut Storage,
    ) -> Result<FrameLine, Error> {
        let mut clock = Cycles::new();
        let mut shares = [Share::default(); 2];
        let w0 = Worker::new(prepared, shot, 0, storage)?;
        shares[0].vertex_pass = clock.lap();
        let w1 = Worker::new(prepared, shot, 1, self.storage)?;
        shares[1].vertex_pass = clock.lap();
        for share in &mut shares {
            share.cycles = share.vertex_pass;
        }
        let mut workers = [w0, w1];
        for k in 0..crate::render::BANDS {
            let owner = usize::from(k % 2);
            BAND_CALL.store(cortex_m_stack::current_stack_in_use(), Ordering::Relaxed);
            let Some((row, colors)) = workers[owner].next_band()? else {
                return Err(Error("band missing"));
            };
            shares[owner].cycles += clock.lap();
            if !panel::send_band(owner, row, BAND_ROWS, colors.iter().copied()) {
                return Err(Error("link"));
            }
            let output = clock.lap();
            shares[owner].output += output;
            shares[owner].cycles += output;
        }
        panel::end_frame();
        let drain = clock.lap();
        let [w0, w1] = &workers;
        Ok(FrameLine {
            path: "dma-2core-emulated",
            core0: shares[0].cycles + drain,
            core1: Some(shares[1].cycles),
            vertex_pass: shares[0].vertex_pass,
            output: shares[0].output,
            drain,
            pixels: w0.stats().pixels_shaded + w1.stats().pixels_shaded,
            clipped: w0.stats().triangles_clipped + w1.stats().triangles_clipped,
        })
    }
}
