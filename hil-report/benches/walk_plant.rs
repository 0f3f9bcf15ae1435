//! The plant on the default walk, alone: `hil bench`'s walking-plant figure as a
//! benchmark of its own, for profilers and instruction counts.
//!
//! `cargo bench -p hil-report --bench walk_plant [-- RUNS]` walks the default walk once
//! (lockstep, in-process, into a temporary folder), then replays its commanded torques into
//! a plant alone RUNS times (default 7) and prints each run's steps per second and the
//! median. `WALK_PLANT_RUNS=1 valgrind --tool=callgrind` on the binary counts one replay
//! (setup included: subtract a run with `WALK_PLANT_RUNS=0`).

use hil_report::bench::{config_with, walk};
use std::time::Instant;

fn main() {
    let runs: usize = std::env::var("WALK_PLANT_RUNS")
        .ok()
        .or_else(|| std::env::args().nth(1).filter(|a| !a.starts_with('-')))
        .map_or(7, |s| s.parse().expect("RUNS is a whole number"));
    let cfg = config_with(&[]).expect("the default configuration builds");
    let dir = std::env::temp_dir().join(format!("walk-plant-{}", std::process::id()));
    let opts = hil_engine::run::RunOptions {
        out: dir.clone(),
        spawn_controllers: true,
        ..Default::default()
    };
    let outcome = hil_engine::run::run(&cfg, &opts).expect("the default walk runs");
    assert!(outcome.failure.is_none(), "the default walk failed");
    let replay = walk::Replay::read(&cfg, &dir.join("ticks.csv")).expect("its ticks.csv reads");
    let _ = std::fs::remove_dir_all(&dir);
    let rate_hz = 1.0 / cfg.model.dt();
    let mut rates = Vec::with_capacity(runs);
    for i in 0..runs {
        let mut plant = hil_engine::run::initial_plant(&cfg).expect("the initial plant builds");
        let t0 = Instant::now();
        replay.run(&mut plant, false).expect("the replay runs");
        let r = replay.steps() as f64 / t0.elapsed().as_secs_f64();
        println!(
            "run {i}: {r:.0} steps/s ({:.1}x real time), {:.4} substeps per step",
            r / rate_hz,
            plant.substeps() as f64 / replay.steps() as f64
        );
        rates.push(r);
    }
    if runs > 0 {
        let m = hil_report::bench::median(rates);
        println!(
            "median of {runs}: {m:.0} steps/s, {:.1}x real time",
            m / rate_hz
        );
    }
}
