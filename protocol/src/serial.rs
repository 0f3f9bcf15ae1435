//! Serial (UART/USB) framing: the CAN frames of one tick in one packet.
//!
//! Packet on the wire: `0x00, COBS(L ++ postcard(Batch) ++ CRC), 0x00`, where `L` is
//! the postcard length (u16 LE) and `CRC` the CRC-32C (LE) of `L ++ postcard`.
//!
//! - `L` tells a packet that was cut short (fewer bytes than announced) from one
//!   that was corrupted (CRC mismatch).
//! - postcard: compact serde encoding into a fixed buffer (varint tick, varint
//!   count, then per frame varint id, len, 8 data bytes).
//! - CRC-32C (Castagnoli, `crc::CRC_32_ISCSI`, polynomial 0x1EDC6F41): over the
//!   packet sizes used here (up to ~5.7 kbit) it keeps Hamming distance 6, where
//!   the IEEE 802.3 CRC-32 drops to 5 above ~3 kbit (Koopman, "32-bit cyclic
//!   redundancy codes for Internet applications", DSN 2002); a CRC-16 would cost
//!   2 bytes less but leave a 1-in-65536 chance per corrupted packet of passing.
//! - COBS removes every 0x00, so 0x00 delimits packets. The leading 0x00 ends
//!   any garbage before the packet, so a valid packet always decodes whatever
//!   came before it; empty packets (two delimiters in a row) are skipped.

use serde::{Deserialize, Serialize};

use crate::frame::CanFrame;

/// Most frames in one batch.
pub const MAX_FRAMES: usize = 64;
/// Largest postcard encoding of a batch: tick varint 5, count varint 1, 14
/// per frame (identifier word varint 5: 2 for a standard frame; length 1; data 8).
pub const MAX_PAYLOAD: usize = 5 + 1 + MAX_FRAMES * 14;
/// CRC length.
pub const CRC_LEN: usize = 4;
/// Length-prefix length.
pub const LEN_LEN: usize = 2;
/// Largest COBS packet (without delimiters).
pub const MAX_PACKET: usize = cobs::max_encoding_length(LEN_LEN + MAX_PAYLOAD + CRC_LEN);
/// Largest packet on the wire, both delimiters included.
pub const MAX_WIRE: usize = MAX_PACKET + 2;

const CRC32C: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI);

/// The frames of one tick.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Batch {
    /// Full tick counter k.
    pub tick: u32,
    /// Frames, in bus order.
    pub frames: heapless::Vec<CanFrame, MAX_FRAMES>,
}

/// Why a batch could not be encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EncodeError {
    /// `out` is shorter than the packet (use [`MAX_WIRE`]).
    BufferTooSmall,
}

/// Why a received packet was discarded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// The packet holds fewer bytes than its length prefix announces (or ended inside a COBS block).
    Truncated,
    /// The CRC does not match.
    BadCrc,
    /// CRC good, but the content is not a valid batch (postcard error, trailing bytes, bad frame).
    Malformed,
    /// Longer than [`MAX_PACKET`] before a delimiter.
    Overlong,
}

/// Counters of a [`Decoder`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DecoderStats {
    /// Bytes discarded (every byte of every rejected packet; delimiters excluded).
    pub garbage_bytes: u64,
    /// Packets rejected as [`FrameError::Truncated`].
    pub truncated: u64,
    /// Packets rejected as [`FrameError::BadCrc`].
    pub bad_crc: u64,
    /// Packets rejected as [`FrameError::Malformed`].
    pub malformed: u64,
    /// Packets rejected as [`FrameError::Overlong`].
    pub overlong: u64,
    /// Batches decoded.
    pub ok: u64,
}

