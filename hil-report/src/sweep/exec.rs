//! Running a sweep: every point of this shard not yet done, in parallel over
//! the cores (rayon), each a full lockstep in-process run through
//! [`run::run`](hil_engine::run::run) in its own folder; each finished point's
//! row is written at once to `points/`, so an interrupted sweep resumes.

use super::axis::show;
use super::spec::{Shard, Sweep};
use super::table::{self, Table};
use hil_engine::run::{self, RunOptions};
use hil_engine::summary::Status;
use hil_engine::HilError;
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How to run a sweep.
#[derive(Clone)]
pub struct SweepOptions {
    /// Output folder: `sweep.csv`, `sweep.toml`, `points/`, `runs/`.
    pub out: PathBuf,
    /// The points this machine runs.
    pub shard: Shard,
    /// Worker threads (default: the machine's cores).
    pub jobs: Option<usize>,
    /// Keep each point's ticks.csv and bus.log (default: only summary.json and config.toml).
    pub keep_runs: bool,
    /// Called with (points done, points pending) after each point.
    pub progress: Option<Progress>,
    /// Set (by Ctrl-C) to stop: points running finish as `interrupted`.
    pub stop: Option<Arc<AtomicBool>>,
}

/// A progress callback: (points done, points pending).
pub type Progress = Arc<dyn Fn(usize, usize) + Send + Sync>;

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// Points of the whole sweep.
    pub total: usize,
    /// Points of this shard.
    pub in_shard: usize,
    /// Points run now.
    pub ran: usize,
    /// Points of this shard skipped because they were already done.
    pub skipped: usize,
    /// Rows of the table whose status is not `completed`.
    pub not_completed: usize,
    /// The table written.
    pub csv: PathBuf,
}

/// Why the parallel loop stopped early.
enum Stop {
    Interrupted(usize),
    Failed(HilError),
}

/// The file holding point `i`'s row.
fn row_file(out: &Path, i: usize) -> PathBuf {
    out.join("points").join(format!("{i:08}.csv"))
}

/// Runs the sweep's pending points of `opts.shard` and writes `sweep.csv`.
pub fn run_sweep(sweep: &Sweep, opts: &SweepOptions) -> Result<SweepReport, HilError> {
    check_points(sweep)?;
    let out = &opts.out;
    let points_dir = out.join("points");
    std::fs::create_dir_all(&points_dir)
        .map_err(|e| HilError::io(format!("creating {}", points_dir.display()), e))?;
    check_identity(sweep, out)?;
    let keys = sweep.key_names();
    let csv = out.join("sweep.csv");
    let mut done = load_done(&csv, &points_dir, &table::header(&keys))?;
    let total = sweep.len();
    let shard: Vec<usize> = (0..total).filter(|&i| opts.shard.owns(i)).collect();
    let pending: Vec<usize> = shard
        .iter()
        .copied()
        .filter(|i| !done.rows.contains_key(i))
        .collect();
    let jobs = opts
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| HilError::RunFailed(format!("starting {jobs} sweep threads: {e}")))?;
    let rows = Mutex::new(Vec::with_capacity(pending.len()));
    let finished = AtomicUsize::new(0);
    let result = pool.install(|| {
        pending.par_iter().try_for_each(|&i| {
            let row = run_point(sweep, i, opts)?;
            table::write_atomic(&row_file(out, i), &format!("{row}\n")).map_err(Stop::Failed)?;
            rows.lock()
                .map_err(|_| Stop::Failed(poisoned()))?
                .push((i, row));
            let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = &opts.progress {
                p(n, pending.len());
            }
            Ok(())
        })
    });
    let rows = rows.into_inner().map_err(|_| poisoned())?;
    let ran = rows.len();
    for (i, r) in rows {
        done.insert(i, r, "this sweep")?;
    }
    done.write(&csv)?;
    match result {
        Ok(()) => {}
        Err(Stop::Failed(e)) => return Err(e),
        Err(Stop::Interrupted(i)) => {
            return Err(HilError::Stopped(format!(
                "at point {i}; {ran} of {} pending points done and written to {}; run the same command again to resume",
                pending.len(),
                csv.display()
            )))
        }
    }
    let status_col = table::fields(&done.header)
        .iter()
        .position(|c| c == "status")
        .unwrap_or(0);
    let not_completed = done
        .rows
        .values()
        .filter(|r| table::fields(r).get(status_col).map(String::as_str) != Some("completed"))
        .count();
    Ok(SweepReport {
        total,
        in_shard: shard.len(),
        ran,
        skipped: shard.len() - pending.len(),
        not_completed,
        csv,
    })
}

