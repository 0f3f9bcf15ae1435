//! One joint as a CiA 402 drive: its NMT state, its power state machine,
//! its PDOs and its own loops, over its dictionary ([`super::od`]).
//!
//! Units as the profile defines them: a position in counts of 608Fh/1 per
//! turn (the joint's encoder angle), a velocity in counts/s, a torque in
//! thousandths of the rated torque 6076h (mN m).

use super::od::{at, Values};
use super::sdo::{Server, WriteContext};
use protocol::canopen::ds402::{self, Mode, State};
use protocol::canopen::{self as co, NmtCommand, NmtState};
use protocol::CanFrame;

const CONTROLWORD: usize = at(0x6040, 0);
const STATUSWORD: usize = at(0x6041, 0);
const MODE: usize = at(0x6060, 0);
const MODE_DISPLAY: usize = at(0x6061, 0);
const POSITION: usize = at(0x6064, 0);
const VELOCITY: usize = at(0x606C, 0);
const TORQUE: usize = at(0x6077, 0);
const ERROR_REGISTER: usize = at(0x1001, 0);

/// Why a drive faulted: its EMCY error code (CiA 301 / 402) and name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// 8611h: following error (6065h for longer than 6066h).
    FollowingError,
    /// 8130h: the master's heartbeat not heard within 1016h.
    Heartbeat,
    /// 8300h: the torque limit (6072h) held for longer than 2001h.
    TorqueLimit,
}

impl Fault {
    /// Its EMCY error code.
    pub const fn code(self) -> u16 {
        match self {
            Self::FollowingError => 0x8611,
            Self::Heartbeat => 0x8130,
            Self::TorqueLimit => 0x8300,
        }
    }

    /// Its error register bits (1001h): generic, and communication or
    /// device profile specific.
    pub const fn register(self) -> u8 {
        match self {
            Self::Heartbeat => 0x11,
            Self::FollowingError | Self::TorqueLimit => 0x21,
        }
    }

    /// Its name in summary.json.
    pub const fn name(self) -> &'static str {
        match self {
            Self::FollowingError => "FOLLOWING_ERROR",
            Self::Heartbeat => "HEARTBEAT_TIMEOUT",
            Self::TorqueLimit => "TORQUE_LIMIT",
        }
    }
}

/// The values the loops use, taken from the dictionary at a SYNC or a write.
#[derive(Debug, Clone, Copy, Default)]
struct Latched {
    mode: Option<Mode>,
    /// Target position [rad], velocity [rad/s], torque [N m].
    p: f64,
    v: f64,
    t: f64,
    /// Velocity and torque offsets [rad/s, N m].
    v_off: f64,
    t_off: f64,
    /// Position loop gain [1/s]; velocity loop gains [N m s/rad, N m/rad].
    kp_pos: f64,
    kp_vel: f64,
    ki_vel: f64,
    /// The torque limit [N m].
    t_max: f64,
    /// Following error window [rad] and time out [s].
    window: f64,
    window_s: f64,
    /// Time the torque limit may be held [s] (0: always).
    limit_s: f64,
    /// The share of the target position's rate fed forward (2002h).
    ff: f64,
}

/// One joint drive.
#[derive(Debug, Clone)]
pub struct Drive {
    /// Its dictionary.
    pub od: Values,
    sdo: Server,
    /// Its NMT state.
    pub nmt: NmtState,
    /// Its power drive system's state.
    pub state: State,
    latched: Latched,
    /// RPDOs received since the last SYNC, by RPDO (their bytes).
    pending: [Option<Vec<u8>>; 2],
    /// The synchronous RPDOs it has had in operation enabled: each SYNC
    /// after expects them.
    expected: [bool; 2],
    /// SYNCs counted for the TPDOs' transmission types.
    syncs: u32,
    /// The velocity loop's integral [rad].
    integral: f64,
    /// CSP: the target position of the last SYNC [rad], the rate from it
    /// to this SYNC's fed forward [rad/s], the time since this SYNC [s].
    prev_target: Option<f64>,
    v_ff: f64,
    since_sync_s: f64,
    /// The torque applied [N m].
    pub tau: f64,
    /// Time over the following error window, at the torque limit, and
    /// since the master's last heartbeat [s].
    over_window_s: f64,
    at_limit_s: f64,
    silent_s: f64,
    /// Time since its last heartbeat [s].
    since_heartbeat_s: f64,
    /// The fault it is in, if any.
    pub fault: Option<Fault>,
    /// Frames it sends at its next chance (boot-up, EMCY).
    pub outbox: Vec<CanFrame>,
}

