//! The classic CAN 2.0A frame every transport carries.

use embedded_can::{Id, StandardId};
use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Largest 11-bit identifier.
pub const MAX_STANDARD_ID: u16 = 0x7FF;

/// A CAN 2.0A data frame: 11-bit identifier, 0..=8 data bytes.
///
/// Invariants (kept by every constructor and by deserialisation): `id <= 0x7FF`,
/// `len <= 8`, bytes past `len` are zero, so derived equality compares frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "RawFrame")]
pub struct CanFrame {
    id: u16,
    len: u8,
    data: [u8; 8],
}

/// The unchecked serde image of a frame.
#[derive(Deserialize)]
struct RawFrame {
    id: u16,
    len: u8,
    data: [u8; 8],
}

/// Why a deserialised frame was refused.
#[derive(Debug)]
pub struct InvalidFrame;

impl core::fmt::Display for InvalidFrame {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("invalid CAN frame (id > 0x7FF or len > 8)")
    }
}

impl TryFrom<RawFrame> for CanFrame {
    type Error = InvalidFrame;
    fn try_from(raw: RawFrame) -> Result<Self, InvalidFrame> {
        let len = usize::from(raw.len);
        if raw.id > MAX_STANDARD_ID || len > 8 {
            return Err(InvalidFrame);
        }
        let mut data = [0u8; 8];
        data[..len].copy_from_slice(&raw.data[..len]);
        Ok(CanFrame {
            id: raw.id,
            len: raw.len,
            data,
        })
    }
}

impl CanFrame {
    /// A frame with identifier `id` (<= 0x7FF) and `data` (<= 8 bytes).
    #[inline]
    pub fn new(id: u16, data: &[u8]) -> Result<Self, Error> {
        if id > MAX_STANDARD_ID || data.len() > 8 {
            return Err(Error::NotStandardData);
        }
        let mut buf = [0u8; 8];
        buf[..data.len()].copy_from_slice(data);
        Ok(CanFrame {
            id,
            len: data.len() as u8,
            data: buf,
        })
    }

    /// A frame with identifier `id` (<= 0x7FF) and the first `len` (<= 8)
    /// bytes of `data` (the rest is cleared): [`CanFrame::new`] without a
    /// slice copy, for encoders that fill a whole buffer.
    #[inline]
    pub fn from_array(id: u16, data: [u8; 8], len: u8) -> Result<Self, Error> {
        if id > MAX_STANDARD_ID || len > 8 {
            return Err(Error::NotStandardData);
        }
        let keep = u64::MAX.checked_shr(64 - 8 * u32::from(len)).unwrap_or(0);
        Ok(CanFrame {
            id,
            len,
            data: (u64::from_le_bytes(data) & keep).to_le_bytes(),
        })
    }

    /// The 11-bit identifier.
    pub const fn raw_id(&self) -> u16 {
        self.id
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

    /// Converts any `embedded_can` frame (standard data frames only).
    pub fn from_frame<F: embedded_can::Frame>(frame: &F) -> Result<Self, Error> {
        match (frame.id(), frame.is_remote_frame()) {
            (Id::Standard(id), false) => CanFrame::new(id.as_raw(), frame.data()),
            _ => Err(Error::NotStandardData),
        }
    }
}

impl embedded_can::Frame for CanFrame {
    fn new(id: impl Into<Id>, data: &[u8]) -> Option<Self> {
        match id.into() {
            Id::Standard(id) => CanFrame::new(id.as_raw(), data).ok(),
            Id::Extended(_) => None,
        }
    }

    /// Remote frames are not used by this protocol: always `None`.
    fn new_remote(_id: impl Into<Id>, _dlc: usize) -> Option<Self> {
        None
    }

    fn is_extended(&self) -> bool {
        false
    }

    fn is_remote_frame(&self) -> bool {
        false
    }

    fn id(&self) -> Id {
        Id::Standard(StandardId::new(self.id).unwrap_or(StandardId::MAX))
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
        assert_eq!(CanFrame::new(0x800, &[]), Err(Error::NotStandardData));
        assert_eq!(CanFrame::new(1, &[0; 9]), Err(Error::NotStandardData));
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
            Err(Error::NotStandardData)
        );
        assert_eq!(
            CanFrame::from_array(1, [0; 8], 9),
            Err(Error::NotStandardData)
        );
    }

    #[test]
    fn embedded_can_trait() {
        let f = <CanFrame as Frame>::new(StandardId::new(0x123).unwrap(), &[1, 2, 3]).unwrap();
        assert_eq!(f.id(), Id::Standard(StandardId::new(0x123).unwrap()));
        assert_eq!(f.dlc(), 3);
        assert_eq!(f.data(), &[1, 2, 3]);
        assert!(f.is_standard() && f.is_data_frame());
        assert!(<CanFrame as Frame>::new(ExtendedId::new(5).unwrap(), &[]).is_none());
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
}
