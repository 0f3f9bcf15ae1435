//! Deterministic lockstep: the plant publishes tick k, waits for every leg's
//! command for tick k, holds it for the plant steps of one control period
//! (zero-order hold), advances, and logs.

use super::tick::TickEngine;
use super::{link_failed, log_frames, stopped, LoopEnd, Sinks};
use crate::bus::PlantNode;
use crate::config::RunConfig;
use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::summary::Stats;
use crate::phases::{Clock, Phase};
use crate::transport::Port;
use plant::Plant;
use std::time::{Duration, Instant};

/// Sends the configuration again to the legs that announced a boot.
fn reconfigure(
    cfg: &RunConfig,
    k: u32,
    t: f64,
    port: &mut dyn Port,
    node: &mut PlantNode,
    bus: &mut CandumpWriter,
) -> Result<(), HilError> {
    let legs: Vec<_> = cfg
        .legs
        .iter()
        .filter(|c| node.rec.needs_config.contains(&c.leg))
        .copied()
        .collect();
    node.rec.needs_config.clear();
    let frames = node.configure(Some(k), &legs).map_err(HilError::BadInput)?;
    log_frames(bus, t, &super::bus_plan(cfg, port, node), &frames)?;
    port.send(k, &frames)
        .map_err(|e| HilError::RunFailed(format!("tick {k}: re-configuring: {e}")))?;
    for c in &legs {
        node.rec.reconfigured.push((k, c.leg, None));
    }
    Ok(())
}

/// How tick 0 waits for a master that has no handshake to answer first
/// (an actuator profile's): up to `timeout` (None: as long as it takes, a
/// master started by hand) or until `stop`.
#[derive(Clone, Copy)]
pub struct FirstWait<'a> {
    /// The longest wait for the master's first frame.
    pub timeout: Option<Duration>,
    /// Set by Ctrl-C.
    pub stop: Option<&'a std::sync::atomic::AtomicBool>,
}

/// How often a wait without end looks at the stop flag.
const STOP_POLL: Duration = Duration::from_millis(100);

/// Runs the lockstep loop for every tick of the run; with `timed`, the loop's
/// time by phase is in [`LoopEnd::times`]; `first`: how tick 0 waits for a
/// master without a handshake.
#[allow(clippy::too_many_arguments)]
pub fn run_loop(
    cfg: &RunConfig,
    plant: &mut Plant,
    port: &mut dyn Port,
    node: &mut PlantNode,
    sinks: &mut Sinks,
    stats: &mut Stats,
    progress: &mut dyn FnMut(u32, Option<super::RealtimeTally>) -> bool,
    timed: bool,
    first: Option<FirstWait<'_>>,
) -> Result<LoopEnd, HilError> {
    let mut eng = TickEngine::new(cfg, super::bus_plan(cfg, port, node));
    eng.clock = Clock::new(timed);
    eng.gather = true;
    let mut end = ticks(
        cfg, plant, port, node, sinks, stats, progress, &mut eng, first,
    )?;
    end.times = eng.clock.times();
    Ok(end)
}

