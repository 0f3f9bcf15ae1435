//! Counting the cost of the work: a [`Meter`] is a free-running hardware
//! counter (SysTick under QEMU's `-icount`, where one count is a fixed number
//! of instructions; the DWT cycle counter on a board), and [`Histogram`]
//! keeps the exact distribution of the counts so medians need no storage of
//! samples. The bin width is the meter's (a type parameter, not a field), so
//! an empty histogram is all zero bytes and a static one lands in .bss.

use core::marker::PhantomData;

/// A free-running up-counter the engine reads around each piece of work.
pub trait Meter {
    /// The counter's width: elapsed counts are taken modulo `MASK + 1`.
    const MASK: u32;
    /// Counts per histogram bin, as a shift (0: one bin per count).
    const BIN_SHIFT: u32;
    /// The counter now.
    fn now() -> u32;
}

/// Counts from `start` to `end` on meter `M` (intervals shorter than one wrap).
#[inline(always)]
pub fn elapsed<M: Meter>(start: u32, end: u32) -> u32 {
    end.wrapping_sub(start) & M::MASK
}

/// No meter (host tests and links that do not profile): every count is 0.
pub struct NoMeter;

impl Meter for NoMeter {
    const MASK: u32 = u32::MAX;
    const BIN_SHIFT: u32 = 0;
    #[inline(always)]
    fn now() -> u32 {
        0
    }
}

/// Instructions (or cycles) per meter count, as a ratio `instructions / counts`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Calibration {
    /// Instructions executed by the calibration loop.
    pub instructions: u32,
    /// Counts they took.
    pub counts: u32,
}

impl Calibration {
    /// One count is one unit (a cycle counter).
    pub const UNIT: Calibration = Calibration {
        instructions: 1,
        counts: 1,
    };

    /// `counts` converted to instructions (rounded).
    pub fn instructions_of(&self, counts: u32) -> u32 {
        let c = u64::from(self.counts.max(1));
        let i = (u64::from(counts) * u64::from(self.instructions) + c / 2) / c;
        u32::try_from(i).unwrap_or(u32::MAX)
    }
}

/// Exact distribution of counts up to `(BINS - 1) << M::BIN_SHIFT` (one bin
/// per `1 << M::BIN_SHIFT` counts of meter `M`), plus an overflow count and
/// the exact maximum.
pub struct Histogram<const BINS: usize, M: Meter = NoMeter> {
    bins: [u32; BINS],
    overflow: u32,
    max: u32,
    n: u32,
    meter: PhantomData<M>,
}

impl<const BINS: usize, M: Meter> Default for Histogram<BINS, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const BINS: usize, M: Meter> Histogram<BINS, M> {
    /// An empty histogram (all zero: a static one needs no initial data).
    pub const fn new() -> Self {
        Self {
            bins: [0; BINS],
            overflow: 0,
            max: 0,
            n: 0,
            meter: PhantomData,
        }
    }

    /// Adds one sample of `counts`.
    #[inline]
    pub fn record(&mut self, counts: u32) {
        match self.bins.get_mut((counts >> M::BIN_SHIFT) as usize) {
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

    /// Samples that lay past the last bin.
    pub fn overflow(&self) -> u32 {
        self.overflow
    }

    /// The lower median (the sample of rank ceil(n/2)), as the lower edge of
    /// its bin; the maximum if it lies in the overflow.
    pub fn median(&self) -> u32 {
        let want = self.n.div_ceil(2);
        let mut seen = 0u32;
        for (i, &b) in self.bins.iter().enumerate() {
            seen += b;
            if seen >= want && want > 0 {
                return (i as u32) << M::BIN_SHIFT;
            }
        }
        self.max
    }

    /// Merges `other` (of the same bin width) into this one.
    pub fn add(&mut self, other: &Histogram<BINS, M>) {
        for (a, b) in self.bins.iter_mut().zip(other.bins.iter()) {
            *a = a.saturating_add(*b);
        }
        self.overflow = self.overflow.saturating_add(other.overflow);
        self.max = self.max.max(other.max);
        self.n = self.n.saturating_add(other.n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A meter of 16 counts per bin.
    struct By16;

    impl Meter for By16 {
        const MASK: u32 = u32::MAX;
        const BIN_SHIFT: u32 = 4;
        fn now() -> u32 {
            0
        }
    }

    #[test]
    fn median_max_and_overflow() {
        let mut h = Histogram::<8>::new();
        assert_eq!((h.median(), h.max(), h.len()), (0, 0, 0));
        for c in [3, 1, 2, 100] {
            h.record(c);
        }
        assert_eq!((h.median(), h.max(), h.overflow(), h.len()), (2, 100, 1, 4));
        let mut wide = Histogram::<8, By16>::new();
        for c in [17, 18, 40] {
            wide.record(c);
        }
        assert_eq!((wide.median(), wide.max()), (16, 40));
    }

    #[test]
    fn calibration_rounds() {
        let cal = Calibration {
            instructions: 2_000_000,
            counts: 50_000,
        };
        assert_eq!(cal.instructions_of(45), 1800);
        assert_eq!(Calibration::UNIT.instructions_of(7), 7);
    }
}
