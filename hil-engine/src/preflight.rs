//! Checks made before a run starts, and the planned initial state.

use crate::error::HilError;
use controller::config::LegConfig;
use controller::kinematics::joint_reference;
use controller::trajectory::Planner;
use plant::LegInit;

/// The planned state at t = 0 (MODEL.md section 4): hips at (x_H(0), H_B)
/// moving at V_F, feet on their planned path, joints from inverse kinematics.
pub fn initial_state(legs: &[LegConfig]) -> Result<Vec<LegInit>, HilError> {
    legs.iter()
        .map(|cfg| {
            let plan = Planner::new(cfg).at(0.0);
            let r = joint_reference(&plan, cfg.link_lengths).map_err(|e| {
                HilError::BadInput(format!(
                    "leg {}: initial foot target unreachable: {e:?}",
                    cfg.leg
                ))
            })?;
            let f = |v: [f32; 2]| [f64::from(v[0]), f64::from(v[1])];
            Ok(LegInit {
                hip: f(plan.hip.p),
                hip_vel: f(plan.hip.v),
                theta: f(r.theta),
                theta_dot: f(r.theta_dot),
            })
        })
        .collect()
}

/// Every planned foot target of the run must be reachable: checked at every
/// control tick of one gait cycle (the plan is periodic relative to the hip)
/// or of the whole run if shorter. The error names leg, time and distance.
pub fn check_reachable(legs: &[LegConfig], ticks: u32) -> Result<(), HilError> {
    for cfg in legs {
        let planner = Planner::new(cfg);
        let cycle_ticks =
            (cfg.step_length / cfg.body_velocity * cfg.control_rate_hz).ceil() as u32 + 1;
        let [l1, l2] = cfg.link_lengths;
        for k in 0..ticks.min(cycle_ticks) {
            let plan = planner.at_tick(k);
            if joint_reference(&plan, cfg.link_lengths).is_err() {
                let d = [
                    plan.foot.p[0] - plan.hip.p[0],
                    plan.foot.p[1] - plan.hip.p[1],
                ];
                let dist = d[0].hypot(d[1]);
                return Err(HilError::BadInput(format!(
                    "leg {} at t = {:.4} s: planned foot target unreachable: it is {dist:.4} m from the hip, outside the reachable annulus [{:.4}, {:.4}] m of links {l1} m and {l2} m (check locomotion.step_length_m, body_height_m, foot_clearance_m, duty_factor)",
                    cfg.leg,
                    k as f32 / cfg.control_rate_hz,
                    (l1 - l2).abs(),
                    l1 + l2
                )));
            }
        }
    }
    Ok(())
}
