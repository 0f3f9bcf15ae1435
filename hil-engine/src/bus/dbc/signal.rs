//! A DBC signal's bits in a classic CAN frame's eight data bytes, as the
//! DBC format (and cantools) numbers them: bit `8 i + j` is bit `j` (0 the
//! least significant) of byte `i`. An Intel (`@1`) signal's start bit is
//! its least significant bit and it grows upward; a Motorola (`@0`)
//! signal's start bit is its most significant bit and it grows toward the
//! least significant bit of the same byte, then on into the next byte's
//! most significant bit (the DBC's "sawtooth" order).

/// The order of a signal's bits in the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    /// `@1`: little-endian, the start bit its least significant.
    Intel,
    /// `@0`: big-endian, the start bit its most significant.
    Motorola,
}

/// One signal of a message, as its `SG_` line gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// Its name.
    pub name: String,
    /// The DBC's start bit.
    pub start: u16,
    /// Its length [bits], 1..=64.
    pub len: u16,
    /// Its bits' order.
    pub order: ByteOrder,
    /// Two's complement (`-`) or unsigned (`+`).
    pub signed: bool,
    /// Physical = raw x factor + offset.
    pub factor: f64,
    /// Physical = raw x factor + offset.
    pub offset: f64,
    /// The DBC's physical minimum (`[min|max]`; both 0: none given).
    pub min: f64,
    /// The DBC's physical maximum.
    pub max: f64,
    /// Its unit, as written.
    pub unit: String,
    /// The DBC line it was declared on (1-based).
    pub line: usize,
}

impl Signal {
    /// The frame bits (DBC numbering) the signal occupies, most significant
    /// first; None if it does not fit in `bytes` data bytes (at most 8).
    pub fn bits(&self, bytes: usize) -> Option<Vec<u16>> {
        let total = 8 * bytes.min(8) as u16;
        if self.len == 0 {
            return None;
        }
        let mut out = Vec::with_capacity(usize::from(self.len));
        match self.order {
            ByteOrder::Intel => {
                let top = self.start.checked_add(self.len)?;
                if top > total {
                    return None;
                }
                out.extend((self.start..top).rev());
            }
            ByteOrder::Motorola => {
                let mut pos = self.start;
                for i in 0..self.len {
                    if pos >= total {
                        return None;
                    }
                    out.push(pos);
                    if i + 1 < self.len {
                        // Down the byte, then into the next byte's top bit.
                        pos = if pos.is_multiple_of(8) {
                            pos + 15
                        } else {
                            pos - 1
                        };
                    }
                }
            }
        }
        Some(out)
    }

    /// The raw value (sign-extended when signed) the signal holds in `data`.
    /// The signal must fit in `data` (a [`super::Database`]'s signals do).
    pub fn raw(&self, data: &[u8]) -> i128 {
        let mut v: u64 = 0;
        for b in self.bits(data.len()).unwrap_or_default() {
            let bit = (data[usize::from(b / 8)] >> (b % 8)) & 1;
            v = (v << 1) | u64::from(bit);
        }
        let len = u32::from(self.len.clamp(1, 64));
        if self.signed && (v >> (len - 1)) & 1 == 1 {
            i128::from(v) - (1i128 << len)
        } else {
            i128::from(v)
        }
    }

    /// Writes the raw value `raw` (taken modulo 2^len) into the signal's bits of `data`.
    pub fn put_raw(&self, raw: i128, data: &mut [u8]) {
        let bits = self.bits(data.len()).unwrap_or_default();
        let n = bits.len();
        for (i, b) in bits.into_iter().enumerate() {
            let bit = ((raw >> (n - 1 - i)) & 1) as u8;
            let byte = &mut data[usize::from(b / 8)];
            *byte = (*byte & !(1 << (b % 8))) | (bit << (b % 8));
        }
    }

    /// The smallest and largest raw values.
    pub fn raw_range(&self) -> (i128, i128) {
        // The reader takes 1..=64 bits; a hand-made signal beyond is read so.
        let len = u32::from(self.len.clamp(1, 64));
        if self.signed {
            (-(1i128 << (len - 1)), (1i128 << (len - 1)) - 1)
        } else {
            (0, (1i128 << len) - 1)
        }
    }

