//! Deterministic lockstep: the plant publishes tick k, waits for every leg's
//! command for tick k, holds it for the plant steps of one control period
//! (zero-order hold), advances, and logs.

use crate::config::RunConfig;
use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::csv::CsvWriter;
use crate::log::summary::Stats;
use crate::plant_node::{self, PlantNode};
use crate::record;
use crate::transport::Port;
use controller::kinematics::joint_reference;
use controller::trajectory::{LegPlan, Planner};
use plant::Plant;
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
        .filter(|c| node.needs_config.contains(&c.leg))
        .copied()
        .collect();
    node.needs_config.clear();
    let frames = plant_node::config_frames(&legs).map_err(HilError::BadInput)?;
    log_frames(bus, t, port.info().iface, &frames)?;
    port.send(k, &frames)
        .map_err(|e| HilError::RunFailed(format!("tick {k}: re-configuring: {e}")))?;
    for c in &legs {
        node.reconfigured.push((k, c.leg, None));
    }
    Ok(())
}

/// The per-tick work both pacing modes share: open a tick (its frames),
/// take the frames that arrive, close it (log the row, apply the commands,
/// step the plant through one control period).
pub struct TickEngine<'a> {
    cfg: &'a RunConfig,
    planners: Vec<Planner>,
    plans: Vec<LegPlan>,
    refs: Vec<[f32; 2]>,
    /// The frames that open the current tick.
    pub out: Vec<CanFrame>,
    /// Frames received in the current wait.
    pub got: Vec<CanFrame>,
    iface: String,
    steps: u32,
}

impl<'a> TickEngine<'a> {
    /// An engine for `cfg` on a port whose interface is `iface`.
    pub fn new(cfg: &'a RunConfig, iface: &str) -> Self {
        let n = cfg.legs.len();
        Self {
            cfg,
            planners: cfg.legs.iter().map(Planner::new).collect(),
            plans: Vec::with_capacity(n),
            refs: vec![[0.0; 2]; n],
            out: Vec::with_capacity(n + 1),
            got: Vec::with_capacity(4 * n),
            iface: iface.to_string(),
            steps: cfg.steps_per_tick(),
        }
    }

    /// Builds and logs (at time `t`) the frames that open tick `k`.
    pub fn open(
        &mut self,
        k: u32,
        t: f64,
        plant: &Plant,
        node: &mut PlantNode,
        bus: &mut CandumpWriter,
    ) -> Result<(), HilError> {
        node.tick_frames(k, plant, &mut self.out);
        log_frames(bus, t, &self.iface, &self.out)
    }

    /// Logs (at time `t`) and takes the frames in `self.got` as tick `k`'s.
    pub fn take(
        &mut self,
        k: u32,
        t: f64,
        node: &mut PlantNode,
        bus: &mut CandumpWriter,
    ) -> Result<(), HilError> {
        log_frames(bus, t, &self.iface, &self.got)?;
        for f in &self.got {
            node.on_frame(k, f);
        }
        Ok(())
    }

    /// As [`TickEngine::take`] for frames read after the tick's deadline:
    /// every frame is logged, but command frames are not applied (their
    /// tick missed them); returns how many were dropped.
    pub fn take_late(
        &mut self,
        k: u32,
        t: f64,
        node: &mut PlantNode,
        bus: &mut CandumpWriter,
    ) -> Result<usize, HilError> {
        log_frames(bus, t, &self.iface, &self.got)?;
        let mut dropped = 0;
        for f in &self.got {
            match protocol::id::unpack(f.raw_id()) {
                Ok((protocol::Function::Command, _)) => dropped += 1,
                _ => node.on_frame(k, f),
            }
        }
        Ok(dropped)
    }

    /// Writes tick `k`'s row, applies its commands and steps the plant one
    /// control period. A divergence is returned as the run's failure.
    pub fn close(
        &mut self,
        k: u32,
        plant: &mut Plant,
        node: &PlantNode,
        sinks: &mut Sinks,
        stats: &mut Stats,
    ) -> Result<Option<HilError>, HilError> {
        let t = f64::from(k) / self.cfg.control_rate_hz();
        self.plans.clear();
        for (i, p) in self.planners.iter().enumerate() {
            let plan = p.at_tick(k);
            if let Ok(r) = joint_reference(&plan, self.cfg.legs[i].link_lengths) {
                self.refs[i] = r.theta;
            }
            self.plans.push(plan);
        }
        record::write_row(
            &mut sinks.csv,
            stats,
            t,
            plant,
            &self.plans,
            &self.refs,
            &node.cmds,
        )?;
        for (i, c) in node.cmds.iter().enumerate() {
            plant.set_torque_command(i, c.tau);
        }
        for _ in 0..self.steps {
            if let Err(d) = plant.step() {
                return Ok(Some(HilError::RunFailed(format!("plant diverged: {d}"))));
            }
        }
        Ok(None)
    }
}

/// Runs the lockstep loop for every tick of the run.
#[allow(clippy::too_many_arguments)]
pub fn run_loop(
    cfg: &RunConfig,
    plant: &mut Plant,
    port: &mut dyn Port,
    node: &mut PlantNode,
    sinks: &mut Sinks,
    stats: &mut Stats,
    progress: &mut dyn FnMut(u32) -> bool,
) -> Result<LoopEnd, HilError> {
    let ticks = cfg.ticks();
    let rate = cfg.control_rate_hz();
    let timeout = Duration::from_secs_f64(cfg.run.lockstep_timeout_s);
    let mut eng = TickEngine::new(cfg, port.info().iface);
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
            return Ok(stopped(
                k,
                HilError::RunFailed(format!("tick {k} over {}: {e}", cfg.run.transport.name())),
            ));
        }
        let deadline = Instant::now() + per_tick;
        let mut heard = false;
        while !node.complete() {
            eng.got.clear();
            if let Err(e) = port.recv(deadline, &mut eng.got) {
                return Ok(stopped(
                    k,
                    HilError::RunFailed(format!("tick {k} over {}: {e}", cfg.run.transport.name())),
                ));
            }
            let empty = eng.got.is_empty();
            heard |= !empty;
            eng.take(k, t, node, &mut sinks.bus)?;
            if !node.needs_config.is_empty() {
                reconfigure(cfg, k, t, port, node, &mut sinks.bus)?;
                continue;
            }
            if empty && (port.info().quiescent || Instant::now() >= deadline) {
                break;
            }
        }
        // Any frame from the controllers (even a stale one) shows they are alive.
        if node.complete() || heard {
            last_answer = Instant::now();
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
            return Ok(stopped(k + 1, e));
        }
        if !progress(k + 1) {
            return Ok(LoopEnd {
                ticks: k + 1,
                failure: None,
                interrupted: true,
            });
        }
    }
    Ok(LoopEnd {
        ticks,
        failure: None,
        interrupted: false,
    })
}

/// A loop that stopped at `ticks` because of `e`.
pub fn stopped(ticks: u32, e: HilError) -> LoopEnd {
    LoopEnd {
        ticks,
        failure: Some(e),
        interrupted: false,
    }
}
