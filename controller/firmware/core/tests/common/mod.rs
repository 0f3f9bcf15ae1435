//! Frames the plant sends, for the tests.
#![allow(dead_code)]

use controller::node::leg_params;
use controller::LegConfig;
use protocol::{CanFrame, Message, SensorRepr, SyncRepr, PLANT};

/// The configuration frames of leg `leg` (paper defaults, force feedback on).
pub fn config_frames(leg: u8) -> Vec<CanFrame> {
    let mut cfg = LegConfig::paper_default(leg, 6);
    cfg.force_feedback = true;
    leg_params(&cfg).to_frames(leg).unwrap().collect()
}

/// The tick frame of tick `k`.
pub fn sync(k: u32) -> CanFrame {
    Message::Sync(SyncRepr::for_tick(k)).emit(PLANT).unwrap()
}

/// A sensor frame for `leg` at tick `k` (a pose near stance that moves).
pub fn sensor(leg: u8, k: u32) -> CanFrame {
    let s = k as f32 * 0.37 + f32::from(leg);
    Message::Sensor(SensorRepr {
        theta: [Some(0.15 + 0.05 * s.sin()), Some(-0.6 + 0.04 * s.cos())],
        // Counts at the default 1 N per count (newtons).
        force_counts: [
            Some(5.0 * s.cos()),
            Some(if k % 16 < 8 { 180.0 } else { 0.0 }),
        ],
        seq: protocol::seq::seq4(k),
    })
    .emit(leg)
    .unwrap()
}
