//! Logs written as the run goes: `ticks.csv` (its [`columns`], written by a
//! hashing CSV writer with the shortest number text, [`push_float`]), `bus.log` (candump
//! -l), `plant.csv` (one leg at the plant rate, on request) and the run
//! statistics behind `summary.json`.

pub mod actuators;
pub mod candump;
pub mod columns;
pub mod csv;
pub mod mcap;
pub mod plant;
pub mod rows;
pub(crate) mod summary;

/// Appends the shortest text that reads back as `x` (zmij's layout: `3.0`,
/// `0.000015`, `2.5e-7`, `NaN`, `inf`): every float of the logs.
#[inline]
pub fn push_float<F: zmij::Float>(out: &mut String, x: F) {
    out.push_str(zmij::Buffer::new().format(x));
}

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

/// The log formats of the rows (`run.log`'s words), in the order a run
/// opens them: adding a format is its file and a line here.
pub const FORMATS: &[rows::LogFormat] = &[csv::FORMAT, mcap::FORMAT];

/// The format `run.log` names `name`.
pub fn format(name: &str) -> Option<&'static rows::LogFormat> {
    FORMATS.iter().find(|f| f.name == name)
}

/// The expected size of each log of `formats` for `rows` rows of `legs`
/// legs: (file, bytes), estimated before the run.
pub fn expected_sizes(
    formats: &[rows::LogFormat],
    rows: f64,
    legs: usize,
) -> Vec<(&'static str, u64)> {
    formats
        .iter()
        .map(|f| (f.file, (f.expected_bytes)(rows, legs)))
        .collect()
}
