//! The experiments of Section V (and the force-feedback comparison), as
//! configurations, run through the real lockstep path ([`hil_engine::run::run`])
//! in parallel threads, each into its own folder.

use crate::ticks::Ticks;
use controller::config::Trajectory;
use hil_engine::config::{self, RunConfig};
use hil_engine::log::columns::LegCol;
use hil_engine::run::{self, RunOptions};
use hil_engine::summary::Summary;
use hil_engine::HilError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use toml::{Table, Value};

/// Simulated time of each paper experiment [s] (two gait cycles of T = 1 s).
pub const PAPER_DURATION_S: f64 = 2.0;
/// Simulated time of each force-feedback run [s] (the default walk's length).
pub const FF_DURATION_S: f64 = 3.0;
/// The weaker actuator of the force-feedback comparison, tau_max [N m] (eq. 7).
pub const FF_TORQUE_MAX_NM: f64 = 150.0;
/// Soils of Table II in the force-feedback comparison: all seven.
pub const FF_SOILS: [&str; 7] = [
    "concrete",
    "wood",
    "gravel",
    "sand",
    "compact-clay",
    "loose-clay",
    "peat",
];

/// The stiff soils' plant rate [Hz] and Sensor force resolution [N per
/// count]: their contact runs implicit (set, not left to `auto`, so that the
/// twins at twice the rate use it too) at 100 kHz, where the weight is
/// carried within 1 %. Concrete's landings without force feedback pass the
/// 2 N field's +-32,766 N (35,287 N); both soils and both runs of a soil use
/// 4 N, the same sensor either way.
pub const FF_STIFF: [(&str, f64, i64); 2] = [("concrete", 100_000.0, 4), ("wood", 100_000.0, 4)];

/// Folder-name suffix of an experiment run again at twice the plant rate.
pub const DOUBLED_SUFFIX: &str = "-2x";

/// `e` with the plant at twice its rate (the paper's 20 kHz: 40 kHz), the
/// rest unchanged: the convergence twin of each run.
pub fn doubled(e: &Experiment) -> Experiment {
    let rate = e
        .config()
        .map(|c| c.model.plant.rate_hz)
        .unwrap_or(plant::Model::paper_default().plant.rate_hz);
    at_rate(e, 2.0 * rate, DOUBLED_SUFFIX, " (twice its rate)")
}

/// `e` with the plant at `rate_hz`, named with `suffix`; `note` follows the
/// rate in its description.
pub fn at_rate(e: &Experiment, rate_hz: f64, suffix: &str, note: &str) -> Experiment {
    let mut set = e.set.clone();
    set.retain(|(sec, key, _)| !(*sec == "plant" && *key == "rate_hz"));
    set.push(("plant", "rate_hz", Value::Float(rate_hz)));
    Experiment {
        name: format!("{}{suffix}", e.name),
        what: format!("{}; plant at {:.0} kHz{note}", e.what, rate_hz / 1000.0),
        set,
    }
}

/// One configuration to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Folder name under `runs/`.
    pub name: String,
    /// One line on what it is.
    pub what: String,
    /// `(section, key, value)` set on top of the paper's defaults.
    pub set: Vec<(&'static str, &'static str, Value)>,
}

fn s(v: &str) -> Value {
    Value::String(v.to_string())
}

pub(crate) fn paper(
    name: &str,
    what: &str,
    extra: &[(&'static str, &'static str, Value)],
) -> Experiment {
    let mut set = vec![
        ("run", "duration_s", Value::Float(PAPER_DURATION_S)),
        ("locomotion", "gait", s("wg")),
        ("locomotion", "duty_factor", Value::Float(0.5)),
        ("locomotion", "trajectory", s(Trajectory::Cycloid.name())),
        // The paper's clock: its text's event times fit leg 1 touching down
        // at t = 0 (docs/MODEL.md section 3.5).
        ("locomotion", "time_origin", s("touchdown")),
        ("plant", "joint_level", s("ideal")),
        ("plant", "ground_model", s("nonlinear")),
    ];
    for e in extra {
        set.retain(|(sec, key, _)| !(*sec == e.0 && *key == e.1));
        set.push(e.clone());
    }
    Experiment {
        name: name.into(),
        what: what.into(),
        set,
    }
}

