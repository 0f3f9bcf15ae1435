//! When a tick starts, and whether its work met its deadline.
//!
//! - **Lockstep** ([`Lockstep`]): a tick starts when the tick frame arrives
//!   (the HIL model; also CiA 301's synchronous PDOs, which act on SYNC).
//!   The node answers as soon as its sensor frame has been handled; the
//!   answer is late when it leaves more than the deadline after the tick
//!   frame.
//! - **Free-running** ([`FreeRunning`]): a hardware timer ticks at the
//!   control rate on its own clock; the tick frame aligns it. Each tick
//!   frame's arrival says when its tick should start (`offset` after it,
//!   time enough for the leg's sensor frame to follow), and its `TICK_LOW`
//!   says which tick that is (extended to 32 bits as the node does, from
//!   the plant's Heartbeat or from 0), so every timer tick carries its tick
//!   number ([`TickStart::tick`]) and the tick work runs that tick
//!   (`controller::node::Node::tick_at`) whether or not its frames came.
//!   The phase error against the schedule is halved at every tick frame,
//!   by at most `max_step` counts, so clock drift and arrival jitter are
//!   followed smoothly; an error beyond a quarter period (the first tick
//!   frame, or a plant that restarted) re-aligns at once. A tick frame that
//!   comes after its tick already started is late ([`TickStats::late_frames`]:
//!   that tick ran without its sample). Without tick frames the timer keeps
//!   ticking at its own rate, numbering on. A tick's work is late when it
//!   ends more than `deadline` counts after the tick started; a timer tick
//!   that comes while the previous tick's work still runs is an overrun.
//!
//! Times are counts of a free-running 32-bit timer (1 MHz on the boards),
//! compared with wrapping arithmetic.

use protocol::budget::frame_bits_worst;
use protocol::seq::{SyncEvent, TickTracker};
use protocol::{message::frame_len, Function};

/// Signed distance from `from` to `to` on a wrapping 32-bit clock.
#[inline]
fn diff(to: u32, from: u32) -> i32 {
    to.wrapping_sub(from) as i32
}

/// The worst-case time of one frame of `function` on the bus [timer counts].
pub fn frame_time(function: Function, timer_hz: u32, bitrate: u32) -> u32 {
    let bits = u64::from(frame_bits_worst(frame_len(function)));
    (bits * u64::from(timer_hz)).div_ceil(u64::from(bitrate.max(1))) as u32
}

/// The schedule of a free-running tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FreeRunConfig {
    /// Timer counts per tick (1/f_sc).
    pub period: u32,
    /// From the tick frame's arrival to the start of its tick [counts].
    pub offset: u32,
    /// From a tick's start to the end of its work at the latest [counts].
    pub deadline: u32,
    /// Most phase correction per tick frame [counts].
    pub max_step: u32,
}

impl FreeRunConfig {
    /// The schedule for a bus per leg at `bitrate` bit/s, a timer at
    /// `timer_hz` and ticks at `tick_hz`: the tick starts when the leg's
    /// sensor frame (worst case, after the tick frame) has arrived plus a
    /// margin of 5 % of the period for interrupt latency; the work must end
    /// in time for the command frame to be on the bus before the next tick
    /// frame; the correction is at most 2 % of a period per tick frame.
    pub fn for_bus(timer_hz: u32, tick_hz: u32, bitrate: u32) -> Self {
        let period = timer_hz / tick_hz.max(1);
        let t = |f| frame_time(f, timer_hz, bitrate);
        let offset = t(Function::Sensor) + period / 20;
        let deadline = period.saturating_sub(offset + t(Function::Sync) + t(Function::Command));
        Self {
            period,
            offset,
            deadline,
            max_step: (period / 50).max(1),
        }
    }
}

/// What the tick logic counted (saturating).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TickStats {
    /// Ticks started.
    pub ticks: u32,
    /// Ticks whose work ended after the deadline (overruns included).
    pub late: u32,
    /// Timer ticks that came while the previous tick's work still ran.
    pub overruns: u32,
    /// Tick frames seen.
    pub tick_frames: u32,
    /// Tick frames that came after their tick had started (free-running:
    /// that tick ran without its sample).
    pub late_frames: u32,
    /// Times the schedule was re-aligned at once (first lock, big jumps).
    pub resyncs: u32,
    /// Longest work of one tick [counts].
    pub work_max: u32,
    /// The deadline the work is held against [counts from the tick start].
    pub deadline: u32,
    /// Largest phase error after lock [counts].
    pub phase_error_max: u32,
    /// The last phase error [counts, positive: the tick came early].
    pub phase_error_last: i32,
}

/// A tick that started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickStart {
    /// The tick's number (the plant's tick it belongs to).
    pub tick: u32,
    /// When it started (as scheduled) [counts].
    pub at: u32,
    /// How long after that the timer interrupt ran [counts].
    pub latency: u32,
}

/// The lockstep tick: starts at the tick frame, ends at the leg's answer.
#[derive(Debug, Clone, Copy)]
pub struct Lockstep {
    started: Option<u32>,
    /// Counted so far.
    pub stats: TickStats,
}

impl Lockstep {
    /// A lockstep tick whose answer is due `deadline` counts after the tick frame.
    pub const fn new(deadline: u32) -> Self {
        Self {
            started: None,
            stats: TickStats {
                ticks: 0,
                late: 0,
                overruns: 0,
                tick_frames: 0,
                late_frames: 0,
                resyncs: 0,
                work_max: 0,
                deadline,
                phase_error_max: 0,
                phase_error_last: 0,
            },
        }
    }

