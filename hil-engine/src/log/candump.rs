//! `bus.log` in candump `-l` format: `(SECONDS.MICROS) IFACE ID#DATA`.

use crate::error::HilError;
use protocol::frame::EXTENDED_FLAG;
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A CAN frame as `bus.log` logged it.
#[derive(Debug, Clone, Copy)]
pub struct TapFrame {
    /// The frame's time [ns] (bus.log's time, before its rounding to us).
    pub t_ns: u64,
    /// Index into the interface names.
    pub iface: u8,
    /// The identifier word (`protocol::CanFrame::id_word`: bit 31 marks an
    /// extended identifier).
    pub id: u32,
    /// Payload bytes used.
    pub len: u8,
    /// The payload.
    pub data: [u8; 8],
}

/// Seconds to nanoseconds, as every time in run.mcap is.
pub(crate) fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// The bit rate bus.log's frames are timed at unless told otherwise
/// ([`CandumpWriter::set_bitrate`], `bus.bitrate_bps`) [bit/s].
pub const BITRATE_BPS: u32 = 1_000_000;

/// A frame timed on its bus, not yet written.
#[derive(Debug, Clone, Copy)]
struct Pending {
    /// When its last bit is on the bus [ns].
    t_ns: u64,
    iface: u8,
    /// The identifier word.
    id: u32,
    len: u8,
    data: [u8; 8],
}

impl Pending {
    /// Frame `id` (a word) with `data` (its first 8 bytes), ending at `t_ns` on bus `iface`.
    fn new(t_ns: u64, iface: u8, id: u32, data: &[u8]) -> Self {
        let data = &data[..data.len().min(8)];
        let mut bytes = [0u8; 8];
        bytes[..data.len()].copy_from_slice(data);
        Self {
            t_ns,
            iface,
            id,
            len: data.len() as u8,
            data: bytes,
        }
    }
}

/// The bus tap: times each frame on its interface's bus by its bit timing
/// and writes one line per frame, in the order their last bits crossed
/// the buses. A frame queued at time `t` starts when its bus is free (at
/// `t` or after the frames before it) and takes its exact length
/// (`protocol::budget::frame_bits_of`: stuff bits counted, interframe space
/// included) at the bus's bit rate ([`BITRATE_BPS`] by default); its line carries the time it was
/// received, its end. Frames queued together are sent in arbitration order
/// by the caller ([`CandumpWriter::queue`]).
pub struct CandumpWriter {
    path: PathBuf,
    out: BufWriter<File>,
    /// The line prefix of the last frame: `(SECONDS.MICROS) ` (its first
    /// `time_len` bytes, for the time `prefix_us` [us]), then `IFACE `.
    line: Vec<u8>,
    time_len: usize,
    prefix_us: Option<u64>,
    prefix_iface: Option<u8>,
    frames: u64,
    /// The interface names, by index.
    ifaces: Vec<String>,
    /// Every bus's bit rate [bit/s].
    bitrate_bps: u32,
    /// When each interface's bus is next free [ns].
    free_ns: Vec<u64>,
    /// Each bus's frames not yet written, in the order they end.
    pending: Vec<VecDeque<Pending>>,
    /// Frames queued and not yet written, on every bus.
    queued: usize,
    /// Scratch for the caller's arbitration order (bus, arbitration key,
    /// frame index), kept to spare an allocation per tick.
    pub(crate) arbitration: Vec<(u16, u32, u16)>,
    /// The frames written since the last [`CandumpWriter::take_tap`], for
    /// run.mcap (`None`: not kept).
    tap: Option<Vec<TapFrame>>,
}

impl CandumpWriter {
    /// Creates the log file.
    pub fn create(path: &Path) -> Result<Self, HilError> {
        let file = File::create(path).map_err(|e| HilError::io(path.display().to_string(), e))?;
        Ok(Self {
            path: path.to_path_buf(),
            // Small, so that no real-time tick copies a megabyte at once.
            out: BufWriter::with_capacity(64 << 10, file),
            line: Vec::with_capacity(64),
            time_len: 0,
            prefix_us: None,
            prefix_iface: None,
            frames: 0,
            ifaces: Vec::new(),
            bitrate_bps: BITRATE_BPS,
            free_ns: Vec::new(),
            pending: Vec::new(),
            queued: 0,
            arbitration: Vec::new(),
            tap: None,
        })
    }

