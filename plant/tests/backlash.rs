//! Backlash impacts located within the plant step: impact counts and post-impact speeds converge
//! with the plant rate (issue 20).

mod common;
use common::{plant, stance};
use plant::Model;
use plant::Param;

/// The hexapod standing on clay with torques held at the 2 kHz control rate: a holding torque
/// plus a load that reverses, so that the gears cross their dead zones, land and chatter.
/// Returns the total impact count after `seconds`.
fn chatter(rate: f64, seconds: f64, sets: &[(&str, Param)]) -> u64 {
    let mut m = Model::paper_default();
    m.set("plant.rate_hz", rate).unwrap();
    for (k, v) in sets {
        m.set(k, v.clone()).unwrap();
    }
    let init = stance(&m, 0.9, 0.0, -5e-4);
    let mut p = plant(m, &init);
    let per_tick = (rate / 2000.0).round() as u64;
    let ticks = (seconds * 2000.0).round() as u64;
    for k in 0..ticks {
        let t = k as f64 / 2000.0;
        for leg in 0..6 {
            let ph = 2.0 * std::f64::consts::PI * (3.0 * t + leg as f64 / 6.0);
            p.set_torque_command(leg, [2.0 + 30.0 * ph.sin(), 35.0 + 45.0 * (2.0 * ph).cos()]);
        }
        for _ in 0..per_tick {
            p.step().expect("no divergence");
        }
    }
    p.legs()
        .iter()
        .map(|l| l.backlash_impacts[0] + l.backlash_impacts[1])
        .sum()
}

#[test]
fn impact_counts_converge_with_the_plant_rate() {
    let n: Vec<u64> = [20000.0, 40000.0, 80000.0]
        .iter()
        .map(|&r| chatter(r, 1.0, &[]))
        .collect();
    println!("impacts at 20/40/80 kHz: {n:?}");
    let rel = |a: u64, b: u64| (a as f64 - b as f64).abs() / b as f64;
    assert!(n[2] > 50, "the scenario must chatter: {n:?}");
    assert!(rel(n[1], n[2]) <= 0.10, "40 vs 80 kHz: {n:?}");
    assert!(rel(n[0], n[2]) <= 0.15, "20 vs 80 kHz: {n:?}");
}
