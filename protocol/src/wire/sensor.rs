//! Sensor (id 0x140 + n, plant -> leg n, every tick, 8 bytes).
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-14 | THETA1 | i15 | 1e-4 | +-1.6383 | rad |
//! | 15-29 | THETA2 | i15 | 1e-4 | +-1.6383 | rad |
//! | 30-44 | FX | i15 | 1 | +-16383 | N |
//! | 45-59 | FY | i15 | 1 | +-16383 | N |
//! | 60-63 | SEQ4 | u4 | 1 | 0..=15 | tick mod 16 |
//!
//! theta_1 (hip, from the downward vertical) and theta_2 (knee, relative to link 1)
//! as in MODEL.md section 2; (FX, FY) the ground force on the foot, world frame.
//! The most negative raw value of each signed field (-16384) means "not
//! available". The angles give up the bit the forces need: no joint angle
//! the plant produces comes near 1.6 rad, while landing forces pass 8 kN
//! (the ranges and the largest values seen: the crate docs, "Ranges").
//! Fields are little-endian (DBC `@1`) and need not start on a byte: THETA2,
//! FX and FY each span three bytes.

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
        bits: 15,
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
        bits: 15,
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
    15,
    "knee angle theta_2 relative to link 1",
);
/// Foot force, x.
pub const FX: Signal = force(
    "FX",
    Field::Fx,
    30,
    "ground force on the foot, x (forward), world frame",
);
/// Foot force, y.
pub const FY: Signal = force(
    "FY",
    Field::Fy,
    45,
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
        // The table above, and every one of the 64 bits used.
        let layout: [(u8, u8); 5] = SIGNALS.map(|s| (s.start, s.bits));
        assert_eq!(layout, [(0, 15), (15, 15), (30, 15), (45, 15), (60, 4)]);
        let r = SensorRepr {
            theta: [Some(1.0), Some(-0.0001)],
            force: [Some(-1.0), None],
            seq: 0xA,
        };
        let mut b = [0u8; 8];
        r.emit(&mut b, RangePolicy::Refuse).unwrap();
        // theta1 = 10000 = 0x2710; theta2 = -1 and fx = -1 (15 bits: 0x7FFF);
        // fy = -16384 = 0x4000 (15 bits, "not available").
        let word = 0x2710u64 | 0x7FFF << 15 | 0x7FFF << 30 | 0x4000 << 45 | 0xA << 60;
        assert_eq!(b, word.to_le_bytes());
        assert_eq!(SensorRepr::parse(&b), Ok(r));
    }

    /// The sample with `value` in field `i` (0, 1: angles; 2, 3: forces), zero elsewhere.
    fn with(i: usize, value: f32) -> SensorRepr {
        let mut v = [Some(0.0f32); 4];
        v[i] = Some(value);
        SensorRepr {
            theta: [v[0], v[1]],
            force: [v[2], v[3]],
            seq: 15,
        }
    }

    fn field(r: &SensorRepr, i: usize) -> Option<f32> {
        [r.theta[0], r.theta[1], r.force[0], r.force[1]][i]
    }

    #[test]
    fn each_fields_ends_round_trip_and_one_step_beyond_saturates() {
        let ends = [1.6383f32, 1.6383, 16383.0, 16383.0];
        let steps = [1e-4f32, 1e-4, 1.0, 1.0];
        for (i, s) in [THETA1, THETA2, FX, FY].iter().enumerate() {
            assert_eq!(
                (s.min() as f32, s.max() as f32),
                (-ends[i], ends[i]),
                "{}",
                s.name
            );
            assert_eq!(
                (s.raw_min(), s.raw_max(), s.raw_na()),
                (-16383, 16383, Some(-16384))
            );
            let mut b = [0u8; 8];
            // The largest and the smallest value in range: raw +-16383, back exactly.
            for (v, raw) in [(ends[i], 16383), (-ends[i], -16383)] {
                with(i, v).emit(&mut b, RangePolicy::Refuse).unwrap();
                assert_eq!(s.read(&b), raw, "{}", s.name);
                let back = SensorRepr::parse(&b).unwrap();
                assert_eq!(back, with(i, v), "{} at {v}", s.name);
                assert_eq!(s.saturate(v), (v, false), "{} at {v} is in range", s.name);
            }
            // One step beyond either end: refused as it is; the plant's
            // saturation sends the field's end and says it clamped.
            for (v, end) in [
                (ends[i] + steps[i], ends[i]),
                (-ends[i] - steps[i], -ends[i]),
            ] {
                assert_eq!(
                    with(i, v).emit(&mut b, RangePolicy::Refuse),
                    Err(Error::OutOfRange(s.field)),
                    "{} at {v}",
                    s.name
                );
                let (sent, clamped) = s.saturate(v);
                assert_eq!((sent, clamped), (end, true), "{} at {v}", s.name);
                with(i, sent).emit(&mut b, RangePolicy::Refuse).unwrap();
                assert_eq!(field(&SensorRepr::parse(&b).unwrap(), i), Some(end));
                // Far beyond (the landing spikes of stiff soils) too.
                assert_eq!(
                    s.saturate(v * 100.0),
                    (end, true),
                    "{} at {}",
                    s.name,
                    v * 100.0
                );
            }
        }
    }

    #[test]
    fn refuses_out_of_range_naming_the_field() {
        let mut r = SensorRepr {
            theta: [Some(0.0); 2],
            force: [Some(0.0); 2],
            seq: 0,
        };
        let mut b = [0u8; 8];
        r.force[1] = Some(16384.0);
        assert_eq!(
            r.emit(&mut b, RangePolicy::Refuse),
            Err(Error::OutOfRange(Field::Fy))
        );
        r.emit(&mut b, RangePolicy::Flag).unwrap();
        assert_eq!(SensorRepr::parse(&b).unwrap().force[1], None);
        r.force[1] = Some(0.0);
        r.theta[0] = Some(1.6384);
        assert_eq!(
            r.emit(&mut b, RangePolicy::Refuse),
            Err(Error::OutOfRange(Field::Theta1))
        );
        r.theta[0] = Some(0.0);
        r.seq = 16;
        assert_eq!(
            r.emit(&mut b, RangePolicy::Flag),
            Err(Error::OutOfRange(Field::Seq4))
        );
    }
}
