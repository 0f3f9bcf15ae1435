//! Eq. (5-6) for one leg: the 4-DoF chain q = [x_H, y_H, theta_1, theta_2] in closed form.
//!
//! Masses: the body segment M_b/n at the hip, two uniform rods (M_ij, L_ij,
//! centroidal inertia M L^2 / 12) and the foot point mass M_if at the tip.
//! With e1 = (c1, s1), e12 = (c12, s12) and w = theta1' + theta2':
//! T = M/2 |p'|^2 + p' . (A e1 theta1' + B e12 w) + I1/2 theta1'^2 + I2/2 w^2 + D c2 theta1' w,
//! V = g (M y - A c1 - B c12), where
//! A = M1 L1/2 + (M2 + Mf) L1, B = M2 L2/2 + Mf L2, D = B L1,
//! I1 = M1 L1^2/3 + (M2 + Mf) L1^2, I2 = M2 L2^2/3 + Mf L2^2.

use crate::model::Model;

/// Constants of one leg's chain, derived once from the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// Total leg mass M = M_b/n + M1 + M2 + Mf [kg].
    pub mass: f64,
    /// First moment A of the chain about the hip along link 1 [kg m].
    pub a: f64,
    /// First moment B about the knee along link 2 [kg m].
    pub b: f64,
    /// Coupling D = B L1 [kg m^2].
    pub d: f64,
    /// Inertia I1 of link 1 plus the distal masses at the knee, about the hip [kg m^2].
    pub i1: f64,
    /// Inertia I2 of link 2 plus the foot about the knee [kg m^2].
    pub i2: f64,
    /// Link lengths L1, L2 [m].
    pub l: [f64; 2],
    /// Gravity g [m/s^2].
    pub gravity: f64,
}

/// sin/cos of theta1, theta2 and theta1 + theta2, computed once per evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Trig {
    /// sin theta1.
    pub s1: f64,
    /// cos theta1.
    pub c1: f64,
    /// sin theta2.
    pub s2: f64,
    /// cos theta2.
    pub c2: f64,
    /// sin(theta1 + theta2).
    pub s12: f64,
    /// cos(theta1 + theta2).
    pub c12: f64,
}

impl Trig {
    /// Two sin_cos calls; the sum angle by the addition formulas.
    #[inline(always)]
    pub fn new(t1: f64, t2: f64) -> Trig {
        let (s1, c1) = crate::fastmath::sin_cos(t1);
        let (s2, c2) = crate::fastmath::sin_cos(t2);
        Trig {
            s1,
            c1,
            s2,
            c2,
            s12: s1 * c2 + c1 * s2,
            c12: c1 * c2 - s1 * s2,
        }
    }
}

/// Joint-space accelerations and the three torque terms of Figs 7, 8, 12, 15.
#[derive(Debug, Clone, Copy)]
pub struct Solved {
    /// q'' = [x_H'', y_H'', theta1'', theta2''].
    pub qdd: [f64; 4],
    /// Joint rows of c(q, q') [N m].
    pub tau_coriolis: [f64; 2],
    /// Joint rows of g(q) [N m].
    pub tau_gravity: [f64; 2],
    /// Joint rows of H q'' [N m].
    pub tau_inertial: [f64; 2],
}

impl Chain {
    /// The chain of one leg of `model`.
    pub fn new(model: &Model) -> Chain {
        let r = &model.robot;
        let [l1, l2] = r.link_length_m;
        let [m1, m2] = r.link_mass_kg;
        let mf = r.foot_mass_kg;
        let b = m2 * l2 / 2.0 + mf * l2;
        Chain {
            mass: r.body_mass_kg / r.legs as f64 + m1 + m2 + mf,
            a: m1 * l1 / 2.0 + (m2 + mf) * l1,
            b,
            d: b * l1,
            i1: m1 * l1 * l1 / 3.0 + (m2 + mf) * l1 * l1,
            i2: m2 * l2 * l2 / 3.0 + mf * l2 * l2,
            l: [l1, l2],
            gravity: model.plant.gravity_mps2,
        }
    }

    /// Foot minus hip, MODEL.md section 2 [m].
    #[inline(always)]
    pub fn foot_rel(&self, t: &Trig) -> [f64; 2] {
        [
            self.l[0] * t.s1 + self.l[1] * t.s12,
            -(self.l[0] * t.c1 + self.l[1] * t.c12),
        ]
    }

    /// Joint columns of J_F = d(foot)/dq: [[dx/dt1, dx/dt2], [dy/dt1, dy/dt2]].
    #[inline(always)]
    pub fn leg_jacobian(&self, t: &Trig) -> [[f64; 2]; 2] {
        let (l1, l2) = (self.l[0], self.l[1]);
        [
            [l1 * t.c1 + l2 * t.c12, l2 * t.c12],
            [l1 * t.s1 + l2 * t.s12, l2 * t.s12],
        ]
    }

    /// The full 2x4 foot Jacobian J_F(q) of eq. (6).
    pub fn foot_jacobian(&self, q: &[f64; 4]) -> [[f64; 4]; 2] {
        let j = self.leg_jacobian(&Trig::new(q[2], q[3]));
        [[1.0, 0.0, j[0][0], j[0][1]], [0.0, 1.0, j[1][0], j[1][1]]]
    }

