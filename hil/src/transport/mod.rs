//! Transports: how frames get between the plant side and the controller
//! side. Every transport carries the same classic CAN frames, so a lockstep
//! run is identical over all of them.

pub mod can;
pub mod firmware;
pub mod inproc;
/// Unix hosts only: the emulator's UART is a unix socket.
#[cfg(unix)]
pub mod qemu;
pub mod serial;
pub mod spawn;

use protocol::CanFrame;
use std::time::Instant;

/// Why a transport stopped working.
#[derive(Debug)]
pub enum LinkError {
    /// The other side went away (PTY closed, interface down, process dead).
    Closed(String),
    /// An operating-system error on the link.
    Io(String),
}

impl std::fmt::Display for LinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinkError::Closed(m) => write!(f, "link closed: {m}"),
            LinkError::Io(m) => write!(f, "link error: {m}"),
        }
    }
}

/// Counters every transport keeps.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinkStats {
    /// Frames sent by this side.
    pub frames_out: u64,
    /// Frames received by this side.
    pub frames_in: u64,
    /// Bytes on the wire sent (serial: encoded bytes; CAN: data bytes).
    pub bytes_out: u64,
    /// Bytes on the wire received.
    pub bytes_in: u64,
    /// Receive-side decode failures (serial: garbage, truncated, bad CRC).
    pub decode_errors: u64,
}

/// One end of a link between the plant and the controllers.
pub trait Port {
    /// Sends the frames that belong to tick `tick` (one batch on serial links).
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError>;
    /// Waits until at least one frame arrived or `deadline` passed, and
    /// appends what arrived to `out`.
    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError>;
    /// The interface name written in bus.log (`can0`, `vcan0`, `pty0`, ...).
    fn iface(&self) -> &str;
    /// Counters so far.
    fn stats(&self) -> LinkStats;
    /// After the walk: the figures of the firmware on the other end, for
    /// transports that run one (qemu); ends that firmware's run.
    fn firmware(&mut self) -> Option<Result<firmware::FirmwareFigures, String>> {
        None
    }
    /// Power-cycles the controller of `leg` (fault injection); only
    /// transports that hold the controllers can.
    fn reset_node(&mut self, leg: u8) -> Result<(), LinkError> {
        Err(LinkError::Io(format!(
            "resetting leg {leg}'s controller needs --transport inproc (this transport cannot reach the controller)"
        )))
    }
    /// True when no frame can still arrive for what was sent (the
    /// in-process link answers within `send`), so a missing reply is known
    /// to be missing without waiting for a timeout.
    fn quiescent(&self) -> bool {
        false
    }
    /// The faults injected on this link so far (fault-injection wrapper only).
    fn injected_faults(&self) -> Vec<crate::faults::Injected> {
        Vec::new()
    }
}
