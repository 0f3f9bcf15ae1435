//! Logs written as the run goes: `ticks.csv` (its [`columns`], written by a
//! hashing CSV writer with the [`decimal`] number text), `bus.log` (candump
//! -l) and the run statistics behind `summary.json`.

pub(crate) mod candump;
pub mod columns;
pub(crate) mod csv;
pub mod mcap;
pub mod rows;
pub mod decimal;
pub(crate) mod summary;
