//! The DBC gateway: this project's leg firmware behind a team's DBC bus
//! (`hil run --dbc FILE --map FILE`, docs/DBC.md). [`Gateway`] wraps the
//! firmware's port (native frames, the `hil` profile) and is itself a
//! [`Port`] that speaks the DBC's frames to the plant, as the fault
//! injector wraps a port: it is the firmware's CAN interface.
//!
//! Plant to firmware: the map's "sends" messages of a tick are decoded
//! (joint angles, foot forces, the tick counter) and forwarded as the Sync
//! and Sensor frames the `hil` profile would send for those values
//! (`Hexapod::sensor_frames`). Firmware to plant: each leg's Command frame
//! is decoded (a torque "not available" holds the last) and every DBC
//! "receives" message is encoded once all its torques of the tick came.
//! Status, Heartbeat and ConfigAck frames are consumed and counted; the
//! legs' states and faults go into the gateway's own [`Record`], which the
//! run merges into its summary ([`GatewayHandle::merge_into`]): a leg's
//! fault is a `leg_fault` problem and the run ends faulted.

use super::{LinkError, LinkStats, Port, PortInfo};
use crate::bus::dbc::{DbcBus, Role};
use crate::bus::hexapod::Hexapod;
use crate::bus::{Ack, BusProfile, Record, CONFIG_RETRY};
use crate::error::HilError;
use controller::config::LegConfig;
use protocol::CanFrame;
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What the gateway saw beyond the frames it carried.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GatewayStats {
    /// Plant frames dropped: an identifier the map does not send, or a
    /// length other than the DBC's.
    pub foreign: u64,
    /// Native frames it could not use (unparseable, a stale or repeated
    /// command, an unexpected ConfigAck).
    pub rejected: u64,
    /// Leg commands taken (one per leg and tick).
    pub commands: u64,
    /// Status frames from the legs.
    pub status_frames: u64,
    /// Heartbeats from the legs.
    pub heartbeats: u64,
    /// Accepted ConfigAcks repeated after the handshake.
    pub repeated_acks: u64,
    /// Fault reports (a Status or Command in fault, or with a fault code)
    /// that changed a leg's state.
    pub faults: u64,
    /// Torques beyond their DBC signal's range, sent as the range's end.
    pub torques_clamped: u64,
    /// Legs configured again after they announced a boot.
    pub reconfigurations: u64,
}

/// The gateway's record and counters, shared with its [`GatewayHandle`].
struct Shared {
    rec: Record,
    foreign: u64,
    torques_clamped: u64,
}

/// What the run reads of the gateway after the walk (the gateway itself is
/// behind the loop's `Box<dyn Port>`).
#[derive(Clone)]
pub struct GatewayHandle(Rc<RefCell<Shared>>);

impl GatewayHandle {
    /// The counters so far.
    pub fn stats(&self) -> GatewayStats {
        let s = self.0.borrow();
        let r = &s.rec;
        GatewayStats {
            foreign: s.foreign,
            rejected: r.stats.rejected,
            commands: r.stats.commands,
            status_frames: r.stats.status_frames,
            heartbeats: r.stats.heartbeats,
            repeated_acks: r.stats.repeated_acks,
            faults: r.events.iter().filter(|e| e.is_fault).count() as u64,
            torques_clamped: s.torques_clamped,
            reconfigurations: r.reconfigured.len() as u64,
        }
    }

