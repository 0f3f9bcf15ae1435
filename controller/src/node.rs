//! The node: frames in, frames out. The only module that knows the bus
//! protocol; the control law, planner and filter never see a frame.
//!
//! Per tick `k` (protocol rule, see `protocol::seq`):
//! 1. `Sync(k)` moves the node's tick to `k`. If the previous tick's sensor
//!    frame never came, the controller ticks with no sample for it (its
//!    watchdog counts), and so for every Sync that was missed in between
//!    (at most `watchdog_ticks + 1` of them, enough to fault).
//! 2. The `Sensor` frame of tick `k` (SEQ4 = k mod 16, after Sync(k)) runs one
//!    controller tick and produces the `Command` frame (SEQ8 = k mod 256).
//!    A sensor frame with another SEQ4 is stale or reordered: it is rejected
//!    and counted, never used.
//! 3. A `Status` frame follows when the state or fault changed (at most once
//!    per `STATUS_MIN_INTERVAL_TICKS`), and a `Heartbeat` every
//!    `HEARTBEAT_PERIOD_TICKS` ticks (offset by the leg number so that legs
//!    sharing a bus do not send theirs in the same tick).
//! 4. `Config` frames are assembled; at `ConfigCommit` the node builds a new
//!    controller (which resets any fault: re-configuration is the way out
//!    of a latched fault), starts it and answers `ConfigAck` with the hash of
//!    what it received.
//!
//! That is the lockstep node ([`Node::handle`]: the sensor frame runs the
//! tick). A free-running firmware ticks from a timer instead: it hands frames
//! to [`Node::handle_held`] (the sensor frame's sample is kept, nothing
//! ticks, and a Sync only moves the tick) and runs tick `k` of its timer
//! schedule with [`Node::tick_at`]. With every sample there in time, the
//! two give the same frames tick by tick; a tick whose sample is not there
//! runs without one, as lockstep runs a tick whose sensor frame never came.

use crate::config::{
    Gait, JointGains, Law, LegConfig, Recovery, SafeOutput, TimeOrigin, Trajectory,
};
use crate::leg::{Fault, LegController, Sample, State};
use protocol::wire::heartbeat::HEARTBEAT_PERIOD_TICKS;
use protocol::wire::status::STATUS_MIN_INTERVAL_TICKS;
use protocol::{
    AckRepr, AckResult, CanFrame, CommandRepr, ConfigAssembler, FaultCode, Function, HeartbeatRepr,
    LegParams, Message, NmtState, NodeState, StatusByte, StatusRepr, TickTracker, PLANT,
};

/// Most frames one received frame can cause (command, status, heartbeat).
pub const MAX_REPLIES: usize = 4;

/// Replies to one received frame.
pub type Replies = heapless::Vec<CanFrame, MAX_REPLIES>;

/// Settings that stay on the node (they do not travel in the config exchange).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeSettings {
    /// Control rate f_sc [Hz].
    pub control_rate_hz: f32,
    /// Torque in fault.
    pub safe_output: SafeOutput,
    /// How a fault clears.
    pub recovery: Recovery,
}

impl Default for NodeSettings {
    fn default() -> Self {
        Self {
            control_rate_hz: 2000.0,
            safe_output: SafeOutput::Zero,
            recovery: Recovery::Latched,
        }
    }
}

/// Counters the node reports in its Status frame (saturating).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NodeCounters {
    /// Ticks for which no valid sensor frame arrived.
    pub missed: u32,
    /// Frames rejected (stale, reordered, malformed, for an unconfigured node).
    pub rejected: u32,
    /// Faults entered.
    pub faults: u32,
    /// Controller ticks run.
    pub ticks: u32,
    /// Configurations accepted.
    pub configs: u32,
}

/// One leg's firmware node.
pub struct Node<const N: usize = 4> {
    leg: u8,
    settings: NodeSettings,
    assembler: ConfigAssembler,
    ctrl: Option<LegController<N>>,
    ticks: TickTracker,
    /// The tick whose sensor frame is still awaited.
    pending: Option<u32>,
    last_status: Option<StatusByte>,
    last_status_tick: Option<u32>,
    last_saturated: [bool; 2],
    counters: NodeCounters,
    /// The tick at which the controller last entered the fault state.
    fault_tick: Option<u32>,
    /// Free-running: the sample of the awaited tick, held for [`Node::tick_at`].
    held: Option<Sample>,
}

