//! An a-priori estimate of the step rate an explicit integrator needs for a model.
//!
//! Each stiff element is reduced to a linear mode m s^2 + b s + k = 0 against the smallest
//! inertia it can move:
//! - ground x and y: K_F and B_F (linear) or B'_F Delta^v (non-linear, Delta =
//!   `plant.conversion_penetration_m`, the eq. (13) depth), against the effective foot mass
//!   1 / (J_F H^-1 J_F^T)_ηη of a free-jointed leg standing with the foot below the hip at
//!   0.9 (L1 + L2) (the paper's H_B / (L1 + L2)), knee forward;
//! - transmissions: K_T against J_m with B_m + B_T (level 2), against J_T with B_T (level 3);
//! - motor friction B_m / J_m; body springs K_H lambda_max(ladder Laplacian) against the
//!   effective hip mass 1 / (H^-1)_ηη.
//!
//! For each root lambda the rate is the smallest f such that the integrator's stability
//! polynomial R (1 + z + z^2/2 for RK2, the 4-term Taylor polynomial for RK4) satisfies
//! |R(lambda / f)| <= 1 along the ray up to lambda / f. An undamped mode (on the imaginary
//! axis, where RK2 is never strictly stable) is charged |lambda| / 0.1. No safety margin is
//! added: a run at the estimate is at the edge; use some margin above it.

use crate::dynamics::{Chain, Trig};
use crate::model::{ContactSolver, GroundModel, Integrator, JointLevel, Model};

/// The estimate and its limiting element.
#[derive(Debug, Clone, PartialEq)]
pub struct RateEstimate {
    /// Minimum step rate [Hz].
    pub rate_hz: f64,
    /// Name of the element that sets it (`ground y`, `hip transmission`, ...).
    pub limiting: String,
    /// Every element considered with its own minimum rate [Hz].
    pub modes: Vec<(String, f64)>,
}

/// The minimum step rate [Hz] an explicit method needs for `model` (see the module docs).
pub fn stable_rate_estimate(model: &Model) -> f64 {
    rate_estimate(model).rate_hz
}

fn stability_poly(integ: Integrator, re: f64, im: f64) -> f64 {
    // |R(z)|^2 with complex arithmetic by hand.
    let (mut pr, mut pi) = (1.0, 0.0); // running power z^k / k!
    let (mut sr, mut si) = (1.0, 0.0);
    let terms = match integ {
        Integrator::Rk2 => 2,
        Integrator::Rk4 => 4,
    };
    for k in 1..=terms {
        let (nr, ni) = (pr * re - pi * im, pr * im + pi * re);
        pr = nr / k as f64;
        pi = ni / k as f64;
        sr += pr;
        si += pi;
    }
    sr * sr + si * si
}

/// Largest |z| along the direction (cos phi, sin phi) with |R| <= 1 all the way.
fn stable_radius(integ: Integrator, dir: (f64, f64)) -> f64 {
    let h = 1.0e-3;
    let mut r = 0.0;
    while r < 6.0 {
        let next = r + h;
        if stability_poly(integ, next * dir.0, next * dir.1) > 1.0 + 1e-12 {
            break;
        }
        r = next;
    }
    r
}

/// Rate needed by the mode m s^2 + b s + k = 0.
fn mode_rate(integ: Integrator, m: f64, b: f64, k: f64) -> f64 {
    let disc = b * b - 4.0 * m * k;
    let roots: Vec<(f64, f64)> = if disc >= 0.0 {
        let sq = disc.sqrt();
        vec![((-b - sq) / (2.0 * m), 0.0), ((-b + sq) / (2.0 * m), 0.0)]
    } else {
        vec![(-b / (2.0 * m), (-disc).sqrt() / (2.0 * m))]
    };
    roots
        .into_iter()
        .map(|(re, im)| {
            let mag = re.hypot(im);
            if mag == 0.0 {
                return 0.0;
            }
            let r = stable_radius(integ, (re / mag, im / mag));
            if r == 0.0 {
                mag / 0.1
            } else {
                mag / r
            }
        })
        .fold(0.0, f64::max)
}

