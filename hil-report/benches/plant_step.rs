//! Criterion: one plant step (backlash joints, non-linear ground, RK2, 20 kHz)
//! for n = 4, 6, 8, 12 standing legs. `cargo bench -p hil --bench plant_step`.
//! Criterion prints the median time per step; divide 50 us by it for the
//! real-time factor at 20 kHz. `hil bench` prints the same as a table.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hil_report::bench::workload::standing_plant;
use std::hint::black_box;

fn plant_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant_step");
    for n in hil_report::bench::LEG_COUNTS {
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, &n| {
            let mut p = standing_plant(n).expect("the standing workload builds");
            b.iter(|| {
                p.step().expect("a standing plant does not diverge");
                black_box(p.leg(0).theta)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, plant_step);
criterion_main!(benches);
