//! Tying frames to ticks: the rule by which stale or reordered data is rejected.
//!
//! 1. The plant starts tick k with Sync(`k mod 65536`). A node extends it to the
//!    full tick with [`extend_tick`] from the tick it last knew (the plant's
//!    Heartbeat carries the full tick, for a node that joins late). A Sync that
//!    does not move the tick forward is stale and ignored ([`TickTracker::on_sync`]).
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

/// The tick whose low 16 bits are `low`, nearest to `reference` (ties go forward).
pub fn extend_tick(reference: u32, low: u16) -> u32 {
    let delta = low.wrapping_sub(reference as u16) as i16;
    reference.wrapping_add(delta as i32 as u32)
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

    /// Sets the full tick from the plant's Heartbeat.
    pub fn on_heartbeat(&mut self, tick: u32) {
        self.tick = Some(tick);
    }

    /// Applies a Sync's `TICK_LOW`.
    pub fn on_sync(&mut self, tick_low: u16) -> SyncEvent {
        match self.tick {
            None => {
                let t = extend_tick(0, tick_low);
                self.tick = Some(t);
                SyncEvent::Advanced {
                    tick: t,
                    skipped: 0,
                }
            }
            Some(prev) => {
                let t = extend_tick(prev, tick_low);
                let step = t.wrapping_sub(prev);
                if step == 0 || step > u32::from(u16::MAX / 2) {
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
    fn extend_tick_across_wrap() {
        assert_eq!(extend_tick(65_535, 0), 65_536);
        assert_eq!(extend_tick(65_536, 65_535), 65_535);
        assert_eq!(extend_tick(1_000_000, (1_000_000u32 + 5) as u16), 1_000_005);
        assert_eq!(extend_tick(0, 65_535), u32::MAX);
    }

    #[test]
    fn tracker_advances_and_ignores_stale() {
        let mut t = TickTracker::new();
        assert!(!t.accepts_sensor(0));
        assert_eq!(
            t.on_sync(0),
            SyncEvent::Advanced {
                tick: 0,
                skipped: 0
            }
        );
        assert_eq!(
            t.on_sync(1),
            SyncEvent::Advanced {
                tick: 1,
                skipped: 0
            }
        );
        assert_eq!(t.on_sync(1), SyncEvent::Stale);
        assert_eq!(t.on_sync(0), SyncEvent::Stale);
        assert_eq!(
            t.on_sync(4),
            SyncEvent::Advanced {
                tick: 4,
                skipped: 2
            }
        );
        assert!(t.accepts_sensor(4) && !t.accepts_sensor(3));
        t.on_heartbeat(70_000);
        assert_eq!(
            t.on_sync(70_001u32 as u16),
            SyncEvent::Advanced {
                tick: 70_001,
                skipped: 0
            }
        );
    }
}
