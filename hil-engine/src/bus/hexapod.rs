//! This project's protocol (`protocol/`) as a bus profile: the plant's
//! Sync and Sensor frames, the legs' Command, Status, Heartbeat and
//! ConfigAck frames, and the configuration handshake (docs/PROTOCOL.md).

use super::{Ack, BusProfile, LegCommand, Profile, Record, Saturation};
use controller::config::LegConfig;
use plant::Plant;
use protocol::signal::Signal;
use protocol::wire::sensor::{FX, FY, THETA1, THETA2};
use protocol::{
    CanFrame, CommandRepr, FaultCode, ForceLsb, Message, NodeState, RangePolicy, SensorRepr,
    SyncRepr, PLANT,
};

/// `bus.profile = "hil"`.
pub const PROFILE: Profile = Profile {
    name: "hil",
    new: |legs, _| {
        Box::new(
            Hexapod::new(legs.first().map(|c| c.force_lsb).unwrap_or_default()).configured(legs),
        )
    },
    traffic: super::traffic::HIL,
};

/// The plant's end of the protocol.
pub struct Hexapod {
    /// Newtons per count of the Sensor frames' FX and FY (the legs' FORCE_LSB).
    force_lsb: ForceLsb,
    /// Each leg's configuration hash (by leg number), to tell an answer the
    /// handshake already had, repeated, from a wrong one.
    hashes: Vec<(u8, u32)>,
}

impl Hexapod {
    /// The plant's end whose Sensor forces go at `force_lsb` N per count.
    pub fn new(force_lsb: ForceLsb) -> Self {
        Self {
            force_lsb,
            hashes: Vec::new(),
        }
    }

    /// The same, knowing the configuration each of `legs` is sent.
    pub fn configured(self, legs: &[LegConfig]) -> Self {
        let hashes = legs
            .iter()
            .map(|c| (c.leg, controller::node::leg_params(c).hash()))
            .collect();
        Self { hashes, ..self }
    }

    /// The frames that open tick `k`: Sync, then one Sensor frame per leg
    /// from its joint angles `theta(i)` [rad] and its force sensor's
    /// reading `rec.force[i]` [N] (in counts of FORCE_LSB; a value beyond
    /// its field is sent as the field's end and counted, in N for the
    /// forces). [`BusProfile::open`] from the plant's encoders; the DBC
    /// gateway (`transport::gateway`) from a DBC's frames.
    pub(crate) fn sensor_frames(
        &self,
        k: u32,
        theta: &dyn Fn(usize) -> [f64; 2],
        rec: &mut Record,
        out: &mut Vec<CanFrame>,
    ) {
        if let Ok(f) = Message::Sync(SyncRepr::for_tick(k)).emit(PLANT) {
            out.push(f);
        }
        // Exact: the division by a power of two, and f64 -> f32 rounding
        // commutes with it (at 1 N per count, the division by 1).
        let lsb = f64::from(self.force_lsb.newtons());
        for i in 0..rec.legs() {
            let encoder = theta(i);
            let force = rec.force[i];
            let node = (i + 1) as u8;
            // `unit` [N or rad] per raw unit of the value handed to the field.
            let mut value = |s: &Signal, v: f64, unit: f64| {
                let (sent, clamped) = s.saturate((v / unit) as f32);
                if clamped {
                    let saturation = Saturation {
                        tick: k,
                        leg: node,
                        signal: s.name,
                        value: v,
                        limit: f64::from(sent) * unit,
                    };
                    rec.saturated(saturation, s.field == FX.field || s.field == FY.field);
                }
                Some(sent)
            };
            let repr = SensorRepr {
                theta: [
                    value(&THETA1, encoder[0], 1.0),
                    value(&THETA2, encoder[1], 1.0),
                ],
                force_counts: [value(&FX, force[0], lsb), value(&FY, force[1], lsb)],
                seq: protocol::seq::seq4(k),
            };
            let msg = Message::Sensor(repr);
            // Only a non-finite value is left out of range: it is sent as
            // "not available", and the controller faults on it.
            let frame = match msg.emit(node) {
                Ok(f) => Some(f),
                Err(_) => {
                    let values = [encoder[0], encoder[1], force[0], force[1]];
                    let names = [THETA1.name, THETA2.name, FX.name, FY.name];
                    let bad = values.iter().position(|v| !v.is_finite()).unwrap_or(0);
                    rec.flagged(k, node, names[bad]);
                    msg.emit_with(node, RangePolicy::Flag).ok()
                }
            };
            out.extend(frame);
        }
    }
}

fn is_fault(state: NodeState, fault: FaultCode) -> bool {
    fault != FaultCode::None || state == NodeState::Fault
}

impl BusProfile for Hexapod {
    /// Sync, then one Sensor frame per leg from the encoder angles and the
    /// force sensors' readings (`rec.force`; in counts of FORCE_LSB; a value
    /// beyond its field is sent as the field's end and counted, in N for
    /// the forces).
    fn open(&mut self, k: u32, plant: &Plant, rec: &mut Record, out: &mut Vec<CanFrame>) {
        self.sensor_frames(k, &|i| plant.leg(i).encoder, rec, out);
    }

