//! The free-running tick on the host, against lockstep: a device with the
//! CAN frame link on the in-memory bus ticks from a simulated 2 kHz timer
//! (1 MHz counts) that its tick frames align, each tick numbered by the
//! schedule; a lockstep node gets the same frames. Where the tick frame
//! (and the sensor frame after it) arrives before its tick starts, both
//! send the same frames, bit for bit, tick by tick; where it comes late,
//! the tick runs without its sample, the late frame is counted, and the
//! frames still equal those of a lockstep node whose sensor frame for that
//! tick came only after the next tick frame.

mod common;

use controller::node::{Node, NodeSettings};
use embedded_can::nb::Can as _;
use firmware_core::can::{on_rx_interrupt_free_running, run_tick, serve_held, CanLink};
use firmware_core::engine::Engine;
use firmware_core::membus::MemBus;
use firmware_core::meter::NoMeter;
use firmware_core::tick::{frame_time, FreeRunConfig, FreeRunning, TickStats};
use protocol::{CanFrame, Function};
use std::collections::BTreeMap;

const LEG: u8 = 3;
const TICKS: u32 = 1200;
/// Timer counts per second, tick rate, bit rate.
const TIMER_HZ: u32 = 1_000_000;
const TICK_HZ: u32 = 2000;
const BITRATE: u32 = 1_000_000;

/// When the plant's frames of tick `k` arrive: `(sync, sensor)` times.
type Arrivals<'a> = dyn Fn(u32) -> (u32, u32) + 'a;

/// What the free-running device did.
struct Run {
    /// Frames sent, by the tick that produced them.
    sent: BTreeMap<u32, Vec<CanFrame>>,
    stats: TickStats,
    missed: u32,
    rejected: u32,
    ticks: u32,
}

/// The device on a bus of its own with the plant; the plant's frames of
/// tick `k` arrive at `arrive(k)`.
fn free_running(arrive: &Arrivals<'_>) -> Run {
    let bus = MemBus::new();
    let mut plant = bus.attach(64, 64, 0);
    let mut link = CanLink::new(bus.attach(3, 3, 28), &[LEG]).unwrap();
    let mut engine = Engine::<NoMeter, 1>::new();
    engine.boot(&[LEG], NodeSettings::default()).unwrap();
    let cfg = FreeRunConfig::for_bus(TIMER_HZ, TICK_HZ, BITRATE);
    let mut fr = FreeRunning::new(cfg, 0);
    // The configuration burst, before the first tick frame.
    for f in common::config_frames(LEG) {
        plant.transmit(&f).unwrap();
        bus.step();
        on_rx_interrupt_free_running(&mut link, &mut fr, 100);
        serve_held(&mut engine, &mut link);
        while bus.step().is_some() {}
        while plant.receive().is_ok() {}
    }
    // The plant's frames in time order.
    let mut events: Vec<(u32, CanFrame)> = (0..TICKS)
        .flat_map(|k| {
            let (s, x) = arrive(k);
            [(s, common::sync(k)), (x, common::sensor(LEG, k))]
        })
        .collect();
    events.sort_by_key(|e| e.0);
    let mut events = events.into_iter().peekable();
    let mut sent: BTreeMap<u32, Vec<CanFrame>> = BTreeMap::new();
    let last = arrive(TICKS - 1).1 + cfg.period;
    loop {
        let timer = fr.next();
        match events.peek() {
            Some(&(at, f)) if at <= timer => {
                events.next();
                plant.transmit(&f).unwrap();
                bus.step();
                // The RX interrupt moves the compare value; the thread-mode
                // work hands the frame to the node at once.
                on_rx_interrupt_free_running(&mut link, &mut fr, at);
                serve_held(&mut engine, &mut link);
                assert!(bus.step().is_none(), "no reply to a tick's frames");
            }
            _ if timer > last => break,
            _ => {
                if let Some(start) = fr.on_timer(timer) {
                    run_tick(&mut engine, &mut link, start);
                    while bus.step().is_some() {}
                    let out = sent.entry(start.tick).or_default();
                    while let Ok(f) = plant.receive() {
                        out.push(f);
                    }
                    fr.on_work_done(timer + 30);
                }
            }
        }
    }
    let c = engine.nodes()[0].counters();
    Run {
        sent,
        stats: fr.stats,
        missed: c.missed,
        rejected: c.rejected,
        ticks: c.ticks,
    }
}

