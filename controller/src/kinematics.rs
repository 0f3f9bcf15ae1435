//! Leg kinematics: forward map, Jacobian, forward-knee inverse (eq. 4, MODEL.md section 2).
//!
//! theta_1 is the hip angle from the downward vertical (positive swings the
//! knee to +x), theta_2 the knee angle relative to link 1;
//! `foot - hip = L1 (sin t1, -cos t1) + L2 (sin(t1 + t2), -cos(t1 + t2))`.

use crate::float::F;
use crate::math::{atan2_f, sin_cos, sin_cos_f, sqrt};
use crate::trajectory::LegPlan;
use core::f32::consts::PI;

/// Smallest |sin theta_2| at which the Jacobian is inverted (below it the leg is stretched or folded flat).
pub const SINGULAR_SIN: f32 = 1e-3;

/// Why inverse kinematics has no answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IkError {
    /// |foot - hip| outside \[|L1 - L2|, L1 + L2\]; `distance` is |foot - hip| \[m\].
    Unreachable {
        /// The hip-foot distance \[m\].
        distance: f32,
    },
    /// Reachable but at a singular pose (|sin theta_2| < [`SINGULAR_SIN`]), so eq. (4c) has no inverse.
    Singular {
        /// The hip-foot distance \[m\].
        distance: f32,
    },
    /// A NaN or infinite input.
    NotFinite,
}

impl IkError {
    /// The hip-foot distance the error is about (NaN for [`IkError::NotFinite`]).
    pub fn distance(self) -> f32 {
        match self {
            IkError::Unreachable { distance } | IkError::Singular { distance } => distance,
            IkError::NotFinite => f32::NAN,
        }
    }
}

/// Joint-space reference: theta_d (4b) and theta_d_dot (4c) \[rad, rad/s\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointRef {
    /// theta_d \[rad\].
    pub theta: [f32; 2],
    /// theta_d_dot \[rad/s\].
    pub theta_dot: [f32; 2],
}

/// Forward kinematics Psi(theta) = foot - hip \[m\] (eq. 4b).
#[inline]
pub fn forward(theta: [f32; 2], l: [f32; 2]) -> [f32; 2] {
    let (s1, c1) = sin_cos(theta[0]);
    let (s12, c12) = sin_cos(theta[0] + theta[1]);
    [l[0] * s1 + l[1] * s12, -l[0] * c1 - l[1] * c12]
}

/// The leg Jacobian J = d(foot - hip)/d(theta), `J[row][col]` (eq. 4c).
#[inline]
pub fn jacobian(theta: [f32; 2], l: [f32; 2]) -> [[f32; 2]; 2] {
    jacobian_f([F(theta[0]), F(theta[1])], l).map(|row| row.map(F::get))
}

/// [`jacobian`] in [`F`] arithmetic.
#[inline]
pub(crate) fn jacobian_f(theta: [F; 2], l: [f32; 2]) -> [[F; 2]; 2] {
    let (s1, c1) = sin_cos_f(theta[0]);
    let (s12, c12) = sin_cos_f(theta[0] + theta[1]);
    jacobian_sc(s1, c1, s12, c12, l)
}

#[inline]
fn jacobian_sc(s1: F, c1: F, s12: F, c12: F, l: [f32; 2]) -> [[F; 2]; 2] {
    let [l1, l2] = [F(l[0]), F(l[1])];
    [
        [l1 * c1 + l2 * c12, l2 * c12],
        [l1 * s1 + l2 * s12, l2 * s12],
    ]
}

/// Wraps an angle into (-pi, pi].
#[inline]
fn wrap(a: F) -> F {
    if a > F(PI) {
        a - F(2.0 * PI)
    } else if a <= F(-PI) {
        a + F(2.0 * PI)
    } else {
        a
    }
}

/// Inverse kinematics, forward-knee branch theta_2 < 0 (eq. 4b); `d` = foot - hip \[m\].
pub fn inverse(d: [f32; 2], l: [f32; 2]) -> Result<[f32; 2], IkError> {
    inverse_f([F(d[0]), F(d[1])], l).map(|t| t.map(F::get))
}

