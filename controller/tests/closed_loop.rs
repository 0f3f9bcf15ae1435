//! Closed loop on a simple fixed-hip two-link leg (in this test, not the plant crate):
//! step and trajectory tracking with Table IV gains, saturation, and the force cascade.

use controller::law::{LegInput, LegLaw, Torque};

/// One tick of the law without rates (the fo law ignores them).
fn step(law: &mut LegLaw<4>, theta_d: [f32; 2], theta: [f32; 2], force: [f32; 2]) -> Torque {
    law.step(&LegInput {
        theta_d,
        theta_d_dot: [0.0; 2],
        theta,
        theta_dot: [0.0; 2],
        force,
    })
}
use controller::pade::pade;
use controller::{forward, LegConfig, LegController, Sample};

/// A two-link leg hanging from a fixed hip: uniform rods (Table I masses and lengths),
/// a foot point mass, gravity, viscous joint friction B_m (Table I), an external foot force.
struct Leg {
    q: [f64; 2],
    qd: [f64; 2],
    force: [f64; 2],
}

const L: [f64; 2] = [0.5, 0.5];
const M: [f64; 2] = [1.0, 1.0];
const M_FOOT: f64 = 0.1;
const B_M: f64 = 10.0;
const G: f64 = 9.81;

impl Leg {
    fn accel(&self, q: [f64; 2], qd: [f64; 2], tau: [f64; 2]) -> [f64; 2] {
        let (r1, i1) = (L[0] / 2.0, M[0] * L[0] * L[0] / 12.0);
        let m2 = M[1] + M_FOOT;
        let rc2 = (M[1] * L[1] / 2.0 + M_FOOT * L[1]) / m2;
        let i2 = M[1] * L[1] * L[1] / 12.0
            + M[1] * (L[1] / 2.0 - rc2).powi(2)
            + M_FOOT * (L[1] - rc2).powi(2);
        let c2 = q[1].cos();
        let m11 = i1 + M[0] * r1 * r1 + i2 + m2 * (L[0] * L[0] + rc2 * rc2 + 2.0 * L[0] * rc2 * c2);
        let m12 = i2 + m2 * (rc2 * rc2 + L[0] * rc2 * c2);
        let m22 = i2 + m2 * rc2 * rc2;
        let h = -m2 * L[0] * rc2 * q[1].sin();
        let cor = [
            h * qd[1] * qd[1] + 2.0 * h * qd[0] * qd[1],
            -h * qd[0] * qd[0],
        ];
        let s1 = q[0].sin();
        let s12 = (q[0] + q[1]).sin();
        let grav = [
            G * (M[0] * r1 * s1 + m2 * (L[0] * s1 + rc2 * s12)),
            G * m2 * rc2 * s12,
        ];
        // J^T F, J = d(foot - hip)/dq.
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        let j = [
            [L[0] * c1 + L[1] * c12, L[1] * c12],
            [L[0] * s1 + L[1] * s12, L[1] * s12],
        ];
        let jtf = [
            j[0][0] * self.force[0] + j[1][0] * self.force[1],
            j[0][1] * self.force[0] + j[1][1] * self.force[1],
        ];
        let rhs = [
            tau[0] + jtf[0] - cor[0] - grav[0] - B_M * qd[0],
            tau[1] + jtf[1] - cor[1] - grav[1] - B_M * qd[1],
        ];
        let det = m11 * m22 - m12 * m12;
        [
            (m22 * rhs[0] - m12 * rhs[1]) / det,
            (-m12 * rhs[0] + m11 * rhs[1]) / det,
        ]
    }

