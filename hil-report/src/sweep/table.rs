//! The sweep's result table: one CSV row per point (the point index, the
//! swept values, the summary indices, status, log_sha256, message), rows in
//! point order. Every row is one line; the merge of shards is a sort by the
//! point index, so it equals the unsharded table byte for byte.

use hil_engine::summary::Summary;
use hil_engine::HilError;
use std::collections::BTreeMap;
use std::path::Path;

/// The summary values written per point, by their names in the one table
/// ([`hil_engine::values::VALUES`]; each a number there, a test checks).
pub const INDICES: &[&str] = &[
    "distance_m",
    "mean_body_height_m",
    "body_height_std_m",
    "tracking.hip_rms_m",
    "tracking.foot_rms_m",
    "tracking.hip_world_rms_m",
    "tracking.foot_world_rms_m",
    "tracking.joint_rms_rad[0]",
    "tracking.joint_rms_rad[1]",
    "peak_torque_nm[0]",
    "peak_torque_nm[1]",
    "mean_abs_power_w",
    "energy_per_distance_j_per_m",
    "saturated_ticks",
    "fault_count",
    "backlash_impacts",
    "ticks",
];

/// Index `name`'s value in `s` (NaN: the run did not measure it).
fn index_of(name: &str, s: &Summary) -> f64 {
    match hil_engine::values::find(name).map(|e| (e.get)(s)) {
        Some(hil_engine::values::Measured::Number(x)) => x,
        _ => f64::NAN,
    }
}

/// The header line: `point`, the keys, the indices, status, log_sha256, message.
pub fn header(keys: &[String]) -> String {
    let mut cols = vec!["point".to_string()];
    cols.extend(keys.iter().cloned());
    cols.extend(INDICES.iter().map(|n| n.to_string()));
    cols.extend(["status", "log_sha256", "message"].map(String::from));
    line(&cols)
}

/// Joins fields into one CSV line (RFC 4180 quoting; newlines become spaces).
pub fn line(fields: &[String]) -> String {
    fields
        .iter()
        .map(|f| {
            let f = f.replace(['\n', '\r'], " ");
            if f.contains([',', '"']) || f.starts_with(' ') || f.ends_with(' ') {
                format!("\"{}\"", f.replace('"', "\"\""))
            } else {
                f
            }
        })
        .collect::<Vec<_>>()
        .join(",")
}

/// Splits one CSV line into fields (the inverse of [`line`]).
pub fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// A number as the table writes it: integers without a point, others in
/// Rust's shortest round-trip form, NaN as an empty field.
fn number(x: f64) -> String {
    if !x.is_finite() {
        String::new()
    } else {
        format!("{x}")
    }
}

/// The row of a point that ran: indices from its summary.
pub fn row_of_summary(index: usize, values: &[String], s: &Summary) -> String {
    let mut f = vec![index.to_string()];
    f.extend(values.iter().cloned());
    f.extend(INDICES.iter().map(|n| number(index_of(n, s))));
    f.push(s.status.name().to_string());
    f.push(s.log_sha256.clone());
    f.push(s.failure.clone().unwrap_or_default());
    line(&f)
}

/// The row of a point that could not run: empty indices, status and why.
pub fn row_of_error(index: usize, values: &[String], status: &str, message: &str) -> String {
    let mut f = vec![index.to_string()];
    f.extend(values.iter().cloned());
    f.extend(INDICES.iter().map(|_| String::new()));
    f.extend([status.to_string(), String::new(), message.to_string()]);
    line(&f)
}

/// The point index of a row (its first field).
pub fn point_of(row: &str) -> Option<usize> {
    row.split(',').next()?.parse().ok()
}

/// A table read from a CSV file: its header and rows by point index.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The header line.
    pub header: String,
    /// Row lines by point index.
    pub rows: BTreeMap<usize, String>,
}

impl Table {
    /// Reads a sweep CSV; the error names the file and line.
    pub fn read(path: &Path) -> Result<Self, HilError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| HilError::BadInput(format!("{}: {e}", path.display())))?;
        let mut lines = text.lines();
        let header = lines
            .next()
            .filter(|h| h.starts_with("point,"))
            .ok_or_else(|| {
                HilError::BadInput(format!(
                    "{}: not a sweep table (the header must start with `point,`)",
                    path.display()
                ))
            })?
            .to_string();
        let mut t = Table {
            header,
            rows: BTreeMap::new(),
        };
        for (n, l) in lines.enumerate() {
            if l.is_empty() {
                continue;
            }
            let p = point_of(l).ok_or_else(|| {
                HilError::BadInput(format!(
                    "{} line {}: no point index in the first field",
                    path.display(),
                    n + 2
                ))
            })?;
            t.insert(p, l.to_string(), &path.display().to_string())?;
        }
        Ok(t)
    }

    /// Adds a row; the same point twice with different rows is an error.
    pub fn insert(&mut self, point: usize, row: String, from: &str) -> Result<(), HilError> {
        match self.rows.get(&point) {
            Some(old) if *old != row => Err(HilError::BadInput(format!(
                "{from}: point {point} appears twice with different results"
            ))),
            _ => {
                self.rows.insert(point, row);
                Ok(())
            }
        }
    }

    /// The CSV text: header, then rows in point order.
    pub fn text(&self) -> String {
        let mut s = String::with_capacity(self.header.len() + 1 + self.rows.len() * 200);
        s.push_str(&self.header);
        s.push('\n');
        for r in self.rows.values() {
            s.push_str(r);
            s.push('\n');
        }
        s
    }

    /// Writes the CSV atomically (a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<(), HilError> {
        write_atomic(path, &self.text())
    }
}

