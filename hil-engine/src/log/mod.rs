//! Logs written as the run goes: `ticks.csv`, `bus.log` (candump -l) and
//! `summary.json`.

pub mod candump;
pub mod columns;
pub mod csv;
pub mod decimal;
pub mod summary;
