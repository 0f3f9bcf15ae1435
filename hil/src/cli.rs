//! Command-line interface: a thin layer that turns flags into a
//! [`RunConfig`](crate::config::RunConfig) and calls the library.

use crate::config::{self, RunConfig};
use crate::error::HilError;
use crate::overrides::Override;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use toml::Table;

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

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run plant and controllers together over a transport (the main job).
    Run(RunArgs),
    /// Run only the plant side, talking to controllers over --transport.
    Plant(RunArgs),
    /// Run only the leg controllers (host build of the firmware) over --transport.
    Controller(ControllerArgs),
    /// Print the [N/N] Pade coefficients of (1 - z^-1)^alpha as JSON.
    Pade(PadeArgs),
    /// Print the CAN bus-load budget of the chosen layout.
    Budget(ConfigArgs),
    /// Run every experiment of the paper's Section V; write its figures and REPRODUCTION.md.
    Reproduce(ReproduceArgs),
    /// Plot columns of a run folder's ticks.csv (PNG and SVG).
    Plot(PlotArgs),
    /// Say what this machine offers: CAN support, vcan interfaces, serial devices, emulators.
    Doctor,
    /// Measure plant, controller, lockstep and real-time speed on this machine; print a table (or --json).
    Bench(crate::bench::BenchArgs),
    /// Prepare one CPU for real-time runs (kernel threads off it, the PTY's kernel workers on it) or undo it; shows the plan without --apply.
    RtHost(crate::rt_host::RtHostArgs),
    /// Run a parameter sweep (lockstep, all cores) into one CSV; `sweep merge` joins shards, `sweep plot` draws.
    Sweep(crate::sweep::SweepArgs),
    /// The firmware's board images: `firmware boards` lists them, `firmware build --board NAME` builds one.
    Firmware(crate::firmware_cmd::FirmwareArgs),
}

/// Flags shared by every command that builds a configuration.
#[derive(Debug, Args, Clone, Default)]
pub struct ConfigArgs {
    /// A TOML config file (sections and keys as in reference/paper-tables.toml, plus [plant] and [run]).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one config key; repeatable; applied after --config and before the named flags.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
    /// Transport: inproc | pty | qemu | serial:PATH | can:IFACE.
    #[arg(long, value_name = "KIND")]
    pub transport: Option<String>,
}

/// Flags of `hil run` and `hil plant`.
#[derive(Debug, Args, Clone, Default)]
pub struct RunArgs {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// Output folder for ticks.csv, bus.log, summary.json and plots.
    #[arg(long, value_name = "DIR", default_value = "hil-out")]
    pub out: PathBuf,
    /// lockstep (deterministic) or realtime (paced by the wall clock at 2 kHz).
    #[arg(long, value_name = "MODE")]
    pub mode: Option<String>,
    /// Simulated duration in seconds (run.duration_s).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Gait: wg | ephc | epfc | bw | bephc | bepfc (locomotion.gait).
    #[arg(long)]
    pub gait: Option<String>,
    /// Duty factor beta in (0, 1) (locomotion.duty_factor).
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<String>,
    /// Foot transfer trajectory: cycloid (eq. 1a) | sine (eq. 1b).
    #[arg(long)]
    pub trajectory: Option<String>,
    /// Joint model: ideal | flexible | backlash (plant.joint_level).
    #[arg(long)]
    pub joint: Option<String>,
    /// Ground model: linear (eq. 11) | nonlinear (eq. 12) (plant.ground_model).
    #[arg(long)]
    pub ground: Option<String>,
    /// Soil preset of Table II, e.g. compact-clay, sand, peat (plant.soil).
    #[arg(long)]
    pub soil: Option<String>,
    /// Force feedback cascade: on | off (controller.force_feedback).
    #[arg(long = "force-feedback", value_name = "on|off")]
    pub force_feedback: Option<String>,
    /// Inject a fault, e.g. `--fault down_loss=0.05` or `--fault silence_leg=3`
    /// (the keys of the [faults] section; same as `--set faults.KEY=VALUE`).
    #[arg(long = "fault", value_name = "KEY=VALUE")]
    pub fault: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Flags of `hil controller`.
#[derive(Debug, Args, Clone)]
pub struct ControllerArgs {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// Which legs this process serves, e.g. 1-6 or 1,3,5.
    #[arg(long, default_value = "1-6")]
    pub legs: String,
}

/// Flags of `hil reproduce`.
#[derive(Debug, Args, Clone)]
pub struct ReproduceArgs {
    /// Output folder for REPRODUCTION.md, the figures and runs/.
    #[arg(long, value_name = "DIR", default_value = "hil-reproduce")]
    pub out: PathBuf,
    /// Experiments run in parallel (default: the machine's cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

/// Flags of `hil plot`.
#[derive(Debug, Args, Clone)]
pub struct PlotArgs {
    /// A run folder (or its ticks.csv); a truncated last line is ignored.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// A ticks.csv column to plot, one panel each; repeatable (e.g. leg1_fy).
    #[arg(long = "signal", value_name = "NAME", required = true)]
    pub signals: Vec<String>,
    /// Output file, .png or .svg (default: DIR/plots/NAME+NAME.png and .svg).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Start of the time window [s].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// End of the time window [s].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub to: Option<f64>,
}

/// Flags of `hil pade`.
#[derive(Debug, Args, Clone)]
pub struct PadeArgs {
    /// Fractional order alpha in (0, 1).
    #[arg(long)]
    pub alpha: f64,
    /// Approximant order N (numerator and denominator degree), 1..=8.
    #[arg(long, default_value_t = 4)]
    pub order: usize,
}

impl ConfigArgs {
    /// The document from --config and --set, before named flags.
    fn document(&self) -> Result<Table, HilError> {
        let mut doc = match &self.config {
            Some(p) => config::load_file(p)?,
            None => Table::new(),
        };
        let sets = self
            .set
            .iter()
            .map(|s| Override::parse(s, "--set"))
            .collect::<Result<Vec<_>, _>>()?;
        config::apply_overrides(&mut doc, &sets)?;
        if let Some(t) = &self.transport {
            set(&mut doc, "run", "transport", t, "--transport")?;
        }
        Ok(doc)
    }

