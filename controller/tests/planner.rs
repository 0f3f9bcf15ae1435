//! Planner (eq. 1-3): continuity, step advance, clearance, lift-off/touchdown speed, derivatives.

use controller::{Gait, LegConfig, Phase, Planner, TimeOrigin, Trajectory};

fn configs() -> Vec<LegConfig> {
    let mut v = Vec::new();
    for gait in Gait::ALL {
        for trajectory in Trajectory::ALL {
            for (n, beta) in [(6u8, 0.5f32), (6, 0.35), (4, 0.75)] {
                for leg in 1..=n {
                    let mut c = LegConfig::paper_default(leg, n);
                    c.gait = gait;
                    c.trajectory = trajectory;
                    c.duty_factor = beta;
                    // Both origins for the sinusoids; the cycloid's other
                    // origin is in `touchdown_origin_is_the_lift_off_plan_shifted`.
                    c.time_origin = if trajectory == Trajectory::Cycloid || leg % 2 == 0 {
                        TimeOrigin::Liftoff
                    } else {
                        TimeOrigin::Touchdown
                    };
                    v.push(c);
                }
            }
        }
    }
    v
}

#[test]
fn positions_are_continuous_tick_to_tick() {
    for cfg in configs() {
        let p = Planner::new(&cfg);
        let dt = 1.0 / cfg.control_rate_hz;
        let mut prev = p.at_tick(0);
        for k in 1..3 * 2000 {
            let cur = p.at_tick(k);
            for (a, b, what) in [(prev.foot, cur.foot, "foot"), (prev.hip, cur.hip, "hip")] {
                for i in 0..2 {
                    let bound = a.v[i].abs().max(b.v[i].abs()) * dt * 1.01 + 2e-6;
                    let jump = (b.p[i] - a.p[i]).abs();
                    assert!(
                        jump <= bound,
                        "{} leg {} tick {k}: {what}[{i}] jumps {jump}",
                        cfg.gait.name(),
                        cfg.leg
                    );
                }
            }
            // The foot-hip vector agrees with the absolute positions.
            for i in 0..2 {
                assert!((cur.d.p[i] - (cur.foot.p[i] - cur.hip.p[i])).abs() < 1e-5);
            }
            prev = cur;
        }
    }
}

/// Lift-off times of leg `cfg.leg` within [0, 3T): phi T + c T.
fn lift_offs(cfg: &LegConfig, p: &Planner) -> Vec<f32> {
    let t_cycle = cfg.step_length / cfg.body_velocity;
    (0..3).map(|c| (p.phase() + c as f32) * t_cycle).collect()
}

#[test]
fn transfer_advances_step_length_and_reaches_clearance() {
    for cfg in configs() {
        let p = Planner::new(&cfg);
        let t_cycle = cfg.step_length / cfg.body_velocity;
        let tt = (1.0 - cfg.duty_factor) * t_cycle;
        for t0 in lift_offs(&cfg, &p) {
            let lift = p.at(t0 + 1e-5);
            let land = p.at(t0 + tt + 1e-5);
            assert_eq!(lift.phase, Phase::Transfer);
            assert_eq!(land.phase, Phase::Support);
            let before = p.at(t0 - 1e-5);
            assert_eq!(before.phase, Phase::Support);
            assert!(
                (land.foot.p[0] - before.foot.p[0] - cfg.step_length).abs() < 1e-4,
                "advance {}",
                land.foot.p[0] - before.foot.p[0]
            );
            assert_eq!(land.foot.p[1], 0.0);
            let mid = p.at(t0 + 0.5 * tt);
            assert!((mid.foot.p[1] - cfg.foot_clearance).abs() < 1e-5);
            // F_C is the maximum.
            for i in 0..100 {
                let y = p.at(t0 + tt * i as f32 / 100.0).foot.p[1];
                assert!(y <= cfg.foot_clearance + 1e-6 && y >= -1e-7);
            }
            // Support: the foot is where the hip is at mid-stance (+ O_i).
            let mid_stance = t0 + tt + 0.5 * cfg.duty_factor * t_cycle;
            let ms = p.at(mid_stance);
            assert!((ms.foot.p[0] - ms.hip.p[0] - cfg.foot_offset).abs() < 1e-4);
            assert!((ms.hip.p[1] - cfg.body_height).abs() < 1e-7);
        }
    }
}

