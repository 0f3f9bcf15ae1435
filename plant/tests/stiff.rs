//! Stiff soils (Table II concrete and wood, K_F 1.1-3.4e9 N/m) with the implicitly stepped
//! contact (`plant.contact_solver`, issue 20): stable at practical rates, the weight carried.

mod common;
use common::{plant, stance};
use plant::{dynamics::Chain, Model};

fn model(soil: &str, rate: f64, solver: &str) -> Model {
    let mut m = Model::paper_default();
    m.set("plant.soil", soil).unwrap();
    m.set("plant.rate_hz", rate).unwrap();
    m.set("plant.contact_solver", solver).unwrap();
    // The contact solver alone: with the link as the impact pair (the
    // default) each gear impact passes an impulse into the stiff contact,
    // and this stand still rings 25 ms after its torques go quiet (31 % of
    // the weight at 20 kHz on concrete), which is not what is tested here.
    m.set("joint.impact_inertia", "transmission").unwrap();
    m
}

/// The hexapod standing on `soil` with a holding torque, dropped from 0.1 mm above the ground
/// (touchdown at speed), then loaded by a torque that swings for `seconds`. Returns the worst
/// relative error of the feet's vertical forces against the weight over the last 50 ms (quiet
/// torques), or the divergence message.
fn stand(m: Model, seconds: f64) -> Result<f64, String> {
    let ch = Chain::new(&m);
    let weight = ch.mass * m.plant.gravity_mps2 * m.n_legs() as f64;
    let init = stance(&m, 0.9, 0.0, 1e-4);
    let mut p = plant(m, &init);
    let steps = (seconds / p.model().dt()).round() as u64;
    let quiet = (0.05 / p.model().dt()).round() as u64;
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        let t = k as f64 * p.model().dt();
        let swing = if k + quiet < steps { 1.0 } else { 0.0 };
        for leg in 0..6 {
            let ph = 2.0 * std::f64::consts::PI * (4.0 * t + leg as f64 / 6.0);
            p.set_torque_command(leg, [2.0 + swing * 20.0 * ph.sin(), 35.0]);
        }
        p.step().map_err(|e| e.to_string())?;
        if k + quiet / 2 >= steps {
            let fy: f64 = p.legs().iter().map(|l| l.ground_force[1]).sum();
            worst = worst.max((fy / weight - 1.0).abs());
        }
    }
    Ok(worst)
}

#[test]
fn concrete_and_wood_stand_with_the_implicit_contact() {
    for soil in ["concrete", "wood"] {
        for rate in [20000.0, 100000.0] {
            let m = model(soil, rate, "implicit");
            // The rate check agrees: the ground no longer limits the rate.
            let est = plant::stability::rate_estimate(&m);
            assert!(est.rate_hz <= rate, "{soil} {rate}: {est:?}");
            let err = stand(m, 0.3).unwrap_or_else(|e| panic!("{soil} at {rate} Hz: {e}"));
            assert!(
                err < 0.01,
                "{soil} at {rate} Hz: weight support off by {err}"
            );
        }
    }
}

#[test]
fn explicit_concrete_diverges_at_the_rate_the_implicit_one_holds() {
    // The control: the same stand with the explicit contact at 20 kHz, far below its estimate
    // (136 kHz). At 100 kHz this gentle stand survives the explicit contact: the estimate is a
    // bound for the worst mode, and the walk of issue 20 diverged even at 140 kHz.
    let m = model("concrete", 20000.0, "explicit");
    let est = plant::stability::rate_estimate(&m);
    assert!(est.rate_hz > 100000.0, "{est:?}");
    assert!(
        stand(m, 0.3).is_err(),
        "explicit concrete at 20 kHz should diverge"
    );
    // Auto picks the implicit contact there, and the explicit one on the default clay.
    assert!(plant::stability::implicit_contact(&model(
        "concrete", 100000.0, "auto"
    )));
    let clay = Model::paper_default();
    assert!(!plant::stability::implicit_contact(&clay));
}
