//! What one row of `ticks.csv` holds, and the statistics fed from it.
//!
//! Every row is the plant's state at `t_k = k / f_sc` (before the tick's
//! command is applied), the command the controller sent on the bus for tick
//! `k`, and the planned reference at `t_k` (computed by the host from the
//! same planner the firmware runs, so every transport logs the same row).

use crate::error::HilError;
use crate::log::csv::CsvWriter;
use crate::log::summary::Stats;
use controller::trajectory::{LegPlan, Phase};
use plant::Plant;

/// A leg's command as decoded from its command frame for one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegCommand {
    /// Joint torque commands [N m] (hip, knee), as quantised on the bus.
    pub tau: [f64; 2],
    /// The controller reported clamping its demand (hip, knee).
    pub saturated: [bool; 2],
    /// Controller state code (0 configured, 1 running, 2 faulted).
    pub state: u8,
    /// Fault code (0 none).
    pub fault: u8,
    /// The command for this tick did not arrive (the plant held the last one).
    pub missing: bool,
}

/// The column names of `ticks.csv` for `n` legs.
pub fn header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = ["t", "body_x", "body_y"].map(String::from).to_vec();
    const PER_LEG: &[&str] = &[
        "theta1",
        "theta2",
        "theta1_dot",
        "theta2_dot",
        "theta1_ddot",
        "theta2_ddot",
        "theta1_d",
        "theta2_d",
        "motor1",
        "motor2",
        "hip_x",
        "hip_y",
        "hip_x_d",
        "hip_y_d",
        "foot_x",
        "foot_y",
        "foot_x_d",
        "foot_y_d",
        "fx",
        "fy",
        "contact",
        "support_d",
        "tau1",
        "tau2",
        "tau_m1",
        "tau_m2",
        "tau_i1",
        "tau_i2",
        "tau_c1",
        "tau_c2",
        "tau_g1",
        "tau_g2",
        "sat1",
        "sat2",
        "impacts1",
        "impacts2",
        "state",
        "fault",
        "missing",
    ];
    for i in 1..=n {
        for c in PER_LEG {
            h.push(format!("leg{i}_{c}"));
        }
    }
    h.extend(
        [
            "energy_kinetic",
            "energy_potential",
            "energy_dissipated",
            "actuator_work",
        ]
        .map(String::from),
    );
    h
}

/// Writes row `k` and updates the statistics.
pub fn write_row(
    csv: &mut CsvWriter,
    stats: &mut Stats,
    t: f64,
    plant: &Plant,
    plans: &[LegPlan],
    joint_refs: &[[f32; 2]],
    cmds: &[LegCommand],
) -> Result<(), HilError> {
    let n = plant.model().n_legs();
    let (mut bx, mut by) = (0.0, 0.0);
    for i in 0..n {
        let o = plant.leg(i);
        bx += o.hip[0];
        by += o.hip[1];
    }
    bx /= n as f64;
    by /= n as f64;
    csv.f64(t);
    csv.f64(bx);
    csv.f64(by);
    stats.body(t, bx, by);
    let mut any_sat = false;
    for i in 0..n {
        let o = plant.leg(i);
        let p = &plans[i];
        let r = joint_refs[i];
        let c = &cmds[i];
        for v in o.theta.iter().chain(&o.theta_dot).chain(&o.theta_ddot) {
            csv.f64(*v);
        }
        csv.f32(r[0]);
        csv.f32(r[1]);
        for v in o.motor.iter().chain(&o.hip) {
            csv.f64(*v);
        }
        csv.f32(p.hip.p[0]);
        csv.f32(p.hip.p[1]);
        csv.f64(o.foot[0]);
        csv.f64(o.foot[1]);
        csv.f32(p.foot.p[0]);
        csv.f32(p.foot.p[1]);
        csv.f64(o.ground_force[0]);
        csv.f64(o.ground_force[1]);
        csv.int(u64::from(o.contact));
        csv.int(u64::from(matches!(p.phase, Phase::Support)));
        for v in c
            .tau
            .iter()
            .chain(&o.tau_motor)
            .chain(&o.tau_inertial)
            .chain(&o.tau_coriolis)
            .chain(&o.tau_gravity)
        {
            csv.f64(*v);
        }
        csv.int(u64::from(c.saturated[0]));
        csv.int(u64::from(c.saturated[1]));
        csv.int(o.backlash_impacts[0]);
        csv.int(o.backlash_impacts[1]);
        csv.int(u64::from(c.state));
        csv.int(u64::from(c.fault));
        csv.int(u64::from(c.missing));

        any_sat |= c.saturated[0] || c.saturated[1];
        let dh = [
            o.hip[0] - f64::from(p.hip.p[0]),
            o.hip[1] - f64::from(p.hip.p[1]),
        ];
        let df = [
            o.foot[0] - f64::from(p.foot.p[0]),
            o.foot[1] - f64::from(p.foot.p[1]),
        ];
        stats.tracking(
            dh[0].hypot(dh[1]),
            df[0].hypot(df[1]),
            [f64::from(r[0]) - o.theta[0], f64::from(r[1]) - o.theta[1]],
        );
        let power =
            (o.tau_motor[0] * o.motor_dot[0]).abs() + (o.tau_motor[1] * o.motor_dot[1]).abs();
        stats.loads(c.tau, o.ground_force, power);
        if c.missing {
            stats.missing_commands += 1;
        }
    }
    if any_sat {
        stats.saturated_ticks += 1;
    }
    let e = plant.energy();
    csv.f64(e.kinetic);
    csv.f64(e.potential());
    csv.f64(e.dissipated.total());
    csv.f64(e.actuator_work);
    csv.end_row()
}
