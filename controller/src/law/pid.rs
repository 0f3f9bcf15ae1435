//! A PID law, `u = K_p e + K_i integral(e) + K_d e'`, with the PD's filtered
//! rate and conditional integration against wind-up: a tick whose demand
//! the limit (or the cascade) clamped keeps no integration that pushed
//! further into the limit.

use super::pd::FilteredRate;
use super::{JointInput, JointLaw};
use crate::config::{ConfigError, LegConfig};
use crate::float::F;

/// PID of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    kp: F,
    kd: F,
    /// `K_i T_s` \[N m/rad\]: the integral is kept as a torque.
    ki_ts: F,
    /// `K_i` times the error's integral \[N m\] (backward Euler).
    integral: F,
    /// What this tick added to it \[N m\] (undone if it wound up).
    added: F,
    rate: FilteredRate,
}

impl<const N: usize> JointLaw<N> for Pid {
    fn new(cfg: &LegConfig, j: usize) -> Result<Self, ConfigError> {
        let g = &cfg.gains[j];
        Ok(Self {
            kp: F(g.kp),
            kd: F(g.kd),
            ki_ts: F(g.ki) / F(cfg.control_rate_hz),
            integral: F(0.0),
            added: F(0.0),
            rate: FilteredRate::new(cfg.d_cutoff_hz, cfg.control_rate_hz),
        })
    }

    #[inline]
    fn step(&mut self, x: &JointInput) -> F {
        self.added = self.ki_ts * x.e;
        self.integral += self.added;
        self.kp * x.e + self.integral + self.kd * self.rate.step(x.e)
    }

    #[inline]
    fn limited(&mut self, demanded: F, applied: F) {
        // Clamped, and this tick's integration pointed beyond the limit.
        let over = demanded - applied;
        if (over > F(0.0) && self.added > F(0.0)) || (over < F(0.0) && self.added < F(0.0)) {
            self.integral = self.integral - self.added;
        }
    }

    fn reset(&mut self) {
        self.integral = F(0.0);
        self.added = F(0.0);
        self.rate.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(e: f32) -> JointInput {
        JointInput::of_error(e)
    }

    fn pid() -> Pid {
        let mut cfg = LegConfig::paper_default(1, 6);
        cfg.gains[0].kp = 100.0;
        cfg.gains[0].kd = 0.0;
        cfg.gains[0].ki = 2000.0;
        <Pid as JointLaw<4>>::new(&cfg, 0).unwrap()
    }

    #[test]
    fn the_integral_grows_under_a_constant_error_and_stops_at_the_limit() {
        let mut free = pid();
        let mut held = pid();
        let (e, limit) = (0.1f32, F(20.0));
        for _ in 0..2000 {
            let u = JointLaw::<4>::step(&mut free, &input(e));
            JointLaw::<4>::limited(&mut free, u, u);
            let u = JointLaw::<4>::step(&mut held, &input(e));
            let applied = if u > limit { limit } else { u };
            JointLaw::<4>::limited(&mut held, u, applied);
        }
        // Unlimited: K_p e + K_i e t = 10 + 2000 * 0.1 * 1 s = 210 N m.
        let u = JointLaw::<4>::step(&mut free, &input(e)).0;
        assert!((u - 210.1).abs() < 0.1, "{u}");
        // Limited at 20 N m: the integral stopped where the demand reached
        // the limit (10 N m of it), not at 200 N m.
        let u = JointLaw::<4>::step(&mut held, &input(e)).0;
        assert!((u - 20.0).abs() < 0.2, "{u}");
        // And the error reversed pulls the demand off the limit at once.
        let u = JointLaw::<4>::step(&mut held, &input(-e)).0;
        assert!(u < 0.0, "{u}");
    }
}