    /// The physical values the signal can carry, lowest first: its raw
    /// range scaled, within the DBC's `[min|max]` when one is given.
    pub fn range(&self) -> (f64, f64) {
        let (lo, hi) = self.raw_range();
        let (a, b) = (self.phys(lo), self.phys(hi));
        let (mut lo, mut hi) = if a <= b { (a, b) } else { (b, a) };
        if self.min != 0.0 || self.max != 0.0 {
            lo = lo.max(self.min);
            hi = hi.min(self.max);
        }
        (lo, hi)
    }

    /// The physical value of raw value `raw`.
    pub fn phys(&self, raw: i128) -> f64 {
        raw as f64 * self.factor + self.offset
    }

    /// The physical value the signal holds in `data`.
    pub fn decode(&self, data: &[u8]) -> f64 {
        self.phys(self.raw(data))
    }

    /// Writes physical value `x` into `data`: rounded to the nearest raw
    /// value, a value beyond [`Signal::range`] as its end (returned true)
    /// and a value that is not finite as 0 (returned true).
    pub fn encode(&self, x: f64, data: &mut [u8]) -> bool {
        let (lo, hi) = self.range();
        let (v, clipped) = if !x.is_finite() {
            (self.offset.clamp(lo, hi), true)
        } else if x < lo {
            (lo, true)
        } else if x > hi {
            (hi, true)
        } else {
            (x, false)
        };
        let (rlo, rhi) = self.raw_range();
        let raw = ((v - self.offset) / self.factor).round();
        // Rounding at an end may step one count past [min|max]: back inside.
        let mut raw = (raw as i128).clamp(rlo, rhi);
        let step = if self.factor > 0.0 { 1 } else { -1 };
        if self.phys(raw) > hi + 1e-12 * hi.abs() {
            raw -= step;
        } else if self.phys(raw) < lo - 1e-12 * lo.abs() {
            raw += step;
        }
        self.put_raw(raw.clamp(rlo, rhi), data);
        clipped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sig(start: u16, len: u16, order: ByteOrder, signed: bool) -> Signal {
        Signal {
            name: "S".into(),
            start,
            len,
            order,
            signed,
            factor: 1.0,
            offset: 0.0,
            min: 0.0,
            max: 0.0,
            unit: String::new(),
            line: 1,
        }
    }

    #[test]
    fn motorola_bits_run_down_then_into_the_next_byte() {
        // 7|16@0: byte 0 then byte 1, the usual big-endian u16.
        let s = sig(7, 16, ByteOrder::Motorola, false);
        let mut d = [0u8; 8];
        s.put_raw(0x1234, &mut d);
        assert_eq!(&d[..2], &[0x12, 0x34]);
        assert_eq!(s.raw(&d), 0x1234);
        // 3|8@0: the low nibble of byte 0, then the high nibble of byte 1.
        let s = sig(3, 8, ByteOrder::Motorola, false);
        let mut d = [0u8; 8];
        s.put_raw(0xAB, &mut d);
        assert_eq!(&d[..2], &[0x0A, 0xB0]);
    }

    #[test]
    fn intel_bits_run_up_and_sign_extend() {
        let s = sig(4, 12, ByteOrder::Intel, true);
        let mut d = [0u8; 8];
        s.put_raw(-2, &mut d);
        assert_eq!(&d[..2], &[0xE0, 0xFF]);
        assert_eq!(s.raw(&d), -2);
        assert!(sig(60, 8, ByteOrder::Intel, false).bits(8).is_none());
        assert!(sig(56, 2, ByteOrder::Motorola, false).bits(8).is_none());
    }

    #[test]
    fn encode_rounds_and_clips_to_the_range() {
        let mut s = sig(0, 8, ByteOrder::Intel, true);
        s.factor = 0.5;
        s.offset = 1.0;
        assert_eq!(s.range(), (-63.0, 64.5));
        let mut d = [0u8; 8];
        assert!(!s.encode(2.2, &mut d));
        assert_eq!(s.decode(&d), 2.0);
        assert!(s.encode(100.0, &mut d));
        assert_eq!(s.decode(&d), 64.5);
        assert!(s.encode(f64::NAN, &mut d));
        assert_eq!(s.decode(&d), 1.0);
    }
}
