//! Reading `ticks.csv` back: the columns of a run folder, for plots, the
//! viewer and the reproduction report.
//!
//! A run that was stopped mid-write leaves an incomplete last line; it is
//! ignored (and counted), so any run folder can be looked at.

use hil_engine::log::columns::{self, Col, LegCol};
use std::fmt;
use std::io::BufRead;
use std::path::Path;

/// What is wrong with a `ticks.csv`.
#[derive(Debug, Clone, PartialEq)]
pub enum TicksError {
    /// The file cannot be read.
    Io(String),
    /// The file has no header row.
    NoHeader(String),
    /// A complete row that is not the last one is malformed.
    BadRow {
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        why: String,
    },
    /// A column asked for is not in the file.
    NoColumn {
        /// The name asked for.
        name: String,
        /// A few similar names that exist.
        similar: Vec<String>,
    },
}

impl fmt::Display for TicksError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(m) => write!(f, "{m}"),
            Self::NoHeader(p) => write!(f, "{p}: no header row"),
            Self::BadRow { line, why } => write!(f, "ticks.csv line {line}: {why}"),
            Self::NoColumn { name, similar } if similar.is_empty() => {
                write!(f, "no column {name:?} in ticks.csv")
            }
            Self::NoColumn { name, similar } => write!(
                f,
                "no column {name:?} in ticks.csv (did you mean {}?)",
                similar.join(", ")
            ),
        }
    }
}

impl std::error::Error for TicksError {}

/// The columns of a `ticks.csv`, one `Vec<f64>` per column.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Column names, in file order.
    pub header: Vec<String>,
    columns: Vec<Vec<f64>>,
    /// Incomplete trailing lines that were ignored (0 or 1).
    pub ignored_tail: usize,
}

impl Ticks {
    /// Reads DIR/ticks.csv or the file itself if `path` is a file.
    pub fn read(path: &Path) -> Result<Self, TicksError> {
        Self::read_every(path, 1)
    }

    /// Like [`Ticks::read`], keeping every `stride`-th row (rows 0, stride, ...).
    pub fn read_every(path: &Path, stride: usize) -> Result<Self, TicksError> {
        let file = Self::file_of(path);
        let f = std::fs::File::open(&file).map_err(|e| {
            if path.is_dir() && !file.exists() && path.join("run.mcap").exists() {
                // A run that logged run.mcap alone (--log mcap).
                TicksError::Io(format!(
                    "{}: no ticks.csv: this run wrote run.mcap only (run.log = \"mcap\"); run it again with --log csv or --log csv,mcap, or open run.mcap in Foxglove or PlotJuggler",
                    path.display()
                ))
            } else {
                TicksError::Io(format!("{}: {e}", file.display()))
            }
        })?;
        Self::from_reader(std::io::BufReader::with_capacity(1 << 20, f), stride).map_err(
            |e| match e {
                TicksError::NoHeader(_) => TicksError::NoHeader(file.display().to_string()),
                TicksError::Io(m) => TicksError::Io(format!("{}: {m}", file.display())),
                other => other,
            },
        )
    }

    /// DIR/ticks.csv, or `path` itself if it is not a folder.
    pub fn file_of(path: &Path) -> std::path::PathBuf {
        if path.is_dir() {
            path.join("ticks.csv")
        } else {
            path.to_path_buf()
        }
    }

    /// Parses CSV text; a last line without newline or with too few cells is ignored.
    pub fn parse(text: &str) -> Result<Self, TicksError> {
        Self::from_reader(text.as_bytes(), 1)
    }

    /// Parses CSV from a reader, one line at a time, keeping every `stride`-th
    /// row; the last line is ignored if it is incomplete or malformed.
    pub fn from_reader(mut r: impl BufRead, stride: usize) -> Result<Self, TicksError> {
        let stride = stride.max(1);
        let mut line = String::new();
        let io = |e: std::io::Error| TicksError::Io(e.to_string());
        r.read_line(&mut line).map_err(io)?;
        if !line.ends_with('\n') {
            return Err(TicksError::NoHeader("ticks.csv".into()));
        }
        let header: Vec<String> = line.trim_end().split(',').map(str::to_string).collect();
        if header.iter().any(String::is_empty) {
            return Err(TicksError::NoHeader("ticks.csv".into()));
        }
        let mut columns = vec![Vec::new(); header.len()];
        let mut cells = Vec::with_capacity(header.len());
        let mut pending: Option<TicksError> = None;
        let (mut number, mut rows) = (1usize, 0usize);
        let mut ignored_tail = 0;
        loop {
            line.clear();
            if r.read_line(&mut line).map_err(io)? == 0 {
                break;
            }
            number += 1;
            // A bad row is an error only if another line follows it.
            if let Some(e) = pending.take() {
                return Err(e);
            }
            let complete = line.ends_with('\n');
            let row = line.trim_end();
            if row.is_empty() {
                ignored_tail += usize::from(!complete);
                continue;
            }
            if !complete {
                ignored_tail += 1;
                break;
            }
            match parse_row(row, header.len(), &mut cells) {
                Ok(()) => {
                    if rows % stride == 0 {
                        for (c, &v) in columns.iter_mut().zip(&cells) {
                            c.push(v);
                        }
                    }
                    rows += 1;
                }
                Err(why) => pending = Some(TicksError::BadRow { line: number, why }),
            }
        }
        ignored_tail += usize::from(pending.is_some());
        Ok(Self {
            header,
            columns,
            ignored_tail,
        })
    }

