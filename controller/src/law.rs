//! The joint law G_c1 (eq. 14, 16), the force cascade G_c2 (docs/MODEL.md section 7.3) and the limit (eq. 7).
//!
//! Per joint, `e = theta_d - theta` and `u = K_p e + K_alpha D^alpha e`.
//! Force feedback off: `tau_C = u`. On: `tau_C = u - K_c2 J(theta)^T F`,
//! F the measured ground force on the foot (world frame): `-J^T F` is the
//! joint torque that statically balances the ground load, and G_c2 = K_c2
//! sets how much of it the force loop supplies (docs/MODEL.md section 7.3). Then `tau_C` is clamped to
//! `+-torque_max` and the clamp is reported. The fractional filter sees only
//! `e`, never the clamped torque, so saturation cannot wind it up.

use crate::config::LegConfig;
use crate::float::F;
use crate::fo::FoDerivative;
use crate::kinematics::jacobian_f;
use crate::pade::PadeError;

/// G_c1 of one joint: K_p + K_alpha D^alpha (eq. 14), with D^alpha of Pade order `N` (eq. 16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLaw<const N: usize> {
    kp: f32,
    k_alpha: f32,
    d_alpha: FoDerivative<N>,
}

impl<const N: usize> JointLaw<N> {
    /// G_c1 with gains `kp`, `k_alpha`, order `alpha`, sampled every `ts` seconds.
    pub fn new(kp: f32, k_alpha: f32, alpha: f32, ts: f32) -> Result<Self, PadeError> {
        Ok(Self {
            kp,
            k_alpha,
            d_alpha: FoDerivative::new(alpha as f64, ts as f64)?,
        })
    }

    /// `u = K_p e + K_alpha D^alpha e` for this tick's error `e` \[rad\] -> \[N m\].
    #[inline]
    pub fn step(&mut self, e: f32) -> f32 {
        self.step_f(F(e)).0
    }

    /// [`JointLaw::step`] in [`F`] arithmetic.
    #[inline]
    fn step_f(&mut self, e: F) -> F {
        F(self.kp) * e + F(self.k_alpha) * self.d_alpha.step_f(e)
    }

    /// Clears the filter history.
    pub fn reset(&mut self) {
        self.d_alpha.reset();
    }
}

/// The torque demand of one tick after the cascade and the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Torque {
    /// tau_C clamped to +-torque_max \[N m\].
    pub tau: [f32; 2],
    /// Whether joint j was clamped.
    pub saturated: [bool; 2],
}

/// The two-joint law of one leg: G_c1 per joint, optional G_c2 cascade, limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLaw<const N: usize> {
    joints: [JointLaw<N>; 2],
    force_feedback: bool,
    k_c2: f32,
    torque_max: f32,
    links: [f32; 2],
}

impl<const N: usize> LegLaw<N> {
    /// The law of `cfg` (gains of Table IV by default).
    pub fn new(cfg: &LegConfig) -> Result<Self, PadeError> {
        let ts = 1.0 / cfg.control_rate_hz;
        let g = &cfg.gains;
        Ok(Self {
            joints: [
                JointLaw::new(g[0].kp, g[0].k_alpha, g[0].alpha, ts)?,
                JointLaw::new(g[1].kp, g[1].k_alpha, g[1].alpha, ts)?,
            ],
            force_feedback: cfg.force_feedback,
            k_c2: cfg.k_c2,
            torque_max: cfg.torque_max,
            links: cfg.link_lengths,
        })
    }

    /// One tick: `theta_d`, `theta` \[rad\], ground force on the foot `force` \[N\] -> torque.
    #[inline]
    pub fn step(&mut self, theta_d: [f32; 2], theta: [f32; 2], force: [f32; 2]) -> Torque {
        let u = [
            self.joints[0].step_f(F(theta_d[0]) - F(theta[0])),
            self.joints[1].step_f(F(theta_d[1]) - F(theta[1])),
        ];
        let tau_c = if self.force_feedback {
            let j = jacobian_f([F(theta[0]), F(theta[1])], self.links);
            let force = [F(force[0]), F(force[1])];
            // (J^T F)_k = sum_r J[r][k] F_r.
            let jtf = [
                j[0][0] * force[0] + j[1][0] * force[1],
                j[0][1] * force[0] + j[1][1] * force[1],
            ];
            let k_c2 = F(self.k_c2);
            [u[0] - k_c2 * jtf[0], u[1] - k_c2 * jtf[1]]
        } else {
            u
        };
        let (t0, s0) = clamp_f(tau_c[0], F(self.torque_max));
        let (t1, s1) = clamp_f(tau_c[1], F(self.torque_max));
        Torque {
            tau: [t0.0, t1.0],
            saturated: [s0, s1],
        }
    }

    /// Clears both filters.
    pub fn reset(&mut self) {
        self.joints[0].reset();
        self.joints[1].reset();
    }
}

/// Eq. (7): clamp to +-max, reporting whether it clamped (NaN clamps to 0 and reports).
#[inline]
pub fn clamp(tau: f32, max: f32) -> (f32, bool) {
    let (t, s) = clamp_f(F(tau), F(max));
    (t.0, s)
}

/// [`clamp`] in [`F`] arithmetic.
#[inline]
pub(crate) fn clamp_f(tau: F, max: F) -> (F, bool) {
    if tau > max {
        (max, true)
    } else if tau < -max {
        (-max, true)
    } else if tau.is_nan() {
        (F(0.0), true)
    } else {
        (tau, false)
    }
}
