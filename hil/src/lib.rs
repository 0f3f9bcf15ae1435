//! The HIL host: runs the plant and the leg controllers over a transport,
//! in deterministic lockstep or in real time, and writes logs and reports.
//!
//! The binary `hil` is a thin layer over this library (see [`cli`]).

#![recursion_limit = "256"]

/// `println!` for what a command reports: a closed stdout (`hil run | head
/// -1`) is not an error, and must not turn a finished run into a panic.
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

pub mod affinity;
pub mod bench;
pub mod cli;
pub mod commands;
pub mod config;
pub mod doctor;
pub mod error;
pub mod faults;
pub mod firmware_cmd;
pub mod host;
pub mod lockstep;
pub mod log;
pub mod overrides;
pub mod plant_node;
pub mod plot;
pub mod preflight;
pub mod procfs;
pub mod realtime;
pub mod record;
pub mod reproduce;
pub mod rt;
pub mod rt_host;
pub mod run;
pub mod section;
pub mod serve;
pub mod sweep;
pub mod ticks;
pub mod transport;
pub mod viewer;
pub mod views;

pub use error::HilError;