/// A lockstep node fed tick by tick; the sensor frame of a tick in `late`
/// comes after the next tick frame (so it is stale there, as in the
/// free-running run it came after its tick started).
fn lockstep(late: &[u32]) -> BTreeMap<u32, Vec<CanFrame>> {
    let mut node = Node::<4>::new(LEG, NodeSettings::default());
    for f in common::config_frames(LEG) {
        node.handle(&f);
    }
    let mut sent: BTreeMap<u32, Vec<CanFrame>> = BTreeMap::new();
    for k in 0..TICKS {
        assert!(node.handle(&common::sync(k)).is_empty());
        if k > 0 && late.contains(&(k - 1)) {
            assert!(node.handle(&common::sensor(LEG, k - 1)).is_empty());
        }
        if !late.contains(&k) {
            let out = node.handle(&common::sensor(LEG, k));
            sent.insert(k, out.to_vec());
        }
    }
    sent
}

/// Fails at the first tick whose frames differ (compared in bus order:
/// arbitration sends the lowest identifier first).
fn same(got: &BTreeMap<u32, Vec<CanFrame>>, want: &BTreeMap<u32, Vec<CanFrame>>) {
    let sorted = |v: &Vec<CanFrame>| {
        let mut v = v.clone();
        v.sort_by_key(|f| f.raw_id());
        v
    };
    for (k, w) in want {
        assert_eq!(
            got.get(k).map(sorted),
            Some(sorted(w)),
            "tick {k}: free-running vs lockstep"
        );
    }
    assert_eq!(got.len(), want.len(), "ticks with frames");
}

/// The plant's tick `k` starts at 1000 + 500 k us (+ `jitter(k)`): the tick
/// frame ends after its frame time, the sensor frame after both.
fn on_bus(k: u32, jitter: i32) -> (u32, u32) {
    let t0 = (1000 + 500 * k as i32 + jitter) as u32;
    let sync = t0 + frame_time(Function::Sync, TIMER_HZ, BITRATE);
    (sync, sync + frame_time(Function::Sensor, TIMER_HZ, BITRATE))
}

/// Deterministic jitter in [-j, j] counts.
fn jitter(k: u32, j: i32) -> i32 {
    ((k.wrapping_mul(2_654_435_761) >> 16) % (2 * j as u32 + 1)) as i32 - j
}

#[test]
fn on_time_tick_frames_give_the_lockstep_frames_tick_by_tick() {
    // +-8 us of arrival jitter: every frame still before its tick starts
    // (the sensor frame ends 135 us after the tick frame, the tick starts
    // 160 us after it as the schedule predicts it).
    let run = free_running(&|k| on_bus(k, jitter(k, 8)));
    let want = lockstep(&[]);
    assert_eq!(run.sent.len(), TICKS as usize);
    same(&run.sent, &want);
    let commands = run
        .sent
        .values()
        .flatten()
        .filter(|f| protocol::id::unpack(f.raw_id()).is_ok_and(|(f, _)| f == Function::Command))
        .count();
    assert_eq!(commands, TICKS as usize);
    assert_eq!(run.ticks, TICKS);
    assert_eq!((run.missed, run.rejected), (0, 0));
    assert_eq!(run.stats.ticks, TICKS);
    assert_eq!(run.stats.late_frames, 0);
    assert_eq!(run.stats.resyncs, 1, "{:?}", run.stats);
    assert_eq!(run.stats.late, 0);
    assert!(run.stats.phase_error_max <= 16, "{:?}", run.stats);
}

#[test]
fn late_tick_frames_are_counted_and_their_ticks_run_without_a_sample() {
    // Ticks 300, 555 and 777: the plant's frames come 200 us late, after
    // the tick started (160 us after the tick frame's expected arrival).
    let late = [300u32, 555, 777];
    let run = free_running(&|k| on_bus(k, if late.contains(&k) { 200 } else { 0 }));
    check_late(run, &late);
}

#[test]
fn a_plant_that_shifts_its_phase_costs_one_late_tick() {
    // From tick 600 on every frame comes 200 us later: tick 600 runs
    // without its sample, then the schedule follows (one re-alignment).
    let run = free_running(&|k| on_bus(k, if k >= 600 { 200 } else { 0 }));
    assert_eq!(run.stats.resyncs, 2, "{:?}", run.stats);
    check_late(run, &[600]);
}

/// The ticks in `late` ran without their samples; everything else as lockstep.
fn check_late(run: Run, late: &[u32]) {
    let want = lockstep(late);
    assert_eq!(run.stats.late_frames, late.len() as u32, "{:?}", run.stats);
    assert_eq!(run.missed, late.len() as u32);
    assert_eq!(
        run.rejected,
        late.len() as u32,
        "each late sample is refused"
    );
    assert_eq!(run.ticks, TICKS - late.len() as u32);
    // Every tick ran, on time; no Command for a late tick.
    assert_eq!(run.stats.ticks, TICKS);
    for k in late {
        assert_eq!(run.sent.get(k).map(Vec::len), Some(0), "tick {k}");
    }
    let sent: BTreeMap<u32, Vec<CanFrame>> = run
        .sent
        .into_iter()
        .filter(|(_, v)| !v.is_empty())
        .collect();
    same(&sent, &want);
}