impl<const N: usize> Node<N> {
    /// A node for leg `leg` (1-based), not configured yet.
    pub fn new(leg: u8, settings: NodeSettings) -> Self {
        Self {
            leg,
            settings,
            assembler: ConfigAssembler::new(leg),
            ctrl: None,
            ticks: TickTracker::new(),
            pending: None,
            last_status: None,
            last_status_tick: None,
            last_saturated: [false; 2],
            counters: NodeCounters::default(),
            fault_tick: None,
            held: None,
        }
    }

    /// The leg number.
    pub fn leg(&self) -> u8 {
        self.leg
    }

    /// The controller, once configured.
    pub fn controller(&self) -> Option<&LegController<N>> {
        self.ctrl.as_ref()
    }

    /// Counters so far.
    pub fn counters(&self) -> NodeCounters {
        self.counters
    }

    /// Forgets configuration and state, as a power cycle would.
    pub fn reset(&mut self) {
        *self = Self::new(self.leg, self.settings);
    }

    /// A power cycle that announces itself: resets, then returns the
    /// boot-up message (CiA 301: a heartbeat with state 0x00) a booting node
    /// sends, so the plant knows to configure it again.
    pub fn reboot(&mut self) -> Replies {
        self.reset();
        let mut out = Replies::new();
        push(
            &mut out,
            Message::Heartbeat(HeartbeatRepr {
                state: NmtState::BootUp,
            }),
            self.leg,
        );
        out
    }

    /// The acceptance filter (what a CAN controller's ID filter would pass):
    /// the protocol's frames whose node field is the plant's or this leg's.
    /// Every other frame (another leg's sensor, command, status or
    /// heartbeat, or CANopen traffic) is one [`Node::handle`] would ignore
    /// after parsing, so it is dropped unparsed.
    #[inline]
    pub fn accepts(&self, id: u16) -> bool {
        protocol::id::node_of(id).is_some_and(|node| node == PLANT || node == self.leg)
    }

    /// Takes one received frame and returns the frames to send (lockstep:
    /// a Sync moves the tick, the sensor frame runs it).
    pub fn handle(&mut self, frame: &CanFrame) -> Replies {
        self.take(frame, false)
    }

    /// Takes one received frame in free-running mode: as [`Node::handle`],
    /// except that a Sync only moves the awaited tick and a valid sensor
    /// frame's sample is held for [`Node::tick_at`] instead of running the
    /// tick (so no Command comes from here).
    pub fn handle_held(&mut self, frame: &CanFrame) -> Replies {
        self.take(frame, true)
    }

    /// Runs tick `k` of a free-running timer schedule and returns the frames
    /// to send. With the sample of tick `k` held (its Sync and sensor frame
    /// came before the tick started) this is exactly what [`Node::handle`]
    /// does on that sensor frame. Without it the controller ticks with no
    /// sample and the tick counts as missed (its watchdog counts), and no
    /// Command goes out: what lockstep does for a tick whose sensor frame
    /// never came. Nothing happens before the node is configured.
    pub fn tick_at(&mut self, k: u32) -> Replies {
        let mut out = Replies::new();
        let Some(ctrl) = self.ctrl.as_mut() else {
            return out;
        };
        match self.held.take() {
            Some(sample) if sample.tick == k => {
                self.pending = None;
                self.run_tick(k, &sample, &mut out);
            }
            held => {
                // A sample for a later tick (the schedule lags its Sync) stays;
                // one for an earlier tick came after its tick ran: rejected.
                self.held = held.filter(|s| s.tick.wrapping_sub(k) as i32 > 0);
                if held.is_some() && self.held.is_none() {
                    self.counters.rejected = self.counters.rejected.saturating_add(1);
                }
                if self.pending == Some(k) {
                    self.pending = None;
                }
                let was = ctrl.state();
                if ctrl.tick(k, None).state == State::Faulted && was != State::Faulted {
                    self.fault_tick = Some(k);
                    self.counters.faults = self.counters.faults.saturating_add(1);
                }
                self.counters.missed = self.counters.missed.saturating_add(1);
            }
        }
        out
    }

