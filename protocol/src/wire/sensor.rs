//! Sensor (id 0x180 + n, plant -> leg n, every tick, 8 bytes).
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-15 | THETA1 | i16 | 1e-4 | +-3.2767 | rad |
//! | 16-31 | THETA2 | i16 | 1e-4 | +-3.2767 | rad |
//! | 32-45 | FX | i14 | 1 | +-8191 | N |
//! | 46-59 | FY | i14 | 1 | +-8191 | N |
//! | 60-63 | SEQ4 | u4 | 1 | 0..=15 | tick mod 16 |
//!
//! theta_1 (hip, from the downward vertical) and theta_2 (knee, relative to link 1)
//! as in MODEL.md section 2; (FX, FY) the ground force on the foot, world frame.
//! The most negative raw value of each signed field (-32768, -8192) means "not
//! available / out of range".

use crate::error::{Error, Field};
use crate::signal::{Kind, RangePolicy, Scale, Signal};
use crate::wire::Packet;

/// Data length.
pub const LEN: u8 = 8;

const fn angle(name: &'static str, field: Field, start: u8, c: &'static str) -> Signal {
    Signal {
        name,
        field,
        start,
        bits: 16,
        kind: Kind::SignedNa,
        scale: Scale::new(1, -4),
        unit: "rad",
        comment: c,
    }
}

const fn force(name: &'static str, field: Field, start: u8, c: &'static str) -> Signal {
    Signal {
        name,
        field,
        start,
        bits: 14,
        kind: Kind::SignedNa,
        scale: Scale::new(1, 0),
        unit: "N",
        comment: c,
    }
}

/// Hip angle theta_1.
pub const THETA1: Signal = angle(
    "THETA1",
    Field::Theta1,
    0,
    "hip angle theta_1 from the downward vertical",
);
/// Knee angle theta_2.
pub const THETA2: Signal = angle(
    "THETA2",
    Field::Theta2,
    16,
    "knee angle theta_2 relative to link 1",
);
/// Foot force, x.
pub const FX: Signal = force(
    "FX",
    Field::Fx,
    32,
    "ground force on the foot, x (forward), world frame",
);
/// Foot force, y.
pub const FY: Signal = force(
    "FY",
    Field::Fy,
    46,
    "ground force on the foot, y (up), world frame",
);
/// Tick mod 16.
pub const SEQ4: Signal = Signal {
    name: "SEQ4",
    field: Field::Seq4,
    start: 60,
    bits: 4,
    kind: Kind::Unsigned,
    scale: Scale::ONE,
    unit: "tick",
    comment: "tick k mod 16 of the sample",
};

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 5] = [THETA1, THETA2, FX, FY, SEQ4];

/// The Sensor message (`None` = not available).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorRepr {
    /// Link angles theta_1, theta_2 (rad).
    pub theta: [Option<f32>; 2],
    /// Ground force on the foot (f_x, f_y) (N).
    pub force: [Option<f32>; 2],
    /// Tick mod 16.
    pub seq: u8,
}

impl SensorRepr {
    /// Parses the data bytes.
    #[inline]
    pub fn parse(data: &[u8]) -> Result<SensorRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(SensorRepr {
            theta: [THETA1.decode(p.get(&THETA1)), THETA2.decode(p.get(&THETA2))],
            force: [FX.decode(p.get(&FX)), FY.decode(p.get(&FY))],
            seq: p.get(&SEQ4) as u8,
        })
    }

    /// Writes the data bytes; out-of-range values follow `policy`.
    #[inline]
    pub fn emit(&self, buf: &mut [u8], policy: RangePolicy) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        let raw = [
            THETA1.encode(self.theta[0], policy)?,
            THETA2.encode(self.theta[1], policy)?,
            FX.encode(self.force[0], policy)?,
            FY.encode(self.force[1], policy)?,
        ];
        p.set_int(&SEQ4, i64::from(self.seq))?;
        for (s, r) in [THETA1, THETA2, FX, FY].iter().zip(raw) {
            p.set(s, r);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let r = SensorRepr {
            theta: [Some(1.0), Some(-0.0001)],
            force: [Some(-1.0), None],
            seq: 0xA,
        };
        let mut b = [0u8; 8];
        r.emit(&mut b, RangePolicy::Refuse).unwrap();
        // 10000 = 0x2710; -1 = 0xFFFF; fx = -1 (14 bits), fy = -8192 = 0x2000 (14 bits).
        let fx = 0x3FFFu64;
        let fy = 0x2000u64;
        let word = 0x2710u64 | 0xFFFF << 16 | fx << 32 | fy << 46 | 0xA << 60;
        assert_eq!(b, word.to_le_bytes());
        assert_eq!(SensorRepr::parse(&b), Ok(r));
    }

    #[test]
    fn refuses_out_of_range_naming_the_field() {
        let mut r = SensorRepr {
            theta: [Some(0.0); 2],
            force: [Some(0.0); 2],
            seq: 0,
        };
        let mut b = [0u8; 8];
        r.force[1] = Some(8192.0);
        assert_eq!(
            r.emit(&mut b, RangePolicy::Refuse),
            Err(Error::OutOfRange(Field::Fy))
        );
        r.emit(&mut b, RangePolicy::Flag).unwrap();
        assert_eq!(SensorRepr::parse(&b).unwrap().force[1], None);
        r.force[1] = Some(0.0);
        r.seq = 16;
        assert_eq!(
            r.emit(&mut b, RangePolicy::Flag),
            Err(Error::OutOfRange(Field::Seq4))
        );
    }
}
