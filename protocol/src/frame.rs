//! The CAN 2.0 data frame every transport carries: 2.0A (11-bit
//! identifier) for this project's protocol, 2.0B (29-bit) for a DBC's.

use embedded_can::{ExtendedId, Id, StandardId};
use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Largest 11-bit identifier.
pub const MAX_STANDARD_ID: u16 = 0x7FF;
/// Largest 29-bit identifier.
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;
/// The flag of an extended identifier in [`CanFrame::id_word`], as Linux's
/// `CAN_EFF_FLAG` and the DBC format write it.
pub const EXTENDED_FLAG: u32 = 0x8000_0000;
/// [`CanFrame::raw_id`] of an extended frame: above every standard
/// identifier, so a match on standard identifiers never takes it for one.
pub const NOT_STANDARD: u16 = u16::MAX;

/// A CAN 2.0 data frame: an 11-bit (standard) or 29-bit (extended)
/// identifier, 0..=8 data bytes.
///
/// Invariants (kept by every constructor and by deserialisation): the
/// identifier word is a standard identifier (`<= 0x7FF`) or
/// [`EXTENDED_FLAG`] with an extended one, `len <= 8`, bytes past `len`
/// are zero, so derived equality compares frames. The serde image is the
/// identifier word (a varint in postcard: a standard frame's bytes are
/// those of protocol version 5's 16-bit identifier), the length, the 8 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(try_from = "RawFrame")]
pub struct CanFrame {
    /// The identifier word ([`CanFrame::id_word`]).
    id: Word,
    len: u8,
    data: [u8; 8],
}

/// The identifier word as a frame keeps it: in two `u16` halves (the frame
/// 14 bytes at 2-byte alignment) on the Cortex-M machines, a `u32` (16
/// bytes at 4) on RISC-V, the layout each copies fastest. Measured under
/// QEMU, instructions per leg per tick at the worst tick: mps2-an386 2,040
/// with a `u32`, 1,920 with halves (budget 2,000); virt 15,008 with
/// halves, within 15,000 with a `u32` (docs/PERFORMANCE.md).
#[cfg(not(target_arch = "riscv32"))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Word {
    lo: u16,
    hi: u16,
}

#[cfg(not(target_arch = "riscv32"))]
impl Word {
    const fn new(w: u32) -> Self {
        Word {
            lo: w as u16,
            hi: (w >> 16) as u16,
        }
    }
    const fn get(self) -> u32 {
        ((self.hi as u32) << 16) | self.lo as u32
    }
    /// The low 16 bits, and whether the high ones are clear (a standard frame).
    const fn low(self) -> (u16, bool) {
        (self.lo, self.hi == 0)
    }
}

/// [`Word`] on RISC-V.
#[cfg(target_arch = "riscv32")]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct Word(u32);

#[cfg(target_arch = "riscv32")]
impl Word {
    const fn new(w: u32) -> Self {
        Word(w)
    }
    const fn get(self) -> u32 {
        self.0
    }
    const fn low(self) -> (u16, bool) {
        (self.0 as u16, self.0 >> 16 == 0)
    }
}

/// The unchecked serde image of a frame.
#[derive(Serialize, Deserialize)]
struct RawFrame {
    id: u32,
    len: u8,
    data: [u8; 8],
}

impl Serialize for CanFrame {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        RawFrame {
            id: self.id_word(),
            len: self.len,
            data: self.data,
        }
        .serialize(s)
    }
}

/// Why a deserialised frame was refused.
#[derive(Debug)]
pub struct InvalidFrame;

impl core::fmt::Display for InvalidFrame {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("invalid CAN frame (identifier beyond 11 or 29 bits, or len > 8)")
    }
}

/// Whether `word` is an identifier word (see [`CanFrame`]'s invariants).
const fn valid_word(word: u32) -> bool {
    if word & EXTENDED_FLAG != 0 {
        word & !EXTENDED_FLAG <= MAX_EXTENDED_ID
    } else {
        word <= MAX_STANDARD_ID as u32
    }
}

