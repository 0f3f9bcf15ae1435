//! The paper's joint law: G_c1 = K_p + K_alpha D^alpha (eq. 14), with the
//! fractional derivative D^alpha of Pade order `N` (eq. 16).

use super::{JointInput, JointLaw};
use crate::config::{ConfigError, ConfigField, LegConfig};
use crate::float::F;
use crate::fo::FoDerivative;
use crate::pade::{PadeError, MAX_ORDER};

/// G_c1 of one joint: `u = K_p e + K_alpha D^alpha e` (eq. 14, 16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoPd<const N: usize> {
    kp: f32,
    k_alpha: f32,
    d_alpha: FoDerivative<N>,
}

impl<const N: usize> FoPd<N> {
    /// G_c1 with gains `kp`, `k_alpha`, order `alpha`, sampled every `ts` seconds.
    pub fn with_gains(kp: f32, k_alpha: f32, alpha: f32, ts: f32) -> Result<Self, PadeError> {
        Ok(Self {
            kp,
            k_alpha,
            d_alpha: FoDerivative::new(alpha as f64, ts as f64)?,
        })
    }

    /// `u = K_p e + K_alpha D^alpha e` for this tick's error `e` \[rad\] -> \[N m\].
    #[inline]
    pub fn step_e(&mut self, e: F) -> F {
        F(self.kp) * e + F(self.k_alpha) * self.d_alpha.step_f(e)
    }
}

impl<const N: usize> JointLaw<N> for FoPd<N> {
    fn new(cfg: &LegConfig, j: usize) -> Result<Self, ConfigError> {
        let g = &cfg.gains[j];
        Self::with_gains(g.kp, g.k_alpha, g.alpha, 1.0 / cfg.control_rate_hz).map_err(|e| match e {
            PadeError::Order { order } => ConfigError::OutOfRange {
                field: ConfigField::PadeOrder,
                value: order as f32,
                min: 1.0,
                max: MAX_ORDER as f32,
            },
            PadeError::Alpha { alpha } => ConfigError::OutOfRange {
                field: ConfigField::Alpha(j as u8),
                value: alpha as f32,
                min: 0.0,
                max: 1.0,
            },
        })
    }

    #[inline]
    fn step(&mut self, x: &JointInput) -> F {
        self.step_e(x.e)
    }

    fn reset(&mut self) {
        self.d_alpha.reset();
    }
}