    /// One control period: 10 RK4 steps at 20 kHz with the torque held.
    fn advance(&mut self, tau: [f32; 2]) {
        let tau = [tau[0] as f64, tau[1] as f64];
        let h = 1.0 / 20_000.0;
        for _ in 0..10 {
            let f = |q: [f64; 2], v: [f64; 2]| (v, self.accel(q, v, tau));
            let add = |a: [f64; 2], b: [f64; 2], s: f64| [a[0] + s * b[0], a[1] + s * b[1]];
            let (k1q, k1v) = f(self.q, self.qd);
            let (k2q, k2v) = f(add(self.q, k1q, h / 2.0), add(self.qd, k1v, h / 2.0));
            let (k3q, k3v) = f(add(self.q, k2q, h / 2.0), add(self.qd, k2v, h / 2.0));
            let (k4q, k4v) = f(add(self.q, k3q, h), add(self.qd, k3v, h));
            for i in 0..2 {
                self.q[i] += h / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + k4q[i]);
                self.qd[i] += h / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]);
            }
        }
    }

    fn theta(&self) -> [f32; 2] {
        [self.q[0] as f32, self.q[1] as f32]
    }
}

/// Runs the law against the leg for `ticks` with reference `theta_d(k)`; returns (errors, taus, saturated).
fn run_law(
    cfg: &LegConfig,
    leg: &mut Leg,
    ticks: usize,
    theta_d: impl Fn(usize) -> [f32; 2],
) -> (Vec<[f32; 2]>, Vec<[f32; 2]>, Vec<bool>) {
    let mut law = LegLaw::<4>::new(cfg).unwrap();
    let (mut es, mut taus, mut sats) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..ticks {
        let th = leg.theta();
        let r = theta_d(k);
        let force = [leg.force[0] as f32, leg.force[1] as f32];
        let t = step(&mut law, r, th, force);
        es.push([r[0] - th[0], r[1] - th[1]]);
        taus.push(t.tau);
        sats.push(t.saturated[0] || t.saturated[1]);
        leg.advance(t.tau);
    }
    (es, taus, sats)
}

const POSE: [f32; 2] = [0.2, -0.6];

#[test]
fn table_iv_gains_track_a_step() {
    let cfg = LegConfig::paper_default(1, 6);
    let mut leg = Leg {
        q: [POSE[0] as f64, POSE[1] as f64],
        qd: [0.0; 2],
        force: [0.0; 2],
    };
    let step = 0.02f32;
    let (es, taus, sats) = run_law(&cfg, &mut leg, 2000, |k| {
        if k < 200 {
            POSE
        } else {
            [POSE[0] + step, POSE[1] + step]
        }
    });
    assert!(
        !sats.iter().any(|&s| s),
        "a 0.02 rad step should not saturate"
    );
    // Overshoot below 60 % of the step; settled within 2 % of it 0.5 s after it.
    for (k, e) in es.iter().enumerate().skip(200) {
        for (j, &ej) in e.iter().enumerate() {
            assert!(ej.abs() <= 1.6 * step, "tick {k} joint {j}: e = {ej}");
            if k >= 1200 {
                assert!(ej.abs() <= 0.02 * step, "tick {k} joint {j}: e = {ej}");
            }
        }
    }
    assert!(taus.iter().all(|t| t[0].is_finite() && t[1].is_finite()));
}

#[test]
fn saturation_holds_and_the_filter_does_not_blow_up() {
    let cfg = LegConfig::paper_default(1, 6);
    let mut leg = Leg {
        q: [POSE[0] as f64, POSE[1] as f64],
        qd: [0.0; 2],
        force: [0.0; 2],
    };
    // A 1 rad step demands 1500 N m (hip) and 4000 N m (knee): far beyond 400 N m.
    let (es, taus, sats) = run_law(&cfg, &mut leg, 4000, |_| [POSE[0] + 1.0, POSE[1] + 0.6]);
    assert!(sats[0], "the step saturates at first");
    for t in &taus {
        assert!(t[0].abs() <= cfg.torque_max && t[1].abs() <= cfg.torque_max);
    }
    // Converged up to the P-only gravity sag (about 10 N m / 1500 N m/rad at the hip).
    let last = es.last().unwrap();
    assert!(
        last[0].abs() < 1e-2 && last[1].abs() < 1e-2,
        "converged: {last:?}"
    );
    assert!(!sats[3999], "out of saturation at the end");
}

