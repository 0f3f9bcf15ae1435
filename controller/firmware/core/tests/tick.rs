//! The tick logic on a simulated clock: the free-running schedule locks
//! to the tick frames through drift and jitter, keeps ticking without
//! them, and counts late work and overruns; the lockstep tick counts late
//! answers.

use firmware_core::tick::{frame_time, FreeRunConfig, FreeRunning, Lockstep};
use protocol::Function;

/// 1 MHz timer, 2 kHz ticks, 1 Mbit/s bus.
fn cfg() -> FreeRunConfig {
    FreeRunConfig::for_bus(1_000_000, 2000, 1_000_000)
}

#[test]
fn the_schedule_for_a_bus_per_leg() {
    let c = cfg();
    assert_eq!(c.period, 500);
    // Sensor frame 135 bits worst case, 25 us margin.
    assert_eq!(frame_time(Function::Sensor, 1_000_000, 1_000_000), 135);
    assert_eq!(c.offset, 160);
    // 500 - 160 - Sync 75 - Command 115.
    assert_eq!(c.deadline, 150);
    assert_eq!(c.max_step, 10);
}

/// A plant whose tick frames come every `plant_period` device counts
/// (drift: not exactly 500) with deterministic jitter; returns the tick
/// starts relative to each tick frame's arrival.
fn simulate(
    plant_period: f64,
    jitter: i32,
    drop: impl Fn(u32) -> bool,
    n: u32,
) -> (FreeRunning, Vec<i64>) {
    let c = cfg();
    let mut fr = FreeRunning::new(c, 0);
    let mut rel = Vec::new();
    let mut last_sync: Option<u32> = None;
    let mut k = 0u32;
    // Events in time order: tick frames at 1000 + k * plant_period, timer at fr.next().
    let sync_at = |k: u32| {
        let j = ((k.wrapping_mul(2_654_435_761) >> 16) % (2 * jitter as u32 + 1)) as i32 - jitter;
        (1000.0 + f64::from(k) * plant_period).round() as i64 + i64::from(j)
    };
    let mut next_sync = sync_at(0);
    while k < n {
        let timer = i64::from(fr.next());
        if next_sync <= timer {
            if !drop(k) {
                fr.on_tick_frame(next_sync as u32, k as u16);
                last_sync = Some(next_sync as u32);
            }
            k += 1;
            next_sync = sync_at(k);
        } else if let Some(start) = fr.on_timer(timer as u32 + 2) {
            if let Some(s) = last_sync {
                rel.push(i64::from(start.at) - i64::from(s));
            }
            fr.on_work_done(start.at.wrapping_add(40));
        }
    }
    (fr, rel)
}

#[test]
fn free_running_locks_to_the_tick_frames_through_drift_and_jitter() {
    // +200 ppm drift, +-3 counts of arrival jitter.
    let (fr, rel) = simulate(500.1, 3, |_| false, 4000);
    let c = cfg();
    assert!(fr.locked());
    assert_eq!(fr.stats.resyncs, 1, "only the first tick frame re-aligns");
    assert_eq!(fr.stats.late, 0);
    assert_eq!(fr.stats.overruns, 0);
    // After settling, every tick starts offset after its tick frame, within the jitter.
    for (i, r) in rel.iter().enumerate().skip(20) {
        assert!((r - i64::from(c.offset)).abs() <= 8, "tick {i}: {r}");
    }
    assert!(
        fr.stats.phase_error_max <= 10,
        "{}",
        fr.stats.phase_error_max
    );
}

#[test]
fn free_running_keeps_ticking_without_tick_frames_and_realigns() {
    // 50 tick frames lost in a row, at +1000 ppm drift.
    let (fr, rel) = simulate(500.5, 0, |k| (100..150).contains(&k), 400);
    assert_eq!(fr.stats.resyncs, 1);
    assert_eq!(fr.stats.tick_frames, 350);
    // Ticks went on during the gap, one per period.
    assert!(fr.stats.ticks >= 399, "{}", fr.stats.ticks);
    let c = cfg();
    for r in rel.iter().skip(180) {
        assert!((r - i64::from(c.offset)).abs() <= 2, "{r}");
    }
}

