//! The per-tick work both pacing modes share.

use super::{log_frames, Sinks};
use crate::bus::PlantNode;
use crate::config::RunConfig;
use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::columns::{leg_index, LegCol};
use crate::log::summary::Stats;
use crate::phases::{Clock, Phase};
use crate::record;
use crate::transport::layout::BusPlan;
use controller::kinematics::joint_reference;
use controller::trajectory::{LegPlan, Planner};
use plant::Plant;
use protocol::CanFrame;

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
    /// The answers to them (an actuator's replies), to be sent at once.
    pub replies: Vec<CanFrame>,
    /// With [`TickEngine::gather`]: the frames taken since the tick opened
    /// (or since the last answer), not yet logged.
    gathered: Vec<CanFrame>,
    /// Log the frames of one logical instant as one batch, however the
    /// link split them into reads (lockstep: every frame of tick k is sent
    /// at the tick's time, in arbitration order); off, each read is logged
    /// as it comes (real time: each read at its own time).
    pub gather: bool,
    plan: BusPlan,
    steps: u32,
    health: super::health::Health,
    /// The problem that made [`TickEngine::close`] end the run.
    pub problem: Option<crate::summary::Problem>,
    /// The phases' clock (off unless the run is timed by phase).
    pub clock: Clock,
}

