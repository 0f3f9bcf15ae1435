//! The walk's plan as the leg controllers follow it: every leg's joint
//! references theta_d [rad] and theta_d_dot [rad/s] at every tick (`hil
//! plan`), for a controller of one's own to follow (an MIT master:
//! docs/ACTUATORS.md). The angles are the `legN_thetaJ_d` of the run's
//! ticks.csv, the same f32 values (the planner and inverse kinematics of
//! the firmware, eq. 1-4).

use controller::kinematics::joint_reference;
use controller::trajectory::Planner;
use hil_engine::config::RunConfig;
use hil_engine::HilError;
use std::io::Write;

/// The header: `t`, then per leg `legN_theta1_d`, `legN_theta2_d`,
/// `legN_theta1_dot_d`, `legN_theta2_dot_d`.
pub fn header(legs: usize) -> String {
    let mut h = String::from("t");
    for n in 1..=legs {
        for c in ["theta1_d", "theta2_d", "theta1_dot_d", "theta2_dot_d"] {
            h.push_str(&format!(",leg{n}_{c}"));
        }
    }
    h
}

/// Writes the plan of `cfg`'s run, a row per tick, to `out`; the rows written.
pub fn write(cfg: &RunConfig, mut out: impl Write) -> Result<u32, HilError> {
    let io = |e| HilError::io("the plan", e);
    let planners: Vec<Planner> = cfg.legs.iter().map(Planner::new).collect();
    // A target the IK cannot reach keeps the last reference, as the run does.
    let mut refs = vec![([0.0f32; 2], [0.0f32; 2]); cfg.legs.len()];
    writeln!(out, "{}", header(cfg.legs.len())).map_err(io)?;
    let rate = cfg.control_rate_hz();
    let mut line = String::new();
    for k in 0..cfg.ticks() {
        line.clear();
        hil_engine::log::push_float(&mut line, f64::from(k) / rate);
        for (i, p) in planners.iter().enumerate() {
            if let Ok(r) = joint_reference(&p.at_tick(k), cfg.legs[i].link_lengths) {
                refs[i] = (r.theta, r.theta_dot);
            }
            for x in refs[i].0.iter().chain(&refs[i].1) {
                line.push(',');
                hil_engine::log::push_float(&mut line, *x);
            }
        }
        writeln!(out, "{line}").map_err(io)?;
    }
    Ok(cfg.ticks())
}
