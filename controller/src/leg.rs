//! The leg controller's state machine: configured -> running -> faulted (MODEL.md section 7).
//!
//! Each [`LegController::tick`] computes the reference for tick `now` from
//! the tick count and the configuration alone (t = now / f_sc), checks the
//! sensor sample, and runs the law or, in fault, the safe output.
//!
//! Sample rules, in the order they are checked while running:
//! 1. a sample with a NaN, infinite or out-of-range field
//!    (|theta_j| > [`THETA_LIMIT`], |F| > [`FORCE_LIMIT`]) faults with
//!    [`Fault::BadInput`];
//! 2. a sample whose tick is not `now` faults with [`Fault::StaleSample`];
//! 3. no sample (`None`): the last fresh sample is held; more than
//!    `watchdog_ticks` consecutive missing samples fault with
//!    [`Fault::MissedSamples`] (before any sample arrives, the torque is 0);
//! 4. an unreachable or singular reference faults with [`Fault::Unreachable`].
//!
//! The first fault is latched and readable until [`LegController::reset`]
//! (or, with `Recovery::AutoAfter(n)`, until n consecutive ticks with a fresh
//! valid sample and a reachable reference, after which the controller runs
//! again with cleared filters from the next tick on).

use crate::config::{ConfigError, LegConfig, Recovery, SafeOutput};
use crate::float::F;
use crate::kinematics::{joint_reference, joint_reference_links, JointRef, Links};
use crate::law::{clamp, LegInput, LegLaw};
use crate::trajectory::{Phase, Planner};

/// Largest accepted |theta_j| of a sample \[rad\] (one full turn: the plant's angles are not wrapped).
pub const THETA_LIMIT: f32 = 2.0 * core::f32::consts::PI;
/// Largest accepted |F_x|, |F_y| of a sample \[N\].
pub const FORCE_LIMIT: f32 = 1.0e6;
/// Points per cycle at which [`LegController::new`] checks that the plan is reachable.
pub const REACH_CHECK_POINTS: u32 = 1024;

/// One sensor sample for tick `tick`: link angles \[rad\], ground force on the foot, world frame \[N\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The control tick the sample belongs to.
    pub tick: u32,
    /// Measured link angles theta_1, theta_2 \[rad\].
    pub theta: [f32; 2],
    /// Ground force on the foot (F_x, F_y), world frame \[N\].
    pub foot_force: [f32; 2],
}

/// Controller state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Built, not started: torque 0.
    Configured,
    /// Running the law.
    Running,
    /// Faulted: safe output, reason in [`LegController::fault`].
    Faulted,
}

/// Which sample field was bad.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputField {
    /// theta_1 (hip).
    Theta1,
    /// theta_2 (knee).
    Theta2,
    /// F_x.
    ForceX,
    /// F_y.
    ForceY,
}

/// Why the controller faulted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// A sample for tick `last_tick` arrived at tick `now`.
    StaleSample {
        /// The sample's tick.
        last_tick: u32,
        /// The controller's tick.
        now: u32,
    },
    /// `count` consecutive ticks without a sample (more than `watchdog_ticks`).
    MissedSamples {
        /// Consecutive missing samples.
        count: u16,
    },
    /// A sample field was NaN, infinite or out of range.
    BadInput {
        /// The field.
        field: InputField,
        /// Its value.
        value: f32,
    },
    /// The reference at `tick` is unreachable or singular; `distance` = |foot - hip| \[m\].
    Unreachable {
        /// The tick.
        tick: u32,
        /// The hip-foot distance \[m\].
        distance: f32,
    },
}

/// The reference of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// theta_d \[rad\] (eq. 4b; the last reachable one if this tick's is not).
    pub theta_d: [f32; 2],
    /// theta_d_dot \[rad/s\] (eq. 4c).
    pub theta_d_dot: [f32; 2],
    /// Hip reference position \[m\] (eq. 3).
    pub hip_d: [f32; 2],
    /// Foot reference position \[m\] (eq. 1-2).
    pub foot_d: [f32; 2],
    /// Support or transfer.
    pub phase: Phase,
}

