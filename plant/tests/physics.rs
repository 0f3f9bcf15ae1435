//! Whole-plant physics: energy conservation and balance, free fall, static stance, convergence.

mod common;
use common::{flying, plant, run, stance};
use plant::Param;
use plant::{Model, Plant};

fn model(pairs: &[(&str, Param)]) -> Model {
    let mut m = Model::paper_default();
    for (k, v) in pairs {
        m.set(k, v.clone()).unwrap();
    }
    m
}

fn s(x: &str) -> Param {
    Param::Word(x.into())
}

fn f(x: f64) -> Param {
    Param::Number(x)
}

/// Ideal joints, no dampers, robot 100 m up (ground out of reach), zero torques.
fn conservative(integrator: &str) -> Model {
    model(&[
        ("plant.joint_level", s("ideal")),
        ("plant.integrator", s(integrator)),
        ("robot.body_damping_x", f(0.0)),
        ("robot.body_damping_y", f(0.0)),
    ])
}

/// Energy not carried by the centre of mass (which free-falls exactly): sets the error scale.
fn internal_kinetic(p: &Plant) -> f64 {
    let (_, v) = p.centre_of_mass();
    p.energy().kinetic - 0.5 * p.total_mass() * (v[0] * v[0] + v[1] * v[1])
}

fn drift(integrator: &str) -> f64 {
    let m = conservative(integrator);
    let init = flying(&m, 100.0);
    let mut p = plant(m, &init);
    let e0 = p.energy().mechanical();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for _ in 0..20_000 {
        p.step().unwrap();
        worst = worst.max((p.energy().mechanical() - e0).abs());
        scale = scale.max(internal_kinetic(&p));
        assert!(!p.legs().iter().any(|l| l.contact));
    }
    assert!(
        scale > 1.0,
        "the test must exercise the legs (internal KE {scale} J)"
    );
    worst / scale
}

#[test]
fn energy_is_conserved_rk2() {
    let rel = drift("rk2");
    assert!(
        rel < 1e-6,
        "RK2 drift {rel:e} of the internal kinetic energy"
    );
}

#[test]
fn energy_is_conserved_rk4() {
    let rel = drift("rk4");
    assert!(
        rel < 1e-9,
        "RK4 drift {rel:e} of the internal kinetic energy"
    );
}

#[test]
fn energy_balance_closes_with_dampers_and_torques() {
    // (level, integrator, rate, bound), bounds relative to the energy exchanged. The ideal joints
    // close to 4e-8 at 20 kHz. The stiff transmissions (K_T = 1e5, knee motor roots near
    // -2.6e4 1/s) are under-resolved at 20 kHz: measured 1.0e-4 (RK2), 1.6e-5 (RK4),
    // backlash 1.7e-4 (RK2); the error falls to 6e-6 at 40 kHz and 5.6e-7 at 80 kHz.
    for (level, integ, rate, bound) in [
        ("ideal", "rk2", 20000.0, 1e-6),
        ("flexible", "rk2", 80000.0, 1e-6),
        ("flexible", "rk2", 40000.0, 1e-5),
        ("flexible", "rk2", 20000.0, 2e-4),
        ("flexible", "rk4", 20000.0, 3e-5),
        ("backlash", "rk2", 20000.0, 3e-4),
    ] {
        let m = model(&[
            ("plant.joint_level", s(level)),
            ("plant.integrator", s(integ)),
            ("plant.rate_hz", f(rate)),
        ]);
        let init = flying(&m, 100.0);
        let mut p = plant(m, &init);
        let b0 = p.energy().balance();
        let mut scale = 0.0f64;
        let steps = rate as u32;
        for k in 0..steps {
            if k % (steps / 2000) == 0 {
                // A varying zero-order-held command.
                let t = f64::from(k) / rate;
                for leg in 0..6 {
                    p.set_torque_command(
                        leg,
                        [8.0 * (7.0 * t + leg as f64).sin(), -5.0 * (5.0 * t).cos()],
                    );
                }
            }
            p.step().unwrap();
            let e = p.energy();
            scale = scale
                .max(e.dissipated.total().abs())
                .max(e.actuator_work.abs())
                .max(internal_kinetic(&p));
        }
        let e = p.energy();
        assert!(e.dissipated.motor_friction > 0.0 || level == "ideal");
        assert!(e.dissipated.body_dampers > 0.0);
        let rel = (e.balance() - b0).abs() / scale;
        eprintln!("{level} {integ} {rate} Hz: balance error {rel:e} of {scale} J");
        assert!(
            rel < bound,
            "{level} {integ} {rate} Hz: balance error {rel:e} of {scale} J"
        );
    }
}

/// Centre-of-mass acceleration from the evaluated accelerations of the last step.
fn com_acceleration(p: &Plant) -> [f64; 2] {
    let ch = plant::dynamics::Chain::new(p.model());
    let mut a = [0.0; 2];
    for l in p.legs() {
        let (t1, t12) = (l.theta[0], l.theta[0] + l.theta[1]);
        let (w1, w) = (l.theta_dot[0], l.theta_dot[0] + l.theta_dot[1]);
        let (a1, aw) = (l.theta_ddot[0], l.theta_ddot[0] + l.theta_ddot[1]);
        // d^2/dt^2 of M p_hip + A (s1, -c1) + B (s12, -c12).
        a[0] += ch.mass * l.hip_acc[0]
            + ch.a * (t1.cos() * a1 - t1.sin() * w1 * w1)
            + ch.b * (t12.cos() * aw - t12.sin() * w * w);
        a[1] += ch.mass * l.hip_acc[1]
            + ch.a * (t1.sin() * a1 + t1.cos() * w1 * w1)
            + ch.b * (t12.sin() * aw + t12.cos() * w * w);
    }
    a.map(|x| x / p.total_mass())
}

