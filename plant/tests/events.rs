//! Ground signatures, backlash impacts, saturation, encoder side, divergence guard, rate estimate.

mod common;
use common::{plant, stance};
use plant::joint::{gear_event, impact, rates, saturate, JointParams};
use plant::Param;
use plant::{Gear, JointLevel, Model, Quantity};

fn with(pairs: &[(&str, &str)]) -> Model {
    let mut m = Model::paper_default();
    for (k, v) in pairs {
        m.set(k, Param::Word((*v).into())).unwrap();
    }
    m
}

/// Drops the robot from `drop` m above ground contact and returns, per step, leg 0's (contact, f_y, foot v_y).
fn drop_test(m: Model, drop: f64, steps: usize) -> Vec<(bool, f64, f64)> {
    let init = stance(&m, 0.9 + drop, 0.0, drop);
    let mut p = plant(m, &init);
    (0..steps)
        .map(|_| {
            p.step().unwrap();
            let l = p.leg(0);
            (l.contact, l.ground_force[1], l.foot_vel[1])
        })
        .collect()
}

#[test]
fn linear_ground_jumps_at_touchdown_and_can_pull() {
    let m = with(&[
        ("plant.ground_model", "linear"),
        ("plant.soil", "compact-clay"),
        ("plant.joint_level", "ideal"),
    ]);
    let b_y = m.ground_params().damping[1];
    let trace = drop_test(m, 0.01, 6000);
    let first = trace.iter().position(|t| t.0).expect("touchdown");
    let (_, f, v) = trace[first];
    // At touchdown the damper alone gives -B v: a jump, not a ramp from zero.
    assert!(
        f > 0.9 * b_y * (-v),
        "touchdown force {f} vs B v = {}",
        b_y * -v
    );
    assert!(f > 100.0);
    assert!(
        trace.iter().any(|t| t.0 && t.1 < 0.0),
        "the linear ground pulls (f_y < 0) before lift-off"
    );
}

#[test]
fn nonlinear_ground_starts_from_zero_force() {
    let m = with(&[("plant.joint_level", "ideal")]);
    let trace = drop_test(m, 0.01, 6000);
    let first = trace.iter().position(|t| t.0).expect("touchdown");
    let (_, f, v) = trace[first];
    let b_lin = plant::Model::paper_default()
        .soil("compact-clay")
        .unwrap()
        .damping[1];
    // The first sample is up to one step after touchdown; the linear law would already give B v.
    assert!(
        f.abs() < 0.1 * b_lin * (-v),
        "non-linear touchdown force {f} vs linear {}",
        b_lin * -v
    );
    // ... and the force then ramps up with the penetration.
    assert!(trace[first + 1].1 > f && trace[first + 2].1 > trace[first + 1].1);
}

#[test]
fn impacts_conserve_momentum_and_reverse_relative_velocity() {
    let m = Model::paper_default();
    for j in 0..2 {
        let p = JointParams::new(&m, j);
        for (vm, vt) in [(3.0, -1.0), (-0.5, 2.0), (10.0, 9.0)] {
            let (vm2, vt2) = impact(&p, vm, vt);
            let mom = p.j_m * vm + p.j_t * vt;
            assert!((p.j_m * vm2 + p.j_t * vt2 - mom).abs() < 1e-14 * (1.0 + mom.abs()));
            let e = p.restitution;
            assert!(((vm2 - vt2) + e * (vm - vt)).abs() < 1e-12 * (vm - vt).abs());
        }
        // Through the step-boundary logic: an approaching pair beyond h/2 impacts.
        let (mut mv, mut tv) = (2.0, -1.0);
        let ev = gear_event(
            &p,
            Gear::Free,
            0.0,
            0.0,
            1e-2,
            p.j_t,
            false,
            1.01 * p.half_gap,
            &mut mv,
            &mut tv,
        );
        assert!(ev.impact && ev.gear == Gear::Free);
        assert!(((mv - tv) + p.restitution * 3.0).abs() < 1e-12);
        // A slow rebound engages (plastic, common velocity).
        let (mut mv, mut tv) = (1.0e-3, 0.0);
        let ev = gear_event(
            &p,
            Gear::Free,
            0.0,
            0.0,
            1e-2,
            p.j_t,
            false,
            1.01 * p.half_gap,
            &mut mv,
            &mut tv,
        );
        assert_eq!(ev.gear, Gear::Engaged(1));
        assert_eq!(mv, tv);
    }
}

