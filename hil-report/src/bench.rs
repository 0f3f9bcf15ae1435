//! `hil bench`: how fast the parts and the whole run on this machine.
//!
//! Plant steps per second for n = 4, 6, 8, 12 legs (backlash joints,
//! eq. 7-9; non-linear ground, eq. 12; RK2 at 20 kHz), the controller's tick
//! cost per leg (eq. 14, 16 and the force cascade), the paper's default
//! lockstep walk in-process with its logs, and a real-time run over a PTY
//! (and vcan where the kernel has one). Every figure is the median of
//! repeated runs; the report is one JSON value, printed as a table or as is.

pub mod walk;
pub mod workload;

use hil_engine::config;
use hil_engine::phases::Times;
use hil_engine::run::{self, RunOptions};
use hil_engine::summary::Summary;
use hil_engine::HilError;
use serde_json::{json, Value};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toml::Table;
use workload::{standing_plant, ControllerWorkload};

/// How much to measure, and where runs write their logs.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The short mode (CI): fewer repetitions, 1 s real time.
    pub short: bool,
    /// The `hil` executable that serves the controllers over PTY/vcan (default: this one).
    pub controller_exe: Option<PathBuf>,
    /// A scratch folder for the runs' logs (removed afterwards).
    pub scratch: PathBuf,
    /// Config overrides for the real-time runs (`--rt-set`).
    pub rt_set: Vec<String>,
    /// A Python with the `mujoco` package: MuJoCo is timed on the same robot
    /// (`contrib/mujoco/quick.py`) beside the plant.
    pub mujoco: Option<PathBuf>,
}

/// The leg counts of the plant table.
pub const LEG_COUNTS: [usize; 4] = [4, 6, 8, 12];

/// The targets: the plant's real-time factor (issue 9), the lockstep walk's
/// with its CSV (issue 29), p99 round trip over a PTY [us] (issue 9).
pub const TARGETS: (f64, f64, f64) = (100.0, 100.0, 250.0);

/// The walk with run.mcap alone against the walk with no log: the least
/// share of the speed the MCAP log may cost (issue 22).
pub const MCAP_OVER_NONE_MIN: f64 = 0.90;

/// Repetition counts of one mode.
struct Plan {
    plant_steps: u64,
    plant_runs: usize,
    controller_ticks: u32,
    controller_runs: usize,
    lockstep_runs: usize,
    realtime_s: f64,
}

impl Plan {
    fn of(short: bool) -> Self {
        if short {
            Self {
                plant_steps: 50_000,
                plant_runs: 3,
                controller_ticks: 2_000,
                controller_runs: 5,
                lockstep_runs: 1,
                realtime_s: 1.0,
            }
        } else {
            Self {
                plant_steps: 200_000,
                plant_runs: 7,
                controller_ticks: 8_000,
                controller_runs: 15,
                lockstep_runs: 5,
                realtime_s: 10.0,
            }
        }
    }
}

/// The median of `v` (upper median for even lengths); NaN when empty.
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Plant steps per second for each of [`LEG_COUNTS`], with the cost per leg
/// relative to n = 4 (1.0 everywhere means a cost linear in n).
fn plant_table(p: &Plan) -> Result<Value, HilError> {
    let mut rows = Vec::new();
    let mut base_per_leg = None;
    for n in LEG_COUNTS {
        let mut rates = Vec::with_capacity(p.plant_runs);
        let mut rate_hz = 0.0;
        for _ in 0..p.plant_runs {
            let mut plant = standing_plant(n).map_err(|e| HilError::RunFailed(e.to_string()))?;
            rate_hz = 1.0 / plant.model().dt();
            let t0 = Instant::now();
            for _ in 0..p.plant_steps {
                plant
                    .step()
                    .map_err(|d| HilError::RunFailed(format!("bench plant diverged: {d}")))?;
            }
            let el = t0.elapsed().as_secs_f64();
            black_box(plant.leg(0).theta);
            rates.push(p.plant_steps as f64 / el);
        }
        let r = median(rates);
        let ns_leg = 1e9 / r / n as f64;
        let base = *base_per_leg.get_or_insert(ns_leg);
        rows.push(json!({
            "legs": n,
            "steps_per_s": r,
            "real_time_factor": r / rate_hz,
            "ns_per_step": 1e9 / r,
            "ns_per_leg_step": ns_leg,
            "per_leg_cost_vs_4_legs": ns_leg / base,
        }));
    }
    Ok(Value::Array(rows))
}

