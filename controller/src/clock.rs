//! The gait clock: where in its cycle a leg is at control tick k, in exact
//! integer arithmetic (the time base of eq. 1-3, MODEL.md section 3).
//!
//! Tick k is at t = k / f_sc and a cycle lasts T = L_S / V_F, so at tick k
//! the leg is `u = k / D - phi_i` cycles past its first lift-off, with
//! `D = T f_sc` ticks per cycle. D is taken as the exact rational `p / q` of
//! the configuration's f32 values (every f32 is an integer times a power of
//! two), and `phi_i p` (the lift-off, in units of 1/q tick) is split once
//! into an integer and a fraction, so that
//!
//! ```text
//! (u + 1) p = (k q + base) + frac,    base an integer, frac in [0, 1]
//! lap = floor(u) + 1 = (k q + base) div p        (cycles begun, exact)
//! w   = u - floor(u) = ((k q + base) mod p + frac) / p
//! ```
//!
//! `lap` is exact and `w` carries only the f32 rounding of this one
//! expression (the nearest f32 when p < 2^24 and frac = 0; within 2^-22 in
//! general, `tests/clock.rs`) for every tick up to `u32::MAX`: nothing
//! accumulates, however long the run. The paper's
//! default cycle is a whole number of ticks (D = 2000, q = 1), where a tick
//! costs one 32-bit division; any other D takes 128-bit arithmetic.

use crate::float::F;
use core::num::{NonZeroU128, NonZeroU32, NonZeroU64};

/// The exact cycle position of a leg, tick by tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitClock {
    /// The cycle is `p / q` ticks (`p`, `q` coprime).
    p: NonZeroU64,
    /// See `p`.
    q: u64,
    /// `(p - lift-off) mod p`, the integer part (see the module doc).
    base: u64,
    /// Laps already begun at the origin of `base` (0 or 1).
    lap0: u32,
    /// The fraction of the lift-off offset, in [0, 1].
    frac: f32,
    /// `p` in f32.
    p_f32: f32,
    /// `p` when `q == 1` and `p <= u32::MAX / 2`: the tick needs only 32-bit integers.
    whole: Option<NonZeroU32>,
}

/// Where tick k lies: `lap` cycles have begun (lift-offs at or before k,
/// counting the first, cycle 0's, at t = phi_i T), `w` in [0, 1) of the current one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CyclePosition {
    /// floor(u) + 1, u = k / D - phi_i.
    pub lap: u32,
    /// u - floor(u) in [0, 1).
    pub w: f32,
}

impl GaitClock {
    /// The clock of a leg with phase `phase` (phi_i in [0, 1); taken modulo 1)
    /// for step length L_S, control rate f_sc and body velocity V_F (positive
    /// and finite, as `LegConfig::validate` ensures; other inputs give a clock
    /// of the nearest whole number of ticks instead of an exact one).
    pub fn new(step_length: f32, control_rate_hz: f32, body_velocity: f32, phase: f32) -> Self {
        let (p, q) = cycle_ratio(step_length, control_rate_hz, body_velocity)
            .unwrap_or_else(|| nearest_whole(step_length, control_rate_hz, body_velocity));
        let phase = crate::gait::frac(if phase.is_nan() { 0.0 } else { phase });
        let (a_int, a_rem, shift) = scaled(phase, p.get());
        // (u + 1) p = k q + p - a_int - a_rem / 2^shift, with a_int < p.
        let (b, frac) = if a_rem == 0 {
            (p.get() - a_int, 0.0)
        } else {
            (p.get() - a_int - 1, complement(a_rem, shift))
        };
        let whole = u32::try_from(p.get())
            .ok()
            .filter(|&p| q == 1 && p <= u32::MAX / 2)
            .and_then(NonZeroU32::new);
        GaitClock {
            p,
            q,
            base: b % p,
            lap0: (b / p) as u32,
            frac,
            p_f32: p.get() as f32,
            whole,
        }
    }

    /// The cycle length `(p, q)`: a cycle is exactly `p / q` ticks.
    pub fn cycle_ticks(&self) -> (u64, u64) {
        (self.p.get(), self.q)
    }