    /// Adds what the firmware reported to the plant's record `rec` (whose
    /// DBC profile cannot hear it): the legs' state changes and faults
    /// (summary.json's `state_changes`, `faults`, a fault a `leg_fault`
    /// problem), their Status frames, heartbeats and repeated ConfigAcks;
    /// the frames the gateway could not use count as rejected; the Sensor
    /// values the firmware got saturated or flagged as such.
    pub fn merge_into(&self, rec: &mut Record) {
        let s = self.0.borrow();
        let g = &s.rec;
        rec.events.extend(g.events.iter().cloned());
        rec.events.sort_by_key(|e| e.tick);
        rec.stats.rejected += g.stats.rejected + s.foreign;
        rec.stats.status_frames += g.stats.status_frames;
        rec.stats.heartbeats += g.stats.heartbeats;
        rec.stats.repeated_acks += g.stats.repeated_acks;
        for sat in &g.saturations {
            let is_force = sat.signal == protocol::wire::sensor::FX.name
                || sat.signal == protocol::wire::sensor::FY.name;
            rec.saturated(sat.clone(), is_force);
        }
        if let Some((k, leg, signal)) = g.first_flagged {
            rec.flagged(k, leg, signal);
        }
    }
}

/// The firmware's port `P` (native frames) as a port of the DBC's frames.
pub struct Gateway<P: Port> {
    inner: P,
    bus: Arc<DbcBus>,
    legs: Vec<LegConfig>,
    hex: Hexapod,
    shared: Rc<RefCell<Shared>>,
    /// Each leg's joint angles as last decoded [rad].
    theta: Vec<[f64; 2]>,
    /// The tick the plant opened last.
    k: u32,
    /// The tick the gateway expects next (its own count; the first is 0).
    next: u32,
    /// Each "receives" message sent this tick.
    done: Vec<bool>,
    /// The DBC side's counters.
    stats: LinkStats,
    frames: Vec<CanFrame>,
}

impl<P: Port> Gateway<P> {
    /// The gateway over `inner`, the firmware's end of the run's link,
    /// facing the plant with `bus`: configures every leg of `legs` as the
    /// `hil` profile's handshake does (Config x PARAM_COUNT + ConfigCommit,
    /// re-sent every [`CONFIG_RETRY`] to legs not yet acked) and waits up
    /// to `timeout` for each leg's accepted ConfigAck. A refusal or a leg
    /// silent until then is an error naming the leg.
    pub fn new(
        inner: P,
        bus: Arc<DbcBus>,
        legs: &[LegConfig],
        timeout: Duration,
    ) -> Result<Self, HilError> {
        let force_lsb = legs.first().map(|c| c.force_lsb).unwrap_or_default();
        let n = legs.len();
        let done = vec![false; bus.map.receives.len()];
        let mut gw = Self {
            inner,
            bus,
            legs: legs.to_vec(),
            hex: Hexapod::new(force_lsb).configured(legs),
            shared: Rc::new(RefCell::new(Shared {
                rec: Record::new(n),
                foreign: 0,
                torques_clamped: 0,
            })),
            theta: vec![[0.0; 2]; n],
            k: 0,
            next: 0,
            done,
            stats: LinkStats::default(),
            frames: Vec::new(),
        };
        gw.configure(timeout)?;
        Ok(gw)
    }

    /// What the run reads after the walk.
    pub fn handle(&self) -> GatewayHandle {
        GatewayHandle(Rc::clone(&self.shared))
    }

