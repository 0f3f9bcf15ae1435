//! `ticks.csv`: one row per control tick, written and hashed as it goes.
//!
//! In lockstep the loop hands each row's values over as they are (no text);
//! a writer thread turns them into text, hashes and writes them. On a
//! machine with a second core the formatting (about 180 floats a row) then
//! overlaps the simulation instead of adding to it. In real time the rows
//! are written on the loop's own thread, one at a time, so that the second
//! core stays free for the controller process. The bytes are the same
//! either way.

use crate::error::HilError;
use crate::log::decimal;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::thread::JoinHandle;

/// Rows handed to the writer thread at a time.
const BATCH_ROWS: usize = 100;

/// Bytes the file buffer holds before a write (small: a real-time tick
/// never copies megabytes at once).
const FILE_BUFFER: usize = 64 << 10;

/// Batches in flight before the loop waits for the writer (bounds memory).
const BATCHES_IN_FLIGHT: usize = 8;

/// Rows after which the file is flushed (one second of ticks at 2 kHz);
/// between flushes text reaches the file whenever its buffer fills.
const FLUSH_ROWS: usize = 2000;

/// One cell of a row, as the loop produced it.
#[derive(Clone, Copy)]
enum Cell {
    F64(f64),
    F32(f32),
    Int(u64),
}

/// What the writer thread is sent, in file order.
enum Job {
    /// Whole rows of `columns` cells each, to format.
    Cells(Vec<Cell>),
    /// Rows the loop formatted itself while the writer was behind: their
    /// text and how many there are.
    Text(String, usize),
}

/// Where rows are turned into text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Writer {
    /// On a thread of its own, in batches (lockstep: the fastest run).
    Thread,
    /// On the caller's thread, row by row (real time: the steadiest tick).
    Inline,
}

/// A CSV writer that hashes what it writes (SHA-256 of the whole file).
pub struct CsvWriter {
    cells: Vec<Cell>,
    rows: usize,
    batch_rows: usize,
    columns: usize,
    in_row: usize,
    inline: Option<Sink>,
    jobs: Option<SyncSender<Job>>,
    writer: Option<JoinHandle<Result<String, HilError>>>,
    busy: super::Busy,
}

impl CsvWriter {
    /// Creates the file, writes the header row and, for [`Writer::Thread`],
    /// starts the writer thread.
    pub fn create(path: &Path, header: &[String], writer: Writer) -> Result<Self, HilError> {
        if header.is_empty() {
            return Err(HilError::RunFailed(format!(
                "internal: {} has no columns",
                path.display()
            )));
        }
        let file = File::create(path).map_err(|e| HilError::io(path.display().to_string(), e))?;
        let mut text = String::with_capacity(1 << 22);
        text.push_str(&header.join(","));
        text.push('\n');
        let sink = Sink {
            path: path.to_path_buf(),
            out: BufWriter::with_capacity(FILE_BUFFER, file),
            hash: Sha256::new(),
            text,
            rows_pending: 0,
            columns: header.len(),
        };
        let mut w = Self {
            cells: Vec::new(),
            rows: 0,
            batch_rows: 1,
            columns: header.len(),
            in_row: 0,
            inline: None,
            jobs: None,
            writer: None,
            busy: super::Busy::default(),
        };
        match writer {
            Writer::Inline => w.inline = Some(sink),
            Writer::Thread => {
                let (tx, rx) = sync_channel::<Job>(BATCHES_IN_FLIGHT);
                let loop_cpu = crate::os::affinity::current();
                let busy = w.busy.clone();
                let handle = std::thread::Builder::new()
                    .name("ticks.csv".into())
                    .spawn(move || {
                        // Off the loop's CPU from the start (see start_off).
                        if let Some(cpu) = loop_cpu {
                            crate::os::affinity::start_off(cpu);
                        }
                        sink.serve(rx, &busy)
                    })
                    .map_err(|e| HilError::io("starting the ticks.csv writer thread", e))?;
                w.batch_rows = BATCH_ROWS;
                w.jobs = Some(tx);
                w.writer = Some(handle);
            }
        }
        w.cells.reserve(w.batch_rows * w.columns);
        Ok(w)
    }

