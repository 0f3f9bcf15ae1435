//! The portable leg-controller firmware: everything short of the pins.
//!
//! One [`engine::Engine`] serves one or more leg nodes
//! ([`controller::node::Node`]) over a link:
//!
//! | link | module | unit | used by |
//! |---|---|---|---|
//! | serial batches (UART, COBS + CRC-32C, `protocol::serial`) | [`serial`] | one batch per tick in, one batch out | the QEMU `mps2-an386` board |
//! | CAN frames over the `embedded-can` traits | [`can`] | one frame in, replies out as they come | the STM32G474 (FDCAN) and STM32F405 (bxCAN) boards, the in-memory bus |
//!
//! The CAN controller's hardware acceptance filters come from
//! `protocol::id::acceptance` ([`filter`]); the tick is driven by the tick
//! frame (lockstep) or by a 2 kHz timer the tick frame aligns
//! (free-running, [`tick`]). The cost of every tick is counted on a
//! [`meter::Meter`] and summed up in a [`report::Report`]. Log statements
//! ([`log`]) go through defmt when the `defmt` feature is on.
//!
//! `no_std`, no heap, no `unsafe`: boards hold the statics and the
//! interrupt handlers; this crate holds the logic, and its tests run it on
//! the host (feature `std` adds the in-memory bus, [`membus`]).
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod can;
pub mod engine;
pub mod filter;
pub mod log;
#[cfg(feature = "std")]
pub mod membus;
pub mod meter;
pub mod profile;
pub mod report;
pub mod serial;
pub mod tick;

/// The tick of the host's report request over a serial link: an empty batch
/// with this tick (the plant never sends an empty batch otherwise).
pub const REPORT_REQUEST_TICK: u32 = u32::MAX;