impl Drive {
    /// A drive after power-on: boot-up sent, pre-operational, switch on disabled.
    pub fn new(node: u8) -> Self {
        let mut d = Self {
            od: Values::new(node),
            sdo: Server::default(),
            nmt: NmtState::PreOperational,
            state: State::SwitchOnDisabled,
            latched: Latched::default(),
            pending: [None, None],
            expected: [false; 2],
            syncs: 0,
            integral: 0.0,
            prev_target: None,
            v_ff: 0.0,
            since_sync_s: 0.0,
            tau: 0.0,
            over_window_s: 0.0,
            at_limit_s: 0.0,
            silent_s: 0.0,
            since_heartbeat_s: 0.0,
            fault: None,
            outbox: vec![co::heartbeat(node, NmtState::BootUp)],
        };
        d.latch();
        d.show();
        d
    }

    /// Its node-ID.
    pub fn node(&self) -> u8 {
        self.od.node()
    }

    /// Counts per radian of position (608Fh/1 over 608Fh/2 per turn).
    fn counts_per_rad(&self) -> f64 {
        let inc = self.od.get(0x608F, 1) as f64;
        let rev = self.od.get(0x608F, 2).max(1) as f64;
        inc / rev / std::f64::consts::TAU
    }

    /// Newton metres per thousandth of the rated torque.
    fn nm_per_permille(&self) -> f64 {
        self.od.get(0x6076, 0) as f64 * 1e-6
    }

    /// The dictionary's values into the loops.
    fn latch(&mut self) {
        let (c, n) = (self.counts_per_rad(), self.nm_per_permille());
        let g = |i, s| self.od.get(i, s) as f64;
        self.latched = Latched {
            mode: Mode::from_code(self.od.at(MODE) as i8),
            p: g(0x607A, 0) / c,
            v: g(0x60FF, 0) / c,
            t: g(0x6071, 0) * n,
            v_off: g(0x60B1, 0) / c,
            t_off: g(0x60B2, 0) * n,
            kp_pos: g(0x60FB, 1) * 1e-3,
            kp_vel: g(0x60F9, 1) * 1e-3,
            ki_vel: g(0x60F9, 2) * 1e-3,
            t_max: g(0x6072, 0) * n,
            window: g(0x6065, 0) / c,
            window_s: g(0x6066, 0) * 1e-3,
            limit_s: g(0x2001, 0) * 1e-3,
            ff: g(0x2002, 0) * 1e-3,
        };
        self.od.set_at(MODE_DISPLAY, self.od.at(MODE));
    }

    /// The statusword of the state (bits 0-6), voltage enabled (4) once
    /// ready, remote (9), and in operation enabled target reached (10)
    /// and the cyclic mode following (12).
    fn show(&mut self) {
        let mut sw = self.state.statusword_bits() | 0x0200;
        if !matches!(
            self.state,
            State::NotReadyToSwitchOn | State::SwitchOnDisabled | State::Fault
        ) {
            sw |= 0x0010;
        }
        if self.state == State::OperationEnabled {
            sw |= 0x1400;
        }
        self.od.set_at(STATUSWORD, i64::from(sw));
    }

    /// Applies the controlword in the dictionary to the state machine.
    fn control(&mut self, prev: u16) {
        let cw = self.od.at(CONTROLWORD) as u16;
        if let Some(next) = ds402::next(self.state, ds402::command(prev, cw)) {
            if next == State::OperationEnabled && self.state != State::OperationEnabled {
                self.integral = 0.0;
            }
            if self.state == State::Fault && next != State::Fault {
                self.fault = None;
                self.od.set_at(ERROR_REGISTER, 0);
                // EMCY "error reset / no error".
                self.outbox.push(co::emcy(self.node(), 0, 0, [0; 5]));
            }
            self.state = next;
        }
        self.show();
    }