#[test]
fn planned_trajectory_is_tracked_through_the_controller() {
    let cfg = LegConfig::paper_default(1, 6);
    let mut ctl = LegController::<4>::new(cfg).unwrap();
    let r0 = controller::joint_reference(&ctl.planner().at_tick(0), cfg.link_lengths).unwrap();
    let mut leg = Leg {
        q: [r0.theta[0] as f64, r0.theta[1] as f64],
        qd: [r0.theta_dot[0] as f64, r0.theta_dot[1] as f64],
        force: [0.0; 2],
    };
    ctl.start();
    let (mut worst, mut sq, mut n, mut worst_foot) = (0.0f32, 0.0f64, 0, 0.0f32);
    for k in 0..6000u32 {
        let s = Sample {
            tick: k,
            theta: leg.theta(),
            foot_force: [0.0; 2],
        };
        let out = ctl.tick(k, Some(&s));
        assert_eq!(out.fault, None);
        if k >= 2000 {
            for j in 0..2 {
                let e = out.reference.theta_d[j] - s.theta[j];
                worst = worst.max(e.abs());
                sq += (e * e) as f64;
                n += 1;
            }
            let foot = forward(s.theta, cfg.link_lengths);
            let want = ctl.planner().at_tick(k).d.p;
            worst_foot = worst_foot.max((foot[0] - want[0]).hypot(foot[1] - want[1]));
        }
        leg.advance(out.tau);
    }
    let rms = (sq / n as f64).sqrt();
    println!(
        "trajectory: max |e| {worst:.4} rad, rms {rms:.4} rad, max foot error {worst_foot:.4} m"
    );
    assert!(worst < 0.05, "max joint error {worst} rad");
    assert!(rms < 0.02, "rms joint error {rms} rad");
    assert!(worst_foot < 0.03, "max foot error {worst_foot} m");
}

/// G_c1 computed independently: K_p e + K_alpha T_s^-alpha (h * e), h the series of A/B.
fn gc1_reference(cfg: &LegConfig, errors: &[[f32; 2]]) -> Vec<[f64; 2]> {
    let t = pade(0.5, 4).unwrap();
    let mut h = vec![0.0; errors.len()];
    t.series(&mut h);
    let scale = (1.0 / cfg.control_rate_hz as f64).powf(-0.5);
    (0..errors.len())
        .map(|k| {
            let mut u = [0.0; 2];
            for j in 0..2 {
                let g = &cfg.gains[j];
                let conv: f64 = (0..=k).map(|i| h[i] * errors[k - i][j] as f64).sum();
                u[j] = g.kp as f64 * errors[k][j] as f64 + g.k_alpha as f64 * scale * conv;
            }
            u
        })
        .collect()
}

