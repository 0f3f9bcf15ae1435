//! The MIT ("mini cheetah") actuator protocol, as the T-Motor/CubeMars AK
//! drives and the mini cheetah motor firmware speak it: a master sends each
//! actuator (its own CAN identifier) an 8-byte frame, the actuator answers
//! every one with a 6-byte frame of its state.
//!
//! | frame | bytes | layout (big-endian bit order) |
//! |---|---|---|
//! | enter motor mode | 8 | `FF FF FF FF FF FF FF FC` |
//! | exit motor mode | 8 | `FF FF FF FF FF FF FF FD` |
//! | set zero | 8 | `FF FF FF FF FF FF FF FE` |
//! | command | 8 | p_des u16, v_des u12, kp u12, kd u12, t_ff u12 |
//! | reply | 6 | id u8, p u16, v u12, t u12 |
//!
//! A value goes on the wire as an unsigned integer over its range: `x` in
//! `[min, max]` is `trunc((x - min) (2^bits - 1) / (max - min))` (the
//! firmware's `float_to_uint`), and back `raw (max - min) / (2^bits - 1) +
//! min`. Positions, speeds and torques have ranges `[-max, max]`, the gains
//! `[0, max]` ([`Ranges`]; each drive type has its own).

/// The tail byte of the special frames (`FF` x 7 before it).
const ENTER: u8 = 0xFC;
const EXIT: u8 = 0xFD;
const ZERO: u8 = 0xFE;

/// A drive type's ranges: positions `[-p_max, p_max]` [rad], speeds
/// `[-v_max, v_max]` [rad/s], torques `[-t_max, t_max]` [N m], gains
/// `[0, kp_max]` [N m/rad] and `[0, kd_max]` [N m s/rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ranges {
    /// P_MAX [rad].
    pub p_max: f32,
    /// V_MAX [rad/s].
    pub v_max: f32,
    /// T_MAX [N m].
    pub t_max: f32,
    /// KP_MAX [N m/rad].
    pub kp_max: f32,
    /// KD_MAX [N m s/rad].
    pub kd_max: f32,
}

impl Ranges {
    /// The AK80-6 (firmware V1.1) ranges of the MIT protocol's common clients.
    pub const AK80_6: Ranges = Ranges {
        p_max: 12.5,
        v_max: 22.5,
        t_max: 12.0,
        kp_max: 500.0,
        kd_max: 5.0,
    };
}

/// What a frame to an actuator asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Request {
    /// Enter motor mode: commands are obeyed from now on.
    Enter,
    /// Exit motor mode: no torque.
    Exit,
    /// The present position becomes zero.
    Zero,
    /// A set point.
    Command(Command),
}

/// A set point as sent (raw integers over [`Ranges`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Command {
    /// p_des (16 bits).
    pub p: u16,
    /// v_des (12 bits).
    pub v: u16,
    /// kp (12 bits).
    pub kp: u16,
    /// kd (12 bits).
    pub kd: u16,
    /// t_ff (12 bits).
    pub t: u16,
}

/// A set point in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SetPoint {
    /// Desired position p_des [rad].
    pub p: f32,
    /// Desired speed v_des [rad/s].
    pub v: f32,
    /// Position gain kp [N m/rad].
    pub kp: f32,
    /// Speed gain kd [N m s/rad].
    pub kd: f32,
    /// Feed-forward torque t_ff [N m].
    pub t: f32,
}

/// What is wrong with a frame to an actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MitError {
    /// Not 8 data bytes: the length it had.
    Length(usize),
}

/// `x` in `[min, max]` on `bits` bits (the firmware's `float_to_uint`; a
/// value beyond the range is clamped to it first, as the drives do).
pub fn to_uint(x: f32, min: f32, max: f32, bits: u32) -> u16 {
    let top = ((1u32 << bits) - 1) as f32;
    let x = if x.is_nan() { min } else { x.clamp(min, max) };
    ((x - min) * top / (max - min)) as u16
}