    fn take(&mut self, frame: &CanFrame, held: bool) -> Replies {
        let mut out = Replies::new();
        if !self.accepts(frame.raw_id()) {
            return out;
        }
        let (node, msg) = match Message::parse_addressed(frame) {
            Ok(m) => m,
            Err(protocol::Error::Version { .. })
                if protocol::id::unpack(frame.raw_id())
                    == Ok((Function::ConfigCommit, self.leg)) =>
            {
                // A plant of another protocol version: refuse, saying ours.
                self.assembler.reset();
                let ack = AckRepr {
                    hash: 0,
                    result: AckResult::VersionMismatch,
                };
                push(&mut out, Message::ConfigAck(ack), self.leg);
                return out;
            }
            // Malformed or unknown: a real bus carries other traffic too.
            Err(_) => return out,
        };
        match msg {
            Message::Sync(s) if node == PLANT => self.on_sync(s.counter, !held),
            // The plant's word on the tick: it corrects a tick a reset node
            // guessed from a Sync counter before (the counter wraps).
            Message::Clock(c) => self.ticks.on_clock(c.tick),
            Message::Sensor(s) if node == self.leg => self.on_sensor(&s, held, &mut out),
            Message::Config(_) | Message::ConfigCommit(_) if node == self.leg => {
                if let Some(commit) = self.assembler.push_message(&msg) {
                    let ack = self.on_commit(commit.ack, commit.params.ok());
                    push(&mut out, Message::ConfigAck(ack), self.leg);
                }
            }
            _ => {}
        }
        out
    }

    /// A Sync: the awaited tick moves; in lockstep (`catch_up`) the ticks
    /// whose sensor frame never came run now without a sample (free-running,
    /// the timer ran them).
    fn on_sync(&mut self, counter: u8, catch_up: bool) {
        if let protocol::seq::SyncEvent::Advanced { tick, skipped } = self.ticks.on_sync(counter) {
            if let (Some(ctrl), true) = (self.ctrl.as_mut(), catch_up) {
                // The awaited tick and every skipped one had no sample.
                let mut missing = u32::from(self.pending.is_some()) + skipped;
                let cap = u32::from(ctrl.config().watchdog_ticks) + 1;
                let first = tick.wrapping_sub(missing);
                missing = missing.min(cap);
                for i in 0..missing {
                    let t = first.wrapping_add(i);
                    let was = ctrl.state();
                    if ctrl.tick(t, None).state == State::Faulted && was != State::Faulted {
                        self.fault_tick = Some(t);
                        self.counters.faults = self.counters.faults.saturating_add(1);
                    }
                    self.counters.missed = self.counters.missed.saturating_add(1);
                }
            }
            self.pending = Some(tick);
        }
    }

    fn on_sensor(&mut self, s: &protocol::SensorRepr, held: bool, out: &mut Replies) {
        let (Some(ctrl), Some(now)) = (self.ctrl.as_ref(), self.pending) else {
            self.counters.rejected = self.counters.rejected.saturating_add(1);
            return;
        };
        if !protocol::seq4_matches(now, s.seq) {
            self.counters.rejected = self.counters.rejected.saturating_add(1);
            return;
        }
        let force = s.force_n(ctrl.config().force_lsb);
        self.pending = None;
        let f = |v: Option<f32>| v.unwrap_or(f32::NAN);
        let sample = Sample {
            tick: now,
            theta: [f(s.theta[0]), f(s.theta[1])],
            foot_force: [f(force[0]), f(force[1])],
        };
        if held {
            // A held sample no tick used came too late for its tick: rejected.
            if self.held.replace(sample).is_some() {
                self.counters.rejected = self.counters.rejected.saturating_add(1);
            }
        } else {
            self.run_tick(now, &sample, out);
        }
    }