#[test]
fn no_torque_passes_inside_the_dead_zone() {
    let m = Model::paper_default();
    let p = JointParams::new(&m, 0);
    let a = rates(
        JointLevel::Backlash,
        &p,
        Gear::Free,
        0.0,
        0.1,
        0.0,
        0.1,
        0.0,
        0.1003,
        0.0,
    );
    let b = rates(
        JointLevel::Backlash,
        &p,
        Gear::Free,
        300.0,
        0.1,
        0.0,
        0.1,
        0.0,
        0.1003,
        0.0,
    );
    assert_eq!(
        a.tau_link, b.tau_link,
        "the motor torque does not reach the link"
    );
    assert_eq!(a.trans_acc, b.trans_acc, "nor the transmission output");
    assert!(b.motor_acc > a.motor_acc);
    // Engaged, it does.
    let c = rates(
        JointLevel::Backlash,
        &p,
        Gear::Engaged(1),
        300.0,
        0.1,
        0.0,
        0.1,
        0.0,
        0.1003,
        0.0,
    );
    assert!(c.trans_acc > a.trans_acc);

    // In the plant: a motor torque inside the gap leaves the link untouched until the gap closes.
    let m = with(&[]);
    let init = common::flying(&m, 100.0);
    let mut quiet = plant(m.clone(), &init);
    let mut driven = plant(m, &init);
    driven.set_torque_command(0, [5.0, 0.0]);
    let mut closed_at = None;
    for k in 0..200 {
        quiet.step().unwrap();
        driven.step().unwrap();
        let touched =
            |p: &plant::Plant| p.leg(0).backlash_impacts != [0, 0] || p.gear(0) != [Gear::Free; 2];
        if touched(&driven) || touched(&quiet) {
            closed_at = Some(k);
            break;
        }
        assert_eq!(
            driven.leg(0).theta,
            quiet.leg(0).theta,
            "step {k}: link moved through an open gap"
        );
        assert_ne!(driven.leg(0).motor, quiet.leg(0).motor);
    }
    assert!(
        closed_at.is_some_and(|k| k >= 3),
        "the gap stays open a few steps, then closes: {closed_at:?}"
    );
}

#[test]
fn backlash_chatters_and_engages_under_load() {
    let m = Model::paper_default();
    let init = common::stance(&m, 0.9, 0.0, -5e-4);
    let mut p = plant(m, &init);
    for leg in 0..6 {
        p.set_torque_command(leg, [2.0, 35.0]);
    }
    common::run(&mut p, 0.1);
    let imp = p.leg(0).backlash_impacts;
    assert!(imp[1] >= 2, "impacts {imp:?}");
    assert!(p.gear(0).contains(&Gear::Engaged(1)), "{:?}", p.gear(0));
    assert!(p.energy().dissipated.backlash_impacts > 0.0);
}

#[test]
fn saturation_and_encoder_side() {
    let m = with(&[
        ("plant.encoder", "motor"),
        ("plant.joint_level", "flexible"),
    ]);
    let init = common::flying(&m, 100.0);
    let mut p = plant(m, &init);
    p.set_torque_command(2, [1000.0, -50.0]);
    p.step().unwrap();
    let l = p.leg(2);
    assert_eq!(l.tau_cmd, [1000.0, -50.0]);
    assert_eq!(l.tau_motor, [400.0, -50.0]);
    assert_eq!(l.saturated, [true, false]);
    assert_eq!(l.encoder, l.motor);
    assert_ne!(l.motor, l.theta);
    assert_eq!(saturate(f64::NAN, 400.0), (0.0, true));
    assert_eq!(saturate(-401.0, 400.0), (-400.0, true));
}

