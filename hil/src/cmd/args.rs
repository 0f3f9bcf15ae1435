//! The flags shared by the commands that build a run configuration, and
//! how they become one: `--config`, then `--set`, then the named flags.

use clap::Args;
use hil_engine::config::overrides::Override;
use hil_engine::config::{self, ConfigError, RunConfig};
use hil_engine::HilError;
use std::path::PathBuf;
use toml::Table;

/// A named flag's help, from the key it sets: its meaning, what is
/// allowed, the key and its default.
fn key_help(section: &str, key: &str) -> String {
    let k = config::keys::find(section, key).expect("a named flag sets a listed key");
    let default = match k.default.value() {
        toml::Value::String(s) => s,
        v => v.to_string(),
    };
    let unit = if k.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", k.unit)
    };
    format!(
        "{}{unit}: {} ({section}.{key}; default {default})",
        capitalise(k.meaning),
        k.kind.allowed()
    )
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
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
    #[arg(long, value_name = "KIND", help = key_help("run", "transport"))]
    pub transport: Option<String>,
    #[arg(long, value_name = "PROFILE", help = key_help("bus", "profile"))]
    pub profile: Option<String>,
    /// Speak this DBC's messages (bus.dbc; sets bus.profile = "dbc"; with --map; docs/DBC.md).
    #[arg(long, value_name = "FILE")]
    pub dbc: Option<PathBuf>,
    /// Which of the DBC's signals carry what (bus.dbc_map; docs/DBC.md).
    #[arg(long, value_name = "FILE")]
    pub map: Option<PathBuf>,
}

/// Flags of `hil run` and `hil plant`.
#[derive(Debug, Args, Clone, Default)]
pub struct RunArgs {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// Output folder for ticks.csv, bus.log, summary.json and plots.
    #[arg(short, long, value_name = "DIR", default_value = "hil-out")]
    pub out: PathBuf,
    #[arg(long, value_name = "MODE", help = key_help("run", "mode"))]
    pub mode: Option<String>,
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true, help = key_help("run", "duration_s"))]
    pub duration: Option<String>,
    #[arg(long, help = key_help("locomotion", "gait"))]
    pub gait: Option<String>,
    #[arg(long, allow_hyphen_values = true, help = key_help("locomotion", "duty_factor"))]
    pub beta: Option<String>,
    #[arg(long, help = key_help("locomotion", "trajectory"))]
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
    #[arg(long = "force-feedback", value_name = "on|off", help = key_help("controller", "force_feedback"))]
    pub force_feedback: Option<String>,
    /// Inject a fault, e.g. `--fault down_loss=0.05` or `--fault silence_leg=3`
    /// (the keys of the [faults] section; same as `--set faults.KEY=VALUE`).
    #[arg(long = "fault", value_name = "KEY=VALUE")]
    pub fault: Vec<String>,
    /// Faults are expected (a fault-injection run): a run that ends faulted
    /// exits 0; its status still says "faulted" (run.expect_faults).
    #[arg(long = "expect-faults")]
    pub expect_faults: bool,
    #[arg(long = "connect-timeout", value_name = "SECONDS", help = key_help("run", "connect_timeout_s"))]
    pub connect_timeout: Option<String>,
    #[arg(long, value_name = "csv|mcap|csv,mcap|none", help = key_help("run", "log"))]
    pub log: Option<String>,
    #[arg(long = "log-rate", value_name = "N", help = key_help("run", "log_rate"))]
    pub log_rate: Option<String>,
    /// Write into --out even when it is not empty and not a run folder.
    #[arg(long)]
    pub force: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print only this number from the summary on stdout (e.g. tracking.foot_rms_m),
    /// for an optimiser; the rest goes to stderr, no plots. A run that does not
    /// complete prints nothing and exits non-zero (see --objective-penalty).
    #[arg(long, value_name = "KEY")]
    pub objective: Option<String>,
    /// With --objective: for a run that does not complete (faulted, failed,
    /// stopped) or whose value is not finite, print X and exit 0.
    #[arg(
        long = "objective-penalty",
        value_name = "X",
        allow_hyphen_values = true,
        requires = "objective"
    )]
    pub objective_penalty: Option<String>,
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
        if let Some(d) = &self.dbc {
            let d = d.display().to_string();
            set(&mut doc, "bus", "dbc", &format!("{d:?}"), "--dbc")?;
            set(&mut doc, "bus", "profile", "\"dbc\"", "--dbc")?;
        }
        if let Some(m) = &self.map {
            let m = m.display().to_string();
            set(&mut doc, "bus", "dbc_map", &format!("{m:?}"), "--map")?;
        }
        if let Some(p) = &self.profile {
            set(&mut doc, "bus", "profile", &format!("{p:?}"), "--profile")?;
        }
        Ok(doc)
    }

    /// Builds a validated run configuration.
    pub fn build(&self) -> Result<RunConfig, HilError> {
        let given = [
            (self.transport.is_some(), "--transport", "run.transport"),
            (self.profile.is_some(), "--profile", "bus.profile"),
            (self.dbc.is_some(), "--dbc", "bus.dbc"),
            (self.map.is_some(), "--map", "bus.dbc_map"),
        ];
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
const NAMED: [(&str, &str, &str); 13] = [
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
    ("--connect-timeout", "run", "connect_timeout_s"),
    ("--log", "run", "log"),
    ("--log-rate", "run", "log_rate"),
];

impl RunArgs {
    fn named(&self) -> [&Option<String>; 13] {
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
            &self.connect_timeout,
            &self.log,
            &self.log_rate,
        ]
    }

    /// Builds the run configuration: --config, then --set, then named flags.
    pub fn build(&self) -> Result<RunConfig, HilError> {
        let given: Vec<(bool, &str, String)> = NAMED
            .iter()
            .zip(self.named())
            .map(|((flag, section, key), v)| (v.is_some(), *flag, format!("{section}.{key}")))
            .collect();
        let mut given: Vec<(bool, &str, &str)> =
            given.iter().map(|(g, f, k)| (*g, *f, k.as_str())).collect();
        given.push((self.common.profile.is_some(), "--profile", "bus.profile"));
        given.push((self.common.dbc.is_some(), "--dbc", "bus.dbc"));
        given.push((self.common.map.is_some(), "--map", "bus.dbc_map"));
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
        if self.expect_faults {
            set(&mut doc, "run", "expect_faults", "true", "--expect-faults")?;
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