/// What one tick produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// Torque command per joint \[N m\], within +-torque_max.
    pub tau: [f32; 2],
    /// Whether joint j's demand was clamped (eq. 7).
    pub saturated: [bool; 2],
    /// State after this tick.
    pub state: State,
    /// The latched fault, if faulted.
    pub fault: Option<Fault>,
    /// This tick's reference.
    pub reference: Reference,
}

/// The last fresh sample.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Held {
    tick: u32,
    theta: [f32; 2],
    force: [f32; 2],
}

/// One leg's controller, Pade order `N` (4 = the paper's); all state inline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegController<const N: usize = 4> {
    cfg: LegConfig,
    /// The link lengths' products for the tick's IK.
    links: Links,
    planner: Planner,
    law: LegLaw<N>,
    state: State,
    fault: Option<Fault>,
    missed: u16,
    good: u16,
    held: Option<Held>,
    reference: Reference,
}

impl<const N: usize> LegController<N> {
    /// Validates `cfg`, checks that its plan is reachable over a cycle, and builds the controller (Configured).
    pub fn new(cfg: LegConfig) -> Result<Self, ConfigError> {
        let ctl = Self::new_unchecked(cfg)?;
        ctl.check_reach()?;
        Ok(ctl)
    }

    /// Like [`LegController::new`] without the reachability scan (for fault injection: an unreachable reference then faults at run time).
    pub fn new_unchecked(cfg: LegConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let law = LegLaw::new(&cfg)?;
        let planner = Planner::new(&cfg);
        let plan0 = planner.at_tick(0);
        let j0 = joint_reference(&plan0, cfg.link_lengths).unwrap_or_default();
        Ok(Self {
            cfg,
            links: Links::new(cfg.link_lengths),
            planner,
            law,
            state: State::Configured,
            fault: None,
            missed: 0,
            good: 0,
            held: None,
            reference: Reference {
                theta_d: j0.theta,
                theta_d_dot: j0.theta_dot,
                hip_d: plan0.hip.p,
                foot_d: plan0.foot.p,
                phase: plan0.phase,
            },
        })
    }

