//! SysTick as an instruction counter, and the DWT cycle counter.
//!
//! SysTick: Under `qemu-system-arm -icount
//! shift=0` every guest instruction advances virtual time by 1 ns and SysTick
//! (processor clock, 25 MHz on mps2-an386) advances once per 40 ns, so one
//! count is a fixed number of instructions; [`calibrate`] measures that
//! number instead of assuming it. The DWT cycle counter does not count in QEMU.

use cortex_m::peripheral::{syst::SystClkSource, DWT, SYST};
use firmware_core::meter::{Calibration, Meter};

/// SysTick read as an up-counter (24 bits; one bin per count, 40
/// instructions under QEMU's `-icount shift=0`).
pub struct SysTickMeter;

impl Meter for SysTickMeter {
    const MASK: u32 = MASK;
    const BIN_SHIFT: u32 = 0;
    #[inline(always)]
    fn now() -> u32 {
        now()
    }
}

/// The DWT cycle counter (32 bits; one bin per 8 cycles). Counts on a
/// board (not in QEMU); [`start_cycle_counter`] enables it.
pub struct DwtMeter;

impl Meter for DwtMeter {
    const MASK: u32 = u32::MAX;
    const BIN_SHIFT: u32 = 3;
    #[inline(always)]
    fn now() -> u32 {
        DWT::cycle_count()
    }
}

/// Enables the trace unit and the DWT cycle counter.
pub fn start_cycle_counter(dcb: &mut cortex_m::peripheral::DCB, dwt: &mut DWT) {
    dcb.enable_trace();
    dwt.enable_cycle_counter();
}

/// SysTick is a 24-bit counter.
pub const MASK: u32 = 0x00FF_FFFF;

/// Starts SysTick free-running from the processor clock, interrupt off.
pub fn start(syst: &mut SYST) {
    syst.disable_interrupt();
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(MASK);
    syst.clear_current();
    syst.enable_counter();
}

/// The counter as an up-counting 24-bit value.
#[inline(always)]
pub fn now() -> u32 {
    MASK - SYST::get_current()
}

/// Counts from `start` to `end` (24-bit wrap; intervals must be shorter than 2^24 counts).
#[inline(always)]
pub fn elapsed(start: u32, end: u32) -> u32 {
    end.wrapping_sub(start) & MASK
}

/// Iterations of the calibration loop (2 instructions each).
pub const CALIBRATION_LOOPS: u32 = 1_000_000;

/// Runs a loop of exactly `2 * CALIBRATION_LOOPS` instructions and counts its SysTick counts.
pub fn calibrate() -> Calibration {
    let t0 = now();
    spin(CALIBRATION_LOOPS);
    let counts = elapsed(t0, now());
    Calibration {
        instructions: 2 * CALIBRATION_LOOPS,
        counts,
    }
}

/// Exactly `2 * n` instructions (`subs` + `bne` per iteration), n >= 1.
#[inline(never)]
fn spin(n: u32) {
    // SAFETY: the block touches only the register holding `n` (declared
    // inout and discarded) and the flags; it reads and writes no memory and
    // leaves the stack alone, as the options state. It ends because n
    // decreases to 0 (n >= 1; n = 0 would wrap and take 2^32 iterations).
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {n}, {n}, #1",
            "bne 2b",
            n = inout(reg) n.max(1) => _,
            options(nomem, nostack),
        );
    }
}
