//! Host cost of one `LegController::tick` (one leg, default gait): median ns per tick.
//!
//! `cargo bench -p controller --bench tick`. Each run ticks one controller
//! through 4 gait cycles (8,000 ticks) on samples that trail the reference
//! by a little, so the law does real work; the median of 15 runs is printed.

use controller::{joint_reference, LegConfig, LegController, Sample};
use std::hint::black_box;
use std::time::Instant;

const TICKS: u32 = 8_000;
const RUNS: usize = 15;

fn main() {
    let cfg = LegConfig::paper_default(1, 6);
    // The samples: the reference one tick late, precomputed outside the timing.
    let samples: Vec<Sample> = {
        let c = LegController::<4>::new(cfg).expect("default config");
        (0..TICKS)
            .map(|k| {
                let r =
                    joint_reference(&c.planner().at_tick(k.saturating_sub(1)), cfg.link_lengths)
                        .expect("reachable");
                Sample {
                    tick: k,
                    theta: r.theta,
                    foot_force: [0.0, 150.0],
                }
            })
            .collect()
    };
    let mut per_tick = Vec::with_capacity(RUNS);
    let mut checksum = 0.0f32;
    for _ in 0..RUNS {
        let mut c = LegController::<4>::new(black_box(cfg)).expect("default config");
        c.start();
        let t0 = Instant::now();
        for (k, s) in samples.iter().enumerate() {
            let out = c.tick(black_box(k as u32), Some(black_box(s)));
            checksum += black_box(out.tau[0]);
        }
        per_tick.push(t0.elapsed().as_nanos() as f64 / TICKS as f64);
    }
    per_tick.sort_by(f64::total_cmp);
    let median = per_tick[RUNS / 2];
    println!(
        "tick: median {median:.1} ns per leg per tick (min {:.1}, max {:.1}; {RUNS} runs x {TICKS} ticks; checksum {checksum:.1})",
        per_tick[0],
        per_tick[RUNS - 1]
    );
    println!(
        "size_of::<LegController<4>>() = {} bytes",
        std::mem::size_of::<LegController<4>>()
    );
}
