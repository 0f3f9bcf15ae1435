//! The planner: hip (3), foot transfer (1a/1b) and support (2) references (MODEL.md section 3).
//!
//! Time base (docs/MODEL.md section 8): tick k is at t = k / f_sc; leg i lifts off at
//! `t = phi_i T (mod T)`, or `(phi_i + beta) T (mod T)` when t = 0 is leg 1's
//! touchdown (section 3.5), and touches down `t_T = (1 - beta) T` later. During
//! support the foot stays where it touched down, placed so that the hip
//! passes over it (plus the offset O_i) at mid-stance. A tick's cycle and
//! the fraction of it come from the exact integer [`GaitClock`], so a long
//! run loses no precision in the phase, and the tick needs no f64 (software
//! on the Cortex-M4F); the foot-hip vector [`LegPlan::d`] is formed from
//! cycle-local quantities in f32.

use crate::clock::GaitClock;
use crate::config::{LegConfig, Trajectory};
use crate::float::F;
use crate::gait::lift_off_phase;
use crate::math::sin_cos_f;
use core::f32::consts::PI;

/// Position, velocity and acceleration of a point, world frame (x forward, y up) \[m, m/s, m/s^2\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pva {
    /// Position \[m\].
    pub p: [f32; 2],
    /// Velocity \[m/s\].
    pub v: [f32; 2],
    /// Acceleration \[m/s^2\].
    pub a: [f32; 2],
}

/// Whether the foot is on the ground (support) or in the air (transfer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Foot on the ground, eq. (2).
    Support,
    /// Foot in the air, eq. (1a) or (1b).
    Transfer,
}

/// The planned state of one leg at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPlan {
    /// Hip reference P_Hd, eq. (3).
    pub hip: Pva,
    /// Foot reference P_Fd, eq. (1-2).
    pub foot: Pva,
    /// Foot minus hip, the input of inverse kinematics (the negative of the paper's P_d, eq. 4a), computed without absolute-position rounding.
    pub d: Pva,
    /// Support or transfer.
    pub phase: Phase,
}

/// The reference generator of one leg (eq. 1-3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Planner {
    trajectory: Trajectory,
    /// The exact cycle position of a tick.
    clock: GaitClock,
    /// The cycle fraction of t = 0 after which the leg first lifts off: phi_i, shifted by the time origin (MODEL.md section 3.5).
    phase: f32,
    /// Cycles per second, V_F / L_S (for [`Planner::at`] only).
    cycles_per_second: f64,
    /// Hip x at the leg's first lift-off, t = phi_i T: x_H(0) + L_S phi_i \[m\] (eq. 3).
    hip_x_lift: f32,
    /// Foot x at a lift-off minus hip x at it: O_i - L_S beta / 2 \[m\] (eq. 2).
    foot_x_lift: f32,
    duty_factor: f32,
    step_length: f32,
    body_height: f32,
    foot_clearance: f32,
    body_velocity: f32,
    foot_offset: f32,
    /// The products and quotients of configuration values in eq. 1a/1b, in
    /// the order the equations are evaluated (so the tick gets the same bits
    /// as evaluating them in full).
    k: TransferCoefficients,
}

/// Eq. 1a/1b's factors that depend on the configuration alone, each
/// rounded to f32 as the equations' left-to-right evaluation rounds it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TransferCoefficients {
    /// Transfer fraction of the cycle, 1 - beta.
    transfer_fraction: f32,
    /// beta / 2.
    half_beta: f32,
    /// 1 - beta / 2.
    support_end: f32,
    /// x_dot factor L_S / t_T \[m/s\].
    vx: f32,
    /// x_ddot factor L_S / t_T^2 * 2 pi \[m/s^2\].
    ax: f32,
    /// Cycloid y factor 0.5 h \[m\].
    y: f32,
    /// Cycloid y_dot factor pi h / t_T \[m/s\].
    vy: f32,
    /// Cycloid y_ddot factor 2 pi^2 h / t_T^2 \[m/s^2\].
    ay: f32,
    /// Sine y factors 2 h and h / (2 pi) \[m\].
    sine_y: [f32; 2],
    /// Sine y_dot factor 2 h / t_T \[m/s\].
    sine_vy: f32,
    /// Sine y_ddot factor 8 pi h / t_T^2 \[m/s^2\].
    sine_ay: f32,
}

