//! Serial transport (a UART, a USB CDC device, or a pseudo-terminal): the
//! CAN frames of one tick travel as one packet of the protocol's serial
//! framing (postcard + CRC-32C + COBS, `protocol::serial`).

use super::{LinkError, LinkStats, Port, PortInfo};
use protocol::serial::{encode, Batch, Decoder, MAX_FRAMES, MAX_WIRE};
use protocol::CanFrame;
use serialport::SerialPort;
use std::io::{ErrorKind, Read, Write};
use std::time::{Duration, Instant};

/// A byte stream the serial framing can run over: a serial port, or a
/// socket (the qemu transport's UART is a unix socket).
pub trait ByteStream: Read + Write + Send {
    /// How long one `read` may block before it fails with `TimedOut`/`WouldBlock`.
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()>;
    /// Prepares for a write (a stream whose one timeout also bounds writes
    /// restores a write timeout here).
    fn before_write(&mut self) {}
}

/// How long a write may wait for room in the device's queue.
const WRITE_TIMEOUT: Duration = Duration::from_millis(50);

impl ByteStream for Box<dyn SerialPort> {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.set_timeout(timeout).map_err(std::io::Error::other)
    }
    /// serialport's one timeout bounds reads, writes and flushes: a busy-poll
    /// read leaves it at zero, which would fail any write that has to wait.
    fn before_write(&mut self) {
        let _ = self.set_timeout(WRITE_TIMEOUT);
    }
}

#[cfg(unix)]
impl ByteStream for std::os::unix::net::UnixStream {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        // A unix socket refuses a zero timeout (and rounds a tiny one up to
        // a clock tick): zero means non-blocking instead.
        if timeout.is_zero() {
            return self.set_nonblocking(true);
        }
        self.set_nonblocking(false)?;
        std::os::unix::net::UnixStream::set_read_timeout(self, Some(timeout))
    }
}

/// One end of a serial link.
pub struct SerialLink {
    port: Box<dyn ByteStream>,
    name: String,
    decoder: Decoder,
    wire: Vec<u8>,
    rx: Vec<u8>,
    stats: LinkStats,
    /// The tick of the last batch received (the controller side answers with it).
    pub last_tick: u32,
    /// The other end of a PTY pair, held open until this link is dropped so
    /// the master never reads a hang-up before the peer has opened the slave.
    _peer: Option<Box<dyn SerialPort>>,
    /// Poll without blocking (`run.wait = "spin"`): no wake-up latency.
    busy_poll: bool,
}

impl SerialLink {
    /// Wraps an open port; `name` is used in errors (`/dev/pts/3`).
    pub fn new(port: Box<dyn SerialPort>, name: &str) -> Self {
        Self::over(Box::new(port), name)
    }

    /// Runs the framing over any byte stream; `name` is used in errors.
    pub fn over(port: Box<dyn ByteStream>, name: &str) -> Self {
        Self {
            port,
            name: name.to_string(),
            decoder: Decoder::new(),
            wire: vec![0; MAX_WIRE],
            rx: vec![0; 4096],
            stats: LinkStats::default(),
            last_tick: 0,
            _peer: None,
            busy_poll: false,
        }
    }

    /// Makes `recv` poll without blocking until its deadline (a core spins,
    /// but a reply is seen within microseconds instead of after a wake-up).
    pub fn set_busy_poll(&mut self, on: bool) {
        self.busy_poll = on;
    }

    /// Opens a serial device by path (baud rate ignored on a PTY).
    pub fn open(path: &str, baud: u32) -> Result<Self, LinkError> {
        let port = serialport::new(path, baud)
            .timeout(Duration::from_millis(10))
            .open()
            .map_err(|e| LinkError::Io(format!("opening serial port {path}: {e}")))?;
        Ok(Self::new(port, path))
    }

    /// Decoder counters (garbage, truncated, bad CRC, malformed, ok).
    pub fn decoder_stats(&self) -> protocol::serial::DecoderStats {
        self.decoder.stats()
    }
}

