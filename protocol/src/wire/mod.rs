//! Zero-copy views over the data bytes and the typed value of each message.
//!
//! One module per message: its [`Signal`]s (layout, scale, range, unit), its
//! `*Repr` (typed values) with `parse` (bytes -> repr) and `emit` (repr -> bytes).

use crate::error::Error;
use crate::signal::Signal;

pub mod clock;
pub mod command;
pub mod config;
pub mod heartbeat;
pub mod sensor;
pub mod state;
pub mod status;
pub mod sync;

/// A read/write view over the data bytes of one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Packet<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> Packet<T> {
    /// Wraps `buffer` without checking its length (reads past the end give zero bits).
    pub const fn new_unchecked(buffer: T) -> Packet<T> {
        Packet { buffer }
    }

    /// Wraps `buffer`, which must be exactly `len` bytes long.
    #[inline]
    pub fn new_checked(buffer: T, len: u8) -> Result<Packet<T>, Error> {
        let actual = buffer.as_ref().len();
        if actual != usize::from(len) {
            return Err(Error::BadLength {
                expected: len,
                actual: actual.min(255) as u8,
            });
        }
        Ok(Packet { buffer })
    }

    /// The raw value of `signal`.
    #[inline]
    pub fn get(&self, signal: &Signal) -> i64 {
        signal.read(self.buffer.as_ref())
    }

    /// The wrapped buffer.
    pub fn into_inner(self) -> T {
        self.buffer
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Packet<T> {
    /// Writes the raw value of `signal`.
    #[inline]
    pub fn set(&mut self, signal: &Signal, raw: i64) {
        signal.write(self.buffer.as_mut(), raw)
    }

    /// Writes an integer, refusing values outside the signal's raw range.
    #[inline]
    pub fn set_int(&mut self, signal: &Signal, raw: i64) -> Result<(), Error> {
        if !(signal.raw_min()..=signal.raw_max()).contains(&raw) {
            return Err(Error::OutOfRange(signal.field));
        }
        self.set(signal, raw);
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::signal::Signal;

    /// Signals of one message must fit its length and never overlap.
    pub fn check_layout(signals: &[Signal], len: u8) {
        let mut used = 0u64;
        for s in signals {
            assert!(s.bits >= 1 && s.bits <= 32, "{}", s.name);
            assert!(
                u32::from(s.start) + u32::from(s.bits) <= u32::from(len) * 8,
                "{}",
                s.name
            );
            let mask = ((1u64 << s.bits) - 1) << s.start;
            assert_eq!(used & mask, 0, "{} overlaps", s.name);
            used |= mask;
        }
    }
}
