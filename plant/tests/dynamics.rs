//! Closed-form H, c, g and J_F against an independent route: the Lagrangian of the same
//! chain written from the point/rod kinematics, differentiated exactly with dual numbers;
//! the block solve of H qdd = F - c - g against nalgebra's Cholesky solve.
#![allow(clippy::needless_range_loop)] // matrix index notation reads as the math

use nalgebra::{Matrix4, Vector4};
use plant::dynamics::{Chain, Trig};
use plant::Model;
use std::ops::{Add, Mul, Sub};

/// a + b eps, eps^2 = 0.
#[derive(Clone, Copy, Debug)]
struct D(f64, f64);
impl Add for D {
    type Output = D;
    fn add(self, o: D) -> D {
        D(self.0 + o.0, self.1 + o.1)
    }
}
impl Sub for D {
    type Output = D;
    fn sub(self, o: D) -> D {
        D(self.0 - o.0, self.1 - o.1)
    }
}
impl Mul for D {
    type Output = D;
    fn mul(self, o: D) -> D {
        D(self.0 * o.0, self.0 * o.1 + self.1 * o.0)
    }
}
fn c(x: f64) -> D {
    D(x, 0.0)
}
fn sin(x: D) -> D {
    D(x.0.sin(), x.1 * x.0.cos())
}
fn cos(x: D) -> D {
    D(x.0.cos(), -x.1 * x.0.sin())
}

struct Leg {
    mb: f64,
    m: [f64; 2],
    mf: f64,
    l: [f64; 2],
    g: f64,
}

impl Leg {
    /// Kinetic energy from the velocities of the hip mass, both rod centres (plus spin) and the foot.
    fn kinetic(&self, q: [D; 4], v: [f64; 4]) -> D {
        let [_, _, t1, t2] = q;
        let t12 = t1 + t2;
        let (w1, w2) = (c(v[2]), c(v[2] + v[3]));
        let (xd, yd) = (c(v[0]), c(v[1]));
        let half = |k: usize| c(self.l[k] / 2.0);
        let l1 = c(self.l[0]);
        let l2 = c(self.l[1]);
        // Point velocities (d/dt of the positions written in MODEL.md section 2).
        let c1v = (xd + half(0) * cos(t1) * w1, yd + half(0) * sin(t1) * w1);
        let kv = (xd + l1 * cos(t1) * w1, yd + l1 * sin(t1) * w1);
        let c2v = (
            kv.0 + half(1) * cos(t12) * w2,
            kv.1 + half(1) * sin(t12) * w2,
        );
        let fv = (kv.0 + l2 * cos(t12) * w2, kv.1 + l2 * sin(t12) * w2);
        let sq = |p: (D, D)| p.0 * p.0 + p.1 * p.1;
        let rod = |k: usize, w: D| c(self.m[k] * self.l[k] * self.l[k] / 12.0) * w * w;
        c(0.5)
            * (c(self.mb) * (xd * xd + yd * yd)
                + c(self.m[0]) * sq(c1v)
                + rod(0, w1)
                + c(self.m[1]) * sq(c2v)
                + rod(1, w2)
                + c(self.mf) * sq(fv))
    }

    fn potential(&self, q: [D; 4]) -> D {
        let [_, y, t1, t2] = q;
        let t12 = t1 + t2;
        let l1 = c(self.l[0]);
        let y_c1 = y - c(self.l[0] / 2.0) * cos(t1);
        let y_k = y - l1 * cos(t1);
        let y_c2 = y_k - c(self.l[1] / 2.0) * cos(t12);
        let y_f = y_k - c(self.l[1]) * cos(t12);
        c(self.g) * (c(self.mb) * y + c(self.m[0]) * y_c1 + c(self.m[1]) * y_c2 + c(self.mf) * y_f)
    }

    fn foot(&self, q: [D; 4]) -> [D; 2] {
        let [x, y, t1, t2] = q;
        let t12 = t1 + t2;
        [
            x + c(self.l[0]) * sin(t1) + c(self.l[1]) * sin(t12),
            y - c(self.l[0]) * cos(t1) - c(self.l[1]) * cos(t12),
        ]
    }
}

fn seed(q: [f64; 4], k: Option<usize>) -> [D; 4] {
    let mut d = q.map(c);
    if let Some(k) = k {
        d[k].1 = 1.0;
    }
    d
}

fn unit(j: usize) -> [f64; 4] {
    let mut e = [0.0; 4];
    e[j] = 1.0;
    e
}

fn add(a: [f64; 4], b: [f64; 4], s: f64) -> [f64; 4] {
    [
        a[0] + s * b[0],
        a[1] + s * b[1],
        a[2] + s * b[2],
        a[3] + s * b[3],
    ]
}

fn close(a: f64, b: f64, scale: f64, what: &str) {
    let err = (a - b).abs() / scale.max(1e-300);
    assert!(
        err < 1e-9,
        "{what}: closed form {a} vs Lagrangian {b} (rel err {err:e})"
    );
}

fn models() -> Vec<Model> {
    let mut asym = Model::paper_default();
    asym.set("robot.link_length_m", [0.45, 0.62]).unwrap();
    asym.set("robot.link_mass_kg", [1.3, 0.7]).unwrap();
    asym.set("robot.foot_mass_kg", 0.25).unwrap();
    asym.set("robot.legs", 8_i64).unwrap();
    vec![Model::paper_default(), asym]
}

