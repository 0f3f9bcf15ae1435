//! Shortest round-trip decimal text of a float, laid out exactly as Rust's
//! `Display` lays it out (`{x}`: positional, never an exponent, no trailing
//! `.0`, `-0` for negative zero), but several times faster.
//!
//! `ticks.csv` holds about 180 floats per row, and `std`'s formatter
//! (Grisu with a Dragon fallback) was the largest single cost of a lockstep
//! run. `zmij` (Schubfach) finds the same shortest, closest digits; this
//! module only moves its decimal point, with two exceptions:
//! - a tie (the exact value halfway between the two closest shortest
//!   candidates): `std` takes the larger magnitude, zmij the even digit
//!   (or, at a power of two, the lower). A tie needs an exact binary value `m 2^e` (`m` odd, `e < 0`) with exactly
//!   one fractional digit more than the shortest text (it has `-e`, the last
//!   a 5); that is detected exactly from the bits and the upper candidate is
//!   written from the exact integer `m 5^-e`. Ties are common in the log:
//!   every f32 widened to f64 (the bus-quantised torques) has about 17
//!   significant digits.
//! - whole numbers are written from the integer itself.
//!
//! The tests compare the text with `format!("{x}")` over millions of values,
//! ties included, so `log_sha256` is unchanged.

use std::fmt::Write as _;

/// A float that `zmij` can print (f32 or f64).
pub trait Shortest: zmij::Float + std::fmt::Display + Copy {
    /// Whether the value is neither infinite nor NaN.
    fn finite(self) -> bool;
    /// `|x| = m 2^e` with `m` odd: `(m, e)` (`x` finite, non-zero).
    fn odd_parts(self) -> (u64, i32);
    /// Whether `|x|` is below `2^(mantissa bits + 1)`, where every integer
    /// is representable and its shortest text is the integer itself.
    fn exact_integers(self) -> bool;
    /// Whether `|x|` is well inside the range zmij writes without an
    /// exponent (decimal exponents -5..=15 for f64, -6..=12 for f32; the
    /// tests against `format!` would catch a zmij that changed them).
    fn positional(self) -> bool;
    /// The sign bit (set for `-0`).
    fn negative(self) -> bool;
}

/// Above this many binary places (`x = m 2^-k`, `k > 24`) a value in the
/// positional range cannot be a tie: there it has at most 21 fractional
/// digits (17 significant ones after at most four zeros), and a tie needs
/// `k` = fractional digits + 1.
const MAX_TIE_PLACES: i32 = 24;

/// Shifts the trailing zero bits of `m` into the exponent.
fn odd(m: u64, e: i32) -> (u64, i32) {
    if m == 0 {
        return (0, e);
    }
    let z = m.trailing_zeros();
    (m >> z, e + z as i32)
}

impl Shortest for f64 {
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn odd_parts(self) -> (u64, i32) {
        let b = self.to_bits();
        let field = ((b >> 52) & 0x7ff) as i32;
        let frac = b & ((1 << 52) - 1);
        match field {
            0 => odd(frac, -1074),
            _ => odd(frac | 1 << 52, field - 1075),
        }
    }
    fn exact_integers(self) -> bool {
        self.abs() < 9_007_199_254_740_992.0
    }
    fn positional(self) -> bool {
        (1e-4..1e15).contains(&self.abs())
    }
    fn negative(self) -> bool {
        self.is_sign_negative()
    }
}

impl Shortest for f32 {
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn odd_parts(self) -> (u64, i32) {
        let b = u64::from(self.to_bits());
        let field = ((b >> 23) & 0xff) as i32;
        let frac = b & ((1 << 23) - 1);
        match field {
            0 => odd(frac, -149),
            _ => odd(frac | 1 << 23, field - 150),
        }
    }
    fn exact_integers(self) -> bool {
        self.abs() < 16_777_216.0
    }
    fn positional(self) -> bool {
        (1e-4..1e12).contains(&self.abs())
    }
    fn negative(self) -> bool {
        self.is_sign_negative()
    }
}

