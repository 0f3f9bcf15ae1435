//! The run folder (`--out`): checked before anything runs, cleared of the
//! files a previous run left, and marked as a run folder with what made it
//! (`run.json`: version, command line, start time).

use crate::error::HilError;
use std::path::Path;

/// The files and folders a run writes into its folder; a new run removes
/// them first, so no file of an older run sits beside a new summary.
pub const OWNED: &[&str] = &[
    "run.json",
    "config.toml",
    "resolved.toml",
    "summary.json",
    "ticks.csv",
    "ticks.schema.json",
    "run.mcap",
    "plant.csv",
    "plant.schema.json",
    "actuators.csv",
    "bus.log",
    "faults.csv",
    "controller.log",
    "qemu.log",
    "viewer.html",
    "plots",
];

/// The file that marks a folder as a run folder.
pub const MARKER: &str = "run.json";

/// What the folder held before this run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prepared {
    /// It did not exist: this run created it (and removes it if the run
    /// cannot start).
    Created,
    /// It existed (empty, an earlier run's folder, or forced).
    Reused,
}

/// Refuses, without touching anything, an `out` that [`prepare`] would
/// refuse for what it is: a file, or a non-empty folder that is not a run
/// folder (unless `force`). A caller may ask before it says anything of
/// the run.
pub fn check(out: &Path, force: bool) -> Result<(), HilError> {
    let shown = out.display();
    match std::fs::metadata(out) {
        Ok(m) if !m.is_dir() => Err(HilError::BadInput(format!(
            "--out {shown}: is a file, not a folder"
        ))),
        Ok(_) => {
            let entries: Vec<String> = std::fs::read_dir(out)
                .map_err(|e| HilError::BadInput(format!("--out {shown}: cannot be read: {e}")))?
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            let is_run = entries.iter().any(|e| e == MARKER || e == "summary.json");
            if !entries.is_empty() && !is_run && !force {
                let mut shown_entries = entries.clone();
                shown_entries.sort();
                shown_entries.truncate(5);
                return Err(HilError::BadInput(format!(
                    "--out {shown}: not empty ({}{}) and not a run folder; choose another folder or pass --force",
                    shown_entries.join(", "),
                    if entries.len() > 5 { ", ..." } else { "" }
                )));
            }
            Ok(())
        }
        Err(_) => Ok(()),
    }
}

/// Checks `out` and makes it ready: refuses a file, a folder that cannot be
/// written, and a non-empty folder that is not a run folder (unless
/// `force`); removes the files an earlier run left. Exit status 2 on
/// refusal, and nothing is left behind.
pub fn prepare(out: &Path, force: bool) -> Result<Prepared, HilError> {
    let shown = out.display();
    check(out, force)?;
    let created = if out.is_dir() {
        false
    } else {
        std::fs::create_dir_all(out)
            .map_err(|e| HilError::BadInput(format!("--out {shown}: cannot be created: {e}")))?;
        true
    };
    // Writable? (A read-only folder fails here, not half-way through the run.)
    let probe = out.join(".hil-write-test");
    if let Err(e) = std::fs::write(&probe, b"") {
        if created {
            let _ = std::fs::remove_dir_all(out);
        }
        return Err(HilError::BadInput(format!(
            "--out {shown}: cannot be written: {e}"
        )));
    }
    let _ = std::fs::remove_file(&probe);
    for name in OWNED {
        let p = out.join(name);
        let gone = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else if p.exists() {
            std::fs::remove_file(&p)
        } else {
            Ok(())
        };
        gone.map_err(|e| HilError::io(format!("removing the earlier run's {}", p.display()), e))?;
    }
    Ok(if created {
        Prepared::Created
    } else {
        Prepared::Reused
    })
}

/// Undoes [`prepare`] for a run that could not start: a folder it created
/// is removed; a reused one keeps only what was there before (cleared).
pub fn abandon(out: &Path, prepared: Prepared) {
    if prepared == Prepared::Created {
        let _ = std::fs::remove_dir_all(out);
    } else {
        for name in OWNED {
            let p = out.join(name);
            let _ = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
        }
    }
}

/// Writes `run.json`: the version and source, the command line and the start time.
pub fn write_marker(out: &Path) -> Result<(), HilError> {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let v = serde_json::json!({
        "hil_version": env!("CARGO_PKG_VERSION"),
        "source": crate::source::get(),
        "command_line": std::env::args().collect::<Vec<_>>(),
        "start_time_utc": utc(now),
        "start_time_unix_s": now,
    });
    let path = out.join(MARKER);
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&v).expect("json") + "\n",
    )
    .map_err(|e| HilError::io(path.display().to_string(), e))
}

/// `YYYY-MM-DDTHH:MM:SS` of a Unix time in UTC, without zone (civil-from-days,
/// proleptic Gregorian; JUnit's `timestamp` form).
pub fn iso8601(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// `YYYY-MM-DDTHH:MM:SSZ` of a Unix time.
fn utc(secs: u64) -> String {
    format!("{}Z", iso8601(secs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_797_469_261), "2026-12-17T01:01:01Z");
    }

    #[test]
    fn a_run_folder_is_cleared_and_a_foreign_one_refused() {
        let base = std::env::temp_dir().join(format!("hil-rundir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        // Created fresh, then abandoned: nothing left.
        assert_eq!(prepare(&base, false).unwrap(), Prepared::Created);
        abandon(&base, Prepared::Created);
        assert!(!base.exists());
        // An earlier run's files are removed (an MIT run's actuators.csv
        // too); the user's own file stays.
        std::fs::create_dir_all(base.join("plots")).unwrap();
        std::fs::write(base.join("actuators.csv"), b"t\n").unwrap();
        for f in ["run.json", "faults.csv", "controller.log", "notes.txt"] {
            std::fs::write(base.join(f), "x").unwrap();
        }
        assert_eq!(prepare(&base, false).unwrap(), Prepared::Reused);
        assert!(!base.join("faults.csv").exists() && !base.join("plots").exists());
        assert!(!base.join("actuators.csv").exists());
        assert!(base.join("notes.txt").exists());
        // Not a run folder: refused, untouched, unless forced.
        std::fs::remove_file(base.join("run.json")).ok();
        let e = prepare(&base, false).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().contains("notes.txt"), "{e}");
        assert!(base.join("notes.txt").exists());
        assert_eq!(prepare(&base, true).unwrap(), Prepared::Reused);
        // A file is not a folder.
        let file = base.join("notes.txt");
        assert!(prepare(&file, false)
            .unwrap_err()
            .to_string()
            .contains("is a file"));
        std::fs::remove_dir_all(&base).unwrap();
    }
}