    fn configure(&mut self, timeout: Duration) -> Result<(), HilError> {
        let deadline = Instant::now() + timeout;
        let mut acked = vec![false; self.legs.len()];
        let mut got = Vec::new();
        while acked.iter().any(|a| !a) {
            let now = Instant::now();
            if now >= deadline {
                let missing: Vec<String> = self
                    .legs
                    .iter()
                    .zip(&acked)
                    .filter(|(_, a)| !**a)
                    .map(|(c, _)| c.leg.to_string())
                    .collect();
                return Err(HilError::RunFailed(format!(
                    "DBC gateway: no configuration acknowledgement from leg(s) {} within {:.1} s",
                    missing.join(", "),
                    timeout.as_secs_f64()
                )));
            }
            let pending: Vec<LegConfig> = self
                .legs
                .iter()
                .zip(&acked)
                .filter(|(_, a)| !**a)
                .map(|(c, _)| *c)
                .collect();
            let frames = self
                .hex
                .configure(None, &pending)
                .map_err(HilError::BadInput)?;
            // A link whose far end nobody reads yet fills up: waiting, not failing.
            match self.inner.send(0, &frames) {
                Ok(()) | Err(LinkError::Io(_)) => {}
                Err(e) => {
                    return Err(HilError::RunFailed(format!(
                        "DBC gateway: sending the configuration: {e}"
                    )))
                }
            }
            let round = (now + CONFIG_RETRY).min(deadline);
            while Instant::now() < round && acked.iter().any(|a| !a) {
                got.clear();
                self.inner.recv(round, &mut got).map_err(|e| {
                    HilError::RunFailed(format!("DBC gateway: waiting for configuration acks: {e}"))
                })?;
                for f in &got {
                    match self.hex.ack(&self.legs, f) {
                        Some(Ack::Accepted(leg)) => {
                            if let Some(i) = self.legs.iter().position(|c| c.leg == leg) {
                                acked[i] = true;
                            }
                        }
                        Some(Ack::Retry) | None => {}
                        Some(Ack::Refused(m)) => {
                            return Err(HilError::RunFailed(format!("DBC gateway: {m}")))
                        }
                    }
                }
                if got.is_empty() && self.inner.info().quiescent {
                    break;
                }
            }
        }
        Ok(())
    }

    /// The "sends" message (index into the DBC) of `frame`'s identifier.
    fn sent_message(&self, frame: &CanFrame) -> Option<usize> {
        let db = &self.bus.db;
        self.bus
            .map
            .sends
            .iter()
            .copied()
            .find(|&i| db.messages[i].is(frame))
    }

    /// The tick whose counter reads `raw` (the tick modulo `span`): the one
    /// nearest the gateway's own count.
    fn unwrap_tick(&self, raw: i128, span: i128) -> u32 {
        let own = i128::from(self.next);
        let mut k = own - own.rem_euclid(span) + raw.rem_euclid(span);
        if k - own > span / 2 {
            k -= span;
        } else if own - k > span / 2 {
            k += span;
        }
        if k < 0 {
            k += span;
        }
        u32::try_from(k).unwrap_or(self.next)
    }

    /// Every "receives" message whose torques all came this tick, encoded.
    fn emit(&mut self, out: &mut Vec<CanFrame>) {
        let bus = Arc::clone(&self.bus);
        let mut shared = self.shared.borrow_mut();
        let Shared {
            rec,
            torques_clamped,
            ..
        } = &mut *shared;
        for (n, &i) in bus.map.receives.iter().enumerate() {
            if self.done.get(n).copied().unwrap_or(true) {
                continue;
            }
            let m = &bus.db.messages[i];
            let torques = || {
                bus.map
                    .bindings
                    .iter()
                    .filter(move |b| b.msg == i)
                    .filter_map(|b| match b.role {
                        Role::Torque(leg, j) => Some((leg, j, &m.signals[b.sig])),
                        _ => None,
                    })
            };
            let ready = torques().all(|(leg, _, _)| leg < rec.legs() && !rec.cmds[leg].missing);
            if !ready {
                continue;
            }
            let mut data = [0u8; 8];
            let data = &mut data[..usize::from(m.len.min(8))];
            for (leg, j, s) in torques() {
                if s.encode(rec.cmds[leg].tau[j], data) {
                    *torques_clamped += 1;
                }
            }
            if let Ok(f) = m.frame(data) {
                self.stats.frames_in += 1;
                self.stats.bytes_in += data.len() as u64;
                out.push(f);
            }
            self.done[n] = true;
        }
    }
}