/// Appends `x` to `out` as `format!("{x}")` would.
pub fn push<F: Shortest>(out: &mut String, x: F) {
    if !x.finite() {
        let _ = write!(out, "{x}");
        return;
    }
    let (m, e) = x.odd_parts();
    if e >= 0 || m == 0 {
        // Zero and whole numbers, written from the integer.
        if m != 0 && !x.exact_integers() {
            // Beyond 2^53 (2^24): rare enough for std.
            let _ = write!(out, "{x}");
            return;
        }
        if x.negative() {
            out.push('-');
        }
        out.push_str(itoa::Buffer::new().format(m << e.max(0)));
        return;
    }
    let mut buf = zmij::Buffer::new();
    let text = buf.format_finite(x);
    // Most values: too many binary places for a tie, and in zmij's
    // positional range, so its text is already `Display`'s.
    if e < -MAX_TIE_PLACES && x.positional() {
        out.push_str(text);
        return;
    }
    let (neg, body) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    if neg {
        out.push('-');
    }
    // One pass over the (at most 25) bytes: where the point is, and whether
    // zmij chose exponent notation.
    let (mut dot, mut exponent) = (body.len(), false);
    for (i, &c) in body.as_bytes().iter().enumerate() {
        if c == b'.' {
            dot = i;
        } else if c == b'e' {
            exponent = true;
            break;
        }
    }
    let digits = exponent.then(|| Digits::of(body));
    let frac = match &digits {
        Some(d) => (d.n - d.point).max(0),
        None => body.len().saturating_sub(dot + 1) as i32,
    };
    if -e == frac + 1 {
        if let Some(upper) = tie_upper(m, -e) {
            push_scaled(out, upper, frac as usize);
            return;
        }
    }
    match digits {
        Some(d) => d.positional(out),
        None => out.push_str(body),
    }
}

/// The upper of the two tied candidates for `m 2^-k`, in units of
/// `10^-(k-1)`: the exact value times `10^k` is `m 5^k` (last digit 5).
fn tie_upper(m: u64, k: i32) -> Option<u128> {
    let mut n = u128::from(m);
    for _ in 0..k {
        n = n.checked_mul(5)?;
    }
    Some(n / 10 + 1)
}

/// Writes `v 10^-frac` in positional notation.
fn push_scaled(out: &mut String, v: u128, frac: usize) {
    let mut buf = itoa::Buffer::new();
    let digits = buf.format(v);
    if digits.len() <= frac {
        out.push_str("0.");
        (digits.len()..frac).for_each(|_| out.push('0'));
        out.push_str(digits);
    } else {
        let (a, b) = digits.split_at(digits.len() - frac);
        out.push_str(a);
        if !b.is_empty() {
            out.push('.');
            out.push_str(b);
        }
    }
}

/// The significant digits of zmij's text: value = 0.DIGITS * 10^point.
struct Digits {
    /// The digits, ASCII, without leading or trailing zeros.
    d: [u8; 24],
    /// How many of `d` are used.
    n: i32,
    /// Where the decimal point sits relative to the first digit.
    point: i32,
}

impl Digits {
    /// Reads exponent forms such as `1.234e+33` or `1e-07`.
    fn of(text: &str) -> Self {
        let (mantissa, exp) = match text.split_once('e') {
            Some((m, e)) => (m, e.trim_start_matches('+').parse::<i32>().unwrap_or(0)),
            None => (text, 0),
        };
        let int_len = mantissa.find('.').unwrap_or(mantissa.len()) as i32;
        let mut d = [0u8; 24];
        let (mut n, mut lead, mut seen) = (0usize, 0i32, false);
        for &c in mantissa.as_bytes() {
            if c == b'.' {
                continue;
            }
            if !seen && c == b'0' {
                lead += 1;
                continue;
            }
            seen = true;
            if n < d.len() {
                d[n] = c;
                n += 1;
            }
        }
        while n > 0 && d[n - 1] == b'0' {
            n -= 1;
        }
        Self {
            d,
            n: n as i32,
            point: int_len + exp - lead,
        }
    }

