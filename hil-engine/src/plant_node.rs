//! The plant's node on the bus: plant outputs to Sync and Sensor frames,
//! Command frames to torques, and the configuration handshake.

use controller::config::LegConfig;
use protocol::signal::Signal;
use protocol::wire::sensor::{FX, FY, THETA1, THETA2};
use protocol::{
    CanFrame, CommandRepr, FaultCode, ForceLsb, Message, NodeState, RangePolicy, SensorRepr,
    SyncRepr, PLANT,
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
    /// Sensor values sent flagged "not available" (not finite).
    pub flagged_sensor_values: u64,
    /// Sensor values beyond their field's range, sent as the range's end.
    pub saturated_sensor_values: u64,
}

/// Saturated sensor values listed with their tick (the first ones).
pub const SATURATIONS_LISTED: usize = 32;

/// A sensor value beyond its field's range, sent saturated.
#[derive(Debug, Clone, PartialEq)]
pub struct Saturation {
    /// The tick.
    pub tick: u32,
    /// The leg (1-based).
    pub leg: u8,
    /// The field (`FY`, `THETA1`, ...).
    pub signal: &'static str,
    /// The plant's value [N or rad].
    pub value: f64,
    /// The value sent, the field's end [N or rad] (forces: 16,383 counts of FORCE_LSB N).
    pub limit: f64,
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
    /// Legs (1-based) that announced a boot (the CiA 301 boot-up message) and
    /// must be configured again.
    pub needs_config: Vec<u8>,
    /// The first sensor values sent saturated.
    pub saturations: Vec<Saturation>,
    /// The first value sent as "not available": tick, leg, field.
    pub first_flagged: Option<(u32, u8, &'static str)>,
    /// Re-configurations: (tick sent, leg, tick acknowledged).
    pub reconfigured: Vec<(u32, u8, Option<u32>)>,
    /// Newtons per count of the Sensor frames' FX and FY (the legs' FORCE_LSB).
    pub force_lsb: ForceLsb,
    /// The largest magnitude of a force sent saturated [N] (0: none).
    pub largest_saturated_force_n: f64,
}

impl PlantNode {
    /// A plant node for `n` legs whose Sensor forces go at `force_lsb` N per count.
    pub fn new(n: usize, force_lsb: ForceLsb) -> Self {
        Self {
            n,
            cmds: vec![LegCommand::default(); n],
            got: vec![false; n],
            last_state: vec![(NodeState::Init, FaultCode::None); n],
            events: Vec::new(),
            stats: PlantNodeStats::default(),
            needs_config: Vec::new(),
            saturations: Vec::new(),
            first_flagged: None,
            reconfigured: Vec::new(),
            force_lsb,
            largest_saturated_force_n: 0.0,
        }
    }

    /// The frames that open tick `k`: Sync, then one Sensor frame per leg
    /// from the encoder angles and ground forces (the forces in counts of
    /// [`PlantNode::force_lsb`]; a value beyond its field is sent as the
    /// field's end and counted, in N for the forces).
    pub fn tick_frames(&mut self, k: u32, plant: &plant::Plant, out: &mut Vec<CanFrame>) {
        out.clear();
        if let Ok(f) = Message::Sync(SyncRepr::for_tick(k)).emit(PLANT) {
            out.push(f);
        }
        // Exact: the division by a power of two, and f64 -> f32 rounding
        // commutes with it (at 1 N per count, the division by 1).
        let lsb = f64::from(self.force_lsb.newtons());
        for i in 0..self.n {
            let o = plant.leg(i);
            let node = (i + 1) as u8;
            // `unit` [N or rad] per raw unit of the value handed to the field.
            let mut value = |s: &Signal, v: f64, unit: f64| {
                let (sent, clamped) = s.saturate((v / unit) as f32);
                if clamped {
                    self.stats.saturated_sensor_values += 1;
                    if s.field == FX.field || s.field == FY.field {
                        self.largest_saturated_force_n =
                            self.largest_saturated_force_n.max(v.abs());
                    }
                    if self.saturations.len() < SATURATIONS_LISTED {
                        self.saturations.push(Saturation {
                            tick: k,
                            leg: node,
                            signal: s.name,
                            value: v,
                            limit: f64::from(sent) * unit,
                        });
                    }
                }
                Some(sent)
            };
            let repr = SensorRepr {
                theta: [
                    value(&THETA1, o.encoder[0], 1.0),
                    value(&THETA2, o.encoder[1], 1.0),
                ],
                force_counts: [
                    value(&FX, o.ground_force[0], lsb),
                    value(&FY, o.ground_force[1], lsb),
                ],
                seq: protocol::seq::seq4(k),
            };
            let msg = Message::Sensor(repr);
            // Only a non-finite value is left out of range: it is sent as
            // "not available", and the controller faults on it.
            let frame = match msg.emit(node) {
                Ok(f) => Some(f),
                Err(_) => {
                    self.stats.flagged_sensor_values += 1;
                    if self.first_flagged.is_none() {
                        let values = [
                            o.encoder[0],
                            o.encoder[1],
                            o.ground_force[0],
                            o.ground_force[1],
                        ];
                        let names = [THETA1.name, THETA2.name, FX.name, FY.name];
                        let bad = values.iter().position(|v| !v.is_finite()).unwrap_or(0);
                        self.first_flagged = Some((k, node, names[bad]));
                    }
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
                if idx < self.n
                    && h.state == protocol::NmtState::BootUp
                    && !self.needs_config.contains(&node)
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

    /// Legs served.
    pub fn legs(&self) -> usize {
        self.n
    }

    /// Legs whose last reported state is a fault.
    pub fn faulted_legs(&self) -> usize {
        self.last_state
            .iter()
            .filter(|(s, f)| *s == NodeState::Fault || *f != FaultCode::None)
            .count()
    }

    /// Legs whose command for this tick arrived.
    pub fn answered(&self) -> usize {
        self.got.iter().filter(|&&g| g).count()
    }

    /// True when any leg's command for this tick arrived.
    pub fn any_command(&self) -> bool {
        self.got.iter().any(|&g| g)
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

/// The Clock frame that tells legs which tick the plant opened last (a leg
/// that was reset learns the full tick from it; the Sync counter wraps).
pub fn clock_frame(k: u32) -> Option<CanFrame> {
    Message::Clock(protocol::ClockRepr { tick: k })
        .emit(PLANT)
        .ok()
}

/// The configuration frames for every leg (Config x PARAM_COUNT + ConfigCommit each).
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
    let (node, a) = match Message::parse_addressed(frame) {
        Ok((node, Message::ConfigAck(a))) => (node, a),
        Err(protocol::Error::Version { got }) => {
            let (_, node) = protocol::id::unpack(frame.raw_id())
                .ok()
                .filter(|(f, _)| *f == protocol::Function::ConfigAck)?;
            return Some(Err((
                protocol::AckResult::VersionMismatch,
                version_mismatch(node, got),
            )));
        }
        _ => return None,
    };
    if a.result == protocol::AckResult::VersionMismatch {
        return Some(Err((
            a.result,
            version_mismatch(node, protocol::PROTOCOL_VERSION),
        )));
    }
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

fn version_mismatch(leg: u8, theirs: u8) -> String {
    let ours = protocol::PROTOCOL_VERSION;
    if theirs == ours {
        format!("leg {leg} refused the plant's protocol version {ours}: it speaks another one (a leg firmware of another version; rebuild both ends from one source)")
    } else {
        format!("leg {leg} speaks protocol version {theirs}, this plant speaks {ours}: rebuild both ends from one source")
    }
}