/// [`inverse`] in [`F`] arithmetic.
#[inline]
fn inverse_f(d: [F; 2], l: [f32; 2]) -> Result<[F; 2], IkError> {
    let [l1, l2] = [F(l[0]), F(l[1])];
    if !(d[0].is_finite() && d[1].is_finite() && l1.is_finite() && l2.is_finite()) {
        return Err(IkError::NotFinite);
    }
    let r2 = d[0] * d[0] + d[1] * d[1];
    let distance = F(sqrt(r2.0));
    if distance > l1 + l2 || distance < (l1 - l2).abs() {
        return Err(IkError::Unreachable {
            distance: distance.0,
        });
    }
    let c2 = ((r2 - l1 * l1 - l2 * l2) / (F(2.0) * l1 * l2)).clamp(F(-1.0), F(1.0));
    let s2 = -F(sqrt(((F(1.0) - c2) * (F(1.0) + c2)).0));
    let theta2 = atan2_f(s2, c2);
    let gamma = atan2_f(d[0], -d[1]);
    let theta1 = wrap(gamma - atan2_f(l2 * s2, l1 + l2 * c2));
    Ok([theta1, theta2])
}

/// Joint reference from a plan: 4a (d = foot - hip), 4b (IK) and 4c (J^-1 d_dot).
/// This is what the tick needs; [`joint_reference_with_acceleration`] adds theta_d_ddot.
#[inline]
pub fn joint_reference(plan: &LegPlan, l: [f32; 2]) -> Result<JointRef, IkError> {
    Ok(reference_parts(plan, l)?.0)
}

/// As [`joint_reference`], plus theta_d_ddot = J^-1 (d_ddot - J_dot theta_dot) \[rad/s^2\].
pub fn joint_reference_with_acceleration(
    plan: &LegPlan,
    l: [f32; 2],
) -> Result<(JointRef, [f32; 2]), IkError> {
    let (r, p) = reference_parts(plan, l)?;
    let w1 = F(r.theta_dot[0]);
    let w12 = F(r.theta_dot[0]) + F(r.theta_dot[1]);
    let [l1, l2] = [F(l[0]), F(l[1])];
    // J_dot theta_dot (centripetal terms of the second derivative of Psi).
    let jd = [
        -l1 * p.s1 * w1 * w1 - l2 * p.s12 * w12 * w12,
        l1 * p.c1 * w1 * w1 + l2 * p.c12 * w12 * w12,
    ];
    let a = p.solve([F(plan.d.a[0]) - jd[0], F(plan.d.a[1]) - jd[1]]);
    Ok((r, a.map(F::get)))
}

/// The sines, cosines and Jacobian at theta_d, kept for the second derivative.
struct Parts {
    s1: F,
    c1: F,
    s12: F,
    c12: F,
    j: [[F; 2]; 2],
    inv_det: F,
}

impl Parts {
    /// J^-1 r.
    #[inline]
    fn solve(&self, r: [F; 2]) -> [F; 2] {
        let j = &self.j;
        [
            self.inv_det * (j[1][1] * r[0] - j[0][1] * r[1]),
            self.inv_det * (-j[1][0] * r[0] + j[0][0] * r[1]),
        ]
    }
}

#[inline]
fn reference_parts(plan: &LegPlan, l: [f32; 2]) -> Result<(JointRef, Parts), IkError> {
    let theta = inverse_f([F(plan.d.p[0]), F(plan.d.p[1])], l)?;
    let (s1, c1) = sin_cos_f(theta[0]);
    let (s12, c12) = sin_cos_f(theta[0] + theta[1]);
    let s2 = c1 * s12 - s1 * c12; // sin(theta_2)
    if s2.abs() < F(SINGULAR_SIN) {
        return Err(IkError::Singular {
            distance: sqrt(plan.d.p[0] * plan.d.p[0] + plan.d.p[1] * plan.d.p[1]),
        });
    }
    let p = Parts {
        s1,
        c1,
        s12,
        c12,
        j: jacobian_sc(s1, c1, s12, c12, l),
        inv_det: F(1.0) / (F(l[0]) * F(l[1]) * s2),
    };
    let theta_dot = p.solve([F(plan.d.v[0]), F(plan.d.v[1])]);
    Ok((
        JointRef {
            theta: theta.map(F::get),
            theta_dot: theta_dot.map(F::get),
        },
        p,
    ))
}
