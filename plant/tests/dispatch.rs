//! The run-time dispatched SIMD paths give the same bits as each other (and so as the scalar
//! kernels the lanes mirror), on every joint level, ground law, integrator and leg count.

mod common;
use common::{ik, plant};
use plant::Param;
use plant::{Dispatch, LegInit, Model, Plant};

/// A hip-height spread drop with time-varying torques: contacts, impacts, engagement, lift-off.
fn run(m: &Model, d: Dispatch, steps: usize) -> Vec<u64> {
    let n = m.n_legs();
    let init: Vec<LegInit> = (0..n)
        .map(|i| LegInit {
            hip: [-((i / 2) as f64), 0.905 + 0.004 * (i % 3) as f64],
            hip_vel: [0.01 * i as f64, 0.0],
            theta: ik(0.5, 0.5, [0.05 * ((i % 4) as f64 - 1.5), -0.9]),
            theta_dot: [0.1 * (i as f64 - 2.0), 0.0],
        })
        .collect();
    let mut p = Plant::with_dispatch(m.clone(), &init, d).unwrap();
    assert_eq!(p.dispatch(), d);
    let mut bits = Vec::new();
    for s in 0..steps {
        if s % 20 == 0 {
            for leg in 0..n {
                let ph = s as f64 * 2e-4 + leg as f64 * 1.1;
                p.set_torque_command(
                    leg,
                    [60.0 * (ph * 6.0).sin() - 40.0, 40.0 * (ph * 4.0).cos()],
                );
            }
        }
        if p.step().is_err() {
            bits.push(u64::MAX);
            break;
        }
        if s % 5 == 0 {
            for o in p.legs() {
                for v in [
                    o.theta,
                    o.theta_dot,
                    o.theta_ddot,
                    o.motor_dot,
                    o.hip,
                    o.hip_vel,
                    o.foot,
                    o.ground_force,
                    o.tau_inertial,
                ] {
                    bits.extend(v.map(f64::to_bits));
                }
                bits.push(o.contact as u64 + 2 * (o.backlash_impacts[0] + o.backlash_impacts[1]));
            }
            let e = p.energy();
            bits.extend(
                [
                    e.kinetic,
                    e.potential(),
                    e.dissipated.total(),
                    e.actuator_work,
                ]
                .map(f64::to_bits),
            );
        }
    }
    bits
}

#[test]
fn this_cpu_dispatches_to_avx2_when_it_has_it() {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        assert_eq!(Dispatch::detect(), Dispatch::Avx2);
        let m = Model::paper_default();
        let init = common::stance(&m, 0.9, 0.0, 0.0);
        assert_eq!(plant(m, &init).dispatch(), Dispatch::Avx2);
    }
}

#[test]
fn avx2_and_sse2_paths_give_identical_bits() {
    // Fails (not skips) where AVX2 is missing: the test is meant to run the AVX2 path.
    assert!(
        Dispatch::Avx2.available(),
        "this test needs a CPU with AVX2 to compare the two paths"
    );
    let s = |x: &str| Param::Word(x.into());
    let cases: Vec<Vec<(&str, Param)>> = vec![
        vec![],
        vec![("plant.joint_level", s("flexible"))],
        vec![("plant.joint_level", s("ideal"))],
        vec![
            ("plant.ground_model", s("linear")),
            ("plant.soil", s("compact-clay")),
        ],
        vec![("plant.integrator", s("rk4")), ("plant.soil", s("sand"))],
        vec![("plant.coulomb_friction", Param::Number(0.3))],
    ];
    for sets in &cases {
        for n in [4, 6, 8, 12] {
            let mut m = Model::paper_default();
            m.set("robot.legs", n as i64).unwrap();
            for (k, v) in sets {
                m.set(k, v.clone()).unwrap();
            }
            let a = run(&m, Dispatch::Avx2, 4000);
            let b = run(&m, Dispatch::Sse2, 4000);
            assert!(a.len() > 100, "{sets:?} n = {n}: too short a run");
            assert!(a == b, "{sets:?} n = {n}: AVX2 and SSE2 paths differ");
        }
    }
}