    /// Builds a validated run configuration.
    pub fn build(&self) -> Result<RunConfig, HilError> {
        config::build(self.document()?)
    }
}

fn set(doc: &mut Table, section: &str, key: &str, raw: &str, flag: &str) -> Result<(), HilError> {
    let o = Override::parse(&format!("{section}.{key}={raw}"), flag)?;
    o.apply(doc)
}

impl RunArgs {
    /// Builds the run configuration: --config, then --set, then named flags.
    pub fn build(&self) -> Result<RunConfig, HilError> {
        let mut doc = self.common.document()?;
        let named: [(&Option<String>, &str, &str, &str); 9] = [
            (&self.mode, "run", "mode", "--mode"),
            (&self.duration, "run", "duration_s", "--duration"),
            (&self.gait, "locomotion", "gait", "--gait"),
            (&self.beta, "locomotion", "duty_factor", "--beta"),
            (&self.trajectory, "locomotion", "trajectory", "--trajectory"),
            (&self.joint, "plant", "joint_level", "--joint"),
            (&self.ground, "plant", "ground_model", "--ground"),
            (&self.soil, "plant", "soil", "--soil"),
            (
                &self.force_feedback,
                "controller",
                "force_feedback",
                "--force-feedback",
            ),
        ];
        for f in &self.fault {
            Override::parse(&format!("faults.{f}"), "--fault")
                .map_err(|_| {
                    HilError::BadInput(format!(
                        "--fault {f:?}: expected KEY=VALUE, e.g. --fault down_loss=0.05"
                    ))
                })?
                .apply(&mut doc)?;
        }
        for (value, section, key, flag) in named {
            if let Some(v) = value {
                // Named flags take words and numbers; quote words so that
                // `--soil 1e3` is still a (bad) soil name, not a number.
                let is_number = v.parse::<f64>().is_ok();
                let raw = if is_number && key != "gait" && key != "soil" {
                    v.clone()
                } else {
                    format!("{v:?}")
                };
                set(&mut doc, section, key, &raw, flag).map_err(|e| match e {
                    HilError::BadInput(m) => HilError::BadInput(format!("{flag}: {m}")),
                    other => other,
                })?;
            }
        }
        config::build(doc).map_err(|e| name_flag(e, self))
    }
}

/// Points an error about a config key at the named flag that set it.
fn name_flag(e: HilError, args: &RunArgs) -> HilError {
    let HilError::BadInput(m) = e else { return e };
    let pairs = [
        (&args.mode, "run.mode", "--mode"),
        (&args.duration, "run.duration_s", "--duration"),
        (&args.gait, "locomotion.gait", "--gait"),
        (&args.beta, "locomotion.duty_factor", "--beta"),
        (&args.trajectory, "locomotion.trajectory", "--trajectory"),
        (&args.joint, "plant.joint_level", "--joint"),
        (&args.ground, "plant.ground_model", "--ground"),
        (&args.soil, "plant.soil", "--soil"),
        (
            &args.force_feedback,
            "controller.force_feedback",
            "--force-feedback",
        ),
        (&args.common.transport, "run.transport", "--transport"),
    ];
    for (v, key, flag) in pairs {
        if v.is_some() && m.contains(key) {
            return HilError::BadInput(format!("{flag} (config key {key}): {m}"));
        }
    }
    HilError::BadInput(m)
}