#[allow(clippy::too_many_arguments)]
fn ticks(
    cfg: &RunConfig,
    plant: &mut Plant,
    port: &mut dyn Port,
    node: &mut PlantNode,
    sinks: &mut Sinks,
    stats: &mut Stats,
    progress: &mut dyn FnMut(u32, Option<super::RealtimeTally>) -> bool,
    eng: &mut TickEngine<'_>,
    mut first: Option<FirstWait<'_>>,
) -> Result<LoopEnd, HilError> {
    let ticks = cfg.ticks();
    let rate = cfg.control_rate_hz();
    let timeout = Duration::from_secs_f64(cfg.run.lockstep_timeout_s);
    // With faults injected, a missing command is expected: wait at most
    // `command_timeout_s` for it, then apply the missing-command policy; the
    // run gives up only when no leg answers for `lockstep_timeout_s`.
    let faulty = cfg.faults.active();
    let per_tick = if faulty {
        Duration::from_secs_f64(cfg.run.command_timeout_s)
    } else {
        timeout
    };
    let zero = cfg.run.missing_command == crate::config::MissingCommand::Zero;
    let mut last_answer = Instant::now();
    for k in 0..ticks {
        let t = f64::from(k) / rate;
        eng.open(k, t, plant, node, &mut sinks.bus)?;
        if let Err(e) = port.send(k, &eng.out) {
            return Ok(link_failed(cfg, k, e));
        }
        eng.clock.lap(Phase::Link);
        let mut deadline = Instant::now() + per_tick;
        // Tick 0 of a master without a handshake: its first frame is waited
        // for as long as `first` says.
        let far = Instant::now() + Duration::from_secs(365 * 86_400);
        let waiting = first.take();
        if let Some(w) = waiting {
            deadline = w.timeout.map_or(far, |t| Instant::now() + t);
        }
        let mut heard = false;
        // The master is there once a frame to one of the plant's nodes came
        // (it was answered or commanded), not at a stranger's frame.
        let mut met = false;
        let withheld_before = port.info().withheld_commands;
        // Commands withheld by fault injection this tick will not come: the
        // wait ends as soon as every leg answered or had its command
        // withheld, so the tick closes as in-process, whatever the link.
        let withheld = |port: &dyn Port| port.info().withheld_commands - withheld_before;
        // The frames of the tick are logged as one batch once the wait ends
        // (also when it ends the run): over a real link they come in reads
        // that split them where the timing falls.
        let early = 'wait: {
            while !node.complete() && node.answered() as u64 + withheld(port) < node.legs() as u64 {
                eng.got.clear();
                let until = match waiting {
                    Some(w) if !met => {
                        if w.stop
                            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
                        {
                            break 'wait Some(stopped(
                                k,
                                HilError::Stopped(
                                    "while waiting for the master's first frame".into(),
                                ),
                            ));
                        }
                        deadline.min(Instant::now() + STOP_POLL)
                    }
                    _ => deadline,
                };
                if let Err(e) = port.recv(until, &mut eng.got) {
                    break 'wait Some(link_failed(cfg, k, e));
                }
                eng.clock.lap(Phase::Link);
                let empty = eng.got.is_empty();
                heard |= !empty;
                eng.take(k, t, node, &mut sinks.bus)?;
                if !eng.replies.is_empty() {
                    if let Err(e) = port.send(k, &eng.replies) {
                        break 'wait Some(link_failed(cfg, k, e));
                    }
                    eng.clock.lap(Phase::Link);
                }
                if !node.rec.needs_config.is_empty() {
                    eng.flush(t, &mut sinks.bus)?;
                    reconfigure(cfg, k, t, port, node, &mut sinks.bus)?;
                    eng.clock.lap(Phase::Frames);
                    continue;
                }
                if empty && (port.info().quiescent || Instant::now() >= deadline) {
                    break;
                }
                met |= !eng.replies.is_empty() || node.any_command();
                if met && waiting.is_some() && deadline > Instant::now() + per_tick {
                    // The master is there: the rest of its tick as any other.
                    deadline = Instant::now() + per_tick;
                }
                // A master the plant answers is at work (setting its drives
                // up by SDO, say): its tick's wait starts again.
                if node.traffic.one_sender && !eng.replies.is_empty() {
                    deadline = deadline.max(Instant::now() + per_tick);
                }
            }
            None
        };
        eng.flush(t, &mut sinks.bus)?;
        if let Some(end) = early {
            return Ok(end);
        }
        // Any frame from the controllers (even a stale one or one withheld
        // by fault injection) shows they are alive.
        if node.complete() || heard || withheld(port) > 0 {
            last_answer = Instant::now();
        }
        // The profile may close the tick itself (a drive going on without
        // a late RPDO); its frames follow the tick's.
        if !node.complete() && eng.expire(k, t, node, &mut sinks.bus)? {
            if let Err(e) = port.send(k, &eng.replies) {
                return Ok(link_failed(cfg, k, e));
            }
        }
        if !node.complete() {
            if !faulty || last_answer.elapsed() >= timeout {
                return Ok(stopped(
                    k,
                    HilError::RunFailed(format!(
                        "lockstep: no command for tick {k} from leg(s) {:?} within {:.1} s over {}",
                        node.missing_legs(),
                        timeout.as_secs_f64(),
                        cfg.run.transport.name()
                    )),
                ));
            }
            node.apply_missing_policy(zero);
        }
        if let Some(e) = eng.close(k, plant, node, sinks, stats)? {
            let mut end = stopped(k + 1, e);
            end.problem = eng.problem.take();
            return Ok(end);
        }
        let go_on = progress(k + 1, None);
        eng.clock.lap(Phase::Bookkeeping);
        if !go_on {
            return Ok(LoopEnd {
                ticks: k + 1,
                interrupted: true,
                ..LoopEnd::default()
            });
        }
    }
    Ok(LoopEnd {
        ticks,
        ..LoopEnd::default()
    })
}
