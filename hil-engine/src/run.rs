//! `hil run`: one walk, from configuration to logs and summary.

use crate::config::{Mode, RunConfig};
use crate::error::HilError;

use crate::bus::PlantNode;
use crate::faults::FaultInjector;
use crate::log::candump::CandumpWriter;
use crate::log::rows::RowLogs;
use crate::log::summary::Stats;
use crate::preflight;
use crate::rundir;
use crate::summary::{
    Bus, Energy, Firmware, PeakForce, Reconfiguration, SensorSaturation, StateChange, Status,
    Summary,
};
use crate::transport::gateway::Gateway;
use crate::transport::{self, Link, LinkError, LinkStats, OpenRequest, Port, Side, TransportKind};
use crate::walk::{self, lockstep, Sinks};
use controller::node::NodeSettings;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Called now and then with how far the run is.
pub type Progress = Arc<dyn Fn(&Tally) + Send + Sync>;

/// How far a run is, for a progress bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tally {
    /// Ticks done.
    pub done: u32,
    /// Ticks of the run.
    pub total: u32,
    /// Real time: deadline misses and plant stalls so far.
    pub realtime: Option<RealtimeTally>,
}

pub use crate::walk::RealtimeTally;

/// Called with what the run waits for.
pub type Notify = Arc<dyn Fn(Event) + Send + Sync>;

/// Something a person at the terminal needs to know while the run waits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// `hil plant`: the plant is up and waits for the controllers to be
    /// started at `peer` (`serial:/dev/pts/3`, `can:vcan0`).
    WaitingForControllers {
        /// Where the controllers' end is.
        peer: String,
        /// How many legs.
        legs: usize,
    },
    /// Every leg acknowledged its configuration: the walk starts now.
    LegsConfigured {
        /// How many legs.
        legs: usize,
    },
    /// `hil controller`: serving these legs on this transport.
    ControllersServing {
        /// The legs (1-based).
        legs: Vec<u8>,
        /// The transport's name.
        transport: String,
        /// The scheduling the serving thread got (JSON).
        scheduling: String,
        /// Why FIFO scheduling was refused, when it was asked for.
        refusal: Option<String>,
        /// The nice value.
        nice: i8,
        /// The CPUs it may run on.
        cpus: String,
    },
}

/// How to run, beyond the configuration.
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Told the progress every 200 ticks (a progress bar, for the CLI).
    pub progress: Option<Progress>,
    /// Set from outside (Ctrl-C) to stop at the next tick, logs complete
    /// and the summary marked `interrupted`.
    pub stop: Option<Arc<AtomicBool>>,
    /// Told what the run waits for (a caller prints it).
    pub notify: Option<Notify>,
    /// Start the controllers' side too (`hil run`); `hil plant` leaves it to the user.
    pub spawn_controllers: bool,
    /// The `hil` executable that serves the controllers' side (default: this one).
    pub controller_exe: Option<PathBuf>,
    /// Write into `out` even when it is neither empty nor a run folder.
    pub force: bool,
    /// Time the lockstep loop by phase ([`RunOutcome::phases`], `hil bench`).
    pub phases: bool,
    /// Log formats of the caller's written beside `run.log`'s (their files in `out`).
    pub extra_logs: Vec<crate::log::rows::LogFormat>,
    /// A bus profile of the caller's spoken instead of `bus.profile`'s.
    pub bus_profile: Option<crate::bus::Profile>,
}

