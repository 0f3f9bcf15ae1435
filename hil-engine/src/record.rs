//! One row of `ticks.csv` (its columns are listed in
//! [`crate::log::columns`]) and the run statistics fed from it.

use crate::bus::LegCommand;
use crate::error::HilError;
use crate::log::candump::CandumpWriter;
use crate::log::columns::{self, BodyRow, LegRow};
use crate::log::rows::RowLogs;
use crate::log::summary::Stats;
use crate::phases::{Clock, Phase};
use controller::trajectory::LegPlan;
use plant::Plant;

/// Writes row `k` (when the log rate has it logged) and updates the
/// statistics; the row takes the frames `bus` logged since the last one.
#[allow(clippy::too_many_arguments)]
pub fn write_row(
    logs: &mut RowLogs,
    bus: &mut CandumpWriter,
    stats: &mut Stats,
    k: u32,
    t: f64,
    plant: &Plant,
    plans: &[LegPlan],
    joint_refs: &[[f32; 2]],
    cmds: &[LegCommand],
    clock: &mut Clock,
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
    stats.body(t, bx, by);
    // The body centre's error against the plan's (mean of the planned hips).
    let (mut px, mut py) = (0.0, 0.0);
    for p in plans.iter().take(n) {
        px += f64::from(p.hip.p[0]);
        py += f64::from(p.hip.p[1]);
    }
    let db = [bx - px / n as f64, by - py / n as f64];
    let mut any_sat = false;
    for i in 0..n {
        let o = plant.leg(i);
        let p = &plans[i];
        let r = joint_refs[i];
        let c = &cmds[i];
        any_sat |= c.saturated[0] || c.saturated[1];
        let dh = [
            o.hip[0] - f64::from(p.hip.p[0]),
            o.hip[1] - f64::from(p.hip.p[1]),
        ];
        let df = [
            o.foot[0] - f64::from(p.foot.p[0]),
            o.foot[1] - f64::from(p.foot.p[1]),
        ];
        // Relative errors: the hip against the body centre, the foot
        // against the hip, each compared with the same difference planned.
        let dh_rel = [(dh[0] - db[0]), (dh[1] - db[1])];
        let df_rel = [df[0] - dh[0], df[1] - dh[1]];
        stats.tracking(
            [dh_rel[0].hypot(dh_rel[1]), df_rel[0].hypot(df_rel[1])],
            [dh[0].hypot(dh[1]), df[0].hypot(df[1])],
            [f64::from(r[0]) - o.theta[0], f64::from(r[1]) - o.theta[1]],
        );
        let power =
            (o.tau_motor[0] * o.motor_dot[0]).abs() + (o.tau_motor[1] * o.motor_dot[1]).abs();
        stats.loads(c.tau, o.ground_force, power);
        if c.missing {
            stats.missing_commands += 1;
            if stats.first_missing.is_none() {
                // This row's tick: `stats.body` above counted it.
                stats.first_missing = Some(((stats.ticks - 1) as u32, (i + 1) as u8));
            }
        }
    }
    if any_sat {
        stats.saturated_ticks += 1;
    }
    clock.lap(Phase::Bookkeeping);
    logs.heard(k, cmds.iter().all(|c| !c.missing));
    if !logs.take_due() {
        return Ok(());
    }
    let body = BodyRow {
        t,
        body: [bx, by],
        energy: plant.energy(),
    };
    let legs = (0..n).map(|i| LegRow {
        o: plant.leg(i),
        p: &plans[i],
        r: joint_refs[i],
        c: &cmds[i],
    });
    columns::write_row(logs, &body, legs);
    let ended = logs.end_row(bus);
    clock.lap(Phase::Rows);
    ended
}