    /// The position at tick `tick`.
    #[inline]
    pub fn at(&self, tick: u32) -> CyclePosition {
        let (lap, r) = match self.whole {
            Some(p) => {
                // p, base < 2^31: no intermediate overflows.
                let (d, m) = (tick / p, tick % p + self.base as u32);
                match m.checked_sub(p.get()) {
                    Some(m) => (d + 1, F::from_u32(m)),
                    None => (d, F::from_u32(m)),
                }
            }
            None => {
                let n = u128::from(tick) * u128::from(self.q) + u128::from(self.base);
                let p = NonZeroU128::from(self.p);
                ((n / p) as u32, F((n % p) as u64 as f32))
            }
        };
        let lap = lap.wrapping_add(self.lap0);
        let w = (r + F(self.frac)) / F(self.p_f32);
        // Rounded up to a whole cycle: that is the next cycle's start.
        if w >= F(1.0) {
            CyclePosition {
                lap: lap.wrapping_add(1),
                w: 0.0,
            }
        } else {
            CyclePosition { lap, w: w.0 }
        }
    }
}

/// The fallback for inputs outside the validated ranges: the nearest whole
/// number of ticks in [2, 2^31].
fn nearest_whole(step_length: f32, control_rate_hz: f32, body_velocity: f32) -> (NonZeroU64, u64) {
    let d = step_length as f64 * control_rate_hz as f64 / body_velocity as f64;
    let d = if d.is_finite() { d + 0.5 } else { 2.0 };
    let d = (d as u64).clamp(2, 1 << 31);
    (NonZeroU64::new(d).unwrap_or(NonZeroU64::MIN), 1)
}

/// `x = m 2^e` with `m` odd, for finite x > 0.
fn dyadic(x: f32) -> Option<(u64, i32)> {
    if !(x.is_finite() && x > 0.0) {
        return None;
    }
    let bits = x.to_bits();
    let biased = ((bits >> 23) & 0xff) as i32;
    let fraction = u64::from(bits & 0x7f_ffff);
    let (m, e) = if biased == 0 {
        (fraction, -149)
    } else {
        (fraction | 0x80_0000, biased - 150)
    };
    let tz = m.trailing_zeros();
    Some((m >> tz, e + tz as i32))
}

/// gcd(a, b) for a, b > 0.
fn gcd(a: NonZeroU64, b: NonZeroU64) -> NonZeroU64 {
    let (mut a, mut b) = (a, b.get());
    while let Some(nb) = NonZeroU64::new(b) {
        (a, b) = (nb, a.get() % nb);
    }
    a
}

/// D = L_S f_sc / V_F as the reduced fraction p / q (`None` if it does not fit u64).
fn cycle_ratio(
    step_length: f32,
    control_rate_hz: f32,
    body_velocity: f32,
) -> Option<(NonZeroU64, u64)> {
    let (ml, el) = dyadic(step_length)?;
    let (mf, ef) = dyadic(control_rate_hz)?;
    let (mv, ev) = dyadic(body_velocity)?;
    // Odd, < 2^48 and < 2^24.
    let (num, den) = (ml.checked_mul(mf)?, NonZeroU64::new(mv)?);
    let g = gcd(NonZeroU64::new(num)?, den);
    let (num, den) = (num / g, den.get() / g);
    let pow2 = |m: u64, e: i32| -> Option<u64> {
        let e = u32::try_from(e).ok()?;
        (e < 64 && m.leading_zeros() > e).then(|| m << e)
    };
    let e = el + ef - ev;
    let (p, q) = if e >= 0 {
        (pow2(num, e)?, den)
    } else {
        (num, pow2(den, -e)?)
    };
    // A cycle of at least 2 ticks keeps `lap` within u32 (validate checks it too).
    NonZeroU64::new(p).filter(|_| p / 2 >= q).map(|p| (p, q))
}

/// `phase p` for phase in [0, 1): (integer part, remainder numerator, remainder shift),
/// the remainder being `rem / 2^shift` in [0, 1).
fn scaled(phase: f32, p: u64) -> (u64, u128, u32) {
    let Some((m, e)) = dyadic(phase) else {
        return (0, 0, 0);
    };
    let prod = u128::from(m) * u128::from(p); // < 2^24 2^64
                                              // phase < 1 with m odd, so e < 0.
    let shift = e.unsigned_abs();
    if shift >= 128 {
        return (0, prod, shift);
    }
    let int = (prod >> shift) as u64; // < p
    (int, prod & ((1u128 << shift) - 1), shift)
}

/// `1 - rem / 2^shift` rounded to f32, for 0 < rem < 2^shift.
fn complement(rem: u128, shift: u32) -> f32 {
    if shift >= 128 {
        // rem < 2^88: the complement is within 2^-40 of 1.
        return 1.0;
    }
    let n = (1u128 << shift) - rem;
    // n as f32 rounds once; the powers of two scale exactly (the result is >= 2^-88).
    let s1 = shift.min(64);
    let pow2 = |s: u32| f32::from_bits((127 - s) << 23);
    n as f32 * pow2(s1) * pow2(shift - s1)
}
