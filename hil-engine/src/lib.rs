//! The HIL engine: runs the plant and the leg controllers over a transport,
//! in deterministic lockstep or in real time, and writes the run's logs.
//!
//! It never prints and knows nothing of command lines: the `hil` binary
//! turns flags into a configuration, calls [`run::run`] and prints what
//! comes back; `hil-report` reads the run folders.

pub mod boards;
pub mod config;
pub mod doctor;
pub mod error;
pub mod faults;
pub mod host;
pub mod lockstep;
pub mod log;
pub mod os;
pub mod plant_node;
pub mod preflight;
pub mod realtime;
pub mod record;
pub mod run;
pub mod serve;
pub mod summary;
pub mod transport;

pub use error::HilError;
