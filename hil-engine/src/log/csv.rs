//! `ticks.csv`: one row per control tick, its text hashed as it is written.
//!
//! A log of the rows ([`super::rows`]): each cell as the shortest text that
//! reads back as the same value (an f32 column's as the f32's), integers as
//! they are. The text of a batch does not depend on the batches before it,
//! so the loop may make it itself when the writer thread is behind ([`Encode`]);
//! the bytes are the same either way.

use crate::error::HilError;
use crate::log::columns::Cell as Kind;
use crate::log::rows::{Batch, Context, Encode, LogFormat, Opened, Report, RowSink, Rows};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::sync::Arc;

/// `ticks.csv` in [`super::FORMATS`].
pub const FORMAT: LogFormat = LogFormat {
    name: "csv",
    file: "ticks.csv",
    wants_frames: false,
    inline: true,
    open,
    expected_bytes,
};

/// Bytes the file buffer holds before a write (small: a real-time tick
/// never copies megabytes at once).
const FILE_BUFFER: usize = 64 << 10;

/// Rows after which the file is flushed (one second of ticks at 2 kHz);
/// between flushes text reaches the file whenever its buffer fills.
const FLUSH_ROWS: usize = 2000;

/// The mean text width of a cell of each kind in the default walk [bytes,
/// with its separator]: the estimate `hil run` prints before the run.
fn cell_bytes(k: Kind) -> f64 {
    match k {
        Kind::F64 => 18.5,
        Kind::F32 => 7.6,
        Kind::Int => 3.4,
        Kind::Flag | Kind::Code => 2.0,
    }
}

fn expected_bytes(rows: f64, legs: usize) -> u64 {
    let per_row: f64 = crate::log::columns::kinds(legs)
        .into_iter()
        .map(cell_bytes)
        .sum();
    (per_row * rows) as u64
}

/// The text of rows: cells joined by commas, a newline after each row.
struct Text {
    kinds: Vec<Kind>,
}

impl Encode for Text {
    fn encode(&self, b: &Batch, out: &mut String) {
        for row in b.rows() {
            for (i, (&w, &k)) in row.iter().zip(&self.kinds).enumerate() {
                if i > 0 {
                    out.push(',');
                }
                match k {
                    Kind::F64 => crate::log::push_float(out, f64::from_bits(w)),
                    Kind::F32 => crate::log::push_float(out, f64::from_bits(w) as f32),
                    Kind::Int | Kind::Flag | Kind::Code => {
                        out.push_str(itoa::Buffer::new().format(w));
                    }
                }
            }
            out.push('\n');
        }
    }
}

fn open(ctx: &Context<'_>) -> Result<Opened, HilError> {
    if ctx.header.is_empty() {
        return Err(HilError::RunFailed(format!(
            "internal: {} has no columns",
            ctx.path.display()
        )));
    }
    let file =
        File::create(&ctx.path).map_err(|e| HilError::io(ctx.path.display().to_string(), e))?;
    let mut text = String::with_capacity(1 << 22);
    text.push_str(&ctx.header.join(","));
    text.push('\n');
    let encoder = Arc::new(Text {
        kinds: ctx.kinds.to_vec(),
    });
    let sink = Sink {
        path: ctx.path.clone(),
        out: BufWriter::with_capacity(FILE_BUFFER, file),
        hash: Sha256::new(),
        text,
        rows_pending: 0,
        encoder: encoder.clone(),
    };
    Ok(Opened {
        sink: Box::new(sink),
        encoder: Some(encoder),
    })
}

/// The writing side: text, hash and file.
struct Sink {
    path: PathBuf,
    out: BufWriter<File>,
    hash: Sha256,
    text: String,
    rows_pending: usize,
    encoder: Arc<Text>,
}

