//! Steps per second of the full plant (backlash joints, non-linear ground, RK2, 20 kHz),
//! standing on compact clay with constant holding torques, for n = 4, 6, 8, 12 legs.
//! Prints the median of several runs, the real-time factor and the cost per leg. Instruction
//! counts: `PLANT_BENCH_STEPS=5000 PLANT_BENCH_ONLY=rk2:6 valgrind --tool=callgrind` (see README).

use plant::{LegInit, Model, Plant};
use std::time::Instant;

fn ik(l1: f64, l2: f64, rel: [f64; 2]) -> [f64; 2] {
    let d2 = rel[0] * rel[0] + rel[1] * rel[1];
    let c2 = ((d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = -c2.acos();
    let phi = rel[0].atan2(-rel[1]);
    [phi - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos()), t2]
}

fn setup(n: usize, integrator: &str) -> Plant {
    let mut m = Model::paper_default();
    m.set("robot.legs", n as i64).unwrap();
    m.set("plant.integrator", integrator).unwrap();
    let ch = plant::dynamics::Chain::new(&m);
    let sink = ch.mass * 9.81 / m.ground.stiffness[1];
    let theta = ik(0.5, 0.5, [0.0, -0.9 - sink]);
    let init: Vec<LegInit> = (0..n)
        .map(|i| LegInit {
            hip: [-((i / 2) as f64), 0.9],
            hip_vel: [0.0; 2],
            theta,
            theta_dot: [0.0; 2],
        })
        .collect();
    // PLANT_BENCH_DISPATCH=sse2 runs the fallback path (default: the widest this CPU has).
    let dispatch = match std::env::var("PLANT_BENCH_DISPATCH").as_deref() {
        Ok("sse2") => plant::Dispatch::Sse2,
        Ok("avx2") => plant::Dispatch::Avx2,
        _ => plant::Dispatch::detect(),
    };
    let mut p = Plant::with_dispatch(m.clone(), &init, dispatch).unwrap();
    let q = [0.0, 0.0, theta[0], theta[1]];
    let g = ch.gravity(&q);
    let jf = ch.foot_jacobian(&q);
    let fy = ch.mass * 9.81;
    for leg in 0..n {
        p.set_torque_command(leg, [g[2] - jf[1][2] * fy, g[3] - jf[1][3] * fy]);
    }
    p
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let steps: u64 = std::env::var("PLANT_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    println!("plant step benchmark: backlash joints, non-linear ground (compact clay), 20 kHz, {steps} steps x 7 runs, median");
    println!("SIMD path: {:?}", setup(4, "rk2").dispatch());
    println!(
        "{:>10} {:>4} {:>14} {:>12} {:>12} {:>14}",
        "integrator", "n", "steps/s", "ns/step", "ns/leg/step", "real-time x"
    );
    // PLANT_BENCH_ONLY=rk2:6 restricts the table to one row (for perf stat / callgrind).
    let only = std::env::var("PLANT_BENCH_ONLY").ok();
    for integ in ["rk2", "rk4"] {
        for n in [4usize, 6, 8, 12] {
            if only.as_deref().is_some_and(|o| o != format!("{integ}:{n}")) {
                continue;
            }
            let mut rates = Vec::new();
            for _ in 0..7 {
                let mut p = setup(n, integ);
                let t0 = Instant::now();
                for _ in 0..steps {
                    p.step().expect("bench run must not diverge");
                }
                let el = t0.elapsed().as_secs_f64();
                std::hint::black_box(p.leg(0).theta);
                rates.push(steps as f64 / el);
            }
            let r = median(rates);
            let ns = 1e9 / r;
            println!(
                "{integ:>10} {n:>4} {r:>14.0} {ns:>12.1} {:>12.1} {:>14.1}",
                ns / n as f64,
                r / 20000.0
            );
        }
    }
}