/// The outcome of a run whose logs were written.
#[derive(Debug)]
pub struct RunOutcome {
    /// The summary as written to summary.json.
    pub summary: Summary,
    /// The run's failure, if it failed after starting (logs are kept).
    pub failure: Option<HilError>,
    /// The lockstep loop's time by phase, when [`RunOptions::phases`] asked for it.
    pub phases: Option<crate::phases::Times>,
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

/// The firmware image serves legs 1..=6 with the default node settings
/// (2 kHz, zero torque in fault, latched recovery); a run that asks for
/// others is refused before the emulator starts.
fn check_qemu_settings(cfg: &RunConfig) -> Result<(), HilError> {
    let s = node_settings(cfg);
    if s != NodeSettings::default() {
        return Err(HilError::BadInput(format!(
            "--transport qemu: the firmware runs the default node settings (2000 Hz, safe output zero, latched recovery); this run asks for {s:?}"
        )));
    }
    if cfg.legs.len() > 6 {
        return Err(HilError::BadInput(format!(
            "--transport qemu: the firmware serves at most 6 legs, the run has {}",
            cfg.legs.len()
        )));
    }
    Ok(())
}

/// What can be checked of a transport before the run folder is made: the
/// serial device exists, the CAN interface exists (exit status 2 if not).
pub fn check_transport(kind: &TransportKind) -> Result<(), HilError> {
    match kind {
        TransportKind::Serial(path) if !Path::new(path).exists() => Err(HilError::BadInput(
            format!("--transport serial:{path}: no such device"),
        )),
        #[cfg(target_os = "linux")]
        TransportKind::Can(ifaces) => {
            let missing: Vec<&str> = ifaces
                .iter()
                .map(String::as_str)
                .filter(|i| !Path::new("/sys/class/net").join(i).exists())
                .collect();
            if missing.is_empty() {
                return Ok(());
            }
            let can = Path::new("/proc/net/can").exists();
            Err(HilError::BadInput(format!(
                "--transport can:{}: no such network interface {}{}",
                ifaces.join(","),
                missing.join(", "),
                if can {
                    String::new()
                } else {
                    " (and this kernel has no SocketCAN: /proc/net/can is missing; the vcan tests run in the VM of tests/vm)".into()
                }
            )))
        }
        _ => Ok(()),
    }
}

/// Opens the plant's end of the configured transport and, for `hil run`,
/// starts `hil controller` on the other end of a PTY or CAN interface.
pub fn open_link(cfg: &RunConfig, opts: &RunOptions) -> Result<Link, HilError> {
    if cfg.run.transport == TransportKind::Qemu {
        check_qemu_settings(cfg)?;
    }
    let gateway = gateway_bus(cfg, opts);
    let legs: Vec<u8> = cfg.legs.iter().map(|c| c.leg).collect();
    let exe = match &opts.controller_exe {
        Some(p) => Ok(p.clone()),
        None => std::env::current_exe(),
    };
    let config_path = opts.out.join("config.toml");
    let start = |peer: &str| {
        let mut cmd =
            std::process::Command::new(exe.as_ref().map_or_else(|_| "hil".into(), Clone::clone));
        cmd.arg("controller")
            .arg("--config")
            .arg(&config_path)
            .arg("--transport")
            .arg(peer)
            .arg("--legs")
            .arg(format!("1-{}", legs.len()));
        cmd
    };
    let req = OpenRequest {
        kind: &cfg.run.transport,
        side: Side::Plant {
            start_controllers: opts
                .spawn_controllers
                .then_some(&start as &dyn Fn(&str) -> _),
        },
        legs: &legs,
        n_legs: legs.len() as u8,
        node_settings: node_settings(cfg),
        busy_poll: busy_poll(cfg),
        qemu_machine: cfg.qemu.machine,
        qemu_firmware: cfg.qemu.firmware.as_deref(),
        out: &opts.out,
        // Behind the gateway the link carries the firmware's own frames.
        traffic: if gateway.is_some() {
            crate::bus::traffic::HIL
        } else {
            traffic(cfg, opts)
        },
    };
    let link = transport::open(&req).map_err(|e| match e {
        LinkError::Unavailable(m) => HilError::BadInput(m),
        e => HilError::RunFailed(format!("transport {}: {e}", cfg.run.transport.name())),
    })?;
    let Some(bus) = gateway else {
        return Ok(link);
    };
    // The firmware is configured by the gateway, within the time the run
    // gives the controllers it starts to answer.
    let timeout = Duration::from_secs_f64(cfg.run.lockstep_timeout_s);
    let gw = Gateway::new(link.port, bus, &cfg.legs, timeout)?;
    Ok(Link {
        gateway: Some(gw.handle()),
        port: Box::new(gw),
        ..link
    })
}

/// The DBC a gateway speaks to the plant for the firmware `hil run`
/// starts (`hil run --dbc`), or None: the run's profile is spoken by the
/// firmware itself (or by a user's program, `hil plant`).
fn gateway_bus(cfg: &RunConfig, opts: &RunOptions) -> Option<Arc<crate::bus::dbc::DbcBus>> {
    let profile = opts.bus_profile.unwrap_or(*cfg.bus.profile);
    if !opts.spawn_controllers || profile.name != crate::bus::dbc::profile::PROFILE.name {
        return None;
    }
    cfg.bus.settings.dbc.clone()
}

/// The link as the loop drives it: plain, or with faults injected.
enum Wire {
    Plain(Box<dyn Port>),
    Faulty(Box<FaultInjector<Box<dyn Port>>>),
}

impl Wire {
    fn port(&mut self) -> &mut dyn Port {
        match self {
            Wire::Plain(p) => p,
            Wire::Faulty(f) => f,
        }
    }

