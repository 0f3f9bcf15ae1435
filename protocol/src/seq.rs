//! Tying frames to ticks: the rule by which stale or reordered data is rejected.
//!
//! 1. The plant starts tick k with Sync(COUNTER = `k mod 240 + 1`, CiA 301's
//!    SYNC counter, [`sync_counter`]). A node extends it to the full tick
//!    with [`extend_sync`] from the tick it last knew (the plant's Clock frame
//!    carries the full tick, for a node that joins late, e.g. after a reset).
//!    A Sync that does not move the tick forward is stale and ignored
//!    ([`TickTracker::on_sync`]); up to 119 missed Syncs are recognised as
//!    such, a Sync up to 120 ticks old as stale.
//! 2. A Sensor frame is data of tick k iff it arrives after Sync(k) and before
//!    Sync(k + 1) and its `SEQ4 == k mod 16` ([`seq4_matches`]); any other SEQ4 is
//!    stale or reordered and is rejected (and counted).
//! 3. A Command is the command for tick k iff its `SEQ8 == k mod 256`
//!    ([`seq8_matches`]) and it arrives before the plant's deadline for k;
//!    otherwise it is rejected (and counted) and the plant applies its
//!    missing-command policy.
//! 4. A frame of tick k - 16 (Sensor) or k - 256 (Command) would alias a current
//!    one. Rule 2 and 3 exclude it on a bus (a frame only counts within its
//!    tick's window, and a bus delivers in order within microseconds); the
//!    serial batch carries the full 32-bit tick.

/// The largest SYNC counter (CiA 301: the synchronous counter overflow value is at most 240).
pub const SYNC_COUNTER_MAX: u8 = 240;

/// The Sync frame's counter of tick `tick`: `tick mod 240 + 1`, 1..=240.
pub const fn sync_counter(tick: u32) -> u8 {
    (tick % SYNC_COUNTER_MAX as u32) as u8 + 1
}

/// The tick whose Sync counter is `counter` (1..=240), nearest to `reference`
/// (from 119 ticks before to 120 after it). A counter outside 1..=240 is
/// read modulo 240 (`SyncRepr::parse` refuses it before it gets here).
pub fn extend_sync(reference: u32, counter: u8) -> u32 {
    let m = u32::from(SYNC_COUNTER_MAX);
    let want = u32::from(counter.wrapping_sub(1)) % m;
    let ahead = (want + m - reference % m) % m;
    if ahead > m / 2 {
        reference.wrapping_sub(m - ahead)
    } else {
        reference.wrapping_add(ahead)
    }
}

/// `tick mod 16`, the Sensor frame's sequence.
pub const fn seq4(tick: u32) -> u8 {
    (tick & 0xF) as u8
}

/// `tick mod 256`, the Command frame's sequence.
pub const fn seq8(tick: u32) -> u8 {
    (tick & 0xFF) as u8
}

/// True when a Sensor frame's SEQ4 belongs to `tick`.
pub const fn seq4_matches(tick: u32, seq: u8) -> bool {
    seq == seq4(tick)
}

/// True when a Command frame's SEQ8 belongs to `tick`.
pub const fn seq8_matches(tick: u32, seq: u8) -> bool {
    seq == seq8(tick)
}

/// How far a `bits`-wide sequence lies from `tick` (for counting and logs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// The frame belongs to `tick`.
    Current,
    /// The frame is from `ticks` ticks ago (1..=half the sequence range).
    Stale {
        /// Age in ticks.
        ticks: u32,
    },
    /// The frame is from a later tick (the receiver missed Syncs).
    Ahead {
        /// Lead in ticks.
        ticks: u32,
    },
}

/// Classifies sequence `seq` (`bits` wide, 1..=16) against `tick`.
pub fn freshness(tick: u32, seq: u16, bits: u8) -> Freshness {
    let bits = bits.clamp(1, 16);
    let m = 1u32 << bits;
    let behind = tick.wrapping_sub(u32::from(seq)) & (m - 1);
    match behind {
        0 => Freshness::Current,
        b if b <= m / 2 => Freshness::Stale { ticks: b },
        b => Freshness::Ahead { ticks: m - b },
    }
}

/// A node's view of the current tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TickTracker {
    tick: Option<u32>,
}

/// What a Sync did to the tracker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SyncEvent {
    /// The tick advanced by `skipped + 1` (`skipped` Syncs were missed).
    Advanced {
        /// The new tick.
        tick: u32,
        /// Syncs missed in between.
        skipped: u32,
    },
    /// The Sync did not move the tick forward: ignored.
    Stale,
}

