//! Sync (id 0x080, plant -> all, every tick, 1 byte): starts tick k.
//!
//! | bits | signal | raw | scale | range | unit |
//! |---|---|---|---|---|---|
//! | 0-7 | COUNTER | u8 | 1 | 1..=240 | |
//!
//! This is CiA 301's SYNC with a counter: `COUNTER = k mod 240 + 1`
//! ([`crate::seq::sync_counter`]), 1..=240 as CiA 301 allows (its
//! "synchronous counter overflow value" is at most 240), so a CANopen
//! device on the bus that consumes SYNC sees a valid one. Receivers extend
//! the counter to the full tick with [`crate::seq::extend_sync`] from the
//! tick they last knew (a node that joins late learns the full tick from
//! the plant's [`crate::wire::clock`] frame). A counter of 0 or above 240
//! is refused.

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::Packet;

/// Data length.
pub const LEN: u8 = 1;

/// The SYNC counter: tick k mod 240, plus one.
pub const COUNTER: Signal = Signal {
    name: "COUNTER",
    field: Field::SyncCounter,
    start: 0,
    bits: 8,
    kind: Kind::Unsigned,
    scale: Scale::ONE,
    unit: "",
    comment: "CiA 301 SYNC counter: control tick k mod 240, plus 1 (k at t = k / 2000 s)",
};

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 1] = [COUNTER];

/// The Sync message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SyncRepr {
    /// The SYNC counter, 1..=[`crate::seq::SYNC_COUNTER_MAX`].
    pub counter: u8,
}

impl SyncRepr {
    /// The Sync of tick `tick`.
    pub const fn for_tick(tick: u32) -> SyncRepr {
        SyncRepr {
            counter: crate::seq::sync_counter(tick),
        }
    }

    /// Parses the data bytes (a counter outside 1..=240 is refused).
    #[inline]
    pub fn parse(data: &[u8]) -> Result<SyncRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        let counter = p.get(&COUNTER) as u8;
        if !(1..=crate::seq::SYNC_COUNTER_MAX).contains(&counter) {
            return Err(Error::OutOfRange(Field::SyncCounter));
        }
        Ok(SyncRepr { counter })
    }

    /// Writes the data bytes (`buf` is `LEN` bytes).
    #[inline]
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        if !(1..=crate::seq::SYNC_COUNTER_MAX).contains(&self.counter) {
            return Err(Error::OutOfRange(Field::SyncCounter));
        }
        let mut p = Packet::new_checked(buf, LEN)?;
        p.set(&COUNTER, i64::from(self.counter));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let mut b = [0u8; 1];
        SyncRepr::for_tick(0).emit(&mut b).unwrap();
        assert_eq!(b, [1]);
        SyncRepr::for_tick(239).emit(&mut b).unwrap();
        assert_eq!(b, [240]);
        SyncRepr::for_tick(240 * 7 + 5).emit(&mut b).unwrap();
        assert_eq!(b, [6]);
        assert_eq!(SyncRepr::parse(&b), Ok(SyncRepr { counter: 6 }));
        for bad in [0u8, 241, 255] {
            assert_eq!(
                SyncRepr::parse(&[bad]),
                Err(Error::OutOfRange(Field::SyncCounter))
            );
        }
        assert!(matches!(
            SyncRepr::parse(&[1, 0]),
            Err(Error::BadLength { .. })
        ));
    }
}
