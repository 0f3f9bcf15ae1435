//! Status (id 0x080 + n, leg n -> plant, on change, 8 bytes).
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-1 | STATE | u2 | | [`NodeState`] | |
//! | 2-5 | FAULT | u4 | | [`FaultCode`] | |
//! | 6, 7 | SAT1, SAT2 | bit | | 0/1 | |
//! | 8-39 | EVENT_TICK | u32 | 1 | 0..=2^32-1 | tick |
//! | 40-47 | MISSED | u8 | 1 | 0..=255 (saturating) | frames |
//! | 48-55 | REJECTED | u8 | 1 | 0..=255 (saturating) | frames |
//! | 56-63 | FAULTS | u8 | 1 | 0..=255 (saturating) | faults |
//!
//! Sent when the state or fault code changes, at most once every
//! [`STATUS_MIN_INTERVAL_TICKS`] ticks (a later change waits for the interval).

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::state::{status_signals, StatusByte};
use crate::wire::Packet;

#[allow(unused_imports)]
use crate::wire::state::{FaultCode, NodeState};

/// Data length.
pub const LEN: u8 = 8;

/// Smallest spacing of two Status frames of one node, in ticks (100 Hz at 2 kHz).
pub const STATUS_MIN_INTERVAL_TICKS: u32 = 20;

const fn counter(
    name: &'static str,
    start: u8,
    bits: u8,
    unit: &'static str,
    c: &'static str,
) -> Signal {
    Signal {
        name,
        field: Field::Counter,
        start,
        bits,
        kind: Kind::Unsigned,
        scale: Scale::ONE,
        unit,
        comment: c,
    }
}

/// The status byte (bits 0-7).
pub const STATUS: [Signal; 4] = status_signals(0);
/// Tick of the change being reported.
pub const EVENT_TICK: Signal = counter(
    "EVENT_TICK",
    8,
    32,
    "tick",
    "tick k at which the state or fault changed",
);
/// Sensor frames missing at their deadline since start.
pub const MISSED: Signal = counter(
    "MISSED",
    40,
    8,
    "frames",
    "sensor frames missed (saturating)",
);
/// Frames rejected as stale, reordered or malformed since start.
pub const REJECTED: Signal = counter(
    "REJECTED",
    48,
    8,
    "frames",
    "frames rejected as stale/reordered/malformed (saturating)",
);
/// Faults entered since start.
pub const FAULTS: Signal = counter(
    "FAULTS",
    56,
    8,
    "faults",
    "faults entered since start (saturating)",
);

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 8] = [
    STATUS[0], STATUS[1], STATUS[2], STATUS[3], EVENT_TICK, MISSED, REJECTED, FAULTS,
];

/// The Status message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct StatusRepr {
    /// State, fault and saturation flags.
    pub status: StatusByte,
    /// Tick of the change.
    pub event_tick: u32,
    /// Sensor frames missed (saturating).
    pub missed: u8,
    /// Frames rejected (saturating).
    pub rejected: u8,
    /// Faults entered (saturating).
    pub faults: u8,
}

impl StatusRepr {
    /// Parses the data bytes.
    #[inline]
    pub fn parse(data: &[u8]) -> Result<StatusRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(StatusRepr {
            status: StatusByte::parse(&p, &STATUS)?,
            event_tick: p.get(&EVENT_TICK) as u32,
            missed: p.get(&MISSED) as u8,
            rejected: p.get(&REJECTED) as u8,
            faults: p.get(&FAULTS) as u8,
        })
    }

    /// Writes the data bytes.
    #[inline]
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        self.status.emit(&mut p, &STATUS);
        p.set(&EVENT_TICK, i64::from(self.event_tick));
        p.set(&MISSED, i64::from(self.missed));
        p.set(&REJECTED, i64::from(self.rejected));
        p.set(&FAULTS, i64::from(self.faults));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let r = StatusRepr {
            status: StatusByte {
                state: NodeState::Fault,
                fault: FaultCode::Watchdog,
                saturated: [false, false],
            },
            event_tick: 0xDEAD_BEEF,
            missed: 3,
            rejected: 255,
            faults: 1,
        };
        let mut b = [0u8; 8];
        r.emit(&mut b).unwrap();
        assert_eq!(b, [0b0000_0111, 0xEF, 0xBE, 0xAD, 0xDE, 3, 255, 1]);
        assert_eq!(StatusRepr::parse(&b), Ok(r));
    }
}
