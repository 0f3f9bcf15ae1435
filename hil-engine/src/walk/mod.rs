//! The walk: the configuration exchange, then tick after tick until the
//! run's end, paced by the plant ([`lockstep`]) or by the wall clock
//! ([`realtime`]); both share the per-tick work of [`tick::TickEngine`].

pub mod health;
pub mod lockstep;
pub mod realtime;
pub mod tick;

use crate::bus::{Ack, PlantNode};
use crate::config::RunConfig;
use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::rows::RowLogs;
use crate::transport::layout::BusPlan;
use crate::transport::Port;
use protocol::CanFrame;
use std::time::{Duration, Instant};

/// A real-time run's trouble so far (for a progress bar).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RealtimeTally {
    /// Ticks whose command missed its deadline.
    pub misses: u64,
    /// Times the plant fell behind the wall clock.
    pub stalls: u64,
}

/// Where the run's logs go as it runs.
pub struct Sinks {
    /// The rows' logs: `ticks.csv`, `run.mcap` (either, both or none).
    pub rows: RowLogs,
    /// `bus.log`.
    pub bus: CandumpWriter,
    /// `plant.csv`, when `run.plant_log` names a leg.
    pub plant: Option<crate::log::plant::PlantLog>,
    /// `actuators.csv`, when the profile has actuators of its own and rows are logged.
    pub actuators: Option<crate::log::actuators::ActuatorLog>,
}

/// What the loop reports when it ends.
#[derive(Default)]
pub struct LoopEnd {
    /// Ticks completed (rows written).
    pub ticks: u32,
    /// Why it stopped early, if it did.
    pub failure: Option<HilError>,
    /// True when stopped by the user (Ctrl-C).
    pub interrupted: bool,
    /// The health check (or divergence) that stopped it, if one did.
    pub problem: Option<crate::summary::Problem>,
    /// The loop's time by phase, when it was timed.
    pub times: Option<crate::phases::Times>,
}

/// Queues `frames`, all sent at time `t`, each on the interface of its
/// bus (a broadcast once per bus, as candump on each interface would see
/// it); on each bus they go in arbitration order, the lowest identifier
/// first, after whatever that bus still carries ([`CandumpWriter::queue`]).
pub(crate) fn log_frames(
    bus: &mut CandumpWriter,
    t: f64,
    plan: &BusPlan,
    frames: &[CanFrame],
) -> Result<(), HilError> {
    // (bus, id, frame), in a buffer the writer keeps between calls.
    let mut on_bus = std::mem::take(&mut bus.arbitration);
    on_bus.clear();
    for (i, f) in frames.iter().enumerate() {
        let key = f.arbitration_key();
        on_bus.extend(plan.buses_of(f).map(|b| (b as u16, key, i as u16)));
    }
    // Stable: frames of one identifier keep their order; one sender's
    // keep the order it sent them in.
    if plan.traffic.one_sender {
        on_bus.sort_by_key(|&(b, _, _)| b);
    } else {
        on_bus.sort_by_key(|&(b, key, _)| (b, key));
    }
    for &(b, _, i) in &on_bus {
        let (b, f) = (usize::from(b), &frames[usize::from(i)]);
        bus.queue_on(t, &plan.ifaces[b], b, f.id_word(), f.payload());
    }
    bus.arbitration = on_bus;
    Ok(())
}

/// The bus layout the run's frames are logged by.
pub(crate) fn bus_plan(cfg: &RunConfig, port: &dyn Port, node: &PlantNode) -> BusPlan {
    cfg.run
        .transport
        .plan(port.info().iface, cfg.legs.len() as u8, node.traffic)
        .at_bitrate(cfg.bus.bitrate_bps)
}

pub use crate::bus::CONFIG_RETRY;

/// Sends every leg its configuration and waits for all acknowledgements,
/// re-sending to silent legs every [`CONFIG_RETRY`] until `timeout` (`None`:
/// as long as it takes, for a controller started by hand) or until `stop`.
/// A profile without a handshake starts at once.
pub fn configure(
    cfg: &RunConfig,
    node: &PlantNode,
    port: &mut dyn Port,
    bus: &mut CandumpWriter,
    timeout: Option<Duration>,
    stop: Option<&std::sync::atomic::AtomicBool>,
) -> Result<(), HilError> {
    let plan = bus_plan(cfg, port, node);
    let mut acked = vec![false; cfg.legs.len()];
    let far = Instant::now() + Duration::from_secs(365 * 86_400);
    let deadline = timeout.map_or(far, |t| Instant::now() + t);
    let mut got = Vec::new();
    if node
        .configure(None, &cfg.legs)
        .map_err(HilError::BadInput)?
        .is_empty()
    {
        return Ok(());
    }
    while acked.iter().any(|a| !a) {
        let now = Instant::now();
        if stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed)) {
            return Err(HilError::Stopped(
                "while waiting for the controllers' configuration acknowledgements".into(),
            ));
        }
        if now >= deadline {
            let missing: Vec<String> = acked
                .iter()
                .enumerate()
                .filter(|(_, a)| !**a)
                .map(|(i, _)| (i + 1).to_string())
                .collect();
            return Err(HilError::RunFailed(format!(
                "no configuration acknowledgement from leg(s) {} within {:.1} s over {}",
                missing.join(", "),
                timeout.unwrap_or_default().as_secs_f64(),
                cfg.run.transport.name()
            )));
        }
        let pending: Vec<_> = cfg
            .legs
            .iter()
            .filter(|c| !acked[usize::from(c.leg) - 1])
            .copied()
            .collect();
        let frames = node.configure(None, &pending).map_err(HilError::BadInput)?;
        log_frames(bus, 0.0, &plan, &frames)?;
        // A link whose far end nobody reads yet (a PTY before `hil
        // controller` opens it) fills up and refuses more: that is waiting,
        // not failing; a closed link is a failure.
        match port.send(0, &frames) {
            Ok(()) => {}
            Err(crate::transport::LinkError::Io(_)) => {}
            Err(e) => {
                return Err(HilError::RunFailed(format!(
                    "sending the configuration: {e}"
                )))
            }
        }
        let round = (now + CONFIG_RETRY).min(deadline);
        while Instant::now() < round && acked.iter().any(|a| !a) {
            got.clear();
            port.recv(round, &mut got)
                .map_err(|e| HilError::RunFailed(format!("waiting for configuration acks: {e}")))?;
            log_frames(bus, 0.0, &plan, &got)?;
            for f in &got {
                match node.ack(&cfg.legs, f) {
                    Some(Ack::Accepted(leg)) => acked[usize::from(leg) - 1] = true,
                    // A set that arrived incomplete or garbled is sent again.
                    Some(Ack::Retry) | None => {}
                    Some(Ack::Refused(m)) => return Err(HilError::RunFailed(m)),
                }
            }
            if got.is_empty() && port.info().quiescent {
                break;
            }
        }
    }
    Ok(())
}

/// A loop that stopped at tick `k` because the link failed with `e`.
pub fn link_failed(cfg: &RunConfig, k: u32, e: impl std::fmt::Display) -> LoopEnd {
    stopped(
        k,
        HilError::RunFailed(format!("tick {k} over {}: {e}", cfg.run.transport.name())),
    )
}

/// A loop that stopped at `ticks` because of `e`.
pub fn stopped(ticks: u32, e: HilError) -> LoopEnd {
    LoopEnd {
        ticks,
        failure: Some(e),
        ..LoopEnd::default()
    }
}
