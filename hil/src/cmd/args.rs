//! The flags shared by the commands that build a run configuration, and
//! how they become one: `--config`, then `--set`, then the named flags.

use clap::Args;
use hil_engine::config::overrides::Override;
use hil_engine::config::{self, RunConfig};
use hil_engine::HilError;
use std::path::PathBuf;
use toml::Table;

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

impl ConfigArgs {
    /// The document from --config and --set, before named flags.
    pub fn document(&self) -> Result<Table, HilError> {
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
