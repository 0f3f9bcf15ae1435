//! Command (id 0x100 + n, leg n -> plant, every tick, 6 bytes).
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-15 | TAU1 | i16 | 0.02 | +-655.34 | N m |
//! | 16-31 | TAU2 | i16 | 0.02 | +-655.34 | N m |
//! | 32-39 | SEQ8 | u8 | 1 | 0..=255 | tick mod 256 |
//! | 40-41 | STATE | u2 | | [`NodeState`] | |
//! | 42-45 | FAULT | u4 | | [`FaultCode`] | |
//! | 46, 47 | SAT1, SAT2 | bit | | 0/1 | |
//!
//! tau_C of the hip and knee (after the controller's clamp to +-torque_max,
//! eq. 7), for the tick `SEQ8` names. -32768 means "not available" (the plant
//! applies its missing-command policy).

use crate::error::{Error, Field};
use crate::signal::{Kind, RangePolicy, Scale, Signal};
use crate::wire::state::{status_signals, StatusByte};
use crate::wire::Packet;

#[allow(unused_imports)]
use crate::wire::state::{FaultCode, NodeState};

/// Data length.
pub const LEN: u8 = 6;

const fn torque(name: &'static str, field: Field, start: u8, c: &'static str) -> Signal {
    Signal {
        name,
        field,
        start,
        bits: 16,
        kind: Kind::SignedNa,
        scale: Scale::new(2, -2),
        unit: "N.m",
        comment: c,
    }
}

/// Hip torque command.
pub const TAU1: Signal = torque(
    "TAU1",
    Field::Tau1,
    0,
    "hip torque command tau_C1 (eq. 7 clamp applied)",
);
/// Knee torque command.
pub const TAU2: Signal = torque(
    "TAU2",
    Field::Tau2,
    16,
    "knee torque command tau_C2 (eq. 7 clamp applied)",
);
/// Tick mod 256.
pub const SEQ8: Signal = Signal {
    name: "SEQ8",
    field: Field::Seq8,
    start: 32,
    bits: 8,
    kind: Kind::Unsigned,
    scale: Scale::ONE,
    unit: "tick",
    comment: "tick k mod 256 this command is for",
};
/// The status byte (bits 40-47).
pub const STATUS: [Signal; 4] = status_signals(40);

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 7] = [TAU1, TAU2, SEQ8, STATUS[0], STATUS[1], STATUS[2], STATUS[3]];

/// The Command message (`None` = not available).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandRepr {
    /// Joint torque commands tau_1, tau_2 (N m).
    pub tau: [Option<f32>; 2],
    /// Tick mod 256.
    pub seq: u8,
    /// State, fault and saturation flags.
    pub status: StatusByte,
}

impl CommandRepr {
    /// Parses the data bytes.
    #[inline]
    pub fn parse(data: &[u8]) -> Result<CommandRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(CommandRepr {
            tau: [TAU1.decode(p.get(&TAU1)), TAU2.decode(p.get(&TAU2))],
            seq: p.get(&SEQ8) as u8,
            status: StatusByte::parse(&p, &STATUS)?,
        })
    }

    /// Writes the data bytes; out-of-range torques follow `policy`.
    #[inline]
    pub fn emit(&self, buf: &mut [u8], policy: RangePolicy) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        let t1 = TAU1.encode(self.tau[0], policy)?;
        let t2 = TAU2.encode(self.tau[1], policy)?;
        p.set(&TAU1, t1);
        p.set(&TAU2, t2);
        p.set(&SEQ8, i64::from(self.seq));
        self.status.emit(&mut p, &STATUS);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let r = CommandRepr {
            tau: [Some(400.0), Some(-0.02)],
            seq: 200,
            status: StatusByte {
                state: NodeState::Running,
                fault: FaultCode::None,
                saturated: [true, false],
            },
        };
        let mut b = [0u8; 6];
        r.emit(&mut b, RangePolicy::Refuse).unwrap();
        assert_eq!(b, [0x20, 0x4E, 0xFF, 0xFF, 200, 0b0100_0010]);
        assert_eq!(CommandRepr::parse(&b), Ok(r));
    }

    #[test]
    fn refuses_out_of_range_and_bad_codes() {
        let mut r = CommandRepr {
            tau: [Some(655.36), Some(0.0)],
            seq: 0,
            status: StatusByte::default(),
        };
        let mut b = [0u8; 6];
        assert_eq!(
            r.emit(&mut b, RangePolicy::Refuse),
            Err(Error::OutOfRange(Field::Tau1))
        );
        r.tau = [Some(0.0), Some(f32::INFINITY)];
        assert_eq!(
            r.emit(&mut b, RangePolicy::Refuse),
            Err(Error::OutOfRange(Field::Tau2))
        );
        b[5] = 0b0010_0000; // fault code 8
        assert_eq!(CommandRepr::parse(&b), Err(Error::BadCode(Field::Fault)));
    }
}