    fn injected(&self) -> &[crate::faults::Injected] {
        match self {
            Wire::Plain(_) => &[],
            Wire::Faulty(f) => f.injected(),
        }
    }
}

/// The plant of a run of `cfg` before its first tick: every leg at the plan's start (eq. 1-4).
pub fn initial_plant(cfg: &RunConfig) -> Result<plant::Plant, HilError> {
    let init = preflight::initial_state(&cfg.legs)?;
    plant::Plant::new(cfg.model.clone(), &init)
        .map_err(|e| HilError::BadInput(format!("initial state: {e}")))
}

/// Runs the walk and writes ticks.csv, bus.log, config.toml and summary.json into `opts.out`.
pub fn run(cfg: &RunConfig, opts: &RunOptions) -> Result<RunOutcome, HilError> {
    // Before the run folder is made (a transport of the caller's own, given
    // to `run_over`, is the caller's to check).
    check(cfg, opts)?;
    run_over(cfg, opts, &mut open_link)
}

/// What [`run`] refuses before anything is made (exit status 2): a
/// transport this host cannot open, a bus profile the transport cannot
/// carry. A caller may ask first, before it prints anything about the run.
pub fn check(cfg: &RunConfig, opts: &RunOptions) -> Result<(), HilError> {
    // The profile first: a link the run would refuse anyway need not exist.
    check_profile(cfg, opts)?;
    check_transport(&cfg.run.transport)
}

/// The leg controllers this program hosts or starts speak the `hil`
/// profile; an actuator profile's master is the user's own program, on a
/// SocketCAN bus (`hil plant --transport can:IF`) or over a program's own
/// port ([`run_over`]).
fn check_profile(cfg: &RunConfig, opts: &RunOptions) -> Result<(), HilError> {
    let profile = opts.bus_profile.unwrap_or(*cfg.bus.profile);
    if profile.name == crate::bus::PROFILES[0].name {
        return Ok(());
    }
    if opts.spawn_controllers && profile.name == crate::bus::dbc::profile::PROFILE.name {
        // The firmware behind the DBC gateway (transport::gateway).
        return match &cfg.run.transport {
            TransportKind::Can(_) => Err(HilError::BadInput(format!(
                "bus.profile = \"dbc\" over --transport {}: `hil run --dbc` puts this project's firmware behind a gateway in this process, so a CAN bus would carry the firmware's own frames while bus.log shows the DBC's; over SocketCAN your own controller speaks the DBC: `hil plant --dbc FILE --map FILE --transport can:IF` (docs/DBC.md)",
                cfg.run.transport.name()
            ))),
            _ => Ok(()),
        };
    }
    let why = if opts.spawn_controllers {
        "`hil run` starts this project's leg controllers, which speak the hil profile; your own master drives the actuators of `hil plant`"
    } else if matches!(cfg.run.transport, TransportKind::Can(_)) {
        return Ok(());
    } else {
        "the actuators' masters are SocketCAN programs: give --transport can:IF[,IF...]"
    };
    let (why, doc) = if profile.name == crate::bus::dbc::profile::PROFILE.name {
        (
            "a DBC's controller is a SocketCAN program: give --transport can:IF (or `hil run --dbc`: this project's firmware behind a gateway)",
            "docs/DBC.md",
        )
    } else if profile.name == crate::bus::cia402::PROFILE.name {
        (why, "docs/CIA402.md")
    } else {
        (why, "docs/ACTUATORS.md")
    };
    Err(HilError::BadInput(format!(
        "bus.profile = \"{}\" over --transport {}: {why} ({doc})",
        profile.name,
        cfg.run.transport.name()
    )))
}

/// The run's profile's frames on a layout, its nodes on their identifiers
/// (`bus.mit_ids`, `bus.cia402_ids`).
fn traffic(cfg: &RunConfig, opts: &RunOptions) -> crate::bus::traffic::Traffic {
    let profile = opts.bus_profile.unwrap_or(*cfg.bus.profile);
    profile
        .traffic
        .with_ids(cfg.bus.settings.node_ids(profile.name))
}

/// Opens the plant's end of a link for [`run_over`].
pub type OpenPort<'a> = dyn FnMut(&RunConfig, &RunOptions) -> Result<Link, HilError> + 'a;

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
    let mut plant = initial_plant(cfg)?;
    let energy0 = plant.energy().balance();
    if let (Mode::Realtime, Some(cpu)) = (cfg.run.mode, cfg.run.cpu) {
        // Before the controller process starts on the same CPU.
        crate::os::affinity::check(cpu)
            .map_err(|e| HilError::BadInput(format!("run.cpu = {cpu}: {e}")))?;
    }
    let prepared = rundir::prepare(&opts.out, opts.force)?;
    let started = rundir::write_marker(&opts.out)
        .and_then(|()| write_config(&opts.out, cfg))
        .and_then(|()| open(cfg, opts));
    let link = match started {
        Ok(link) => link,
        Err(e) => {
            // Nothing ran: no half run folder is left behind.
            if e.exit_code() == 2 {
                rundir::abandon(&opts.out, prepared);
            }
            return Err(e);
        }
    };
    if let (Some(peer), Some(notify)) = (&link.peer, &opts.notify) {
        notify(Event::WaitingForControllers {
            peer: peer.clone(),
            legs: cfg.legs.len(),
        });
    }
    #[cfg(unix)]
    let firmware = link.firmware;
    let link_inproc = link.inproc;
    let gateway = link.gateway;
    let mut wire = if cfg.faults.active() {
        Wire::Faulty(Box::new(FaultInjector::new(
            link.port,
            cfg.faults.clone(),
            link_inproc.clone(),
            traffic(cfg, opts),
        )))
    } else {
        Wire::Plain(link.port)
    };
    let port = wire.port();
    let n = cfg.legs.len();
    let log = &cfg.run.log;
    if log.has(crate::log::csv::FORMAT.name) {
        let schema = opts.out.join("ticks.schema.json");
        std::fs::write(
            &schema,
            serde_json::to_string_pretty(&crate::log::columns::schema_json(n))
                .expect("a schema serialises")
                + "\n",
        )
        .map_err(|e| HilError::io(schema.display().to_string(), e))?;
    }
    let mut bus = CandumpWriter::create(&opts.out.join("bus.log"))?;
    bus.set_bitrate(cfg.bus.bitrate_bps);
    let mut formats = log.formats();
    formats.extend(opts.extra_logs.iter().copied());
    let header = crate::log::columns::header(n);
    let kinds = crate::log::columns::kinds(n);
    let ctx = crate::log::rows::Context {
        dir: &opts.out,
        path: PathBuf::new(),
        legs: n,
        header: &header,
        kinds: &kinds,
        links: cfg.legs[0].link_lengths.map(f64::from),
    };
    // Lockstep: write on a second core; real time: keep that core for the
    // controllers (a format that can writes on the loop's thread).
    let inline = cfg.run.mode == Mode::Realtime;
    let rows = if formats.is_empty() {
        RowLogs::hash_only(kinds.len(), cfg.run.log_rate)
    } else {
        RowLogs::open(&formats, &ctx, inline, cfg.run.log_rate, &mut bus)?
    };
    let plant_log = match cfg.run.plant_log {
        Some(leg) => {
            let schema = opts.out.join("plant.schema.json");
            std::fs::write(
                &schema,
                serde_json::to_string_pretty(&crate::log::plant::schema_json(leg, cfg.legs.len()))
                    .unwrap_or_default()
                    + "\n",
            )
            .map_err(|e| HilError::io(schema.display().to_string(), e))?;
            Some(crate::log::plant::PlantLog::create(
                &opts.out.join("plant.csv"),
                usize::from(leg) - 1,
                cfg.legs.len(),
            )?)
        }
        None => None,
    };
    let mut sinks = Sinks {
        rows,
        bus,
        plant: plant_log,
        actuators: None,
    };
    let cycle = f64::from(cfg.legs[0].step_length / cfg.legs[0].body_velocity);
    let mut stats = Stats::new(cycle);
    let profile = opts.bus_profile.unwrap_or(*cfg.bus.profile);
    let mut node = PlantNode::new(n, (profile.new)(&cfg.legs, &cfg.bus.settings))
        .carrying(traffic(cfg, opts))
        .sensing(crate::bus::sensor::ForceSensor::new(
            n,
            cfg.sensor.force_filter,
            cfg.model.plant.rate_hz,
        ));
    let columns = node.actuator_columns();
    if !columns.is_empty() && !log.formats().is_empty() {
        sinks.actuators = Some(crate::log::actuators::ActuatorLog::create(
            &opts.out.join(crate::log::actuators::FILE),
            &columns,
        )?);
    }

