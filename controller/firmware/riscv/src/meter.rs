//! `minstret` as an instruction counter. Under `qemu-system-riscv32
//! -icount shift=0` QEMU's `minstret` counts executed instructions exactly;
//! [`InstretMeter`] reads it in units of 32 instructions, so that the
//! engine's histograms (1,024 bins of one count) span 32,768 instructions
//! at a resolution of 32 (the Arm images' SysTick count is 40).
//! [`calibrate`] measures the ratio instead of assuming it.

use firmware_core::meter::{Calibration, Meter};

/// Instructions per meter count, as a shift.
pub const SHIFT: u32 = 5;

/// `minstret >> SHIFT` as an up-counter (27 bits).
pub struct InstretMeter;

impl Meter for InstretMeter {
    const MASK: u32 = u32::MAX >> SHIFT;
    const BIN_SHIFT: u32 = 0;
    #[inline(always)]
    fn now() -> u32 {
        instret() >> SHIFT
    }
}

/// The low 32 bits of `minstret`.
#[inline(always)]
pub fn instret() -> u32 {
    let n: u32;
    // SAFETY: reading the machine-mode instruction counter has no side
    // effect; the image runs in machine mode, where the CSR is accessible.
    unsafe { core::arch::asm!("csrr {0}, minstret", out(reg) n, options(nomem, nostack)) };
    n
}

/// Iterations of the calibration loop (2 instructions each).
pub const CALIBRATION_LOOPS: u32 = 1_000_000;

/// Runs a loop of exactly `2 * CALIBRATION_LOOPS` instructions and counts
/// its meter counts.
pub fn calibrate() -> Calibration {
    let t0 = InstretMeter::now();
    spin(CALIBRATION_LOOPS);
    let counts = InstretMeter::now().wrapping_sub(t0) & InstretMeter::MASK;
    Calibration {
        instructions: 2 * CALIBRATION_LOOPS,
        counts,
    }
}

/// Exactly `2 * n` instructions (`addi` + `bnez` per iteration), n >= 1.
#[inline(never)]
fn spin(n: u32) {
    // SAFETY: the block touches only the register holding `n` (declared
    // inout and discarded); it reads and writes no memory and leaves the
    // stack alone. It ends because n decreases to 0 (n >= 1).
    unsafe {
        core::arch::asm!(
            "2:",
            "addi {n}, {n}, -1",
            "bnez {n}, 2b",
            n = inout(reg) n.max(1) => _,
            options(nomem, nostack),
        );
    }
}