/// `raw` on `bits` bits back into `[min, max]` (the firmware's `uint_to_float`).
pub fn to_float(raw: u16, min: f32, max: f32, bits: u32) -> f32 {
    let top = ((1u32 << bits) - 1) as f32;
    f32::from(raw) * (max - min) / top + min
}

impl Command {
    /// The set point `s` on the wire of a drive with ranges `r`.
    pub fn from_set_point(s: &SetPoint, r: &Ranges) -> Self {
        Self {
            p: to_uint(s.p, -r.p_max, r.p_max, 16),
            v: to_uint(s.v, -r.v_max, r.v_max, 12),
            kp: to_uint(s.kp, 0.0, r.kp_max, 12),
            kd: to_uint(s.kd, 0.0, r.kd_max, 12),
            t: to_uint(s.t, -r.t_max, r.t_max, 12),
        }
    }

    /// The set point a drive with ranges `r` reads.
    pub fn set_point(&self, r: &Ranges) -> SetPoint {
        SetPoint {
            p: to_float(self.p, -r.p_max, r.p_max, 16),
            v: to_float(self.v, -r.v_max, r.v_max, 12),
            kp: to_float(self.kp, 0.0, r.kp_max, 12),
            kd: to_float(self.kd, 0.0, r.kd_max, 12),
            t: to_float(self.t, -r.t_max, r.t_max, 12),
        }
    }

    /// The 8 data bytes.
    pub fn bytes(&self) -> [u8; 8] {
        let (p, v, kp, kd, t) = (
            self.p,
            self.v & 0xFFF,
            self.kp & 0xFFF,
            self.kd & 0xFFF,
            self.t & 0xFFF,
        );
        [
            (p >> 8) as u8,
            p as u8,
            (v >> 4) as u8,
            (((v & 0xF) << 4) | (kp >> 8)) as u8,
            kp as u8,
            (kd >> 4) as u8,
            (((kd & 0xF) << 4) | (t >> 8)) as u8,
            t as u8,
        ]
    }
}

/// The request in a frame's data bytes.
pub fn parse(data: &[u8]) -> Result<Request, MitError> {
    let d: &[u8; 8] = data.try_into().map_err(|_| MitError::Length(data.len()))?;
    if d[..7] == [0xFF; 7] {
        match d[7] {
            ENTER => return Ok(Request::Enter),
            EXIT => return Ok(Request::Exit),
            ZERO => return Ok(Request::Zero),
            _ => {}
        }
    }
    let b = |i: usize| u16::from(d[i]);
    Ok(Request::Command(Command {
        p: (b(0) << 8) | b(1),
        v: (b(2) << 4) | (b(3) >> 4),
        kp: ((b(3) & 0xF) << 8) | b(4),
        kd: (b(5) << 4) | (b(6) >> 4),
        t: ((b(6) & 0xF) << 8) | b(7),
    }))
}

/// The special frame of `r` (enter, exit, zero); `None` for a command.
pub fn special(r: Request) -> Option<[u8; 8]> {
    let tail = match r {
        Request::Enter => ENTER,
        Request::Exit => EXIT,
        Request::Zero => ZERO,
        Request::Command(_) => return None,
    };
    let mut d = [0xFF; 8];
    d[7] = tail;
    Some(d)
}

/// An actuator's state as it replies: position [rad], speed [rad/s],
/// torque [N m].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Position p [rad].
    pub p: f32,
    /// Speed v [rad/s].
    pub v: f32,
    /// Torque t [N m].
    pub t: f32,
}

/// The 6-byte reply of actuator `id` in state `s` (ranges `r`).
pub fn reply(id: u8, s: &State, r: &Ranges) -> [u8; 6] {
    let p = to_uint(s.p, -r.p_max, r.p_max, 16);
    let v = to_uint(s.v, -r.v_max, r.v_max, 12);
    let t = to_uint(s.t, -r.t_max, r.t_max, 12);
    [
        id,
        (p >> 8) as u8,
        p as u8,
        (v >> 4) as u8,
        (((v & 0xF) << 4) | (t >> 8)) as u8,
        t as u8,
    ]
}

