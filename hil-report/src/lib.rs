//! Reports over HIL runs: reading run folders back (`ticks.csv`,
//! `summary.json`), plots, the viewer, the reproduction of the paper's
//! Section V, parameter sweeps and the benchmarks. Built on `hil-engine`.

#![warn(missing_docs)]

pub mod bench;
pub mod plan;
pub mod plot;
pub mod reproduce;
pub mod scenario;
pub mod sweep;
pub mod ticks;
pub mod viewer;
pub mod views;
