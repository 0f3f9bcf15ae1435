//! Signal descriptors: bit position, width, scale, range, unit.
//!
//! Every field of every message is one [`Signal`]. The wire views read and write
//! through them, the DBC generator prints them, so code and DBC cannot drift.
//! Bit numbering is little-endian ("Intel", DBC `@1`): bit `b` is bit `b % 8` of
//! byte `b / 8`, and a signal's `start` is its least significant bit.

use core::fmt;

use crate::error::{Error, Field};

/// A decimal scale `mantissa * 10^exp10`, exact in text and correctly rounded in f64.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scale {
    /// Decimal mantissa.
    pub mantissa: u32,
    /// Power of ten.
    pub exp10: i8,
}

#[inline]
const fn pow10f(e: u8) -> f32 {
    let mut p = 1.0;
    let mut i = 0;
    while i < e {
        p *= 10.0;
        i += 1;
    }
    p
}

const fn pow10(e: u8) -> f64 {
    let mut p = 1.0;
    let mut i = 0;
    while i < e {
        p *= 10.0;
        i += 1;
    }
    p
}

impl Scale {
    /// Scale 1 (raw value = physical value).
    pub const ONE: Scale = Scale::new(1, 0);

    /// `mantissa * 10^exp10`.
    pub const fn new(mantissa: u32, exp10: i8) -> Scale {
        Scale { mantissa, exp10 }
    }

    /// Physical value of `raw` in f64, with a single rounding.
    pub fn physical(self, raw: i64) -> f64 {
        let m = raw as f64 * self.mantissa as f64;
        if self.exp10 >= 0 {
            m * pow10(self.exp10 as u8)
        } else {
            m / pow10(self.exp10.unsigned_abs())
        }
    }

    /// The scale as an f64.
    pub fn to_f64(self) -> f64 {
        self.physical(1)
    }

    /// `value / scale` before rounding, in f32 as the Cortex-M4F's FPU
    /// computes it (f64 is software there: it tripled the codec's cost).
    /// For the scales used (1e-4, 0.02, 0.5) the factor `10^k / mantissa`
    /// is exact in f32, so there is one rounding.
    #[inline]
    fn steps(self, value: f32) -> f32 {
        if self.exp10 >= 0 {
            value / (self.mantissa as f32 * pow10f(self.exp10 as u8))
        } else {
            value * (pow10f(self.exp10.unsigned_abs()) / self.mantissa as f32)
        }
    }

    /// Physical value of `raw` in f32: `raw * mantissa` is exact for the
    /// <= 16-bit scaled fields, and the division by `10^k` (exact in f32)
    /// is correctly rounded, so the result is the nearest f32.
    #[inline]
    fn physical_f32(self, raw: i64) -> f32 {
        // Through i32 when it fits: the same correctly rounded value, but one
        // FPU instruction instead of the M4F's software i64 conversion.
        let r = match i32::try_from(raw) {
            Ok(r) => r as f32,
            Err(_) => raw as f32,
        };
        let m = r * self.mantissa as f32;
        if self.exp10 >= 0 {
            m * pow10f(self.exp10 as u8)
        } else {
            m / pow10f(self.exp10.unsigned_abs())
        }
    }

    /// Writes `raw * scale` as an exact decimal.
    pub fn write_physical(self, raw: i64, f: &mut impl fmt::Write) -> fmt::Result {
        let v = raw as i128 * self.mantissa as i128;
        if self.exp10 >= 0 {
            let mut v = v;
            for _ in 0..self.exp10 {
                v *= 10;
            }
            return write!(f, "{v}");
        }
        let mut den: i128 = 1;
        for _ in 0..self.exp10.unsigned_abs() {
            den *= 10;
        }
        let sign = if v < 0 { "-" } else { "" };
        let (int, mut frac) = (v.abs() / den, v.abs() % den);
        if frac == 0 {
            return write!(f, "{sign}{int}");
        }
        let mut digits = self.exp10.unsigned_abs() as usize;
        while frac % 10 == 0 {
            frac /= 10;
            digits -= 1;
        }
        write!(f, "{sign}{int}.{frac:0digits$}")
    }
}

/// How a signal's raw bits are interpreted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Unsigned integer.
    Unsigned,
    /// Two's-complement integer, full range.
    Signed,
    /// Two's-complement integer whose most negative raw value means
    /// "not available / out of range" (J1939-style); valid range is symmetric.
    SignedNa,
    /// IEEE 754 binary32 raw bits (32-bit signals only).
    Float32,
}

