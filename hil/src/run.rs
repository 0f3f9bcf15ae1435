//! `hil run`: one walk, from configuration to logs and summary.

use crate::config::{Mode, RunConfig, TransportKind};
use crate::error::HilError;
use crate::host::ControllerHost;
use crate::lockstep::{self, Sinks};
use crate::log::candump::CandumpWriter;
use crate::log::csv::{CsvWriter, Writer};
use crate::log::summary::Stats;
use crate::plant_node::PlantNode;
use crate::preflight;
use crate::record;
use crate::transport::inproc::InprocPort;
#[cfg(unix)]
use crate::transport::qemu;
use crate::transport::spawn::SpawnedPort;
use crate::transport::{can, serial, LinkError, Port};
use controller::node::NodeSettings;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// How to run, beyond the configuration.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Start the controllers' side too (`hil run`); `hil plant` leaves it to the user.
    pub spawn_controllers: bool,
    /// The `hil` executable that serves the controllers' side (default: this one).
    pub controller_exe: Option<PathBuf>,
}

/// The outcome of a run whose logs were written.
#[derive(Debug)]
pub struct RunOutcome {
    /// The summary as written to summary.json.
    pub summary: Value,
    /// The run's failure, if it failed after starting (logs are kept).
    pub failure: Option<HilError>,
}

/// Set by Ctrl-C (SIGINT/SIGTERM); the loop stops at the next tick and the
/// logs up to it are kept, with the summary marked `interrupted`.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler once per process (later calls do nothing).
fn catch_interrupts() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        // If a handler is already installed (an embedding program), keep it.
        let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    });
}

/// The node settings every leg's firmware runs with.
pub fn node_settings(cfg: &RunConfig) -> NodeSettings {
    let c = &cfg.legs[0];
    NodeSettings {
        control_rate_hz: c.control_rate_hz,
        safe_output: c.safe_output,
        recovery: c.recovery,
    }
}

/// Whether serial links poll without blocking: real time with `run.wait =
/// "spin"`. (Tried: the plant's end blocking on its reads while the
/// controller polls. On this project's VM it gave as many misses, 46-137 per
/// 10 s against 67-159, and a worse p99, 139-176 us against 97-114.)
pub fn busy_poll(cfg: &RunConfig) -> bool {
    cfg.run.mode == Mode::Realtime && cfg.run.wait == crate::config::Wait::Spin
}

