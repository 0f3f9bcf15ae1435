//! The HIL host: runs the plant and the leg controllers over a transport,
//! in deterministic lockstep or in real time, and writes logs and reports.
//!
//! The binary `hil` is a thin layer over this library (see [`cli`]).

#![recursion_limit = "256"]

pub mod cli;
pub mod commands;
pub mod config;
pub mod error;
pub mod host;
pub mod lockstep;
pub mod log;
pub mod overrides;
pub mod plant_node;
pub mod preflight;
pub mod record;
pub mod run;
pub mod section;
pub mod serve;
pub mod transport;

pub use error::HilError;