/// Nominal standing pose: foot 0.9 (L1 + L2) below the hip, knee forward.
fn nominal_pose(ch: &Chain) -> [f64; 4] {
    let [l1, l2] = ch.l;
    let d = 0.9 * (l1 + l2);
    let c2 = ((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    let t1 = -(l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    [0.0, 0.0, t1, t2]
}

/// Columns of H^-1 for unit generalized forces, without c and g.
fn inverse_h_times(ch: &Chain, q: &[f64; 4], force: &[f64; 4]) -> [f64; 4] {
    let t = Trig::new(q[2], q[3]);
    let v = [0.0; 4];
    let a = ch.solve(&t, &v, force).qdd;
    let z = ch.solve(&t, &v, &[0.0; 4]).qdd;
    [a[0] - z[0], a[1] - z[1], a[2] - z[2], a[3] - z[3]]
}

/// The foot-ground modes (name, effective mass [kg], damping [N s/m], stiffness [N/m]) per axis.
fn ground_modes(model: &Model) -> [(&'static str, f64, f64, f64); 2] {
    let ch = Chain::new(model);
    let q = nominal_pose(&ch);
    let jf = ch.foot_jacobian(&q);
    let g = model.ground_params();
    [(0, "ground x"), (1, "ground y")].map(|(axis, name)| {
        let f = [jf[axis][0], jf[axis][1], jf[axis][2], jf[axis][3]];
        let qdd = inverse_h_times(&ch, &q, &f);
        let w: f64 = (0..4).map(|c| jf[axis][c] * qdd[c]).sum();
        let damping = match g.model {
            GroundModel::Linear => g.damping[axis],
            GroundModel::NonLinear => {
                g.damping[axis] * model.plant.conversion_penetration_m.powf(g.exponent[axis])
            }
        };
        (name, 1.0 / w, damping, g.stiffness[axis])
    })
}

/// Whether the run steps the contact implicitly (`plant.contact_solver`; `auto`: when the
/// explicit integrator would need more than half the plant rate for a ground mode).
pub fn implicit_contact(model: &Model) -> bool {
    match model.plant.contact_solver {
        ContactSolver::Explicit => false,
        ContactSolver::Implicit => true,
        ContactSolver::Auto => {
            let integ = model.plant.integrator;
            let need = ground_modes(model)
                .iter()
                .map(|&(_, m, b, k)| mode_rate(integ, m, b, k))
                .fold(0.0, f64::max);
            need > 0.5 / model.dt()
        }
    }
}

/// Whether the mode m s^2 + b s + k = 0 stepped as `block::ground_implicit` does at step h is
/// stable: its roots are those of m s^2 + (C / D) s + K / D, C = b + h k, D = 1 + h C / m.
fn implicit_stable(integ: Integrator, m: f64, b: f64, k: f64, h: f64) -> bool {
    let c = b + h * k;
    let d = 1.0 + h * c / m;
    let (b1, k1) = (c / d, k / d);
    let disc = b1 * b1 - 4.0 * m * k1;
    let roots = if disc >= 0.0 {
        let sq = disc.sqrt();
        [((-b1 - sq) / (2.0 * m), 0.0), ((-b1 + sq) / (2.0 * m), 0.0)]
    } else {
        let im = (-disc).sqrt() / (2.0 * m);
        [(-b1 / (2.0 * m), im), (-b1 / (2.0 * m), -im)]
    };
    roots
        .iter()
        .all(|&(re, im)| stability_poly(integ, re * h, im * h) <= 1.0 + 1e-12)
}

/// The rate the implicitly stepped mode needs: above the highest rate in 100 Hz..10 MHz (steps
/// of 2 %) at which it is unstable; 0 if stable at every one.
fn implicit_mode_rate(integ: Integrator, m: f64, b: f64, k: f64) -> f64 {
    let mut f = 1.0e7;
    let mut need = 0.0;
    while f >= 100.0 {
        if !implicit_stable(integ, m, b, k, 1.0 / f) {
            need = f * 1.02;
            break;
        }
        f /= 1.02;
    }
    need
}

/// The estimate with the per-element breakdown.
pub fn rate_estimate(model: &Model) -> RateEstimate {
    let integ = model.plant.integrator;
    let implicit = implicit_contact(model);
    let mut modes: Vec<(String, f64)> = Vec::new();
    for (name, m, b, k) in ground_modes(model) {
        modes.push(if implicit {
            (
                format!("{name} (implicit)"),
                implicit_mode_rate(integ, m, b, k),
            )
        } else {
            (name.into(), mode_rate(integ, m, b, k))
        });
    }
    let ch = Chain::new(model);
    let q = nominal_pose(&ch);
    let j = &model.joint;
    for (i, name) in [(0, "hip"), (1, "knee")] {
        match model.plant.joint_level {
            JointLevel::Ideal => {}
            JointLevel::Flexible => modes.push((
                format!("{name} transmission"),
                mode_rate(
                    integ,
                    j.motor_inertia[i],
                    j.motor_friction[i] + j.transmission_damping[i],
                    j.transmission_stiffness[i],
                ),
            )),
            JointLevel::Backlash => {
                modes.push((
                    format!("{name} transmission"),
                    mode_rate(
                        integ,
                        j.transmission_inertia[i],
                        j.transmission_damping[i],
                        j.transmission_stiffness[i],
                    ),
                ));
                modes.push((
                    format!("{name} motor friction"),
                    mode_rate(integ, j.motor_inertia[i], j.motor_friction[i], 0.0),
                ));
            }
        }
    }
    let p = model.n_legs() / 2;
    let lam = 2.0 + 2.0 - 2.0 * (std::f64::consts::PI * (p as f64 - 1.0) / p as f64).cos();
    for (axis, name) in [(0, "body x"), (1, "body y")] {
        let mut f = [0.0; 4];
        f[axis] = 1.0;
        let m_hip = 1.0 / inverse_h_times(&ch, &q, &f)[axis];
        let r = &model.robot;
        modes.push((
            name.into(),
            mode_rate(
                integ,
                m_hip,
                lam * r.body_damping[axis],
                lam * r.body_stiffness[axis],
            ),
        ));
    }
    let (limiting, rate_hz) =
        modes.iter().cloned().fold(
            (String::new(), 0.0),
            |acc, m| if m.1 > acc.1 { m } else { acc },
        );
    RateEstimate {
        rate_hz,
        limiting,
        modes,
    }
}