    fn cell(&mut self, c: Cell) {
        self.cells.push(c);
        self.in_row += 1;
    }

    /// Appends an f64 cell (shortest round-trip text).
    pub fn f64(&mut self, x: f64) {
        self.cell(Cell::F64(x));
    }

    /// Appends an f32 cell (shortest round-trip text of the f32).
    pub fn f32(&mut self, x: f32) {
        self.cell(Cell::F32(x));
    }

    /// Appends an integer cell.
    pub fn int(&mut self, x: u64) {
        self.cell(Cell::Int(x));
    }

    /// Ends the row; checks the column count (a row of the wrong length is
    /// dropped, the rows before it stay); hands full batches over.
    pub fn end_row(&mut self) -> Result<(), HilError> {
        if self.in_row != self.columns {
            let cells = self.in_row;
            self.cells.truncate(self.rows * self.columns);
            self.in_row = 0;
            return Err(HilError::RunFailed(format!(
                "internal: ticks.csv row has {cells} cells for {} columns; the row is dropped",
                self.columns
            )));
        }
        self.in_row = 0;
        self.rows += 1;
        if self.rows >= self.batch_rows {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Sends the complete rows so far to the writer thread (or writes them);
    /// a row still being filled stays out of the file.
    fn hand_over(&mut self) -> Result<(), HilError> {
        self.cells.truncate(self.rows * self.columns);
        self.in_row = 0;
        if self.rows == 0 {
            return Ok(());
        }
        if let Some(sink) = &mut self.inline {
            self.rows = 0;
            let result = sink.rows(&self.cells);
            self.cells.clear();
            return result;
        }
        let batch = std::mem::replace(
            &mut self.cells,
            Vec::with_capacity(BATCH_ROWS * self.columns),
        );
        self.rows = 0;
        self.send(Job::Cells(batch))
    }

    /// Hands `job` to the writer. When the writer is behind (the queue is
    /// full) the loop formats the batch itself instead of waiting idle, so
    /// the two cores share the formatting; the bytes are the same.
    fn send(&mut self, job: Job) -> Result<(), HilError> {
        let sent = match &self.jobs {
            None => false,
            Some(tx) => match tx.try_send(job) {
                Ok(()) => true,
                Err(TrySendError::Full(Job::Cells(cells))) => {
                    let mut text = String::with_capacity(cells.len() * 16);
                    let rows = cells.chunks(self.columns).len();
                    for row in cells.chunks(self.columns) {
                        format_row(&mut text, row);
                    }
                    tx.send(Job::Text(text, rows)).is_ok()
                }
                Err(TrySendError::Full(job)) => tx.send(job).is_ok(),
                Err(TrySendError::Disconnected(_)) => false,
            },
        };
        if sent {
            Ok(())
        } else {
            // The writer stopped: its own error says why.
            Err(self.join_thread().err().unwrap_or_else(|| {
                HilError::RunFailed("internal: the ticks.csv writer stopped".into())
            }))
        }
    }

    fn join(&mut self) -> Result<String, HilError> {
        match self.inline.take() {
            Some(sink) => sink.finish(),
            None => self.join_thread(),
        }
    }

    fn join_thread(&mut self) -> Result<String, HilError> {
        self.jobs = None;
        match self.writer.take().map(|w| w.join()) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(HilError::RunFailed(
                "internal: the ticks.csv writer thread panicked".into(),
            )),
            None => Err(HilError::RunFailed(
                "internal: the ticks.csv writer already finished".into(),
            )),
        }
    }

    /// The writer thread's busy time (zero for [`Writer::Inline`]).
    pub fn busy(&self) -> super::Busy {
        self.busy.clone()
    }

    /// Flushes and returns the SHA-256 of the file as lowercase hex.
    pub fn finish(mut self) -> Result<String, HilError> {
        self.hand_over()?;
        self.join()
    }
}

impl Drop for CsvWriter {
    /// An early return (an error elsewhere) still writes the complete rows
    /// logged; a row left half-filled is not written.
    fn drop(&mut self) {
        if self.writer.is_some() || self.inline.is_some() {
            let _ = self.hand_over();
            let _ = self.join();
        }
    }
}

/// The writer thread's side: text, hash and file.
struct Sink {
    path: PathBuf,
    out: BufWriter<File>,
    hash: Sha256,
    text: String,
    rows_pending: usize,
    columns: usize,
}

impl Sink {
    /// Formats and writes every batch until the loop hangs up; returns the hash.
    fn serve(
        mut self,
        jobs: std::sync::mpsc::Receiver<Job>,
        busy: &super::Busy,
    ) -> Result<String, HilError> {
        for job in jobs {
            busy.time(|| match job {
                Job::Cells(cells) => self.rows(&cells),
                Job::Text(text, rows) => self.text_rows(&text, rows),
            })?;
        }
        busy.time(|| self.finish())
    }

