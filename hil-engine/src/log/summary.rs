//! Running statistics of a walk, turned into `summary.json` at the end.

/// Accumulates per-tick figures; cheap enough to update every tick.
#[derive(Debug, Clone)]
pub struct Stats {
    /// Ticks recorded.
    pub ticks: u64,
    /// Time [s] after which height statistics are taken (one gait cycle).
    pub settle_time: f64,
    /// Body x at the first tick [m].
    pub body_x0: Option<f64>,
    /// Body x at the last tick [m].
    pub body_x_last: f64,
    height_sum: f64,
    height_sq: f64,
    height_n: u64,
    all_height_sum: f64,
    all_height_sq: f64,
    /// Smallest body height after the first cycle [m].
    pub height_min: f64,
    /// Largest body height after the first cycle [m].
    pub height_max: f64,
    hip_err_sq: f64,
    foot_err_sq: f64,
    hip_world_err_sq: f64,
    foot_world_err_sq: f64,
    /// Largest hip and foot errors in the world frame [m].
    world_err_max: [f64; 2],
    joint_err_sq: [f64; 2],
    err_n: u64,
    /// Peak |tau command| per joint over all legs [N m].
    pub peak_tau: [f64; 2],
    /// Peak |f_x| and f_y of the ground force over all feet [N].
    pub peak_force: [f64; 2],
    /// Smallest f_y over all feet (negative = the ground pulls) [N].
    pub min_fy: f64,
    power_sum: f64,
    /// Ticks in which at least one joint command saturated.
    pub saturated_ticks: u64,
    /// Ticks in which the plant found a command missing.
    pub missing_commands: u64,
    /// The first missing command: tick and leg (1-based).
    pub first_missing: Option<(u32, u8)>,
}

impl Stats {
    /// Empty statistics; heights count from `settle_time`.
    pub fn new(settle_time: f64) -> Self {
        Self {
            ticks: 0,
            settle_time,
            body_x0: None,
            body_x_last: 0.0,
            height_sum: 0.0,
            height_sq: 0.0,
            height_n: 0,
            all_height_sum: 0.0,
            all_height_sq: 0.0,
            height_min: f64::INFINITY,
            height_max: f64::NEG_INFINITY,
            hip_err_sq: 0.0,
            foot_err_sq: 0.0,
            hip_world_err_sq: 0.0,
            foot_world_err_sq: 0.0,
            world_err_max: [0.0; 2],
            joint_err_sq: [0.0; 2],
            err_n: 0,
            peak_tau: [0.0; 2],
            peak_force: [0.0; 2],
            min_fy: f64::INFINITY,
            power_sum: 0.0,
            saturated_ticks: 0,
            missing_commands: 0,
            first_missing: None,
        }
    }

    /// Records the body pose (mean of the hips) at time `t`.
    pub fn body(&mut self, t: f64, x: f64, y: f64) {
        self.ticks += 1;
        self.body_x0.get_or_insert(x);
        self.body_x_last = x;
        self.all_height_sum += y;
        self.all_height_sq += y * y;
        if t >= self.settle_time {
            self.height_sum += y;
            self.height_sq += y * y;
            self.height_n += 1;
            self.height_min = self.height_min.min(y);
            self.height_max = self.height_max.max(y);
        }
    }

    /// Records one leg's tracking errors [m] (Euclidean): the hip relative
    /// to the body centre and the foot relative to the hip (what the joint
    /// controller is responsible for), the same two in the world frame
    /// (which include the body lagging the plan); joint errors [rad].
    pub fn tracking(&mut self, rel: [f64; 2], world: [f64; 2], joint_err: [f64; 2]) {
        self.hip_err_sq += rel[0] * rel[0];
        self.foot_err_sq += rel[1] * rel[1];
        self.hip_world_err_sq += world[0] * world[0];
        self.foot_world_err_sq += world[1] * world[1];
        self.world_err_max[0] = self.world_err_max[0].max(world[0]);
        self.world_err_max[1] = self.world_err_max[1].max(world[1]);
        for (acc, e) in self.joint_err_sq.iter_mut().zip(joint_err) {
            *acc += e * e;
        }
        self.err_n += 1;
    }