    // Controllers this process started answer within the lockstep timeout;
    // ones started by hand (`hil plant`) are waited for as long as it takes
    // unless `run.connect_timeout_s` says otherwise.
    let connect = if opts.spawn_controllers {
        Some(Duration::from_secs_f64(cfg.run.lockstep_timeout_s))
    } else {
        (cfg.run.connect_timeout_s > 0.0)
            .then(|| Duration::from_secs_f64(cfg.run.connect_timeout_s))
    };
    walk::configure(
        cfg,
        &node,
        port,
        &mut sinks.bus,
        connect,
        opts.stop.as_deref(),
    )?;
    if let Some(notify) = &opts.notify {
        notify(Event::LegsConfigured {
            legs: cfg.legs.len(),
        });
    }
    // The run's clock starts when every leg has answered.
    let started = Instant::now();
    let mut on_tick = |k: u32, realtime: Option<RealtimeTally>| {
        if k.is_multiple_of(200) {
            if let Some(p) = &opts.progress {
                p(&Tally {
                    done: k,
                    total: ticks,
                    realtime,
                });
            }
        }
        !opts
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
    };
    let (end, realtime) = match cfg.run.mode {
        Mode::Lockstep => {
            if opts.phases {
                if let Some(h) = &link_inproc {
                    h.time_ticks();
                }
            }
            // A profile without a handshake meets its master at tick 0,
            // waited for as the handshake would have been.
            let first = node
                .configure(None, &cfg.legs)
                .is_ok_and(|f| f.is_empty())
                .then_some(lockstep::FirstWait {
                    timeout: connect,
                    stop: opts.stop.as_deref(),
                });
            let end = lockstep::run_loop(
                cfg,
                &mut plant,
                port,
                &mut node,
                &mut sinks,
                &mut stats,
                &mut on_tick,
                opts.phases,
                first,
            )?;
            (end, None)
        }
        Mode::Realtime => {
            let (end, r) = walk::realtime::run_loop(
                cfg,
                &mut plant,
                port,
                &mut node,
                &mut sinks,
                &mut stats,
                &mut on_tick,
            )?;
            (end, Some(r))
        }
    };
    sinks.bus.flush()?;
    if let Some(p) = sinks.plant.take() {
        p.finish()?;
    }
    if let Some(a) = sinks.actuators.take() {
        a.finish()?;
    }
    if let Some(g) = &gateway {
        // The firmware's states, faults and counters, which the DBC cannot carry.
        g.merge_into(&mut node.rec);
    }
    let bus_frames = sinks.bus.frames();
    // Every row written (the wall time includes the logging); ticks.csv's hash.
    let reports = sinks.rows.flush(&mut sinks.bus)?;
    let sha = reports
        .iter()
        .find(|(name, _)| *name == crate::log::csv::FORMAT.name)
        .and_then(|(_, r)| r.sha256.clone())
        .unwrap_or_default();
    // After the last row is written: the figure includes the logging.
    let wall = started.elapsed().as_secs_f64();
    #[cfg(unix)]
    let firmware = firmware.map(|f| f.figures());
    #[cfg(not(unix))]
    let firmware: Option<Result<crate::transport::firmware::FirmwareFigures, String>> = None;