#[test]
fn other_leg_counts_run() {
    for n in [4i64, 8, 12] {
        let mut m = Model::paper_default();
        m.set("robot.legs", n).unwrap();
        let init = stance(&m, 0.9, 0.0, 0.0);
        let mut p = plant(m, &init);
        common::run(&mut p, 0.05);
        assert_eq!(p.legs().len(), n as usize);
        assert!(p.legs().iter().all(|l| l.contact));
    }
    let m = Model::paper_default();
    assert!(plant::Plant::new(m, &[]).is_err());
}

#[test]
fn divergence_names_step_leg_quantity_and_keeps_the_state() {
    // Concrete is far too stiff for explicit RK2 at 20 kHz: the estimate says so, and the run diverges.
    let m = with(&[
        ("plant.soil", "concrete"),
        ("plant.ground_model", "linear"),
        ("plant.contact_solver", "explicit"),
    ]);
    let need = plant::stable_rate_estimate(&m);
    assert!(need > 20000.0, "concrete needs {need} Hz");
    let init = stance(&m, 0.9, 0.0, -1e-4);
    let mut p = plant(m, &init);
    let mut last = *p.leg(0);
    let mut err = None;
    for _ in 0..20000 {
        let before = p.legs().to_vec();
        match p.step() {
            Ok(()) => last = *p.leg(0),
            Err(e) => {
                assert_eq!(p.legs(), &before[..], "outputs of the last good step stay");
                err = Some(e);
                break;
            }
        }
    }
    let e = err.expect("concrete at 20 kHz diverges");
    assert_eq!(e.step, p.steps());
    assert!(e.leg < 6);
    assert!(matches!(
        e.quantity,
        Quantity::Penetration | Quantity::JointSpeed(_) | Quantity::NonFinite(_)
    ));
    let msg = e.to_string();
    assert!(
        msg.contains(&format!("step {}", e.step)) && msg.contains(&format!("leg {}", e.leg + 1)),
        "{msg}"
    );
    assert!(last.theta.iter().all(|x| x.is_finite()));
}

#[test]
fn rate_estimate_accepts_clay_and_the_run_is_stable() {
    let m = Model::paper_default();
    let need = plant::stable_rate_estimate(&m);
    assert!(
        need < 20000.0 && need > 1000.0,
        "compact clay needs {need} Hz"
    );
    for soil in ["wood", "concrete"] {
        let mut s = m.clone();
        s.set("plant.soil", soil).unwrap();
        s.set("plant.contact_solver", "explicit").unwrap();
        assert!(plant::stable_rate_estimate(&s) > 20000.0, "{soil}");
        // With the contact stepped implicitly (`auto` picks it here) the ground no longer limits.
        s.set("plant.contact_solver", "auto").unwrap();
        assert!(plant::stable_rate_estimate(&s) < 20000.0, "{soil} implicit");
    }
    // The default hexapod (backlash, K_T = 1e5, non-linear clay) under load for 0.5 s at 20 kHz.
    let init = stance(&m, 0.9, 0.0, -5e-4);
    let mut p = plant(m, &init);
    for leg in 0..6 {
        p.set_torque_command(leg, [2.0, 35.0]);
    }
    common::run(&mut p, 0.5);
    assert!(p
        .legs()
        .iter()
        .all(|l| l.theta_dot.iter().all(|w| w.abs() < 50.0)));
}

#[test]
fn the_ground_force_accessor_is_the_outputs_force_at_every_step() {
    // Dropped from above the ground: flight, landing, stance, for each
    // contact law; a joint torque so the legs differ.
    for law in ["linear", "nonlinear"] {
        let mut m = Model::paper_default();
        m.set("plant.ground_model", law).unwrap();
        let init = stance(&m, 0.9, 0.0, 0.01);
        let mut p = plant(m, &init);
        p.set_torque_command(2, [30.0, -10.0]);
        let mut touched = false;
        for _ in 0..4000 {
            p.step().unwrap();
            for i in 0..p.legs().len() {
                assert_eq!(
                    p.ground_force(i),
                    p.legs()[i].ground_force,
                    "{law}, leg {i}"
                );
                touched |= p.ground_force(i)[1] > 0.0;
            }
        }
        assert!(touched, "{law}: the feet never touched");
    }
}
