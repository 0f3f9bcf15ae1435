//! The HIL engine: runs the plant and the leg controllers over a transport,
//! in deterministic lockstep or in real time, and writes the run's logs.
//!
//! It never prints and knows nothing of command lines: the `hil` binary
//! turns flags into a configuration ([`config::build`]), calls
//! [`run::run`] and prints the [`summary::Summary`] that comes back;
//! `hil-report` reads the run folders. The path of one tick through these
//! modules is in docs/ARCHITECTURE.md.
//!
//! Public: what a program embedding a run needs. Private: the loop's parts.

#![warn(missing_docs)]

pub mod boards;
pub mod bus;
pub mod config;
pub mod dbc;
pub mod doctor;
mod error;
pub mod faults;
mod host;
pub mod log;
pub mod os;
pub mod phases;
mod preflight;
mod record;
pub mod run;
pub mod rundir;
mod serve;
pub mod source;
mod spell;
pub mod summary;
pub mod transport;
pub mod values;
mod walk;

pub use error::HilError;
pub use host::{parse_legs, ControllerHost};
pub use serve::{serve_controllers, ServeEnd};