    /// One controller tick on a valid sample, and its Status, Heartbeat and
    /// Command frames, in that order.
    #[inline(always)]
    fn run_tick(&mut self, now: u32, sample: &Sample, out: &mut Replies) {
        let Some(ctrl) = self.ctrl.as_mut() else {
            return;
        };
        let was_faulted = ctrl.state() == State::Faulted;
        let o = ctrl.tick(now, Some(sample));
        self.counters.ticks = self.counters.ticks.saturating_add(1);
        if o.state == State::Faulted && !was_faulted {
            self.counters.faults = self.counters.faults.saturating_add(1);
            self.fault_tick = Some(now);
        }
        self.last_saturated = o.saturated;
        let status = self.status_byte();
        let state_changed = self
            .last_status
            .is_none_or(|l| l.state != status.state || l.fault != status.fault);
        let may_send = self
            .last_status_tick
            .is_none_or(|t| now.wrapping_sub(t) >= STATUS_MIN_INTERVAL_TICKS);
        if state_changed && may_send {
            self.last_status = Some(status);
            self.last_status_tick = Some(now);
            push(
                out,
                Message::Status(StatusRepr {
                    status,
                    // A fault's own tick (it may have happened while the
                    // node heard nothing); otherwise the tick of the change.
                    event_tick: match status.state {
                        NodeState::Fault => self.fault_tick.unwrap_or(now),
                        _ => now,
                    },
                    missed: sat8(self.counters.missed),
                    rejected: sat8(self.counters.rejected),
                    faults: sat8(self.counters.faults),
                }),
                self.leg,
            );
        }
        if (now + u32::from(self.leg)).is_multiple_of(HEARTBEAT_PERIOD_TICKS) {
            push(
                out,
                Message::Heartbeat(HeartbeatRepr {
                    state: NmtState::of(status.state),
                }),
                self.leg,
            );
        }
        // The Command last: a master that closes the tick on every leg's
        // Command has then had the leg's Status and Heartbeat of the tick
        // too (a bus keeps each sender's order).
        push(
            out,
            Message::Command(CommandRepr {
                tau: [Some(o.tau[0]), Some(o.tau[1])],
                seq: protocol::seq::seq8(now),
                status,
            }),
            self.leg,
        );
    }

    fn on_commit(&mut self, ack: AckRepr, params: Option<LegParams>) -> AckRepr {
        let Some(p) = params else { return ack };
        match leg_config(&p, &self.settings).map(LegController::new) {
            Some(Ok(mut c)) => {
                c.start();
                self.ctrl = Some(c);
                self.pending = None;
                self.held = None;
                self.last_status = None;
                self.last_status_tick = None;
                self.counters.configs = self.counters.configs.saturating_add(1);
                ack
            }
            None | Some(Err(_)) => AckRepr {
                hash: ack.hash,
                result: AckResult::InvalidValue,
            },
        }
    }

    /// The status byte the node reports now.
    pub fn status_byte(&self) -> StatusByte {
        let (state, fault) = match &self.ctrl {
            None => (NodeState::Init, FaultCode::None),
            Some(c) => match c.state() {
                State::Configured => (NodeState::Ready, FaultCode::None),
                State::Running => (NodeState::Running, FaultCode::None),
                State::Faulted => (
                    NodeState::Fault,
                    c.fault().map_or(FaultCode::None, fault_code),
                ),
            },
        };
        StatusByte {
            state,
            fault,
            saturated: self.last_saturated,
        }
    }
}

fn sat8(x: u32) -> u8 {
    u8::try_from(x).unwrap_or(u8::MAX)
}

// Inlined so that each call site's message kind is known and its encoder folds.
#[inline(always)]
fn push(out: &mut Replies, msg: Message, node: u8) {
    if let Ok(f) = msg.emit(node) {
        // MAX_REPLIES covers every path above; a full vector drops the frame.
        let _ = out.push(f);
    }
}

/// The wire fault code of a controller fault.
pub fn fault_code(f: Fault) -> FaultCode {
    match f {
        Fault::StaleSample { .. } => FaultCode::StaleSensor,
        Fault::MissedSamples { .. } => FaultCode::Watchdog,
        Fault::BadInput { value, .. } if !value.is_finite() => FaultCode::NotFinite,
        Fault::BadInput { .. } => FaultCode::SensorNotAvailable,
        Fault::Unreachable { .. } => FaultCode::Planning,
    }
}

