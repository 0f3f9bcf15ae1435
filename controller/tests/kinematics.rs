//! Kinematics (eq. 4): IK/FK round trip over every gait's plan, f32 vs f64, Jacobian, eq. 4c.

use controller::{
    forward, inverse, jacobian, joint_reference, joint_reference_with_acceleration, Gait, IkError,
    LegConfig, Planner, Trajectory,
};

/// f64 reference IK, forward-knee branch, straight from MODEL.md section 2.
fn inverse_f64(d: [f64; 2], l: [f64; 2]) -> [f64; 2] {
    let r2 = d[0] * d[0] + d[1] * d[1];
    let c2 = (r2 - l[0] * l[0] - l[1] * l[1]) / (2.0 * l[0] * l[1]);
    let t2 = -c2.clamp(-1.0, 1.0).acos();
    let t1 = d[0].atan2(-d[1]) - (l[1] * t2.sin()).atan2(l[0] + l[1] * t2.cos());
    [t1, t2]
}

#[test]
fn round_trip_over_every_gait_and_f32_matches_f64() {
    let mut worst_p = 0.0f64;
    let mut worst_t = 0.0f64;
    for gait in Gait::ALL {
        for trajectory in Trajectory::ALL {
            for (n, beta) in [(6u8, 0.5f32), (6, 0.35), (4, 0.75), (8, 0.6)] {
                for leg in 1..=n {
                    let mut cfg = LegConfig::paper_default(leg, n);
                    cfg.gait = gait;
                    cfg.trajectory = trajectory;
                    cfg.duty_factor = beta;
                    let l = cfg.link_lengths;
                    let p = Planner::new(&cfg);
                    for k in (0..2000).step_by(3) {
                        let d = p.at_tick(k).d.p;
                        let th = inverse(d, l).expect("reachable");
                        assert!(th[1] < 0.0, "forward knee: theta2 = {}", th[1]);
                        let back = forward(th, l);
                        for i in 0..2 {
                            worst_p = worst_p.max((back[i] - d[i]).abs() as f64);
                        }
                        let r = inverse_f64([d[0] as f64, d[1] as f64], [l[0] as f64, l[1] as f64]);
                        for i in 0..2 {
                            worst_t = worst_t.max((th[i] as f64 - r[i]).abs());
                        }
                    }
                }
            }
        }
    }
    println!("IK->FK max {worst_p:.2e} m, f32 vs f64 IK max {worst_t:.2e} rad");
    assert!(worst_p <= 1e-5, "round trip error {worst_p} m");
    assert!(worst_t <= 1e-5, "f32 IK error {worst_t} rad");
}

#[test]
fn knee_is_ahead_of_the_hip_foot_line() {
    let l = [0.5, 0.5];
    let d = [0.1, -0.85];
    let th = inverse(d, l).unwrap();
    let knee = [l[0] * th[0].sin(), -l[0] * th[0].cos()];
    // Cross product (d x knee) > 0: the knee lies on the +x side of the line hip -> foot.
    let cross = d[0] * knee[1] - d[1] * knee[0];
    assert!(cross > 0.0, "knee {knee:?}");
}

#[test]
fn jacobian_matches_finite_differences() {
    let l = [0.5, 0.45];
    let h = 1e-3f32;
    for th in [[0.2f32, -0.7], [-0.4, -1.2], [0.9, -0.3]] {
        let j = jacobian(th, l);
        for c in 0..2 {
            let mut tp = th;
            let mut tm = th;
            tp[c] += h;
            tm[c] -= h;
            let (fp, fm) = (forward(tp, l), forward(tm, l));
            for r in 0..2 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (fd - j[r][c]).abs() < 1e-3,
                    "J[{r}][{c}] {} vs {fd}",
                    j[r][c]
                );
            }
        }
    }
}

#[test]
fn joint_reference_velocity_and_acceleration_are_consistent() {
    for trajectory in Trajectory::ALL {
        let mut cfg = LegConfig::paper_default(1, 6);
        cfg.trajectory = trajectory;
        let p = Planner::new(&cfg);
        let l = cfg.link_lengths;
        let h = 1e-3f32;
        for i in 1..50 {
            let t = i as f32 / 50.0 * 0.5; // inside leg 1's transfer [0, 0.5)
            if (t - 0.25).abs() < 2.0 * h {
                continue;
            }
            let (r, theta_ddot) = joint_reference_with_acceleration(&p.at(t), l).unwrap();
            assert_eq!(joint_reference(&p.at(t), l).unwrap(), r);
            let rm = joint_reference(&p.at(t - h), l).unwrap();
            let rp = joint_reference(&p.at(t + h), l).unwrap();
            // Eq. 4c: J theta_dot = d_dot.
            let j = jacobian(r.theta, l);
            let d_dot = p.at(t).d.v;
            for row in 0..2 {
                let jv = j[row][0] * r.theta_dot[0] + j[row][1] * r.theta_dot[1];
                assert!((jv - d_dot[row]).abs() < 1e-4);
            }
            for (k, &a) in theta_ddot.iter().enumerate() {
                let v_fd = (rp.theta[k] - rm.theta[k]) / (2.0 * h);
                let a_fd = (rp.theta_dot[k] - rm.theta_dot[k]) / (2.0 * h);
                assert!((v_fd - r.theta_dot[k]).abs() < 2e-3 * (1.0 + r.theta_dot[k].abs()));
                assert!(
                    (a_fd - a).abs() < 1e-2 * (1.0 + a.abs()),
                    "t {t} joint {k}: {a_fd} vs {a}"
                );
            }
        }
    }
}

#[test]
fn unreachable_and_bad_targets_are_errors() {
    let l = [0.5, 0.4];
    match inverse([0.0, -0.95], l) {
        Err(IkError::Unreachable { distance }) => assert!((distance - 0.95).abs() < 1e-6),
        other => panic!("{other:?}"),
    }
    // Inside the inner radius |L1 - L2| = 0.1.
    assert!(matches!(
        inverse([0.0, -0.05], l),
        Err(IkError::Unreachable { .. })
    ));
    assert_eq!(inverse([f32::NAN, -0.5], l), Err(IkError::NotFinite));
    assert_eq!(inverse([0.0, f32::INFINITY], l), Err(IkError::NotFinite));
    // Fully stretched: reachable, but eq. 4c is singular.
    let cfg = LegConfig::paper_default(1, 6);
    let mut plan = Planner::new(&cfg).at(0.7);
    plan.d.p = [0.0, -1.0];
    assert_eq!(inverse(plan.d.p, cfg.link_lengths), Ok([0.0, 0.0]));
    assert_eq!(
        joint_reference(&plan, cfg.link_lengths),
        Err(IkError::Singular { distance: 1.0 })
    );
}

proptest::proptest! {
    /// FK then IK recovers any forward-knee pose away from the singular stretch.
    #[test]
    fn fk_then_ik_recovers_the_pose(t1 in -1.5f32..1.5, t2 in -2.8f32..-0.05, l1 in 0.2f32..0.8, l2 in 0.2f32..0.8) {
        let th = inverse(forward([t1, t2], [l1, l2]), [l1, l2]).unwrap();
        proptest::prop_assert!((th[0] - t1).abs() < 1e-4 && (th[1] - t2).abs() < 1e-4, "{:?} vs {:?}", th, [t1, t2]);
    }
}
