//! The per-tick rows, handed to each log the run writes (`run.log`):
//! `ticks.csv`, `run.mcap`, both or none, every `run.log_rate`-th tick.
//! Whichever logs are written, the rows' hash ([`RowLogs::rows_hash`]) is
//! computed here, on the loop, so that `summary.json` has a fingerprint of
//! the logged values for every log choice.

use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::csv::CsvWriter;
use crate::log::mcap::McapLog;

/// FNV-1a's 64-bit offset basis (the hash's start).
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a's 64-bit prime.
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// The logs of the rows and the rows' hash.
pub struct RowLogs {
    /// `ticks.csv`, when written.
    pub csv: Option<CsvWriter>,
    /// `run.mcap`, when written.
    pub mcap: Option<McapLog>,
    /// Every how many ticks a row is logged [tick].
    rate: u32,
    /// Rows offered so far (logged or skipped by the rate).
    offered: u64,
    /// FNV-1a over the logged cells' 64-bit words (see [`RowLogs::rows_hash`]).
    hash: u64,
}

impl crate::log::columns::CellSink for RowLogs {
    fn f64(&mut self, x: f64) {
        RowLogs::f64(self, x);
    }
    fn f32(&mut self, x: f32) {
        RowLogs::f32(self, x);
    }
    fn int(&mut self, x: u64) {
        RowLogs::int(self, x);
    }
}

impl RowLogs {
    /// Logs into `csv` and `mcap` (either may be absent) every `rate`-th row.
    pub fn new(csv: Option<CsvWriter>, mcap: Option<McapLog>, rate: u32) -> Self {
        Self {
            csv,
            mcap,
            rate: rate.max(1),
            offered: 0,
            hash: FNV_OFFSET,
        }
    }

    /// True when the next row is logged (every `rate`-th, starting with the
    /// first); counts the row either way.
    pub fn take_due(&mut self) -> bool {
        let due = self.offered.is_multiple_of(u64::from(self.rate));
        self.offered += 1;
        due
    }

    fn word(&mut self, w: u64) {
        self.hash = (self.hash ^ w).wrapping_mul(FNV_PRIME);
    }

    /// Appends an f64 cell.
    pub fn f64(&mut self, x: f64) {
        self.word(x.to_bits());
        if let Some(c) = &mut self.csv {
            c.f64(x);
        }
        if let Some(m) = &mut self.mcap {
            m.f64(x);
        }
    }

    /// Appends an f32 cell (hashed as the f64 of the same value).
    pub fn f32(&mut self, x: f32) {
        self.word(f64::from(x).to_bits());
        if let Some(c) = &mut self.csv {
            c.f32(x);
        }
        if let Some(m) = &mut self.mcap {
            m.f32(x);
        }
    }

    /// Appends an integer cell.
    pub fn int(&mut self, x: u64) {
        self.word(x);
        if let Some(c) = &mut self.csv {
            c.int(x);
        }
        if let Some(m) = &mut self.mcap {
            m.int(x);
        }
    }

    /// Ends the row in every log; the frames `bus` logged since the last
    /// row go into `run.mcap` with it.
    pub fn end_row(&mut self, bus: &mut CandumpWriter) -> Result<(), HilError> {
        let csv = match &mut self.csv {
            Some(c) => c.end_row(),
            None => Ok(()),
        };
        let mcap = match &mut self.mcap {
            Some(m) => m.end_row(bus),
            None => Ok(()),
        };
        csv.and(mcap)
    }

    /// `summary.json`'s `rows_hash`: FNV-1a (64-bit) over the logged rows'
    /// cells in `ticks.csv`'s order, one 64-bit word per cell (an f64's
    /// bits, an f32's value as f64 bits, an integer as is), as 16 hex
    /// digits. The same for every `run.log` choice.
    pub fn rows_hash(&self) -> String {
        format!("{:016x}", self.hash)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_is_fnv1a_over_the_words_and_the_rate_skips_rows() {
        let mut r = RowLogs::new(None, None, 3);
        let due: Vec<bool> = (0..7).map(|_| r.take_due()).collect();
        assert_eq!(due, [true, false, false, true, false, false, true]);
        r.f64(0.5);
        r.f32(0.5);
        r.int(7);
        let mut h = FNV_OFFSET;
        for w in [0.5f64.to_bits(), 0.5f64.to_bits(), 7] {
            h = (h ^ w).wrapping_mul(FNV_PRIME);
        }
        assert_eq!(r.rows_hash(), format!("{h:016x}"));
        assert_ne!(r.rows_hash(), RowLogs::new(None, None, 1).rows_hash());
    }
}
