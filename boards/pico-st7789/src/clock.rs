//! Cycle counts from each core's SysTick.
//!
//! Each Cortex-M0+ of the RP2040 has its own SysTick; clocked from the
//! processor clock it counts cycles, down, 24 bits wide (126 ms at
//! 133 MHz). [`Cycles::lap`] is read at every band boundary, so no interval
//! it measures comes near a wrap, and the laps add up to the frame.
//! rp2040js clocks SysTick from its `clkSys` over simulated time, and the
//! harness advances simulated time by exactly one `clkSys` period per
//! emulated cycle, so there too one tick is one cycle.

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

/// Starts this core's SysTick counting processor cycles.
pub fn start(syst: &mut SYST) {
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
}

/// A running lap counter on this core's SysTick.
#[derive(Debug)]
pub struct Cycles {
    last: u32,
}

impl Cycles {
    /// Starts counting from now.
    pub fn new() -> Self {
        Self {
            last: SYST::get_current(),
        }
    }

    /// Cycles since the previous lap (or [`Self::new`]); each lap must be
    /// shorter than 2^24 cycles.
    pub fn lap(&mut self) -> u32 {
        let now = SYST::get_current();
        let elapsed = self.last.wrapping_sub(now) & 0x00FF_FFFF;
        self.last = now;
        elapsed
    }
}
