//! Criterion: one control tick of all six hexapod leg controllers (eq. 14,
//! 16, force cascade), samples precomputed. `cargo bench -p hil --bench
//! controller_tick`: the reported time divided by 6000 is ns per leg per tick.

use criterion::{criterion_group, criterion_main, Criterion};
use hil_report::bench::workload::ControllerWorkload;
use std::hint::black_box;

fn controller_tick(c: &mut Criterion) {
    let mut w = ControllerWorkload::hexapod(1000).expect("the hexapod workload builds");
    c.bench_function("controller_tick/hexapod x 1000 ticks", |b| {
        b.iter(|| black_box(w.run()))
    });
}

criterion_group!(benches, controller_tick);
criterion_main!(benches);