    /// The drive faults (reaction: torque off at once), with its EMCY.
    fn raise(&mut self, f: Fault) {
        if self.state == State::Fault {
            return;
        }
        self.state = State::Fault;
        self.fault = Some(f);
        self.od.set_at(ERROR_REGISTER, i64::from(f.register()));
        self.outbox
            .push(co::emcy(self.node(), f.code(), f.register(), [0; 5]));
        self.show();
    }

    /// An SDO request: its answer.
    pub fn sdo(&mut self, data: &[u8]) -> Option<CanFrame> {
        let prev = self.od.at(CONTROLWORD) as u16;
        let ctx = WriteContext {
            operational: self.nmt == NmtState::Operational,
        };
        let answer = self.sdo.handle(data, &mut self.od, ctx)?;
        self.latch();
        self.control(prev);
        Some(co::sdo_answer(self.node(), answer))
    }

    /// An NMT command to this node.
    pub fn nmt(&mut self, cmd: NmtCommand) {
        if cmd != NmtCommand::Start {
            self.expected = [false; 2];
        }
        match cmd {
            NmtCommand::Start => self.nmt = NmtState::Operational,
            NmtCommand::Stop => self.nmt = NmtState::Stopped,
            NmtCommand::PreOperational => self.nmt = NmtState::PreOperational,
            NmtCommand::ResetNode | NmtCommand::ResetCommunication => {
                let node = self.node();
                let only_comm = cmd == NmtCommand::ResetCommunication;
                let mut fresh = Drive::new(node);
                if only_comm {
                    // The application keeps its state and values.
                    let mut od = self.od.clone();
                    od.reset(true);
                    fresh.od = od;
                    fresh.state = self.state;
                    fresh.fault = self.fault;
                    fresh.latch();
                    fresh.show();
                }
                *self = fresh;
            }
        }
    }

    /// The RPDO (0 or 1) whose COB-ID is `id`, if valid.
    pub fn rpdo_of(&self, id: u16) -> Option<usize> {
        (0..2).find(|&r| {
            let cob = self.od.get(0x1400 + r as u16, 1);
            cob & 0x8000_0000 == 0 && cob & 0x7FF == i64::from(id)
        })
    }

    /// Whether RPDO `r` is synchronous (transmission type 0-240: it takes
    /// effect at the next SYNC); else event-driven (254, 255: at once).
    fn rpdo_is_sync(&self, r: usize) -> bool {
        self.od.get(0x1400 + r as u16, 2) <= 240
    }

    /// An RPDO's bytes (operational only): a synchronous one kept for the
    /// next SYNC, an event-driven one applied at once.
    pub fn rpdo(&mut self, r: usize, data: &[u8]) -> bool {
        if self.nmt != NmtState::Operational {
            return false;
        }
        if !self.rpdo_is_sync(r) {
            let prev = self.od.at(CONTROLWORD) as u16;
            self.apply_rpdo(r, data);
            self.latch();
            self.control(prev);
            return true;
        }
        if self.state == State::OperationEnabled {
            self.expected[r] = true;
        }
        self.pending[r] = Some(data.to_vec());
        true
    }

    /// The first synchronous RPDO (0 or 1) this drive had in operation
    /// enabled and has not had since the last SYNC, if any.
    pub fn missing_rpdo(&self) -> Option<usize> {
        if self.state != State::OperationEnabled || self.nmt != NmtState::Operational {
            return None;
        }
        (0..2).find(|&r| {
            let cob = self.od.get(0x1400 + r as u16, 1);
            self.expected[r]
                && self.pending[r].is_none()
                && cob & 0x8000_0000 == 0
                && self.rpdo_is_sync(r)
        })
    }

