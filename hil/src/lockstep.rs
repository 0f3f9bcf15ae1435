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
use protocol::CanFrame;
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

fn log_frames(
    bus: &mut CandumpWriter,
    t: f64,
    iface: &str,
    frames: &[CanFrame],
) -> Result<(), HilError> {
    frames
        .iter()
        .try_for_each(|f| bus.frame(t, iface, f.raw_id(), f.payload()))
}

/// Sends every leg its configuration and waits for all acknowledgements.
pub fn configure(
    cfg: &RunConfig,
    port: &mut dyn Port,
    bus: &mut CandumpWriter,
    timeout: Duration,
) -> Result<(), HilError> {
    let frames = plant_node::config_frames(&cfg.legs).map_err(HilError::BadInput)?;
    let iface = port.iface().to_string();
    log_frames(bus, 0.0, &iface, &frames)?;
    port.send(0, &frames)
        .map_err(|e| HilError::RunFailed(format!("sending the configuration: {e}")))?;
    let mut acked = vec![false; cfg.legs.len()];
    let deadline = Instant::now() + timeout;
    let mut got = Vec::new();
    while acked.iter().any(|a| !a) {
        if Instant::now() >= deadline {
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
        got.clear();
        port.recv(deadline, &mut got)
            .map_err(|e| HilError::RunFailed(format!("waiting for configuration acks: {e}")))?;
        log_frames(bus, 0.0, &iface, &got)?;
        for f in &got {
            match plant_node::check_ack(&cfg.legs, f) {
                Some(Ok(leg)) => acked[usize::from(leg) - 1] = true,
                Some(Err(m)) => return Err(HilError::RunFailed(m)),
                None => {}
            }
        }
    }
    Ok(())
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
    let n = cfg.legs.len();
    let ticks = cfg.ticks();
    let steps = cfg.steps_per_tick();
    let rate = cfg.control_rate_hz();
    let planners: Vec<Planner> = cfg.legs.iter().map(Planner::new).collect();
    let mut plans: Vec<LegPlan> = Vec::with_capacity(n);
    let mut refs: Vec<[f32; 2]> = vec![[0.0; 2]; n];
    let iface = port.iface().to_string();
    let timeout = Duration::from_secs_f64(cfg.run.lockstep_timeout_s);
    let mut out = Vec::with_capacity(n + 1);
    let mut got = Vec::with_capacity(4 * n);
    for k in 0..ticks {
        let t = f64::from(k) / rate;
        node.tick_frames(k, plant, &mut out);
        log_frames(&mut sinks.bus, t, &iface, &out)?;
        if let Err(e) = port.send(k, &out) {
            return Ok(stopped(k, HilError::RunFailed(format!("tick {k}: {e}"))));
        }
        let deadline = Instant::now() + timeout;
        while !node.complete() {
            got.clear();
            if let Err(e) = port.recv(deadline, &mut got) {
                return Ok(stopped(k, HilError::RunFailed(format!("tick {k}: {e}"))));
            }
            log_frames(&mut sinks.bus, t, &iface, &got)?;
            for f in &got {
                node.on_frame(k, f);
            }
            if got.is_empty() && Instant::now() >= deadline {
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
        }
        plans.clear();
        for (i, p) in planners.iter().enumerate() {
            let plan = p.at_tick(k);
            if let Ok(r) = joint_reference(&plan, cfg.legs[i].link_lengths) {
                refs[i] = r.theta;
            }
            plans.push(plan);
        }
        record::write_row(&mut sinks.csv, stats, t, plant, &plans, &refs, &node.cmds)?;
        for (i, c) in node.cmds.iter().enumerate() {
            plant.set_torque_command(i, c.tau);
        }
        for _ in 0..steps {
            if let Err(d) = plant.step() {
                return Ok(stopped(
                    k + 1,
                    HilError::RunFailed(format!("plant diverged: {d}")),
                ));
            }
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

fn stopped(ticks: u32, e: HilError) -> LoopEnd {
    LoopEnd {
        ticks,
        failure: Some(e),
        interrupted: false,
    }
}