impl TickTracker {
    /// A tracker that has seen no Sync yet (the first Sync extends from tick 0).
    pub const fn new() -> TickTracker {
        TickTracker { tick: None }
    }

    /// The current tick, once a Sync or Heartbeat set it.
    pub const fn tick(&self) -> Option<u32> {
        self.tick
    }

    /// Sets the full tick from the plant's Clock frame.
    pub fn on_clock(&mut self, tick: u32) {
        self.tick = Some(tick);
    }

    /// Applies a Sync's counter.
    pub fn on_sync(&mut self, counter: u8) -> SyncEvent {
        match self.tick {
            None => {
                // The first Sync a node hears: the run's first 240 ticks.
                let t = u32::from(counter.wrapping_sub(1)) % u32::from(SYNC_COUNTER_MAX);
                self.tick = Some(t);
                SyncEvent::Advanced {
                    tick: t,
                    skipped: 0,
                }
            }
            Some(prev) => {
                let t = extend_sync(prev, counter);
                let step = t.wrapping_sub(prev);
                if step == 0 || step > u32::from(SYNC_COUNTER_MAX / 2) {
                    return SyncEvent::Stale;
                }
                self.tick = Some(t);
                SyncEvent::Advanced {
                    tick: t,
                    skipped: step - 1,
                }
            }
        }
    }

    /// True when a Sensor frame with `seq` belongs to the current tick.
    pub fn accepts_sensor(&self, seq: u8) -> bool {
        self.tick.is_some_and(|t| seq4_matches(t, seq))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequences() {
        assert!(seq4_matches(0x1234_5678, 8));
        assert!(!seq4_matches(0x1234_5678, 7));
        assert!(seq8_matches(300, 44));
        assert_eq!(freshness(100, seq4(100) as u16, 4), Freshness::Current);
        assert_eq!(
            freshness(100, seq4(97) as u16, 4),
            Freshness::Stale { ticks: 3 }
        );
        assert_eq!(
            freshness(100, seq4(102) as u16, 4),
            Freshness::Ahead { ticks: 2 }
        );
        assert_eq!(
            freshness(3, seq8(u32::MAX) as u16, 8),
            Freshness::Stale { ticks: 4 }
        );
    }

    #[test]
    fn extend_sync_across_wrap() {
        // (2^32 is no multiple of 240: the counter jumps where the 32-bit tick
        // wraps, after 24.8 days at 2 kHz.)
        for reference in [119u32, 239, 240, 1_000_000, u32::MAX - 120] {
            for d in -119i64..=120 {
                let t = (i64::from(reference) + d).rem_euclid(1 << 32) as u32;
                assert_eq!(
                    extend_sync(reference, sync_counter(t)),
                    t,
                    "reference {reference}, offset {d}"
                );
            }
        }
        assert_eq!(sync_counter(u32::MAX), (u32::MAX % 240) as u8 + 1);
    }

    #[test]
    fn tracker_advances_and_ignores_stale() {
        let mut t = TickTracker::new();
        let c = sync_counter;
        assert!(!t.accepts_sensor(0));
        assert_eq!(
            t.on_sync(c(0)),
            SyncEvent::Advanced {
                tick: 0,
                skipped: 0
            }
        );
        assert_eq!(
            t.on_sync(c(1)),
            SyncEvent::Advanced {
                tick: 1,
                skipped: 0
            }
        );
        assert_eq!(t.on_sync(c(1)), SyncEvent::Stale);
        assert_eq!(t.on_sync(c(0)), SyncEvent::Stale);
        assert_eq!(
            t.on_sync(c(4)),
            SyncEvent::Advanced {
                tick: 4,
                skipped: 2
            }
        );
        assert!(t.accepts_sensor(4) && !t.accepts_sensor(3));
        t.on_clock(70_000);
        assert_eq!(
            t.on_sync(c(70_001)),
            SyncEvent::Advanced {
                tick: 70_001,
                skipped: 0
            }
        );
        // The counter wraps every 240 ticks; the tracker follows across it.
        for k in 70_002..70_002 + 1000 {
            assert_eq!(
                t.on_sync(c(k)),
                SyncEvent::Advanced {
                    tick: k,
                    skipped: 0
                }
            );
        }
        assert_eq!(t.on_sync(c(71_001 - 119)), SyncEvent::Stale);
        assert_eq!(
            t.on_sync(c(71_001 + 119)),
            SyncEvent::Advanced {
                tick: 71_001 + 119,
                skipped: 118
            }
        );
    }
}
