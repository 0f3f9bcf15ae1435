//! The health checks that stop a run: the robot fell, every leg faulted, or
//! no leg's command arrived for too long. They count simulated ticks, never
//! wall time, so a run stops at the same tick over every transport.

use crate::bus::PlantNode;
use crate::config::RunConfig;
use crate::summary::Problem;
use plant::Plant;

/// The checks' limits and what they have seen so far.
pub struct Health {
    /// `run.min_body_height_m` [m].
    floor_m: f64,
    /// `run.max_silent_s` in ticks [tick].
    max_silent: u32,
    /// The first tick of the current stretch without any command.
    silent_since: Option<u32>,
    /// The control rate [Hz].
    rate: f64,
}

impl Health {
    /// The checks of `cfg`.
    pub fn new(cfg: &RunConfig) -> Self {
        let rate = cfg.control_rate_hz();
        Self {
            floor_m: cfg.run.min_body_height_m,
            max_silent: (cfg.run.max_silent_s * rate).ceil().max(1.0) as u32,
            silent_since: None,
            rate,
        }
    }

    /// After tick `k` was applied and stepped: a problem that ends the run.
    pub fn check(&mut self, k: u32, plant: &Plant, node: &PlantNode) -> Option<Problem> {
        let t = f64::from(k) / self.rate;
        let n = plant.legs().len().max(1) as f64;
        let height = plant.legs().iter().map(|l| l.hip[1]).sum::<f64>() / n;
        if height < self.floor_m {
            return Some(Problem {
                kind: "fell".into(),
                tick: k,
                t_s: t,
                leg: None,
                message: format!(
                    "fell: body height {height:.3} m below run.min_body_height_m = {} m at t = {t:.4} s (tick {k})",
                    self.floor_m
                ),
            });
        }
        if node.faulted_legs() == node.legs() {
            return Some(Problem {
                kind: "all_legs_faulted".into(),
                tick: k,
                t_s: t,
                leg: None,
                message: format!("every leg faulted by t = {t:.4} s (tick {k})"),
            });
        }
        if node.any_command() {
            self.silent_since = None;
        } else {
            let since = *self.silent_since.get_or_insert(k);
            if k + 1 - since >= self.max_silent {
                let t0 = f64::from(since) / self.rate;
                return Some(Problem {
                    kind: "silent".into(),
                    tick: since,
                    t_s: t0,
                    leg: None,
                    message: format!(
                        "silent: no command from any leg for {} ticks (run.max_silent_s), from t = {t0:.4} s (tick {since}) to tick {k}",
                        k + 1 - since
                    ),
                });
            }
        }
        None
    }
}
