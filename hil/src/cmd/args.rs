//! The flags shared by the commands that build a run configuration, and
//! how they become one: `--config`, then `--set`, then the named flags.

use clap::Args;
use hil_engine::config::overrides::Override;
use hil_engine::config::{self, ConfigError, RunConfig};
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
    pub fn document(&self) -> Result<Table, ConfigError> {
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
            set(
                &mut doc,
                "run",
                "transport",
                &format!("{t:?}"),
                "--transport",
            )?;
        }
        Ok(doc)
    }

    /// Builds a validated run configuration.
    pub fn build(&self) -> Result<RunConfig, HilError> {
        let given = [(self.transport.is_some(), "--transport", "run.transport")];
        let doc = self.document().map_err(|e| name_flag(e, &given))?;
        config::build(doc).map_err(|e| name_flag(e, &given))
    }
}

fn set(
    doc: &mut Table,
    section: &str,
    key: &str,
    raw: &str,
    flag: &str,
) -> Result<(), ConfigError> {
    Override::parse(&format!("{section}.{key}={raw}"), flag)?.apply(doc)
}

/// The named flags of `hil run` and `hil plant`: the flag and the key it sets.
const NAMED: [(&str, &str, &str); 10] = [
    ("--mode", "run", "mode"),
    ("--duration", "run", "duration_s"),
    ("--gait", "locomotion", "gait"),
    ("--beta", "locomotion", "duty_factor"),
    ("--trajectory", "locomotion", "trajectory"),
    ("--joint", "plant", "joint_level"),
    ("--ground", "plant", "ground_model"),
    ("--soil", "plant", "soil"),
    ("--force-feedback", "controller", "force_feedback"),
    ("--transport", "run", "transport"),
];

impl RunArgs {
    fn named(&self) -> [&Option<String>; 10] {
        [
            &self.mode,
            &self.duration,
            &self.gait,
            &self.beta,
            &self.trajectory,
            &self.joint,
            &self.ground,
            &self.soil,
            &self.force_feedback,
            &self.common.transport,
        ]
    }

    /// Builds the run configuration: --config, then --set, then named flags.
    pub fn build(&self) -> Result<RunConfig, HilError> {
        let given: Vec<(bool, &str, String)> = NAMED
            .iter()
            .zip(self.named())
            .map(|((flag, section, key), v)| (v.is_some(), *flag, format!("{section}.{key}")))
            .collect();
        let given: Vec<(bool, &str, &str)> =
            given.iter().map(|(g, f, k)| (*g, *f, k.as_str())).collect();
        let mut doc = self.common.document().map_err(|e| name_flag(e, &given))?;
        for f in &self.fault {
            Override::parse(&format!("faults.{f}"), "--fault")
                .map_err(|_| ConfigError::Override {
                    flag: "--fault".into(),
                    text: f.clone(),
                    reason:
                        "expected KEY=VALUE with a key of [faults], e.g. --fault down_loss=0.05"
                            .into(),
                })?
                .apply(&mut doc)?;
        }
        for ((flag, section, key), value) in NAMED.iter().zip(self.named()) {
            if let Some(v) = value {
                // Named flags take words and numbers; quote words so that
                // `--soil 1e3` is still a (bad) soil name, not a number.
                let is_number = v.parse::<f64>().is_ok();
                let raw = if is_number && !matches!(*key, "gait" | "soil" | "transport") {
                    v.clone()
                } else {
                    format!("{v:?}")
                };
                set(&mut doc, section, key, &raw, flag).map_err(|e| name_flag(e, &given))?;
            }
        }
        config::build(doc).map_err(|e| name_flag(e, &given))
    }
}

/// The one conversion of a configuration error for the command line: an
/// error about a key that a named flag set names the flag.
fn name_flag(e: ConfigError, given: &[(bool, &str, &str)]) -> HilError {
    if let Some(key) = e.key() {
        if let Some((_, flag, _)) = given.iter().find(|(g, _, k)| *g && *k == key) {
            return HilError::BadInput(format!("{flag} (config key {key}): {e}"));
        }
    }
    HilError::Config(e)
}
