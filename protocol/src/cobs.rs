//! Consistent Overhead Byte Stuffing (Cheshire and Baker, 1999): removes every
//! 0x00 from a packet so that 0x00 can delimit packets on a byte stream.

/// Bytes COBS needs to encode `n` bytes (one code byte per 254 data bytes, at least one).
pub const fn max_encoded_len(n: usize) -> usize {
    n + n / 254 + 1
}

/// Encodes `src` into `dst`; returns the encoded length, or `None` if `dst` is too small.
pub fn encode(src: &[u8], dst: &mut [u8]) -> Option<usize> {
    if dst.len() < max_encoded_len(src.len()) {
        return None;
    }
    let mut code_at = 0;
    let mut out = 1;
    let mut code: u8 = 1;
    for &b in src {
        if b == 0 {
            dst[code_at] = code;
            code_at = out;
            out += 1;
            code = 1;
        } else {
            dst[out] = b;
            out += 1;
            code += 1;
            if code == 0xFF {
                dst[code_at] = code;
                code_at = out;
                out += 1;
                code = 1;
            }
        }
    }
    dst[code_at] = code;
    Some(out)
}

/// Why a COBS packet did not decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CobsError {
    /// A code byte points past the end of the packet (the packet was cut short).
    Truncated,
    /// A 0x00 inside the packet (cannot happen after delimiting; kept for safety).
    Zero,
}

/// Decodes `buf` in place; returns the decoded length.
pub fn decode_in_place(buf: &mut [u8]) -> Result<usize, CobsError> {
    let (mut read, mut write) = (0, 0);
    while read < buf.len() {
        let code = buf[read];
        if code == 0 {
            return Err(CobsError::Zero);
        }
        let end = read + usize::from(code);
        if end > buf.len() {
            return Err(CobsError::Truncated);
        }
        read += 1;
        while read < end {
            let b = buf[read];
            if b == 0 {
                return Err(CobsError::Zero);
            }
            buf[write] = b;
            write += 1;
            read += 1;
        }
        if code != 0xFF && read < buf.len() {
            buf[write] = 0;
            write += 1;
        }
    }
    Ok(write)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;
    use std::vec;

    #[test]
    fn known_vectors() {
        let cases: [(&[u8], &[u8]); 4] = [
            (&[], &[1]),
            (&[0], &[1, 1]),
            (&[0x11, 0x22, 0x00, 0x33], &[3, 0x11, 0x22, 2, 0x33]),
            (&[0x11, 0x00, 0x00], &[2, 0x11, 1, 1]),
        ];
        for (raw, enc) in cases {
            let mut out = [0u8; 16];
            let n = encode(raw, &mut out).unwrap();
            assert_eq!(&out[..n], enc);
            let mut b = out;
            assert_eq!(decode_in_place(&mut b[..n]).map(|m| &b[..m]), Ok(raw));
        }
        assert_eq!(decode_in_place(&mut [5, 1, 2]), Err(CobsError::Truncated));
    }

    proptest! {
        #[test]
        fn round_trip_without_zeros(data in proptest::collection::vec(any::<u8>(), 0..700)) {
            let mut out = vec![0u8; max_encoded_len(data.len())];
            let n = encode(&data, &mut out).unwrap();
            prop_assert!(out[..n].iter().all(|&b| b != 0));
            let m = decode_in_place(&mut out[..n]).unwrap();
            prop_assert_eq!(&out[..m], &data[..]);
        }

        #[test]
        fn decode_never_panics(mut data in proptest::collection::vec(any::<u8>(), 0..600)) {
            let _ = decode_in_place(&mut data);
        }
    }
}