    let mut summary = summarize(
        cfg,
        &plant,
        &stats,
        &node,
        wire.port().info().stats,
        &end,
        &sha,
        wall,
        bus_frames,
        energy0,
    );
    summary.realtime = realtime;
    summary.log = log.word();
    summary.log_rate = cfg.run.log_rate;
    summary.rows_hash = sinks.rows.rows_hash();
    if cfg.faults.active() {
        let injected = wire.injected().to_vec();
        crate::faults::write_csv(
            &opts.out.join("faults.csv"),
            &injected,
            cfg.control_rate_hz(),
        )?;
        summary.faults_injected = Some(crate::faults::counts(&injected));
        summary.reconfigurations = Some(
            node.rec
                .reconfigured
                .iter()
                .map(|&(tick_sent, leg, tick_acknowledged)| Reconfiguration {
                    leg,
                    tick_sent,
                    tick_acknowledged,
                })
                .collect(),
        );
    }
    summary.firmware = firmware.map(|fw| match fw {
        Ok(f) => Firmware::Figures(f),
        Err(error) => Firmware::Error { error },
    });
    sinks.rows.finish(
        &mut sinks.bus,
        &crate::log::mcap::summary_metadata(&summary),
    )?;
    let path = opts.out.join("summary.json");
    std::fs::write(&path, summary.to_json())
        .map_err(|e| HilError::io(path.display().to_string(), e))?;
    let failure = match (end.failure, end.interrupted) {
        (Some(e), _) => Some(e),
        (None, true) => Some(HilError::Stopped(format!(
            "at tick {}; logs up to it are in {}",
            end.ticks,
            opts.out.display()
        ))),
        (None, false) if summary.status == Status::Faulted && !summary.faults_expected => {
            let p = &summary.problems;
            Some(HilError::Faulted(format!(
                "{}{} (pass --expect-faults or set run.expect_faults when they are expected); logs in {}",
                p[0].message,
                if p.len() > 1 {
                    format!(", and {} more problem(s) in summary.json", p.len() - 1)
                } else {
                    String::new()
                },
                opts.out.display()
            )))
        }
        (None, false) => None,
    };
    let phases = end.times.map(|mut t| {
        t.controllers = link_inproc.and_then(|h| h.tick_time()).unwrap_or_default();
        t.csv_writer = sinks.rows.busy("csv").unwrap_or_default();
        t.mcap_writer = sinks.rows.busy("mcap").unwrap_or_default();
        t
    });
    Ok(RunOutcome {
        summary,
        failure,
        phases,
    })
}