/// Section V's runs: WG 0.5 and EPFC 0.35 (ideal joints, non-linear ground),
/// the sinusoid in both readings, the linear ground, and the flexible and
/// backlash joints; all on the paper's clock (leg 1 touches down at t = 0).
pub fn paper_experiments() -> Vec<Experiment> {
    vec![
        paper("wg-ideal", "WG, beta 0.5, cycloid, ideal joints, non-linear ground (Table I)", &[]),
        paper(
            "epfc-ideal",
            "EPFC, beta 0.35, cycloid, ideal joints, non-linear ground",
            &[
                ("locomotion", "gait", s("epfc")),
                ("locomotion", "duty_factor", Value::Float(0.35)),
            ],
        ),
        paper(
            "wg-sine-printed-ideal",
            "WG, beta 0.5, sinusoid (1b) as printed, mapped onto the transfer (horizontal at contact, 1 m/s), ideal joints, non-linear ground",
            &[("locomotion", "trajectory", s(Trajectory::SinePrinted.name()))],
        ),
        paper(
            "wg-sine-ideal",
            "WG, beta 0.5, sinusoid (1b) y with the cycloid's x (reading A), ideal joints, non-linear ground",
            &[("locomotion", "trajectory", s(Trajectory::Sine.name()))],
        ),
        paper(
            "wg-linear-ideal",
            "WG, beta 0.5, cycloid, ideal joints, linear ground (11), compact clay of Table II",
            &[
                ("plant", "ground_model", s("linear")),
                ("plant", "soil", s("compact-clay")),
            ],
        ),
        paper(
            "wg-flexible",
            "WG, beta 0.5, cycloid, joints with friction and flexibility (8), non-linear ground",
            &[
                ("plant", "joint_level", s("flexible")),
                ("run", "plant_log", Value::Integer(1)),
            ],
        ),
        paper(
            "wg-backlash",
            "WG, beta 0.5, cycloid, joints with friction, flexibility and backlash (9), non-linear ground",
            &[
                ("plant", "joint_level", s("backlash")),
                ("run", "plant_log", Value::Integer(1)),
            ],
        ),
    ]
}

/// Duty factors of the transfer-time study (WG; beta 0.5 is `wg-ideal`).
pub const TT_BETAS: [f64; 4] = [0.35, 0.5, 0.65, 0.8];

/// Name of the run of `gait` at duty factor `beta` in the gait study
/// (`wg-ideal` for WG at 0.5, the paper's own run).
pub fn gait_name(gait: &str, beta: f64) -> String {
    if gait == "wg" && beta == 0.5 {
        "wg-ideal".into()
    } else {
        format!("gait-{gait}-b{:03.0}", beta * 100.0)
    }
}

/// The experiments the paper implies beyond its figures: WG at every duty
/// factor of [`TT_BETAS`] (in-air inertial torque against t_T) and every
/// other gait at beta 0.5 (the fewest feet on the ground), otherwise as
/// `wg-ideal`.
pub fn gait_experiments() -> Vec<Experiment> {
    let mut out = Vec::new();
    for beta in TT_BETAS.into_iter().filter(|b| *b != 0.5) {
        out.push(paper(
            &gait_name("wg", beta),
            &format!(
                "WG, beta {beta}, cycloid, ideal joints, non-linear ground (transfer-time study)"
            ),
            &[("locomotion", "duty_factor", Value::Float(beta))],
        ));
    }
    let others = controller::config::Gait::ALL
        .into_iter()
        .filter(|g| *g != controller::config::Gait::Wg);
    for gait in others.map(controller::config::Gait::name) {
        out.push(paper(
            &gait_name(gait, 0.5),
            &format!(
                "{}, beta 0.5, cycloid, ideal joints, non-linear ground (support study)",
                gait.to_uppercase()
            ),
            &[("locomotion", "gait", s(gait))],
        ));
    }
    out
}