/// The controller configuration carried by the config exchange; None for
/// a gait, trajectory, time-origin or law code this controller does not know.
pub fn leg_config(p: &LegParams, s: &NodeSettings) -> Option<LegConfig> {
    let gait = Gait::from_code(p.gait)?;
    let trajectory = Trajectory::from_code(p.trajectory)?;
    let time_origin = TimeOrigin::from_code(p.time_origin)?;
    let law = Law::from_code(p.law)?;
    Some(LegConfig {
        leg: p.leg_index,
        n_legs: p.n_legs,
        gait,
        trajectory,
        time_origin,
        duty_factor: p.duty_factor,
        step_length: p.step_length,
        body_height: p.body_height,
        foot_clearance: p.foot_clearance,
        body_velocity: p.body_velocity,
        stroke_pitch: p.stroke_pitch,
        foot_offset: p.foot_offset,
        link_lengths: p.link_length,
        law,
        gains: [0, 1].map(|j| JointGains {
            kp: p.kp[j],
            k_alpha: p.k_alpha[j],
            alpha: p.alpha[j],
            kd: p.kd[j],
            ki: p.ki[j],
        }),
        d_cutoff_hz: p.d_cutoff_hz,
        torque_max: p.torque_max,
        force_feedback: p.force_feedback,
        k_c2: p.k_c2,
        force_lsb: p.force_lsb,
        control_rate_hz: s.control_rate_hz,
        watchdog_ticks: u16::try_from(p.watchdog_ticks).unwrap_or(u16::MAX),
        safe_output: s.safe_output,
        recovery: s.recovery,
    })
}