impl RowSink for Sink {
    fn write(&mut self, rows: Rows<'_>) -> Result<(), HilError> {
        match rows {
            Rows::Batch(b) => {
                self.encoder.encode(b, &mut self.text);
                self.rows_pending += b.len();
            }
            Rows::Encoded(bytes, n) => {
                // Only this module's `Text` makes them: UTF-8.
                self.text.push_str(&String::from_utf8_lossy(bytes));
                self.rows_pending += n;
            }
        }
        self.drain()?;
        if self.rows_pending >= FLUSH_ROWS {
            self.flush_file()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<Report, HilError> {
        self.flush_file()?;
        Ok(Report {
            sha256: Some(hex(&self.hash.clone().finalize())),
        })
    }

    fn finish(mut self: Box<Self>, _meta: &BTreeMap<String, String>) -> Result<(), HilError> {
        self.flush_file()
    }
}

impl Sink {
    /// Hashes the text so far and hands it to the file buffer.
    fn drain(&mut self) -> Result<(), HilError> {
        self.hash.update(self.text.as_bytes());
        let result = self.out.write_all(self.text.as_bytes());
        self.text.clear();
        result.map_err(|e| HilError::io(self.path.display().to_string(), e))
    }

    /// Writes everything so far to the file.
    fn flush_file(&mut self) -> Result<(), HilError> {
        self.drain()?;
        self.rows_pending = 0;
        self.out
            .flush()
            .map_err(|e| HilError::io(self.path.display().to_string(), e))
    }
}

/// Lowercase hex of bytes.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::candump::CandumpWriter;
    use crate::log::columns::CellSink;
    use crate::log::rows::RowLogs;

    /// A CSV of `kinds` columns named a, b, ... in `dir`, written on a
    /// thread or (`inline`) on the caller's.
    fn logs(dir: &std::path::Path, kinds: &[Kind], inline: bool) -> (RowLogs, CandumpWriter) {
        let header: Vec<String> = (0..kinds.len())
            .map(|i| ((b'a' + i as u8) as char).to_string())
            .collect();
        let mut bus = CandumpWriter::create(&dir.join("bus.log")).unwrap();
        let ctx = Context {
            dir,
            path: PathBuf::new(),
            legs: 0,
            header: &header,
            kinds,
            links: [0.5, 0.5],
        };
        let logs = RowLogs::open(&[FORMAT], &ctx, inline, 1, &mut bus).unwrap();
        (logs, bus)
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hil-csv-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn hash_matches_file_and_column_count_is_checked() {
        let mut files = Vec::new();
        for inline in [false, true] {
            let dir = scratch(&format!("hash-{inline}"));
            let (mut w, mut bus) = logs(&dir, &[Kind::F64, Kind::F32], inline);
            w.f64(0.5);
            w.f32(0.1);
            w.end_row(&mut bus).unwrap();
            w.int(3);
            assert!(w.end_row(&mut bus).is_err(), "short row");
            w.int(3);
            w.int(4);
            w.int(5);
            assert!(w.end_row(&mut bus).is_err(), "long row");
            w.f64(3.0);
            w.f32(4.0);
            w.end_row(&mut bus).unwrap();
            // More than a batch and more than a flush.
            for k in 0..2 * FLUSH_ROWS + 7 {
                w.f64(k as f64);
                w.f32(k as f32 / 3.0);
                w.end_row(&mut bus).unwrap();
            }
            let reports = w.flush(&mut bus).unwrap();
            w.finish(&mut bus, &BTreeMap::new()).unwrap();
            let text = std::fs::read(dir.join("ticks.csv")).unwrap();
            assert!(String::from_utf8_lossy(&text)
                .starts_with("a,b\n0.5,0.1\n3.0,4.0\n0.0,0.0\n1.0,0.33333334\n"));
            assert!(String::from_utf8_lossy(&text).ends_with("\n4006.0,1335.3334\n"));
            assert_eq!(
                reports,
                [(
                    "csv",
                    Report {
                        sha256: Some(hex(&Sha256::digest(&text)))
                    }
                )]
            );
            files.push(text);
            std::fs::remove_dir_all(&dir).unwrap();
        }
        assert_eq!(files[0], files[1]);
    }

    #[test]
    fn batches_encoded_by_the_loop_keep_their_place_and_bytes() {
        // The writer's side of `Rows::Encoded`: a mix of text and batches
        // gives the file (and hash) that batches alone give.
        let kinds = [Kind::F64, Kind::F32, Kind::Int];
        let enc = Text {
            kinds: kinds.to_vec(),
        };
        let batch = |b: usize| Batch {
            words: (100 * b..100 * b + 100)
                .flat_map(|k| {
                    [
                        (k as f64 / 3.0).to_bits(),
                        f64::from(k as f32 * 0.1).to_bits(),
                        k as u64,
                    ]
                })
                .collect(),
            columns: 3,
            ..Batch::default()
        };
        let mut out = Vec::new();
        for mixed in [false, true] {
            let dir = scratch(&format!("mixed-{mixed}"));
            let header = ["a".to_string(), "b".into(), "c".into()];
            let ctx = Context {
                dir: &dir,
                path: dir.join("ticks.csv"),
                legs: 0,
                header: &header,
                kinds: &kinds,
                links: [0.5, 0.5],
            };
            let mut sink = open(&ctx).unwrap().sink;
            for b in 0..45 {
                let rows = batch(b);
                if mixed && b % 2 == 1 {
                    let mut text = String::new();
                    enc.encode(&rows, &mut text);
                    sink.write(Rows::Encoded(text.as_bytes(), 100)).unwrap();
                } else {
                    sink.write(Rows::Batch(&rows)).unwrap();
                }
            }
            let hash = sink.flush().unwrap().sha256.unwrap();
            let bytes = std::fs::read(dir.join("ticks.csv")).unwrap();
            assert_eq!(hash, hex(&Sha256::digest(&bytes)));
            assert_eq!(bytes.iter().filter(|&&c| c == b'\n').count(), 1 + 4500);
            out.push(bytes);
            std::fs::remove_dir_all(&dir).unwrap();
        }
        assert_eq!(out[0], out[1]);
        let text = String::from_utf8_lossy(&out[1]).to_string();
        let last = text.lines().last().unwrap();
        assert!(
            last.starts_with("1499.6666666666667,") && last.ends_with(",4499"),
            "{last}"
        );
    }

    #[test]
    fn rows_logged_before_an_early_drop_are_written() {
        for inline in [false, true] {
            let dir = scratch(&format!("drop-{inline}"));
            let (mut w, mut bus) = logs(&dir, &[Kind::Int], inline);
            for k in 0..150 {
                w.int(k);
                w.end_row(&mut bus).unwrap();
            }
            w.int(999); // cells of a row never ended: not written
            drop(w);
            let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
            assert_eq!(text.lines().count(), 151, "inline {inline}");
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }

    #[test]
    fn a_write_error_is_reported_with_the_path() {
        for inline in [false, true] {
            let dir = scratch(&format!("full-{inline}"));
            std::os::unix::fs::symlink("/dev/full", dir.join("ticks.csv")).unwrap();
            let (mut w, mut bus) = logs(&dir, &[Kind::F64, Kind::F64], inline);
            let mut failed = None;
            for k in 0..3 * FLUSH_ROWS {
                w.f64(k as f64 / 7.0);
                w.f64(k as f64 / 11.0);
                if let Err(e) = w.end_row(&mut bus) {
                    failed = Some(e);
                    break;
                }
            }
            let e = match failed {
                Some(e) => e,
                None => w.flush(&mut bus).unwrap_err(),
            };
            assert!(e.to_string().contains("ticks.csv"), "{e}");
            drop(w);
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}
