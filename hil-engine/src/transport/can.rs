//! SocketCAN transport (Linux): any CAN interface, real (can0) or virtual
//! (vcan0). Frames go on the bus one by one, exactly as the protocol defines.
//! On other hosts [`CanLink::open`] refuses with the reason.

pub use sys::CanLink;

#[cfg(target_os = "linux")]
mod sys {
    use super::super::{LinkError, LinkStats, Port, PortInfo};
    use embedded_can::Frame as _;
    use protocol::CanFrame;
    use socketcan::{CanSocket, Socket};
    use std::io::ErrorKind;
    use std::time::{Duration, Instant};

    /// A raw CAN socket bound to one interface.
    pub struct CanLink {
        sock: CanSocket,
        iface: String,
        stats: LinkStats,
    }

    impl CanLink {
        /// Opens a raw socket on `iface`; a missing interface is a clear error.
        pub fn open(iface: &str) -> Result<Self, LinkError> {
            let sock = CanSocket::open(iface).map_err(|e| {
                LinkError::Io(format!(
                    "opening CAN interface {iface}: {e} (is it up? on a workstation: `modprobe vcan; ip link add dev {iface} type vcan; ip link set up {iface}`; run `hil doctor` to see what this kernel supports)"
                ))
            })?;
            Ok(Self {
                sock,
                iface: iface.to_string(),
                stats: LinkStats::default(),
            })
        }
    }

    impl Port for CanLink {
        fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
            for f in frames {
                let id = socketcan::StandardId::new(f.raw_id())
                    .ok_or_else(|| LinkError::Io(format!("id {:#x} is not 11-bit", f.raw_id())))?;
                let frame = socketcan::CanFrame::new(id, f.payload())
                    .ok_or_else(|| LinkError::Io("frame longer than 8 bytes".into()))?;
                self.sock
                    .write_frame_insist(&frame)
                    .map_err(|e| LinkError::Closed(format!("{}: write: {e}", self.iface)))?;
                self.stats.frames_out += 1;
                self.stats.bytes_out += u64::from(f.len());
            }
            Ok(())
        }

        fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
            let mut first = true;
            loop {
                let left = deadline.saturating_duration_since(Instant::now());
                // After the first frame, drain what is already queued without waiting.
                let wait = if first {
                    left.max(Duration::from_micros(50))
                } else {
                    Duration::ZERO
                };
                match self.sock.read_frame_timeout(wait) {
                    Ok(f) => {
                        first = false;
                        match CanFrame::from_frame(&f) {
                            Ok(c) => {
                                self.stats.frames_in += 1;
                                self.stats.bytes_in += u64::from(c.len());
                                out.push(c);
                            }
                            Err(_) => self.stats.decode_errors += 1,
                        }
                    }
                    Err(e)
                        if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock =>
                    {
                        return Ok(())
                    }
                    Err(e) if e.kind() == ErrorKind::Interrupted => {}
                    Err(e) => return Err(LinkError::Closed(format!("{}: read: {e}", self.iface))),
                }
            }
        }

        fn info(&self) -> PortInfo<'_> {
            PortInfo {
                iface: &self.iface,
                stats: self.stats,
                quiescent: false,
            }
        }
    }
}

#[cfg(not(target_os = "linux"))]
mod sys {
    use super::super::{LinkError, Port, PortInfo};
    use protocol::CanFrame;
    use std::time::Instant;

    /// SocketCAN exists on Linux only; here every open is refused.
    pub struct CanLink {
        never: std::convert::Infallible,
    }

    impl CanLink {
        /// Refuses: SocketCAN is Linux's.
        pub fn open(iface: &str) -> Result<Self, LinkError> {
            Err(LinkError::Unavailable(format!(
                "can:{iface} needs Linux SocketCAN (this host is {}); use --transport pty, serial:PATH or qemu",
                std::env::consts::OS
            )))
        }
    }

    impl Port for CanLink {
        fn send(&mut self, _tick: u32, _frames: &[CanFrame]) -> Result<(), LinkError> {
            match self.never {}
        }
        fn recv(&mut self, _deadline: Instant, _out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
            match self.never {}
        }
        fn info(&self) -> PortInfo<'_> {
            match self.never {}
        }
    }
}