impl Port for SerialLink {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        self.port.before_write();
        for chunk in frames.chunks(MAX_FRAMES) {
            let mut batch = Batch {
                tick,
                frames: heapless::Vec::new(),
            };
            for f in chunk {
                // chunks() bounds the count by MAX_FRAMES, so push cannot fail.
                let _ = batch.frames.push(*f);
            }
            let n = encode(&batch, &mut self.wire)
                .map_err(|e| LinkError::Io(format!("{}: encoding a batch: {e:?}", self.name)))?;
            self.port
                .write_all(&self.wire[..n])
                .map_err(|e| match e.kind() {
                    ErrorKind::BrokenPipe | ErrorKind::UnexpectedEof => {
                        LinkError::Closed(format!("{}: {e}", self.name))
                    }
                    _ => LinkError::Io(format!("{}: write: {e}", self.name)),
                })?;
            self.stats.frames_out += chunk.len() as u64;
            self.stats.bytes_out += n as u64;
        }
        self.port
            .flush()
            .map_err(|e| LinkError::Io(format!("{}: flush: {e}", self.name)))
    }

    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        let before = out.len();
        loop {
            let now = Instant::now();
            let left = deadline.saturating_duration_since(now);
            let timeout = match self.busy_poll {
                // A zero timeout is a non-blocking poll (ppoll on a TTY).
                true => Duration::ZERO,
                // Never past the deadline (ppoll has nanosecond timeouts; at
                // the deadline this is a last non-blocking poll), never more
                // than 50 ms.
                false => left.min(Duration::from_millis(50)),
            };
            let _ = self.port.set_read_timeout(timeout);
            match self.port.read(&mut self.rx) {
                Ok(0) => {
                    return Err(LinkError::Closed(format!("{}: end of file", self.name)));
                }
                Ok(n) => {
                    self.stats.bytes_in += n as u64;
                    let (dec, rx) = (&mut self.decoder, &self.rx[..n]);
                    let mut last_tick = self.last_tick;
                    let mut errors = 0;
                    dec.push_slice(rx, |r| match r {
                        Ok(b) => {
                            last_tick = b.tick;
                            out.extend(b.frames.iter().copied());
                        }
                        Err(_) => errors += 1,
                    });
                    self.last_tick = last_tick;
                    self.stats.decode_errors += errors;
                }
                Err(e) if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock => {
                    if self.busy_poll {
                        // The PTY's bytes are moved by a kernel worker thread:
                        // a spinning reader lets it run (at normal priority;
                        // the config refuses spinning with SCHED_FIFO).
                        std::thread::yield_now();
                    }
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => {
                    return Err(LinkError::Closed(format!("{}: read: {e}", self.name)));
                }
            }
            if out.len() > before || Instant::now() >= deadline {
                self.stats.frames_in += (out.len() - before) as u64;
                return Ok(());
            }
        }
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "serial0",
            stats: self.stats,
            quiescent: false,
        }
    }
}

/// A pseudo-terminal pair: the master end for this process and the path of
/// the slave end for the other side (unix hosts only).
#[cfg(not(unix))]
pub fn pty_pair() -> Result<(SerialLink, String), LinkError> {
    Err(LinkError::Unavailable(format!(
        "--transport pty needs a unix host (pseudo-terminals); this host is {}: use serial:PATH with a null-modem pair",
        std::env::consts::OS
    )))
}

/// A pseudo-terminal pair: the master end for this process and the path of
/// the slave end for the other side.
#[cfg(unix)]
pub fn pty_pair() -> Result<(SerialLink, String), LinkError> {
    let (master, slave) = serialport::TTYPort::pair()
        .map_err(|e| LinkError::Io(format!("creating a pseudo-terminal pair: {e}")))?;
    let path = slave
        .name()
        .ok_or_else(|| LinkError::Io("the pseudo-terminal has no device name".into()))?;
    let mut link = SerialLink::new(Box::new(master), "pty");
    link._peer = Some(Box::new(slave));
    Ok((link, path))
}
