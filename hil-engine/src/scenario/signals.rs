//! Reads back the few ticks.csv columns a scenario's signal checks name
//! (and the time column `t`), nothing else: the engine keeps no general
//! reader of its own logs (hil-report's `Ticks` is that), so this one
//! parses only the cells it needs.
//!
//! An incomplete last line (no newline: a run stopped while writing) is
//! ignored; any malformed complete line is an error.

use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::Path;

/// The columns read, by name, each one value per row.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// The time column t [s].
    pub t: Vec<f64>,
    /// The columns asked for.
    pub cols: BTreeMap<String, Vec<f64>>,
}

/// Reads `t` and `names` from the ticks.csv at `path`.
pub fn read(path: &Path, names: &[String]) -> Result<Columns, String> {
    let f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    from_reader(std::io::BufReader::with_capacity(1 << 20, f), names)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads `t` and `names` from CSV text.
pub fn from_reader(mut r: impl BufRead, names: &[String]) -> Result<Columns, String> {
    let mut line = String::new();
    r.read_line(&mut line).map_err(|e| e.to_string())?;
    if !line.ends_with('\n') {
        return Err("no header row".into());
    }
    let header: Vec<&str> = line.trim_end().split(',').collect();
    let index = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("no column {name:?}"))
    };
    let t_at = index("t")?;
    // (cell index, slot): slot 0 is t, slot i + 1 is names[i].
    let mut wanted: Vec<(usize, usize)> = vec![(t_at, 0)];
    for (i, n) in names.iter().enumerate() {
        wanted.push((index(n)?, i + 1));
    }
    wanted.sort_unstable();
    let width = header.len();
    let mut data: Vec<Vec<f64>> = vec![Vec::new(); names.len() + 1];
    let mut row: Vec<f64> = vec![0.0; names.len() + 1];
    let mut number = 1usize;
    let mut pending: Option<String> = None;
    loop {
        line.clear();
        if r.read_line(&mut line).map_err(|e| e.to_string())? == 0 {
            break;
        }
        number += 1;
        if let Some(e) = pending.take() {
            return Err(e);
        }
        if !line.ends_with('\n') {
            break; // the incomplete last line of a stopped run
        }
        let text = line.trim_end();
        if text.is_empty() {
            continue;
        }
        match parse_row(text, width, &wanted, &mut row) {
            Ok(()) => data.iter_mut().zip(&row).for_each(|(c, &v)| c.push(v)),
            Err(why) => pending = Some(format!("line {number}: {why}")),
        }
    }
    if let Some(e) = pending {
        return Err(e);
    }
    let t = std::mem::take(&mut data[0]);
    let cols = names
        .iter()
        .cloned()
        .zip(data.into_iter().skip(1))
        .collect();
    Ok(Columns { t, cols })
}

/// Parses the wanted cells of one row (`wanted` sorted by cell index).
fn parse_row(
    text: &str,
    width: usize,
    wanted: &[(usize, usize)],
    row: &mut [f64],
) -> Result<(), String> {
    let mut next = 0;
    let mut cells = 0;
    for (i, cell) in text.split(',').enumerate() {
        cells += 1;
        while next < wanted.len() && wanted[next].0 == i {
            row[wanted[next].1] = cell
                .parse::<f64>()
                .map_err(|_| format!("cell {} is not a number: {cell:?}", i + 1))?;
            next += 1;
        }
    }
    if cells != width {
        return Err(format!("{cells} cells for {width} columns"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_only_what_is_asked_and_ignores_a_cut_last_line() {
        let text = "t,a,b,c\n0,1,x,3\n0.5,4,y,6\n1,7,z";
        let c = from_reader(text.as_bytes(), &["c".into(), "a".into()]).unwrap();
        assert_eq!(c.t, vec![0.0, 0.5]);
        assert_eq!(c.cols["a"], vec![1.0, 4.0]);
        assert_eq!(c.cols["c"], vec![3.0, 6.0]);
        let e = from_reader(text.as_bytes(), &["d".into()]).unwrap_err();
        assert!(e.contains("no column \"d\""), "{e}");
        let e = from_reader("t,a\n0,1\nq,2\n1,3\n".as_bytes(), &["a".into()]).unwrap_err();
        assert!(e.contains("line 3"), "{e}");
        let e = from_reader("t,a\n0,1,2\n1,3\n".as_bytes(), &["a".into()]).unwrap_err();
        assert!(e.contains("3 cells for 2 columns"), "{e}");
    }
}