/// What `emit` does with a value outside its field's range (or NaN).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RangePolicy {
    /// Refuse with [`Error::OutOfRange`] naming the field (the default).
    #[default]
    Refuse,
    /// Send the field's "not available" raw value instead (fields that have one).
    Flag,
}

/// One field of a message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signal {
    /// DBC signal name.
    pub name: &'static str,
    /// The field, for errors.
    pub field: Field,
    /// Least significant bit (little-endian numbering).
    pub start: u8,
    /// Width in bits (1..=32).
    pub bits: u8,
    /// Interpretation of the raw bits.
    pub kind: Kind,
    /// Physical value of one raw step.
    pub scale: Scale,
    /// SI unit ("" for codes and counters).
    pub unit: &'static str,
    /// One-line description for the DBC.
    pub comment: &'static str,
}

/// Rounds half away from zero; `None` for non-finite or huge values.
#[inline]
fn round(x: f32) -> Option<i64> {
    if !x.is_finite() || x.abs() > 2.0e9 {
        return None;
    }
    let t = x as i32 as i64;
    let frac = x - t as f32;
    Some(if frac >= 0.5 {
        t + 1
    } else if frac <= -0.5 {
        t - 1
    } else {
        t
    })
}

impl Signal {
    /// Smallest valid raw value.
    #[inline]
    pub const fn raw_min(&self) -> i64 {
        match self.kind {
            Kind::Unsigned | Kind::Float32 => 0,
            Kind::Signed => -(1i64 << (self.bits - 1)),
            Kind::SignedNa => -(1i64 << (self.bits - 1)) + 1,
        }
    }

    /// Largest valid raw value.
    #[inline]
    pub const fn raw_max(&self) -> i64 {
        match self.kind {
            Kind::Unsigned | Kind::Float32 => (1i64 << self.bits) - 1,
            Kind::Signed | Kind::SignedNa => (1i64 << (self.bits - 1)) - 1,
        }
    }

    /// The "not available" raw value, for fields that reserve one.
    #[inline]
    pub const fn raw_na(&self) -> Option<i64> {
        match self.kind {
            Kind::SignedNa => Some(-(1i64 << (self.bits - 1))),
            _ => None,
        }
    }

    /// Smallest valid physical value.
    pub fn min(&self) -> f64 {
        self.scale.physical(self.raw_min())
    }

    /// Largest valid physical value.
    pub fn max(&self) -> f64 {
        self.scale.physical(self.raw_max())
    }

    /// True for two's-complement kinds.
    #[inline]
    pub const fn is_signed(&self) -> bool {
        matches!(self.kind, Kind::Signed | Kind::SignedNa)
    }

    #[inline(always)]
    fn mask(&self) -> u64 {
        (1u64 << self.bits) - 1
    }

    /// Indices of the first and the last byte the signal touches.
    #[inline(always)]
    fn byte_span(&self) -> (usize, usize) {
        let end = self.start + self.bits.max(1) - 1;
        (usize::from(self.start / 8), usize::from(end / 8))
    }

    /// The raw value in `data` (sign-extended; missing bytes read as zero).
    ///
    /// Reads only the bytes the signal spans, so a constant signal (every
    /// call in [`crate::wire`]) compiles to a few loads and shifts.
    #[inline(always)]
    pub fn read(&self, data: &[u8]) -> i64 {
        let (first, last) = self.byte_span();
        let mut word = 0u64;
        let mut i = last + 1;
        while i > first {
            i -= 1;
            word = word << 8 | u64::from(data.get(i).copied().unwrap_or(0));
        }
        let word = (word >> (self.start % 8)) & self.mask();
        if self.is_signed() && word >> (self.bits - 1) & 1 == 1 {
            (word | !self.mask()) as i64
        } else {
            word as i64
        }
    }

    /// Writes the low `bits` of `raw` into `data` (bytes past `data.len()` are dropped).
    #[inline(always)]
    pub fn write(&self, data: &mut [u8], raw: i64) {
        let (first, last) = self.byte_span();
        let shift = self.start % 8;
        let value = (raw as u64 & self.mask()) << shift;
        let keep = !(self.mask() << shift);
        for i in first..=last {
            if let Some(b) = data.get_mut(i) {
                let s = 8 * (i - first);
                *b = (*b & (keep >> s) as u8) | (value >> s) as u8;
            }
        }
    }

    /// The raw value of a physical value (`None` = not available).
    #[inline(always)]
    pub fn encode(&self, value: Option<f32>, policy: RangePolicy) -> Result<i64, Error> {
        let raw = value.and_then(|v| round(self.scale.steps(v)));
        match raw {
            Some(r) if (self.raw_min()..=self.raw_max()).contains(&r) => Ok(r),
            _ => match (value, policy, self.raw_na()) {
                (None, _, Some(na)) | (Some(_), RangePolicy::Flag, Some(na)) => Ok(na),
                _ => Err(Error::OutOfRange(self.field)),
            },
        }
    }

