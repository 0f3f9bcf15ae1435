//! SysTick as an instruction counter. Under `qemu-system-arm -icount
//! shift=0` every guest instruction advances virtual time by 1 ns and SysTick
//! (processor clock, 25 MHz on mps2-an386) advances once per 40 ns, so one
//! count is a fixed number of instructions; [`calibrate`] measures that
//! number instead of assuming it. The DWT cycle counter does not count in QEMU.

use cortex_m::peripheral::{syst::SystClkSource, SYST};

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

/// Instructions per SysTick count, as a ratio `instructions / counts`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Calibration {
    /// Instructions executed by the calibration loop.
    pub instructions: u32,
    /// SysTick counts they took.
    pub counts: u32,
}

impl Calibration {
    /// `counts` converted to instructions (rounded).
    pub fn instructions_of(&self, counts: u32) -> u32 {
        let c = u64::from(self.counts.max(1));
        ((u64::from(counts) * u64::from(self.instructions) + c / 2) / c) as u32
    }
}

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

/// Exact distribution of SysTick counts up to `BINS - 1` (one bin per
/// count), plus an overflow count and the maximum.
pub struct Histogram<const BINS: usize> {
    bins: [u32; BINS],
    overflow: u32,
    max: u32,
    n: u32,
}

impl<const BINS: usize> Default for Histogram<BINS> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const BINS: usize> Histogram<BINS> {
    /// An empty histogram.
    pub const fn new() -> Self {
        Self {
            bins: [0; BINS],
            overflow: 0,
            max: 0,
            n: 0,
        }
    }

    /// Adds one sample of `counts`.
    pub fn record(&mut self, counts: u32) {
        match self.bins.get_mut(counts as usize) {
            Some(b) => *b = b.saturating_add(1),
            None => self.overflow = self.overflow.saturating_add(1),
        }
        self.max = self.max.max(counts);
        self.n = self.n.saturating_add(1);
    }

    /// Samples recorded.
    pub fn len(&self) -> u32 {
        self.n
    }

    /// True before the first sample.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Largest sample.
    pub fn max(&self) -> u32 {
        self.max
    }

    /// The lower median (the sample of rank ceil(n/2)); the maximum if it lies in the overflow.
    pub fn median(&self) -> u32 {
        let want = self.n.div_ceil(2);
        let mut seen = 0u32;
        for (i, &b) in self.bins.iter().enumerate() {
            seen += b;
            if seen >= want && want > 0 {
                return i as u32;
            }
        }
        self.max
    }

    /// Merges `other` into this one.
    pub fn add(&mut self, other: &Histogram<BINS>) {
        for (a, b) in self.bins.iter_mut().zip(other.bins.iter()) {
            *a = a.saturating_add(*b);
        }
        self.overflow = self.overflow.saturating_add(other.overflow);
        self.max = self.max.max(other.max);
        self.n = self.n.saturating_add(other.n);
    }
}