/// The config-exchange parameters of a controller configuration (the plant's side).
pub fn leg_params(c: &LegConfig) -> LegParams {
    LegParams {
        gait: c.gait.code(),
        trajectory: c.trajectory.code(),
        time_origin: c.time_origin.code(),
        leg_index: c.leg,
        n_legs: c.n_legs,
        duty_factor: c.duty_factor,
        kp: [c.gains[0].kp, c.gains[1].kp],
        k_alpha: [c.gains[0].k_alpha, c.gains[1].k_alpha],
        alpha: [c.gains[0].alpha, c.gains[1].alpha],
        torque_max: c.torque_max,
        step_length: c.step_length,
        body_height: c.body_height,
        foot_clearance: c.foot_clearance,
        body_velocity: c.body_velocity,
        stroke_pitch: c.stroke_pitch,
        foot_offset: c.foot_offset,
        link_length: c.link_lengths,
        force_feedback: c.force_feedback,
        k_c2: c.k_c2,
        watchdog_ticks: u32::from(c.watchdog_ticks),
        force_lsb: c.force_lsb,
        law: c.law.code(),
        kd: [c.gains[0].kd, c.gains[1].kd],
        ki: [c.gains[0].ki, c.gains[1].ki],
        d_cutoff_hz: c.d_cutoff_hz,
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use protocol::{SensorRepr, SyncRepr};
    use std::vec::Vec;

    fn configured(leg: u8) -> Node {
        let mut cfg = LegConfig::paper_default(leg, 6);
        cfg.force_feedback = true;
        let mut node = Node::new(leg, NodeSettings::default());
        let params = leg_params(&cfg);
        let mut acks = 0;
        for f in params.to_frames(leg).unwrap() {
            for r in node.handle(&f) {
                match Message::parse(&r).unwrap() {
                    Message::ConfigAck(a) => {
                        assert!(params.acked_by(&a), "{a:?}");
                        acks += 1;
                    }
                    m => panic!("unexpected {m:?}"),
                }
            }
        }
        assert_eq!(acks, 1);
        assert_eq!(
            node.controller().unwrap().config(),
            &leg_config(&params, &NodeSettings::default()).unwrap()
        );
        node
    }

    fn sync(k: u32) -> CanFrame {
        Message::Sync(SyncRepr::for_tick(k)).emit(PLANT).unwrap()
    }

    fn sensor(leg: u8, k: u32, theta: [f32; 2]) -> CanFrame {
        Message::Sensor(SensorRepr {
            theta: [Some(theta[0]), Some(theta[1])],
            force_counts: [Some(0.0), Some(0.0)],
            seq: protocol::seq::seq4(k),
        })
        .emit(leg)
        .unwrap()
    }

    #[test]
    fn acceptance_filter_passes_the_plant_and_this_leg_only() {
        let node: Node = Node::new(3, NodeSettings::default());
        for f in protocol::Function::ALL {
            for n in 0..=protocol::MAX_LEGS {
                if let Ok(id) = protocol::id::pack(f, n) {
                    assert_eq!(node.accepts(id), n == PLANT || n == 3, "{f:?} node {n}");
                }
            }
        }
        // Another leg's sensor frames change nothing: the node still
        // answers its own in the same tick.
        let mut node = configured(3);
        node.handle(&sync(0));
        let before = node.counters();
        for other in [1u8, 2, 4, 5, 6] {
            assert!(node.handle(&sensor(other, 0, [0.1, -0.4])).is_empty());
        }
        assert_eq!(node.counters(), before);
        assert!(!node.handle(&sensor(3, 0, [0.1, -0.4])).is_empty());
        assert_eq!(node.counters().ticks, 1);
    }

    #[test]
    fn a_gait_trajectory_time_origin_or_law_code_this_controller_does_not_know_is_refused() {
        type Bad = fn(&mut LegParams);
        let cases: [(&str, Bad); 5] = [
            ("law", |p| p.law = Law::ALL.len() as u8),
            ("rate filter cutoff", |p| p.d_cutoff_hz = 0.0),
            ("gait", |p| p.gait = Gait::ALL.len() as u8),
            ("trajectory", |p| p.trajectory = Trajectory::ALL.len() as u8),
            ("time origin", |p| {
                p.time_origin = TimeOrigin::ALL.len() as u8
            }),
        ];
        for (what, bad) in cases {
            let mut params = leg_params(&LegConfig::paper_default(2, 6));
            bad(&mut params);
            let mut node: Node = Node::new(2, NodeSettings::default());
            let mut results = Vec::new();
            for f in params.to_frames(2).unwrap() {
                for r in node.handle(&f) {
                    if let Message::ConfigAck(a) = Message::parse(&r).unwrap() {
                        results.push(a.result);
                    }
                }
            }
            assert_eq!(results, [protocol::AckResult::InvalidValue], "{what}");
            assert!(node.controller().is_none(), "{what}");
        }
    }

    #[test]
    fn every_law_and_its_gains_arrive_as_sent() {
        for law in Law::ALL {
            let mut cfg = LegConfig::paper_default(2, 6);
            cfg.law = *law;
            cfg.gains[1].kd = 33.5;
            cfg.gains[0].ki = 1234.0;
            cfg.d_cutoff_hz = 150.0;
            configured_with(&cfg);
        }
    }

    /// A node configured with `cfg` (its Config frames and commit).
    fn configured_with(cfg: &LegConfig) -> Node {
        let mut node = Node::new(cfg.leg, NodeSettings::default());
        for f in leg_params(cfg).to_frames(cfg.leg).unwrap() {
            node.handle(&f);
        }
        assert_eq!(node.controller().map(|c| c.config()), Some(cfg));
        node
    }

    #[test]
    fn a_sensor_frame_at_2_n_per_count_gives_the_controller_the_newtons_the_plant_sent() {
        use protocol::ForceLsb;
        let cfg = |lsb| {
            let mut c = LegConfig::paper_default(2, 6);
            c.force_feedback = true;
            c.force_lsb = lsb;
            c
        };
        // The same forces in N: at 2 N per count (half the counts) and at
        // 1 N per count; and the 2 N frames read by a leg configured for 1 N.
        let mut at2 = configured_with(&cfg(ForceLsb::N2));
        let mut at1 = configured_with(&cfg(ForceLsb::N1));
        let mut misread = configured_with(&cfg(ForceLsb::N1));
        let command = |out: &Replies| {
            out.iter()
                .find_map(|f| match Message::parse(f).unwrap() {
                    Message::Command(c) => Some(c),
                    _ => None,
                })
                .expect("a command")
        };
        let mut misread_differs = 0;
        for k in 0..200u32 {
            // Even newtons, so that 2 N per count carries them exactly, and
            // small enough that the torque stays below its limit.
            let force = [Some(-100.0 + 2.0 * k as f32), Some(200.0 + 2.0 * k as f32)];
            // On the reference (the torque then stays below its limit), a
            // little off it.
            let c = at2.controller().unwrap();
            let r = crate::kinematics::joint_reference(
                &c.planner().at_tick(k),
                c.config().link_lengths,
            )
            .unwrap();
            let theta = [Some(r.theta[0] + 1e-3), Some(r.theta[1] - 1e-3)];
            let seq = protocol::seq::seq4(k);
            let f2 = Message::Sensor(SensorRepr::from_newtons(theta, force, ForceLsb::N2, seq))
                .emit(2)
                .unwrap();
            let f1 = Message::Sensor(SensorRepr::from_newtons(theta, force, ForceLsb::N1, seq))
                .emit(2)
                .unwrap();
            assert_ne!(f1.payload(), f2.payload(), "tick {k}: the counts differ");
            // What the plant sent, in N, is what a leg at 2 N per count reads.
            let Message::Sensor(s2) = Message::parse(&f2).unwrap() else {
                panic!()
            };
            assert_eq!(s2.force_n(ForceLsb::N2), force, "tick {k}");
            for n in [&mut at2, &mut at1, &mut misread] {
                n.handle(&sync(k));
            }
            let (c2, c1) = (command(&at2.handle(&f2)), command(&at1.handle(&f1)));
            assert_eq!(c2, c1, "tick {k}: the same newtons give the same torques");
            assert_eq!(c1.status.saturated, [false; 2], "tick {k}: below the limit");
            misread_differs += usize::from(command(&misread.handle(&f2)) != c1);
        }
        // The control: read as 1 N counts, the force loop sees half the force.
        assert!(
            misread_differs > 150,
            "{misread_differs} of 200 ticks differ"
        );
    }

    #[test]
    fn config_round_trip_keeps_every_field() {
        let mut c = LegConfig::paper_default(3, 6);
        c.gait = Gait::Bepfc;
        c.trajectory = Trajectory::SinePrinted;
        c.time_origin = TimeOrigin::Touchdown;
        c.k_c2 = 0.25;
        c.force_lsb = protocol::ForceLsb::N8;
        assert_eq!(
            leg_config(&leg_params(&c), &NodeSettings::default()),
            Some(c)
        );
    }

    #[test]
    fn one_command_per_tick_with_its_sequence() {
        let mut node = configured(2);
        for k in 0..300u32 {
            assert!(node.handle(&sync(k)).is_empty());
            let out = node.handle(&sensor(2, k, [0.1, -0.4]));
            let cmds: Vec<_> = out
                .iter()
                .filter_map(|f| match Message::parse(f).unwrap() {
                    Message::Command(c) => Some(c),
                    _ => None,
                })
                .collect();
            assert_eq!(cmds.len(), 1, "tick {k}");
            assert!(protocol::seq8_matches(k, cmds[0].seq));
        }
        assert_eq!(node.counters().ticks, 300);
    }

    #[test]
    fn stale_sensor_frames_are_rejected_and_silence_trips_the_watchdog() {
        let mut node = configured(1);
        node.handle(&sync(0));
        assert!(!node.handle(&sensor(1, 0, [0.1, -0.4])).is_empty());
        node.handle(&sync(1));
        // A frame of tick 0 arriving in tick 1 is stale: no command.
        assert!(node.handle(&sensor(1, 0, [0.1, -0.4])).is_empty());
        assert_eq!(node.counters().rejected, 1);
        // Syncs without sensor frames: the watchdog (4 ticks) faults the leg
        // at the fifth tick without a sample (ticks 1..=5 missed).
        for k in 2..10 {
            node.handle(&sync(k));
        }
        // The fault shows in every command at once; the Status frame with the
        // counters follows within STATUS_MIN_INTERVAL_TICKS of the last one.
        let mut saw_status = false;
        for k in 9..9 + STATUS_MIN_INTERVAL_TICKS {
            if k > 9 {
                node.handle(&sync(k));
            }
            for f in &node.handle(&sensor(1, k, [0.1, -0.4])) {
                match Message::parse(f).unwrap() {
                    Message::Command(c) => {
                        assert_eq!(c.status.state, NodeState::Fault);
                        assert_eq!(c.status.fault, FaultCode::Watchdog);
                        assert_eq!(c.tau, [Some(0.0), Some(0.0)]);
                    }
                    Message::Status(s) => {
                        saw_status = true;
                        assert_eq!(s.status.fault, FaultCode::Watchdog);
                        assert!(s.missed >= 5, "{s:?}");
                        assert_eq!(s.event_tick, 5, "the fault's own tick: {s:?}");
                    }
                    _ => {}
                }
            }
        }
        assert!(saw_status);
        // Re-configuring clears the latched fault.
        let cfg = *node.controller().unwrap().config();
        for f in leg_params(&cfg).to_frames(1).unwrap() {
            node.handle(&f);
        }
        assert_eq!(node.status_byte().state, NodeState::Running);
    }

    #[test]
    fn a_timer_tick_on_a_held_sample_sends_what_the_sensor_frame_would() {
        let (mut lock, mut free) = (configured(2), configured(2));
        for k in 0..400u32 {
            let theta = [0.1 + 1e-4 * k as f32, -0.4];
            assert!(lock.handle(&sync(k)).is_empty());
            assert!(free.handle_held(&sync(k)).is_empty());
            // Tick 150's sensor frame is lost: both run it without a sample.
            if k == 150 {
                continue;
            }
            let want = lock.handle(&sensor(2, k, theta));
            assert!(free.handle_held(&sensor(2, k, theta)).is_empty());
            assert_eq!(free.tick_at(k), want, "tick {k}");
            if k == 149 {
                assert!(free.tick_at(150).is_empty());
            }
        }
        assert_eq!(free.counters(), lock.counters());
        assert_eq!(free.counters().missed, 1);
        // A sample that comes after its tick ran is refused.
        free.handle_held(&sync(400));
        assert!(free.tick_at(400).is_empty());
        free.handle_held(&sensor(2, 400, [0.1, -0.4]));
        assert_eq!(free.counters().rejected, 1);
        assert!(configured(1).tick_at(0).is_empty());
        assert!(Node::<4>::new(1, NodeSettings::default())
            .tick_at(0)
            .is_empty());
    }

    #[test]
    fn frames_for_other_legs_are_ignored() {
        let mut node = configured(4);
        node.handle(&sync(0));
        assert!(node.handle(&sensor(3, 0, [0.1, -0.4])).is_empty());
        assert_eq!(node.counters().ticks, 0);
    }

    #[test]
    fn a_rebooted_node_learns_the_tick_from_the_clock_across_counter_wraps() {
        let mut node = configured(2);
        for k in 0..1000u32 {
            node.handle(&sync(k));
            node.handle(&sensor(2, k, [0.1, -0.4]));
        }
        let boot = node.reboot();
        assert_eq!(boot.len(), 1);
        assert_eq!(
            (boot[0].raw_id(), boot[0].payload()),
            (0x702, [0u8].as_slice())
        );
        // The reset node hears tick 999's Sync first: its counter alone says
        // tick 39 (999 mod 240); the plant's Clock (tick 999, the one it
        // opened last) corrects it before the configuration set.
        node.handle(&sync(999));
        let clock = Message::Clock(protocol::ClockRepr { tick: 999 })
            .emit(PLANT)
            .unwrap();
        assert!(node.handle(&clock).is_empty());
        let cfg = LegConfig::paper_default(2, 6);
        for f in leg_params(&cfg).to_frames(2).unwrap() {
            node.handle(&f);
        }
        // Tick 1000's counter (1000 mod 240 + 1 = 41) is tick 1000, not 40.
        node.handle(&sync(1000));
        let out = node.handle(&sensor(2, 1000, [0.1, -0.4]));
        let seq = out.iter().find_map(|f| match Message::parse(f).unwrap() {
            Message::Command(c) => Some(c.seq),
            _ => None,
        });
        assert_eq!(seq, Some(protocol::seq::seq8(1000)));
    }

    #[test]
    fn a_commit_of_another_protocol_version_is_refused_with_ours() {
        let mut node: Node = Node::new(3, NodeSettings::default());
        let id = protocol::id::pack(Function::ConfigCommit, 3).unwrap();
        // A version-1 commit (5 bytes) and a later one (8 bytes).
        let later = protocol::PROTOCOL_VERSION + 1;
        for data in [
            [1u8, 0, 0, 0, 23].as_slice(),
            &[later, 0, 0, 0, 0, 23, 0, 0],
        ] {
            let out = node.handle(&CanFrame::new(id, data).unwrap());
            assert_eq!(out.len(), 1);
            assert_eq!(out[0].payload()[0], protocol::PROTOCOL_VERSION);
            match Message::parse(&out[0]).unwrap() {
                Message::ConfigAck(a) => assert_eq!(a.result, AckResult::VersionMismatch),
                m => panic!("{m:?}"),
            }
        }
        assert!(node.controller().is_none());
    }

    #[test]
    fn heartbeats_are_cia301_with_a_valid_nmt_state() {
        let mut node = configured(1);
        let mut beats = Vec::new();
        for k in 0..1000u32 {
            node.handle(&sync(k));
            for f in node.handle(&sensor(1, k, [0.1, -0.4])) {
                if f.raw_id() == 0x701 {
                    beats.push((k, f.payload().to_vec()));
                }
            }
        }
        assert_eq!(beats.len(), 5, "{beats:?}");
        assert!(beats.iter().all(|(_, d)| d == &[0x05]), "{beats:?}");
    }
}