/// Median ns per leg per tick of the hexapod's six controllers.
fn controller_cost(p: &Plan) -> Result<f64, HilError> {
    let mut w = ControllerWorkload::hexapod(p.controller_ticks)
        .map_err(|e| HilError::RunFailed(e.to_string()))?;
    let per = (w.ticks() * w.legs.len()) as f64;
    let mut v = Vec::with_capacity(p.controller_runs);
    for _ in 0..p.controller_runs {
        let t0 = Instant::now();
        black_box(w.run());
        v.push(t0.elapsed().as_nanos() as f64 / per);
    }
    Ok(median(v))
}

/// The default configuration with `sets` (`SECTION.KEY=VALUE`) applied.
/// The default configuration with `sets` (`SECTION.KEY=VALUE`) applied.
pub fn config_with(sets: &[String]) -> Result<config::RunConfig, HilError> {
    let mut doc = Table::new();
    for s in sets {
        hil_engine::config::overrides::Override::parse(s, "bench")?.apply(&mut doc)?;
    }
    Ok(config::build(doc)?)
}

/// Runs `cfg` with logs under `dir`; returns the summary, the wall time [s] and, with
/// `phases`, the loop's time by phase.
fn timed_run(
    cfg: &config::RunConfig,
    opts: &BenchOptions,
    dir: PathBuf,
    phases: bool,
) -> Result<(Summary, f64, Option<Times>), HilError> {
    let ro = RunOptions {
        force: false,
        phases,
        extra_logs: Vec::new(),
        bus_profile: None,
        out: dir,
        progress: None,
        spawn_controllers: true,
        controller_exe: opts.controller_exe.clone(),
        stop: None,
        notify: None,
    };
    let t0 = Instant::now();
    let outcome = run::run(cfg, &ro)?;
    let wall = t0.elapsed().as_secs_f64();
    if let Some(e) = outcome.failure {
        return Err(e);
    }
    Ok((outcome.summary, wall, outcome.phases))
}

/// The `run.log` choices the lockstep walk is timed with.
pub const LOGS: [&str; 4] = ["csv", "none", "mcap", "csv,mcap"];

