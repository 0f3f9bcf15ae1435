//! Sync (id 0x000, plant -> all, every tick, 2 bytes): starts tick k.
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-15 | TICK_LOW | u16 | 1 | 0..=65535 | tick |
//!
//! `TICK_LOW = k mod 65536`; receivers extend it with [`crate::seq::extend_tick`]
//! (the plant's Heartbeat carries the full 32-bit tick for nodes that join late).

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::Packet;

/// Data length.
pub const LEN: u8 = 2;

/// Low 16 bits of the tick counter.
pub const TICK_LOW: Signal = Signal {
    name: "TICK_LOW",
    field: Field::TickLow,
    start: 0,
    bits: 16,
    kind: Kind::Unsigned,
    scale: Scale::ONE,
    unit: "tick",
    comment: "control tick k mod 65536 (k at t = k / 2000 s)",
};

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 1] = [TICK_LOW];

/// The Sync message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SyncRepr {
    /// Tick counter mod 65536.
    pub tick_low: u16,
}

impl SyncRepr {
    /// The Sync of tick `tick`.
    pub const fn for_tick(tick: u32) -> SyncRepr {
        SyncRepr {
            tick_low: tick as u16,
        }
    }

    /// Parses the data bytes.
    #[inline]
    pub fn parse(data: &[u8]) -> Result<SyncRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(SyncRepr {
            tick_low: p.get(&TICK_LOW) as u16,
        })
    }

    /// Writes the data bytes (`buf` is `LEN` bytes).
    #[inline]
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        p.set(&TICK_LOW, i64::from(self.tick_low));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let mut b = [0u8; 2];
        SyncRepr::for_tick(0x0012_3456).emit(&mut b).unwrap();
        assert_eq!(b, [0x56, 0x34]);
        assert_eq!(SyncRepr::parse(&b), Ok(SyncRepr { tick_low: 0x3456 }));
        assert!(matches!(
            SyncRepr::parse(&b[..1]),
            Err(Error::BadLength { .. })
        ));
    }
}
