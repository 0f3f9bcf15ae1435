//! The walking plant and the walk's phases: what `hil bench` measures of the default walk
//! beyond its wall time.
//!
//! The plant on the walk: the torques the controllers commanded in the default walk (its
//! `ticks.csv`, `leg{i}_tau1/2`, the shortest text of each f64, so read back exactly) held
//! over each control period of a plant alone, from the walk's own initial state. Checked
//! tick by tick against the walk's body position, so the figure is that walk's plant, gear
//! impacts and touchdowns included, and not a standing robot's.

use crate::ticks::Ticks;
use hil_engine::config::RunConfig;
use hil_engine::phases::{Phase, Times};
use hil_engine::HilError;
use serde_json::{json, Value};
use std::time::Instant;

/// The commanded torques of a finished walk, per tick and leg, and its body x per row.
pub struct Replay {
    torques: Vec<Vec<[f64; 2]>>,
    body_x: Vec<f64>,
    steps_per_tick: u32,
}

impl Replay {
    /// Reads the walk of `cfg` from its `ticks.csv` (every row logged).
    pub fn read(cfg: &RunConfig, ticks_csv: &std::path::Path) -> Result<Self, HilError> {
        let bad = |e: crate::ticks::TicksError| HilError::RunFailed(format!("bench replay: {e}"));
        let t = Ticks::read(ticks_csv).map_err(bad)?;
        let n = cfg.legs.len();
        let mut cols = Vec::with_capacity(n);
        for leg in 1..=n {
            cols.push([
                t.col(&format!("leg{leg}_tau1")).map_err(bad)?,
                t.col(&format!("leg{leg}_tau2")).map_err(bad)?,
            ]);
        }
        let torques = (0..t.rows())
            .map(|k| cols.iter().map(|c| [c[0][k], c[1][k]]).collect())
            .collect();
        Ok(Self {
            torques,
            body_x: t.col("body_x").map_err(bad)?.to_vec(),
            steps_per_tick: cfg.steps_per_tick(),
        })
    }

    /// Plant steps in one replay.
    pub fn steps(&self) -> u64 {
        self.torques.len() as u64 * u64::from(self.steps_per_tick)
    }

    /// Replays the torques into `plant`; with `check`, the first tick at which the body
    /// (the mean of the hips, as the row has it) differs from the walk's, if one does.
    pub fn run(&self, plant: &mut plant::Plant, check: bool) -> Result<Option<usize>, HilError> {
        let n = self.torques.first().map_or(0, Vec::len);
        for (k, row) in self.torques.iter().enumerate() {
            if check {
                let x = (0..n).map(|i| plant.leg(i).hip[0]).sum::<f64>() / n as f64;
                if x.to_bits() != self.body_x[k].to_bits() {
                    return Ok(Some(k));
                }
            }
            for (i, tau) in row.iter().enumerate() {
                plant.set_torque_command(i, *tau);
            }
            for _ in 0..self.steps_per_tick {
                plant.step().map_err(|d| {
                    HilError::RunFailed(format!("bench replay diverged at tick {k}: {d}"))
                })?;
            }
        }
        Ok(None)
    }
}

/// The walking plant's figures: `runs` timed replays of `replay` (median), and whether the
/// replay is the walk.
pub fn walking_plant(cfg: &RunConfig, replay: &Replay, runs: usize) -> Result<Value, HilError> {
    let mut plant = hil_engine::run::initial_plant(cfg)?;
    let differs = replay.run(&mut plant, true)?;
    let rate_hz = 1.0 / plant.model().dt();
    let mut rates = Vec::with_capacity(runs);
    let mut impacts = 0u64;
    let mut substeps = 0u64;
    for _ in 0..runs {
        let mut plant = hil_engine::run::initial_plant(cfg)?;
        let t0 = Instant::now();
        replay.run(&mut plant, false)?;
        let el = t0.elapsed().as_secs_f64();
        impacts = (0..plant.model().n_legs())
            .map(|i| plant.leg(i).backlash_impacts.iter().sum::<u64>())
            .sum();
        substeps = plant.substeps();
        rates.push(replay.steps() as f64 / el);
    }
    let r = super::median(rates);
    Ok(json!({
        "model": "the default walk's plant: its commanded torques (ticks.csv) held over each control period, from its initial state",
        "steps_per_run": replay.steps(),
        "runs": runs,
        "steps_per_s": r,
        "real_time_factor": r / rate_hz,
        "gear_impacts": impacts,
        // Steps cut at located gap closures take more than one stage evaluation each.
        "substeps_per_step": substeps as f64 / replay.steps() as f64,
        "identical_to_walk": differs.is_none(),
        "first_different_tick": differs,
    }))
}

/// A walk's time by phase as shares of its loop's wall time, and in seconds.
pub fn phases_json(t: &Times, simulated_s: f64) -> Value {
    let wall = t.wall.as_secs_f64();
    let link = t.of(Phase::Link).as_secs_f64();
    let controllers = t.controllers.as_secs_f64().min(link);
    // The link's time apart from the controllers' ticks: the frames' way and the nodes'
    // handling of the other frames.
    let mut seconds: Vec<(&str, f64)> = vec![
        ("plant", t.of(Phase::Plant).as_secs_f64()),
        ("controllers", controllers),
        (
            "frames",
            t.of(Phase::Frames).as_secs_f64() + (link - controllers),
        ),
        ("bookkeeping", t.of(Phase::Bookkeeping).as_secs_f64()),
        ("rows", t.of(Phase::Rows).as_secs_f64()),
        ("bus_log", t.of(Phase::BusLog).as_secs_f64()),
        ("plant_log", t.of(Phase::PlantLog).as_secs_f64()),
    ];
    let booked: f64 = seconds.iter().map(|(_, s)| s).sum();
    seconds.push(("other", (wall - booked).max(0.0)));
    let shares: serde_json::Map<String, Value> = seconds
        .iter()
        .map(|(k, s)| (k.to_string(), json!(s / wall)))
        .collect();
    let seconds: serde_json::Map<String, Value> = seconds
        .iter()
        .map(|(k, s)| (k.to_string(), json!(s)))
        .collect();
    json!({
        "wall_s": wall,
        "real_time_factor": simulated_s / wall,
        "seconds": seconds,
        "shares": shares,
        // On the other core, beside the loop.
        "csv_writer_thread_share": t.csv_writer.as_secs_f64() / wall,
        "mcap_writer_thread_share": t.mcap_writer.as_secs_f64() / wall,
    })
}

/// The phases' names in the table's order.
pub const PHASES: [&str; 8] = [
    "plant",
    "controllers",
    "frames",
    "bookkeeping",
    "rows",
    "bus_log",
    "plant_log",
    "other",
];
