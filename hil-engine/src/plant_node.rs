//! The plant's node on the bus: plant outputs to Sync and Sensor frames,
//! Command frames to torques, and the configuration handshake.

use controller::config::LegConfig;
use protocol::{
    CanFrame, CommandRepr, FaultCode, Message, NodeState, RangePolicy, SensorRepr, SyncRepr, PLANT,
};

/// A leg's command as decoded from its command frame for one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegCommand {
    /// Joint torque commands [N m] (hip, knee), as quantised on the bus.
    pub tau: [f64; 2],
    /// The controller reported clamping its demand (hip, knee).
    pub saturated: [bool; 2],
    /// Controller state code (0 configured, 1 running, 2 faulted).
    pub state: u8,
    /// Fault code (0 none).
    pub fault: u8,
    /// The command for this tick did not arrive (the plant held the last one).
    pub missing: bool,
}

/// A fault or state change a leg reported, with the tick it was seen.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultEvent {
    /// The tick it happened: for a fault, the tick the leg reported in its
    /// Status frame; otherwise the tick in which the plant saw it.
    pub tick: u32,
    /// The tick in which the plant first saw it.
    pub seen: u32,
    /// The leg (1-based).
    pub leg: u8,
    /// The state reported.
    pub state: &'static str,
    /// The fault reported.
    pub fault: &'static str,
    /// True when the leg reported a fault (not just a state change).
    pub is_fault: bool,
}

/// Counters of the plant's receive side.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlantNodeStats {
    /// Command frames used.
    pub commands: u64,
    /// Frames rejected: stale or duplicate commands, malformed frames.
    pub rejected: u64,
    /// Status frames received.
    pub status_frames: u64,
    /// Heartbeats received.
    pub heartbeats: u64,
    /// Sensor values sent flagged "not available" because they were out of range.
    pub flagged_sensor_values: u64,
}

/// The plant side's protocol state for one run.
pub struct PlantNode {
    n: usize,
    /// This tick's commands (one slot per leg).
    pub cmds: Vec<LegCommand>,
    got: Vec<bool>,
    last_state: Vec<(NodeState, FaultCode)>,
    /// Fault and state changes seen so far.
    pub events: Vec<FaultEvent>,
    /// Counters.
    pub stats: PlantNodeStats,
    /// Legs (1-based) that announced a boot (Heartbeat in state Init) and
    /// must be configured again.
    pub needs_config: Vec<u8>,
    /// Re-configurations: (tick sent, leg, tick acknowledged).
    pub reconfigured: Vec<(u32, u8, Option<u32>)>,
}