/// The default walk, lockstep in-process, with each of [`LOGS`] (bus.log
/// always), timed from the call to `run::run` to its return. The choices
/// take turns within each repetition, so that a slow spell of the machine
/// falls on all of them. After them, one run of each timed by phase (the
/// clock reads cost the loop a little: its own figure is beside the shares),
/// and the plant alone on the walk (`walk::walking_plant`).
fn lockstep(p: &Plan, opts: &BenchOptions) -> Result<Value, HilError> {
    let mut whole = vec![Vec::new(); LOGS.len()];
    let mut inner = vec![Vec::new(); LOGS.len()];
    let mut sim = 0.0;
    for i in 0..p.lockstep_runs {
        for (j, log) in LOGS.iter().enumerate() {
            let cfg = config_with(&[format!("run.log={log:?}")])?;
            sim = cfg.run.duration_s;
            let dir = opts
                .scratch
                .join(format!("lockstep{i}-{}", log.replace(',', "-")));
            let (s, wall, _) = timed_run(&cfg, opts, dir.clone(), false)?;
            let _ = std::fs::remove_dir_all(&dir);
            whole[j].push(sim / wall);
            inner[j].push(s.real_time_factor);
        }
    }
    let mut phases = serde_json::Map::new();
    let mut walking = Value::Null;
    for log in LOGS {
        let cfg = config_with(&[format!("run.log={log:?}")])?;
        let dir = opts
            .scratch
            .join(format!("phases-{}", log.replace(',', "-")));
        let (_, _, times) = timed_run(&cfg, opts, dir.clone(), true)?;
        let times = times.ok_or_else(|| {
            HilError::RunFailed("internal: the walk timed by phase reported no phases".into())
        })?;
        phases.insert(log.into(), walk::phases_json(&times, cfg.run.duration_s));
        if log == "csv" {
            let replay = walk::Replay::read(&cfg, &dir.join("ticks.csv"))?;
            walking = walk::walking_plant(&cfg, &replay, p.plant_runs)?;
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    let mut by_log = serde_json::Map::new();
    for (j, log) in LOGS.iter().enumerate() {
        by_log.insert(
            (*log).into(),
            json!({
                "real_time_factor": median(whole[j].clone()),
                "loop_real_time_factor": median(inner[j].clone()),
            }),
        );
    }
    let rtf = |log: &str| by_log[log]["real_time_factor"].as_f64().unwrap_or(f64::NAN);
    let none = rtf("none");
    let ratios = json!({
        "mcap_over_none": rtf("mcap") / none,
        "csv_over_none": rtf("csv") / none,
        "csv_mcap_over_none": rtf("csv,mcap") / none,
    });
    Ok(json!({
        "simulated_s": sim,
        "runs": p.lockstep_runs,
        "real_time_factor": by_log["csv"]["real_time_factor"],
        "loop_real_time_factor": by_log["csv"]["loop_real_time_factor"],
        "by_log": by_log,
        "ratios": ratios,
        "phases": phases,
        "walking_plant": walking,
    }))
}

/// The default walk in lockstep with every joint an MIT actuator
/// (`bus.profile = "mit"`, its default cycle) and an in-process master
/// (`transport::mit_master`: the plan through the actuators' PD), the CSV
/// log written; its real-time factor, the median of the runs.
fn mit_lockstep(p: &Plan, opts: &BenchOptions) -> Result<Value, HilError> {
    use hil_engine::transport::mit_master::{MitMaster, GAINS};
    let cfg = config_with(&["bus.profile=\"mit\"".to_string()])?;
    let mut rtf = Vec::new();
    let mut loop_rtf = Vec::new();
    let mut distance = 0.0;
    for i in 0..p.lockstep_runs {
        let dir = opts.scratch.join(format!("mit{i}"));
        let ro = RunOptions {
            out: dir.clone(),
            ..RunOptions::default()
        };
        let mut master = Some(MitMaster::new(
            &cfg.legs,
            cfg.bus.settings.mit_ranges,
            GAINS,
        ));
        let t0 = Instant::now();
        let outcome = run::run_over(&cfg, &ro, &mut |_, _| {
            master
                .take()
                .map(|m| hil_engine::transport::Link::of(Box::new(m)))
                .ok_or_else(|| HilError::RunFailed("internal: the MIT master opened twice".into()))
        })?;
        let wall = t0.elapsed().as_secs_f64();
        let _ = std::fs::remove_dir_all(&dir);
        if let Some(e) = outcome.failure {
            return Err(e);
        }
        rtf.push(cfg.run.duration_s / wall);
        loop_rtf.push(outcome.summary.real_time_factor);
        distance = outcome.summary.distance_m;
    }
    Ok(json!({
        "master": "in-process (hil_engine::transport::mit_master), the plan's references through the actuators' PD",
        "cycle_hz": cfg.control_rate_hz(),
        "simulated_s": cfg.run.duration_s,
        "runs": p.lockstep_runs,
        "distance_m": distance,
        "real_time_factor": median(rtf),
        "loop_real_time_factor": median(loop_rtf),
    }))
}

/// A real-time run of `seconds` over `transport`; its latency report.
fn realtime(transport: &str, seconds: f64, opts: &BenchOptions, dir: &str) -> Value {
    let mut sets = vec![
        "run.mode=\"realtime\"".to_string(),
        format!("run.transport={transport:?}"),
        format!("run.duration_s={seconds}"),
    ];
    sets.extend(opts.rt_set.iter().cloned());
    let result =
        config_with(&sets).and_then(|cfg| timed_run(&cfg, opts, opts.scratch.join(dir), false));
    match result {
        Ok((s, _, _)) => {
            let mut r = serde_json::to_value(&s.realtime).unwrap_or(Value::Null);
            r["transport"] = json!(transport);
            r["simulated_s"] = json!(seconds);
            r["status"] = json!(s.status.name());
            r
        }
        Err(e) => json!({
            "transport": transport,
            "simulated_s": seconds,
            "error": e.to_string(),
            "run_folder": opts.scratch.join(dir).display().to_string(),
        }),
    }
}

/// The vcan run if this machine has six CAN interfaces up (one bus per
/// leg, the layout a run over CAN needs), else why not.
fn vcan(seconds: f64, opts: &BenchOptions) -> Value {
    let ifaces = hil_engine::doctor::can_interfaces();
    let mut buses: Vec<&String> = ifaces.iter().filter(|i| i.starts_with("vcan")).collect();
    if buses.len() < 6 {
        buses = ifaces.iter().collect();
    }
    if !ifaces.is_empty() && buses.len() < 6 {
        return json!({
            "available": false,
            "reason": format!(
                "{} CAN interface(s) up ({}): a run needs one bus per leg, six (vcan0..vcan5)",
                ifaces.len(),
                ifaces.join(", ")
            ),
        });
    }
    let Some(_) = buses.first() else {
        let family = hil_engine::doctor::can_sockets();
        return json!({
            "available": false,
            "reason": format!(
                "not available on this kernel: no CAN interface is up (CAN sockets: {}; {})",
                family.answer, family.detail
            ),
        });
    };
    let list: Vec<&str> = buses.iter().take(6).map(|s| s.as_str()).collect();
    let mut r = realtime(&format!("can:{}", list.join(",")), seconds, opts, "vcan");
    r["available"] = json!(true);
    r
}

/// MuJoCo's Euler steps per second on the same hexapod at the plant's rate, one thread
/// (`contrib/mujoco/quick.py` run by `python`), or why it could not be measured.
fn mujoco(python: &std::path::Path) -> Value {
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../contrib/mujoco/quick.py");
    if !script.is_file() {
        return json!({"available": false, "reason": format!("{} is missing: --mujoco needs the source tree", script.display())});
    }
    let out = match std::process::Command::new(python).arg(&script).output() {
        Ok(o) => o,
        Err(e) => {
            return json!({"available": false, "reason": format!("cannot run {}: {e}", python.display())})
        }
    };
    let text = String::from_utf8_lossy(&out.stdout);
    match text.trim().lines().last().map(str::parse::<f64>) {
        Some(Ok(steps)) if out.status.success() && steps > 0.0 => json!({
            "available": true,
            "model": "contrib/mujoco/hexapod.xml: the planar hexapod of Table I, Euler, dt = 5e-5 s, one thread, standing",
            "version": mujoco_version(python),
            "steps_per_s": steps,
        }),
        _ => json!({
            "available": false,
            "reason": format!(
                "{} {} did not print a step rate ({}): {}",
                python.display(),
                script.display(),
                out.status,
                String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("")
            ),
        }),
    }
}

/// The `mujoco` package's version in `python`.
fn mujoco_version(python: &std::path::Path) -> Value {
    std::process::Command::new(python)
        .args(["-c", "import mujoco; print(mujoco.__version__)"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or(Value::Null, |o| {
            json!(String::from_utf8_lossy(&o.stdout).trim())
        })
}

/// Removes the scratch folder but for the run folders of the real-time runs
/// that failed (their error names the folder: it must still be there).
fn keep_failed(scratch: &Path, runs: &[&Value]) {
    let failed: Vec<&str> = runs
        .iter()
        .filter(|r| r.get("error").is_some())
        .filter_map(|r| r["run_folder"].as_str())
        .collect();
    if failed.is_empty() {
        let _ = std::fs::remove_dir_all(scratch);
        return;
    }
    let Ok(entries) = std::fs::read_dir(scratch) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if !failed.iter().any(|f| Path::new(f) == p) {
            let _ = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
        }
    }
}

/// Measures everything; the report as one JSON object.
pub fn run_bench(opts: &BenchOptions) -> Result<Value, HilError> {
    let p = Plan::of(opts.short);
    std::fs::create_dir_all(&opts.scratch)
        .map_err(|e| HilError::io(format!("creating {}", opts.scratch.display()), e))?;
    let plant = plant_table(&p)?;
    let hexapod = plant
        .as_array()
        .and_then(|rows| rows.iter().find(|r| r["legs"] == 6))
        .cloned()
        .unwrap_or(Value::Null);
    let mj = match &opts.mujoco {
        Some(python) => mujoco(python),
        None => json!({"available": false, "reason": "not asked for (hil bench --mujoco PYTHON)"}),
    };
    let ctrl = controller_cost(&p)?;
    let lock = lockstep(&p, opts)?;
    let mit = mit_lockstep(&p, opts)?;
    let walking = &lock["walking_plant"];
    let ratio = |a: &Value, b: &Value| match (a.as_f64(), b.as_f64()) {
        (Some(a), Some(b)) => json!(a / b),
        _ => Value::Null,
    };
    let mut mj = mj;
    if mj["steps_per_s"].is_number() {
        mj["plant_stand_over_mujoco"] = ratio(&hexapod["steps_per_s"], &mj["steps_per_s"]);
        mj["plant_walk_over_mujoco"] = ratio(&walking["steps_per_s"], &mj["steps_per_s"]);
    }
    let pty = realtime("pty", p.realtime_s, opts, "pty");
    let can = vcan(p.realtime_s, opts);
    keep_failed(&opts.scratch, &[&pty, &can]);
    Ok(json!({
        "short": opts.short,
        "machine": {
            "cpus": std::thread::available_parallelism().map_or(1, |n| n.get()),
            "os": std::env::consts::OS,
            "arch": std::env::consts::ARCH,
            "build": if cfg!(debug_assertions) { "debug" } else { "release" },
        },
        "plant_stand_steps_per_s": hexapod["steps_per_s"],
        "plant_stand_rtf": hexapod["real_time_factor"],
        "plant_walk_steps_per_s": walking["steps_per_s"],
        "plant_walk_rtf": walking["real_time_factor"],
        "phase_shares": lock["phases"]["csv"]["shares"],
        "mujoco": mj,
        "controller_ns_per_tick": ctrl,
        "lockstep_rtf": lock["real_time_factor"],
        "lockstep_rtf_none": lock["by_log"]["none"]["real_time_factor"],
        "lockstep_rtf_mcap": lock["by_log"]["mcap"]["real_time_factor"],
        "lockstep_rtf_csv_mcap": lock["by_log"]["csv,mcap"]["real_time_factor"],
        "mit_lockstep_rtf": mit["real_time_factor"],
        "mit_lockstep": mit,
        "plant": {
            "model": "backlash joints (eq. 7-9), non-linear compact clay (eq. 12), RK2, 20 kHz, standing under load",
            "steps_per_run": p.plant_steps,
            "runs": p.plant_runs,
            "legs": plant,
        },
        "controller": {
            "what": "LegController<4>::tick, hexapod, Table IV gains, wave gait, force feedback on",
            "ticks_per_run": p.controller_ticks,
            "runs": p.controller_runs,
            "ns_per_leg_per_tick": ctrl,
        },
        "lockstep": lock,
        "realtime_pty": pty,
        "realtime_vcan": can,
        "targets": {
            "plant_walk_rtf_min": TARGETS.0,
            "lockstep_rtf_min": TARGETS.1,
            "mcap_over_none_min": MCAP_OVER_NONE_MIN,
            "pty_round_trip_p99_us_max": TARGETS.2,
            "pty_deadline_misses_max": 0,
        },
    }))
}

/// The report as a human-readable table.
pub fn table(r: &Value) -> String {
    use std::fmt::Write as _;
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let ok = |b: bool| if b { "meets target" } else { "BELOW TARGET" };
    let mut s = String::new();
    let m = &r["machine"];
    let _ = writeln!(
        s,
        "hil bench ({} mode, {} build, {} cpus, {} {}); medians of repeated runs",
        if r["short"] == true { "short" } else { "full" },
        m["build"].as_str().unwrap_or("?"),
        m["cpus"],
        m["os"].as_str().unwrap_or("?"),
        m["arch"].as_str().unwrap_or("?")
    );
    let _ = writeln!(
        s,
        "\nplant: {} ({} steps x {} runs)",
        r["plant"]["model"].as_str().unwrap_or("?"),
        r["plant"]["steps_per_run"],
        r["plant"]["runs"]
    );
    let _ = writeln!(
        s,
        "{:>5} {:>12} {:>10} {:>10} {:>12} {:>14}",
        "legs", "steps/s", "x real", "ns/step", "ns/leg/step", "per leg vs n=4"
    );
    for row in r["plant"]["legs"].as_array().into_iter().flatten() {
        let _ = writeln!(
            s,
            "{:>5} {:>12.0} {:>10.1} {:>10.0} {:>12.1} {:>14.2}",
            row["legs"].as_u64().unwrap_or(0),
            f(&row["steps_per_s"]),
            f(&row["real_time_factor"]),
            f(&row["ns_per_step"]),
            f(&row["ns_per_leg_step"]),
            f(&row["per_leg_cost_vs_4_legs"])
        );
    }
    let rtf = f(&r["plant_stand_rtf"]);
    let walk_rtf = f(&r["plant_walk_rtf"]);
    let w = &r["lockstep"]["walking_plant"];
    let _ = writeln!(
        s,
        "hexapod plant, standing: {rtf:.1}x real time; on the default walk: {walk_rtf:.1}x ({} gear impacts; {}) (target {}x on the walk): {}",
        w["gear_impacts"],
        if w["identical_to_walk"] == true {
            "the replay is the walk, tick for tick".to_string()
        } else {
            format!("the replay LEFT THE WALK at tick {}", w["first_different_tick"])
        },
        TARGETS.0,
        ok(walk_rtf >= TARGETS.0)
    );
    let mj = &r["mujoco"];
    if mj["available"] == true {
        let _ = writeln!(
            s,
            "MuJoCo {} on the same hexapod ({}): {:.0} steps/s; the plant standing {:.2}x, walking {:.2}x MuJoCo's rate",
            mj["version"].as_str().unwrap_or("?"),
            mj["model"].as_str().unwrap_or("?"),
            f(&mj["steps_per_s"]),
            f(&mj["plant_stand_over_mujoco"]),
            f(&mj["plant_walk_over_mujoco"])
        );
    } else {
        let _ = writeln!(s, "MuJoCo: {}", mj["reason"].as_str().unwrap_or("?"));
    }
    let _ = writeln!(
        s,
        "\ncontroller tick on the host: {:.1} ns per leg per tick ({})",
        f(&r["controller_ns_per_tick"]),
        r["controller"]["what"].as_str().unwrap_or("?")
    );
    let l = &r["lockstep"];
    let lrtf = f(&r["lockstep_rtf"]);
    let _ = writeln!(
        s,
        "\ndefault lockstep walk, in-process, logs included: {lrtf:.1}x real time ({} s simulated, {} runs; loop alone {:.1}x) (target {}x): {}",
        l["simulated_s"],
        l["runs"],
        f(&l["loop_real_time_factor"]),
        TARGETS.1,
        ok(lrtf >= TARGETS.1)
    );
    let m = &r["mit_lockstep"];
    let _ = writeln!(
        s,
        "the same walk on twelve MIT actuators (bus.profile = \"mit\", {} Hz master cycle), {}, ticks.csv written: {:.1}x real time ({} runs; loop alone {:.1}x; walked {:.3} m); a Python master's figure: docs/PERFORMANCE.md",
        m["cycle_hz"],
        m["master"].as_str().unwrap_or("?"),
        f(&r["mit_lockstep_rtf"]),
        m["runs"],
        f(&m["loop_real_time_factor"]),
        f(&m["distance_m"])
    );
    let _ = writeln!(
        s,
        "where the walk's time goes (one run per log, timed by phase in the loop; % of the loop's wall time; the writer threads on the other core):"
    );
    let _ = write!(s, "  {:>9} {:>7}", "log", "x real");
    for ph in walk::PHASES {
        let _ = write!(s, " {ph:>11}");
    }
    let _ = writeln!(s, " {:>11} {:>11}", "csv thread", "mcap thread");
    for log in LOGS {
        let p = &l["phases"][log];
        let _ = write!(s, "  {log:>9} {:>7.1}", f(&p["real_time_factor"]));
        for ph in walk::PHASES {
            let _ = write!(s, " {:>10.1}%", 100.0 * f(&p["shares"][ph]));
        }
        let _ = writeln!(
            s,
            " {:>10.1}% {:>10.1}%",
            100.0 * f(&p["csv_writer_thread_share"]),
            100.0 * f(&p["mcap_writer_thread_share"])
        );
    }
    let _ = writeln!(
        s,
        "the walk by log (run.log; bus.log always; the plant alone on the walk: {walk_rtf:.1}x):"
    );
    for log in LOGS {
        let _ = writeln!(
            s,
            "  {log:>9}: {:6.1}x real time ({:.3} of none)",
            f(&l["by_log"][log]["real_time_factor"]),
            f(&l["by_log"][log]["real_time_factor"]) / f(&l["by_log"]["none"]["real_time_factor"])
        );
    }
    let ratio = f(&l["ratios"]["mcap_over_none"]);
    let _ = writeln!(
        s,
        "run.mcap alone over no log: {ratio:.3} (target >= {MCAP_OVER_NONE_MIN}): {}",
        ok(ratio >= MCAP_OVER_NONE_MIN)
    );
    for (name, key) in [("PTY", "realtime_pty"), ("vcan", "realtime_vcan")] {
        s.push('\n');
        s.push_str(&realtime_line(name, &r[key]));
    }
    s
}

fn realtime_line(name: &str, v: &Value) -> String {
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    if v["available"] == false {
        return format!(
            "real time over {name}: {}\n",
            v["reason"].as_str().unwrap_or("?")
        );
    }
    if let Some(e) = v["error"].as_str() {
        return format!("real time over {name}: failed: {e}\n");
    }
    let rt = &v["round_trip_us"];
    let misses = v["deadline_misses"].as_u64().unwrap_or(u64::MAX);
    let stalls = v["plant_stalls"].as_u64().unwrap_or(u64::MAX);
    let p99 = f(&rt["p99"]);
    // A plant stall is the rig missing its own 2 kHz schedule: it counts
    // against the target as much as a controller's miss.
    let verdict = if name == "PTY" {
        if misses == 0 && stalls == 0 && p99 < TARGETS.2 {
            " (target: 0 misses and 0 stalls, p99 < 250 us): meets target"
        } else {
            " (target: 0 misses and 0 stalls, p99 < 250 us): BELOW TARGET"
        }
    } else {
        ""
    };
    format!(
        "real time over {name}, {} s at {:.0} Hz: round trip median {:.0} us, p99 {:.0} us, max {:.0} us ({} commands); deadline misses {} ({} commands late); plant stalls {} (longest {:.0} us, slip {:.1} ms); tick start jitter p99 {:.0} us; hypervisor steal {:.0} ms, load {:.2} at start; CPU {}, nice {}, unbound kernel workers on CPUs {}{verdict}\n",
        v["simulated_s"],
        1e6 / f(&v["period_us"]),
        f(&rt["median"]),
        p99,
        f(&rt["max"]),
        rt["n"],
        v["deadline_misses"],
        v["late_commands"],
        v["plant_stalls"],
        f(&v["max_stall_us"]),
        f(&v["slip_ms"]),
        f(&v["tick_start_jitter_us"]["p99"]),
        f(&v["machine"]["steal_ms"]),
        f(&v["machine"]["load_1m_at_start"]),
        v["cpu"]["pinned"].as_u64().map_or("any".into(), |c| c.to_string()),
        v["nice"],
        v["cpu"]["unbound_workers"].as_str().unwrap_or("?"),
    )
}

#[cfg(test)]
mod tests {
    use super::{keep_failed, median};
    use serde_json::json;

    #[test]
    fn a_failed_runs_folder_outlives_the_scratch_its_error_names() {
        let scratch = std::env::temp_dir().join(format!("bench-keep-{}", std::process::id()));
        for d in ["pty", "vcan", "walk0"] {
            std::fs::create_dir_all(scratch.join(d)).unwrap();
        }
        let pty = scratch.join("pty").display().to_string();
        let failed = json!({"error": format!("run faulted; logs in {pty}"), "run_folder": pty});
        let fine = json!({"status": "completed"});
        keep_failed(&scratch, &[&failed, &fine]);
        assert!(
            scratch.join("pty").is_dir(),
            "the failed run's folder is kept"
        );
        assert!(!scratch.join("vcan").exists() && !scratch.join("walk0").exists());
        keep_failed(&scratch, &[&fine]);
        assert!(!scratch.exists(), "nothing failed: all removed");
    }

    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 3.0);
        assert!(median(vec![]).is_nan());
    }
}
