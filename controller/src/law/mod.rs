//! The joint laws G_c1 (one file each), the force cascade G_c2 (docs/MODEL.md
//! section 7.3) and the limit (eq. 7).
//!
//! Per joint a law turns the tick's error `e = theta_d - theta` (and, if it
//! wants them, the rates and the joint's share of the ground load) into a
//! demand `u` ([`JointLaw`]). Then, for every law alike: force feedback off,
//! `tau_C = u`; on, `tau_C = u - K_c2 J(theta)^T F`, F the measured ground
//! force on the foot (world frame): `-J^T F` is the joint torque that
//! statically balances the ground load, and G_c2 = K_c2 sets how much of it
//! the force loop supplies. Then `tau_C` is clamped to `+-torque_max` and the
//! clamp reported (and told to the law, for its anti-windup).
//!
//! Adding a law: a file here with a type that implements [`JointLaw`], and
//! one line in the list `for_each_law` of `controller/src/config.rs` (its name and
//! type; its code on the bus is its place in the list). [`Law`], the
//! configuration key `controller.law`, the LAW parameter's value table in
//! the DBC, `hil`'s choices and the dispatch here follow from it.

use crate::config::{ConfigError, Law, LegConfig};
use crate::float::F;
use crate::kinematics::jacobian_f;
use nalgebra::Vector2;

pub mod fo;
pub mod pd;
pub mod pid;

/// What a joint's law is given each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointInput {
    /// The error `theta_d - theta` \[rad\].
    pub e: F,
    /// The planned joint rate theta_d_dot (eq. 4c) \[rad/s\].
    pub theta_d_dot: F,
    /// The measured rate: the backward difference of the last two fresh
    /// samples, 0 when this tick has none \[rad/s\].
    pub theta_dot: F,
    /// The joint's share of the ground load `(J^T F)_j` \[N m\] when the
    /// cascade is on (0 when it is off: it is not computed then).
    pub load: F,
}

impl JointInput {
    /// An input with error `e` \[rad\] and no rates or load (tests, tools).
    pub fn of_error(e: f32) -> Self {
        Self {
            e: F(e),
            theta_d_dot: F(0.0),
            theta_dot: F(0.0),
            load: F(0.0),
        }
    }
}

/// One joint's control law G_c1: a tick's input in, the demand `u` \[N m\] out.
pub trait JointLaw<const N: usize>: Sized {
    /// The law of joint `j` (0 hip, 1 knee) of a validated `cfg`.
    fn new(cfg: &LegConfig, j: usize) -> Result<Self, ConfigError>;
    /// This tick's demand `u` \[N m\].
    fn step(&mut self, x: &JointInput) -> F;
    /// After the cascade and the limit: the torque demanded and the one
    /// applied \[N m\] (different when clamped), for anti-windup.
    #[inline]
    fn limited(&mut self, _demanded: F, _applied: F) {}
    /// Forgets the history (at start and on recovery from a fault).
    fn reset(&mut self);
}

/// The dispatch over the laws of `for_each_law` (controller/src/config.rs).
macro_rules! law_dispatch {
    ($($(#[$doc:meta])* $kind:ident = $name:literal => $ty:ty,)+) => {
        /// One joint's law, whichever it is (inline: no heap, no vtable).
        #[derive(Debug, Clone, Copy, PartialEq)]
        enum AnyJoint<const N: usize> {
            $($kind($ty),)+
        }

        impl<const N: usize> AnyJoint<N> {
            fn new(law: Law, cfg: &LegConfig, j: usize) -> Result<Self, ConfigError> {
                Ok(match law {
                    $(Law::$kind => AnyJoint::$kind(<$ty as JointLaw<N>>::new(cfg, j)?),)+
                })
            }

            #[inline]
            fn step(&mut self, x: &JointInput) -> F {
                match self {
                    $(AnyJoint::$kind(l) => JointLaw::<N>::step(l, x),)+
                }
            }

            #[inline]
            fn limited(&mut self, demanded: F, applied: F) {
                match self {
                    $(AnyJoint::$kind(l) => JointLaw::<N>::limited(l, demanded, applied),)+
                }
            }

            fn reset(&mut self) {
                match self {
                    $(AnyJoint::$kind(l) => JointLaw::<N>::reset(l),)+
                }
            }
        }
    };
}

crate::config::for_each_law!(law_dispatch);

/// What the two-joint law is given each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegInput {
    /// theta_d \[rad\].
    pub theta_d: [f32; 2],
    /// theta_d_dot \[rad/s\].
    pub theta_d_dot: [f32; 2],
    /// The measured link angles \[rad\].
    pub theta: [f32; 2],
    /// The measured rates (see [`JointInput::theta_dot`]) \[rad/s\].
    pub theta_dot: [f32; 2],
    /// The ground force on the foot, world frame \[N\].
    pub force: [f32; 2],
}

/// The torque demand of one tick after the cascade and the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Torque {
    /// tau_C clamped to +-torque_max \[N m\].
    pub tau: [f32; 2],
    /// Whether joint j was clamped.
    pub saturated: [bool; 2],
}