    /// `value` clamped to the field's range, and whether it had to be: a
    /// finite value beyond the range is sent as the range's end (saturated:
    /// information for the receiver, not a fault). A value that is not
    /// finite (NaN, an infinity) is passed through: it is sent as "not
    /// available".
    pub fn saturate(&self, value: f32) -> (f32, bool) {
        let (lo, hi) = (self.min() as f32, self.max() as f32);
        if !value.is_finite() {
            (value, false)
        } else if value > hi {
            (hi, true)
        } else if value < lo {
            (lo, true)
        } else {
            (value, false)
        }
    }

    /// The physical value of a raw value (`None` for the "not available" raw value).
    #[inline(always)]
    pub fn decode(&self, raw: i64) -> Option<f32> {
        if Some(raw) == self.raw_na() {
            None
        } else {
            Some(self.scale.physical_f32(raw))
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::String;

    const T: Signal = Signal {
        name: "T",
        field: Field::Theta1,
        start: 3,
        bits: 14,
        kind: Kind::SignedNa,
        scale: Scale::new(5, -1),
        unit: "N",
        comment: "",
    };

    #[test]
    fn saturate_clamps_finite_values_and_passes_non_finite_ones() {
        assert_eq!(T.saturate(100.0), (100.0, false));
        assert_eq!(T.saturate(4095.5), (4095.5, false));
        assert_eq!(T.saturate(5000.0), (4095.5, true));
        assert_eq!(T.saturate(-1e9), (-4095.5, true));
        let (v, clamped) = T.saturate(f32::NAN);
        assert!(v.is_nan() && !clamped);
        assert_eq!(T.saturate(f32::INFINITY), (f32::INFINITY, false));
        assert_eq!(T.saturate(f32::NEG_INFINITY), (f32::NEG_INFINITY, false));
        // A clamped value encodes; a non-finite one is out of range (sent
        // as "not available" under RangePolicy::Flag).
        assert!(T
            .encode(Some(T.saturate(5000.0).0), RangePolicy::Refuse)
            .is_ok());
        assert!(T.encode(Some(f32::INFINITY), RangePolicy::Refuse).is_err());
    }

    #[test]
    fn ranges() {
        assert_eq!(
            (T.raw_min(), T.raw_max(), T.raw_na()),
            (-8191, 8191, Some(-8192))
        );
        assert_eq!((T.min(), T.max()), (-4095.5, 4095.5));
    }

    #[test]
    fn read_write_sign_extends_and_keeps_neighbours() {
        let mut d = [0xFFu8; 8];
        T.write(&mut d, -5);
        assert_eq!(T.read(&d), -5);
        assert_eq!(d[0] & 0b111, 0b111);
        assert_eq!(d[2] & 0b1110_0000, 0b1110_0000);
        T.write(&mut d, 8191);
        assert_eq!(T.read(&d), 8191);
        assert_eq!(T.read(&d[..1]), T.read(&[d[0], 0]));
    }

    #[test]
    fn encode_rounds_refuses_and_flags() {
        assert_eq!(T.encode(Some(1.24), RangePolicy::Refuse), Ok(2));
        assert_eq!(T.encode(Some(-1.25), RangePolicy::Refuse), Ok(-3));
        assert_eq!(T.encode(Some(4095.5), RangePolicy::Refuse), Ok(8191));
        let err = Err(Error::OutOfRange(Field::Theta1));
        assert_eq!(T.encode(Some(4095.75), RangePolicy::Refuse), err);
        assert_eq!(T.encode(Some(f32::NAN), RangePolicy::Refuse), err);
        assert_eq!(T.encode(Some(-5000.0), RangePolicy::Flag), Ok(-8192));
        assert_eq!(T.encode(None, RangePolicy::Refuse), Ok(-8192));
        assert_eq!(T.decode(-8192), None);
        assert_eq!(T.decode(-3), Some(-1.5));
    }

    #[test]
    fn decimal_text_is_exact() {
        let mut s = String::new();
        for (sc, raw) in [
            (Scale::new(1, -4), -32767i64),
            (Scale::new(2, -2), 32767),
            (Scale::new(5, -1), 10),
            (Scale::new(1, 2), -3),
        ] {
            sc.write_physical(raw, &mut s).unwrap();
            s.push(' ');
        }
        assert_eq!(s, "-3.2767 655.34 5 -300 ");
    }
}