#[test]
fn free_fall_accelerates_the_centre_of_mass_at_minus_g() {
    for level in ["ideal", "flexible", "backlash"] {
        for integ in ["rk2", "rk4"] {
            let m = model(&[
                ("plant.joint_level", s(level)),
                ("plant.integrator", s(integ)),
            ]);
            let g = m.plant.gravity_mps2;
            let init = flying(&m, 100.0);
            let mut p = plant(m, &init);
            // Torques are internal: they must not move the centre of mass.
            for leg in 0..6 {
                p.set_torque_command(leg, [5.0, -3.0]);
            }
            let (x0, v0) = p.centre_of_mass();
            for _ in 0..10_000 {
                p.step().unwrap();
                let a = com_acceleration(&p);
                assert!(
                    (a[1] + g).abs() < 1e-9 * g && a[0].abs() < 1e-9 * g,
                    "{level}: a_com = {a:?}"
                );
            }
            let (x1, v1) = p.centre_of_mass();
            let t = p.time();
            // Along the integrated trajectory: exact up to the integrator's truncation.
            let tol = if integ == "rk4" { 1e-9 } else { 1e-5 };
            assert!(
                (v1[1] - v0[1] + g * t).abs() < tol * g * t,
                "{level} {integ}: v_y change {}",
                v1[1] - v0[1]
            );
            assert!(
                (v1[0] - v0[0]).abs() < tol * g * t,
                "{level} {integ}: v_x change {}",
                v1[0] - v0[0]
            );
            let fall = x1[1] - x0[1] - v0[1] * t;
            assert!(
                (fall + 0.5 * g * t * t).abs() < tol * g * t * t,
                "{level} {integ}: fall {fall}"
            );
            assert!(p.legs().iter().all(|l| l.ground_force == [0.0, 0.0]));
        }
    }
}

/// Joint torques that hold a leg at `theta` carrying its share M g of the weight.
fn holding_torque(m: &Model, theta: [f64; 2]) -> [f64; 2] {
    let ch = plant::dynamics::Chain::new(m);
    let q = [0.0, 0.0, theta[0], theta[1]];
    let g = ch.gravity(&q);
    let jf = ch.foot_jacobian(&q);
    let fy = ch.mass * m.plant.gravity_mps2;
    [g[2] - jf[1][2] * fy, g[3] - jf[1][3] * fy]
}

#[test]
fn static_stance_carries_the_total_weight() {
    for level in ["ideal", "flexible", "backlash"] {
        let m = model(&[("plant.joint_level", s(level))]);
        // Feet at their static sinkage M g / K_y, so the stance starts near equilibrium.
        let sink =
            plant::dynamics::Chain::new(&m).mass * m.plant.gravity_mps2 / m.ground.stiffness[1];
        let init = stance(&m, 0.9, 0.0, -sink);
        let tau = holding_torque(&m, init[0].theta);
        let mut p = plant(m.clone(), &init);
        for leg in 0..6 {
            p.set_torque_command(leg, tau);
        }
        run(&mut p, 0.1);
        let weight = p.total_mass() * m.plant.gravity_mps2;
        let mut mean = 0.0;
        let n = 2000;
        for _ in 0..n {
            p.step().unwrap();
            assert!(
                p.legs().iter().all(|l| l.contact),
                "{level}: every foot stays down"
            );
            mean += p.legs().iter().map(|l| l.ground_force[1]).sum::<f64>() / f64::from(n);
        }
        let rel = (mean - weight).abs() / weight;
        assert!(
            rel < 1e-3,
            "{level}: ground forces {mean} N vs weight {weight} N ({rel:e})"
        );
        let fx: f64 = p.legs().iter().map(|l| l.ground_force[0]).sum();
        assert!(
            fx.abs() < 1e-3 * weight,
            "{level}: net horizontal force {fx}"
        );
    }
}

fn trajectory(integrator: &str, rate: f64) -> Vec<f64> {
    let m = model(&[
        ("plant.joint_level", s("ideal")),
        ("plant.integrator", s(integrator)),
        ("plant.rate_hz", f(rate)),
    ]);
    let init = flying(&m, 100.0);
    let mut p = plant(m, &init);
    for leg in 0..6 {
        p.set_torque_command(leg, [2.0, -1.0]);
    }
    run(&mut p, 0.5);
    p.legs()
        .iter()
        .flat_map(|l| {
            [
                l.hip[0], l.hip[1], l.theta[0], l.theta[1], l.motor[0], l.motor[1],
            ]
        })
        .collect()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn halving_the_step_shows_the_integrator_order() {
    for (integ, rates, want) in [
        ("rk2", [2000.0, 4000.0, 8000.0], 4.0),
        ("rk4", [1000.0, 2000.0, 4000.0], 16.0),
    ] {
        let x = rates.map(|r| trajectory(integ, r));
        let e1 = dist(&x[0], &x[1]);
        let e2 = dist(&x[1], &x[2]);
        let ratio = e1 / e2;
        assert!(
            e2 > 1e-13,
            "{integ}: differences {e2:e} too small to measure"
        );
        assert!(
            (ratio / want - 1.0).abs() < 0.25,
            "{integ}: error ratio {ratio} (want about {want}; e1 {e1:e}, e2 {e2:e})"
        );
    }
}