    /// The index of `iface`, registered if new; `hint`: where it likely is.
    fn iface_index(&mut self, iface: &str, hint: usize) -> u8 {
        if self.ifaces.get(hint).is_some_and(|i| i == iface) {
            return hint as u8;
        }
        match self.ifaces.iter().position(|i| i == iface) {
            Some(i) => i as u8,
            None => {
                self.ifaces.push(iface.to_string());
                self.free_ns.push(0);
                self.pending.push(VecDeque::new());
                (self.ifaces.len() - 1).min(255) as u8
            }
        }
    }

    /// Times the frames queued from now on at `bitrate_bps` [bit/s] (> 0).
    pub fn set_bitrate(&mut self, bitrate_bps: u32) {
        self.bitrate_bps = bitrate_bps.max(1);
    }

    /// Queues a frame with the identifier word `id`
    /// (`protocol::CanFrame::id_word`), sent at time `t` [s] on `iface` (or
    /// when that bus is next free); written by [`CandumpWriter::release`].
    pub fn queue(&mut self, t: f64, iface: &str, id: u32, data: &[u8]) {
        self.queue_on(t, iface, usize::MAX, id, data);
    }

    /// [`CandumpWriter::queue`], `bus`: the index `iface` likely has here
    /// (its bus's index in the layout, when every bus of it is logged).
    pub(crate) fn queue_on(&mut self, t: f64, iface: &str, bus: usize, id: u32, data: &[u8]) {
        // Classic CAN: `CanFrame::payload` is at most 8 bytes by construction.
        debug_assert!(
            data.len() <= 8,
            "a classic CAN payload: {} bytes",
            data.len()
        );
        let data = &data[..data.len().min(8)];
        let i = self.iface_index(iface, bus);
        let bits = u64::from(match id & EXTENDED_FLAG {
            0 => protocol::budget::frame_bits(id as u16 & 0x7ff, data),
            _ => protocol::budget::frame_bits_extended(id & !EXTENDED_FLAG, data),
        });
        let start = self.free_ns[usize::from(i)].max(nanos(t));
        let end = start + bits * 1_000_000_000 / u64::from(self.bitrate_bps);
        self.free_ns[usize::from(i)] = end;
        self.queued += 1;
        let p = Pending::new(end, i, id, data);
        self.pending[usize::from(i)].push_back(p);
    }

    /// Writes, in time order, every queued frame received by time `t` [s]:
    /// a frame queued later cannot end before it.
    pub fn release(&mut self, t: f64) -> Result<(), HilError> {
        self.write_until(nanos(t))
    }

    fn write_until(&mut self, until_ns: u64) -> Result<(), HilError> {
        // A merge of the buses' queues, each in the order its frames end;
        // frames ending together go bus by bus (not in the order they were
        // queued, which over a real link is the order the legs' frames arrived).
        while self.queued > 0 {
            let next = self
                .pending
                .iter()
                .enumerate()
                .filter_map(|(b, q)| q.front().map(|p| ((p.t_ns, b), b)))
                .min();
            let Some(((t_ns, _), b)) = next else { break };
            if t_ns > until_ns {
                break;
            }
            let p = self.pending[b].pop_front().expect("a front frame");
            self.queued -= 1;
            self.write(&p)?;
        }
        Ok(())
    }

    /// Logs a frame at time `t` [s] on `iface` at once (its time as given).
    pub fn frame(&mut self, t: f64, iface: &str, id: u32, data: &[u8]) -> Result<(), HilError> {
        let i = self.iface_index(iface, usize::MAX);
        let p = Pending::new(nanos(t), i, id, data);
        self.write(&p)
    }