/// Name of the force-feedback run for a soil, with (`on`) or without.
pub fn ff_name(soil: &str, on: bool) -> String {
    format!("ff-{soil}-{}", if on { "on" } else { "off" })
}

/// The cascade with and without force feedback, weak actuator, per soil
/// (default walk otherwise: WG 0.5, backlash joints, non-linear ground).
/// The force-feedback gains K_c2 the selection walks try.
pub const KC2_CANDIDATES: [f64; 5] = [0.25, 0.5, 0.75, 1.0, 1.5];

/// Name of the selection walk with gain `k_c2`.
pub fn kc2_name(k_c2: f64) -> String {
    format!("kc2-select-{k_c2}")
}

/// The walks K_c2 is chosen on: not the judged ones (the default WG 0.5
/// walk on the seven soils) but EPFC at beta 0.35 on compact clay, with the same weaker actuator and force feedback on, one
/// per candidate of [`KC2_CANDIDATES`].
pub fn kc2_selection() -> Vec<Experiment> {
    KC2_CANDIDATES
        .iter()
        .map(|k| Experiment {
            name: kc2_name(*k),
            what: format!(
                "K_c2 selection: EPFC, beta 0.35, compact-clay, tau_max = {FF_TORQUE_MAX_NM} N m, force feedback on, K_c2 = {k}"
            ),
            set: vec![
                ("run", "duration_s", Value::Float(FF_DURATION_S)),
                ("joint", "torque_max_nm", Value::Float(FF_TORQUE_MAX_NM)),
                ("plant", "soil", s("compact-clay")),
                ("locomotion", "gait", s("epfc")),
                ("locomotion", "duty_factor", Value::Float(0.35)),
                ("controller", "force_feedback", Value::Boolean(true)),
                ("controller", "k_c2", Value::Float(*k)),
            ],
        })
        .collect()
}

/// The judged force-feedback walks, with feedback gain `k_c2` (chosen on
/// the selection walks) where feedback is on.
pub fn ff_experiments(k_c2: f64) -> Vec<Experiment> {
    let mut out = Vec::new();
    for soil in FF_SOILS {
        for on in [true, false] {
            out.push(Experiment {
                name: ff_name(soil, on),
                what: format!(
                    "default walk on {soil}, tau_max = {FF_TORQUE_MAX_NM} N m, force feedback {}",
                    if on {
                        format!("on (K_c2 = {k_c2})")
                    } else {
                        "off".to_string()
                    }
                ),
                set: {
                    let mut set = vec![
                        ("run", "duration_s", Value::Float(FF_DURATION_S)),
                        ("joint", "torque_max_nm", Value::Float(FF_TORQUE_MAX_NM)),
                        ("plant", "soil", s(soil)),
                        ("controller", "force_feedback", Value::Boolean(on)),
                        ("controller", "k_c2", Value::Float(k_c2)),
                    ];
                    if let Some((_, rate, lsb)) = FF_STIFF.iter().find(|f| f.0 == soil) {
                        set.push(("plant", "rate_hz", Value::Float(*rate)));
                        set.push(("plant", "contact_solver", s("implicit")));
                        set.push(("controller", "force_lsb_n", Value::Integer(*lsb)));
                    }
                    set
                },
            });
        }
    }
    out
}

impl Experiment {
    /// The validated configuration.
    pub fn config(&self) -> Result<RunConfig, HilError> {
        let mut doc = Table::new();
        for (sec, key, v) in &self.set {
            let t = doc
                .entry(sec.to_string())
                .or_insert_with(|| Value::Table(Table::new()));
            if let Value::Table(t) = t {
                t.insert(key.to_string(), v.clone());
            }
        }
        config::build(doc).map_err(|e| HilError::BadInput(format!("experiment {}: {e}", self.name)))
    }
}

