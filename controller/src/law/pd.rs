//! A proportional-derivative law, `u = K_p e + K_d e'` with `e'` the
//! error's rate through a first-order low-pass at `f_c` (the Sensor angles
//! are quantised to 0.1 mrad: their plain difference at 2 kHz steps by
//! 0.2 rad/s).

use super::{JointInput, JointLaw};
use crate::config::{ConfigError, LegConfig};
use crate::float::F;

/// The error's rate, low-passed: `D(s) = s / (1 + s / w_c)` by backward
/// Euler, `y_k = g y_(k-1) + c (e_k - e_(k-1))` with `g = 1 / (1 + w_c T_s)`,
/// `c = w_c g` \[1/s\]; the first tick after a reset has no rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilteredRate {
    g: F,
    c: F,
    /// The last rate \[rad/s\].
    y: F,
    /// The last error \[rad\], once there is one.
    last: Option<F>,
}

impl FilteredRate {
    /// The filter of cutoff `cutoff_hz` sampled at `rate_hz`.
    pub fn new(cutoff_hz: f32, rate_hz: f32) -> Self {
        let w_ts = F(2.0 * core::f32::consts::PI) * F(cutoff_hz) / F(rate_hz);
        let g = F(1.0) / (F(1.0) + w_ts);
        Self {
            g,
            c: F(2.0 * core::f32::consts::PI) * F(cutoff_hz) * g,
            y: F(0.0),
            last: None,
        }
    }

    /// This tick's filtered rate of `e` \[rad\] -> \[rad/s\].
    #[inline]
    pub fn step(&mut self, e: F) -> F {
        if let Some(last) = self.last {
            self.y = self.g * self.y + self.c * (e - last);
        }
        self.last = Some(e);
        self.y
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.y = F(0.0);
        self.last = None;
    }
}

/// PD of one joint: `u = K_p e + K_d e'`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd {
    kp: F,
    kd: F,
    rate: FilteredRate,
}

impl<const N: usize> JointLaw<N> for Pd {
    fn new(cfg: &LegConfig, j: usize) -> Result<Self, ConfigError> {
        Ok(Self {
            kp: F(cfg.gains[j].kp),
            kd: F(cfg.gains[j].kd),
            rate: FilteredRate::new(cfg.d_cutoff_hz, cfg.control_rate_hz),
        })
    }

    #[inline]
    fn step(&mut self, x: &JointInput) -> F {
        self.kp * x.e + self.kd * self.rate.step(x.e)
    }

    fn reset(&mut self) {
        self.rate.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(e: f32) -> JointInput {
        JointInput::of_error(e)
    }

    #[test]
    fn a_ramp_settles_to_its_rate_and_a_reset_forgets_it() {
        let mut cfg = LegConfig::paper_default(1, 6);
        cfg.gains[0].kp = 100.0;
        cfg.gains[0].kd = 10.0;
        cfg.d_cutoff_hz = 50.0;
        let mut pd = <Pd as JointLaw<4>>::new(&cfg, 0).unwrap();
        // The first tick has no rate: only K_p e.
        assert_eq!(JointLaw::<4>::step(&mut pd, &input(0.01)).0, 1.0);
        // e = 0.01 + 0.5 rad/s * t: after 0.1 s (5 time constants of 3.2 ms
        // at 50 Hz: far more) the rate is 0.5 rad/s.
        let mut u = F(0.0);
        for k in 1..=200 {
            u = JointLaw::<4>::step(&mut pd, &input(0.01 + 0.5 * k as f32 / 2000.0));
        }
        let e = 0.01 + 0.5 * 0.1;
        assert!((u.0 - (100.0 * e + 10.0 * 0.5)).abs() < 1e-3, "u = {}", u.0);
        JointLaw::<4>::reset(&mut pd);
        assert_eq!(JointLaw::<4>::step(&mut pd, &input(0.02)).0, 2.0);
    }

    #[test]
    fn quantisation_steps_are_smoothed_by_the_filter() {
        // One 0.1 mrad step of the angle: an unfiltered difference at 2 kHz
        // is 0.2 rad/s for one tick; at 200 Hz the filter passes ~0.08.
        let mut f = FilteredRate::new(200.0, 2000.0);
        f.step(F(0.0));
        let y = f.step(F(1e-4)).0;
        assert!(y > 0.05 && y < 0.1, "{y}");
        assert!(f.step(F(1e-4)).0 < y, "then decays");
    }
}