/// Opens the plant's end of the configured transport and, for `hil run`,
/// starts `hil controller` on the other end of a PTY or CAN interface.
fn open_port(cfg: &RunConfig, opts: &RunOptions) -> Result<Box<dyn Port>, HilError> {
    let legs: Vec<u8> = cfg.legs.iter().map(|c| c.leg).collect();
    let link_err =
        |e: LinkError| HilError::RunFailed(format!("transport {}: {e}", cfg.run.transport.name()));
    let spin = busy_poll(cfg);
    let (port, peer): (Box<dyn Port>, Option<String>) = match &cfg.run.transport {
        TransportKind::Inproc => {
            if !opts.spawn_controllers {
                return Err(HilError::BadInput(
                    "--transport inproc: `hil plant` needs a bus (pty, serial:PATH, can:IFACE); use `hil run` for in-process".into(),
                ));
            }
            let host = ControllerHost::new(&legs, node_settings(cfg));
            return Ok(Box::new(InprocPort::new(host)));
        }
        TransportKind::Pty => {
            let (mut link, slave) = serial::pty_pair().map_err(link_err)?;
            link.set_busy_poll(spin);
            if !opts.spawn_controllers {
                eprintln!("hil plant: serving on a pseudo-terminal; start the controllers with\n  hil controller --transport serial:{slave} --legs 1-{}", legs.len());
            }
            (Box::new(link), Some(format!("serial:{slave}")))
        }
        TransportKind::Serial(path) => {
            let mut link = serial::SerialLink::open(path, 1_000_000).map_err(link_err)?;
            link.set_busy_poll(spin);
            (Box::new(link), None)
        }
        TransportKind::Can(iface) => (
            Box::new(can::CanLink::open(iface).map_err(link_err)?),
            Some(format!("can:{iface}")),
        ),
        #[cfg(unix)]
        TransportKind::Qemu => {
            qemu::check_settings(cfg)?;
            return Ok(Box::new(
                qemu::QemuPort::open(&cfg.qemu, &opts.out).map_err(link_err)?,
            ));
        }
        #[cfg(not(unix))]
        TransportKind::Qemu => {
            return Err(HilError::BadInput(format!(
                "--transport qemu needs a unix host (the emulator's UART is a unix socket); this host is {}",
                std::env::consts::OS
            )))
        }
    };
    let (true, Some(peer)) = (opts.spawn_controllers, peer) else {
        return Ok(port);
    };
    let exe = match &opts.controller_exe {
        Some(p) => p.clone(),
        None => std::env::current_exe()
            .map_err(|e| HilError::RunFailed(format!("cannot find the hil executable: {e}")))?,
    };
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("controller")
        .arg("--config")
        .arg(opts.out.join("config.toml"))
        .arg("--transport")
        .arg(&peer)
        .arg("--legs")
        .arg(format!("1-{}", legs.len()));
    let spawned =
        SpawnedPort::start(port, cmd, opts.out.join("controller.log")).map_err(link_err)?;
    Ok(Box::new(spawned))
}

/// Runs the walk and writes ticks.csv, bus.log, config.toml and summary.json into `opts.out`.
pub fn run(cfg: &RunConfig, opts: &RunOptions) -> Result<RunOutcome, HilError> {
    run_over(cfg, opts, &mut open_port)
}

/// Opens the plant's end of a link for [`run_over`].
pub type OpenPort<'a> = dyn FnMut(&RunConfig, &RunOptions) -> Result<Box<dyn Port>, HilError> + 'a;