/// A finished experiment: its configuration, log and summary.
#[derive(Debug)]
pub struct Done {
    /// The experiment.
    pub exp: Experiment,
    /// Its configuration.
    pub cfg: RunConfig,
    /// Its folder.
    pub dir: PathBuf,
    /// ticks.csv read back.
    pub ticks: Ticks,
    /// summary.json.
    pub summary: Summary,
    /// Why it stopped early, if it did (its logs are kept and used).
    pub failure: Option<String>,
}

impl Done {
    /// Per logged row: foot 1 is in the air (neither planned in support nor
    /// in contact).
    pub fn airborne(&self) -> Vec<bool> {
        let col = |c: LegCol| self.ticks.of_leg(1, c).unwrap_or(&[]);
        col(LegCol::SupportD)
            .iter()
            .zip(col(LegCol::Contact))
            .map(|(s, c)| *s < 0.5 && *c < 0.5)
            .collect()
    }

    /// The 90th percentile of |leg 1's column `c`| while foot 1 is in the
    /// air: the smooth part of a signal (impact spikes take fewer than 10 %
    /// of the airborne samples).
    pub fn air_p90(&self, c: LegCol) -> f64 {
        let v = self.ticks.of_leg(1, c).unwrap_or(&[]);
        super::metrics::quantile_abs(v, &self.airborne(), 0.9)
    }

    /// Why no verdict may rest on this run: it did not complete cleanly
    /// (a leg faulted, a command was missing, a sensor value was out of
    /// range, or it stopped early); `None` for a clean run.
    pub fn invalid(&self) -> Option<String> {
        use hil_engine::summary::Status;
        if self.summary.status == Status::Completed && self.failure.is_none() {
            return None;
        }
        let first = self
            .summary
            .problems
            .first()
            .map(|p| p.message.clone())
            .or_else(|| self.failure.clone())
            .unwrap_or_default();
        Some(format!("{}: {first}", self.summary.status.name()))
    }
}

/// Runs every experiment into `out/runs/<name>` on `threads` threads, in order of the list.
pub fn run_all(exps: &[Experiment], out: &Path, threads: usize) -> Result<Vec<Done>, HilError> {
    let configs = exps
        .iter()
        .map(Experiment::config)
        .collect::<Result<Vec<_>, _>>()?;
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Done, HilError>>>> =
        Mutex::new((0..exps.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, exps.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(exp) = exps.get(i) else { break };
                let r = run_one(exp, &configs[i], &out.join("runs").join(&exp.name));
                if let Ok(mut g) = results.lock() {
                    g[i] = Some(r);
                }
            });
        }
    });
    let results = results
        .into_inner()
        .map_err(|_| HilError::RunFailed("a reproduction thread panicked".into()))?;
    results
        .into_iter()
        .zip(exps)
        .map(|(r, e)| {
            r.unwrap_or_else(|| {
                Err(HilError::RunFailed(format!(
                    "experiment {} did not run",
                    e.name
                )))
            })
        })
        .collect()
}

fn run_one(exp: &Experiment, cfg: &RunConfig, dir: &Path) -> Result<Done, HilError> {
    let opts = RunOptions {
        force: false,
        phases: false,
        extra_logs: Vec::new(),
        bus_profile: None,
        out: dir.to_path_buf(),
        progress: None,
        spawn_controllers: true,
        controller_exe: None,
        stop: None,
        notify: None,
    };
    let outcome = run::run(cfg, &opts)?;
    let ticks = Ticks::read(dir).map_err(|e| HilError::RunFailed(format!("{}: {e}", exp.name)))?;
    Ok(Done {
        exp: exp.clone(),
        cfg: cfg.clone(),
        dir: dir.to_path_buf(),
        ticks,
        summary: outcome.summary,
        failure: outcome.failure.map(|e| e.to_string()),
    })
}
