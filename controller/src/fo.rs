//! The discrete fractional derivative `D^alpha ~ T_s^-alpha A(z^-1)/B(z^-1)` (eq. 16).
//!
//! Direct form I over a fixed-size ring of the last `N` inputs and outputs.
//! The filter is a stable linear filter of its input only (the controller
//! never feeds the saturated torque back into it), so saturation cannot make
//! it wind up or blow up. Its poles are the inverses of the zeros of B(x),
//! which for (1 - x)^alpha with 0 < alpha < 1 lie on the branch cut x > 1,
//! so every pole is real and in (0, 1); `tests/fo.rs` checks this in f32 for
//! orders 1..=8 over a grid of alpha.

use crate::float::F;
use crate::pade::{pade, PadeError};

/// State and coefficients of one `D^alpha` filter of Pade order `N` (eq. 16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoDerivative<const N: usize> {
    /// `T_s^-alpha a_0`.
    a0: f32,
    /// `T_s^-alpha a_1..=a_N`.
    a: [f32; N],
    /// `b_1..=b_N` (`b_0 = 1`).
    b: [f32; N],
    /// Ring of past inputs `x[k-1..=k-N]`.
    x: [f32; N],
    /// Ring of past outputs `y[k-1..=k-N]`.
    y: [f32; N],
    /// Ring slot of the most recent sample.
    head: usize,
}

impl<const N: usize> FoDerivative<N> {
    /// A filter for `D^alpha` sampled every `ts` seconds, at rest.
    pub fn new(alpha: f64, ts: f64) -> Result<Self, PadeError> {
        let table = pade(alpha, N)?;
        let scale = libm_free_pow(ts, -alpha);
        let mut a = [0.0; N];
        let mut b = [0.0; N];
        let (ta, tb) = (table.a(), table.b());
        for k in 0..N {
            a[k] = (scale * ta.get(k + 1).copied().unwrap_or(0.0)) as f32;
            b[k] = tb.get(k + 1).copied().unwrap_or(0.0) as f32;
        }
        Ok(Self {
            a0: scale as f32,
            a,
            b,
            x: [0.0; N],
            y: [0.0; N],
            head: 0,
        })
    }

    /// Clears the history (the filter at rest).
    pub fn reset(&mut self) {
        self.x = [0.0; N];
        self.y = [0.0; N];
        self.head = 0;
    }

    /// Feeds one sample and returns `D^alpha` of the input at this tick.
    #[inline]
    pub fn step(&mut self, input: f32) -> f32 {
        self.step_f(F(input)).0
    }

    /// [`FoDerivative::step`] in [`F`] arithmetic (eq. 16, direct form I).
    #[inline]
    pub(crate) fn step_f(&mut self, input: F) -> F {
        let mut acc = F(self.a0) * input;
        // `head < N` always; `get` keeps the bounds check free of a panic path.
        let mut idx = self.head;
        for k in 0..N {
            let (x, y) = match (self.x.get(idx), self.y.get(idx)) {
                (Some(&x), Some(&y)) => (F(x), F(y)),
                _ => (F(0.0), F(0.0)),
            };
            acc = acc + (F(self.a[k]) * x - F(self.b[k]) * y);
            idx = if idx == 0 { N - 1 } else { idx - 1 };
        }
        self.head = if self.head + 1 >= N { 0 } else { self.head + 1 };
        if let (Some(x), Some(y)) = (self.x.get_mut(self.head), self.y.get_mut(self.head)) {
            *x = input.0;
            *y = acc.0;
        }
        acc
    }
}

/// `base^exp` for `base > 0` in f64 without libm: exp2(exp * log2(base)).
fn libm_free_pow(base: f64, exp: f64) -> f64 {
    exp2(exp * log2(base))
}

/// log2(x) for finite x > 0: exponent from the bits, mantissa by an atanh series.
fn log2(x: f64) -> f64 {
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    // m in [1, 2): ln m = 2 atanh((m - 1)/(m + 1)), |s| <= 1/3.
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut term = s;
    let mut sum = 0.0;
    let mut k = 1.0;
    while k < 60.0 {
        sum += term / k;
        term *= s2;
        k += 2.0;
    }
    e as f64 + 2.0 * sum * core::f64::consts::LOG2_E
}

/// 2^y for |y| < 1000: integer part into the exponent, fraction by a Taylor series.
fn exp2(y: f64) -> f64 {
    let n = if y >= 0.0 { y as i64 } else { y as i64 - 1 };
    let f = (y - n as f64) * core::f64::consts::LN_2; // in [0, ln 2)
    let mut term = 1.0;
    let mut sum = 1.0;
    let mut k = 1.0;
    while k < 30.0 {
        term *= f / k;
        sum += term;
        k += 1.0;
    }
    let n = n.clamp(-1022, 1023);
    sum * f64::from_bits(((n + 1023) as u64) << 52)
}

#[cfg(test)]
mod tests {
    #[test]
    fn pow_matches_std() {
        extern crate std;
        for &(b, e) in &[(0.0005, -0.5), (0.0005, -0.1), (0.0005, -0.99), (3.7, 2.2)] {
            let got = super::libm_free_pow(b, e);
            let want = std::primitive::f64::powf(b, e);
            assert!((got / want - 1.0).abs() < 1e-13, "{b}^{e}: {got} vs {want}");
        }
    }
}
