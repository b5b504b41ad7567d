//! Instruction counts from a hardware timer under QEMU.
//!
//! QEMU run with `-icount shift=0,align=off,sleep=off` advances its virtual
//! clock by exactly `2^0` = 1 ns per instruction executed, whatever the host
//! does, and its timers count virtual time. So a timer clocked at `f` Hz
//! ticks once every `1e9 / f` instructions:
//!
//! - MPS2 (AN385, AN386): SysTick from the 25 MHz CPU clock, so
//!   **1 tick = 40 instructions**. The 24-bit counter wraps every 2^24 ticks
//!   (671 M instructions); the SysTick exception counts the wraps.
//! - micro:bit: QEMU's nRF51 does not clock SysTick, so TIMER0 runs instead,
//!   32 bits wide at 16 MHz (prescaler 0): **1 tick = 62.5 instructions**
//!   (125 / 2), wrapping after 268 G instructions.
//!
//! The conversion is [`INSTRUCTIONS_PER_TICK`]; each reading is exact to
//! within one tick. (DWT's cycle counter reads 0 in QEMU, which is why a
//! timer is used.) [`Clock::calibrate`] checks the conversion on every run
//! against a delay loop of a known number of instructions.

#[cfg(feature = "microbit")]
pub use nrf51::Clock;
#[cfg(not(feature = "microbit"))]
pub use systick::Clock;

/// Instructions per timer tick, as `(numerator, denominator)`.
#[cfg(feature = "microbit")]
pub const INSTRUCTIONS_PER_TICK: (u64, u64) = (125, 2);
/// Instructions per timer tick, as `(numerator, denominator)`.
#[cfg(not(feature = "microbit"))]
pub const INSTRUCTIONS_PER_TICK: (u64, u64) = (40, 1);

/// Ticks in instructions, rounded to nearest.
pub fn instructions(ticks: u64) -> u64 {
    let (num, den) = INSTRUCTIONS_PER_TICK;
    (ticks * num + den / 2) / den
}

/// Times a delay loop of known length: returns `(instructions executed,
/// instructions measured)`. `cortex_m::asm::delay(n)` runs `n + 1`
/// iterations of `subs; bne`, i.e. `2 (n + 1)` instructions; the call and
/// the two readings add a few dozen.
pub fn calibrate(clock: &Clock, n: u32) -> (u64, u64) {
    let t0 = clock.now();
    cortex_m::asm::delay(n);
    let t1 = clock.now();
    (2 * (u64::from(n) + 1), instructions(t1 - t0))
}

/// SysTick, on the MPS2 boards.
#[cfg(not(feature = "microbit"))]
mod systick {
    use core::sync::atomic::{AtomicU32, Ordering};

    use cortex_m::peripheral::syst::SystClkSource;
    use cortex_m::peripheral::{SCB, SYST};
    use cortex_m_rt::exception;

    /// SysTick reload value: the full 24-bit range.
    const RELOAD: u32 = 0x00FF_FFFF;

    /// Completed SysTick periods; written only by the SysTick handler.
    static WRAPS: AtomicU32 = AtomicU32::new(0);

    #[exception]
    fn SysTick() {
        // Load and store (thumbv6m has no atomic read-modify-write): this
        // handler is the only writer and cannot preempt itself.
        WRAPS.store(
            WRAPS.load(Ordering::Relaxed).wrapping_add(1),
            Ordering::Relaxed,
        );
    }

    /// SysTick running free from the processor clock, counting wraps.
    pub struct Clock {
        /// Owned so that nothing else reconfigures it.
        _syst: SYST,
    }

    impl core::fmt::Debug for Clock {
        fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            f.debug_struct("Clock").field("ticks", &self.now()).finish()
        }
    }

    impl Clock {
        /// Takes SysTick and starts it.
        pub fn start(mut syst: SYST) -> Self {
            syst.disable_counter();
            syst.set_clock_source(SystClkSource::Core);
            syst.set_reload(RELOAD);
            syst.clear_current();
            syst.enable_counter();
            // The cleared counter reads 0 until its first tick reloads it:
            // start the count there, so that a reading is always
            // `RELOAD - current` ticks into the current period.
            while SYST::get_current() == 0 {}
            WRAPS.store(0, Ordering::Relaxed);
            syst.enable_interrupt();
            Self { _syst: syst }
        }

        /// Ticks since [`Clock::start`].
        pub fn now(&self) -> u64 {
            loop {
                let wraps = WRAPS.load(Ordering::Relaxed);
                let current = SYST::get_current();
                let pending = SCB::is_pendst_pending();
                if WRAPS.load(Ordering::Relaxed) != wraps {
                    continue;
                }
                // A wrap that happened but whose exception has not run yet:
                // it belongs to this reading if the counter has restarted
                // from the top (it counts down), not if it wrapped just
                // after the read.
                let late = u64::from(pending && current > RELOAD / 2);
                let period = u64::from(RELOAD) + 1;
                return (u64::from(wraps) + late) * period + u64::from(RELOAD - current);
            }
        }
    }
}

/// TIMER0, on the micro:bit's nRF51. No peripheral access crate gives safe
/// access to it, so this module holds the firmware's only `unsafe` code:
/// four volatile register accesses.
#[cfg(feature = "microbit")]
#[allow(unsafe_code)]
mod nrf51 {
    use core::ptr;

    /// TIMER0 registers (nRF51 Reference Manual, section 21).
    const TIMER0: usize = 0x4000_8000;
    const TASKS_START: usize = TIMER0;
    const TASKS_CAPTURE0: usize = TIMER0 + 0x040;
    const BITMODE: usize = TIMER0 + 0x508;
    const PRESCALER: usize = TIMER0 + 0x510;
    const CC0: usize = TIMER0 + 0x540;
    /// `BITMODE` value for a 32-bit counter.
    const BITMODE_32: u32 = 3;

    /// Writes `value` to the TIMER0 register at `address`.
    fn write(address: usize, value: u32) {
        // SAFETY: `address` is one of the TIMER0 registers above, a valid,
        // aligned MMIO word on the nRF51; nothing else in the firmware uses
        // TIMER0, and writing it has no effect on memory.
        unsafe { ptr::write_volatile(address as *mut u32, value) }
    }

    /// TIMER0 as a free-running 32-bit counter at 16 MHz.
    #[derive(Debug)]
    pub struct Clock(());

    impl Clock {
        /// Configures and starts TIMER0 (timer mode is the reset default).
        pub fn start() -> Self {
            write(BITMODE, BITMODE_32);
            write(PRESCALER, 0);
            write(TASKS_START, 1);
            Self(())
        }

        /// Ticks since [`Clock::start`].
        pub fn now(&self) -> u64 {
            write(TASKS_CAPTURE0, 1);
            // SAFETY: CC[0] of TIMER0, a valid, aligned MMIO word; reading
            // it has no side effects.
            u64::from(unsafe { ptr::read_volatile(CC0 as *const u32) })
        }
    }
}