    /// Writes the digits in positional notation (no exponent).
    fn positional(&self, out: &mut String) {
        let digits = &self.d[..self.n as usize];
        // Every byte is an ASCII digit, so this never fails.
        let text = std::str::from_utf8(digits).unwrap_or("");
        let zeros = |out: &mut String, k: i32| (0..k).for_each(|_| out.push('0'));
        if self.point <= 0 {
            out.push_str("0.");
            zeros(out, -self.point);
            out.push_str(text);
        } else if self.point >= self.n {
            out.push_str(text);
            zeros(out, self.point - self.n);
        } else {
            let (a, b) = text.split_at(self.point as usize);
            out.push_str(a);
            out.push('.');
            out.push_str(b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same<F: Shortest>(x: F) {
        let mut s = String::new();
        push(&mut s, x);
        assert_eq!(s, format!("{x}"), "formatting {x}");
    }

    /// xorshift64*: a fixed sequence of bit patterns.
    fn bits(n: usize) -> impl Iterator<Item = u64> {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        (0..n).map(move |_| {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            s.wrapping_mul(0x2545_f491_4f6c_dd1d)
        })
    }

    #[test]
    fn special_values_match_display() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            100.0,
            1e21,
            1e22,
            1e23,
            1e-7,
            123.456,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            2.964072188249304,
            0.895,
        ] {
            same(x);
            same(x as f32);
        }
        // Powers of two take zmij's own branch; and their neighbours, and
        // the ends of the exact-integer range.
        for e in -149..=127 {
            let x = 2f32.powi(e);
            for y in [x, x.next_up(), x.next_down()] {
                same(y);
                same(-y);
                same(f64::from(y));
            }
        }
        for e in -1074..=1023 {
            let x = 2f64.powi(e);
            for y in [x, x.next_up(), x.next_down()] {
                same(y);
                same(-y);
            }
        }
        for x in [
            9_007_199_254_740_991.0,
            9_007_199_254_740_992.0,
            9_007_199_254_740_994.0,
        ] {
            same(x);
        }
        for x in [16_777_215.0f32, 16_777_216.0, 16_777_218.0] {
            same(x);
        }
        for e in -330..310 {
            same(10f64.powi(e));
            same(-(2f64.powi(e / 2)));
        }
    }

    #[test]
    fn random_bit_patterns_match_display() {
        for b in bits(300_000) {
            same(f64::from_bits(b));
            same(f32::from_bits(b as u32));
            same(f32::from_bits((b >> 32) as u32));
        }
    }

    #[test]
    fn fast_path_edges_match_display() {
        // Around the ends of the range written straight from zmij's text,
        // and values with few binary places (ties possible) in every decade.
        for x in [1e-4, 1e-5, 1e12, 1e15, 1e16, 9.999_999_999_999_999e14] {
            for y in [x, f64::next_up(x), f64::next_down(x)] {
                same(y);
                same(-y);
                same(y as f32);
                same(f64::from(y as f32));
            }
        }
        for (i, b) in bits(200_000).enumerate() {
            let decade = (i % 30) as i32 - 10;
            let scale = 10f64.powi(decade);
            let x = (b >> 11) as f64 / (1u64 << 53) as f64 * scale;
            same(x);
            same(x as f32);
            same(f64::from(x as f32));
            // Few binary places: k = 1..=40.
            let k = (b % 40) as i32 + 1;
            let y = ((b >> 40) as f64) * 2f64.powi(-k);
            same(y);
            same(-y);
        }
    }

    #[test]
    fn ties_match_display() {
        // Every f32 widened to f64 is a candidate for a tie in the f64 text.
        let mut ties = 0;
        for b in bits(300_000) {
            let x = f32::from_bits(b as u32);
            let (m, e) = f64::from(x).odd_parts();
            let text = format!("{}", f64::from(x));
            let frac = text.find('.').map_or(0, |p| text.len() - p - 1) as i32;
            ties += usize::from(x.is_finite() && m > 0 && -e == frac + 1);
            same(f64::from(x));
        }
        assert!(ties > 1_000, "only {ties} ties exercised");
    }

    #[test]
    fn values_of_the_log_scale_match_display() {
        // Plant-like magnitudes: angles, forces, energies, quantised torques.
        for (i, b) in bits(300_000).enumerate() {
            let u = (b >> 11) as f64 / (1u64 << 53) as f64;
            let scale = 10f64.powi((i % 12) as i32 - 6);
            same((u - 0.5) * scale);
            same(((u - 0.5) * 4000.0).round() / 100.0);
            same(((u - 0.5) * scale) as f32);
        }
    }
}
