//! `hil test PATH...`: runs scenario files (a run configuration plus
//! expectations, docs/SCENARIOS.md), prints a table of every check and a
//! one-line summary, writes a JUnit XML report (`--junit`).
//!
//! Exit status: 0 every check passed; 1 a check failed (or a run failed
//! before it wrote its logs); 2 a scenario file is bad (nothing runs) or a
//! scenario cannot run on this machine (a transport that is not there);
//! 130 stopped by Ctrl-C.

use hil_engine::HilError;
use hil_report::scenario::{self, junit, Outcome, SuiteOptions};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Flags of `hil test`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Scenario files, or folders searched (recursively) for *.toml.
    #[arg(value_name = "PATH", required = true)]
    pub paths: Vec<PathBuf>,
    /// Write a JUnit XML report here (one testsuite per scenario, one testcase per check).
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Folder of the scenarios' run folders (one per scenario, named after its file; kept for failures).
    #[arg(short, long, value_name = "DIR", default_value = "hil-test")]
    pub out: PathBuf,
    /// Keep the run folders of passing scenarios too.
    #[arg(long)]
    pub keep: bool,
    /// Lockstep scenarios run at once (default: the machine's cores); real-time ones run alone, after them.
    #[arg(short, long, value_name = "N")]
    pub jobs: Option<usize>,
}

fn write_junit(path: &Path, xml: &str) -> Result<(), HilError> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| HilError::io(format!("creating {}", parent.display()), e))?;
    }
    std::fs::write(path, xml).map_err(|e| HilError::io(path.display().to_string(), e))
}

/// `hil test`.
pub fn run(args: &Args) -> Result<(), HilError> {
    if args.jobs == Some(0) {
        return Err(HilError::BadInput("--jobs 0: at least one".into()));
    }
    if let Some(j) = &args.junit {
        // Before any scenario runs, not after all of them.
        super::out_file("--junit", j)?;
    }
    let started = Instant::now();
    let scenarios = match scenario::load_all(&args.paths) {
        Ok(s) => s,
        Err(bad) => {
            for e in &bad {
                eprintln!("hil test: {e}");
            }
            if let Some(j) = &args.junit {
                write_junit(j, &junit::bad_files(&bad))?;
                eprintln!("hil test: JUnit report (the bad files) in {}", j.display());
            }
            return Err(HilError::BadInput(format!(
                "{} bad scenario file{}; nothing ran",
                bad.len(),
                if bad.len() == 1 { "" } else { "s" }
            )));
        }
    };
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let checks: usize = scenarios.iter().map(|s| s.expectations.len()).sum();
    eprintln!(
        "hil test: {} scenario{}, {checks} checks, {jobs} at a time; run folders in {}",
        scenarios.len(),
        if scenarios.len() == 1 { "" } else { "s" },
        args.out.display()
    );
    let on_done: scenario::OnDone = Arc::new(|o: &Outcome| match o {
        Outcome::Ran(r) if r.passed() => eprintln!(
            "  pass  {} ({} checks, {:.1} s)",
            r.name,
            r.results.len(),
            r.wall_time_s
        ),
        Outcome::Ran(r) => eprintln!(
            "  FAIL  {}: {} of {} checks failed; run folder {}",
            r.name,
            r.failures().count(),
            r.results.len(),
            r.dir.display()
        ),
        Outcome::NotRun(n) => eprintln!(
            "  ERROR {}: could not run: {}",
            n.name,
            not_run_reason(&n.file, &n.error)
        ),
    });
    let stop = crate::interrupt::flag();
    let outcomes = scenario::run_all(
        &scenarios,
        &SuiteOptions {
            out: args.out.clone(),
            jobs,
            keep_passed: args.keep,
            controller_exe: None,
            stop: Some(stop.clone()),
            on_done: Some(on_done),
        },
    );
    let wall = started.elapsed().as_secs_f64();
    print_table(&outcomes);
    if let Some(j) = &args.junit {
        write_junit(j, &junit::report(&outcomes, wall))?;
    }
    let mut passed = 0;
    let mut failed = 0;
    let mut not_run = 0;
    let mut failed_scenarios = 0;
    let mut errors: Vec<(&Path, &HilError)> = Vec::new();
    for o in &outcomes {
        match o {
            Outcome::Ran(r) => {
                let f = r.failures().count();
                failed += f;
                passed += r.results.len() - f;
                failed_scenarios += usize::from(f > 0);
            }
            Outcome::NotRun(n) => {
                not_run += n.checks.len();
                errors.push((&n.file, &n.error));
            }
        }
    }
    say!(
        "hil test: {passed} passed, {failed} failed, {not_run} not run; {} scenario{} ({failed_scenarios} failed, {} could not run) in {wall:.1} s{}",
        outcomes.len(),
        if outcomes.len() == 1 { "" } else { "s" },
        errors.len(),
        args.junit
            .as_ref()
            .map_or(String::new(), |j| format!("; JUnit report {}", j.display()))
    );
    if stop.load(std::sync::atomic::Ordering::Relaxed) {
        return Err(HilError::Stopped(format!(
            "hil test was interrupted; {passed} checks passed, {failed} failed, {not_run} not run"
        )));
    }
    if let Some((file, e)) = errors.iter().find(|(_, e)| e.exit_code() == 2) {
        return Err(HilError::BadInput(format!(
            "{} scenario{} could not run; {}",
            errors.len(),
            if errors.len() == 1 { "" } else { "s" },
            not_run_reason(file, e)
        )));
    }
    if failed > 0 || !errors.is_empty() {
        return Err(HilError::RunFailed(format!(
            "{failed} of {} checks failed{}",
            passed + failed + not_run,
            if errors.is_empty() {
                String::new()
            } else {
                format!(", {} scenarios could not run", errors.len())
            }
        )));
    }
    Ok(())
}

/// Why a scenario could not run, naming its file once.
fn not_run_reason(file: &Path, e: &HilError) -> String {
    let why = match e {
        HilError::BadInput(m) => m.clone(),
        e => e.to_string(),
    };
    let shown = file.display().to_string();
    if why.contains(&shown) {
        why
    } else {
        format!("{shown}: {why}")
    }
}

fn print_table(outcomes: &[Outcome]) {
    let mut rows: Vec<[String; 5]> = Vec::new();
    for o in outcomes {
        match o {
            Outcome::Ran(r) => {
                for c in &r.results {
                    let mut measured = c.measured.short();
                    if let (false, Some(d)) = (c.passed, &c.detail) {
                        measured = format!("{measured} ({d})");
                    }
                    rows.push([
                        r.name.clone(),
                        c.check.clone(),
                        c.expected.clone(),
                        measured,
                        if c.passed { "pass" } else { "FAIL" }.into(),
                    ]);
                }
            }
            Outcome::NotRun(n) => {
                for c in &n.checks {
                    rows.push([
                        n.name.clone(),
                        c.clone(),
                        "-".into(),
                        "not run".into(),
                        "ERROR".into(),
                    ]);
                }
            }
        }
    }
    let text = scenario::format_table(
        &["scenario", "check", "expected", "measured", "result"],
        &rows,
    );
    say!("{}", text.trim_end());
}
