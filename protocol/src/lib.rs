//! CAN protocol between the plant (node 0) and the leg controllers (node i = leg i).
//!
//! `no_std`, no heap, no `unsafe`. Classic CAN 2.0A frames ([`CanFrame`], 11-bit
//! identifier, <= 8 data bytes, implementing [`embedded_can::Frame`]) are the unit
//! every transport carries. Identifier = `function << 7 | node` ([`id`]); lower
//! identifier = higher priority. All multi-byte fields are little-endian (DBC `@1`).
//! Signed fields reserve their most negative raw value for "not available / out
//! of range" (J1939-style): `emit` refuses an out-of-range value with
//! [`Error::OutOfRange`] naming the field unless asked for [`RangePolicy::Flag`].
//!
//! # Messages
//!
//! Rates at f_sc = 2 kHz; n = leg node 1..=[`MAX_LEGS`]. Layout as `bits: signal`.
//!
//! | id | message | direction | rate | len | layout | scale | range | unit |
//! |---|---|---|---|---|---|---|---|---|
//! | 0x000 | Sync | plant -> all | 2 kHz | 2 | 0-15 TICK_LOW u16 | 1 | 0..=65535 | tick |
//! | 0x080+n | Status | leg n -> plant | on change, <= 100 Hz | 8 | 0-7 status byte; 8-39 EVENT_TICK u32; 40-47 MISSED, 48-55 REJECTED, 56-63 FAULTS u8 | 1 | saturating | tick, frames |
//! | 0x100+n | Command | leg n -> plant | 2 kHz | 6 | 0-15 TAU1, 16-31 TAU2 i16; 32-39 SEQ8 u8; 40-47 status byte | 0.02 | +-655.34 (-32768 = n/a) | N m |
//! | 0x180+n | Sensor | plant -> leg n | 2 kHz | 8 | 0-15 THETA1, 16-31 THETA2 i16; 32-45 FX, 46-59 FY i14; 60-63 SEQ4 u4 | 1e-4; 0.5 | +-3.2767 (-32768 = n/a); +-4095.5 (-8192 = n/a) | rad; N |
//! | 0x200+n | Config | plant -> leg n | before the run | 5 | 0-7 INDEX (mux); 8-39 value u32 / f32 bits | exact | [`params`] table | SI |
//! | 0x280+n | ConfigCommit | plant -> leg n | after the Config set | 5 | 0-31 HASH u32; 32-39 COUNT u8 | | CRC-32C; 23 | |
//! | 0x300+n | ConfigAck | leg n -> plant | answer to commit | 5 | 0-31 HASH u32; 32-39 RESULT u8 | | [`AckResult`] | |
//! | 0x380+n, 0x380 | Heartbeat | every node | 10 Hz | 6 | 0-7 STATE u8; 8-15 PROTO_VERSION u8; 16-47 TICK u32 | 1 | | tick |
//!
//! Status byte: bits 0-1 [`NodeState`], 2-5 [`FaultCode`], 6 SAT1, 7 SAT2 (hip/knee
//! demand clamped, eq. 7). Per-message details: [`wire`]'s modules; the tick rule
//! for stale or reordered frames: [`seq`]; the configuration exchange: [`config`];
//! the bus-load budget: [`budget`]; serial framing: [`serial`]; the DBC: [`dbc`]
//! (committed as `protocol/hexapod.dbc`, checked by a test).
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod budget;
pub mod config;
pub mod dbc;
pub mod error;
pub mod frame;
pub mod id;
pub mod message;
pub mod param;
pub mod params;
pub mod seq;
pub mod serial;
pub mod signal;
pub mod wire;

mod cobs;

pub use config::{Commit, ConfigAssembler, ConfigError};
pub use error::{Error, Field};
pub use frame::CanFrame;
pub use id::{Function, MAX_LEGS, PLANT};
pub use message::Message;
pub use params::{LegParams, Param, PARAM_COUNT};
pub use seq::{seq4_matches, seq8_matches, TickTracker};
pub use signal::RangePolicy;
pub use wire::command::CommandRepr;
pub use wire::config::{AckRepr, AckResult, CommitRepr, ConfigRepr};
pub use wire::heartbeat::HeartbeatRepr;
pub use wire::sensor::SensorRepr;
pub use wire::state::{FaultCode, NodeState, StatusByte};
pub use wire::status::StatusRepr;
pub use wire::sync::SyncRepr;