/// Encodes `batch` into `out`; returns the number of bytes written.
pub fn encode(batch: &Batch, out: &mut [u8]) -> Result<usize, EncodeError> {
    let mut payload = [0u8; LEN_LEN + MAX_PAYLOAD + CRC_LEN];
    let n = postcard::to_slice(batch, &mut payload[LEN_LEN..LEN_LEN + MAX_PAYLOAD])
        .map_err(|_| EncodeError::BufferTooSmall)?
        .len();
    payload[..LEN_LEN].copy_from_slice(&(n as u16).to_le_bytes());
    let n = LEN_LEN + n;
    let crc = CRC32C.checksum(&payload[..n]);
    payload[n..n + CRC_LEN].copy_from_slice(&crc.to_le_bytes());
    let body = n + CRC_LEN;
    if out.len() < cobs::max_encoding_length(body) + 2 {
        return Err(EncodeError::BufferTooSmall);
    }
    out[0] = 0;
    let m = cobs::try_encode(&payload[..body], &mut out[1..])
        .map_err(|_| EncodeError::BufferTooSmall)?;
    out[1 + m] = 0;
    Ok(m + 2)
}

/// Streaming decoder with fixed buffers; resynchronises on the next 0x00.
#[derive(Debug, Clone)]
pub struct Decoder {
    buf: [u8; MAX_PACKET],
    len: usize,
    overlong: bool,
    stats: DecoderStats,
}