fn poisoned() -> HilError {
    HilError::RunFailed("a sweep thread panicked while holding the results".into())
}

/// Writes `sweep.toml`, or refuses a folder that holds another sweep.
/// Every point's configuration is valid, or the sweep is refused before it
/// starts (exit status 2), naming the points and what is wrong with them.
/// (A point that is valid but cannot walk, such as an unreachable foot
/// target, is a row of its own.)
fn check_points(sweep: &Sweep) -> Result<(), HilError> {
    let mut bad = Vec::new();
    for i in 0..sweep.len() {
        if let Err(e) = sweep.doc(i).and_then(|d| Ok(hil_engine::config::build(d)?)) {
            let values: Vec<String> = sweep
                .key_names()
                .iter()
                .zip(sweep.values(i))
                .map(|(k, v)| format!("{k}={}", show(v)))
                .collect();
            bad.push(format!("point {i} ({}): {e}", values.join(" ")));
        }
    }
    if bad.is_empty() {
        return Ok(());
    }
    let n = bad.len();
    bad.truncate(5);
    Err(HilError::BadInput(format!(
        "{n} of {} sweep points have an invalid configuration; nothing ran:\n  {}{}",
        sweep.len(),
        bad.join("\n  "),
        if n > 5 { "\n  ..." } else { "" }
    )))
}

fn check_identity(sweep: &Sweep, out: &Path) -> Result<(), HilError> {
    let path = out.join("sweep.toml");
    let id = sweep.identity();
    match std::fs::read_to_string(&path) {
        Ok(old) if old == id => Ok(()),
        Ok(_) => Err(HilError::BadInput(format!(
            "{} holds a different sweep ({} differs); use another --out or remove the folder",
            out.display(),
            path.display()
        ))),
        Err(_) => table::write_atomic(&path, &id),
    }
}

/// The rows already done: those of an existing `sweep.csv` and of `points/`.
fn load_done(csv: &Path, points: &Path, header: &str) -> Result<Table, HilError> {
    let mut t = Table {
        header: header.to_string(),
        ..Table::default()
    };
    if csv.exists() {
        let old = Table::read(csv)?;
        if old.header != header {
            return Err(HilError::BadInput(format!(
                "{}: its columns are not this sweep's; use another --out",
                csv.display()
            )));
        }
        t = old;
    }
    let dir = std::fs::read_dir(points)
        .map_err(|e| HilError::io(format!("reading {}", points.display()), e))?;
    for e in dir.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(i) = name
            .strip_suffix(".csv")
            .and_then(|n| n.parse::<usize>().ok())
        else {
            continue;
        };
        let text = std::fs::read_to_string(e.path())
            .map_err(|err| HilError::io(e.path().display().to_string(), err))?;
        let row = text.trim_end_matches('\n');
        if table::point_of(row) == Some(i) {
            t.insert(i, row.to_string(), &e.path().display().to_string())?;
        }
    }
    Ok(t)
}

/// Runs point `i`; its row. A point that cannot run is a row, not an error.
fn run_point(sweep: &Sweep, i: usize, opts: &SweepOptions) -> Result<String, Stop> {
    let values: Vec<String> = sweep.values(i).into_iter().map(show).collect();
    let cfg = match sweep.doc(i).and_then(|d| Ok(hil_engine::config::build(d)?)) {
        Ok(c) => c,
        Err(e) => return Ok(table::row_of_error(i, &values, "invalid", &e.to_string())),
    };
    let dir = opts.out.join("runs").join(format!("{i:08}"));
    let ro = RunOptions {
        force: false,
        phases: false,
        extra_logs: Vec::new(),
        bus_profile: None,
        out: dir.clone(),
        progress: None,
        spawn_controllers: true,
        controller_exe: None,
        stop: opts.stop.clone(),
        notify: None,
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| run::run(&cfg, &ro)));
    if !opts.keep_runs {
        for f in ["ticks.csv", "run.mcap", "bus.log"] {
            let _ = std::fs::remove_file(dir.join(f));
        }
    }
    match outcome {
        Ok(Ok(o)) if o.summary.status == Status::Stopped => Err(Stop::Interrupted(i)),
        Ok(Ok(o)) => Ok(table::row_of_summary(i, &values, &o.summary)),
        Ok(Err(e)) => {
            let status = match e {
                HilError::BadInput(_) => "invalid",
                _ => "error",
            };
            Ok(table::row_of_error(i, &values, status, &e.to_string()))
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            Ok(table::row_of_error(i, &values, "panicked", &what))
        }
    }
}
