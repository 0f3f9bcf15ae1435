//! Logs written as the run goes: `ticks.csv` (its [`columns`], written by a
//! hashing CSV writer with the [`decimal`] number text), `bus.log` (candump
//! -l), `plant.csv` (one leg at the plant rate, on request) and the run
//! statistics behind `summary.json`.

pub(crate) mod candump;
pub mod columns;
pub(crate) mod csv;
pub mod decimal;
pub mod mcap;
pub mod plant;
pub mod rows;
pub(crate) mod summary;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A writer thread's busy time, read on the loop's side (`hil bench`'s phases).
#[derive(Debug, Clone, Default)]
pub struct Busy(Arc<AtomicU64>);

impl Busy {
    /// Runs `f`, adding its wall time.
    pub fn time<T>(&self, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let r = f();
        let ns = u64::try_from(t0.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.0.fetch_add(ns, Ordering::Relaxed);
        r
    }

    /// The time so far.
    pub fn total(&self) -> Duration {
        Duration::from_nanos(self.0.load(Ordering::Relaxed))
    }
}

/// The expected size of each log `cfg` chooses: (file, bytes), estimated
/// before the run from the columns (the default walk's mean text width of
/// each kind of cell; protobuf's sizes plus MCAP's record and index bytes,
/// before compression, and two CAN frames per leg per tick).
pub fn expected_sizes(cfg: &crate::config::RunConfig) -> Vec<(&'static str, u64)> {
    use columns::Cell;
    let legs = cfg.legs.len() as f64;
    let rows = f64::from(cfg.ticks()).div_euclid(f64::from(cfg.run.log_rate.max(1))) + 1.0;
    let all = || {
        columns::BODY
            .iter()
            .chain(columns::TAIL)
            .map(|c| (c.cell, 1.0))
            .chain(columns::LEG.iter().map(|c| (c.cell, legs)))
    };
    let text: f64 = all()
        .map(|(c, n)| {
            n * match c {
                Cell::F64 => 18.5,
                Cell::F32 => 7.6,
                Cell::Int => 3.4,
                Cell::Flag | Cell::Code => 2.0,
            }
        })
        .sum();
    // A message record (31 bytes) and its index entry (16); a field's tag.
    let record = 31.0 + 16.0;
    let fields: f64 = all()
        .map(|(c, n)| {
            n * match c {
                Cell::F64 => 10.0,
                Cell::F32 => 6.0,
                Cell::Int | Cell::Flag | Cell::Code => 3.0,
            }
        })
        .sum();
    let per_tick = fields + record * (1.0 + 2.0 * legs) + 2.0 * legs * (record + 22.0);
    let mut v = Vec::new();
    if cfg.run.log.csv {
        v.push(("ticks.csv", (text * rows) as u64));
    }
    if cfg.run.log.mcap {
        v.push(("run.mcap", (per_tick * rows) as u64));
    }
    v
}