fn write_config(out: &Path, cfg: &RunConfig) -> Result<(), HilError> {
    let path = out.join("config.toml");
    let text = format!(
        "# The configuration of this run as given (defaults: the paper's Tables I-IV).\n{}",
        toml::to_string(&cfg.doc).unwrap_or_default()
    );
    std::fs::write(&path, text).map_err(|e| HilError::io(path.display().to_string(), e))?;
    let path = out.join("resolved.toml");
    let text = crate::config::show::render(cfg, crate::config::show::Header::Run);
    std::fs::write(&path, text).map_err(|e| HilError::io(path.display().to_string(), e))
}

#[allow(clippy::too_many_arguments)]
fn summarize(
    cfg: &RunConfig,
    plant: &plant::Plant,
    stats: &Stats,
    node: &PlantNode,
    link: LinkStats,
    end: &walk::LoopEnd,
    sha: &str,
    wall: f64,
    bus_frames: u64,
    energy0: f64,
) -> Summary {
    let c0 = &cfg.legs[0];
    let sim_time = f64::from(end.ticks) / cfg.control_rate_hz();
    let tracking = stats.rms();
    let e = plant.energy();
    let backlash_impacts: u64 = (0..cfg.legs.len())
        .map(|i| plant.leg(i).backlash_impacts.iter().sum::<u64>())
        .sum();
    let change = |ev: &crate::bus::FaultEvent| StateChange {
        tick: ev.tick,
        seen_tick: ev.seen,
        leg: ev.leg,
        state: ev.state.to_string(),
        fault: ev.fault.to_string(),
    };
    let state_changes: Vec<StateChange> = node.rec.events.iter().map(change).collect();
    let faults: Vec<StateChange> = node
        .rec
        .events
        .iter()
        .filter(|ev| ev.is_fault)
        .map(change)
        .collect();
    let problems = problems(cfg, stats, node, end);
    let status = match (&end.failure, end.interrupted) {
        (Some(_), _) => Status::Failed,
        (None, true) => Status::Stopped,
        (None, false) if !problems.is_empty() => Status::Faulted,
        (None, false) => Status::Completed,
    };
    let settled = stats.height_after_settle();
    Summary {
        status,
        failure: end.failure.as_ref().map(|f| f.to_string()),
        problems,
        faults_expected: cfg.run.expect_faults,
        ticks: end.ticks,
        simulated_time_s: sim_time,
        wall_time_s: wall,
        real_time_factor: if wall > 0.0 { sim_time / wall } else { 0.0 },
        mode: match cfg.run.mode {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
        }
        .into(),
        transport: cfg.run.transport.name(),
        legs: cfg.legs.len(),
        gait: c0.gait.name().into(),
        duty_factor: f64::from(c0.duty_factor),
        trajectory: c0.trajectory.name().into(),
        law: c0.law.name().into(),
        force_feedback: c0.force_feedback,
        distance_m: stats.distance(),
        planned_distance_m: f64::from(c0.body_velocity) * sim_time,
        distance_lag_m: f64::from(c0.body_velocity) * sim_time - stats.distance(),
        mean_body_height_m: stats.mean_height(),
        body_height_std_m: stats.height_std(),
        body_height_window: if settled {
            "after the first gait cycle"
        } else {
            "whole run (shorter than one cycle)"
        }
        .into(),
        body_height_min_m: settled.then_some(stats.height_min),
        body_height_max_m: settled.then_some(stats.height_max),
        tracking,
        peak_torque_nm: stats.peak_tau,
        peak_ground_force_n: PeakForce {
            fx_abs: node.sensor.peaks.fx_abs,
            fy: node.sensor.peaks.fy,
            fy_min: node.sensor.peaks.fy_min,
        },
        peak_ground_force_rows_n: PeakForce {
            fx_abs: stats.peak_force[0],
            fy: stats.peak_force[1],
            fy_min: stats.min_fy,
        },
        energy_j: Energy {
            kinetic: e.kinetic,
            potential: e.potential(),
            dissipated: e.dissipated.total(),
            actuator_work: e.actuator_work,
            balance_drift: e.balance() - energy0,
        },
        mean_abs_power_w: stats.mean_abs_power(),
        energy_per_distance_j_per_m: stats.energy_per_distance(1.0 / cfg.control_rate_hz()),
        saturated_ticks: stats.saturated_ticks,
        missing_commands: stats.missing_commands,
        backlash_impacts,
        fault_count: faults.len(),
        faults,
        state_changes,
        bus: Bus {
            frames_logged: bus_frames,
            frames_to_controllers: link.frames_out,
            frames_from_controllers: link.frames_in,
            bytes_out: link.bytes_out,
            bytes_in: link.bytes_in,
            decode_errors: link.decode_errors,
            commands_used: node.rec.stats.commands,
            frames_rejected: node.rec.stats.rejected,
            status_frames: node.rec.stats.status_frames,
            heartbeats: node.rec.stats.heartbeats,
            repeated_acks: node.rec.stats.repeated_acks,
            sensor_values_flagged: node.rec.stats.flagged_sensor_values,
            sensor_values_saturated: node.rec.stats.saturated_sensor_values,
        },
        sensor_saturations: node
            .rec
            .saturations
            .iter()
            .map(|s| SensorSaturation {
                tick: s.tick,
                leg: s.leg,
                signal: s.signal.into(),
                value: s.value,
                limit: s.limit,
            })
            .collect(),
        log_sha256: sha.to_string(),
        log: String::new(),
        log_rate: 1,
        rows_hash: String::new(),
        source: crate::source::get().clone(),
        realtime: None,
        faults_injected: None,
        reconfigurations: None,
        firmware: None,
    }
}

