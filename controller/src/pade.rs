//! The \[N/N\] Pade approximant of (1 - x)^alpha (eq. 16, Table III), in f64.
//!
//! With x = z^-1, `(1 - z^-1)^alpha ~ A(z^-1) / B(z^-1)`, so that
//! `D^alpha ~ T_s^-alpha A(z^-1) / B(z^-1)`. The coefficients are the
//! terminating hypergeometric series `A(x) = 2F1(-N, -alpha - N; -2N; x)`,
//! `B(x) = 2F1(-N, alpha - N; -2N; x)`, computed by their term ratios in a
//! `const fn` (so a firmware may fold them at build time). For alpha = 1/2 and
//! N = 4 they are Table III exactly (every term is a dyadic rational).

/// Highest order [`pade`] computes.
pub const MAX_ORDER: usize = 16;

/// Why a Pade table could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PadeError {
    /// alpha must lie in the open interval (0, 1) (NaN is rejected too).
    Alpha {
        /// The value given.
        alpha: f64,
    },
    /// The order must lie in 1..=MAX_ORDER.
    Order {
        /// The value given.
        order: usize,
    },
}

impl core::fmt::Display for PadeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PadeError::Alpha { alpha } => write!(f, "alpha = {alpha} is outside (0, 1)"),
            PadeError::Order { order } => {
                write!(f, "order = {order} is outside 1..={MAX_ORDER}")
            }
        }
    }
}

/// Coefficients `a_0..=a_N`, `b_0..=b_N` (`a_0 = b_0 = 1`) of the \[N/N\] approximant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadeTable {
    order: usize,
    alpha: f64,
    a: [f64; MAX_ORDER + 1],
    b: [f64; MAX_ORDER + 1],
}

impl PadeTable {
    /// The order N.
    pub const fn order(&self) -> usize {
        self.order
    }
    /// The fractional order alpha.
    pub const fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Numerator coefficients `a_0..=a_N` of A(z^-1) (eq. 16).
    pub fn a(&self) -> &[f64] {
        self.a.get(..=self.order).unwrap_or(&[])
    }
    /// Denominator coefficients `b_0..=b_N` of B(z^-1) (eq. 16).
    pub fn b(&self) -> &[f64] {
        self.b.get(..=self.order).unwrap_or(&[])
    }
    /// The first `out.len()` Taylor coefficients of A(x)/B(x) (the filter's impulse response).
    pub fn series(&self, out: &mut [f64]) {
        for k in 0..out.len() {
            let mut c = if k <= self.order { self.a[k] } else { 0.0 };
            let jmax = if k < self.order { k } else { self.order };
            for j in 1..=jmax {
                c -= self.b[j] * out[k - j];
            }
            out[k] = c;
        }
    }
}

/// Computes the \[order/order\] Pade table of (1 - x)^alpha (eq. 16).
pub const fn pade(alpha: f64, order: usize) -> Result<PadeTable, PadeError> {
    // `!(a > 0 && a < 1)` also rejects NaN.
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(PadeError::Alpha { alpha });
    }
    if order == 0 || order > MAX_ORDER {
        return Err(PadeError::Order { order });
    }
    let n = order as f64;
    let mut a = [0.0; MAX_ORDER + 1];
    let mut b = [0.0; MAX_ORDER + 1];
    a[0] = 1.0;
    b[0] = 1.0;
    let mut k = 1;
    while k <= order {
        let j = (k - 1) as f64;
        let den = (-2.0 * n + j) * (k as f64);
        a[k] = a[k - 1] * ((-n + j) * (-alpha - n + j)) / den;
        b[k] = b[k - 1] * ((-n + j) * (alpha - n + j)) / den;
        k += 1;
    }
    Ok(PadeTable { order, alpha, a, b })
}

/// Const-generic form of [`pade`] for a filter of order `N`.
pub const fn pade_coefficients<const N: usize>(alpha: f64) -> Result<PadeTable, PadeError> {
    pade(alpha, N)
}

/// The first `out.len()` Taylor coefficients of (1 - x)^alpha (Grunwald-Letnikov weights, eq. 15b).
pub fn binomial_series(alpha: f64, out: &mut [f64]) {
    let mut g = 1.0;
    for (k, o) in out.iter_mut().enumerate() {
        if k > 0 {
            g *= (k as f64 - 1.0 - alpha) / k as f64;
        }
        *o = g;
    }
}