    /// Formats whole rows, hashes and buffers them; flushes once per second of ticks.
    fn rows(&mut self, cells: &[Cell]) -> Result<(), HilError> {
        for row in cells.chunks(self.columns) {
            self.row(row);
        }
        self.drain()?;
        if self.rows_pending >= FLUSH_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    /// Hashes and buffers rows already formatted; flushes as [`Sink::rows`] does.
    fn text_rows(&mut self, text: &str, rows: usize) -> Result<(), HilError> {
        self.text.push_str(text);
        self.rows_pending += rows;
        self.drain()?;
        if self.rows_pending >= FLUSH_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    /// Flushes; returns the hash of the whole file.
    fn finish(mut self) -> Result<String, HilError> {
        self.flush()?;
        Ok(hex(&self.hash.finalize()))
    }

    fn row(&mut self, row: &[Cell]) {
        format_row(&mut self.text, row);
        self.rows_pending += 1;
    }

    /// Hashes the text so far and hands it to the file buffer.
    fn drain(&mut self) -> Result<(), HilError> {
        self.hash.update(self.text.as_bytes());
        let result = self.out.write_all(self.text.as_bytes());
        self.text.clear();
        result.map_err(|e| HilError::io(self.path.display().to_string(), e))
    }

    /// Writes everything so far to the file.
    fn flush(&mut self) -> Result<(), HilError> {
        self.drain()?;
        self.rows_pending = 0;
        self.out
            .flush()
            .map_err(|e| HilError::io(self.path.display().to_string(), e))
    }
}

/// Appends one row's text (cells joined by commas, then a newline).
fn format_row(text: &mut String, row: &[Cell]) {
    for (i, c) in row.iter().enumerate() {
        if i > 0 {
            text.push(',');
        }
        match *c {
            Cell::F64(x) => decimal::push(text, x),
            Cell::F32(x) => decimal::push(text, x),
            Cell::Int(x) => text.push_str(itoa::Buffer::new().format(x)),
        }
    }
    text.push('\n');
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

    #[test]
    fn hash_matches_file_and_column_count_is_checked() {
        let dir = std::env::temp_dir().join(format!("hil-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut files = Vec::new();
        for writer in [Writer::Thread, Writer::Inline] {
            let p = dir.join(format!("{writer:?}.csv"));
            let mut w = CsvWriter::create(&p, &["a".into(), "b".into()], writer).unwrap();
            w.f64(0.5);
            w.f32(0.1);
            w.end_row().unwrap();
            w.int(3);
            assert!(w.end_row().is_err(), "short row");
            w.int(3);
            w.int(4);
            w.int(5);
            assert!(w.end_row().is_err(), "long row");
            w.int(3);
            w.int(4);
            w.end_row().unwrap();
            // More than a batch and more than a flush.
            for k in 0..2 * FLUSH_ROWS + 7 {
                w.int(k as u64);
                w.f64(k as f64 / 3.0);
                w.end_row().unwrap();
            }
            let h = w.finish().unwrap();
            let text = std::fs::read(&p).unwrap();
            assert!(String::from_utf8_lossy(&text)
                .starts_with("a,b\n0.5,0.1\n3,4\n0,0\n1,0.3333333333333333\n"));
            assert!(String::from_utf8_lossy(&text).ends_with("\n4006,1335.3333333333333\n"));
            assert_eq!(h, hex(&Sha256::digest(&text)));
            files.push(text);
        }
        assert_eq!(files[0], files[1]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn batches_formatted_by_the_loop_keep_their_place_and_bytes() {
        // The writer's side of `Job::Text`: a mix of text and cell batches
        // gives the file (and hash) that cell batches alone give.
        let dir = std::env::temp_dir().join(format!("hil-csv-text-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let row = |k: usize| {
            [
                Cell::F64(k as f64 / 3.0),
                Cell::F32(k as f32 * 0.1),
                Cell::Int(k as u64),
            ]
        };
        let batch = |b: usize| -> Vec<Cell> { (100 * b..100 * b + 100).flat_map(row).collect() };
        let mut out = Vec::new();
        for mixed in [false, true] {
            let p = dir.join(format!("{mixed}.csv"));
            let sink = Sink {
                path: p.clone(),
                out: BufWriter::with_capacity(FILE_BUFFER, File::create(&p).unwrap()),
                hash: Sha256::new(),
                text: "a,b,c\n".to_string(),
                rows_pending: 0,
                columns: 3,
            };
            let (tx, rx) = sync_channel::<Job>(64);
            for b in 0..45 {
                let cells = batch(b);
                let job = if mixed && b % 2 == 1 {
                    let mut text = String::new();
                    cells.chunks(3).for_each(|r| format_row(&mut text, r));
                    Job::Text(text, 100)
                } else {
                    Job::Cells(cells)
                };
                tx.send(job).unwrap();
            }
            drop(tx);
            let hash = sink.serve(rx, &crate::log::Busy::default()).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(hash, hex(&Sha256::digest(&bytes)));
            assert_eq!(bytes.iter().filter(|&&c| c == b'\n').count(), 1 + 4500);
            out.push(bytes);
        }
        assert_eq!(out[0], out[1]);
        let text = String::from_utf8_lossy(&out[1]).to_string();
        let last = text.lines().last().unwrap();
        assert!(
            last.starts_with("1499.6666666666667,") && last.ends_with(",4499"),
            "{last}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rows_logged_before_an_early_drop_are_written() {
        let dir = std::env::temp_dir().join(format!("hil-csv-drop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for writer in [Writer::Thread, Writer::Inline] {
            let p = dir.join(format!("{writer:?}.csv"));
            let mut w = CsvWriter::create(&p, &["a".into()], writer).unwrap();
            for k in 0..150 {
                w.int(k);
                w.end_row().unwrap();
            }
            w.int(999); // cells of a row never ended: not written
            drop(w);
            let text = std::fs::read_to_string(&p).unwrap();
            assert_eq!(text.lines().count(), 151, "{writer:?}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_write_error_is_reported_with_the_path() {
        for writer in [Writer::Thread, Writer::Inline] {
            let p = Path::new("/dev/full");
            let mut w = CsvWriter::create(p, &["a".into(), "b".into()], writer).unwrap();
            let mut failed = None;
            for k in 0..3 * FLUSH_ROWS {
                w.f64(k as f64 / 7.0);
                w.f64(k as f64 / 11.0);
                if let Err(e) = w.end_row() {
                    failed = Some(e);
                    break;
                }
            }
            let e = match failed {
                Some(e) => e,
                None => w.finish().unwrap_err(),
            };
            assert!(e.to_string().contains("/dev/full"), "{writer:?}: {e}");
        }
    }
}