    /// Records one leg's torques [N m], ground force [N] and actuator power [W].
    pub fn loads(&mut self, tau: [f64; 2], force: [f64; 2], power_abs: f64) {
        for (peak, t) in self.peak_tau.iter_mut().zip(tau) {
            *peak = peak.max(t.abs());
        }
        self.peak_force[0] = self.peak_force[0].max(force[0].abs());
        self.peak_force[1] = self.peak_force[1].max(force[1]);
        self.min_fy = self.min_fy.min(force[1]);
        self.power_sum += power_abs;
    }

    /// Distance walked by the body centre [m].
    pub fn distance(&self) -> f64 {
        self.body_x_last - self.body_x0.unwrap_or(0.0)
    }

    /// True when the height figures cover the time after the first cycle;
    /// false when the run was shorter and they cover the whole run.
    pub fn height_after_settle(&self) -> bool {
        self.height_n > 0
    }

    fn height_sums(&self) -> (f64, f64, f64) {
        if self.height_n > 0 {
            (self.height_sum, self.height_sq, self.height_n as f64)
        } else {
            (
                self.all_height_sum,
                self.all_height_sq,
                self.ticks.max(1) as f64,
            )
        }
    }

    /// Mean body height after the first cycle (or over the whole run if shorter) [m].
    pub fn mean_height(&self) -> f64 {
        let (s, _, n) = self.height_sums();
        s / n
    }

    /// Standard deviation of the body height, same window as [`Self::mean_height`] [m].
    pub fn height_std(&self) -> f64 {
        let (_, sq, n) = self.height_sums();
        let m = self.mean_height();
        (sq / n - m * m).max(0.0).sqrt()
    }

    /// RMS tracking errors: hip relative to the body, foot relative to the
    /// hip, both in the world frame [m], and the joints [rad].
    pub fn rms(&self) -> crate::summary::Tracking {
        let n = self.err_n.max(1) as f64;
        let r = |sq: f64| (sq / n).sqrt();
        crate::summary::Tracking {
            hip_rms_m: r(self.hip_err_sq),
            foot_rms_m: r(self.foot_err_sq),
            hip_world_rms_m: r(self.hip_world_err_sq),
            foot_world_rms_m: r(self.foot_world_err_sq),
            hip_world_max_m: self.world_err_max[0],
            foot_world_max_m: self.world_err_max[1],
            joint_rms_rad: self.joint_err_sq.map(r),
        }
    }

    /// Mean over ticks of the summed absolute actuator power of all joints [W].
    pub fn mean_abs_power(&self) -> f64 {
        self.power_sum / self.ticks.max(1) as f64
    }

    /// The mean absolute energy per distance travelled [J/m]:
    /// E_av = (1/d) sum_k sum_ij |tau_ijm theta_ijm_dot| dt over the rows
    /// (`dt` [s] a tick), d the body centre's distance; NaN unless d > 0.
    pub fn energy_per_distance(&self, dt: f64) -> f64 {
        let d = self.distance();
        if d > 0.0 {
            self.power_sum * dt / d
        } else {
            f64::NAN
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_height_and_rms() {
        let mut s = Stats::new(0.5);
        s.body(0.0, 1.0, 0.0);
        s.body(0.5, 2.0, 0.8);
        s.body(1.0, 3.0, 1.0);
        assert_eq!(s.distance(), 2.0);
        assert!((s.mean_height() - 0.9).abs() < 1e-12);
        assert!((s.height_std() - 0.1).abs() < 1e-12);
        s.tracking([3.0, 4.0], [5.0, 6.0], [0.0, 1.0]);
        s.tracking([3.0, 4.0], [5.0, 6.0], [0.0, 1.0]);
        let r = s.rms();
        assert_eq!((r.hip_rms_m, r.foot_rms_m), (3.0, 4.0));
        assert_eq!((r.hip_world_rms_m, r.foot_world_rms_m), (5.0, 6.0));
        assert_eq!((r.hip_world_max_m, r.foot_world_max_m), (5.0, 6.0));
        assert_eq!(r.joint_rms_rad, [0.0, 1.0]);
        s.loads([-5.0, 2.0], [-7.0, -1.0], 3.0);
        assert_eq!(s.peak_tau, [5.0, 2.0]);
        assert_eq!(s.min_fy, -1.0);
        // 3 W for one 0.5 ms tick over the 2 m walked.
        assert_eq!(s.energy_per_distance(0.5e-3), 3.0 * 0.5e-3 / 2.0);
    }
}