impl Default for Decoder {
    fn default() -> Self {
        Decoder::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub const fn new() -> Decoder {
        Decoder {
            buf: [0; MAX_PACKET],
            len: 0,
            overlong: false,
            stats: DecoderStats {
                garbage_bytes: 0,
                truncated: 0,
                bad_crc: 0,
                malformed: 0,
                overlong: 0,
                ok: 0,
            },
        }
    }

    /// The counters so far.
    pub const fn stats(&self) -> DecoderStats {
        self.stats
    }

    /// Takes one byte; at a delimiter, returns the packet's batch or why it was discarded.
    pub fn push(&mut self, byte: u8) -> Option<Result<Batch, FrameError>> {
        if byte != 0 {
            if self.overlong {
                self.stats.garbage_bytes += 1;
            } else if self.len == MAX_PACKET {
                self.overlong = true;
                self.stats.garbage_bytes += self.len as u64 + 1;
                self.len = 0;
            } else {
                self.buf[self.len] = byte;
                self.len += 1;
            }
            return None;
        }
        if self.overlong {
            self.overlong = false;
            self.stats.overlong += 1;
            return Some(Err(FrameError::Overlong));
        }
        if self.len == 0 {
            return None;
        }
        let n = core::mem::replace(&mut self.len, 0);
        let result = self.finish(n);
        match result {
            Ok(_) => self.stats.ok += 1,
            Err(e) => {
                self.stats.garbage_bytes += n as u64;
                match e {
                    FrameError::Truncated => self.stats.truncated += 1,
                    FrameError::BadCrc => self.stats.bad_crc += 1,
                    FrameError::Malformed => self.stats.malformed += 1,
                    FrameError::Overlong => self.stats.overlong += 1,
                }
            }
        }
        Some(result)
    }

    /// Feeds `bytes`, calling `on_packet` for every packet that ends in them.
    pub fn push_slice(
        &mut self,
        bytes: &[u8],
        mut on_packet: impl FnMut(Result<Batch, FrameError>),
    ) {
        for &b in bytes {
            if let Some(r) = self.push(b) {
                on_packet(r);
            }
        }
    }

    fn finish(&mut self, n: usize) -> Result<Batch, FrameError> {
        let m = cobs::decode_in_place(&mut self.buf[..n]).map_err(|_| FrameError::Truncated)?;
        if m < LEN_LEN + CRC_LEN {
            return Err(FrameError::Truncated);
        }
        let announced = usize::from(u16::from_le_bytes([self.buf[0], self.buf[1]]));
        let present = m - LEN_LEN - CRC_LEN;
        if present < announced {
            return Err(FrameError::Truncated);
        }
        let (body, crc) = self.buf[..m].split_at(m - CRC_LEN);
        let mut sent = [0u8; CRC_LEN];
        sent.copy_from_slice(crc);
        if present > announced || CRC32C.checksum(body) != u32::from_le_bytes(sent) {
            return Err(FrameError::BadCrc);
        }
        match postcard::take_from_bytes::<Batch>(&body[LEN_LEN..]) {
            Ok((batch, [])) => Ok(batch),
            _ => Err(FrameError::Malformed),
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    fn batch(tick: u32, n: usize) -> Batch {
        let mut b = Batch {
            tick,
            frames: heapless::Vec::new(),
        };
        for i in 0..n {
            let f = CanFrame::new(
                0x180 + i as u16 % 128,
                &[i as u8, 0, 0xFF, 0, 1, 2, 3, 4][..i % 9],
            )
            .unwrap();
            let _ = b.frames.push(f);
        }
        b
    }

    fn wire(b: &Batch) -> Vec<u8> {
        let mut out = [0u8; MAX_WIRE];
        let n = encode(b, &mut out).unwrap();
        out[..n].to_vec()
    }

    fn decode_all(d: &mut Decoder, bytes: &[u8]) -> Vec<Result<Batch, FrameError>> {
        let mut v = Vec::new();
        d.push_slice(bytes, |r| v.push(r));
        v
    }

    #[test]
    fn the_largest_batch_of_extended_frames_fits() {
        let mut b = Batch {
            tick: u32::MAX,
            frames: heapless::Vec::new(),
        };
        for i in 0..MAX_FRAMES {
            let f = CanFrame::new_extended(crate::frame::MAX_EXTENDED_ID - i as u32, &[0xFF; 8]);
            b.frames.push(f.unwrap()).unwrap();
        }
        let w = wire(&b);
        assert!(w.len() <= MAX_WIRE);
        assert_eq!(decode_all(&mut Decoder::new(), &w), [Ok(b)]);
    }

    #[test]
    fn round_trip_including_the_largest_batch() {
        for b in [batch(0, 0), batch(7, 7), batch(u32::MAX, MAX_FRAMES)] {
            let w = wire(&b);
            assert!(w.len() <= MAX_WIRE);
            let mut d = Decoder::new();
            assert_eq!(decode_all(&mut d, &w), [Ok(b)]);
            assert_eq!(d.stats().ok, 1);
        }
    }

    #[test]
    fn each_kind_of_damage_is_counted_and_the_next_batch_recovers() {
        let good = batch(42, 7);
        let w = wire(&good);
        let mut d = Decoder::new();
        // Bad CRC: flip a data bit (never creating a zero byte).
        let mut bad = w.clone();
        bad[5] = if bad[5] == 0x01 { 0x02 } else { bad[5] ^ 0x01 };
        // Truncated: the sender stopped mid-packet, then the next packet starts with 0x00.
        let cut = &w[..w.len() / 2];
        // Malformed: a CRC-correct packet that is not a batch.
        let mut payload = [4u8, 0, 0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0];
        let crc = CRC32C.checksum(&payload[..6]);
        payload[6..].copy_from_slice(&crc.to_le_bytes());
        let mut m = [0u8; 16];
        let k = cobs::encode(&payload, &mut m);
        let mut stream = Vec::new();
        stream.extend_from_slice(&bad);
        stream.extend_from_slice(cut);
        stream.extend_from_slice(&w);
        stream.push(0);
        stream.extend_from_slice(&m[..k]);
        stream.push(0);
        stream.extend(core::iter::repeat_n(0x55, MAX_PACKET + 3));
        stream.extend_from_slice(&w);
        let out = decode_all(&mut d, &stream);
        assert_eq!(
            out,
            [
                Err(FrameError::BadCrc),
                Err(FrameError::Truncated),
                Ok(good.clone()),
                Err(FrameError::Malformed),
                Err(FrameError::Overlong),
                Ok(good),
            ]
        );
        let s = d.stats();
        assert_eq!(
            (s.ok, s.bad_crc, s.truncated, s.malformed, s.overlong),
            (2, 1, 1, 1, 1)
        );
        let cut_body = (cut.len() - 1) as u64;
        assert_eq!(
            s.garbage_bytes,
            (bad.len() - 2) as u64 + cut_body + k as u64 + MAX_PACKET as u64 + 3
        );
    }
}
