//! Heartbeat (id 0x380 + n, every node, [`HEARTBEAT_PERIOD_TICKS`], 6 bytes).
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-7 | STATE | u8 | | [`NodeState`] | |
//! | 8-15 | PROTO_VERSION | u8 | 1 | [`PROTOCOL_VERSION`] | |
//! | 16-47 | TICK | u32 | 1 | 0..=2^32-1 | tick |
//!
//! `TICK` is the sender's current tick: from the plant it lets a node that joined
//! late recover the high bits that Sync does not carry.

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::state::NodeState;
use crate::wire::Packet;

/// Data length.
pub const LEN: u8 = 6;

/// Protocol version carried by every heartbeat.
pub const PROTOCOL_VERSION: u8 = 1;

/// Heartbeat period in ticks (10 Hz at 2 kHz).
pub const HEARTBEAT_PERIOD_TICKS: u32 = 200;

const fn sig(
    name: &'static str,
    field: Field,
    start: u8,
    bits: u8,
    unit: &'static str,
    c: &'static str,
) -> Signal {
    Signal {
        name,
        field,
        start,
        bits,
        kind: Kind::Unsigned,
        scale: Scale::ONE,
        unit,
        comment: c,
    }
}

/// Node state.
pub const STATE: Signal = sig("STATE", Field::State, 0, 8, "", "node state (VAL_ table)");
/// Protocol version.
pub const VERSION: Signal = sig(
    "PROTO_VERSION",
    Field::Version,
    8,
    8,
    "",
    "protocol version",
);
/// Current tick of the sender.
pub const TICK: Signal = sig(
    "TICK",
    Field::Counter,
    16,
    32,
    "tick",
    "sender's current tick k",
);

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 3] = [STATE, VERSION, TICK];

/// The Heartbeat message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HeartbeatRepr {
    /// Node state.
    pub state: NodeState,
    /// Protocol version, reported as received (the receiver decides on a mismatch).
    pub version: u8,
    /// Current tick of the sender.
    pub tick: u32,
}

impl HeartbeatRepr {
    /// Parses the data bytes.
    #[inline]
    pub fn parse(data: &[u8]) -> Result<HeartbeatRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(HeartbeatRepr {
            state: NodeState::from_code(p.get(&STATE))?,
            version: p.get(&VERSION) as u8,
            tick: p.get(&TICK) as u32,
        })
    }

    /// Writes the data bytes.
    #[inline]
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        p.set(&STATE, self.state as i64);
        p.set(&VERSION, i64::from(self.version));
        p.set(&TICK, i64::from(self.tick));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let r = HeartbeatRepr {
            state: NodeState::Ready,
            version: PROTOCOL_VERSION,
            tick: 6000,
        };
        let mut b = [0u8; 6];
        r.emit(&mut b).unwrap();
        assert_eq!(b, [1, 1, 0x70, 0x17, 0, 0]);
        assert_eq!(HeartbeatRepr::parse(&b), Ok(r));
        b[0] = 9;
        assert_eq!(HeartbeatRepr::parse(&b), Err(Error::BadCode(Field::State)));
    }
}