/// Writes `text` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), HilError> {
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| HilError::io(tmp.display().to_string(), e))?;
    std::fs::rename(&tmp, path).map_err(|e| HilError::io(path.display().to_string(), e))
}

/// `hil sweep merge`: the union of shard tables with one header, in point order.
pub fn merge(inputs: &[std::path::PathBuf], out: &Path) -> Result<Merged, HilError> {
    let mut all: Option<Table> = None;
    for p in inputs {
        let t = Table::read(p)?;
        match &mut all {
            None => all = Some(t),
            Some(a) => {
                if a.header != t.header {
                    return Err(HilError::BadInput(format!(
                        "{}: its columns differ from {}'s: not shards of one sweep",
                        p.display(),
                        inputs[0].display()
                    )));
                }
                for (k, r) in t.rows {
                    a.insert(k, r, &p.display().to_string())?;
                }
            }
        }
    }
    let all = all.ok_or_else(|| HilError::BadInput("sweep merge: no input tables".into()))?;
    all.write(out)?;
    let total = inputs.iter().find_map(|p| sweep_size(p));
    let missing = match total {
        Some(n) => (0..n).filter(|i| !all.rows.contains_key(i)).collect(),
        // Without the sweep's description only the gaps are known.
        None => {
            let last = all.rows.keys().next_back().copied().unwrap_or(0);
            (0..last).filter(|i| !all.rows.contains_key(i)).collect()
        }
    };
    Ok(Merged {
        rows: all.rows.len(),
        total,
        missing,
    })
}

/// What `sweep merge` put together.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Merged {
    /// Rows written.
    pub rows: usize,
    /// The sweep's number of points, from the `sweep.toml` beside an input.
    pub total: Option<usize>,
    /// Points no input holds.
    pub missing: Vec<usize>,
}

/// The number of points of the sweep whose table is `csv`: the product of
/// its axes' lengths in the `sweep.toml` beside it.
fn sweep_size(csv: &Path) -> Option<usize> {
    let text = std::fs::read_to_string(csv.parent()?.join("sweep.toml")).ok()?;
    let t: toml::Table = toml::from_str(&text).ok()?;
    let axes = t.get("axes")?.as_table()?;
    Some(
        axes.values()
            .map(|v| v.as_array().map_or(1, Vec::len))
            .product(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_index_is_a_number_of_the_one_table() {
        for name in INDICES {
            let e = hil_engine::values::find(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(e.kind, hil_engine::values::Kind::Number, "{name}");
        }
    }

    #[test]
    fn lines_round_trip_through_quoting() {
        let f: Vec<String> = ["1", "a,b", "say \"hi\"", "", " x", "multi\nline"]
            .map(String::from)
            .to_vec();
        let l = line(&f);
        assert!(!l.contains('\n'));
        let back = fields(&l);
        assert_eq!(back[..5], f[..5]);
        assert_eq!(back[5], "multi line");
    }

    #[test]
    fn summary_rows_take_the_indices() {
        let mut s = Summary {
            distance_m: 0.25,
            ticks: 600,
            peak_torque_nm: [120.5, 30.0],
            log_sha256: "ab".into(),
            ..Summary::default()
        };
        s.tracking.hip_rms_m = 0.01;
        s.tracking.foot_rms_m = 0.02;
        let r = fields(&row_of_summary(7, &["wg".into()], &s));
        let h = fields(&header(&["locomotion.gait".into()]));
        assert_eq!(r.len(), h.len());
        let col = |n: &str| r[h.iter().position(|x| x == n).unwrap()].clone();
        assert_eq!(col("point"), "7");
        assert_eq!(col("tracking.foot_rms_m"), "0.02");
        assert_eq!(col("peak_torque_nm[0]"), "120.5");
        assert_eq!(col("ticks"), "600");
        assert_eq!(col("mean_abs_power_w"), "");
        assert_eq!(col("status"), "completed");
    }

    #[test]
    fn conflicting_duplicates_are_refused() {
        let mut t = Table::default();
        t.insert(3, "3,a".into(), "x").unwrap();
        t.insert(3, "3,a".into(), "y").unwrap();
        assert!(t.insert(3, "3,b".into(), "z").is_err());
    }
}
