//! The state machine: stale tick, NaN / out-of-range input, missed samples, unreachable
//! target, safe outputs, recovery, and configuration errors naming their field.

use controller::leg::{FORCE_LIMIT, THETA_LIMIT};
use controller::{
    joint_reference, ConfigError, ConfigField, Fault, InputField, LegConfig, LegController,
    Recovery, SafeOutput, Sample, State,
};

/// A controller of `cfg`, started, and a sample source that follows its reference exactly.
fn running(cfg: LegConfig) -> LegController {
    let mut c = LegController::new(cfg).unwrap();
    c.start();
    c
}

fn on_reference(c: &LegController, tick: u32, offset: f32) -> Sample {
    let r = joint_reference(&c.planner().at_tick(tick), c.config().link_lengths).unwrap();
    Sample {
        tick,
        theta: [r.theta[0] + offset, r.theta[1] - offset],
        foot_force: [0.0, 100.0],
    }
}

/// Runs ticks 0..n on reference with a small offset (nonzero torque); returns the last output.
fn warm_up(c: &mut LegController, n: u32) {
    for k in 0..n {
        let s = on_reference(c, k, 0.01);
        let out = c.tick(k, Some(&s));
        assert_eq!(out.state, State::Running);
        assert!(out.tau[0] != 0.0, "the law acts while running");
    }
}

#[test]
fn configured_outputs_zero_until_started() {
    let mut c = LegController::<4>::new(LegConfig::paper_default(2, 6)).unwrap();
    let s = on_reference(&c, 0, 0.1);
    let out = c.tick(0, Some(&s));
    assert_eq!(
        (out.state, out.tau, out.fault),
        (State::Configured, [0.0; 2], None)
    );
    c.start();
    let s = on_reference(&c, 1, 0.1);
    assert_ne!(c.tick(1, Some(&s)).tau, [0.0; 2]);
}

#[test]
fn stale_tick_faults_with_zero_output() {
    let mut c = running(LegConfig::paper_default(1, 6));
    warm_up(&mut c, 50);
    let stale = on_reference(&c, 48, 0.01);
    let out = c.tick(50, Some(&stale));
    assert_eq!(out.state, State::Faulted);
    assert_eq!(
        out.fault,
        Some(Fault::StaleSample {
            last_tick: 48,
            now: 50
        })
    );
    assert_eq!(out.tau, [0.0; 2]);
    // Latched: good samples do not clear it.
    for k in 51..60 {
        let s = on_reference(&c, k, 0.01);
        let out = c.tick(k, Some(&s));
        assert_eq!((out.state, out.tau), (State::Faulted, [0.0; 2]));
        assert_eq!(
            c.fault(),
            Some(Fault::StaleSample {
                last_tick: 48,
                now: 50
            })
        );
    }
    c.reset();
    assert_eq!((c.state(), c.fault()), (State::Configured, None));
    c.start();
    let s = on_reference(&c, 60, 0.01);
    assert_eq!(c.tick(60, Some(&s)).state, State::Running);
}

#[test]
fn nan_and_out_of_range_inputs_fault_naming_the_field() {
    let cases = [
        ([f32::NAN, 0.0], [0.0, 0.0], InputField::Theta1),
        ([0.0, 1.5 * THETA_LIMIT], [0.0, 0.0], InputField::Theta2),
        ([0.0, -0.5], [f32::INFINITY, 0.0], InputField::ForceX),
        ([0.0, -0.5], [0.0, -2.0 * FORCE_LIMIT], InputField::ForceY),
    ];
    for (theta, foot_force, field) in cases {
        let mut c = running(LegConfig::paper_default(1, 6));
        warm_up(&mut c, 10);
        let out = c.tick(
            10,
            Some(&Sample {
                tick: 10,
                theta,
                foot_force,
            }),
        );
        assert_eq!(out.state, State::Faulted);
        match out.fault {
            Some(Fault::BadInput { field: f, value }) => {
                assert_eq!(f, field);
                let want = match field {
                    InputField::Theta1 => theta[0],
                    InputField::Theta2 => theta[1],
                    InputField::ForceX => foot_force[0],
                    InputField::ForceY => foot_force[1],
                };
                assert!(value == want || (value.is_nan() && want.is_nan()));
            }
            other => panic!("{field:?}: {other:?}"),
        }
        assert_eq!(out.tau, [0.0; 2]);
    }
}

