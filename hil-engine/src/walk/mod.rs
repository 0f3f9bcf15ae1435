//! The walk: the configuration exchange, then tick after tick until the
//! run's end, paced by the plant ([`lockstep`]) or by the wall clock
//! ([`realtime`]); both share the per-tick work of [`tick::TickEngine`].

pub mod lockstep;
pub mod realtime;
pub mod tick;

use crate::config::RunConfig;
use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::csv::CsvWriter;
use crate::plant_node;
use crate::transport::Port;
use protocol::{AckResult, CanFrame};
use std::time::{Duration, Instant};

/// Where the run's logs go as it runs.
pub struct Sinks {
    /// `ticks.csv`.
    pub csv: CsvWriter,
    /// `bus.log`.
    pub bus: CandumpWriter,
}

/// What the loop reports when it ends.
pub struct LoopEnd {
    /// Ticks completed (rows written).
    pub ticks: u32,
    /// Why it stopped early, if it did.
    pub failure: Option<HilError>,
    /// True when stopped by the user (Ctrl-C).
    pub interrupted: bool,
}

pub(crate) fn log_frames(
    bus: &mut CandumpWriter,
    t: f64,
    iface: &str,
    frames: &[CanFrame],
) -> Result<(), HilError> {
    frames
        .iter()
        .try_for_each(|f| bus.frame(t, iface, f.raw_id(), f.payload()))
}

/// How long the plant waits for acknowledgements before it sends the
/// configuration again to the legs that have not answered. A node that
/// boots (or a `hil controller` that opens its CAN socket) after the first
/// send still gets configured.
pub const CONFIG_RETRY: Duration = Duration::from_millis(250);

/// Sends every leg its configuration and waits for all acknowledgements,
/// re-sending to silent legs every [`CONFIG_RETRY`] until `timeout`.
pub fn configure(
    cfg: &RunConfig,
    port: &mut dyn Port,
    bus: &mut CandumpWriter,
    timeout: Duration,
) -> Result<(), HilError> {
    let iface = port.info().iface.to_string();
    let mut acked = vec![false; cfg.legs.len()];
    let deadline = Instant::now() + timeout;
    let mut got = Vec::new();
    while acked.iter().any(|a| !a) {
        let now = Instant::now();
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
                timeout.as_secs_f64(),
                cfg.run.transport.name()
            )));
        }
        let pending: Vec<_> = cfg
            .legs
            .iter()
            .filter(|c| !acked[usize::from(c.leg) - 1])
            .copied()
            .collect();
        let frames = plant_node::config_frames(&pending).map_err(HilError::BadInput)?;
        log_frames(bus, 0.0, &iface, &frames)?;
        port.send(0, &frames)
            .map_err(|e| HilError::RunFailed(format!("sending the configuration: {e}")))?;
        let round = (now + CONFIG_RETRY).min(deadline);
        while Instant::now() < round && acked.iter().any(|a| !a) {
            got.clear();
            port.recv(round, &mut got)
                .map_err(|e| HilError::RunFailed(format!("waiting for configuration acks: {e}")))?;
            log_frames(bus, 0.0, &iface, &got)?;
            for f in &got {
                match plant_node::check_ack(&cfg.legs, f) {
                    Some(Ok(leg)) => acked[usize::from(leg) - 1] = true,
                    // A set that arrived incomplete or garbled is sent again.
                    Some(Err((AckResult::Incomplete | AckResult::HashMismatch, _))) => {}
                    Some(Err((_, m))) => return Err(HilError::RunFailed(m)),
                    None => {}
                }
            }
            if got.is_empty() && port.info().quiescent {
                break;
            }
        }
    }
    Ok(())
}

/// A loop that stopped at `ticks` because of `e`.
pub fn stopped(ticks: u32, e: HilError) -> LoopEnd {
    LoopEnd {
        ticks,
        failure: Some(e),
        interrupted: false,
    }
}