impl TryFrom<RawFrame> for CanFrame {
    type Error = InvalidFrame;
    fn try_from(raw: RawFrame) -> Result<Self, InvalidFrame> {
        let len = usize::from(raw.len);
        if !valid_word(raw.id) || len > 8 {
            return Err(InvalidFrame);
        }
        let mut data = [0u8; 8];
        data[..len].copy_from_slice(&raw.data[..len]);
        Ok(CanFrame {
            id: Word::new(raw.id),
            len: raw.len,
            data,
        })
    }
}

impl CanFrame {
    /// A standard frame with identifier `id` (<= 0x7FF) and `data` (<= 8 bytes).
    #[inline]
    pub fn new(id: u16, data: &[u8]) -> Result<Self, Error> {
        if id > MAX_STANDARD_ID {
            return Err(Error::NotDataFrame);
        }
        Self::with_word(u32::from(id), data)
    }

    /// An extended frame with identifier `id` (<= 0x1FFF_FFFF) and `data`
    /// (<= 8 bytes).
    pub fn new_extended(id: u32, data: &[u8]) -> Result<Self, Error> {
        if id > MAX_EXTENDED_ID {
            return Err(Error::NotDataFrame);
        }
        Self::with_word(id | EXTENDED_FLAG, data)
    }

    /// A frame with the identifier word `word` ([`CanFrame::id_word`]).
    pub fn with_word(word: u32, data: &[u8]) -> Result<Self, Error> {
        if !valid_word(word) || data.len() > 8 {
            return Err(Error::NotDataFrame);
        }
        let mut buf = [0u8; 8];
        buf[..data.len()].copy_from_slice(data);
        Ok(CanFrame {
            id: Word::new(word),
            len: data.len() as u8,
            data: buf,
        })
    }

    /// A standard frame with identifier `id` (<= 0x7FF) and the first `len`
    /// (<= 8) bytes of `data` (the rest is cleared): [`CanFrame::new`]
    /// without a slice copy, for encoders that fill a whole buffer.
    #[inline]
    pub fn from_array(id: u16, data: [u8; 8], len: u8) -> Result<Self, Error> {
        if id > MAX_STANDARD_ID || len > 8 {
            return Err(Error::NotDataFrame);
        }
        let keep = u64::MAX.checked_shr(64 - 8 * u32::from(len)).unwrap_or(0);
        Ok(CanFrame {
            id: Word::new(id as u32),
            len,
            data: (u64::from_le_bytes(data) & keep).to_le_bytes(),
        })
    }

    /// The 11-bit identifier of a standard frame; [`NOT_STANDARD`] for an
    /// extended one (its identifier is [`CanFrame::id_word`]).
    #[inline]
    pub const fn raw_id(&self) -> u16 {
        match self.id.low() {
            (id, true) => id,
            _ => NOT_STANDARD,
        }
    }

    /// The identifier word: a standard identifier, or [`EXTENDED_FLAG`]
    /// with an extended one (as SocketCAN's `can_id` and the DBC write it).
    pub const fn id_word(&self) -> u32 {
        self.id.get()
    }

    /// The identifier without the flag: 11 or 29 bits.
    pub const fn id_bits(&self) -> u32 {
        self.id_word() & !EXTENDED_FLAG
    }

    /// Whether the identifier is extended (29-bit).
    pub const fn is_extended(&self) -> bool {
        self.id.get() & EXTENDED_FLAG != 0
    }

    /// The frame's rank in arbitration, lowest first: by the 11 base bits
    /// of the identifier, then a standard frame before an extended one
    /// (its SRR and IDE bits are recessive), then the 18 extension bits.
    pub const fn arbitration_key(&self) -> u32 {
        if self.is_extended() {
            let id = self.id_bits();
            ((id >> 18) << 19) | (1 << 18) | (id & 0x3_FFFF)
        } else {
            self.id.get() << 19
        }
    }

    /// The data length code (0..=8).
    pub const fn len(&self) -> u8 {
        self.len
    }

