//! Leg kinematics: forward map, Jacobian, forward-knee inverse (eq. 4, MODEL.md section 2).
//!
//! theta_1 is the hip angle from the downward vertical (positive swings the
//! knee to +x), theta_2 the knee angle relative to link 1;
//! `foot - hip = L1 (sin t1, -cos t1) + L2 (sin(t1 + t2), -cos(t1 + t2))`.

use crate::float::F;
use crate::math::{atan2_f, sin_cos, sin_cos_f, sqrt};
use crate::trajectory::LegPlan;
use nalgebra::{Matrix2, Vector2};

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

/// The link lengths and the products of them the inverse kinematics uses
/// (eq. 4b, 4c), computed once per configuration in the tick's own
/// arithmetic, so the tick gets the bits it would compute itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Links {
    /// L1, L2 \[m\].
    pub l: [f32; 2],
    /// L1 L1 \[m^2\].
    l1_l1: F,
    /// L2 L2 \[m^2\].
    l2_l2: F,
    /// 2 L1 L2, as (2 L1) L2 \[m^2\].
    two_l1_l2: F,
    /// L1 L2 \[m^2\].
    l1_l2: F,
    /// L1 + L2, the longest reach \[m\].
    reach_max: F,
    /// |L1 - L2|, the shortest reach \[m\].
    reach_min: F,
}

impl Links {
    /// The products of `l` = (L1, L2) \[m\].
    pub fn new(l: [f32; 2]) -> Links {
        let [l1, l2] = [F(l[0]), F(l[1])];
        Links {
            l,
            l1_l1: l1 * l1,
            l2_l2: l2 * l2,
            two_l1_l2: F(2.0) * l1 * l2,
            l1_l2: l1 * l2,
            reach_max: l1 + l2,
            reach_min: (l1 - l2).abs(),
        }
    }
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
    let j = jacobian_f(Vector2::new(F(theta[0]), F(theta[1])), l);
    [[j.m11.0, j.m12.0], [j.m21.0, j.m22.0]]
}

/// [`jacobian`] in [`F`] arithmetic, as nalgebra's matrix (eq. 4c).
#[inline]
pub(crate) fn jacobian_f(theta: Vector2<F>, l: [f32; 2]) -> Matrix2<F> {
    let (s1, c1) = sin_cos_f(theta.x);
    let (s12, c12) = sin_cos_f(theta.x + theta.y);
    jacobian_sc(s1, c1, s12, c12, l)
}

/// J from sin/cos of theta_1 and theta_1 + theta_2 (eq. 4c).
#[inline]
fn jacobian_sc(s1: F, c1: F, s12: F, c12: F, l: [f32; 2]) -> Matrix2<F> {
    let [l1, l2] = [F(l[0]), F(l[1])];
    Matrix2::new(l1 * c1 + l2 * c12, l2 * c12, l1 * s1 + l2 * s12, l2 * s12)
}

/// Inverse kinematics, forward-knee branch theta_2 < 0 (eq. 4b); `d` = foot - hip \[m\].
pub fn inverse(d: [f32; 2], l: [f32; 2]) -> Result<[f32; 2], IkError> {
    inverse_f(Vector2::new(F(d[0]), F(d[1])), &Links::new(l)).map(|s| [s.theta.x.0, s.theta.y.0])
}

/// The IK's angles with the sines and cosines of theta_1, theta_2 and
/// theta_1 + theta_2 found on the way (no trigonometric call beyond two atan2).
struct Solution {
    theta: Vector2<F>,
    s1: F,
    c1: F,
    s2: F,
    s12: F,
    c12: F,
}