/// [`run`] over the port `open` makes, called where `run` opens the
/// configured transport (after config.toml is written): a transport hil
/// does not know, such as a test's in-memory CAN bus.
pub fn run_over(
    cfg: &RunConfig,
    opts: &RunOptions,
    open: &mut OpenPort<'_>,
) -> Result<RunOutcome, HilError> {
    let ticks = cfg.ticks();
    preflight::check_reachable(&cfg.legs, ticks)?;
    let init = preflight::initial_state(&cfg.legs)?;
    let mut plant = plant::Plant::new(cfg.model.clone(), &init)
        .map_err(|e| HilError::BadInput(format!("initial state: {e}")))?;
    let energy0 = plant.energy().balance();
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| HilError::io(format!("creating {}", opts.out.display()), e))?;
    write_config(&opts.out, cfg)?;
    if let (Mode::Realtime, Some(cpu)) = (cfg.run.mode, cfg.run.cpu) {
        // Before the controller process starts on the same CPU.
        crate::affinity::check(cpu)
            .map_err(|e| HilError::BadInput(format!("run.cpu = {cpu}: {e}")))?;
    }
    let mut port = open(cfg, opts)?;
    if cfg.faults.active() {
        port = Box::new(crate::faults::FaultyPort::new(port, cfg.faults.clone()));
    }
    let n = cfg.legs.len();
    // Lockstep: format on a second core; real time: keep that core for the controllers.
    let csv_writer = match cfg.run.mode {
        Mode::Lockstep => Writer::Thread,
        Mode::Realtime => Writer::Inline,
    };
    let mut sinks = Sinks {
        csv: CsvWriter::create(&opts.out.join("ticks.csv"), &record::header(n), csv_writer)?,
        bus: CandumpWriter::create(&opts.out.join("bus.log"))?,
    };
    let cycle = f64::from(cfg.legs[0].step_length / cfg.legs[0].body_velocity);
    let mut stats = Stats::new(n, cycle);
    let mut node = PlantNode::new(n);

    let started = Instant::now();
    lockstep::configure(
        cfg,
        port.as_mut(),
        &mut sinks.bus,
        Duration::from_secs_f64(cfg.run.lockstep_timeout_s),
    )?;
    let bar = progress_bar(opts.progress, ticks);
    catch_interrupts();
    let mut on_tick = |k: u32| {
        if k.is_multiple_of(200) {
            bar.set_position(u64::from(k));
        }
        !INTERRUPTED.load(Ordering::Relaxed)
    };
    let (end, realtime) = match cfg.run.mode {
        Mode::Lockstep => {
            let end = lockstep::run_loop(
                cfg,
                &mut plant,
                port.as_mut(),
                &mut node,
                &mut sinks,
                &mut stats,
                &mut on_tick,
            )?;
            (end, Value::Null)
        }
        Mode::Realtime => crate::realtime::run_loop(
            cfg,
            &mut plant,
            port.as_mut(),
            &mut node,
            &mut sinks,
            &mut stats,
            &mut on_tick,
        )?,
    };
    bar.finish_and_clear();
    sinks.bus.flush()?;
    let bus_frames = sinks.bus.frames();
    let sha = sinks.csv.finish()?;
    // After the last row is written: the figure includes the logging.
    let wall = started.elapsed().as_secs_f64();
    let firmware = port.firmware();

    let mut summary = summary_json(
        cfg,
        &plant,
        &stats,
        &node,
        port.as_ref(),
        &end,
        &sha,
        wall,
        bus_frames,
        energy0,
    );
    if cfg.run.mode == Mode::Realtime {
        summary["realtime"] = realtime;
    }
    if cfg.faults.active() {
        let injected = port.injected_faults();
        crate::faults::write_csv(
            &opts.out.join("faults.csv"),
            &injected,
            cfg.control_rate_hz(),
        )?;
        summary["faults_injected"] = crate::faults::counts(&injected);
        summary["reconfigurations"] = node
            .reconfigured
            .iter()
            .map(|(sent, leg, acked)| json!({"leg": leg, "tick_sent": sent, "tick_acknowledged": acked}))
            .collect();
    }
    if let Some(fw) = firmware {
        summary["firmware"] = match fw {
            Ok(f) => serde_json::to_value(f).unwrap_or(Value::Null),
            Err(e) => json!({ "error": e }),
        };
    }
    let text = serde_json::to_string_pretty(&summary).expect("a json value serialises");
    let path = opts.out.join("summary.json");
    std::fs::write(&path, text + "\n").map_err(|e| HilError::io(path.display().to_string(), e))?;
    let failure = match (end.failure, end.interrupted) {
        (Some(e), _) => Some(e),
        (None, true) => Some(HilError::RunFailed(format!(
            "interrupted at tick {}; logs up to it are in {}",
            end.ticks,
            opts.out.display()
        ))),
        (None, false) => None,
    };
    Ok(RunOutcome { summary, failure })
}

fn write_config(out: &Path, cfg: &RunConfig) -> Result<(), HilError> {
    let path = out.join("config.toml");
    let text = format!(
        "# The configuration of this run as given (defaults: the paper's Tables I-IV).\n{}",
        toml::to_string(&cfg.doc).unwrap_or_default()
    );
    std::fs::write(&path, text).map_err(|e| HilError::io(path.display().to_string(), e))
}

fn progress_bar(show: bool, ticks: u32) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(u64::from(ticks));
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} walking [{bar:40}] {pos}/{len} ticks, {elapsed} (eta {eta})",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

