//! One leg's joint controller, written as it runs on a Cortex-M4F at 2 kHz and
//! usable on the host: `#![no_std]`, `#![forbid(unsafe_code)]`, f32, no heap,
//! no panics on any input, all state inline in [`LegController<N>`] (472 bytes
//! for `N = 4`). It follows `docs/MODEL.md` sections 2, 3 and 7.
//!
//! | module | contents | paper |
//! |---|---|---|
//! | [`config`] | [`LegConfig`] (Tables I, IV), validation | |
//! | [`clock`] | the exact integer [`GaitClock`]: a tick's cycle and phase | time base of eq. 1-3 |
//! | [`gait`] | leg phases phi_i of the six gaits, support counts | section II.1 |
//! | [`trajectory`] | the [`Planner`]: hip, foot transfer and support references with analytic derivatives | eq. 1a, 1b, 2, 3 |
//! | [`kinematics`] | forward map, Jacobian, forward-knee IK, joint reference | eq. 4a-4c |
//! | [`mod@pade`] | \[N/N\] Pade coefficients of (1 - x)^alpha in f64 (`const fn`) | eq. 16, Table III |
//! | [`fo`] | the discrete D^alpha filter over a fixed ring | eq. 16 |
//! | [`law`] | the joint laws G_c1 (the [`law::JointLaw`] trait: fo, pd, pid), the G_c2 force cascade, the torque limit | eq. 14, 7; Fig. 3 |
//! | [`leg`] | the state machine configured -> running -> faulted | section V.1 |
//! | [`math`] | f32 sin/cos/atan2/sqrt | |
//! | [`float`] | [`float::F`]: f32 with the target's cheapest IEEE-754 arithmetic (FPU, or inlined integer routines) | |
//!
//! # Time base
//! Tick `k` is at `t = k / f_sc`; the reference of tick `now` comes from `now`
//! and the configuration alone. Leg 1 lifts off at `t = 0`, or touches down
//! there with [`TimeOrigin::Touchdown`] (docs/MODEL.md section 3.5).
//! The tick's cycle and the fraction of it come from [`GaitClock`] in exact
//! integer arithmetic (the cycle L_S f_sc / V_F as a fraction of integers),
//! so the phase does not drift over any run and the tick uses no f64.
//!
//! # Force-feedback cascade (docs/MODEL.md section 7.3)
//! Per joint `e = theta_d - theta`, `u = K_p e + K_alpha D^alpha e` (G_c1).
//! - off (`force_feedback = false`): `tau_C = u`, exactly;
//! - on (the paper's default experiment): `tau_C = u - K_c2 J(theta)^T F`,
//!   with `F` the measured ground force on the foot (world frame, N) and
//!   `J = d(foot - hip)/d(theta)`; `-J^T F` statically balances the ground
//!   load, and the proportional G_c2 = `K_c2` sets the share of it the force
//!   loop supplies. Default `K_c2 = 0.75`, chosen on the default walk
//!   (docs/MODEL.md section 7.3 has the sweep): 1.0 cancels the measured load fully and
//!   drives the hip into the 400 N m limit at touchdown impacts.
//!
//! Then `tau_C` is clamped to `+-torque_max` (eq. 7) and the clamp reported.
//!
//! # Math functions
//! See [`math`]: sin/cos by a Cody-Waite reduction and degree-7/6 minimax
//! polynomials, atan2 by octant reduction and a degree-9 minimax polynomial
//! (one division), all within 1e-6 absolute of f64 (tested); sqrt by a
//! bit-level reciprocal-root estimate and Newton steps (2 ulp). `libm`'s
//! sinf/cosf compute in f64 (software on an M4F); the hardware `vsqrt.f32` is
//! not reachable from `core` on stable Rust 1.95 without `unsafe`, and
//! `libm::sqrtf` has no ARM path (it falls back to an integer root).
//!
//! # Usable band of the Pade D^alpha
//! Computed by `tests/pade.rs` (`usable_bands_match_the_crate_docs`) from this
//! crate's coefficients: alpha = 0.5, f_sc = 2 kHz, the widest band where the
//! phase of `T_s^-alpha A/B` is within 3 degrees of 45 degrees and its
//! magnitude within 1 dB of `omega^0.5`:
//!
//! | order | usable band |
//! |---|---|
//! | 2 | 58.5 - 108 Hz |
//! | 4 (the paper's) | 15.7 - 68.4 Hz |
//! | 6 | 7.4 - 66.1 Hz |
//! | 8 | 4.3 - 66.5 Hz |
//!
//! The approximant is taken about z^-1 = 0 (high frequency), so it loses the
//! fractional behaviour towards DC: order 4's phase is 21.8 degrees at 5 Hz
//! and 0 at DC. The upper edge (about 67 Hz for every order from 4 up) is not
//! the approximant's: it is the backward difference's own half-sample lag,
//! `alpha omega T_s / 2` (3 degrees at 67 Hz, 4.5 degrees at 100 Hz), which
//! the exact (1 - z^-1)^alpha has too. Order 4's magnitude stays within 1 dB
//! from 20 to 100 Hz and its phase within 3 degrees of (1 - z^-1)^alpha's.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod clock;
pub mod config;
pub mod float;
pub mod fo;
pub mod gait;
pub mod kinematics;
pub mod law;
pub mod leg;
pub mod math;
pub mod node;
pub mod pade;
pub mod trajectory;

pub use clock::{CyclePosition, GaitClock};
pub use config::{
    ConfigError, ConfigField, Gait, JointGains, Law, LegConfig, Recovery, SafeOutput, TimeOrigin,
    Trajectory,
};
pub use fo::FoDerivative;
pub use gait::{leg_phase, lift_off_phase, min_support_count, support_count};
pub use kinematics::{
    forward, inverse, jacobian, joint_reference, joint_reference_links,
    joint_reference_with_acceleration, IkError, JointRef, Links,
};
pub use law::JointLaw;
pub use leg::{Fault, InputField, LegController, Output, Reference, Sample, State};
pub use pade::{pade, pade_coefficients, PadeError, PadeTable};
pub use trajectory::{LegPlan, Phase, Planner, Pva};