impl TransferCoefficients {
    /// The factors for duty factor `beta`, step length `ls` \[m\], clearance `fc` \[m\] and transfer time `tt` \[s\].
    fn new(beta: f32, ls: f32, fc: f32, tt: f32) -> Self {
        let two_pi = 2.0 * PI;
        TransferCoefficients {
            transfer_fraction: 1.0 - beta,
            half_beta: beta / 2.0,
            support_end: 1.0 - beta / 2.0,
            vx: ls / tt,
            ax: ls / (tt * tt) * two_pi,
            y: 0.5 * fc,
            vy: PI * fc / tt,
            ay: 2.0 * PI * PI * fc / (tt * tt),
            sine_y: [2.0 * fc, fc / two_pi],
            sine_vy: 2.0 * fc / tt,
            sine_ay: 8.0 * PI * fc / (tt * tt),
        }
    }
}

impl Planner {
    /// A planner for the leg of `cfg` (the configuration is assumed validated).
    pub fn new(cfg: &LegConfig) -> Self {
        let pair = (cfg.leg.saturating_sub(1) / 2) as f64;
        let cycle_time = cfg.step_length / cfg.body_velocity;
        let phase = lift_off_phase(
            cfg.gait,
            cfg.time_origin,
            cfg.leg,
            cfg.n_legs,
            cfg.duty_factor,
        );
        let ls = cfg.step_length as f64;
        Planner {
            trajectory: cfg.trajectory,
            clock: GaitClock::new(
                cfg.step_length,
                cfg.control_rate_hz,
                cfg.body_velocity,
                phase,
            ),
            phase,
            cycles_per_second: cfg.body_velocity as f64 / ls,
            hip_x_lift: (-pair * cfg.stroke_pitch as f64 + ls * phase as f64) as f32,
            foot_x_lift: (cfg.foot_offset as f64 - ls * cfg.duty_factor as f64 / 2.0) as f32,
            duty_factor: cfg.duty_factor,
            step_length: cfg.step_length,
            body_height: cfg.body_height,
            foot_clearance: cfg.foot_clearance,
            body_velocity: cfg.body_velocity,
            foot_offset: cfg.foot_offset,
            k: TransferCoefficients::new(
                cfg.duty_factor,
                cfg.step_length,
                cfg.foot_clearance,
                (1.0 - cfg.duty_factor) * cycle_time,
            ),
        }
    }

    /// The cycle fraction in [0, 1) of t = 0 after which the leg first lifts
    /// off: phi_i, shifted by the time origin (MODEL.md section 3.5).
    pub fn phase(&self) -> f32 {
        self.phase
    }

    /// The exact gait clock of this leg.
    pub fn clock(&self) -> &GaitClock {
        &self.clock
    }

    /// The plan at time `t` \[s\] (f64 arithmetic: for checks and plots, not the tick).
    pub fn at(&self, t: f32) -> LegPlan {
        self.at_cycles(t as f64 * self.cycles_per_second)
    }

    /// The plan at control tick `tick` (t = tick / f_sc), from the exact [`GaitClock`].
    #[inline]
    pub fn at_tick(&self, tick: u32) -> LegPlan {
        let pos = self.clock.at(tick);
        self.at_position(F::from_u32(pos.lap) - F(1.0), F(pos.w))
    }

    /// The plan `cycles` = t / T cycles after t = 0.
    pub(crate) fn at_cycles(&self, cycles: f64) -> LegPlan {
        let u = cycles - self.phase as f64; // cycles since leg's lift-off of cycle 0
        let mut c = u as i64;
        if (c as f64) > u {
            c -= 1;
        }
        let mut w = (u - c as f64) as f32; // in [0, 1)
        if w >= 1.0 {
            w = 0.0;
            c += 1;
        }
        self.at_position(F(c as f32), F(w))
    }