/// The two-joint law of one leg: G_c1 per joint (the configured [`Law`]),
/// the optional G_c2 cascade, the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLaw<const N: usize> {
    joints: [AnyJoint<N>; 2],
    force_feedback: bool,
    k_c2: f32,
    torque_max: f32,
    links: [f32; 2],
}

impl<const N: usize> LegLaw<N> {
    /// The law of a validated `cfg` (its `law`, its gains).
    pub fn new(cfg: &LegConfig) -> Result<Self, ConfigError> {
        Ok(Self {
            joints: [
                AnyJoint::new(cfg.law, cfg, 0)?,
                AnyJoint::new(cfg.law, cfg, 1)?,
            ],
            force_feedback: cfg.force_feedback,
            k_c2: cfg.k_c2,
            torque_max: cfg.torque_max,
            links: cfg.link_lengths,
        })
    }

    /// One tick -> torque.
    #[inline]
    pub fn step(&mut self, x: &LegInput) -> Torque {
        let jtf = if self.force_feedback {
            let j = jacobian_f(Vector2::new(F(x.theta[0]), F(x.theta[1])), self.links);
            let force = Vector2::new(F(x.force[0]), F(x.force[1]));
            // (J^T F)_k = J_:k . F = J_1k F_1 + J_2k F_2 (nalgebra's
            // 2-vector dot multiplies and adds in that order and nothing
            // else; its J^T F product would multiply by alpha = 1 too).
            [j.column(0).dot(&force), j.column(1).dot(&force)]
        } else {
            [F(0.0); 2]
        };
        let mut out = Torque {
            tau: [0.0; 2],
            saturated: [false; 2],
        };
        for (k, (joint, load)) in self.joints.iter_mut().zip(jtf).enumerate() {
            let u = joint.step(&JointInput {
                e: F(x.theta_d[k]) - F(x.theta[k]),
                theta_d_dot: F(x.theta_d_dot[k]),
                theta_dot: F(x.theta_dot[k]),
                load,
            });
            let tau_c = if self.force_feedback {
                u - F(self.k_c2) * load
            } else {
                u
            };
            let (t, s) = clamp_f(tau_c, F(self.torque_max));
            joint.limited(tau_c, t);
            out.tau[k] = t.0;
            out.saturated[k] = s;
        }
        out
    }

    /// Clears both joints' history.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_law_has_a_name_and_its_code_round_trips() {
        assert_eq!(Law::ALL.len(), Law::NAMES.len());
        for (i, l) in Law::ALL.iter().enumerate() {
            assert_eq!(l.code() as usize, i);
            assert_eq!(Law::from_code(l.code()), Some(*l));
            assert_eq!(Law::parse(&l.name().to_uppercase()), Some(*l));
        }
        assert_eq!(Law::from_code(Law::ALL.len() as u8), None);
        assert_eq!(Law::parse("lqr"), None);
    }

    #[test]
    fn every_law_keeps_the_cascade_and_the_limit() {
        for law in Law::ALL {
            let mut cfg = LegConfig::paper_default(1, 6);
            cfg.law = *law;
            cfg.torque_max = 50.0;
            let mut on = LegLaw::<4>::new(&cfg).unwrap();
            cfg.force_feedback = false;
            let mut off = LegLaw::<4>::new(&cfg).unwrap();
            let x = LegInput {
                theta_d: [0.301, -1.2],
                theta_d_dot: [0.0; 2],
                theta: [0.3, -1.2],
                theta_dot: [0.0; 2],
                force: [0.0, 300.0],
            };
            let (a, b) = (on.step(&x), off.step(&x));
            // Off: the law alone, within the limit (K_p e = 1.5 N m at the
            // hip, and fo's first D^alpha of a 1 mrad step about 13 N m).
            assert!(
                !b.saturated[0] && b.tau[0] > 1.0 && b.tau[0] < 20.0,
                "{law:?}: {b:?}"
            );
            // On: 300 N of load moves the demand, and the limit holds it.
            assert_ne!(a.tau, b.tau, "{law:?}");
            assert!(a.tau.iter().all(|t| t.abs() <= 50.0), "{law:?}: {a:?}");
        }
    }

    #[test]
    fn a_pid_held_at_the_limit_leaves_it_as_soon_as_its_error_reverses() {
        let mut cfg = LegConfig::paper_default(1, 6);
        cfg.law = Law::Pid;
        cfg.force_feedback = false;
        cfg.gains[0].kp = 100.0;
        cfg.gains[0].ki = 2000.0;
        cfg.gains[0].kd = 0.0;
        cfg.torque_max = 20.0;
        let mut l = LegLaw::<4>::new(&cfg).unwrap();
        let mut x = LegInput {
            theta_d: [0.1, 0.0],
            theta_d_dot: [0.0; 2],
            theta: [0.0; 2],
            theta_dot: [0.0; 2],
            force: [0.0; 2],
        };
        // 1 s at +0.1 rad: clamped at 20 N m nearly all along (unlimited,
        // the integral would reach 200 N m).
        for _ in 0..2000 {
            assert!(l.step(&x).tau[0] <= 20.0);
        }
        x.theta_d[0] = -0.1;
        let t = l.step(&x);
        // K_p e = -10 N m against an integral held near 10 N m.
        assert!(t.tau[0] < 0.0 && t.tau[0] > -1.0, "{t:?}");
    }
}