    /// Number of complete rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The column `name`, or an error naming similar columns.
    pub fn col(&self, name: &str) -> Result<&[f64], TicksError> {
        match self.header.iter().position(|h| h == name) {
            Some(i) => Ok(&self.columns[i]),
            None => Err(TicksError::NoColumn {
                name: name.to_string(),
                similar: self.similar(name),
            }),
        }
    }

    /// The time column `t` [s] (empty if missing).
    pub fn t(&self) -> &[f64] {
        self.get(Col::T).unwrap_or(&[])
    }

    /// A body or energy column.
    pub fn get(&self, c: Col) -> Result<&[f64], TicksError> {
        self.col(c.name())
    }

    /// Leg `i`'s (1-based) column `c`.
    pub fn of_leg(&self, i: usize, c: LegCol) -> Result<&[f64], TicksError> {
        self.col(&columns::leg_name(i, c))
    }

    /// The closest name (a misspelling), then names that contain it or
    /// end as it does.
    fn similar(&self, name: &str) -> Vec<String> {
        let tail = name.rsplit('_').next().unwrap_or(name);
        let closest =
            hil_engine::config::keys::closest(name, self.header.iter().map(String::as_str));
        closest
            .into_iter()
            .chain(
                self.header
                    .iter()
                    .map(String::as_str)
                    .filter(|h| h.contains(name) || (!tail.is_empty() && h.ends_with(tail)))
                    .filter(|h| Some(*h) != closest),
            )
            .take(5)
            .map(str::to_string)
            .collect()
    }
}

fn parse_row(row: &str, n: usize, out: &mut Vec<f64>) -> Result<(), String> {
    out.clear();
    let (mut cells, mut bad) = (0usize, None);
    let mut cell = |text: &str| {
        if cells < n && bad.is_none() {
            match text.parse::<f64>() {
                Ok(v) => out.push(v),
                Err(_) => bad = Some(format!("cell {} is not a number: {text:?}", cells + 1)),
            }
        }
        cells += 1;
    };
    // A byte scan for the separators: fields are short, so this beats a
    // memchr call per field. Slicing at an ASCII comma is on a char boundary.
    let mut start = 0;
    for (i, &b) in row.as_bytes().iter().enumerate() {
        if b == b',' {
            cell(&row[start..i]);
            start = i + 1;
        }
    }
    cell(&row[start..]);
    if cells != n {
        return Err(format!("{cells} cells for {n} columns"));
    }
    bad.map_or(Ok(()), Err)
}

/// The SI unit of a `ticks.csv` column (empty if dimensionless or unknown).
pub fn unit_of(column: &str) -> &'static str {
    columns::info_of(column).map_or("", |c| c.unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncated_last_line_is_ignored_and_bad_middle_rows_are_errors() {
        let t = Ticks::parse("t,body_x\n0,1\n0.5,2\n1,3").unwrap();
        assert_eq!(t.rows(), 2);
        assert_eq!(t.ignored_tail, 1);
        assert_eq!(t.col("body_x").unwrap(), &[1.0, 2.0]);
        let t = Ticks::parse("t,body_x\n0,1\n0.5,").unwrap();
        assert_eq!((t.rows(), t.ignored_tail), (1, 1));
        let t = Ticks::parse("t,body_x\n0,1\n0.5,2\n").unwrap();
        assert_eq!((t.rows(), t.ignored_tail), (2, 0));
        let e = Ticks::parse("t,body_x\n0,1\nx,2\n1,3\n").unwrap_err();
        assert!(matches!(e, TicksError::BadRow { line: 3, .. }), "{e}");
        assert!(Ticks::parse("t,body").is_err(), "header without newline");
    }

    #[test]
    fn every_stride_th_row_is_kept() {
        let t = Ticks::from_reader("t\n0\n1\n2\n3\n4\n".as_bytes(), 2).unwrap();
        assert_eq!(t.col("t").unwrap(), &[0.0, 2.0, 4.0]);
    }

    #[test]
    fn missing_columns_name_similar_ones() {
        let t = Ticks::parse("t,leg1_fy,leg2_fy\n0,1,2\n").unwrap();
        let e = t.col("leg3_fy").unwrap_err().to_string();
        assert!(e.contains("leg1_fy") && e.contains("leg2_fy"), "{e}");
    }

    #[test]
    fn units_follow_the_column_names() {
        assert_eq!(unit_of("t"), "s");
        assert_eq!(unit_of("leg1_theta1"), "rad");
        assert_eq!(unit_of("leg1_theta1_dot"), "rad/s");
        assert_eq!(unit_of("leg3_theta2_ddot"), "rad/s^2");
        assert_eq!(unit_of("leg1_fy"), "N");
        assert_eq!(unit_of("leg1_tau_i1"), "N m");
        assert_eq!(unit_of("leg1_foot_y_d"), "m");
        assert_eq!(unit_of("energy_kinetic"), "J");
        assert_eq!(unit_of("leg1_contact"), "");
    }
}
