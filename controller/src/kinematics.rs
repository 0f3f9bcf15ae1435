//! Leg kinematics: forward map, Jacobian, forward-knee inverse (eq. 4, MODEL.md section 2).
//!
//! theta_1 is the hip angle from the downward vertical (positive swings the
//! knee to +x), theta_2 the knee angle relative to link 1;
//! `foot - hip = L1 (sin t1, -cos t1) + L2 (sin(t1 + t2), -cos(t1 + t2))`.

use crate::math::{atan2, sin_cos, sqrt};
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
    let (s1, c1) = sin_cos(theta[0]);
    let (s12, c12) = sin_cos(theta[0] + theta[1]);
    jacobian_sc(s1, c1, s12, c12, l)
}

#[inline]
fn jacobian_sc(s1: f32, c1: f32, s12: f32, c12: f32, l: [f32; 2]) -> [[f32; 2]; 2] {
    [
        [l[0] * c1 + l[1] * c12, l[1] * c12],
        [l[0] * s1 + l[1] * s12, l[1] * s12],
    ]
}

/// Wraps an angle into (-pi, pi].
#[inline]
fn wrap(a: f32) -> f32 {
    if a > PI {
        a - 2.0 * PI
    } else if a <= -PI {
        a + 2.0 * PI
    } else {
        a
    }
}

/// Inverse kinematics, forward-knee branch theta_2 < 0 (eq. 4b); `d` = foot - hip \[m\].
pub fn inverse(d: [f32; 2], l: [f32; 2]) -> Result<[f32; 2], IkError> {
    if !(d[0].is_finite() && d[1].is_finite() && l[0].is_finite() && l[1].is_finite()) {
        return Err(IkError::NotFinite);
    }
    let r2 = d[0] * d[0] + d[1] * d[1];
    let distance = sqrt(r2);
    if distance > l[0] + l[1] || distance < (l[0] - l[1]).abs() {
        return Err(IkError::Unreachable { distance });
    }
    let c2 = ((r2 - l[0] * l[0] - l[1] * l[1]) / (2.0 * l[0] * l[1])).clamp(-1.0, 1.0);
    let s2 = -sqrt((1.0 - c2) * (1.0 + c2));
    let theta2 = atan2(s2, c2);
    let gamma = atan2(d[0], -d[1]);
    let theta1 = wrap(gamma - atan2(l[1] * s2, l[0] + l[1] * c2));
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
    let w1 = r.theta_dot[0];
    let w12 = r.theta_dot[0] + r.theta_dot[1];
    // J_dot theta_dot (centripetal terms of the second derivative of Psi).
    let jd = [
        -l[0] * p.s1 * w1 * w1 - l[1] * p.s12 * w12 * w12,
        l[0] * p.c1 * w1 * w1 + l[1] * p.c12 * w12 * w12,
    ];
    Ok((r, p.solve([plan.d.a[0] - jd[0], plan.d.a[1] - jd[1]])))
}

/// The sines, cosines and Jacobian at theta_d, kept for the second derivative.
struct Parts {
    s1: f32,
    c1: f32,
    s12: f32,
    c12: f32,
    j: [[f32; 2]; 2],
    inv_det: f32,
}

impl Parts {
    /// J^-1 r.
    #[inline]
    fn solve(&self, r: [f32; 2]) -> [f32; 2] {
        let j = &self.j;
        [
            self.inv_det * (j[1][1] * r[0] - j[0][1] * r[1]),
            self.inv_det * (-j[1][0] * r[0] + j[0][0] * r[1]),
        ]
    }
}

#[inline]
fn reference_parts(plan: &LegPlan, l: [f32; 2]) -> Result<(JointRef, Parts), IkError> {
    let theta = inverse(plan.d.p, l)?;
    let (s1, c1) = sin_cos(theta[0]);
    let (s12, c12) = sin_cos(theta[0] + theta[1]);
    let s2 = c1 * s12 - s1 * c12; // sin(theta_2)
    if s2.abs() < SINGULAR_SIN {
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
        inv_det: 1.0 / (l[0] * l[1] * s2),
    };
    let theta_dot = p.solve(plan.d.v);
    Ok((JointRef { theta, theta_dot }, p))
}