#[test]
fn h_c_g_and_jacobian_match_the_lagrangian() {
    let states = [
        ([0.1, 0.9, 0.3, -0.7], [0.4, -0.2, 1.5, -2.5]),
        ([-2.0, 0.5, -1.2, -0.3], [-1.0, 0.7, -3.0, 4.0]),
        ([0.0, 0.0, 2.5, -2.9], [0.0, 0.0, 7.0, 0.5]),
    ];
    for model in models() {
        let r = &model.robot;
        let leg = Leg {
            mb: r.body_mass_kg / r.legs as f64,
            m: r.link_mass_kg,
            mf: r.foot_mass_kg,
            l: r.link_length_m,
            g: model.plant.gravity_mps2,
        };
        let ch = Chain::new(&model);
        for (q, v) in states {
            let h = ch.mass_matrix(&q);
            let hscale = h.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            // H_jk = T(e_j + e_k) - T(e_j) - T(e_k), exact for a quadratic form.
            for j in 0..4 {
                for k in 0..4 {
                    let t = |v: [f64; 4]| leg.kinetic(seed(q, None), v).0;
                    let hjk = t(add(unit(j), unit(k), 1.0)) - t(unit(j)) - t(unit(k));
                    close(h[j][k], hjk, hscale, &format!("H[{j}][{k}]"));
                }
            }
            // c_j = sum_k d/dq_k (dT/dv_j) v_k - dT/dq_j; dT/dv_j by polarization, d/dq by duals.
            let cc = ch.coriolis(&q, &v);
            let cscale = cc.iter().fold(1e-3f64, |a, x| a.max(x.abs()));
            for j in 0..4 {
                let mut cj = 0.0;
                for (k, vk) in v.iter().enumerate() {
                    let plus = leg.kinetic(seed(q, Some(k)), add(v, unit(j), 1.0)).1;
                    let minus = leg.kinetic(seed(q, Some(k)), add(v, unit(j), -1.0)).1;
                    cj += 0.5 * (plus - minus) * vk;
                }
                cj -= leg.kinetic(seed(q, Some(j)), v).1;
                close(cc[j], cj, cscale, &format!("c[{j}]"));
            }
            let gg = ch.gravity(&q);
            let gscale = gg.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (j, gj) in gg.iter().enumerate() {
                close(
                    *gj,
                    leg.potential(seed(q, Some(j))).1,
                    gscale,
                    &format!("g[{j}]"),
                );
            }
            let jf = ch.foot_jacobian(&q);
            for k in 0..4 {
                let f = leg.foot(seed(q, Some(k)));
                for a in 0..2 {
                    close(jf[a][k], f[a].1, 1.0, &format!("J_F[{a}][{k}]"));
                }
            }
            // The kinetic and potential energies the plant reports.
            let t = Trig::new(q[2], q[3]);
            let ke = leg.kinetic(seed(q, None), v).0;
            close(ch.kinetic_trig(&t, &v), ke, ke, "kinetic energy");
            let pe = leg.potential(seed(q, None)).0;
            close(
                ch.potential_trig(&t, &q),
                pe,
                pe.abs().max(1.0),
                "potential energy",
            );
        }
    }
}

/// H as nalgebra's matrix.
fn matrix(h: [[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| h[i][j])
}

/// `H x = b` by nalgebra's Cholesky factorisation, which also checks that
/// H is symmetric positive definite (it fails otherwise).
fn cholesky_solve(h: [[f64; 4]; 4], b: [f64; 4]) -> [f64; 4] {
    let h = matrix(h);
    assert!(
        (h - h.transpose()).abs().max() <= 1e-12 * h.abs().max(),
        "H is not symmetric: {h}"
    );
    let x = h
        .cholesky()
        .unwrap_or_else(|| panic!("H is not positive definite: {h}"))
        .solve(&Vector4::from(b));
    x.into()
}

#[test]
fn block_solve_matches_nalgebras_cholesky_solve() {
    for model in models() {
        let ch = Chain::new(&model);
        for (q, v, f) in [
            (
                [0.0, 0.9, 0.4, -0.8],
                [0.1, 0.2, 1.0, -1.0],
                [10.0, -300.0, 40.0, -12.0],
            ),
            (
                [1.0, 0.3, -0.2, -2.0],
                [0.0, 0.0, -5.0, 3.0],
                [0.0, 0.0, 400.0, 400.0],
            ),
        ] {
            let sol = ch.solve(&Trig::new(q[2], q[3]), &v, &f);
            let cc = ch.coriolis(&q, &v);
            let gg = ch.gravity(&q);
            let rhs = [0, 1, 2, 3].map(|i| f[i] - cc[i] - gg[i]);
            let x = cholesky_solve(ch.mass_matrix(&q), rhs);
            for i in 0..4 {
                close(
                    sol.qdd[i],
                    x[i],
                    x.iter().fold(0.0f64, |a, y| a.max(y.abs())),
                    &format!("qdd[{i}]"),
                );
            }
            // The reported inertial torque is the joint rows of H q''.
            let hq = matrix(ch.mass_matrix(&q)) * Vector4::from(sol.qdd);
            for j in 0..2 {
                let hq = hq[2 + j];
                close(sol.tau_inertial[j], hq, hq.abs().max(1.0), "tau_inertial");
            }
        }
    }
}
