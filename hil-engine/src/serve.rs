//! `hil controller`: the leg controllers' side of a bus, serving frames
//! until the plant goes quiet or the link closes.

use crate::config::{Mode, RunConfig};
use crate::error::HilError;
use crate::host::ControllerHost;
use crate::run::{busy_poll, node_settings, Event, Notify};
use crate::transport::{self, LinkError, OpenRequest, Port, Side, TransportKind};
use protocol::{Message, TickTracker, PLANT};
use std::time::{Duration, Instant};

/// Why serving ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ServeEnd {
    /// No frame from the plant for the idle timeout after traffic had started.
    PlantQuiet,
    /// The link closed (the plant went away).
    Closed(String),
}

impl std::fmt::Display for ServeEnd {
    /// How the serving ended, in words: the plant's end of a run is the
    /// ordinary end, not a crash (the run's folder holds its outcome).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::PlantQuiet => f.write_str("the plant went quiet: its run is over (its summary.json has the outcome)"),
            Self::Closed(why) => write!(
                f,
                "the plant closed the link: its run is over (its summary.json has the outcome; the link said: {why})"
            ),
        }
    }
}

/// Serves frames: every received frame goes to the nodes; their replies go
/// back in one send per received burst. Waits up to `first_timeout` for the
/// plant's first frame and `idle_timeout` between frames after that.
pub fn serve(
    port: &mut dyn Port,
    host: &mut ControllerHost,
    first_timeout: Duration,
    idle_timeout: Duration,
) -> Result<ServeEnd, HilError> {
    let mut frames = Vec::new();
    let mut replies = Vec::new();
    let mut ticks = TickTracker::new();
    let mut last_rx = Instant::now();
    let mut started = false;
    loop {
        frames.clear();
        let wait = if started { idle_timeout } else { first_timeout };
        if let Err(e) = port.recv(Instant::now() + Duration::from_millis(100), &mut frames) {
            return Ok(ServeEnd::Closed(e.to_string()));
        }
        if frames.is_empty() {
            if last_rx.elapsed() > wait {
                if started {
                    return Ok(ServeEnd::PlantQuiet);
                }
                return Err(HilError::RunFailed(format!(
                    "no frame from the plant within {:.1} s on {}",
                    wait.as_secs_f64(),
                    port.info().iface
                )));
            }
            continue;
        }
        started = true;
        last_rx = Instant::now();
        replies.clear();
        for f in &frames {
            if let Ok((PLANT, Message::Sync(s))) = Message::parse_addressed(f) {
                ticks.on_sync(s.counter);
            }
            host.handle(f, |r| replies.push(r));
        }
        if !replies.is_empty() {
            let tick = ticks.tick().unwrap_or(0);
            if let Err(e) = port.send(tick, &replies) {
                return Ok(ServeEnd::Closed(e.to_string()));
            }
        }
    }
}

/// `hil controller`: serves `legs` of `cfg` on the configured bus (the
/// controllers' end of `serial:PATH` or `can:IFACE`) until the plant goes
/// quiet. In real time, pinned, niced and scheduled as the run asks;
/// `notify` hears how it started.
pub fn serve_controllers(
    cfg: &RunConfig,
    legs: &[u8],
    notify: Option<&Notify>,
) -> Result<ServeEnd, HilError> {
    // Under bus.profile = "dbc" over a serial link `hil run --dbc` started
    // it: the firmware speaks its own frames to the run's DBC gateway.
    let behind_gateway = cfg.bus.profile.name == crate::bus::dbc::profile::PROFILE.name
        && !matches!(cfg.run.transport, TransportKind::Can(_));
    if cfg.bus.profile.name != crate::bus::PROFILES[0].name && !behind_gateway {
        return Err(HilError::BadInput(format!(
            "bus.profile = \"{}\": `hil controller` runs this project's leg firmware, which speaks the hil profile; under {} the master is your own program (docs/ACTUATORS.md)",
            cfg.bus.profile.name, cfg.bus.profile.name
        )));
    }
    let req = OpenRequest {
        kind: &cfg.run.transport,
        side: Side::Controllers,
        legs,
        n_legs: cfg.legs.len() as u8,
        node_settings: node_settings(cfg),
        busy_poll: busy_poll(cfg),
        qemu_machine: crate::transport::firmware::default_machine(),
        qemu_firmware: None,
        out: std::path::Path::new("."),
        traffic: crate::bus::traffic::HIL,
    };
    let mut link = transport::open(&req).map_err(|e| match e {
        LinkError::Unavailable(m) => HilError::BadInput(m),
        e => HilError::RunFailed(format!("transport {}: {e}", cfg.run.transport.name())),
    })?;
    let mut host = ControllerHost::new(legs, node_settings(cfg));
    let realtime = cfg.run.mode == Mode::Realtime;
    let _pin = crate::os::rt::Pin::to(cfg.run.cpu.filter(|_| realtime))?;
    let nice = if realtime { cfg.run.nice } else { 0 };
    let _nice = crate::os::rt::Nice::set(nice)?;
    let (sched, asked) = match cfg.run.mode {
        Mode::Realtime => (
            crate::os::rt::enter(cfg.run.rt_priority),
            cfg.run.rt_priority,
        ),
        Mode::Lockstep => (crate::os::rt::Sched::Normal("lockstep".into()), 0),
    };
    if let Some(n) = notify {
        let cpus =
            crate::os::affinity::get(0).map_or("?".into(), |c| crate::os::affinity::list(&c));
        n(Event::ControllersServing {
            legs: legs.to_vec(),
            transport: cfg.run.transport.name(),
            scheduling: sched.json().to_string(),
            refusal: sched.refusal(asked),
            nice,
            cpus,
        });
    }
    serve(
        link.port.as_mut(),
        &mut host,
        Duration::from_secs(30),
        Duration::from_secs_f64(cfg.run.lockstep_timeout_s.max(1.0) * 2.0),
    )
}
