//! `bus.log` in candump `-l` format: `(SECONDS.MICROS) IFACE ID#DATA`.

use crate::error::HilError;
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
    /// The 11-bit identifier.
    pub id: u16,
    /// Payload bytes used.
    pub len: u8,
    /// The payload.
    pub data: [u8; 8],
}

/// Seconds to nanoseconds, as every time in run.mcap is.
pub(crate) fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// Writes one line per frame, in the order they crossed the bus.
pub struct CandumpWriter {
    path: PathBuf,
    out: BufWriter<File>,
    /// The line prefix of the last frame's time and interface.
    line: Vec<u8>,
    prefix_t: Option<u64>,
    prefix_iface: String,
    frames: u64,
    /// The frames since the last [`CandumpWriter::take_tap`], for run.mcap
    /// (`None`: not kept).
    tap: Option<Vec<TapFrame>>,
    /// The interfaces the kept frames name.
    tap_ifaces: Vec<String>,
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
            prefix_t: None,
            prefix_iface: String::new(),
            frames: 0,
            tap: None,
            tap_ifaces: Vec::new(),
        })
    }

    /// Logs a frame with an 11-bit id at time `t` [s] on interface `iface`.
    pub fn frame(&mut self, t: f64, iface: &str, id: u16, data: &[u8]) -> Result<(), HilError> {
        debug_assert!(id <= 0x7ff, "an 11-bit id: {id:#x}");
        // `(SECONDS.MICROS) IFACE `: the same for every frame of a tick.
        if self.prefix_t != Some(t.to_bits()) || self.prefix_iface != iface {
            self.prefix_t = Some(t.to_bits());
            self.prefix_iface.clear();
            self.prefix_iface.push_str(iface);
            self.line.clear();
            let micros = (t * 1e6).round() as u64;
            self.line.push(b'(');
            self.line
                .extend_from_slice(itoa::Buffer::new().format(micros / 1_000_000).as_bytes());
            self.line.push(b'.');
            push_decimal(&mut self.line, micros % 1_000_000, 6);
            self.line.extend_from_slice(b") ");
            self.line.extend_from_slice(iface.as_bytes());
            self.line.push(b' ');
        }
        // `ID#DATA\n`: 3 + 1 + 16 + 1 bytes at most.
        let mut tail = [0u8; 21];
        // Classic CAN: `CanFrame::payload` is at most 8 bytes by construction.
        debug_assert!(
            data.len() <= 8,
            "a classic CAN payload: {} bytes",
            data.len()
        );
        let data = &data[..data.len().min(8)];
        put_hex(&mut tail[..3], u64::from(id));
        tail[3] = b'#';
        for (i, &b) in data.iter().enumerate() {
            put_hex(&mut tail[4 + 2 * i..6 + 2 * i], u64::from(b));
        }
        if let Some(tap) = &mut self.tap {
            let iface = match self.tap_ifaces.iter().position(|i| i == iface) {
                Some(i) => i,
                None => {
                    self.tap_ifaces.push(iface.to_string());
                    self.tap_ifaces.len() - 1
                }
            };
            let mut bytes = [0u8; 8];
            bytes[..data.len()].copy_from_slice(data);
            tap.push(TapFrame {
                t_ns: nanos(t),
                iface: iface.min(255) as u8,
                id,
                len: data.len() as u8,
                data: bytes,
            });
        }
        let end = 4 + 2 * data.len();
        tail[end] = b'\n';
        self.frames += 1;
        let p = &self.path;
        self.out
            .write_all(&self.line)
            .and_then(|()| self.out.write_all(&tail[..=end]))
            .map_err(|e| HilError::io(p.display().to_string(), e))
    }

    /// Keeps every frame from now on for run.mcap ([`CandumpWriter::take_tap`]).
    pub(crate) fn keep_frames(&mut self) {
        self.tap.get_or_insert_with(Vec::new);
    }

    /// Moves the frames kept since the last call to the end of `out`.
    pub(crate) fn take_tap(&mut self, out: &mut Vec<TapFrame>) {
        if let Some(tap) = &mut self.tap {
            out.append(tap);
        }
    }

    /// The interface names the kept frames' indices refer to.
    pub(crate) fn tap_ifaces(&self) -> &[String] {
        &self.tap_ifaces
    }

    /// Frames logged so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Flushes to disk.
    pub fn flush(&mut self) -> Result<(), HilError> {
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

/// Parses one candump `-l` line into (time, iface, id, data).
#[cfg(test)]
pub fn parse_line(line: &str) -> Option<(f64, String, u16, Vec<u8>)> {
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
        u16::from_str_radix(id, 16).ok().filter(|&i| i < 0x800)?,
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
        let lines: [(f64, &str, u16, &[u8]); 5] = [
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
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
