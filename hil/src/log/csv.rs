//! `ticks.csv`: one row per control tick, written and hashed as it goes.
//!
//! The loop hands each row's values over as they are (no text); a writer
//! thread turns them into text, hashes and writes them. On a machine with a
//! second core the formatting (about 190 floats a row) then overlaps the
//! simulation instead of adding to it; the bytes are the same either way.

use crate::error::HilError;
use crate::log::decimal;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::thread::JoinHandle;

/// Rows handed to the writer thread at a time.
const BATCH_ROWS: usize = 100;

/// Batches in flight before the loop waits for the writer (bounds memory).
const BATCHES_IN_FLIGHT: usize = 8;

/// Rows buffered before they are written (one second of ticks at 2 kHz).
const FLUSH_ROWS: usize = 2000;

/// One cell of a row, as the loop produced it.
#[derive(Clone, Copy)]
enum Cell {
    F64(f64),
    F32(f32),
    Int(u64),
}

/// What the writer thread is sent.
enum Job {
    /// Whole rows of `columns` cells each.
    Rows(Vec<Cell>),
    /// Write everything received so far to the file now.
    Flush,
}

/// A CSV writer that hashes what it writes (SHA-256 of the whole file).
pub struct CsvWriter {
    cells: Vec<Cell>,
    rows: usize,
    columns: usize,
    in_row: usize,
    jobs: Option<SyncSender<Job>>,
    writer: Option<JoinHandle<Result<String, HilError>>>,
}

impl CsvWriter {
    /// Creates the file, writes the header row and starts the writer thread.
    pub fn create(path: &Path, header: &[String]) -> Result<Self, HilError> {
        let file = File::create(path).map_err(|e| HilError::io(path.display().to_string(), e))?;
        let mut text = String::with_capacity(1 << 22);
        text.push_str(&header.join(","));
        text.push('\n');
        let sink = Sink {
            path: path.to_path_buf(),
            out: BufWriter::with_capacity(1 << 20, file),
            hash: Sha256::new(),
            text,
            rows_pending: 0,
            columns: header.len(),
        };
        let (tx, rx) = sync_channel::<Job>(BATCHES_IN_FLIGHT);
        let writer = std::thread::Builder::new()
            .name("ticks.csv".into())
            .spawn(move || sink.serve(rx))
            .map_err(|e| HilError::io("starting the ticks.csv writer thread", e))?;
        Ok(Self {
            cells: Vec::with_capacity(BATCH_ROWS * header.len()),
            rows: 0,
            columns: header.len(),
            in_row: 0,
            jobs: Some(tx),
            writer: Some(writer),
        })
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

    /// Ends the row; checks the column count; hands full batches over.
    pub fn end_row(&mut self) -> Result<(), HilError> {
        if self.in_row != self.columns {
            return Err(HilError::RunFailed(format!(
                "internal: ticks.csv row has {} cells for {} columns",
                self.in_row, self.columns
            )));
        }
        self.in_row = 0;
        self.rows += 1;
        if self.rows >= BATCH_ROWS {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Sends the complete rows so far to the writer thread.
    fn hand_over(&mut self) -> Result<(), HilError> {
        if self.rows == 0 {
            return Ok(());
        }
        let batch = std::mem::replace(
            &mut self.cells,
            Vec::with_capacity(BATCH_ROWS * self.columns),
        );
        self.rows = 0;
        self.send(Job::Rows(batch))
    }

    fn send(&mut self, job: Job) -> Result<(), HilError> {
        let sent = self.jobs.as_ref().is_some_and(|tx| tx.send(job).is_ok());
        if sent {
            Ok(())
        } else {
            // The writer stopped: its own error says why.
            Err(self.join().err().unwrap_or_else(|| {
                HilError::RunFailed("internal: the ticks.csv writer stopped".into())
            }))
        }
    }

    fn join(&mut self) -> Result<String, HilError> {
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

    /// Writes every complete row so far to the file.
    pub fn flush(&mut self) -> Result<(), HilError> {
        self.hand_over()?;
        self.send(Job::Flush)
    }

    /// Flushes and returns the SHA-256 of the file as lowercase hex.
    pub fn finish(mut self) -> Result<String, HilError> {
        self.hand_over()?;
        self.join()
    }
}

impl Drop for CsvWriter {
    /// An early return (an error elsewhere) still writes the rows logged.
    fn drop(&mut self) {
        if self.writer.is_some() {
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
    /// Formats and writes every job until the loop hangs up; returns the hash.
    fn serve(mut self, jobs: std::sync::mpsc::Receiver<Job>) -> Result<String, HilError> {
        for job in jobs {
            match job {
                Job::Rows(cells) => {
                    for row in cells.chunks(self.columns) {
                        self.row(row);
                    }
                    if self.rows_pending >= FLUSH_ROWS {
                        self.flush()?;
                    }
                }
                Job::Flush => self.flush()?,
            }
        }
        self.flush()?;
        Ok(hex(&self.hash.finalize()))
    }

    fn row(&mut self, row: &[Cell]) {
        for (i, c) in row.iter().enumerate() {
            if i > 0 {
                self.text.push(',');
            }
            match *c {
                Cell::F64(x) => decimal::push(&mut self.text, x),
                Cell::F32(x) => decimal::push(&mut self.text, x),
                Cell::Int(x) => self.text.push_str(itoa::Buffer::new().format(x)),
            }
        }
        self.text.push('\n');
        self.rows_pending += 1;
    }

    fn flush(&mut self) -> Result<(), HilError> {
        self.hash.update(self.text.as_bytes());
        let p = self.path.display().to_string();
        self.out
            .write_all(self.text.as_bytes())
            .and_then(|_| self.out.flush())
            .map_err(|e| HilError::io(p, e))?;
        self.text.clear();
        self.rows_pending = 0;
        Ok(())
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

    #[test]
    fn hash_matches_file_and_column_count_is_checked() {
        let dir = std::env::temp_dir().join(format!("hil-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.csv");
        let mut w = CsvWriter::create(&p, &["a".into(), "b".into()]).unwrap();
        w.f64(0.5);
        w.f32(0.1);
        w.end_row().unwrap();
        w.int(3);
        assert!(w.end_row().is_err());
        w.int(4);
        w.end_row().unwrap();
        let h = w.finish().unwrap();
        let text = std::fs::read(&p).unwrap();
        assert_eq!(String::from_utf8_lossy(&text), "a,b\n0.5,0.1\n3,4\n");
        assert_eq!(h, hex(&Sha256::digest(&text)));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