    /// RPDO `r`'s bytes into the mapped objects; too short: the PDO is
    /// not used, EMCY 8210h (PDO length error).
    fn apply_rpdo(&mut self, r: usize, data: &[u8]) {
        let map = self.mapping(0x1600 + r as u16);
        let len: usize = map.iter().map(|m| m.2).sum();
        if data.len() < len {
            self.outbox
                .push(co::emcy(self.node(), 0x8210, 0x11, [0; 5]));
            return;
        }
        let mut pos = 0;
        for (index, sub, n) in map {
            let mut b = [0u8; 4];
            b[..n].copy_from_slice(&data[pos..pos + n]);
            let v = match n {
                1 => i64::from(b[0] as i8),
                2 => i64::from(i16::from_le_bytes([b[0], b[1]])),
                _ => i64::from(i32::from_le_bytes(b)),
            };
            // Unsigned objects of 16 bits (the controlword) keep their bits.
            let v = if index == 0x6040 { v & 0xFFFF } else { v };
            self.od.set(index, sub, v);
            pos += n;
        }
    }

    /// The mapping of PDO mapping object `index`: (index, sub, bytes) each.
    fn mapping(&self, index: u16) -> Vec<(u16, u8, usize)> {
        let n = self.od.get(index, 0).clamp(0, 8) as u8;
        (1..=n)
            .map(|s| {
                let m = self.od.get(index, s);
                ((m >> 16) as u16, (m >> 8) as u8, ((m & 0xFF) / 8) as usize)
            })
            .collect()
    }

    /// A SYNC `cycle_s` [s] after the last: the RPDOs received take
    /// effect, then the TPDOs due carry the actual values (sampled at the
    /// tick's start) into `out`. In CSP the target's rate since the last
    /// SYNC, times 2002h, is the velocity fed forward, and the position
    /// demand moves on at it until the next (the drive's interpolation).
    pub fn sync(&mut self, cycle_s: f64, out: &mut Vec<CanFrame>) {
        if self.nmt != NmtState::Operational {
            return;
        }
        let prev = self.od.at(CONTROLWORD) as u16;
        for r in 0..2 {
            if let Some(data) = self.pending[r].take() {
                self.apply_rpdo(r, &data);
            }
        }
        self.latch();
        self.control(prev);
        if self.state != State::OperationEnabled {
            self.expected = [false; 2];
        }
        let p = self.latched.p;
        self.v_ff = match (self.latched.mode, self.prev_target) {
            (Some(Mode::Csp), Some(q)) if cycle_s > 0.0 => (p - q) / cycle_s * self.latched.ff,
            _ => 0.0,
        };
        self.prev_target = Some(p);
        self.since_sync_s = 0.0;
        self.syncs = self.syncs.wrapping_add(1);
        for t in 0..2u16 {
            let cob = self.od.get(0x1800 + t, 1);
            let kind = self.od.get(0x1800 + t, 2);
            let due = match kind {
                1..=240 => self.syncs.is_multiple_of(kind as u32),
                // Acyclic and event-driven types: at every SYNC here.
                _ => true,
            };
            if cob & 0x8000_0000 != 0 || !due {
                continue;
            }
            let mut data = Vec::with_capacity(8);
            for (index, sub, n) in self.mapping(0x1A00 + t) {
                let v = self.od.get(index, sub) as u32;
                data.extend_from_slice(&v.to_le_bytes()[..n]);
            }
            if let Ok(f) = CanFrame::new((cob & 0x7FF) as u16, &data[..data.len().min(8)]) {
                out.push(f);
            }
        }
    }

    /// The actual values at a tick's start, from the joint's encoder angle
    /// and rate: 6064h, 606Ch, 6077h.
    pub fn sample(&mut self, angle: f64, rate: f64) {
        let c = self.counts_per_rad();
        let n = self.nm_per_permille();
        self.od.set_at(POSITION, (angle * c).round() as i64);
        self.od.set_at(VELOCITY, (rate * c).round() as i64);
        let t = if n > 0.0 { (self.tau / n).round() } else { 0.0 };
        self.od.set_at(TORQUE, t.clamp(-32768.0, 32767.0) as i64);
    }

