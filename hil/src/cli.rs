//! The command line: every command and its flags, and the flags shared by
//! the commands that build a run configuration. Each command's own flags
//! and work live in `cmd/<command>.rs`; adding a command is that file plus
//! one line in [`Command`] and one in [`dispatch`].

use crate::cmd;
use crate::cmd::args::{ConfigArgs, RunArgs};
use clap::{Parser, Subcommand};
use hil_engine::HilError;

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
    pub command: Command,
}

/// Runs the parsed command line.
pub fn dispatch(cli: Cli) -> Result<(), HilError> {
    match cli.command {
        Command::Run(a) => cmd::run::run(&a, true),
        Command::Plant(a) => cmd::run::run(&a, false),
        Command::Controller(a) => cmd::controller::run(&a),
        Command::Pade(a) => cmd::pade::run(&a),
        Command::Budget(a) => cmd::budget::run(&a),
        Command::Reproduce(a) => cmd::reproduce::run(&a),
        Command::Plot(a) => cmd::plot::run(&a),
        Command::Doctor => cmd::doctor::run(),
        Command::Columns(a) => cmd::columns::run(&a),
        Command::Dbc(a) => cmd::dbc::run(&a),
        Command::Bench(a) => cmd::bench::run(&a),
        Command::RtHost(a) => cmd::rt_host::run(&a),
        Command::Sweep(a) => cmd::sweep::run(&a),
        Command::Firmware(a) => cmd::firmware::run(&a),
        Command::Test(a) => cmd::test::run(&a),
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run plant and controllers together over a transport (the main job).
    Run(RunArgs),
    /// Run only the plant side, talking to controllers over --transport.
    Plant(RunArgs),
    /// Run only the leg controllers (host build of the firmware) over --transport.
    Controller(cmd::controller::Args),
    /// Print the [N/N] Pade coefficients of (1 - z^-1)^alpha as JSON.
    Pade(cmd::pade::Args),
    /// Print the CAN bus-load budget of the chosen layout.
    Budget(ConfigArgs),
    /// Run every experiment of the paper's Section V; write its figures and REPRODUCTION.md.
    Reproduce(cmd::reproduce::Args),
    /// Plot columns of a run folder's ticks.csv (PNG and SVG).
    Plot(cmd::plot::Args),
    /// Print the protocol's DBC (CAN database) for cantools, SavvyCAN, CANdb++.
    Dbc(cmd::dbc::Args),
    /// List the columns of ticks.csv: name, unit, type, meaning (or the schema as JSON).
    Columns(cmd::columns::Args),
    /// Say what this machine offers: CAN support, vcan interfaces, serial devices, emulators.
    Doctor,
    /// Measure plant, controller, lockstep and real-time speed on this machine; print a table (or --json).
    Bench(cmd::bench::Args),
    /// Prepare one CPU for real-time runs (kernel threads off it, the PTY's kernel workers on it) or undo it; shows the plan without --apply.
    RtHost(cmd::rt_host::Args),
    /// Run a parameter sweep (lockstep, all cores) into one CSV; `sweep merge` joins shards, `sweep plot` draws.
    Sweep(cmd::sweep::Args),
    /// The firmware's board images: `firmware boards` lists them, `firmware build --board NAME` builds one.
    Firmware(cmd::firmware::Args),
    /// Run scenario files (a run plus expectations; docs/SCENARIOS.md): a table, a summary line, --junit FILE; exit 0 only if every check passed.
    Test(cmd::test::Args),
}
