//! The end-of-run report. Over a serial link under QEMU it is one text line,
//! `firmware-report key=value ...` ([`SerialReport`], read by `hil`'s qemu
//! transport); on a CAN board the same figures go to the log
//! ([`log_engine`], [`log_can`], [`log_ticks`]), statements shared by all
//! boards.

use crate::can::LinkCounters;
use crate::engine::{Engine, LEG_BINS};
use crate::meter::{Calibration, Histogram, Meter};
use crate::tick::TickStats;
use core::fmt;

/// The report line of a serial (QEMU) run.
pub struct SerialReport<'a, M: Meter, const LEGS: usize> {
    /// The engine whose counts are reported.
    pub engine: &'a Engine<M, LEGS>,
    /// Instructions per meter count.
    pub cal: Calibration,
    /// Most stack used [bytes].
    pub stack_high_water: u32,
    /// The stack region [bytes].
    pub stack_size: u32,
    /// Received bytes the firmware had no room for (0 unless the link is broken).
    pub rx_dropped: u32,
}

impl<M: Meter, const LEGS: usize> fmt::Display for SerialReport<'_, M, LEGS> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.engine;
        write!(
            f,
            "firmware-report calib_instructions={} calib_counts={} batches={} encode_errors={} rx_dropped_bytes={} stack_high_water_bytes={} stack_size_bytes={}",
            self.cal.instructions,
            self.cal.counts,
            e.batches,
            e.encode_errors,
            self.rx_dropped,
            self.stack_high_water,
            self.stack_size
        )?;
        let mut all = Histogram::<LEG_BINS, M>::new();
        for (node, h) in e.nodes().iter().zip(e.counts.leg.iter()) {
            all.add(h);
            field(f, format_args!("leg{}", node.leg()), h, &self.cal)?;
        }
        field(f, format_args!("leg"), &all, &self.cal)?;
        field(f, format_args!("batch"), &e.counts.batch, &self.cal)
    }
}

fn field<const B: usize, M: Meter>(
    f: &mut fmt::Formatter<'_>,
    name: fmt::Arguments,
    h: &Histogram<B, M>,
    cal: &Calibration,
) -> fmt::Result {
    write!(
        f,
        " {name}_ticks={} {name}_median={} {name}_max={}",
        h.len(),
        cal.instructions_of(h.median()),
        cal.instructions_of(h.max())
    )
}

/// Logs the engine's counts: per leg ticks and work (median, max, in
/// `cal` units: instructions under QEMU, cycles on a board).
pub fn log_engine<M: Meter, const LEGS: usize>(engine: &Engine<M, LEGS>, cal: &Calibration) {
    crate::info!(
        "engine: {} frames, {} batches, {} replies, {} encode errors",
        engine.frames,
        engine.batches,
        engine.replies,
        engine.encode_errors
    );
    for (node, h) in engine.nodes().iter().zip(engine.counts.leg.iter()) {
        let c = node.counters();
        crate::info!(
            "leg {}: {} ticks, work median {} max {}; missed {}, rejected {}, faults {}",
            node.leg(),
            h.len(),
            cal.instructions_of(h.median()),
            cal.instructions_of(h.max()),
            c.missed,
            c.rejected,
            c.faults
        );
    }
}

/// Logs the CAN link's counters; a loss is a warning.
pub fn log_can(c: &LinkCounters) {
    crate::info!(
        "can: {} received, {} sent, rx queue peak {}",
        c.received,
        c.sent,
        c.rx_queue_peak
    );
    if c.refused + c.rx_queue_full + c.hw_overruns + c.errors + c.tx_dropped > 0 {
        crate::warn!(
            "can: {} refused by the software filter, {} lost to a full queue, {} controller overruns, {} errors, {} replies dropped",
            c.refused,
            c.rx_queue_full,
            c.hw_overruns,
            c.errors,
            c.tx_dropped
        );
    }
}

/// Logs the tick logic's counts (deadline and work in timer counts).
pub fn log_ticks(s: &TickStats) {
    crate::info!(
        "ticks: {} started, {} late (deadline {}, work max {}), {} overruns, {} tick frames ({} after their tick started), {} resyncs, phase error max {}",
        s.ticks,
        s.late,
        s.deadline,
        s.work_max,
        s.overruns,
        s.tick_frames,
        s.late_frames,
        s.resyncs,
        s.phase_error_max
    );
}
