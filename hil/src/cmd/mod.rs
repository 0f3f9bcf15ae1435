//! One module per command: its flags (`Args`) and its work (`run`). Adding
//! a command is its file plus three lines here: the `mod` line, the
//! variant of [`Command`] and its arm in [`dispatch`].

pub mod args;
pub mod bench;
pub mod budget;
pub mod columns;
pub mod config;
pub mod controller;
pub mod dbc;
pub mod doctor;
pub mod eds;
pub mod firmware;
pub mod fmu;
pub mod objective;
pub mod pade;
pub mod plan;
pub mod plot;
pub mod reproduce;
pub mod rt_host;
pub mod run;
pub mod sweep;
pub mod test;

use args::{ConfigArgs, RunArgs};
use clap::Subcommand;
use hil_engine::HilError;

/// Runs the parsed command line.
pub fn dispatch(command: Command) -> Result<(), HilError> {
    match command {
        Command::Run(a) => run::run(&a, true),
        Command::Plant(a) => run::run(&a, false),
        Command::Controller(a) => controller::run(&a),
        Command::Pade(a) => pade::run(&a),
        Command::Budget(a) => budget::run(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Doctor => doctor::run(),
        Command::Columns(a) => columns::run(&a),
        Command::Config(a) => config::run(&a),
        Command::Dbc(a) => dbc::run(&a),
        Command::Eds => eds::run(),
        Command::Bench(a) => bench::run(&a),
        Command::RtHost(a) => rt_host::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Firmware(a) => firmware::run(&a),
        Command::Fmu(a) => fmu::run(&a),
        Command::Test(a) => test::run(&a),
        Command::Plan(a) => plan::run(&a),
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run plant and controllers together over a transport (the main job).
    Run(RunArgs),
    /// Run only the plant side, talking to controllers over --transport.
    #[command(mut_arg("transport", |a| a.help(
        "The bus to the controllers (or, with --profile mit, your master): pty, qemu, serial:PATH or can:IFACE[,IFACE...] (run.transport; required here: the default, inproc, is `hil run`'s)"
    )))]
    Plant(RunArgs),
    /// Run only the leg controllers (host build of the firmware) over --transport.
    Controller(controller::Args),
    /// Print the [N/N] Pade coefficients of (1 - z^-1)^alpha as JSON.
    Pade(pade::Args),
    /// Print the CAN bus-load budget of the chosen layout.
    Budget(ConfigArgs),
    /// Run every experiment of the paper's Section V; write its figures and REPRODUCTION.md.
    Reproduce(reproduce::Args),
    /// Plot columns of a run folder's ticks.csv (PNG and SVG).
    Plot(plot::Args),
    /// Print the protocol's DBC (CAN database) for cantools, SavvyCAN, CANdb++.
    Dbc(dbc::Args),
    /// Print the EDS (CiA 306) of the simulated CiA 402 joint drive, for CANopen masters.
    Eds,
    /// List the columns of ticks.csv: name, unit, type, meaning (or the schema as JSON).
    Columns(columns::Args),
    /// Show the configuration: every key with its value, unit, range and meaning (`config show [--defaults]`).
    Config(config::Args),
    /// Say what this machine offers: CAN support, vcan interfaces, serial devices, emulators.
    Doctor,
    /// Measure plant, controller, lockstep and real-time speed on this machine; print a table (or --json).
    Bench(bench::Args),
    /// Prepare one CPU for real-time runs (kernel threads off it, the PTY's kernel workers on it) or undo it; shows the plan without --apply.
    RtHost(rt_host::Args),
    /// Run a parameter sweep (lockstep, all cores) into one CSV; `sweep merge` joins shards, `sweep plot` draws.
    Sweep(sweep::Args),
    /// The firmware's board images: `firmware boards` lists them, `firmware build --board NAME` builds one.
    Firmware(firmware::Args),
    /// Write the plant as an FMI co-simulation FMU (--fmi 2 or 3) for FMPy, OpenModelica, Simulink (docs/FMU.md).
    Fmu(fmu::Args),
    /// Run scenario files (a run plus expectations; docs/SCENARIOS.md): a table, a summary line, --junit FILE; exit 0 only if every check passed.
    Test(test::Args),
    /// Write every leg's joint references at every tick (CSV) for a controller of your own (docs/ACTUATORS.md).
    Plan(plan::Args),
}

/// Refuses an output folder before any work (exit status 2), making
/// nothing: a file, a folder that cannot be written, or a path below a
/// file. `flag` names it in the message.
pub fn out_folder(flag: &str, dir: &std::path::Path) -> Result<(), HilError> {
    let shown = dir.display();
    if dir.is_dir() {
        let probe = dir.join(".hil-write-test");
        std::fs::write(&probe, b"")
            .map_err(|e| HilError::BadInput(format!("{flag} {shown}: cannot be written: {e}")))?;
        let _ = std::fs::remove_file(&probe);
        return Ok(());
    }
    if dir.exists() {
        return Err(HilError::BadInput(format!(
            "{flag} {shown}: is a file, not a folder"
        )));
    }
    // To be made by the work: no file may stand where a folder must.
    if let Some(file) = dir
        .ancestors()
        .skip(1)
        .find(|a| a.exists())
        .filter(|a| !a.is_dir())
    {
        return Err(HilError::BadInput(format!(
            "{flag} {shown}: cannot be created: {} is a file",
            file.display()
        )));
    }
    Ok(())
}

/// Refuses an output file before any work (exit status 2), leaving
/// nothing behind: a folder, a file that cannot be written, or a path
/// below a file.
pub fn out_file(flag: &str, path: &std::path::Path) -> Result<(), HilError> {
    let shown = path.display();
    if path.is_dir() {
        return Err(HilError::BadInput(format!(
            "{flag} {shown}: is a folder, not a file"
        )));
    }
    if let Some(file) = path
        .ancestors()
        .skip(1)
        .find(|a| a.exists())
        .filter(|a| !a.is_dir())
    {
        return Err(HilError::BadInput(format!(
            "{flag} {shown}: cannot be written: {} is a file",
            file.display()
        )));
    }
    let parent_exists = path
        .parent()
        .is_none_or(|p| p.as_os_str().is_empty() || p.is_dir());
    if parent_exists {
        let existed = path.exists();
        std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .map_err(|e| HilError::BadInput(format!("{flag} {shown}: cannot be written: {e}")))?;
        if !existed {
            let _ = std::fs::remove_file(path);
        }
    }
    Ok(())
}