    fn write(&mut self, p: &Pending) -> Result<(), HilError> {
        // `(SECONDS.MICROS) IFACE `: the time shared by frames that end in
        // one microsecond, the interface by frames of one bus.
        let micros = (p.t_ns + 500) / 1000;
        if self.prefix_us != Some(micros) {
            self.prefix_us = Some(micros);
            self.prefix_iface = None;
            self.line.clear();
            self.line.push(b'(');
            self.line
                .extend_from_slice(itoa::Buffer::new().format(micros / 1_000_000).as_bytes());
            self.line.push(b'.');
            push_decimal(&mut self.line, micros % 1_000_000, 6);
            self.line.extend_from_slice(b") ");
            self.time_len = self.line.len();
        }
        if self.prefix_iface != Some(p.iface) {
            self.prefix_iface = Some(p.iface);
            self.line.truncate(self.time_len);
            self.line
                .extend_from_slice(self.ifaces[usize::from(p.iface)].as_bytes());
            self.line.push(b' ');
        }
        // `ID#DATA\n`: 8 + 1 + 16 + 1 bytes at most; candump writes an
        // extended identifier in 8 digits, a standard one in 3.
        let mut tail = [0u8; 26];
        let data = &p.data[..usize::from(p.len)];
        let digits = if p.id & EXTENDED_FLAG != 0 { 8 } else { 3 };
        put_hex(&mut tail[..digits], u64::from(p.id & !EXTENDED_FLAG));
        tail[digits] = b'#';
        for (i, &b) in data.iter().enumerate() {
            let at = digits + 1 + 2 * i;
            put_hex(&mut tail[at..at + 2], u64::from(b));
        }
        if let Some(tap) = &mut self.tap {
            tap.push(TapFrame {
                t_ns: p.t_ns,
                iface: p.iface,
                id: p.id,
                len: p.len,
                data: p.data,
            });
        }
        let end = digits + 1 + 2 * data.len();
        tail[end] = b'\n';
        self.frames += 1;
        let path = &self.path;
        self.out
            .write_all(&self.line)
            .and_then(|()| self.out.write_all(&tail[..=end]))
            .map_err(|e| HilError::io(path.display().to_string(), e))
    }

    /// Keeps every frame from now on for run.mcap ([`CandumpWriter::take_tap`]).
    pub(crate) fn keep_frames(&mut self) {
        self.tap.get_or_insert_with(Vec::new);
    }

    /// Moves the frames written since the last call to the end of `out`.
    pub(crate) fn take_tap(&mut self, out: &mut Vec<TapFrame>) {
        if let Some(tap) = &mut self.tap {
            out.append(tap);
        }
    }

    /// The interface names the kept frames' indices refer to.
    pub(crate) fn tap_ifaces(&self) -> &[String] {
        &self.ifaces
    }

    /// Frames logged so far (written, not queued).
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Writes every queued frame and flushes to disk.
    pub fn flush(&mut self) -> Result<(), HilError> {
        self.write_until(u64::MAX)?;
        let p = self.path.display().to_string();
        self.out.flush().map_err(|e| HilError::io(p, e))
    }
}

/// Fills `out` with the last `out.len()` hex digits of `v`, upper-case,
/// zero-padded (`{v:03X}`, `{v:02X}` without the formatter).
fn put_hex(out: &mut [u8], v: u64) {
    let n = out.len();
    for (k, d) in out.iter_mut().enumerate() {
        *d = b"0123456789ABCDEF"[((v >> (4 * (n - 1 - k))) & 0xf) as usize];
    }
}

/// Appends the last `width` decimal digits of `v`, zero-padded (`{v:06}`).
fn push_decimal(out: &mut Vec<u8>, mut v: u64, width: usize) {
    let mut buf = [b'0'; 20];
    for d in buf[..width].iter_mut().rev() {
        *d = b'0' + (v % 10) as u8;
        v /= 10;
    }
    out.extend_from_slice(&buf[..width]);
}

