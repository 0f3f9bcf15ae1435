//! CAN protocol between the plant (node 0) and the leg controllers (node i = leg i).
//!
//! `no_std`, no heap, no `unsafe`. Classic CAN frames ([`CanFrame`], <= 8 data
//! bytes, implementing [`embedded_can::Frame`]) are the unit every transport
//! carries: this protocol's are 2.0A (11-bit identifier); a user's DBC may
//! also use 2.0B (29-bit), which the frame and every transport carry too. Identifier = `base(function) + node` ([`id`]), a
//! plan safe on a bus shared with CANopen (CiA 301) devices: the tick is CiA
//! 301's SYNC, the legs' liveness its heartbeat, everything else sits in
//! identifier ranges CiA 301 reserves (the table, with what a CANopen node
//! takes each frame for, is in [`id`]). Lower identifier = higher priority. All
//! multi-byte fields are little-endian (DBC `@1`). Signed fields reserve their
//! most negative raw value for "not available / out of range" (J1939-style):
//! `emit` refuses an out-of-range value with [`Error::OutOfRange`] naming the
//! field unless asked for [`RangePolicy::Flag`].
//!
//! # Messages
//!
//! Protocol version [`PROTOCOL_VERSION`] = 4. Rates at f_sc = 2 kHz; n = leg node
//! 1..=[`MAX_LEGS`]. Layout as `bits: signal`.
//!
//! | id | message | direction | rate | len | layout | scale | range | unit |
//! |---|---|---|---|---|---|---|---|---|
//! | 0x080 | Sync (CiA 301 SYNC) | plant -> all | 2 kHz | 1 | 0-7 COUNTER u8 = k mod 240 + 1 | 1 | 1..=240 | |
//! | 0x100+n | Status | leg n -> plant | on change, <= 100 Hz | 8 | 0-7 status byte; 8-39 EVENT_TICK u32; 40-47 MISSED, 48-55 REJECTED, 56-63 FAULTS u8 | 1 | saturating | tick, frames |
//! | 0x120+n | Command | leg n -> plant | 2 kHz | 6 | 0-15 TAU1, 16-31 TAU2 i16; 32-39 SEQ8 u8; 40-47 status byte | 0.02 | +-655.34 (-32768 = n/a) | N m |
//! | 0x140+n | Sensor | plant -> leg n | 2 kHz | 8 | 0-14 THETA1, 15-29 THETA2 i15; 30-44 FX, 45-59 FY i15; 60-63 SEQ4 u4 | 1e-4; FORCE_LSB (1, 2, 4 or 8; default 1) | +-1.6383 (-16384 = n/a); +-16383 x FORCE_LSB (-16384 = n/a) | rad; N |
//! | 0x160 | Clock | plant -> all | before a re-configuration | 4 | 0-31 TICK u32 | 1 | | tick |
//! | 0x700+n | Heartbeat (CiA 301) | leg n -> all | 10 Hz; boot-up after a reset | 1 | 0-7 NMT_STATE u8 | | 0x00, 0x04, 0x05, 0x7F | |
//! | 0x780+n | Config | plant -> leg n | before the run | 5 | 0-7 INDEX (mux); 8-39 value u32 / f32 bits | exact | [`params`] table | SI |
//! | 0x7A0+n | ConfigCommit | plant -> leg n | after the Config set | 6 | 0-7 PROTO_VERSION u8; 8-39 HASH u32; 40-47 COUNT u8 | | 4; CRC-32C; 25 (PARAM_COUNT) | |
//! | 0x7C0+n | ConfigAck | leg n -> plant | answer to commit | 6 | 0-7 PROTO_VERSION u8; 8-39 HASH u32; 40-47 RESULT u8 | | 4; [`AckResult`] | |
//!
//! # Ranges
//!
//! Every value the plant produces on the default robot fits its field over
//! the six gaits at duty factors 0.35-0.85 (3 s each) and over the Table II
//! soils from gravel to peat, force feedback on or off, linear and
//! non-linear ground. A finite value beyond a field is sent as the field's
//! end and reported by the plant as saturated (the controller uses the
//! clamped value; the run ends `faulted` with `sensor_out_of_range`, the
//! message naming `controller.force_lsb_n` and the value that would fit
//! the largest force); the "not available" raw value is kept for a value
//! that is not finite. The angles are i15 and the forces i15 (version 3;
//! i16 and i14 before): the angles gave up a bit they never used so that
//! the forces keep their 1 N resolution (the force feedback sees the same
//! numbers) and double their range.
//!
//! | field | resolution | range | largest seen, gaits | largest seen, soils (runs within the field at 1 N) | beyond the range |
//! |---|---|---|---|---|---|
//! | THETA1, THETA2 | 1e-4 rad | +-1.6383 rad | 1.2894 rad (BW, beta 0.65, knee) | 1.2869 rad (loose clay, knee) | saturated |
//! | FX | FORCE_LSB: 1 N (default), 2, 4 or 8 N | +-16,383 counts: +-16,383 N at 1 N, +-32,766 N at 2 N | 4,559 N (WG, beta 0.85) | 14,102 N (sand, force feedback off, linear ground) | saturated |
//! | FY | as FX | as FX | 6,701 N (BEPHC, beta 0.85) | 9,137 N (wood, force feedback on, linear ground) | saturated |
//! | TAU1, TAU2 | 0.02 N m | +-655.34 N m | the actuator limit, 400 N m | same | refused (the controller clamps to its limit first) |
//!
//! Beyond the 1 N force field (default walk, 3 s): concrete in every setting
//! (with force feedback 21-24 kN in y, 1-4 values a run; without it up to
//! 48 kN, 10 values) and wood in every setting but force feedback on
//! linear ground (20 kN in y with force feedback on non-linear ground, 1-2
//! values; up to 31 kN without, 9-10 values): their landing spikes on the
//! implicitly stepped contact. A field wide enough for those at 1 N would
//! need more than the 8-byte frame holds beside the angles and SEQ4.
//!
//! **FORCE_LSB** (Config parameter 24, [`ForceLsb`], the host's
//! `controller.force_lsb_n`) is what those soils need: it sets the newtons
//! per count of FX and FY, so the same 15 bits reach +-32,766 N at 2 N. It
//! is a power of two (1, 2, 4, 8 N; anything else is refused naming the
//! value and the allowed set), so the plant's N / lsb and the leg's
//! counts x lsb are exact in f32 and the same bits on every processor. The
//! default walk with force feedback on concrete (23,972 N) and on wood
//! (20,101 N), implicit contact at 100 kHz, needs 2 N and then completes
//! with nothing saturated; without force feedback concrete needs 4 N
//! (35,287 N at 100 kHz). Its cost: the force loop K_c2 J^T F sees the
//! forces in steps of the lsb. The default walk at 2 N instead of 1 N: peak
//! hip torque +4.0 % (one landing event: 322.36 -> 335.34 N m; its 99.9th
//! percentile +0.55 %), knee +0.55 %, foot tracking RMS +0.21 %, distance
//! +0.02 %; at 4 N the peak hip torque -0.2 % and foot RMS +0.43 %, at 8 N
//! -0.6 % and +2.3 % (docs/PERFORMANCE.md). So the default stays 1 N, and
//! at 1 N every frame is the frame of version 3 (the default walk's
//! `ticks.csv` is unchanged).
//!
//! Status byte: bits 0-1 [`NodeState`], 2-5 [`FaultCode`], 6 SAT1, 7 SAT2 (hip/knee
//! demand clamped, eq. 7). Per-message details: [`wire`]'s modules; the tick rule
//! for stale or reordered frames: [`seq`]; the configuration exchange and the
//! version check: [`config`], [`wire::config`]; the bus-load budget: [`budget`];
//! serial framing: [`serial`]; the DBC: [`dbc`] (committed as
//! `protocol/hexapod.dbc`, checked by a test). Other protocols the plant's
//! actuators speak: the MIT actuator protocol, [`mit`]; CANopen and the
//! CiA 402 drive profile, [`canopen`].
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod budget;
pub mod canopen;
pub mod config;
pub mod dbc;
pub mod error;
pub mod frame;
pub mod id;
pub mod message;
pub mod mit;
pub mod param;
pub mod params;
pub mod seq;
pub mod serial;
pub mod signal;
pub mod wire;

pub use config::{Commit, ConfigAssembler, ConfigError};
pub use error::{Error, Field};
pub use frame::CanFrame;
pub use id::{Function, MAX_LEGS, PLANT};
pub use message::Message;
pub use param::ForceLsb;
pub use params::{LegParams, Param, PARAM_COUNT};
pub use seq::{seq4_matches, seq8_matches, TickTracker};
pub use signal::RangePolicy;
pub use wire::clock::ClockRepr;
pub use wire::command::CommandRepr;
pub use wire::config::{AckRepr, AckResult, CommitRepr, ConfigRepr, PROTOCOL_VERSION};
pub use wire::heartbeat::{HeartbeatRepr, NmtState};
pub use wire::sensor::SensorRepr;
pub use wire::state::{FaultCode, NodeState, StatusByte};
pub use wire::status::StatusRepr;
pub use wire::sync::SyncRepr;
