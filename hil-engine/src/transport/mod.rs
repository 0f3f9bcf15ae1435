//! Transports: how frames get between the plant side and the controller
//! side. Every transport carries the same classic CAN frames, so a lockstep
//! run is identical over all of them.
//!
//! A [`Port`] does only what every link does: send a tick's frames, receive
//! what arrived, and say what it is. What one kind of link has beyond that
//! lives on its own type: the in-process controllers' power switch
//! ([`inproc::InprocHandle`]), the emulator's figures
//! ([`qemu::FirmwareHandle`]), the fault log of the injector
//! (`faults::FaultInjector`), which is itself a `Port` over another, as is
//! the DBC gateway ([`gateway::Gateway`], the firmware behind a DBC bus).
//! [`open`] is the one place that makes a link from a [`TransportKind`].

pub mod can;
pub mod firmware;
pub mod gateway;
pub mod inproc;
pub mod layout;
pub mod mit_master;
pub mod open;
/// Unix hosts only: the emulator's UART is a unix socket.
#[cfg(unix)]
pub mod qemu;
pub mod serial;
pub mod spawn;

pub use open::{open, Link, OpenRequest, Side};

use protocol::CanFrame;
use std::time::Instant;

/// Why a transport stopped working.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkError {
    /// The other side went away (PTY closed, interface down, process dead).
    Closed(String),
    /// An operating-system error on the link.
    Io(String),
    /// This host or machine cannot make this link (no SocketCAN, no PTYs,
    /// no emulator): a missing facility, known before anything runs.
    Unavailable(String),
}

impl std::fmt::Display for LinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinkError::Closed(m) => write!(f, "link closed: {m}"),
            LinkError::Io(m) => write!(f, "link error: {m}"),
            LinkError::Unavailable(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for LinkError {}

/// Counters every transport keeps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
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

/// What a port is, as the loop and the logs need it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PortInfo<'a> {
    /// The interface name written in bus.log (`can0`, `vcan0`, `serial0`).
    pub iface: &'a str,
    /// Counters so far.
    pub stats: LinkStats,
    /// No frame can still arrive for what was sent (the in-process link
    /// answers within `send`): a missing reply is known to be missing
    /// without waiting for a deadline.
    pub quiescent: bool,
    /// Command frames received and withheld by fault injection so far
    /// (lost, corrupted, silenced or delayed to a later tick): lockstep
    /// stops waiting for a command it knows will not come this tick.
    pub withheld_commands: u64,
}

/// One end of a link between the plant and the controllers.
pub trait Port {
    /// Sends the frames that belong to tick `tick` (one batch on serial links).
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError>;
    /// Waits until at least one frame arrived or `deadline` passed, and
    /// appends what arrived to `out`.
    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError>;
    /// The interface, the counters, whether replies come within `send`.
    fn info(&self) -> PortInfo<'_>;
}

impl<P: Port + ?Sized> Port for Box<P> {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        (**self).send(tick, frames)
    }
    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        (**self).recv(deadline, out)
    }
    fn info(&self) -> PortInfo<'_> {
        (**self).info()
    }
}

impl TransportKind {
    /// The bus layout of a run of `n_legs` legs with `traffic` over this
    /// link whose port names its interface `iface`: the layout of
    /// `can:IF1,IF2,...`, or the profile's default ([`layout::BusPlan::default_for`]:
    /// the hil profile's one bus per leg, as `hil budget` shows it).
    pub fn plan(&self, iface: &str, n_legs: u8, traffic: layout::Traffic) -> layout::BusPlan {
        match self {
            Self::Can(ifaces) => layout::BusPlan::new(ifaces, n_legs)
                .unwrap_or_else(|_| layout::BusPlan::single(iface, n_legs))
                .carrying(traffic),
            _ => layout::BusPlan::default_for(traffic, n_legs),
        }
    }
}

/// Which link carries the frames.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TransportKind {
    /// Plant and controllers in one process, frames through a queue.
    Inproc,
    /// A pseudo-terminal pair created by `hil`, serial framing.
    Pty,
    /// A serial device at the path, serial framing.
    Serial(String),
    /// SocketCAN interfaces (vcan0, can0), one bus each; the legs are
    /// spread over them ([`layout::BusPlan`]).
    Can(Vec<String>),
    /// The firmware image on an emulated Cortex-M4F (qemu-system-arm), serial framing over its UART.
    Qemu,
}

impl TransportKind {
    /// Parses `inproc | pty | qemu | serial:PATH | can:IFACE[,IFACE...]`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "inproc" => Ok(Self::Inproc),
            "pty" => Ok(Self::Pty),
            "qemu" => Ok(Self::Qemu),
            _ => {
                if let Some(p) = s.strip_prefix("serial:").filter(|p| !p.is_empty()) {
                    Ok(Self::Serial(p.to_string()))
                } else if let Some(i) = s.strip_prefix("can:").filter(|i| !i.is_empty()) {
                    let ifaces: Vec<String> = i.split(',').map(|n| n.trim().to_string()).collect();
                    if let Some(k) = ifaces.iter().position(String::is_empty) {
                        return Err(format!("transport {s:?}: interface {} is empty", k + 1));
                    }
                    if let Some(d) = ifaces
                        .iter()
                        .enumerate()
                        .find(|(k, n)| ifaces[..*k].contains(n))
                    {
                        return Err(format!(
                            "transport {s:?}: interface {} is listed twice",
                            d.1
                        ));
                    }
                    Ok(Self::Can(ifaces))
                } else {
                    Err(format!(
                        "transport {s:?}: allowed inproc, pty, qemu, serial:PATH, can:IFACE[,IFACE...]"
                    ))
                }
            }
        }
    }

    /// The name written in logs (`inproc`, `pty`, `serial:/dev/..`, `can:vcan0,vcan1`).
    pub fn name(&self) -> String {
        match self {
            Self::Inproc => "inproc".into(),
            Self::Pty => "pty".into(),
            Self::Serial(p) => format!("serial:{p}"),
            Self::Can(i) => format!("can:{}", i.join(",")),
            Self::Qemu => "qemu".into(),
        }
    }
}