#[test]
fn missed_samples_are_held_until_the_watchdog_expires() {
    let mut cfg = LegConfig::paper_default(1, 6);
    cfg.watchdog_ticks = 3;
    let mut c = running(cfg);
    warm_up(&mut c, 20);
    for k in 20..23 {
        let out = c.tick(k, None);
        assert_eq!(out.state, State::Running, "tick {k}: within the watchdog");
        assert_ne!(out.tau, [0.0; 2], "the last sample is held");
    }
    let out = c.tick(23, None);
    assert_eq!(out.fault, Some(Fault::MissedSamples { count: 4 }));
    assert_eq!(out.tau, [0.0; 2]);
    // A fresh sample resets the count: 3 missing, one good, 3 missing never faults.
    let mut c = running(cfg);
    warm_up(&mut c, 5);
    for k in 5..40 {
        let out = if k % 4 == 0 {
            c.tick(k, Some(&on_reference(&c, k, 0.01)))
        } else {
            c.tick(k, None)
        };
        assert_eq!(out.state, State::Running, "tick {k}");
    }
}

#[test]
fn unreachable_target_is_a_config_error_and_a_runtime_fault() {
    let mut cfg = LegConfig::paper_default(3, 6);
    cfg.body_height = 1.2; // > L1 + L2 = 1.0
    match LegController::<4>::new(cfg) {
        Err(ConfigError::Unreachable { leg, distance, .. }) => {
            assert_eq!(leg, 3);
            assert!(distance > 1.0, "{distance}");
        }
        other => panic!("{other:?}"),
    }
    // Reachable except at the end of the stroke: hip 0.9 m high, stroke 0.9 m.
    let mut cfg = LegConfig::paper_default(1, 6);
    cfg.duty_factor = 0.9;
    let err = LegController::<4>::new(cfg).unwrap_err();
    assert!(
        matches!(err, ConfigError::Unreachable { leg: 1, .. }),
        "{err:?}"
    );
    // Without the start-up scan the same plan faults while running, with the safe output.
    cfg.safe_output = SafeOutput::Damping { kd: [5.0, 5.0] };
    let mut c = LegController::<4>::new_unchecked(cfg).unwrap();
    c.start();
    let mut faulted_at = None;
    let mut last_theta = [0.0f32, -0.5];
    for k in 0..2000u32 {
        let s = match joint_reference(&c.planner().at_tick(k), cfg.link_lengths) {
            Ok(r) => r.theta,
            Err(_) => [last_theta[0] + 0.001, last_theta[1]],
        };
        last_theta = s;
        let out = c.tick(
            k,
            Some(&Sample {
                tick: k,
                theta: s,
                foot_force: [0.0; 2],
            }),
        );
        if out.state == State::Faulted {
            match out.fault {
                Some(Fault::Unreachable { tick, distance }) => {
                    assert_eq!(tick, k);
                    assert!(distance > 1.0);
                }
                other => panic!("{other:?}"),
            }
            faulted_at = Some(k);
            break;
        }
    }
    let k = faulted_at.expect("the plan leaves the workspace within a cycle");
    // In fault with damping: tau = -kd theta_dot, theta_dot by backward difference.
    let s = Sample {
        tick: k + 1,
        theta: [last_theta[0] + 0.002, last_theta[1] - 0.001],
        foot_force: [0.0; 2],
    };
    let out = c.tick(k + 1, Some(&s));
    assert_eq!(out.state, State::Faulted);
    let rate = 2000.0;
    assert!(
        (out.tau[0] - (-5.0 * 0.002 * rate)).abs() < 0.05,
        "{:?}",
        out.tau
    );
    assert!(
        (out.tau[1] - (5.0 * 0.001 * rate)).abs() < 0.05,
        "{:?}",
        out.tau
    );
}

