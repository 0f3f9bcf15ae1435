//! Wall time of `hil reproduce` (all Section V experiments, the figures and
//! the report) on this machine: median of a few repetitions, in seconds.
//! The acceptance bound is 2 minutes on a 2-core machine.

use hil_report::reproduce::{reproduce, ReproduceOptions};
use std::time::Instant;

fn main() {
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let out = std::env::temp_dir().join(format!("hil-bench-reproduce-{}", std::process::id()));
    let mut total = Vec::new();
    let mut runs = Vec::new();
    for rep in 0..3 {
        let _ = std::fs::remove_dir_all(&out);
        let t0 = Instant::now();
        let r = match reproduce(&ReproduceOptions {
            out: out.clone(),
            threads,
        }) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("reproduce failed: {e}");
                std::process::exit(1);
            }
        };
        let wall = t0.elapsed().as_secs_f64();
        println!(
            "repetition {rep}: {wall:.2} s total, {:.2} s in the experiments, {} figures, {} claims",
            r.runs_wall_s,
            r.figures.len(),
            r.claims.len()
        );
        total.push(wall);
        runs.push(r.runs_wall_s);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "hil reproduce on {threads} threads: median {:.2} s total ({:.2} s experiments); bound 120 s",
        median(&mut total),
        median(&mut runs)
    );
    let _ = std::fs::remove_dir_all(&out);
}
