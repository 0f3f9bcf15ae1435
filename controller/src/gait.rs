//! Leg phases phi_i of the six gaits and support counting (MODEL.md section 3).
//!
//! `phi_i` in [0, 1) is the fraction of a cycle by which leg i's events
//! (lift-off and touchdown) follow leg 1's. Measured from leg 1's lift-off,
//! leg i is in transfer during `[phi_i, phi_i + 1 - beta)` (cycle fractions,
//! modulo 1) and in support for the rest of the cycle. Where t = 0 falls is
//! the time origin ([`lift_off_phase`], docs/MODEL.md section 3.5).

use crate::config::{Gait, TimeOrigin};

/// Fractional part F(x) in [0, 1).
#[inline]
pub fn frac(x: f32) -> f32 {
    let t = x as i32 as f32;
    let f = x - if t > x { t - 1.0 } else { t };
    if f >= 1.0 {
        0.0
    } else {
        f
    }
}

/// Phase phi_i of leg `leg` (1..=n_legs) in [0, 1) for the gait and duty factor (MODEL.md section 3 table).
pub fn leg_phase(gait: Gait, leg: u8, n_legs: u8, duty_factor: f32) -> f32 {
    let i = leg.saturating_sub(1);
    let m = (i / 2) as f32;
    let p = (n_legs / 2).max(1) as f32;
    let left = match gait {
        Gait::Wg => frac(m * duty_factor),
        Gait::Bw => frac(m * (1.0 - duty_factor)),
        Gait::Ephc => frac(-m / (2.0 * p)),
        Gait::Bephc => frac(m / (2.0 * p)),
        Gait::Epfc => frac(-m / p),
        Gait::Bepfc => frac(m / p),
    };
    if i.is_multiple_of(2) {
        left
    } else {
        frac(left + 0.5)
    }
}

/// The cycle fraction of t = 0 after which leg `leg` first lifts off, in
/// [0, 1): phi_i for `TimeOrigin::Liftoff`, F(phi_i + beta) for
/// `TimeOrigin::Touchdown` (leg 1 then lifts off at t = beta T, MODEL.md section 3.5).
pub fn lift_off_phase(
    gait: Gait,
    origin: TimeOrigin,
    leg: u8,
    n_legs: u8,
    duty_factor: f32,
) -> f32 {
    let phase = leg_phase(gait, leg, n_legs, duty_factor);
    match origin {
        // Untouched: the default walk keeps its bits.
        TimeOrigin::Liftoff => phase,
        TimeOrigin::Touchdown => frac(phase + origin.lift_off_shift(duty_factor)),
    }
}

/// Whether a leg with phase `phase` is in support at cycle fraction `w` (= t / T).
#[inline]
pub fn in_support_at(phase: f32, duty_factor: f32, w: f32) -> bool {
    frac(w - phase) >= 1.0 - duty_factor
}

/// Whether leg `leg` is in support at cycle fraction `w` (= t / T).
pub fn in_support(gait: Gait, leg: u8, n_legs: u8, duty_factor: f32, w: f32) -> bool {
    in_support_at(leg_phase(gait, leg, n_legs, duty_factor), duty_factor, w)
}

/// Number of feet in support at cycle fraction `w` (= t / T).
pub fn support_count(gait: Gait, n_legs: u8, duty_factor: f32, w: f32) -> u8 {
    (1..=n_legs)
        .filter(|&leg| in_support(gait, leg, n_legs, duty_factor, w))
        .count() as u8
}

/// Fewest feet in support over a cycle, counted in the middle of every interval between events.
pub fn min_support_count(gait: Gait, n_legs: u8, duty_factor: f32) -> u8 {
    let event = |k: u8| {
        let phase = leg_phase(gait, k / 2 + 1, n_legs, duty_factor);
        if k.is_multiple_of(2) {
            phase
        } else {
            frac(phase + 1.0 - duty_factor)
        }
    };
    let n_events = n_legs.saturating_mul(2);
    let mut min = n_legs;
    for e in 0..n_events {
        let start = event(e);
        let mut gap = 1.0f32;
        for f in 0..n_events {
            let d = frac(event(f) - start);
            if d > 1e-6 && d < gap {
                gap = d;
            }
        }
        let c = support_count(gait, n_legs, duty_factor, start + 0.5 * gap);
        min = min.min(c);
    }
    min
}