#[test]
fn cascade_off_is_gc1_alone_and_on_subtracts_jt_f() {
    let mut cfg = LegConfig::paper_default(1, 6);
    cfg.torque_max = 1e6;
    let theta_d = |k: usize| {
        [
            0.1 + 0.05 * (k as f32 * 0.05).sin(),
            -0.7 + 0.03 * (k as f32 * 0.11).cos(),
        ]
    };
    let theta = |k: usize| [0.1 + 0.04 * (k as f32 * 0.05).sin(), -0.7];
    let force = |k: usize| [20.0 * (k as f32 * 0.3).sin(), 300.0 + 10.0 * k as f32];
    let errors: Vec<[f32; 2]> = (0..300)
        .map(|k| [theta_d(k)[0] - theta(k)[0], theta_d(k)[1] - theta(k)[1]])
        .collect();
    let want = gc1_reference(&cfg, &errors);

    // Off: G_c1 whatever the force (bit for bit the same as with no force).
    cfg.force_feedback = false;
    let mut off = LegLaw::<4>::new(&cfg).unwrap();
    let mut off_no_force = LegLaw::<4>::new(&cfg).unwrap();
    // On with F = 0: bit for bit G_c1 too.
    cfg.force_feedback = true;
    let mut on_no_force = LegLaw::<4>::new(&cfg).unwrap();
    // On with K_c2 = 0.7.
    cfg.k_c2 = 0.7;
    let mut on = LegLaw::<4>::new(&cfg).unwrap();
    for (k, want_k) in want.iter().enumerate() {
        let a = step(&mut off, theta_d(k), theta(k), force(k));
        let b = step(&mut on, theta_d(k), theta(k), force(k));
        let a0 = step(&mut off_no_force, theta_d(k), theta(k), [0.0; 2]);
        let b0 = step(&mut on_no_force, theta_d(k), theta(k), [0.0; 2]);
        assert_eq!(a.tau, a0.tau, "off must ignore the force");
        assert_eq!(a.tau, b0.tau, "on with F = 0 is G_c1");
        // J^T F in f64 from MODEL.md section 2 (independent of `jacobian`).
        let th = theta(k);
        let (t1, t12) = (th[0] as f64, (th[0] + th[1]) as f64);
        let (l1, l2) = (cfg.link_lengths[0] as f64, cfg.link_lengths[1] as f64);
        let jm = [
            [l1 * t1.cos() + l2 * t12.cos(), l2 * t12.cos()],
            [l1 * t1.sin() + l2 * t12.sin(), l2 * t12.sin()],
        ];
        let f = [force(k)[0] as f64, force(k)[1] as f64];
        let jtf = [
            jm[0][0] * f[0] + jm[1][0] * f[1],
            jm[0][1] * f[0] + jm[1][1] * f[1],
        ];
        for j in 0..2 {
            // f32 against f64: the terms reach K_alpha T_s^-alpha |e| ~ 1e3 N m.
            let tol = 2e-3;
            assert!(
                (a.tau[j] as f64 - want_k[j]).abs() < tol,
                "off, tick {k} joint {j}: {} vs {}",
                a.tau[j],
                want_k[j]
            );
            let on_want = want_k[j] - 0.7 * jtf[j];
            assert!(
                (b.tau[j] as f64 - on_want).abs() < 2e-3 + 1e-5 * on_want.abs(),
                "on, tick {k} joint {j}: {} vs {on_want}",
                b.tau[j]
            );
        }
    }
}

#[test]
fn cascade_sign_balances_a_ground_load() {
    // The ground pushes the foot up with 250 N: with the cascade on (K_c2 = 1) the
    // -J^T F term cancels the load, so the position error stays small; off, the
    // position loop alone must build an error to carry it; K_c2 = 0.5 carries
    // half the load, so the error is about half of the error without it.
    let mut err = [0.0f32; 3];
    for (i, (ff, k_c2)) in [(false, 1.0), (true, 1.0), (true, 0.5)]
        .into_iter()
        .enumerate()
    {
        let mut cfg = LegConfig::paper_default(1, 6);
        cfg.force_feedback = ff;
        cfg.k_c2 = k_c2;
        let mut leg = Leg {
            q: [POSE[0] as f64, POSE[1] as f64],
            qd: [0.0; 2],
            force: [0.0, 250.0],
        };
        let (es, taus, _) = run_law(&cfg, &mut leg, 3000, |_| POSE);
        let e = es.last().unwrap();
        err[i] = e[0].abs() + e[1].abs();
        assert!(taus.last().unwrap().iter().all(|t| t.is_finite()));
    }
    println!(
        "steady error with 250 N: off {:.2e}, on {:.2e} rad",
        err[0], err[1]
    );
    assert!(
        err[0] > 0.01,
        "the load should deflect the leg without the cascade"
    );
    assert!(
        err[1] < 0.05 * err[0],
        "cascade on: {} vs off {}",
        err[1],
        err[0]
    );
    let half = err[2] / err[0];
    assert!(
        (0.4..0.6).contains(&half),
        "K_c2 = 0.5 leaves {half} of the deflection"
    );
}