impl<P: Port> Port for Gateway<P> {
    /// The plant's DBC frames of a tick: decoded, and forwarded as Sync and
    /// one Sensor frame per leg; a frame the map does not send is dropped
    /// and counted as foreign. A batch without any of the map's messages
    /// forwards nothing.
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        let bus = Arc::clone(&self.bus);
        let mut opened = false;
        let mut tick = None;
        {
            let mut shared = self.shared.borrow_mut();
            let n = shared.rec.legs();
            for f in frames {
                self.stats.frames_out += 1;
                self.stats.bytes_out += f.payload().len() as u64;
                let Some(i) = self.sent_message(f) else {
                    shared.foreign += 1;
                    continue;
                };
                let m = &bus.db.messages[i];
                if f.payload().len() != usize::from(m.len) {
                    shared.foreign += 1;
                    continue;
                }
                opened = true;
                for b in bus.map.bindings.iter().filter(|b| b.msg == i) {
                    let s = &m.signals[b.sig];
                    match b.role {
                        Role::Tick => {
                            tick = Some((s.raw(f.payload()), s.raw_range().1 + 1));
                        }
                        Role::Angle(leg, j) if leg < n => {
                            self.theta[leg][j] = s.decode(f.payload())
                        }
                        Role::Force(leg, a) if leg < n => {
                            shared.rec.force[leg][a] = s.decode(f.payload());
                        }
                        // The firmware differentiates its own angles (the
                        // hil Sensor frame has no rate field).
                        _ => {}
                    }
                }
            }
        }
        if !opened {
            return Ok(());
        }
        let k = match tick {
            Some((raw, span)) => self.unwrap_tick(raw, span),
            None => self.next,
        };
        self.k = k;
        self.next = k.wrapping_add(1);
        self.done.iter_mut().for_each(|d| *d = false);
        self.frames.clear();
        {
            let mut shared = self.shared.borrow_mut();
            shared.rec.new_tick();
            let theta = &self.theta;
            self.hex
                .sensor_frames(k, &|i| theta[i], &mut shared.rec, &mut self.frames);
        }
        self.inner.send(k, &self.frames)
    }

    /// The firmware's frames: each leg's Command decoded; each DBC
    /// command message once all its torques of the tick came. Waits (as
    /// the inner port does, up to `deadline`) until at least one DBC frame
    /// is ready or the firmware has nothing more to say.
    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        let before = out.len();
        let mut got = Vec::new();
        let mut replies = Vec::new();
        loop {
            got.clear();
            self.inner.recv(deadline, &mut got)?;
            {
                let mut shared = self.shared.borrow_mut();
                for f in &got {
                    self.hex.take(self.k, f, &mut shared.rec, &mut replies);
                }
                if !shared.rec.needs_config.is_empty() {
                    // A leg rebooted: configured again, as the run loop does.
                    let legs: Vec<LegConfig> = self
                        .legs
                        .iter()
                        .filter(|c| shared.rec.needs_config.contains(&c.leg))
                        .copied()
                        .collect();
                    shared.rec.needs_config.clear();
                    let frames = self
                        .hex
                        .configure(Some(self.k), &legs)
                        .map_err(LinkError::Io)?;
                    for c in &legs {
                        shared.rec.reconfigured.push((self.k, c.leg, None));
                    }
                    drop(shared);
                    self.inner.send(self.k, &frames)?;
                }
            }
            self.emit(out);
            let quiet = got.is_empty() && self.inner.info().quiescent;
            if out.len() > before || quiet || Instant::now() >= deadline {
                return Ok(());
            }
        }
    }

    /// The inner port's, its frames counted on the DBC side.
    fn info(&self) -> PortInfo<'_> {
        let inner = self.inner.info();
        PortInfo {
            stats: LinkStats {
                decode_errors: inner.stats.decode_errors,
                ..self.stats
            },
            ..inner
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bus::dbc::{Database, Map};
    use protocol::{AckRepr, AckResult, CommandRepr, FaultCode, Message, NodeState, StatusByte};

    const DBC: &str = include_str!("../../../contrib/dbc-controller/robot.dbc");
    const MAP: &str = include_str!("../../../contrib/dbc-controller/robot.map.toml");

    fn bus() -> Arc<DbcBus> {
        let db = Database::parse(DBC).unwrap();
        let map = Map::parse(MAP, &db).unwrap();
        Arc::new(DbcBus { db, map })
    }

    fn legs() -> Vec<LegConfig> {
        (1..=6).map(|l| LegConfig::paper_default(l, 6)).collect()
    }

    /// The firmware's end: answers the configuration with `verdict` (every
    /// leg's hash as sent), keeps what it was sent, says what it is told to.
    struct Firmware {
        legs: Vec<LegConfig>,
        verdict: AckResult,
        sent: Vec<CanFrame>,
        queue: Vec<CanFrame>,
    }

    impl Firmware {
        fn new(verdict: AckResult) -> Self {
            Self {
                legs: legs(),
                verdict,
                sent: Vec::new(),
                queue: Vec::new(),
            }
        }
    }

    impl Port for Firmware {
        fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
            for f in frames {
                if let Ok((leg, Message::ConfigCommit(_))) = Message::parse_addressed(f) {
                    let c = self.legs.iter().find(|c| c.leg == leg).unwrap();
                    let hash = controller::node::leg_params(c).hash();
                    // Leg 3 refuses when told to.
                    let result = if leg == 3 {
                        self.verdict
                    } else {
                        AckResult::Accepted
                    };
                    let ack = Message::ConfigAck(AckRepr { hash, result });
                    self.queue.push(ack.emit(leg).unwrap());
                }
            }
            self.sent.extend_from_slice(frames);
            Ok(())
        }
        fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
            out.append(&mut self.queue);
            Ok(())
        }
        fn info(&self) -> PortInfo<'_> {
            PortInfo {
                iface: "fw0",
                stats: LinkStats::default(),
                quiescent: true,
                withheld_commands: 0,
            }
        }
    }

    fn gateway() -> Gateway<Firmware> {
        Gateway::new(
            Firmware::new(AckResult::Accepted),
            bus(),
            &legs(),
            Duration::from_secs(1),
        )
        .expect("every leg acks")
    }

    /// The plant's DBC frames of tick `k` for these angles and forces, as
    /// the DBC profile encodes them.
    fn plant_frames(k: u32, theta: &[[f64; 2]], force: &[[f64; 2]]) -> Vec<CanFrame> {
        let bus = bus();
        let mut out = Vec::new();
        for &i in &bus.map.sends {
            let m = &bus.db.messages[i];
            let mut data = vec![0u8; usize::from(m.len)];
            for b in bus.map.bindings.iter().filter(|b| b.msg == i) {
                let s = &m.signals[b.sig];
                match b.role {
                    Role::Tick => s.put_raw(i128::from(k) % (s.raw_range().1 + 1), &mut data),
                    Role::Angle(l, j) => assert!(!s.encode(theta[l][j], &mut data)),
                    Role::Force(l, a) => assert!(!s.encode(force[l][a], &mut data)),
                    Role::Rate(..) => assert!(!s.encode(0.25, &mut data)),
                    Role::Torque(..) => unreachable!(),
                }
            }
            out.push(m.frame(&data).unwrap());
        }
        out
    }

    /// The (theta, force counts) of each leg's Sensor frame among `frames`, and the Sync's tick.
    /// A leg's Sensor frame: its angles [rad] and force counts.
    type Reading = ([f32; 2], [f32; 2]);

    fn sensors(frames: &[CanFrame]) -> (Option<SyncTick>, Vec<Reading>) {
        let mut sync = None;
        let mut out = Vec::new();
        for f in frames {
            match Message::parse_addressed(f) {
                Ok((_, Message::Sync(s))) => sync = Some(SyncTick(format!("{s:?}"))),
                Ok((_, Message::Sensor(s))) => {
                    assert_eq!(s.seq, protocol::seq::seq4(TICK));
                    out.push((
                        s.theta.map(|t| t.unwrap()),
                        s.force_counts.map(|c| c.unwrap()),
                    ));
                }
                _ => {}
            }
        }
        (sync, out)
    }

    #[derive(Debug, PartialEq)]
    struct SyncTick(String);

    const TICK: u32 = 70_000;

    #[test]
    fn a_dbc_tick_becomes_the_sensor_frames_the_hil_profile_sends() {
        let mut gw = gateway();
        // The handshake sent each leg its configuration, and nothing else.
        let commits = gw
            .inner
            .sent
            .iter()
            .filter(|f| {
                matches!(
                    Message::parse_addressed(f),
                    Ok((_, Message::ConfigCommit(_)))
                )
            })
            .count();
        assert_eq!(commits, 6);
        gw.inner.sent.clear();
        let theta: Vec<[f64; 2]> = (0..6)
            .map(|l| [0.1 * l as f64 - 0.3, 1.2 - 0.05 * l as f64])
            .collect();
        let force: Vec<[f64; 2]> = (0..6)
            .map(|l| [3.5 * l as f64 - 7.0, 180.0 + l as f64])
            .collect();
        // Up to tick 70,000: the 16-bit counter has wrapped once.
        gw.next = TICK;
        gw.send(TICK, &plant_frames(TICK, &theta, &force)).unwrap();
        assert_eq!(gw.k, TICK);
        let got = sensors(&gw.inner.sent);

        // What the hil profile sends for the same values, unquantised.
        let mut rec = Record::new(6);
        rec.force.copy_from_slice(&force);
        let mut want = Vec::new();
        Hexapod::new(legs()[0].force_lsb).sensor_frames(TICK, &|i| theta[i], &mut rec, &mut want);
        let want = sensors(&want);
        assert_eq!(got.0, want.0, "the Sync of tick {TICK}");
        assert_eq!(got.1.len(), 6);
        let b = bus();
        let res = |name: &str| {
            b.db.messages
                .iter()
                .flat_map(|m| &m.signals)
                .find(|s| s.name == name)
                .unwrap()
                .factor
                .abs()
        };
        for ((t, f), (wt, wf)) in got.1.iter().zip(&want.1) {
            for j in 0..2 {
                let d = f64::from((t[j] - wt[j]).abs());
                assert!(
                    d <= res("HIP_ANG").max(res("KNEE_ANG")) / 2.0 + 1e-6,
                    "{t:?} {wt:?}"
                );
                // Force counts at 1 N each: the DBC's resolution and a count.
                let d = f64::from((f[j] - wf[j]).abs());
                assert!(d <= res("FX1").max(res("FY1")) / 2.0 + 1.0, "{f:?} {wf:?}");
            }
        }
        // A frame the map does not send is dropped and counted.
        gw.inner.sent.clear();
        gw.send(TICK + 1, &[CanFrame::new(0x7ff, &[1, 2]).unwrap()])
            .unwrap();
        assert!(gw.inner.sent.is_empty());
        assert_eq!(gw.handle().stats().foreign, 1);
    }

    fn command(leg: u8, k: u32, tau: [Option<f32>; 2], state: NodeState) -> CanFrame {
        Message::Command(CommandRepr {
            tau,
            seq: protocol::seq::seq8(k),
            status: StatusByte {
                state,
                fault: if state == NodeState::Fault {
                    FaultCode::Watchdog
                } else {
                    FaultCode::None
                },
                saturated: [false; 2],
            },
        })
        .emit(leg)
        .unwrap()
    }

    #[test]
    fn a_command_turns_into_its_dbc_torque_frame() {
        let mut gw = gateway();
        let theta = vec![[0.0, 1.0]; 6];
        let force = vec![[0.0, 100.0]; 6];
        gw.send(0, &plant_frames(0, &theta, &force)).unwrap();
        for leg in 1..=6u8 {
            let tau = [Some(1.5 * f32::from(leg)), Some(-2.25)];
            gw.inner
                .queue
                .push(command(leg, 0, tau, NodeState::Running));
        }
        let mut out = Vec::new();
        gw.recv(Instant::now(), &mut out).unwrap();
        assert_eq!(out.len(), 6, "one torque message per leg");
        let b = bus();
        let decode = |f: &CanFrame, sig: &str| {
            let m = b.db.messages.iter().find(|m| m.is(f)).unwrap();
            assert_eq!(f.payload().len(), usize::from(m.len), "the DBC's length");
            m.signal(sig).unwrap().decode(f.payload())
        };
        // The DBC's step (0.0125 N m) and the Command frame's (TAU1: 0.02 N m).
        let step = b.db.message("LEG1_TORQUE").unwrap().signal("HIP_TAU");
        let res = step.unwrap().factor + 0.02;
        for (i, f) in out.iter().enumerate() {
            let m = b.db.messages.iter().find(|m| m.is(f)).unwrap();
            assert_eq!(m.name, format!("LEG{}_TORQUE", i + 1));
            assert!((decode(f, "HIP_TAU") - 1.5 * (i + 1) as f64).abs() <= res / 2.0 + 1e-9);
            assert!((decode(f, "KNEE_TAU") + 2.25).abs() <= res / 2.0 + 1e-9);
        }
        // Next tick: leg 1's hip torque "not available" holds the last one;
        // leg 2 reports a fault; a stale command is rejected.
        gw.send(1, &plant_frames(1, &theta, &force)).unwrap();
        gw.inner
            .queue
            .push(command(1, 1, [None, Some(0.5)], NodeState::Running));
        gw.inner
            .queue
            .push(command(2, 1, [Some(0.0), Some(0.0)], NodeState::Fault));
        gw.inner
            .queue
            .push(command(3, 0, [Some(9.0), Some(9.0)], NodeState::Running));
        out.clear();
        gw.recv(Instant::now(), &mut out).unwrap();
        assert_eq!(out.len(), 2, "legs 1 and 2 answered tick 1");
        assert!((decode(&out[0], "HIP_TAU") - 1.5).abs() <= res / 2.0 + 1e-9);
        assert!((decode(&out[0], "KNEE_TAU") - 0.5).abs() <= res / 2.0 + 1e-9);
        let s = gw.handle().stats();
        assert_eq!((s.commands, s.faults, s.rejected), (8, 1, 1), "{s:?}");
        // The fault reaches the run's record as a leg fault.
        let mut rec = Record::new(6);
        gw.handle().merge_into(&mut rec);
        let ev = rec
            .events
            .iter()
            .find(|e| e.is_fault)
            .expect("a fault event");
        assert_eq!((ev.leg, ev.tick), (2, 1));
        assert_eq!(rec.stats.rejected, 1);
    }

    #[test]
    fn a_refused_configuration_names_the_leg() {
        let e = Gateway::new(
            Firmware::new(AckResult::InvalidValue),
            bus(),
            &legs(),
            Duration::from_secs(1),
        )
        .err()
        .expect("leg 3 refuses");
        assert!(e.to_string().contains("leg 3"), "{e}");
    }

    #[test]
    fn a_silent_leg_is_named_at_the_deadline() {
        let mut fw = Firmware::new(AckResult::Accepted);
        fw.legs.retain(|c| c.leg != 5);
        // The mock answers only the legs it knows: leg 5 stays silent.
        struct Deaf(Firmware);
        impl Port for Deaf {
            fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
                let keep: Vec<CanFrame> = frames
                    .iter()
                    .filter(|f| !matches!(Message::parse_addressed(f), Ok((5, _))))
                    .copied()
                    .collect();
                self.0.send(tick, &keep)
            }
            fn recv(&mut self, d: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
                self.0.recv(d, out)
            }
            fn info(&self) -> PortInfo<'_> {
                self.0.info()
            }
        }
        let e = Gateway::new(Deaf(fw), bus(), &legs(), Duration::from_millis(600))
            .err()
            .expect("leg 5 is silent");
        assert!(e.to_string().contains("leg(s) 5 within"), "{e}");
    }
}