    fn take(&mut self, k: u32, frame: &CanFrame, rec: &mut Record, _out: &mut Vec<CanFrame>) {
        let Ok((node, msg)) = Message::parse_addressed(frame) else {
            rec.reject();
            return;
        };
        let idx = usize::from(node).wrapping_sub(1);
        let ours = idx < rec.legs();
        match msg {
            Message::Command(c) if ours => command(k, idx, &c, rec),
            Message::Status(s) if ours => {
                rec.stats.status_frames += 1;
                let (state, fault) = (s.status.state, s.status.fault);
                rec.state(k, idx, state.name(), fault.name(), is_fault(state, fault));
                if state == NodeState::Fault {
                    rec.fault_dated(node, s.event_tick, state as u8, fault as u8);
                }
            }
            Message::Heartbeat(h) => {
                rec.stats.heartbeats += 1;
                if ours && h.state == protocol::NmtState::BootUp {
                    rec.booted(k, node);
                }
            }
            Message::ConfigAck(a) if ours => {
                let accepted = a.result == protocol::AckResult::Accepted;
                if accepted && rec.reconfigured(k, node) {
                    return;
                }
                if accepted && self.hashes.contains(&(node, a.hash)) {
                    // The handshake re-sends the configuration to legs not
                    // yet heard (every 250 ms); a leg slower than that
                    // answers each copy, and the later answers arrive now.
                    rec.stats.repeated_acks += 1;
                } else {
                    rec.reject();
                }
            }
            _ => rec.reject(),
        }
    }

    fn is_command(&self, frame: &CanFrame) -> bool {
        matches!(
            protocol::id::unpack(frame.raw_id()),
            Ok((protocol::Function::Command, _))
        )
    }

    /// The configuration frames of every leg (Config x PARAM_COUNT +
    /// ConfigCommit each), after a boot led by the Clock frame that tells
    /// the leg which tick the plant opened last (a leg that was reset
    /// learns the full tick from it; the Sync counter wraps).
    fn configure(&self, after: Option<u32>, legs: &[LegConfig]) -> Result<Vec<CanFrame>, String> {
        let mut out: Vec<CanFrame> = after
            .and_then(|k| {
                Message::Clock(protocol::ClockRepr { tick: k })
                    .emit(PLANT)
                    .ok()
            })
            .into_iter()
            .collect();
        for c in legs {
            let p = controller::node::leg_params(c);
            let frames = p
                .to_frames(c.leg)
                .map_err(|e| format!("leg {}: config cannot be encoded: {e:?}", c.leg))?;
            out.extend(frames);
        }
        Ok(out)
    }

    fn ack(&self, legs: &[LegConfig], frame: &CanFrame) -> Option<Ack> {
        check_ack(legs, frame).map(|r| match r {
            Ok(leg) => Ack::Accepted(leg),
            Err((protocol::AckResult::Incomplete | protocol::AckResult::HashMismatch, _)) => {
                Ack::Retry
            }
            Err((_, m)) => Ack::Refused(m),
        })
    }
}

/// A Command frame for tick `k` from leg `idx` (0-based): a stale or
/// repeated one is rejected; a torque sent "not available" holds the last.
fn command(k: u32, idx: usize, c: &CommandRepr, rec: &mut Record) {
    if !protocol::seq8_matches(k, c.seq) {
        rec.reject();
        return;
    }
    let prev = rec.last(idx);
    let tau = |j: usize| c.tau[j].map_or(prev.tau[j], f64::from);
    let cmd = LegCommand {
        tau: [tau(0), tau(1)],
        saturated: c.status.saturated,
        state: c.status.state as u8,
        fault: c.status.fault as u8,
        missing: false,
    };
    if rec.command(idx, cmd) {
        let (state, fault) = (c.status.state, c.status.fault);
        rec.state(k, idx, state.name(), fault.name(), is_fault(state, fault));
    }
}

/// Checks a ConfigAck frame against what was sent; returns the acked leg,
/// or the leg's verdict and a message.
fn check_ack(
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

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{AckRepr, AckResult};

    fn ack(leg: u8, hash: u32, result: AckResult) -> CanFrame {
        Message::ConfigAck(AckRepr { hash, result })
            .emit(leg)
            .unwrap()
    }

    #[test]
    fn a_repeated_accepted_answer_is_counted_not_rejected() {
        let legs: Vec<LegConfig> = (1..=6).map(|l| LegConfig::paper_default(l, 6)).collect();
        let mut p = Hexapod::new(ForceLsb::N1).configured(&legs);
        let mut rec = Record::new(6);
        let hash = controller::node::leg_params(&legs[4]).hash();
        p.take(
            3,
            &ack(5, hash, AckResult::Accepted),
            &mut rec,
            &mut Vec::new(),
        );
        assert_eq!((rec.stats.repeated_acks, rec.stats.rejected), (1, 0));
        // Another hash, or a refusal, is not the handshake's answer.
        p.take(
            3,
            &ack(5, hash ^ 1, AckResult::Accepted),
            &mut rec,
            &mut Vec::new(),
        );
        p.take(
            3,
            &ack(5, hash, AckResult::InvalidValue),
            &mut rec,
            &mut Vec::new(),
        );
        assert_eq!((rec.stats.repeated_acks, rec.stats.rejected), (1, 2));
    }
}