/// Parses one candump `-l` line into (time, iface, identifier word, data).
#[cfg(test)]
pub fn parse_line(line: &str) -> Option<(f64, String, u32, Vec<u8>)> {
    let rest = line.trim().strip_prefix('(')?;
    let (ts, rest) = rest.split_once(") ")?;
    let (iface, frame) = rest.split_once(' ')?;
    let (id, data) = frame.split_once('#')?;
    if data.len() % 2 != 0 || data.len() > 16 {
        return None;
    }
    let bytes = (0..data.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&data[i..i + 2], 16).ok())
        .collect::<Option<Vec<u8>>>()?;
    Some((
        ts.parse().ok()?,
        iface.to_string(),
        match id.len() {
            3 => u32::from_str_radix(id, 16).ok().filter(|&i| i < 0x800)?,
            8 => {
                u32::from_str_radix(id, 16)
                    .ok()
                    .filter(|&i| i < 0x2000_0000)?
                    | EXTENDED_FLAG
            }
            _ => return None,
        },
        bytes,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_match_the_formatter() {
        let hex = |v, w| {
            let mut s = vec![0u8; w];
            put_hex(&mut s, v);
            String::from_utf8(s).unwrap()
        };
        for v in 0..0x800u64 {
            assert_eq!(hex(v, 3), format!("{v:03X}"));
            assert_eq!(hex(v & 0xff, 2), format!("{:02X}", v & 0xff));
        }
        for v in [0u64, 7, 42, 999, 1000, 123_456, 999_999] {
            let mut s = Vec::new();
            push_decimal(&mut s, v, 6);
            assert_eq!(String::from_utf8(s).unwrap(), format!("{v:06}"));
        }
    }

    #[test]
    fn writes_and_parses_candump_lines() {
        let dir = std::env::temp_dir().join(format!("hil-candump-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bus.log");
        let mut w = CandumpWriter::create(&p).unwrap();
        w.frame(1.0005, "can0", 0x12, &[0xde, 0xad]).unwrap();
        w.flush().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(text, "(1.000500) can0 012#DEAD\n");
        // The cached prefix follows the time and the interface.
        let mut expected = text.clone();
        let lines: [(f64, &str, u32, &[u8]); 5] = [
            (1.0005, "can0", 0x7ff, &[]),
            (1.0005, "vcan1", 0x181, &[1, 2, 3, 4, 5, 6, 7, 8]),
            (2.5, "vcan1", 0x0, &[0xab]),
            (2.5, "can0", 0x100, &[0x0f, 0xf0]),
            (1234.000001, "can0", 0x3ff, &[0]),
        ];
        for (t, iface, id, data) in lines {
            w.frame(t, iface, id, data).unwrap();
            let hex: String = data.iter().map(|b| format!("{b:02X}")).collect();
            expected.push_str(&format!("({t:.6}) {iface} {id:03X}#{hex}\n"));
        }
        w.flush().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), expected);
        assert_eq!(w.frames(), 6);
        let (t, i, id, d) = parse_line(text.lines().next().unwrap()).unwrap();
        assert_eq!(
            (t, i.as_str(), id, d),
            (1.0005, "can0", 0x12, vec![0xde, 0xad])
        );
        assert!(parse_line("(1.0) can0 912#00").is_none());
        // An extended identifier: 8 digits, as candump writes it.
        let mut w = CandumpWriter::create(&p).unwrap();
        w.frame(0.5, "vcan0", 0x18FF_0080 | EXTENDED_FLAG, &[1, 2])
            .unwrap();
        w.frame(0.5, "vcan0", 0x80 | EXTENDED_FLAG, &[]).unwrap();
        w.flush().unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(
            text,
            "(0.500000) vcan0 18FF0080#0102\n(0.500000) vcan0 00000080#\n"
        );
        let (_, _, id, d) = parse_line(text.lines().next().unwrap()).unwrap();
        assert_eq!((id, d), (0x18FF_0080 | EXTENDED_FLAG, vec![1, 2]));
        assert!(parse_line("(1.0) can0 20000000#00").is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