    /// The plan at fraction `w` in [0, 1) of the leg's cycle `cycle` (cycle 0
    /// begins with the lift-off at t = phi_i T): eq. 1a/1b in transfer, 2 in support, 3 for the hip.
    #[inline]
    fn at_position(&self, cycle: F, w: F) -> LegPlan {
        let k = &self.k;
        let ls = F(self.step_length);
        // Hip x at this cycle's lift-off; the foot's is foot_x_lift ahead (the previous touchdown point).
        let hip_lift = F(self.hip_x_lift) + ls * cycle;
        let hip_x = hip_lift + ls * w;
        let lift_x = hip_lift + F(self.foot_x_lift);
        let hip = Pva {
            p: [hip_x.0, self.body_height],
            v: [self.body_velocity, 0.0],
            a: [0.0, 0.0],
        };
        let zero = F(0.0);
        let (phase, foot_rel_lift, foot_v, foot_a, d_x) = if w < F(k.transfer_fraction) {
            let s = w / F(k.transfer_fraction);
            let (fx, fv, fa, y, vy, ay) = self.transfer(s);
            let d_x = F(self.foot_offset) + ls * (fx - w - F(k.half_beta));
            (Phase::Transfer, [ls * fx, y], [fv, vy], [fa, ay], d_x)
        } else {
            let d_x = F(self.foot_offset) + ls * (F(k.support_end) - w);
            (Phase::Support, [ls, zero], [zero, zero], [zero, zero], d_x)
        };
        let foot = Pva {
            p: [(lift_x + foot_rel_lift[0]).0, foot_rel_lift[1].0],
            v: foot_v.map(F::get),
            a: foot_a.map(F::get),
        };
        let d = Pva {
            p: [d_x.0, (foot_rel_lift[1] - F(self.body_height)).0],
            v: [(foot_v[0] - F(self.body_velocity)).0, foot_v[1].0],
            a: foot_a.map(F::get),
        };
        LegPlan {
            hip,
            foot,
            d,
            phase,
        }
    }

    /// Transfer at s = tau / t_T in [0, 1): (x / L_S, x_dot, x_ddot, y, y_dot, y_ddot), eq. (1a)/(1b).
    #[inline]
    fn transfer(&self, s: F) -> (F, F, F, F, F, F) {
        let k = &self.k;
        let two_pi = F(2.0 * PI);
        let one = F(1.0);
        let cycloid_x = |s2: F, c2: F| (s - s2 / two_pi, F(k.vx) * (one - c2), F(k.ax) * s2);
        match self.trajectory {
            Trajectory::Cycloid => {
                let (s2, c2) = sin_cos_f(two_pi * s);
                let (fx, vx, ax) = cycloid_x(s2, c2);
                (fx, vx, ax, F(k.y) * (one - c2), F(k.vy) * s2, F(k.ay) * c2)
            }
            Trajectory::Sine => {
                let (s2, c2) = sin_cos_f(two_pi * s);
                let (fx, vx, ax) = cycloid_x(s2, c2);
                let (y, vy, ay) = self.sine_y(s);
                (fx, vx, ax, y, vy, ay)
            }
            Trajectory::SinePrinted => {
                // Eq. (1b) as printed, its [0, T) mapped onto the transfer
                // in x as in y (t = s T): x / L_S = s - (t_T / T) sin(2 pi s) / (2 pi),
                // the printed factor t_T / T = 1 - beta kept on the sine.
                let (s2, c2) = sin_cos_f(two_pi * s);
                let c = F(k.transfer_fraction);
                let fx = s - c * s2 / two_pi;
                let vx = F(k.vx) * (one - c * c2);
                let ax = F(k.ax) * c * s2;
                let (y, vy, ay) = self.sine_y(s);
                (fx, vx, ax, y, vy, ay)
            }
        }
    }

    /// The sinusoid's y of eq. (1b), folded at s = 1/2: (y, y_dot, y_ddot).
    #[inline]
    fn sine_y(&self, s: F) -> (F, F, F) {
        let k = &self.k;
        let one = F(1.0);
        // sign * 2 h / t_T is +-(2 h / t_T) exactly: rounding is symmetric.
        let (sp, vy) = if s < F(0.5) {
            (s, F(k.sine_vy))
        } else {
            (one - s, -F(k.sine_vy))
        };
        let (s4, c4) = sin_cos_f(F(2.0 * 2.0 * PI) * sp);
        (
            F(k.sine_y[0]) * sp - F(k.sine_y[1]) * s4,
            vy * (one - c4),
            F(k.sine_ay) * s4,
        )
    }
}