    /// The tick frame arrived at `at`: a tick starts.
    pub fn on_tick_frame(&mut self, at: u32) {
        self.stats.tick_frames = self.stats.tick_frames.saturating_add(1);
        self.stats.ticks = self.stats.ticks.saturating_add(1);
        self.started = Some(at);
    }

    /// The leg's command left at `at`: the tick's work is done.
    pub fn on_answer(&mut self, at: u32) {
        if let Some(s) = self.started.take() {
            let work = at.wrapping_sub(s);
            self.stats.work_max = self.stats.work_max.max(work);
            if work > self.stats.deadline {
                self.stats.late = self.stats.late.saturating_add(1);
            }
        }
    }
}

/// The free-running tick: a timer schedule aligned by the tick frames.
#[derive(Debug, Clone, Copy)]
pub struct FreeRunning {
    cfg: FreeRunConfig,
    next: u32,
    /// The number of the tick that starts at `next`, once a tick frame locked the schedule.
    next_tick: Option<u32>,
    ticks: TickTracker,
    busy: Option<u32>,
    /// Counted so far.
    pub stats: TickStats,
}

impl FreeRunning {
    /// A schedule whose first tick is one period after `now`.
    pub fn new(cfg: FreeRunConfig, now: u32) -> Self {
        Self {
            cfg,
            next: now.wrapping_add(cfg.period),
            next_tick: None,
            ticks: TickTracker::new(),
            busy: None,
            stats: TickStats {
                deadline: cfg.deadline,
                ..TickStats::default()
            },
        }
    }

    /// The schedule.
    pub fn config(&self) -> &FreeRunConfig {
        &self.cfg
    }

    /// When the next tick starts (the timer's next compare value).
    pub fn next(&self) -> u32 {
        self.next
    }

    /// True once a tick frame has aligned the schedule.
    pub fn locked(&self) -> bool {
        self.next_tick.is_some()
    }

    /// The number of the next tick (once locked).
    pub fn next_tick(&self) -> Option<u32> {
        self.next_tick
    }

    /// The plant's Heartbeat said the tick is `tick`: the first tick frame
    /// extends its `TICK_LOW` from there (as the node does).
    pub fn on_heartbeat(&mut self, tick: u32) {
        if self.ticks.tick().is_none() {
            self.ticks.on_heartbeat(tick);
        }
    }

    /// A tick frame with `tick_low` arrived at `at`: its tick starts at
    /// `at + offset`. Aligns the schedule and returns the new time of the
    /// next tick (a stale tick frame changes nothing).
    pub fn on_tick_frame(&mut self, at: u32, tick_low: u16) -> u32 {
        self.stats.tick_frames = self.stats.tick_frames.saturating_add(1);
        let SyncEvent::Advanced { tick: k, .. } = self.ticks.on_sync(tick_low) else {
            return self.next;
        };
        let target = at.wrapping_add(self.cfg.offset);
        let quarter = self.cfg.period / 4;
        match self.next_tick {
            Some(n) if n == k => {
                let err = diff(target, self.next);
                self.align(err, target, k);
            }
            Some(n) if n == k.wrapping_add(1) => {
                // Tick k started before its frame came: it ran without its
                // sample. Align on the tick that started.
                self.stats.late_frames = self.stats.late_frames.saturating_add(1);
                let started = self.next.wrapping_sub(self.cfg.period);
                let err = diff(target, started);
                if err.unsigned_abs() > quarter {
                    self.resync(target.wrapping_add(self.cfg.period), n);
                } else {
                    self.align(err, target, k);
                }
            }
            _ => self.resync(target, k),
        }
        self.next
    }

    /// Corrects the next tick by half the phase error `err` (bounded), or
    /// re-aligns on `target` (tick `k`) when the error is beyond a quarter period.
    fn align(&mut self, err: i32, target: u32, k: u32) {
        self.stats.phase_error_last = err;
        if err.unsigned_abs() > self.cfg.period / 4 {
            self.resync(target, k);
            return;
        }
        self.stats.phase_error_max = self.stats.phase_error_max.max(err.unsigned_abs());
        let step = self.cfg.max_step as i32;
        self.next = self.next.wrapping_add((err / 2).clamp(-step, step) as u32);
    }

    fn resync(&mut self, at: u32, tick: u32) {
        self.next = at;
        self.next_tick = Some(tick);
        self.stats.resyncs = self.stats.resyncs.saturating_add(1);
    }

    /// The timer fired at `now` for the tick scheduled at [`FreeRunning::next`]:
    /// the tick starts, and the next one is scheduled a period later. Before
    /// the first tick frame the timer keeps its period but no tick starts
    /// (there is no tick number yet): `None`.
    pub fn on_timer(&mut self, now: u32) -> Option<TickStart> {
        let at = self.next;
        self.next = at.wrapping_add(self.cfg.period);
        let tick = self.next_tick?;
        self.next_tick = Some(tick.wrapping_add(1));
        if self.busy.is_some() {
            self.stats.overruns = self.stats.overruns.saturating_add(1);
            self.stats.late = self.stats.late.saturating_add(1);
        }
        self.busy = Some(at);
        self.stats.ticks = self.stats.ticks.saturating_add(1);
        Some(TickStart {
            tick,
            at,
            latency: now.wrapping_sub(at),
        })
    }

    /// The tick's work ended at `now`.
    pub fn on_work_done(&mut self, now: u32) {
        if let Some(start) = self.busy.take() {
            let work = now.wrapping_sub(start);
            self.stats.work_max = self.stats.work_max.max(work);
            if work > self.cfg.deadline {
                self.stats.late = self.stats.late.saturating_add(1);
            }
        }
    }
}