/// The state in a 6-byte reply: (id, state).
pub fn parse_reply(data: &[u8], r: &Ranges) -> Result<(u8, State), MitError> {
    let d: &[u8; 6] = data.try_into().map_err(|_| MitError::Length(data.len()))?;
    let b = |i: usize| u16::from(d[i]);
    let p = (b(1) << 8) | b(2);
    let v = (b(3) << 4) | (b(4) >> 4);
    let t = ((b(4) & 0xF) << 8) | b(5);
    Ok((
        d[0],
        State {
            p: to_float(p, -r.p_max, r.p_max, 16),
            v: to_float(v, -r.v_max, r.v_max, 12),
            t: to_float(t, -r.t_max, r.t_max, 12),
        },
    ))
}

/// Worst-case bits one actuator puts on its bus per master cycle: the
/// master's 8-byte command and the 6-byte reply, stuff bits and
/// interframe space included (`crate::budget::frame_bits_worst`).
pub const JOINT_BITS_PER_CYCLE: u32 =
    crate::budget::frame_bits_worst(8) + crate::budget::frame_bits_worst(6);

/// The worst-case load (fraction of `bitrate_bps`) of `joints` actuators
/// on one bus at a master cycle of `cycle_hz`.
pub fn load(joints: u32, cycle_hz: f64, bitrate_bps: u32) -> f64 {
    f64::from(joints * JOINT_BITS_PER_CYCLE) * cycle_hz / f64::from(bitrate_bps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_joint_costs_a_command_and_a_reply_each_cycle() {
        // 135 + 115 worst-case bits: twelve joints on one 1 Mbit/s bus reach
        // 75 % at 250 Hz, two joints (a leg) at 1.5 kHz.
        assert_eq!(JOINT_BITS_PER_CYCLE, 250);
        assert!((load(12, 250.0, 1_000_000) - 0.75).abs() < 1e-12);
        assert!((load(2, 1500.0, 1_000_000) - 0.75).abs() < 1e-12);
    }

    #[test]
    fn special_frames_and_commands_round_trip() {
        for r in [Request::Enter, Request::Exit, Request::Zero] {
            assert_eq!(parse(&special(r).unwrap()), Ok(r));
        }
        let c = Command {
            p: 0xABCD,
            v: 0x123,
            kp: 0x456,
            kd: 0x789,
            t: 0xABC,
        };
        assert_eq!(c.bytes(), [0xAB, 0xCD, 0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC]);
        assert_eq!(parse(&c.bytes()), Ok(Request::Command(c)));
        assert_eq!(parse(&[0; 6]), Err(MitError::Length(6)));
    }

    #[test]
    fn values_go_on_the_wire_over_their_range() {
        let r = Ranges::AK80_6;
        assert_eq!(to_uint(-12.5, -12.5, 12.5, 16), 0);
        assert_eq!(to_uint(12.5, -12.5, 12.5, 16), 65535);
        assert_eq!(to_uint(99.0, -12.5, 12.5, 16), 65535, "clamped");
        let s = SetPoint {
            p: 1.0,
            v: -2.0,
            kp: 50.0,
            kd: 1.0,
            t: 0.5,
        };
        let back = Command::from_set_point(&s, &r).set_point(&r);
        assert!((back.p - s.p).abs() <= 25.0 / 65535.0);
        assert!((back.v - s.v).abs() <= 45.0 / 4095.0);
        assert!((back.t - s.t).abs() <= 24.0 / 4095.0);
        let st = State {
            p: -0.3,
            v: 4.0,
            t: -1.5,
        };
        let (id, got) = parse_reply(&reply(7, &st, &r), &r).unwrap();
        assert_eq!(id, 7);
        assert!((got.p - st.p).abs() <= 25.0 / 65535.0 && (got.t - st.t).abs() <= 24.0 / 4095.0);
    }
}