    /// `dt` [s] of the master's silence or word, its heartbeat producer:
    /// the heartbeat frame when due; a consumer timeout faults the drive.
    pub fn tick(&mut self, dt: f64, heard_master: bool, out: &mut Vec<CanFrame>) {
        let consumer = self.od.get(0x1016, 1);
        let limit_s = (consumer & 0xFFFF) as f64 * 1e-3;
        self.silent_s = if heard_master {
            0.0
        } else {
            self.silent_s + dt
        };
        if limit_s > 0.0 && self.silent_s > limit_s && self.nmt != NmtState::Stopped {
            self.raise(Fault::Heartbeat);
        }
        let period_s = self.od.get(0x1017, 0) as f64 * 1e-3;
        self.since_heartbeat_s += dt;
        if period_s > 0.0 && self.since_heartbeat_s + 1e-9 >= period_s {
            self.since_heartbeat_s = 0.0;
            out.push(co::heartbeat(self.node(), self.nmt));
        }
        out.append(&mut self.outbox);
    }

    /// The node-ID whose heartbeat the drive consumes (1016h/1), if any.
    pub fn consumes(&self) -> Option<u8> {
        let c = self.od.get(0x1016, 1);
        let node = ((c >> 16) & 0x7F) as u8;
        (c & 0xFFFF != 0 && node != 0).then_some(node)
    }

