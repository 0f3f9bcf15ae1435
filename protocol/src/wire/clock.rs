//! Clock (id 0x160, plant -> all, 4 bytes): the plant's full tick.
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-31 | TICK | u32 | 1 | 0..=2^32-1 | tick |
//!
//! `TICK` is the tick the plant opened last. The Sync counter
//! ([`crate::wire::sync`]) wraps every 240 ticks; a node that lost its tick
//! (a reset) learns the full tick here. The plant sends it before it
//! configures a leg again.

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::Packet;

/// Data length.
pub const LEN: u8 = 4;

/// The plant's tick.
pub const TICK: Signal = Signal {
    name: "TICK",
    field: Field::Tick,
    start: 0,
    bits: 32,
    kind: Kind::Unsigned,
    scale: Scale::ONE,
    unit: "tick",
    comment: "the tick k the plant opened last",
};

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 1] = [TICK];

/// The Clock message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ClockRepr {
    /// The tick the plant opened last.
    pub tick: u32,
}

impl ClockRepr {
    /// Parses the data bytes.
    #[inline]
    pub fn parse(data: &[u8]) -> Result<ClockRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(ClockRepr {
            tick: p.get(&TICK) as u32,
        })
    }

    /// Writes the data bytes.
    #[inline]
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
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
        let r = ClockRepr { tick: 70_000 };
        let mut b = [0u8; 4];
        r.emit(&mut b).unwrap();
        assert_eq!(b, [0x70, 0x11, 0x01, 0]);
        assert_eq!(ClockRepr::parse(&b), Ok(r));
        assert!(matches!(
            ClockRepr::parse(&b[..3]),
            Err(Error::BadLength { .. })
        ));
    }
}