    /// True when the frame carries no data.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The data bytes (`len` of them).
    #[inline]
    pub fn payload(&self) -> &[u8] {
        &self.data[..usize::from(self.len)]
    }

    /// Converts any `embedded_can` data frame (remote frames are refused).
    pub fn from_frame<F: embedded_can::Frame>(frame: &F) -> Result<Self, Error> {
        match (frame.id(), frame.is_remote_frame()) {
            (Id::Standard(id), false) => CanFrame::new(id.as_raw(), frame.data()),
            (Id::Extended(id), false) => CanFrame::new_extended(id.as_raw(), frame.data()),
            _ => Err(Error::NotDataFrame),
        }
    }
}

impl embedded_can::Frame for CanFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        match id.into() {
            Id::Standard(id) => CanFrame::new(id.as_raw(), data).ok(),
            Id::Extended(id) => CanFrame::new_extended(id.as_raw(), data).ok(),
        }
    }

    /// Remote frames are not used by this protocol: always `None`.
    fn new_remote(_id: impl Into<Id>, _dlc: usize) -> Option<Self> {
        None
    }

    fn is_extended(&self) -> bool {
        CanFrame::is_extended(self)
    }

    fn is_remote_frame(&self) -> bool {
        false
    }

    fn id(&self) -> Id {
        if self.is_extended() {
            Id::Extended(ExtendedId::new(self.id_bits()).unwrap_or(ExtendedId::MAX))
        } else {
            Id::Standard(StandardId::new(self.raw_id()).unwrap_or(StandardId::MAX))
        }
    }

    fn dlc(&self) -> usize {
        usize::from(self.len)
    }

    fn data(&self) -> &[u8] {
        self.payload()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_can::{ExtendedId, Frame};

    #[test]
    fn new_checks_id_and_length() {
        assert!(CanFrame::new(0x7FF, &[0; 8]).is_ok());
        assert_eq!(CanFrame::new(0x800, &[]), Err(Error::NotDataFrame));
        assert_eq!(CanFrame::new(1, &[0; 9]), Err(Error::NotDataFrame));
    }

    #[test]
    fn from_array_clears_the_bytes_past_len() {
        let f = CanFrame::from_array(0x123, [1, 2, 3, 4, 5, 6, 7, 8], 3).unwrap();
        assert_eq!(f, CanFrame::new(0x123, &[1, 2, 3]).unwrap());
        assert_eq!(
            CanFrame::from_array(0x7FF, [9; 8], 8).unwrap().payload(),
            &[9; 8]
        );
        assert!(CanFrame::from_array(0x7FF, [9; 8], 0).unwrap().is_empty());
        assert_eq!(
            CanFrame::from_array(0x800, [0; 8], 0),
            Err(Error::NotDataFrame)
        );
        assert_eq!(CanFrame::from_array(1, [0; 8], 9), Err(Error::NotDataFrame));
    }

    #[test]
    fn embedded_can_trait() {
        let f = <CanFrame as Frame>::new(StandardId::new(0x123).unwrap(), &[1, 2, 3]).unwrap();
        assert_eq!(f.id(), Id::Standard(StandardId::new(0x123).unwrap()));
        assert_eq!(f.dlc(), 3);
        assert_eq!(f.data(), &[1, 2, 3]);
        assert!(f.is_standard() && f.is_data_frame());
        let e = <CanFrame as Frame>::new(ExtendedId::new(0x1234_5678).unwrap(), &[9]).unwrap();
        assert!(e.is_extended() && !e.is_standard());
        assert_eq!(e.id(), Id::Extended(ExtendedId::new(0x1234_5678).unwrap()));
        assert_eq!(CanFrame::from_frame(&e), Ok(e));
        assert!(CanFrame::new_remote(StandardId::ZERO, 0).is_none());
        assert_eq!(CanFrame::from_frame(&f), Ok(f));
    }

    #[test]
    fn deserialisation_refuses_bad_frames_and_zeroes_padding() {
        let mut buf = [0u8; 32];
        let raw = (0x800u16, 2u8, [0u8; 8]);
        let bytes = postcard::to_slice(&raw, &mut buf).unwrap();
        assert!(postcard::from_bytes::<CanFrame>(bytes).is_err());
        let mut buf = [0u8; 32];
        let raw = (0x10u16, 9u8, [0u8; 8]);
        let bytes = postcard::to_slice(&raw, &mut buf).unwrap();
        assert!(postcard::from_bytes::<CanFrame>(bytes).is_err());
        let mut buf = [0u8; 32];
        let raw = (0x10u16, 1u8, [7u8; 8]);
        let bytes = postcard::to_slice(&raw, &mut buf).unwrap();
        let f: CanFrame = postcard::from_bytes(bytes).unwrap();
        assert_eq!(f, CanFrame::new(0x10, &[7]).unwrap());
    }

    #[test]
    fn extended_frames() {
        let e = CanFrame::new_extended(0x1FFF_FFFF, &[1, 2]).unwrap();
        assert_eq!(e.id_word(), 0x9FFF_FFFF);
        assert_eq!(e.id_bits(), MAX_EXTENDED_ID);
        assert_eq!(e.raw_id(), NOT_STANDARD);
        assert!(e.raw_id() > MAX_STANDARD_ID);
        assert_eq!(
            CanFrame::new_extended(0x2000_0000, &[]),
            Err(Error::NotDataFrame)
        );
        // A low extended identifier is not the standard frame of that number.
        let low = CanFrame::new_extended(0x123, &[]).unwrap();
        assert_ne!(low, CanFrame::new(0x123, &[]).unwrap());
        assert_eq!(CanFrame::with_word(low.id_word(), &[]), Ok(low));
        assert_eq!(CanFrame::with_word(0x800, &[]), Err(Error::NotDataFrame));
        assert_eq!(
            CanFrame::with_word(0x4000_0000, &[]),
            Err(Error::NotDataFrame)
        );
    }

    #[test]
    fn arbitration_order() {
        let s = |id| CanFrame::new(id, &[]).unwrap().arbitration_key();
        let e = |id| CanFrame::new_extended(id, &[]).unwrap().arbitration_key();
        assert!(s(0x100) < s(0x101));
        // Same base bits: the standard frame wins.
        assert!(s(0x100) < e(0x100 << 18));
        assert!(e(0x100 << 18) < e((0x100 << 18) | 1));
        // A lower base wins whatever the extension bits.
        assert!(e((0x0FF << 18) | 0x3_FFFF) < s(0x100));
        assert!(s(0x100) < e(0x101 << 18));
    }

    #[test]
    fn serde_image() {
        // A standard frame's bytes are protocol version 5's (a 16-bit id).
        let mut a = [0u8; 32];
        let mut b = [0u8; 32];
        let f = CanFrame::new(0x7FF, &[1, 2, 3]).unwrap();
        let new = postcard::to_slice(&f, &mut a).unwrap();
        let old = postcard::to_slice(&(0x7FFu16, 3u8, [1u8, 2, 3, 0, 0, 0, 0, 0]), &mut b).unwrap();
        assert_eq!(new, old);
        // An extended one round-trips, its word a 5-byte varint.
        let e = CanFrame::new_extended(0x18FF_0080, &[4; 8]).unwrap();
        let bytes = postcard::to_slice(&e, &mut a).unwrap();
        assert_eq!(bytes.len(), 5 + 1 + 8);
        assert_eq!(postcard::from_bytes::<CanFrame>(bytes).unwrap(), e);
        // Bits 29 and 30, or a 29-bit identifier without the flag, are refused.
        for word in [0x2000_0000u32, 0x4000_0800, 0xE000_0000, 0x0000_0800] {
            let bytes = postcard::to_slice(&(word, 0u8, [0u8; 8]), &mut a).unwrap();
            assert!(
                postcard::from_bytes::<CanFrame>(bytes).is_err(),
                "{word:#x}"
            );
        }
    }
}