#[test]
fn damping_output_is_clamped_and_zero_without_a_fresh_sample() {
    let mut cfg = LegConfig::paper_default(1, 6);
    cfg.safe_output = SafeOutput::Damping { kd: [1000.0, 1.0] };
    let mut c = running(cfg);
    warm_up(&mut c, 10);
    let bad = Sample {
        tick: 10,
        theta: [f32::NAN, 0.0],
        foot_force: [0.0; 2],
    };
    assert_eq!(c.tick(10, Some(&bad)).state, State::Faulted);
    let s11 = on_reference(&c, 11, 0.0);
    c.tick(11, Some(&s11));
    let mut s12 = on_reference(&c, 12, 0.0);
    s12.theta = [s11.theta[0] + 0.01, s11.theta[1] + 0.01]; // 20 rad/s
    let out = c.tick(12, Some(&s12));
    assert_eq!(out.tau[0], -cfg.torque_max);
    assert!(out.saturated[0]);
    assert!((out.tau[1] + 20.0).abs() < 0.01, "{}", out.tau[1]);
    assert_eq!(c.tick(13, None).tau, [0.0; 2]);
}

#[test]
fn auto_recovery_after_good_ticks() {
    let mut cfg = LegConfig::paper_default(1, 6);
    cfg.recovery = Recovery::AutoAfter(5);
    let mut c = running(cfg);
    warm_up(&mut c, 10);
    c.tick(10, None);
    let out = c.tick(11, Some(&on_reference(&c, 3, 0.0)));
    assert_eq!(
        out.fault,
        Some(Fault::StaleSample {
            last_tick: 3,
            now: 11
        })
    );
    for k in 12..16 {
        let out = c.tick(k, Some(&on_reference(&c, k, 0.01)));
        assert_eq!(out.state, State::Faulted, "tick {k}");
    }
    let out = c.tick(16, Some(&on_reference(&c, 16, 0.01)));
    assert_eq!((out.state, out.fault), (State::Running, None));
    let out = c.tick(17, Some(&on_reference(&c, 17, 0.01)));
    assert_ne!(out.tau, [0.0; 2]);
}

#[test]
fn config_errors_name_field_value_and_range() {
    let base = LegConfig::paper_default(1, 6);
    let field_of = |cfg: LegConfig| match LegController::<4>::new(cfg) {
        Err(ConfigError::OutOfRange {
            field,
            value,
            min,
            max,
        }) => {
            assert!(!(value >= min && value <= max) || field == ConfigField::NLegs);
            field
        }
        other => panic!("{other:?}"),
    };
    let mut c = base;
    c.n_legs = 5;
    assert_eq!(field_of(c), ConfigField::NLegs);
    let mut c = base;
    c.leg = 7;
    assert_eq!(field_of(c), ConfigField::Leg);
    let mut c = base;
    c.leg = 0;
    assert_eq!(field_of(c), ConfigField::Leg);
    let mut c = base;
    c.duty_factor = 1.0;
    assert_eq!(field_of(c), ConfigField::DutyFactor);
    let mut c = base;
    c.body_velocity = f32::NAN;
    assert_eq!(field_of(c), ConfigField::BodyVelocity);
    let mut c = base;
    c.gains[1].alpha = 0.0;
    assert_eq!(field_of(c), ConfigField::Alpha(1));
    let mut c = base;
    c.link_lengths[0] = -0.5;
    assert_eq!(field_of(c), ConfigField::LinkLength(0));
    let mut c = base;
    c.torque_max = 0.0;
    assert_eq!(field_of(c), ConfigField::TorqueMax);
    let mut c = base;
    c.safe_output = SafeOutput::Damping { kd: [1.0, -1.0] };
    assert_eq!(field_of(c), ConfigField::DampingGain(1));
    assert!(matches!(
        LegController::<0>::new(base),
        Err(ConfigError::OutOfRange {
            field: ConfigField::PadeOrder,
            ..
        })
    ));
    assert!(LegController::<8>::new(base).is_ok());
    // The default config is the paper's (Tables I, IV).
    assert!(base.validate().is_ok());
    assert_eq!((base.gains[0].kp, base.gains[1].kp), (1500.0, 4000.0));
    assert_eq!(
        (base.gains[0].k_alpha, base.gains[1].k_alpha),
        (300.0, 10.0)
    );
}
