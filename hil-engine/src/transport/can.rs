//! SocketCAN transport (Linux): any CAN interfaces, real (can0) or virtual
//! (vcan0), one or several (a bus layout, [`super::layout`]). Frames go on
//! the bus one by one, exactly as the protocol defines.
//! On other hosts [`CanLink::open`] refuses with the reason.

pub use sys::CanLink;

#[cfg(target_os = "linux")]
mod sys {
    use super::super::layout::BusPlan;
    use super::super::{LinkError, LinkStats, Port, PortInfo};
    use embedded_can::Frame as _;
    use protocol::CanFrame;
    use socketcan::{CanSocket, Socket};
    use std::io::ErrorKind;
    use std::os::fd::AsRawFd;
    use std::time::{Duration, Instant};

    /// Raw CAN sockets, one per interface of a bus layout ([`BusPlan`]):
    /// each frame goes on its leg's bus, the plant's broadcasts on every bus.
    pub struct CanLink {
        socks: Vec<CanSocket>,
        plan: BusPlan,
        /// The interfaces, comma-separated (messages, `PortInfo::iface`).
        label: String,
        stats: LinkStats,
    }

    impl CanLink {
        /// Opens a raw socket on every interface of `plan`; a missing
        /// interface is a clear error.
        pub fn open(plan: &BusPlan) -> Result<Self, LinkError> {
            let socks = plan
                .ifaces
                .iter()
                .map(|iface| {
                    CanSocket::open(iface).map_err(|e| {
                        LinkError::Io(format!(
                            "opening CAN interface {iface}: {e} (is it up? on a workstation: `modprobe vcan; ip link add dev {iface} type vcan; ip link set up {iface}`; run `hil doctor` to see what this kernel supports)"
                        ))
                    })
                })
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Self {
                socks,
                plan: plan.clone(),
                label: plan.ifaces.join(","),
                stats: LinkStats::default(),
            })
        }

        /// Moves every frame already queued on any socket into `out`.
        fn drain(&mut self, out: &mut Vec<CanFrame>) -> Result<bool, LinkError> {
            let mut got = false;
            for (sock, iface) in self.socks.iter().zip(&self.plan.ifaces) {
                loop {
                    match sock.read_frame_timeout(Duration::ZERO) {
                        Ok(f) => {
                            got = true;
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
                            if e.kind() == ErrorKind::TimedOut
                                || e.kind() == ErrorKind::WouldBlock =>
                        {
                            break
                        }
                        Err(e) if e.kind() == ErrorKind::Interrupted => {}
                        Err(e) => return Err(LinkError::Closed(format!("{iface}: read: {e}"))),
                    }
                }
            }
            Ok(got)
        }

        /// Waits until a frame is readable on any socket, at most `wait`.
        fn wait(&self, wait: Duration) -> Result<(), LinkError> {
            let mut fds: Vec<libc::pollfd> = self
                .socks
                .iter()
                .map(|s| libc::pollfd {
                    fd: s.as_raw_fd(),
                    events: libc::POLLIN,
                    revents: 0,
                })
                .collect();
            let ms = wait.as_micros().div_ceil(1000).min(i32::MAX as u128) as libc::c_int;
            // SAFETY: `fds` is a live, initialised array of `fds.len()`
            // pollfd structs for the duration of the call, and every fd is
            // an open socket owned by `self.socks`, which outlives the call;
            // poll only writes `revents` within that array.
            let rc = unsafe { libc::poll(fds.as_mut_ptr(), fds.len() as libc::nfds_t, ms) };
            if rc < 0 {
                let e = std::io::Error::last_os_error();
                if e.kind() != ErrorKind::Interrupted {
                    return Err(LinkError::Closed(format!("{}: poll: {e}", self.label)));
                }
            }
            Ok(())
        }
    }

    impl Port for CanLink {
        fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
            for f in frames {
                // Standard or extended, as the frame is (its invariants
                // keep the identifier within its 11 or 29 bits).
                let frame = socketcan::CanFrame::new(f.id(), f.payload()).ok_or_else(|| {
                    LinkError::Io(format!("frame {:#x} refused by socketcan", f.id_word()))
                })?;
                for b in self.plan.buses_of(f) {
                    self.socks[b].write_frame_insist(&frame).map_err(|e| {
                        LinkError::Closed(format!("{}: write: {e}", self.plan.ifaces[b]))
                    })?;
                    self.stats.frames_out += 1;
                    self.stats.bytes_out += u64::from(f.len());
                }
            }
            Ok(())
        }

        fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
            if self.drain(out)? {
                return Ok(());
            }
            let left = deadline.saturating_duration_since(Instant::now());
            self.wait(left.max(Duration::from_micros(50)))?;
            self.drain(out).map(|_| ())
        }

        fn info(&self) -> PortInfo<'_> {
            PortInfo {
                iface: &self.label,
                stats: self.stats,
                quiescent: false,
                withheld_commands: 0,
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
        pub fn open(plan: &super::super::layout::BusPlan) -> Result<Self, LinkError> {
            Err(LinkError::Unavailable(format!(
                "can:{} needs Linux SocketCAN (this host is {}); use --transport pty, serial:PATH or qemu",
                plan.ifaces.join(","),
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
