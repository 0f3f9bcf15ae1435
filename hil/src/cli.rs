//! The command line's top: the program's help. The commands are in
//! [`crate::cmd`].

use crate::cmd;
use clap::Parser;

/// Hardware-in-the-loop runs of legged-robot joint controllers.
///
/// `hil run` with no arguments walks the paper's default experiment (hexapod,
/// wave gait, duty factor 0.5, cycloid feet, non-linear compact-clay ground,
/// joints with friction, flexibility and backlash, fractional-order control
/// with force feedback, 3 s) in deterministic lockstep, in-process, and writes
/// ticks.csv, bus.log, summary.json and plots to ./hil-out.
///
/// Every number of the paper's Tables I-IV is a config key of the same name
/// as in reference/paper-tables.toml: change one with
/// `--set SECTION.KEY=VALUE`, e.g. `--set joint.torque_max_nm=150`.
#[derive(Debug, Parser)]
#[command(name = "hil", version, about, long_about, verbatim_doc_comment)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: cmd::Command,
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<(), hil_engine::HilError> {
    cmd::dispatch(cli.command)
}