impl<'a> TickEngine<'a> {
    /// An engine for `cfg` whose frames are logged by the bus layout `plan`.
    pub fn new(cfg: &'a RunConfig, plan: BusPlan) -> Self {
        let n = cfg.legs.len();
        Self {
            cfg,
            planners: cfg.legs.iter().map(Planner::new).collect(),
            plans: Vec::with_capacity(n),
            refs: vec![[0.0; 2]; n],
            out: Vec::with_capacity(n + 1),
            got: Vec::with_capacity(4 * n),
            replies: Vec::new(),
            gathered: Vec::with_capacity(4 * n),
            gather: false,
            plan,
            steps: cfg.steps_per_tick(),
            health: super::health::Health::new(cfg),
            problem: None,
            clock: Clock::new(false),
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
        self.clock.lap(Phase::Frames);
        let logged = log_frames(bus, t, &self.plan, &self.out);
        self.clock.lap(Phase::BusLog);
        logged
    }

    /// Logs (at time `t`) and takes the frames in `self.got` as tick `k`'s;
    /// their answers are in `self.replies`, logged, for the caller to send.
    pub fn take(
        &mut self,
        k: u32,
        t: f64,
        node: &mut PlantNode,
        bus: &mut CandumpWriter,
    ) -> Result<(), HilError> {
        if self.gather {
            self.gathered.extend_from_slice(&self.got);
        } else {
            log_frames(bus, t, &self.plan, &self.got)?;
        }
        self.clock.lap(Phase::BusLog);
        self.replies.clear();
        for f in &self.got {
            node.on_frame(k, f, &mut self.replies);
        }
        self.clock.lap(Phase::Frames);
        if !self.replies.is_empty() {
            // An answer follows the frames it answers on the bus.
            self.flush(t, bus)?;
            log_frames(bus, t, &self.plan, &self.replies)?;
            self.clock.lap(Phase::BusLog);
        }
        Ok(())
    }

    /// Tick `k`'s wait ran out with commands missing: whether the profile
    /// closed the tick itself ([`PlantNode::expire`]); its frames, logged
    /// at time `t`, are in `self.replies` for the caller to send.
    pub fn expire(
        &mut self,
        k: u32,
        t: f64,
        node: &mut PlantNode,
        bus: &mut CandumpWriter,
    ) -> Result<bool, HilError> {
        let closed = node.expire(k, &mut self.replies);
        self.clock.lap(Phase::Frames);
        if !self.replies.is_empty() {
            self.flush(t, bus)?;
            log_frames(bus, t, &self.plan, &self.replies)?;
            self.clock.lap(Phase::BusLog);
        }
        Ok(closed)
    }

    /// Logs (at time `t`) the frames gathered and not yet logged
    /// ([`TickEngine::gather`]) as one batch, in arbitration order: the
    /// log then does not depend on how the link split them into reads.
    pub fn flush(&mut self, t: f64, bus: &mut CandumpWriter) -> Result<(), HilError> {
        if self.gathered.is_empty() {
            return Ok(());
        }
        let logged = log_frames(bus, t, &self.plan, &self.gathered);
        self.gathered.clear();
        self.clock.lap(Phase::BusLog);
        logged
    }

    /// As [`TickEngine::take`] for frames read after the tick's deadline:
    /// every frame is logged, but command frames are not applied (their
    /// tick missed them) unless the profile's actuators have a loop of
    /// their own (they answer and take them); returns how many were late.
    pub fn take_late(
        &mut self,
        k: u32,
        t: f64,
        node: &mut PlantNode,
        bus: &mut CandumpWriter,
    ) -> Result<usize, HilError> {
        log_frames(bus, t, &self.plan, &self.got)?;
        let mut dropped = 0;
        self.replies.clear();
        // Actuators of their own answer and take a command whenever it
        // comes, as a drive does; it is still counted late.
        let answers = node.inner_loop();
        for f in &self.got {
            if node.is_command(f) {
                dropped += 1;
                if !answers {
                    continue;
                }
            }
            node.on_frame(k, f, &mut self.replies);
        }
        log_frames(bus, t, &self.plan, &self.replies)?;
        Ok(dropped)
    }

    /// Writes tick `k`'s row, applies its commands and steps the plant one
    /// control period. A divergence or a failed health check is returned
    /// as the run's failure (and kept in [`TickEngine::problem`]).
    pub fn close(
        &mut self,
        k: u32,
        plant: &mut Plant,
        node: &mut PlantNode,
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
        self.clock.lap(Phase::Bookkeeping);
        // Every frame of this tick that ends before the next one's start is
        // final (a later frame cannot end before it): written, and in this
        // row's tap for run.mcap.
        sinks
            .bus
            .release(f64::from(k + 1) / self.cfg.control_rate_hz())?;
        self.clock.lap(Phase::BusLog);
        // The outputs the row reads (computed on first use) are the plant's work.
        plant.legs();
        self.clock.lap(Phase::Plant);
        // A fault a leg dated earlier than the plant heard it: the held
        // rows since then carry it (one time per fault in ticks.csv).
        for d in node.rec.take_dated() {
            sinks.rows.date(
                d.tick,
                d.seen,
                &[
                    (leg_index(d.idx, LegCol::State), u64::from(d.state)),
                    (leg_index(d.idx, LegCol::Fault), u64::from(d.fault)),
                ],
            );
        }
        record::write_row(
            &mut sinks.rows,
            &mut sinks.bus,
            stats,
            k,
            t,
            plant,
            &self.plans,
            &self.refs,
            &node.rec.cmds,
            &mut self.clock,
        )?;
        if let Some(a) = &mut sinks.actuators {
            if k.is_multiple_of(self.cfg.run.log_rate) {
                a.row(t, |v| node.actuator_row(v))?;
            }
        }
        // Actuators of their own set the torque at every step below.
        let inner = node.inner_loop();
        if !inner {
            for (i, c) in node.rec.cmds.iter().enumerate() {
                plant.set_torque_command(i, c.tau);
            }
        }
        for _ in 0..self.steps {
            if inner {
                for i in 0..node.legs() {
                    if let Some(tau) = node.torque(i, plant) {
                        plant.set_torque_command(i, tau);
                    }
                }
            }
            let stepped = plant.step();
            if stepped.is_ok() {
                node.sensor.step(plant);
            }
            if let (Ok(()), Some(log)) = (&stepped, &mut sinks.plant) {
                self.clock.lap(Phase::Plant);
                log.row(plant)?;
                self.clock.lap(Phase::PlantLog);
            }
            if let Err(d) = stepped {
                let message = format!(
                    "plant diverged at t = {:.4} s (tick {k}): {d}",
                    plant.time()
                );
                self.problem = Some(crate::summary::Problem {
                    kind: "diverged".into(),
                    tick: k,
                    t_s: t,
                    leg: None,
                    message: message.clone(),
                });
                return Ok(Some(HilError::RunFailed(message)));
            }
        }
        self.clock.lap(Phase::Plant);
        let health = self.health.check(k, plant, node);
        self.clock.lap(Phase::Bookkeeping);
        if let Some(p) = health {
            let e = HilError::RunFailed(p.message.clone());
            self.problem = Some(p);
            return Ok(Some(e));
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// bus.log of one tick's frames from the legs, taken in `reads`.
    fn log_of(gather: bool, reads: &[&[CanFrame]]) -> String {
        let cfg = crate::config::build(toml::Table::new()).expect("default config");
        let names: Vec<String> = (0..6).map(|i| format!("can{i}")).collect();
        let plan = BusPlan::new(&names, 6).expect("six buses");
        let mut eng = TickEngine::new(&cfg, plan);
        eng.gather = gather;
        let mut node = PlantNode::new(6, (cfg.bus.profile.new)(&cfg.legs, &cfg.bus.settings));
        let dir = std::env::temp_dir().join(format!("hil-gather-{}-{gather}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("bus-{}.log", reads.len()));
        let mut bus = CandumpWriter::create(&path).unwrap();
        for r in reads {
            eng.got.clear();
            eng.got.extend_from_slice(r);
            eng.take(0, 0.0, &mut node, &mut bus).unwrap();
        }
        eng.flush(0.0, &mut bus).unwrap();
        bus.release(1.0).unwrap();
        bus.flush().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        text
    }

    #[test]
    fn a_ticks_frames_are_logged_alike_however_the_link_splits_them() {
        // Leg 4's Heartbeat (0x704) read before its Command (0x124) came.
        let heartbeat = CanFrame::new(0x704, &[0x05]).unwrap();
        let command = CanFrame::new(0x124, &[0x8d, 0x0e, 0x1e, 0x16, 0xd4, 0x02]).unwrap();
        let split: &[&[CanFrame]] = &[&[heartbeat], &[command]];
        let whole: &[&[CanFrame]] = &[&[heartbeat, command]];
        let one = log_of(true, whole);
        assert_eq!(log_of(true, split), one);
        // Arbitration order: the Command first, as in-process.
        assert!(
            one.starts_with("(0.000") && one.lines().next().unwrap().contains("124#"),
            "{one}"
        );
        // Read by read (real time), the split shows: what gathering prevents.
        assert_ne!(log_of(false, split), log_of(false, whole));
    }
}