impl PlantNode {
    /// A plant node for `n` legs.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            cmds: vec![LegCommand::default(); n],
            got: vec![false; n],
            last_state: vec![(NodeState::Init, FaultCode::None); n],
            events: Vec::new(),
            stats: PlantNodeStats::default(),
            needs_config: Vec::new(),
            reconfigured: Vec::new(),
        }
    }

    /// The frames that open tick `k`: Sync, then one Sensor frame per leg
    /// from the encoder angles and ground forces.
    pub fn tick_frames(&mut self, k: u32, plant: &plant::Plant, out: &mut Vec<CanFrame>) {
        out.clear();
        if let Ok(f) = Message::Sync(SyncRepr::for_tick(k)).emit(PLANT) {
            out.push(f);
        }
        for i in 0..self.n {
            let o = plant.leg(i);
            let repr = SensorRepr {
                theta: [Some(o.encoder[0] as f32), Some(o.encoder[1] as f32)],
                force: [
                    Some(o.ground_force[0] as f32),
                    Some(o.ground_force[1] as f32),
                ],
                seq: protocol::seq::seq4(k),
            };
            let msg = Message::Sensor(repr);
            let node = (i + 1) as u8;
            let frame = match msg.emit(node) {
                Ok(f) => Some(f),
                Err(_) => {
                    self.stats.flagged_sensor_values += 1;
                    msg.emit_with(node, RangePolicy::Flag).ok()
                }
            };
            out.extend(frame);
        }
        for (c, g) in self.cmds.iter_mut().zip(self.got.iter_mut()) {
            *g = false;
            c.missing = true;
        }
    }

    /// Takes one frame received during tick `k`.
    pub fn on_frame(&mut self, k: u32, frame: &CanFrame) {
        let Ok((node, msg)) = Message::parse_addressed(frame) else {
            self.stats.rejected += 1;
            return;
        };
        let idx = usize::from(node).wrapping_sub(1);
        match msg {
            Message::Command(c) if idx < self.n => self.on_command(k, idx, &c),
            Message::Status(s) if idx < self.n => {
                self.stats.status_frames += 1;
                self.note_state(k, idx, s.status.state, s.status.fault);
                // A fault is dated at the tick the leg says it happened (it
                // may have happened while the plant could not hear the leg).
                if s.status.state == NodeState::Fault {
                    let leg = node;
                    if let Some(ev) = self.events.iter_mut().rev().find(|e| e.leg == leg) {
                        if ev.is_fault && s.event_tick < ev.tick {
                            ev.tick = s.event_tick;
                        }
                    }
                }
            }
            Message::Heartbeat(h) => {
                self.stats.heartbeats += 1;
                if idx < self.n && h.state == NodeState::Init && !self.needs_config.contains(&node)
                {
                    self.note_state(k, idx, NodeState::Init, FaultCode::None);
                    self.needs_config.push(node);
                }
            }
            Message::ConfigAck(a) if idx < self.n => {
                match self
                    .reconfigured
                    .iter_mut()
                    .rev()
                    .find(|(_, l, done)| *l == node && done.is_none())
                {
                    Some(r) if a.result == protocol::AckResult::Accepted => r.2 = Some(k),
                    _ => self.stats.rejected += 1,
                }
            }
            _ => self.stats.rejected += 1,
        }
    }

    fn on_command(&mut self, k: u32, idx: usize, c: &CommandRepr) {
        if !protocol::seq8_matches(k, c.seq) || self.got[idx] {
            self.stats.rejected += 1;
            return;
        }
        self.got[idx] = true;
        self.stats.commands += 1;
        let prev = self.cmds[idx];
        let tau = |j: usize| c.tau[j].map_or(prev.tau[j], f64::from);
        self.cmds[idx] = LegCommand {
            tau: [tau(0), tau(1)],
            saturated: c.status.saturated,
            state: c.status.state as u8,
            fault: c.status.fault as u8,
            missing: false,
        };
        self.note_state(k, idx, c.status.state, c.status.fault);
    }

    fn note_state(&mut self, k: u32, idx: usize, state: NodeState, fault: FaultCode) {
        if self.last_state[idx] != (state, fault) {
            self.last_state[idx] = (state, fault);
            self.events.push(FaultEvent {
                tick: k,
                seen: k,
                leg: (idx + 1) as u8,
                state: state.name(),
                fault: fault.name(),
                is_fault: fault != FaultCode::None || state == NodeState::Fault,
            });
        }
    }

    /// For legs whose command did not arrive this tick: hold the last
    /// command (`zero = false`) or command zero torque (`zero = true`).
    /// Either way the slot is marked missing in the log.
    pub fn apply_missing_policy(&mut self, zero: bool) {
        for (c, g) in self.cmds.iter_mut().zip(&self.got) {
            if !*g {
                c.missing = true;
                if zero {
                    c.tau = [0.0; 2];
                }
            }
        }
    }

    /// True when every leg's command for this tick arrived.
    pub fn complete(&self) -> bool {
        self.got.iter().all(|&g| g)
    }

    /// Legs (1-based) whose command for this tick is missing.
    pub fn missing_legs(&self) -> Vec<usize> {
        (0..self.n)
            .filter(|&i| !self.got[i])
            .map(|i| i + 1)
            .collect()
    }
}

/// The configuration frames for every leg (Config x 23 + ConfigCommit each).
pub fn config_frames(legs: &[LegConfig]) -> Result<Vec<CanFrame>, String> {
    let mut out = Vec::new();
    for c in legs {
        let p = controller::node::leg_params(c);
        let frames = p
            .to_frames(c.leg)
            .map_err(|e| format!("leg {}: config cannot be encoded: {e:?}", c.leg))?;
        out.extend(frames);
    }
    Ok(out)
}

/// Checks a ConfigAck frame against what was sent; returns the acked leg,
/// or the leg's verdict and a message.
pub fn check_ack(
    legs: &[LegConfig],
    frame: &CanFrame,
) -> Option<Result<u8, (protocol::AckResult, String)>> {
    let Ok((node, Message::ConfigAck(a))) = Message::parse_addressed(frame) else {
        return None;
    };
    let cfg = legs.iter().find(|c| c.leg == node)?;
    let p = controller::node::leg_params(cfg);
    Some(if p.acked_by(&a) {
        Ok(node)
    } else {
        Err((a.result, format!(
            "leg {node} refused its configuration: {:?} (hash sent {:#010x}, leg computed {:#010x})",
            a.result,
            p.hash(),
            a.hash
        )))
    })
}