#[test]
fn free_running_counts_late_work_and_overruns() {
    let c = cfg();
    let mut fr = FreeRunning::new(c, 0);
    // No tick before the first tick frame: no tick number yet.
    assert_eq!(fr.on_timer(c.period), None);
    fr.on_tick_frame(1000, 0);
    let s = fr.on_timer(1000 + c.offset).unwrap();
    assert_eq!(s.tick, 0);
    fr.on_work_done(s.at + c.deadline); // on time
    let s = fr.on_timer(s.at + c.period).unwrap();
    assert_eq!(s.tick, 1);
    fr.on_work_done(s.at + c.deadline + 1); // late
    let s = fr.on_timer(s.at + c.period).unwrap();
    // Work still running at the next timer tick: an overrun.
    let s2 = fr.on_timer(s.at + c.period + 3).unwrap();
    assert_eq!((s2.latency, s2.tick), (3, 3));
    fr.on_work_done(s2.at + 10);
    assert_eq!(fr.stats.late, 2);
    assert_eq!(fr.stats.overruns, 1);
    assert_eq!(fr.stats.ticks, 4);
    assert_eq!(fr.stats.work_max, c.deadline + 1);
}

#[test]
fn a_tick_frame_far_off_the_schedule_realigns_at_once() {
    let c = cfg();
    let mut fr = FreeRunning::new(c, 0);
    fr.on_tick_frame(1000, 0);
    assert_eq!(fr.next(), 1000 + c.offset);
    assert_eq!(fr.next_tick(), Some(0));
    // The plant restarts 200 counts off: more than a quarter period.
    fr.on_tick_frame(1700, 1);
    assert_eq!(fr.next(), 1700 + c.offset);
    assert_eq!(fr.stats.resyncs, 2);
    // Wrapping clock.
    let mut fr = FreeRunning::new(c, u32::MAX - 100);
    fr.on_tick_frame(u32::MAX - 50, 7);
    let s = fr.on_timer(fr.next()).unwrap();
    assert_eq!(s.at, (u32::MAX - 50).wrapping_add(c.offset));
    assert_eq!(s.tick, 7);
    fr.on_tick_frame(s.at.wrapping_sub(c.offset).wrapping_add(c.period + 4), 8);
    assert_eq!(fr.next(), s.at.wrapping_add(c.period + 2));
    assert_eq!(fr.stats.resyncs, 1);
}

#[test]
fn lockstep_answers_are_late_after_the_deadline() {
    let mut ls = Lockstep::new(300);
    ls.on_tick_frame(0);
    ls.on_answer(120);
    ls.on_tick_frame(500);
    ls.on_answer(801);
    ls.on_answer(900); // no tick open: ignored
    assert_eq!(
        (ls.stats.ticks, ls.stats.late, ls.stats.work_max),
        (2, 1, 301)
    );
}

#[test]
fn tick_numbers_follow_the_tick_frames_and_the_heartbeat() {
    let c = cfg();
    let sync = |k: u32| 1000 + k * c.period;
    let mut fr = FreeRunning::new(c, 0);
    // The plant's Heartbeat gives the whole tick: TICK_LOW 5 is then tick 0x3_0005.
    fr.on_heartbeat(0x3_0000);
    fr.on_tick_frame(sync(5), 5);
    let s = fr.on_timer(fr.next()).unwrap();
    assert_eq!((s.tick, s.at), (0x3_0005, sync(5) + c.offset));
    // Tick frames 6 and 7 lost: the timer numbers on.
    assert_eq!(fr.on_timer(fr.next()).map(|s| s.tick), Some(0x3_0006));
    assert_eq!(fr.on_timer(fr.next()).map(|s| s.tick), Some(0x3_0007));
    // Tick frame 8 on time agrees with the schedule: no re-alignment.
    fr.on_tick_frame(sync(8), 8);
    assert_eq!(fr.next_tick(), Some(0x3_0008));
    assert_eq!(fr.stats.resyncs, 1);
    let s = fr.on_timer(fr.next()).unwrap();
    assert_eq!(s.tick, 0x3_0008);
    assert_eq!(fr.stats.late_frames, 0);
    // Tick frame 9 comes 10 counts after tick 9 started: late (tick 9 ran
    // without its sample); the schedule goes on with tick 10.
    let s9 = fr.on_timer(fr.next()).unwrap();
    assert_eq!(s9.tick, 0x3_0009);
    fr.on_tick_frame(s9.at + 10, 9);
    assert_eq!(fr.stats.late_frames, 1);
    assert_eq!(fr.on_timer(fr.next()).map(|s| s.tick), Some(0x3_000A));
    // A stale tick frame changes nothing.
    let before = fr.next();
    fr.on_tick_frame(sync(3), 3);
    assert_eq!((fr.next(), fr.next_tick()), (before, Some(0x3_000B)));
}