/// For a run whose forces were sent saturated: the `controller.force_lsb_n`
/// that would have carried the largest of them (empty when only angles were).
fn force_lsb_advice(node: &PlantNode, force_lsb: protocol::ForceLsb) -> String {
    let largest = node.rec.largest_saturated_force_n;
    if largest <= 0.0 {
        return String::new();
    }
    let now = force_lsb.newtons();
    match protocol::ForceLsb::finest_fitting(largest) {
        Some(l) => format!(
            "; the largest force sent saturated, {largest:.1} N, fits the field at controller.force_lsb_n = {} (+-{:.0} N; this run: {now}, +-{:.0} N)",
            l.newtons(),
            l.range_n(),
            force_lsb.range_n()
        ),
        None => format!(
            "; the largest force sent saturated, {largest:.1} N, is beyond even controller.force_lsb_n = 8 (+-{:.0} N; this run: {now})",
            protocol::ForceLsb::N8.range_n()
        ),
    }
}

/// What went wrong in the run, first seen first: leg faults, missing
/// commands, sensor values not finite or beyond their field, and the check
/// that stopped the run.
fn problems(
    cfg: &RunConfig,
    stats: &Stats,
    node: &PlantNode,
    end: &walk::LoopEnd,
) -> Vec<crate::summary::Problem> {
    use crate::summary::Problem;
    let rate = cfg.control_rate_hz();
    let at = |k: u32| f64::from(k) / rate;
    let mut out = Vec::new();
    for ev in node.rec.events.iter().filter(|e| e.is_fault) {
        out.push(Problem {
            kind: "leg_fault".into(),
            tick: ev.tick,
            t_s: at(ev.tick),
            leg: Some(ev.leg),
            message: format!(
                "leg {} faulted ({}, state {}) at t = {:.4} s (tick {})",
                ev.leg,
                ev.fault,
                ev.state,
                at(ev.tick),
                ev.tick
            ),
        });
    }
    if let Some((k, leg)) = stats.first_missing {
        out.push(Problem {
            kind: "missing_commands".into(),
            tick: k,
            t_s: at(k),
            leg: Some(leg),
            message: format!(
                "{} command(s) missing, the first from leg {leg} at t = {:.4} s (tick {k})",
                stats.missing_commands,
                at(k)
            ),
        });
    }
    if let Some((k, leg, signal)) = node.rec.first_flagged {
        out.push(Problem {
            kind: "sensor_not_finite".into(),
            tick: k,
            t_s: at(k),
            leg: Some(leg),
            message: format!(
                "{} sensor value(s) not finite, sent as not available; the first: leg {leg} {signal} at t = {:.4} s (tick {k})",
                node.rec.stats.flagged_sensor_values,
                at(k)
            ),
        });
    }
    if let Some(s) = node.rec.saturations.first() {
        out.push(Problem {
            kind: "sensor_out_of_range".into(),
            tick: s.tick,
            t_s: at(s.tick),
            leg: Some(s.leg),
            message: format!(
                "{} sensor value(s) beyond their field, sent saturated; the first: leg {} {} = {:.1} beyond the limit {} at t = {:.4} s (tick {}){}",
                node.rec.stats.saturated_sensor_values,
                s.leg,
                s.signal,
                s.value,
                s.limit,
                at(s.tick),
                s.tick,
                force_lsb_advice(node, cfg.legs[0].force_lsb)
            ),
        });
    }
    for r in &node.rec.reported {
        out.push(Problem {
            kind: r.kind.into(),
            tick: r.tick,
            t_s: at(r.tick),
            leg: r.leg,
            message: r.message.clone(),
        });
    }
    if let Some(p) = &end.problem {
        out.push(p.clone());
    }
    out.sort_by_key(|p| p.tick);
    out
}
