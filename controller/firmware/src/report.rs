//! The end-of-run report: one line on semihosting stdout (QEMU prints it on
//! its own stdout), `firmware-report key=value ...`, read by `hil`'s qemu
//! transport. Semihosting rather than a protocol frame: the figures are
//! about the emulated build only, and the bus protocol stays as on a robot.

use crate::engine::{Engine, LEG_BINS};
use crate::meter::{Calibration, Histogram};
use cortex_m_semihosting::hprint;

/// Prints the report line (instruction counts converted with `cal`).
pub fn print(engine: &Engine, cal: &Calibration, stack_high_water: u32, stack_size: u32) {
    hprint!(
        "firmware-report calib_instructions={} calib_counts={} batches={} encode_errors={} stack_high_water_bytes={} stack_size_bytes={}",
        cal.instructions,
        cal.counts,
        engine.batches,
        engine.encode_errors,
        stack_high_water,
        stack_size
    );
    let mut all = Histogram::<LEG_BINS>::new();
    for (i, h) in engine.counts.leg.iter().enumerate() {
        all.add(h);
        field(&format_args!("leg{}", i + 1), h, cal);
    }
    field(&format_args!("leg"), &all, cal);
    field(&format_args!("batch"), &engine.counts.batch, cal);
    hprint!("\n");
}

fn field<const B: usize>(name: &core::fmt::Arguments, h: &Histogram<B>, cal: &Calibration) {
    hprint!(
        " {}_ticks={} {}_median={} {}_max={}",
        name,
        h.len(),
        name,
        cal.instructions_of(h.median()),
        name,
        cal.instructions_of(h.max())
    );
}