#[allow(clippy::too_many_arguments)]
fn summary_json(
    cfg: &RunConfig,
    plant: &plant::Plant,
    stats: &Stats,
    node: &PlantNode,
    port: &dyn Port,
    end: &lockstep::LoopEnd,
    sha: &str,
    wall: f64,
    bus_frames: u64,
    energy0: f64,
) -> Value {
    let c0 = &cfg.legs[0];
    let sim_time = f64::from(end.ticks) / cfg.control_rate_hz();
    let (hip_rms, foot_rms, joint_rms) = stats.rms();
    let e = plant.energy();
    let impacts: u64 = (0..cfg.legs.len())
        .map(|i| plant.leg(i).backlash_impacts.iter().sum::<u64>())
        .sum();
    let link = port.stats();
    let state_changes: Vec<Value> = node
        .events
        .iter()
        .map(|ev| json!({"tick": ev.tick, "seen_tick": ev.seen, "leg": ev.leg, "state": ev.state, "fault": ev.fault}))
        .collect();
    let faults: Vec<Value> = node
        .events
        .iter()
        .filter(|ev| ev.is_fault)
        .map(|ev| json!({"tick": ev.tick, "seen_tick": ev.seen, "leg": ev.leg, "state": ev.state, "fault": ev.fault}))
        .collect();
    let status = match (&end.failure, end.interrupted) {
        (Some(_), _) => "failed",
        (None, true) => "interrupted",
        (None, false) => "completed",
    };
    json!({
        "status": status,
        "failure": end.failure.as_ref().map(|f| f.to_string()),
        "ticks": end.ticks,
        "simulated_time_s": sim_time,
        "wall_time_s": wall,
        "real_time_factor": if wall > 0.0 { sim_time / wall } else { 0.0 },
        "mode": match cfg.run.mode {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        },
        "transport": cfg.run.transport.name(),
        "legs": cfg.legs.len(),
        "gait": c0.gait.name(),
        "duty_factor": c0.duty_factor,
        "trajectory": c0.trajectory.name(),
        "force_feedback": c0.force_feedback,
        "distance_m": stats.distance(),
        "planned_distance_m": f64::from(c0.body_velocity) * sim_time,
        "mean_body_height_m": stats.mean_height(),
        "body_height_std_m": stats.height_std(),
        "body_height_window": if stats.height_after_settle() { "after the first gait cycle" } else { "whole run (shorter than one cycle)" },
        "body_height_min_m": if stats.height_after_settle() { json!(stats.height_min) } else { Value::Null },
        "body_height_max_m": if stats.height_after_settle() { json!(stats.height_max) } else { Value::Null },
        "tracking": {
            "hip_rms_m": hip_rms,
            "foot_rms_m": foot_rms,
            "joint_rms_rad": joint_rms,
        },
        "peak_torque_nm": stats.peak_tau,
        "peak_ground_force_n": {"fx_abs": stats.peak_force[0], "fy": stats.peak_force[1], "fy_min": stats.min_fy},
        "energy_j": {
            "kinetic": e.kinetic,
            "potential": e.potential(),
            "dissipated": e.dissipated.total(),
            "actuator_work": e.actuator_work,
            "balance_drift": e.balance() - energy0,
        },
        "mean_abs_power_w": stats.mean_abs_power(),
        "saturated_ticks": stats.saturated_ticks,
        "missing_commands": stats.missing_commands,
        "backlash_impacts": impacts,
        "faults": faults,
        "fault_count": faults.len(),
        "state_changes": state_changes,
        "bus": {
            "frames_logged": bus_frames,
            "frames_to_controllers": link.frames_out,
            "frames_from_controllers": link.frames_in,
            "bytes_out": link.bytes_out,
            "bytes_in": link.bytes_in,
            "decode_errors": link.decode_errors,
            "commands_used": node.stats.commands,
            "frames_rejected": node.stats.rejected,
            "status_frames": node.stats.status_frames,
            "heartbeats": node.stats.heartbeats,
            "sensor_values_flagged": node.stats.flagged_sensor_values,
        },
        "log_sha256": sha,
    })
}