/// [`inverse`] in [`F`] arithmetic (eq. 4b). With k = (L1 + L2 c2, L2 s2),
/// |k| = r and theta_1 = atan2(d_x, -d_y) - atan2(k_y, k_x), so sin and cos
/// of theta_1 are the angle difference's products over r^2.
#[inline]
fn inverse_f(d: Vector2<F>, links: &Links) -> Result<Solution, IkError> {
    let [l1, l2] = [F(links.l[0]), F(links.l[1])];
    if !(d.x.is_finite() && d.y.is_finite() && l1.is_finite() && l2.is_finite()) {
        return Err(IkError::NotFinite);
    }
    // r^2 = d . d (nalgebra's 2-vector dot: d_x d_x + d_y d_y, in that order).
    let r2 = d.dot(&d);
    let distance = F(sqrt(r2.0));
    if distance > links.reach_max || distance < links.reach_min {
        return Err(IkError::Unreachable {
            distance: distance.0,
        });
    }
    let c2 = ((r2 - links.l1_l1 - links.l2_l2) / links.two_l1_l2).clamp(F(-1.0), F(1.0));
    let s2 = -F(sqrt(((F(1.0) - c2) * (F(1.0) + c2)).0));
    let (k1, k2) = (l1 + l2 * c2, l2 * s2);
    let s1 = (d.x * k1 + d.y * k2) / r2;
    let c1 = (d.x * k2 - d.y * k1) / r2;
    Ok(Solution {
        theta: Vector2::new(atan2_f(s1, c1), atan2_f(s2, c2)),
        s1,
        c1,
        s2,
        s12: s1 * c2 + c1 * s2,
        c12: c1 * c2 - s1 * s2,
    })
}

/// Joint reference from a plan: 4a (d = foot - hip), 4b (IK) and 4c (J^-1 d_dot).
/// This is what the tick needs; [`joint_reference_with_acceleration`] adds theta_d_ddot.
#[inline]
pub fn joint_reference(plan: &LegPlan, l: [f32; 2]) -> Result<JointRef, IkError> {
    joint_reference_links(plan, &Links::new(l))
}

/// [`joint_reference`] with the link products computed once ([`Links`]).
#[inline]
pub fn joint_reference_links(plan: &LegPlan, links: &Links) -> Result<JointRef, IkError> {
    Ok(reference_parts(plan, links)?.0)
}

/// As [`joint_reference`], plus theta_d_ddot = J^-1 (d_ddot - J_dot theta_dot) \[rad/s^2\].
pub fn joint_reference_with_acceleration(
    plan: &LegPlan,
    l: [f32; 2],
) -> Result<(JointRef, [f32; 2]), IkError> {
    let (r, p) = reference_parts(plan, &Links::new(l))?;
    let w1 = F(r.theta_dot[0]);
    let w12 = F(r.theta_dot[0]) + F(r.theta_dot[1]);
    let [l1, l2] = [F(l[0]), F(l[1])];
    // J_dot theta_dot (centripetal terms of the second derivative of Psi).
    let jd = [
        -l1 * p.s1 * w1 * w1 - l2 * p.s12 * w12 * w12,
        l1 * p.c1 * w1 * w1 + l2 * p.c12 * w12 * w12,
    ];
    let a = p.solve(Vector2::new(F(plan.d.a[0]) - jd[0], F(plan.d.a[1]) - jd[1]));
    Ok((r, [a.x.0, a.y.0]))
}

/// The sines, cosines and Jacobian at theta_d, kept for the second derivative.
struct Parts {
    s1: F,
    c1: F,
    s12: F,
    c12: F,
    j: Matrix2<F>,
    inv_det: F,
}

impl Parts {
    /// J^-1 r.
    #[inline]
    fn solve(&self, r: Vector2<F>) -> Vector2<F> {
        let j = &self.j;
        Vector2::new(
            self.inv_det * (j.m22 * r.x - j.m12 * r.y),
            self.inv_det * (-j.m21 * r.x + j.m11 * r.y),
        )
    }
}

#[inline]
fn reference_parts(plan: &LegPlan, links: &Links) -> Result<(JointRef, Parts), IkError> {
    let l = links.l;
    let Solution {
        theta,
        s1,
        c1,
        s2,
        s12,
        c12,
    } = inverse_f(Vector2::new(F(plan.d.p[0]), F(plan.d.p[1])), links)?;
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
        inv_det: F(1.0) / (links.l1_l2 * s2),
    };
    let theta_dot = p.solve(Vector2::new(F(plan.d.v[0]), F(plan.d.v[1])));
    Ok((
        JointRef {
            theta: [theta.x.0, theta.y.0],
            theta_dot: [theta_dot.x.0, theta_dot.y.0],
        },
        p,
    ))
}
