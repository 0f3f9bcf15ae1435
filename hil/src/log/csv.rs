//! `ticks.csv`: one row per control tick, written and hashed as it goes.

use crate::error::HilError;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Rows buffered before they are written (one second of ticks at 2 kHz).
const FLUSH_ROWS: usize = 2000;

/// A CSV writer that hashes what it writes (SHA-256 of the whole file).
pub struct CsvWriter {
    path: PathBuf,
    out: BufWriter<File>,
    hash: Sha256,
    row: String,
    pending: String,
    rows_pending: usize,
    columns: usize,
    in_row: usize,
}

impl CsvWriter {
    /// Creates the file and writes the header row.
    pub fn create(path: &Path, header: &[String]) -> Result<Self, HilError> {
        let file = File::create(path).map_err(|e| HilError::io(path.display().to_string(), e))?;
        let mut w = Self {
            path: path.to_path_buf(),
            out: BufWriter::with_capacity(1 << 20, file),
            hash: Sha256::new(),
            row: String::with_capacity(8192),
            pending: String::with_capacity(1 << 22),
            rows_pending: 0,
            columns: header.len(),
            in_row: 0,
        };
        w.pending.push_str(&header.join(","));
        w.pending.push('\n');
        Ok(w)
    }

    fn sep(&mut self) {
        if self.in_row > 0 {
            self.row.push(',');
        }
        self.in_row += 1;
    }

    /// Appends an f64 cell (shortest round-trip text).
    pub fn f64(&mut self, x: f64) {
        self.sep();
        let _ = write!(self.row, "{x}");
    }

    /// Appends an f32 cell (shortest round-trip text of the f32).
    pub fn f32(&mut self, x: f32) {
        self.sep();
        let _ = write!(self.row, "{x}");
    }

    /// Appends an integer cell.
    pub fn int(&mut self, x: u64) {
        self.sep();
        let _ = write!(self.row, "{x}");
    }

    /// Ends the row; checks the column count; flushes once per second of ticks.
    pub fn end_row(&mut self) -> Result<(), HilError> {
        if self.in_row != self.columns {
            return Err(HilError::RunFailed(format!(
                "internal: ticks.csv row has {} cells for {} columns",
                self.in_row, self.columns
            )));
        }
        self.row.push('\n');
        self.pending.push_str(&self.row);
        self.row.clear();
        self.in_row = 0;
        self.rows_pending += 1;
        if self.rows_pending >= FLUSH_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes buffered rows to the file.
    pub fn flush(&mut self) -> Result<(), HilError> {
        self.hash.update(self.pending.as_bytes());
        let p = self.path.display().to_string();
        self.out
            .write_all(self.pending.as_bytes())
            .and_then(|_| self.out.flush())
            .map_err(|e| HilError::io(p, e))?;
        self.pending.clear();
        self.rows_pending = 0;
        Ok(())
    }

    /// Flushes and returns the SHA-256 of the file as lowercase hex.
    pub fn finish(mut self) -> Result<String, HilError> {
        self.flush()?;
        Ok(hex(&self.hash.finalize()))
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