    /// Checks IK over one cycle (the foot-hip motion is periodic) at [`REACH_CHECK_POINTS`] points and both phase switches.
    fn check_reach(&self) -> Result<(), ConfigError> {
        let cfg = &self.cfg;
        let cycle_time = cfg.step_length / cfg.body_velocity;
        let phase = self.planner.phase() as f64;
        let extra = [1.0 - cfg.duty_factor as f64, 1.0 - 1e-7];
        let n = REACH_CHECK_POINTS as usize;
        for k in 0..n + extra.len() {
            let w = match extra.get(k.wrapping_sub(n)) {
                Some(&w) => w,
                None => k as f64 / n as f64,
            };
            let plan = self.planner.at_cycles(phase + w);
            if let Err(e) = joint_reference(&plan, cfg.link_lengths) {
                return Err(ConfigError::Unreachable {
                    leg: cfg.leg,
                    time: (crate::gait::frac((phase + w) as f32) * cycle_time),
                    distance: e.distance(),
                });
            }
        }
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &LegConfig {
        &self.cfg
    }

    /// The planner (eq. 1-3) of this leg.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Configured -> Running with cleared filters (no effect in Running or Faulted).
    pub fn start(&mut self) {
        if self.state == State::Configured {
            self.law.reset();
            self.missed = 0;
            self.held = None;
            self.state = State::Running;
        }
    }

    /// The state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Back to Configured: fault cleared, filters and sample history cleared.
    pub fn reset(&mut self) {
        self.law.reset();
        self.state = State::Configured;
        self.fault = None;
        self.missed = 0;
        self.good = 0;
        self.held = None;
    }

    /// One control tick for tick `now`; `sample` is the sample that arrived for it (`None` if none did).
    pub fn tick(&mut self, now: u32, sample: Option<&Sample>) -> Output {
        let plan = self.planner.at_tick(now);
        let jref = joint_reference_links(&plan, &self.links);
        self.reference.hip_d = plan.hip.p;
        self.reference.foot_d = plan.foot.p;
        self.reference.phase = plan.phase;
        if let Ok(JointRef {
            theta, theta_dot, ..
        }) = jref
        {
            self.reference.theta_d = theta;
            self.reference.theta_d_dot = theta_dot;
        }

        // Classify the sample, and estimate theta_dot from consecutive fresh ones.
        let mut input_fault = None;
        let mut fresh = None;
        match sample {
            None => self.missed = self.missed.saturating_add(1),
            Some(s) => {
                if let Err((field, value)) = check_sample(s) {
                    input_fault = Some(Fault::BadInput { field, value });
                } else if s.tick != now {
                    input_fault = Some(Fault::StaleSample {
                        last_tick: s.tick,
                        now,
                    });
                } else {
                    fresh = Some(*s);
                }
            }
        }
        let mut theta_dot = [0.0f32; 2];
        if let Some(s) = fresh {
            self.missed = 0;
            if let Some(h) = self.held {
                let dt_ticks = now.wrapping_sub(h.tick);
                if dt_ticks > 0 && dt_ticks < u32::MAX / 2 {
                    let k = F(self.cfg.control_rate_hz) / F::from_u32(dt_ticks);
                    theta_dot = [
                        ((F(s.theta[0]) - F(h.theta[0])) * k).0,
                        ((F(s.theta[1]) - F(h.theta[1])) * k).0,
                    ];
                }
            }
            self.held = Some(Held {
                tick: now,
                theta: s.theta,
                force: s.foot_force,
            });
        }

        let zero = ([0.0; 2], [false; 2]);
        let (tau, saturated) = match self.state {
            State::Configured => zero,
            State::Running => {
                let fault = input_fault
                    .or(if self.missed > self.cfg.watchdog_ticks {
                        Some(Fault::MissedSamples { count: self.missed })
                    } else {
                        None
                    })
                    .or(match jref {
                        Err(e) => Some(Fault::Unreachable {
                            tick: now,
                            distance: e.distance(),
                        }),
                        Ok(_) => None,
                    });
                match (fault, self.held) {
                    (Some(f), _) => {
                        self.state = State::Faulted;
                        self.fault = Some(f);
                        self.good = 0;
                        self.safe_output(theta_dot)
                    }
                    (None, Some(h)) => {
                        let t = self.law.step(&LegInput {
                            theta_d: self.reference.theta_d,
                            theta_d_dot: self.reference.theta_d_dot,
                            theta: h.theta,
                            theta_dot,
                            force: h.force,
                        });
                        (t.tau, t.saturated)
                    }
                    (None, None) => zero,
                }
            }
            State::Faulted => {
                let good = fresh.is_some() && jref.is_ok();
                self.good = if good { self.good.saturating_add(1) } else { 0 };
                if let Recovery::AutoAfter(n) = self.cfg.recovery {
                    if self.good >= n {
                        self.state = State::Running;
                        self.fault = None;
                        self.good = 0;
                        self.law.reset();
                    }
                }
                self.safe_output(theta_dot)
            }
        };
        Output {
            tau,
            saturated,
            state: self.state,
            fault: self.fault,
            reference: self.reference,
        }
    }

    /// The safe torque of `SafeOutput` for the estimated joint rates \[rad/s\].
    fn safe_output(&self, theta_dot: [f32; 2]) -> ([f32; 2], [bool; 2]) {
        match self.cfg.safe_output {
            SafeOutput::Zero => ([0.0; 2], [false; 2]),
            SafeOutput::Damping { kd } => {
                let (t0, s0) = clamp(-kd[0] * theta_dot[0], self.cfg.torque_max);
                let (t1, s1) = clamp(-kd[1] * theta_dot[1], self.cfg.torque_max);
                ([t0, t1], [s0, s1])
            }
        }
    }
}

/// Checks a sample's fields against NaN and the limits.
fn check_sample(s: &Sample) -> Result<(), (InputField, f32)> {
    let fields = [
        (InputField::Theta1, s.theta[0], THETA_LIMIT),
        (InputField::Theta2, s.theta[1], THETA_LIMIT),
        (InputField::ForceX, s.foot_force[0], FORCE_LIMIT),
        (InputField::ForceY, s.foot_force[1], FORCE_LIMIT),
    ];
    for (field, value, limit) in fields {
        if F(value).is_nan() || F(value).abs() > F(limit) {
            return Err((field, value));
        }
    }
    Ok(())
}