#[test]
fn cycloid_has_zero_velocity_at_lift_off_and_touchdown() {
    for cfg in configs()
        .into_iter()
        .filter(|c| c.trajectory == Trajectory::Cycloid)
    {
        let p = Planner::new(&cfg);
        let tt = (1.0 - cfg.duty_factor) * cfg.step_length / cfg.body_velocity;
        for t0 in lift_offs(&cfg, &p) {
            for t in [t0 + 1e-6, t0 + tt - 1e-6] {
                let v = p.at(t).foot.v;
                assert!(v[0].abs() < 1e-3 && v[1].abs() < 1e-3, "v = {v:?} at {t}");
            }
        }
    }
}

#[test]
fn analytic_derivatives_match_finite_differences() {
    let h = 1e-3f32;
    for cfg in configs() {
        let p = Planner::new(&cfg);
        let t_cycle = cfg.step_length / cfg.body_velocity;
        let tt = (1.0 - cfg.duty_factor) * t_cycle;
        let t0 = p.phase() * t_cycle;
        for i in 1..40 {
            // Inside the transfer and inside the support, away from the switches.
            for t in [
                t0 + tt * i as f32 / 40.0,
                t0 + tt + (t_cycle - tt) * i as f32 / 40.0,
            ] {
                let (a, b, c) = (p.at(t - h), p.at(t), p.at(t + h));
                // Skip switches, and the sine's fold at mid-transfer (its jerk jumps
                // there, so a central difference of v is only first-order accurate).
                let fold = cfg.trajectory != Trajectory::Cycloid && i == 20;
                if a.phase != c.phase || fold {
                    continue;
                }
                for (pa, pb, pc, what) in [(a.foot, b.foot, c.foot, "foot"), (a.d, b.d, c.d, "d")] {
                    for k in 0..2 {
                        let v_fd = (pc.p[k] - pa.p[k]) / (2.0 * h);
                        let a_fd = (pc.v[k] - pa.v[k]) / (2.0 * h);
                        let tol_v = 2e-3 * (1.0 + pb.v[k].abs());
                        let tol_a = 1e-2 * (1.0 + pb.a[k].abs());
                        assert!(
                            (v_fd - pb.v[k]).abs() < tol_v,
                            "{} {what} v[{k}] at {t}: {v_fd} vs {}",
                            cfg.gait.name(),
                            pb.v[k]
                        );
                        assert!(
                            (a_fd - pb.a[k]).abs() < tol_a,
                            "{} {what} a[{k}] at {t}: {a_fd} vs {}",
                            cfg.gait.name(),
                            pb.a[k]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn hip_follows_eq_3_and_long_runs_keep_the_phase() {
    let cfg = LegConfig::paper_default(3, 6);
    let p = Planner::new(&cfg);
    // Pair 1: x_H(0) = -S_P.
    let plan = p.at_tick(0);
    assert_eq!(plan.hip.p, [-cfg.stroke_pitch, cfg.body_height]);
    assert_eq!(plan.hip.v, [cfg.body_velocity, 0.0]);
    // After ~24 days of ticks the foot-hip vector is still exactly periodic.
    let k = 2000 * 1_000_000u32;
    let (a, b) = (p.at_tick(1234), p.at_tick(k + 1234));
    for i in 0..2 {
        assert!(
            (a.d.p[i] - b.d.p[i]).abs() < 1e-6,
            "{:?} vs {:?}",
            a.d.p,
            b.d.p
        );
    }
    assert_eq!(a.phase, b.phase);
}

/// Foot velocity at `t` from positions alone: the second-order one-sided
/// difference over `t, t + h, t + 2h` (`h` signed: negative looks back).
fn velocity_from_positions(p: &Planner, t: f32, h: f32) -> [f32; 2] {
    let x = [0.0, 1.0, 2.0].map(|k| p.at(t + k * h).foot.p);
    [0, 1].map(|i| (-3.0 * x[0][i] + 4.0 * x[1][i] - x[2][i]) / (2.0 * h))
}

#[test]
fn printed_sine_contact_velocities_are_those_of_model_md() {
    use std::f64::consts::PI;
    // (beta, lift-off x_dot, touchdown x_dot) as MODEL.md section 3.3 prints them, T = 1 s.
    for (beta, lift, land) in [(0.5f32, 1.0, 1.0), (0.35, 0.5385, 0.5385), (0.75, 3.0, 3.0)] {
        let mut cfg = LegConfig::paper_default(1, 6);
        cfg.trajectory = Trajectory::SinePrinted;
        cfg.duty_factor = beta;
        let p = Planner::new(&cfg);
        let t_cycle = cfg.step_length / cfg.body_velocity;
        let tt = (1.0 - beta) * t_cycle;
        // The closed forms of MODEL.md section 3.3.
        let (b, ls, tt64) = (f64::from(beta), f64::from(cfg.step_length), f64::from(tt));
        // x / L_S = s - (1 - beta) sin(2 pi s) / (2 pi), s = tau / t_T.
        let v_lift = ls / tt64 * (1.0 - (1.0 - b) * 0f64.cos());
        let v_land = ls / tt64 * (1.0 - (1.0 - b) * (2.0 * PI).cos());
        assert!(
            (v_lift - lift).abs() < 1e-3,
            "beta {beta}: lift-off {v_lift}"
        );
        assert!(
            (v_land - land).abs() < 1e-3,
            "beta {beta}: touchdown {v_land}"
        );
        for t0 in lift_offs(&cfg, &p) {
            let eps = 1e-5;
            let h = 1e-3;
            let after_lift = p.at(t0 + eps);
            let before_land = p.at(t0 + tt - eps);
            assert_eq!(after_lift.phase, Phase::Transfer);
            assert_eq!(before_land.phase, Phase::Transfer);
            for (plan, fd, v_x, what) in [
                (
                    after_lift,
                    velocity_from_positions(&p, t0 + eps, h),
                    v_lift,
                    "lift-off",
                ),
                (
                    before_land,
                    velocity_from_positions(&p, t0 + tt - eps, -h),
                    v_land,
                    "touchdown",
                ),
            ] {
                // The planner's own velocity, and the one its positions imply.
                for v in [plan.foot.v, fd] {
                    assert!(
                        (f64::from(v[0]) - v_x).abs() < 3e-3,
                        "beta {beta} {what}: x_dot {} vs {v_x}",
                        v[0]
                    );
                    assert!(v[1].abs() < 3e-3, "beta {beta} {what}: y_dot {}", v[1]);
                }
            }
            // The stroke closes: the foot lands L_S ahead of its lift-off point.
            let before = p.at(t0 - eps).foot.p[0];
            let land = p.at(t0 + tt + eps).foot.p[0];
            assert!((land - before - cfg.step_length).abs() < 1e-4);
        }
    }
}

#[test]
fn touchdown_origin_is_the_lift_off_plan_shifted() {
    for gait in Gait::ALL {
        for (n, beta) in [(6u8, 0.5f32), (6, 0.35), (4, 0.75)] {
            let t_cycle = 1.0f32;
            let t_s = beta * t_cycle;
            for leg in 1..=n {
                let mut lo = LegConfig::paper_default(leg, n);
                lo.gait = gait;
                lo.duty_factor = beta;
                let mut td = lo;
                td.time_origin = TimeOrigin::Touchdown;
                let (pl, pt) = (Planner::new(&lo), Planner::new(&td));
                if leg == 1 {
                    // Leg 1 is in support from t = 0 to t_S, in the air
                    // until T, and touches down again at T.
                    assert_eq!(pt.at(1e-4).phase, Phase::Support);
                    assert_eq!(pt.at(t_s - 1e-4).phase, Phase::Support);
                    assert_eq!(pt.at(t_s + 1e-4).phase, Phase::Transfer);
                    assert_eq!(pt.at(t_cycle - 1e-4).phase, Phase::Transfer);
                    assert_eq!(pt.at(t_cycle + 1e-4).phase, Phase::Support);
                }
                // The hip is where eq. (3) puts it under either origin
                // (within the f32 rounding of the lift-off point it is planned from).
                let (ht, hl) = (pt.at_tick(0).hip.p, pl.at_tick(0).hip.p);
                assert!(
                    (ht[0] - hl[0]).abs() < 1e-6 && ht[1] == hl[1],
                    "{ht:?} vs {hl:?}"
                );
                // Every leg's plan relative to its hip is the lift-off plan t_S earlier.
                for k in 0..40 {
                    let t = 1.1 + k as f32 * 0.0437;
                    let (a, b) = (pt.at(t), pl.at(t - t_s));
                    if a.phase != b.phase {
                        continue; // within rounding of a switch
                    }
                    for i in 0..2 {
                        assert!(
                            (a.d.p[i] - b.d.p[i]).abs() < 1e-4,
                            "{} beta {beta} leg {leg} t {t}: {:?} vs {:?}",
                            gait.name(),
                            a.d.p,
                            b.d.p
                        );
                    }
                }
            }
        }
    }
}