    /// The torque for the next plant step `dt` [s] from the joint's angle
    /// and rate now: the mode's loop in operation enabled (CSP: position,
    /// then velocity loop; CSV: velocity loop; CST: the target), a brake
    /// in quick stop, none otherwise; clamped to 6072h.
    pub fn torque(&mut self, angle: f64, rate: f64, dt: f64) -> f64 {
        let l = self.latched;
        let vel_loop = |d: &mut Self, v_demand: f64| {
            let e = v_demand - rate;
            d.integral += e * dt;
            l.kp_vel * e + l.ki_vel * d.integral
        };
        let u = match (self.state, l.mode) {
            (State::OperationEnabled, Some(Mode::Cst)) => l.t + l.t_off,
            (State::OperationEnabled, Some(Mode::Csv)) => vel_loop(self, l.v + l.v_off) + l.t_off,
            (State::OperationEnabled, Some(Mode::Csp)) => {
                let demand = l.p + self.v_ff * self.since_sync_s;
                let e = demand - angle;
                self.over_window_s = if e.abs() > l.window {
                    self.over_window_s + dt
                } else {
                    0.0
                };
                if l.window_s > 0.0 && self.over_window_s > l.window_s {
                    self.raise(Fault::FollowingError);
                    0.0
                } else {
                    let v_ff = self.v_ff;
                    vel_loop(self, l.kp_pos * e + v_ff + l.v_off) + l.t_off
                }
            }
            (State::QuickStopActive, _) => {
                // Option code 1-2: brake to rest, then switch on disabled.
                if rate.abs() < 1e-3 {
                    self.state = State::SwitchOnDisabled;
                    self.show();
                    0.0
                } else {
                    -l.kp_vel * rate
                }
            }
            _ => 0.0,
        };
        let tau = u.clamp(-l.t_max, l.t_max);
        if self.state == State::OperationEnabled && u.abs() > l.t_max {
            self.at_limit_s += dt;
            if l.limit_s > 0.0 && self.at_limit_s > l.limit_s {
                self.raise(Fault::TorqueLimit);
            }
        } else {
            self.at_limit_s = 0.0;
        }
        self.since_sync_s += dt;
        self.tau = if self.state.powered() { tau } else { 0.0 };
        self.tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An expedited SDO write of `v` (`n` bytes) to `index`/`sub`.
    fn write(d: &mut Drive, index: u16, sub: u8, v: i64, n: usize) -> CanFrame {
        let i = index.to_le_bytes();
        let b = (v as u32).to_le_bytes();
        let cs = 0x23 | (((4 - n) as u8) << 2);
        d.sdo(&[cs, i[0], i[1], sub, b[0], b[1], b[2], b[3]])
            .unwrap()
    }

    fn enable(d: &mut Drive, mode: i64) {
        write(d, 0x6060, 0, mode, 1);
        for cw in [0x06, 0x07, 0x0F] {
            write(d, 0x6040, 0, cw, 2);
        }
        assert_eq!(d.state, State::OperationEnabled);
        assert_eq!(d.od.get(0x6041, 0) & 0x6F, 0x27);
    }

    #[test]
    fn boots_pre_operational_and_switch_on_disabled() {
        let d = Drive::new(7);
        assert_eq!(d.outbox[0].raw_id(), 0x707);
        assert_eq!(d.outbox[0].payload(), &[0]);
        assert_eq!(d.od.get(0x6041, 0) & 0x4F, 0x40);
    }

    #[test]
    fn a_command_the_state_has_no_transition_for_is_ignored() {
        let mut d = Drive::new(1);
        // Enable operation straight from switch on disabled: acknowledged
        // (the controlword is written), the state stays.
        let a = write(&mut d, 0x6040, 0, 0x0F, 2);
        assert_eq!(a.payload()[0], 0x60);
        assert_eq!(d.state, State::SwitchOnDisabled);
        assert_eq!(d.od.get(0x6041, 0) & 0x4F, 0x40);
        // A fault reset out of fault changes nothing either.
        write(&mut d, 0x6040, 0, 0x80, 2);
        assert_eq!(d.state, State::SwitchOnDisabled);
    }

    #[test]
    fn cst_applies_the_target_torque_and_its_limit() {
        let mut d = Drive::new(1);
        enable(&mut d, 10);
        // 250 per mille of 100 N m.
        write(&mut d, 0x6071, 0, 250, 2);
        assert!((d.torque(0.0, 0.0, 5e-5) - 25.0).abs() < 1e-12);
        write(&mut d, 0x6072, 0, 100, 2);
        assert!((d.torque(0.0, 0.0, 5e-5) - 10.0).abs() < 1e-12);
        // Disable operation: no torque.
        write(&mut d, 0x6040, 0, 0x07, 2);
        assert_eq!(d.torque(0.0, 0.0, 5e-5), 0.0);
    }

    #[test]
    fn csp_is_a_position_then_velocity_loop_and_faults_on_following_error() {
        let mut d = Drive::new(1);
        enable(&mut d, 8);
        // 0.01 rad ahead: 40/s x 0.01 rad = 0.4 rad/s demanded, x 60 N m s/rad = 24 N m.
        let counts = (0.01 * 65536.0 / std::f64::consts::TAU) as i64;
        write(&mut d, 0x607A, 0, counts, 4);
        let tau = d.torque(0.0, 0.0, 5e-5);
        let want = 40.0 * counts as f64 / (65536.0 / std::f64::consts::TAU) * 60.0;
        assert!((tau - want).abs() < 1e-9, "{tau} {want}");
        // 0.2 rad behind for longer than 100 ms: following error, EMCY 8611h.
        d.outbox.clear();
        for _ in 0..2100 {
            d.torque(-0.2, 0.0, 5e-5);
        }
        assert_eq!(d.state, State::Fault);
        assert_eq!(d.fault, Some(Fault::FollowingError));
        assert_eq!(d.outbox[0].raw_id(), 0x081);
        assert_eq!(&d.outbox[0].payload()[..3], &[0x11, 0x86, 0x21]);
        assert_eq!(d.torque(0.0, 0.0, 5e-5), 0.0);
        // A fault reset (bit 7 rising) clears it.
        write(&mut d, 0x6040, 0, 0x80, 2);
        assert_eq!(d.state, State::SwitchOnDisabled);
        assert_eq!(d.od.get(0x1001, 0), 0);
    }

    #[test]
    fn pdos_take_effect_at_sync_and_answer_with_the_actual_values() {
        let mut d = Drive::new(2);
        write(&mut d, 0x6060, 0, 10, 1);
        d.nmt(NmtCommand::Start);
        // RPDO1: controlword 0x06 then target torque 100 per mille.
        let r = d.rpdo_of(0x202).unwrap();
        for cw in [0x06u16, 0x07, 0x0F] {
            let mut data = cw.to_le_bytes().to_vec();
            data.extend(100i16.to_le_bytes());
            assert!(d.rpdo(r, &data));
            assert_eq!(d.torque(0.0, 0.0, 5e-5), 0.0, "not before the SYNC");
            d.sample(0.5, -1.0);
            let mut out = Vec::new();
            d.sync(0.004, &mut out);
            // TPDO1: statusword and position.
            assert_eq!(out.len(), 1);
            assert_eq!(out[0].raw_id(), 0x182);
            let p = i32::from_le_bytes(out[0].payload()[2..6].try_into().unwrap());
            assert_eq!(
                i64::from(p),
                (0.5 * 65536.0 / std::f64::consts::TAU).round() as i64
            );
        }
        assert_eq!(d.state, State::OperationEnabled);
        assert!((d.torque(0.0, 0.0, 5e-5) - 10.0).abs() < 1e-12);
        // RPDO2 is disabled by default.
        assert_eq!(d.rpdo_of(0x302), None);
    }

    #[test]
    fn an_event_driven_rpdo_acts_at_once_a_synchronous_one_is_then_expected() {
        let mut d = Drive::new(4);
        write(&mut d, 0x6060, 0, 10, 1);
        d.nmt(NmtCommand::Start);
        let r = d.rpdo_of(0x204).unwrap();
        // Transmission type 255: the controlword takes effect on arrival.
        write(&mut d, 0x1400, 2, 255, 1);
        for cw in [0x06u16, 0x07, 0x0F] {
            let mut data = cw.to_le_bytes().to_vec();
            data.extend(50i16.to_le_bytes());
            assert!(d.rpdo(r, &data));
        }
        assert_eq!(d.state, State::OperationEnabled);
        assert!((d.torque(0.0, 0.0, 5e-5) - 5.0).abs() < 1e-12);
        assert_eq!(
            d.missing_rpdo(),
            None,
            "an event-driven RPDO is never waited for"
        );
        // Synchronous again: once had in operation enabled, every SYNC expects it.
        write(&mut d, 0x1400, 2, 1, 1);
        assert!(d.rpdo(r, &[0x0F, 0, 100, 0]));
        assert_eq!(d.missing_rpdo(), None);
        let mut out = Vec::new();
        d.sync(0.004, &mut out);
        assert_eq!(d.missing_rpdo(), Some(0));
        // A fault between SYNCs: nothing is waited for.
        let mut f = d.clone();
        f.raise(Fault::FollowingError);
        assert_eq!(f.missing_rpdo(), None);
        assert!(d.rpdo(r, &[0x0F, 0, 100, 0]));
        assert_eq!(d.missing_rpdo(), None);
        // Leaving operation enabled, nothing is expected any more.
        assert!(d.rpdo(r, &[0x07, 0, 0, 0]));
        d.sync(0.004, &mut out);
        assert_eq!(d.state, State::SwitchedOn);
        assert_eq!(d.missing_rpdo(), None);
    }

    #[test]
    fn quick_stop_brakes_to_switch_on_disabled_and_enable_operation_does_not_undo_it() {
        let mut d = Drive::new(5);
        enable(&mut d, 9);
        write(&mut d, 0x6040, 0, 0x0B, 2);
        assert_eq!(d.state, State::QuickStopActive);
        // Enable operation again while it brakes: no transition 16.
        write(&mut d, 0x6040, 0, 0x0F, 2);
        assert_eq!(d.state, State::QuickStopActive);
        assert!(d.torque(0.0, 1.0, 5e-5) < 0.0, "it brakes");
        d.torque(0.0, 0.0, 5e-5);
        assert_eq!(d.state, State::SwitchOnDisabled);
    }

    #[test]
    fn the_heartbeat_consumer_faults_the_drive() {
        let mut d = Drive::new(3);
        enable(&mut d, 10);
        // Master node 0x7F every 100 ms.
        write(&mut d, 0x1016, 1, (0x7F << 16) | 100, 4);
        assert_eq!(d.consumes(), Some(0x7F));
        let mut out = Vec::new();
        for _ in 0..20 {
            d.tick(0.005, true, &mut out);
        }
        assert_eq!(d.state, State::OperationEnabled);
        for _ in 0..21 {
            d.tick(0.005, false, &mut out);
        }
        assert_eq!(d.fault, Some(Fault::Heartbeat));
        assert!(out
            .iter()
            .any(|f| f.raw_id() == 0x083 && f.payload()[..2] == [0x30, 0x81]));
    }
}