    /// Inertia matrix H(q) of eq. (6).
    pub fn mass_matrix(&self, q: &[f64; 4]) -> [[f64; 4]; 4] {
        let t = Trig::new(q[2], q[3]);
        let (cx1, cx2) = (self.a * t.c1 + self.b * t.c12, self.b * t.c12);
        let (cy1, cy2) = (self.a * t.s1 + self.b * t.s12, self.b * t.s12);
        let h11 = self.i1 + self.i2 + 2.0 * self.d * t.c2;
        let h12 = self.i2 + self.d * t.c2;
        let m = self.mass;
        [
            [m, 0.0, cx1, cx2],
            [0.0, m, cy1, cy2],
            [cx1, cy1, h11, h12],
            [cx2, cy2, h12, self.i2],
        ]
    }

    /// Centrifugal/Coriolis vector c(q, q') of eq. (6).
    #[inline(always)]
    pub fn coriolis_trig(&self, t: &Trig, v: &[f64; 4]) -> [f64; 4] {
        let w1 = v[2];
        let w = v[2] + v[3];
        let (w1s, ws) = (w1 * w1, w * w);
        [
            -(self.a * t.s1 * w1s + self.b * t.s12 * ws),
            self.a * t.c1 * w1s + self.b * t.c12 * ws,
            -self.d * t.s2 * v[3] * (2.0 * w1 + v[3]),
            self.d * t.s2 * w1s,
        ]
    }

    /// Centrifugal/Coriolis vector c(q, q') of eq. (6).
    pub fn coriolis(&self, q: &[f64; 4], v: &[f64; 4]) -> [f64; 4] {
        self.coriolis_trig(&Trig::new(q[2], q[3]), v)
    }

    /// Gravity vector g(q) of eq. (6).
    #[inline(always)]
    pub fn gravity_trig(&self, t: &Trig) -> [f64; 4] {
        let g = self.gravity;
        [
            0.0,
            g * self.mass,
            g * (self.a * t.s1 + self.b * t.s12),
            g * self.b * t.s12,
        ]
    }

    /// Gravity vector g(q) of eq. (6).
    pub fn gravity(&self, q: &[f64; 4]) -> [f64; 4] {
        self.gravity_trig(&Trig::new(q[2], q[3]))
    }

    /// Kinetic energy 1/2 q'^T H q' [J].
    #[inline(always)]
    pub fn kinetic_trig(&self, t: &Trig, v: &[f64; 4]) -> f64 {
        let (w1, w) = (v[2], v[2] + v[3]);
        let px = self.a * t.c1 * w1 + self.b * t.c12 * w;
        let py = self.a * t.s1 * w1 + self.b * t.s12 * w;
        0.5 * self.mass * (v[0] * v[0] + v[1] * v[1])
            + v[0] * px
            + v[1] * py
            + 0.5 * self.i1 * w1 * w1
            + 0.5 * self.i2 * w * w
            + self.d * t.c2 * w1 * w
    }

    /// Gravitational potential, zero at y = 0 [J].
    #[inline(always)]
    pub fn potential_trig(&self, t: &Trig, q: &[f64; 4]) -> f64 {
        self.gravity * (self.mass * q[1] - self.a * t.c1 - self.b * t.c12)
    }

    /// H^-1 `force` (eq. 6 without c and g): the velocity change a generalized impulse causes.
    #[inline]
    pub fn mobility(&self, t: &Trig, force: &[f64; 4]) -> [f64; 4] {
        let (a, b, m) = (self.a, self.b, self.mass);
        let inv_m = 1.0 / m;
        let (cx1, cx2) = (a * t.c1 + b * t.c12, b * t.c12);
        let (cy1, cy2) = (a * t.s1 + b * t.s12, b * t.s12);
        let dc2 = self.d * t.c2;
        let s11 = self.i1 + self.i2 + 2.0 * dc2 - (a * a + b * b + 2.0 * a * b * t.c2) * inv_m;
        let s12 = self.i2 + dc2 - (a * b * t.c2 + b * b) * inv_m;
        let s22 = self.i2 - b * b * inv_m;
        let r1 = force[2] - (cx1 * force[0] + cy1 * force[1]) * inv_m;
        let r2 = force[3] - (cx2 * force[0] + cy2 * force[1]) * inv_m;
        let inv_det = 1.0 / (s11 * s22 - s12 * s12);
        let t1 = (s22 * r1 - s12 * r2) * inv_det;
        let t2 = (s11 * r2 - s12 * r1) * inv_det;
        [
            (force[0] - cx1 * t1 - cx2 * t2) * inv_m,
            (force[1] - cy1 * t1 - cy2 * t2) * inv_m,
            t1,
            t2,
        ]
    }

    /// Solves H q'' = Q - c - g by the block (Schur complement) route: hip block M I, 2x2 joint block.
    #[inline(always)]
    pub fn solve(&self, t: &Trig, v: &[f64; 4], force: &[f64; 4]) -> Solved {
        let c = self.coriolis_trig(t, v);
        let g = self.gravity_trig(t);
        let r = [
            force[0] - c[0] - g[0],
            force[1] - c[1] - g[1],
            force[2] - c[2] - g[2],
            force[3] - c[3] - g[3],
        ];
        // The same operations, in the same order, as the block route of
        // `mobility` (C couples hip and joints; the 2x2 joint block is the
        // Schur complement S = R - C^T C / M in closed form).
        let qdd = self.mobility(t, &r);
        Solved {
            qdd,
            tau_coriolis: [c[2], c[3]],
            tau_gravity: [g[2], g[3]],
            tau_inertial: [r[2], r[3]],
        }
    }
}
