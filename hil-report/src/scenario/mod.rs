//! Scenarios: a firmware team's regression tests. A scenario file (TOML)
//! is a run configuration (any config key, faults, transport and mode)
//! plus a `[scenario]` section of expectations on the outcome: summary
//! values with bounds, faults expected on a leg within a tick window, and
//! signal checks over time windows of ticks.csv columns ([`expr`] is the
//! check language, docs/SCENARIOS.md the manual).
//!
//! [`load`] reads and validates a file (every check's names, columns,
//! legs and windows against the configured run, before anything runs);
//! [`Scenario::run`] runs it and evaluates every check into a [`Report`];
//! [`run_all`] runs many on threads; [`junit`] writes the JUnit XML report
//! that CI systems display.
//!
//! Default expectations, unless the scenario says otherwise: the run ends
//! `completed`, or `faulted` when faults are injected or `run.expect_faults`
//! is set (any check on `status` replaces this); and with that default
//! faulted ending, no leg fault (`fault_count == 0`; any `fault ...` check,
//! a `problem leg_fault` check or a check on `fault_count` or `problems`
//! replaces it).

// ScenarioError names the file, the key, the value and what is allowed by
// value; with Windows' larger PathBuf it passes clippy's 128-byte mark. It
// is returned once per scenario file loaded, never in a loop, so its size
// costs nothing.
#![allow(clippy::result_large_err)]

mod eval;
pub mod expr;
pub mod junit;
pub use hil_engine::values;

pub use expr::Check;
use hil_engine::config::{self, ConfigError, Mode, RunConfig, TransportKind};
use hil_engine::run::RunOptions;
use hil_engine::summary::{Status, Summary};
use hil_engine::HilError;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use toml::{Table, Value};

/// The keys of `[scenario]`.
pub const KEYS: &[(&str, &str)] = &[
    ("description", "what the scenario shows (text)"),
    (
        "base",
        "a config file the scenario starts from, relative to the scenario file (its own sections override it)",
    ),
    ("expect", "the checks: a list of texts, one check each"),
];

/// What is wrong with a scenario file. Every variant names the file.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioError {
    /// The file (or a folder given) cannot be read, or is not TOML.
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A key of `[scenario]` (or one check of `expect`) that is wrong.
    Key {
        /// The file.
        path: PathBuf,
        /// The key (`scenario.expect[2]`).
        key: String,
        /// The value as given.
        value: String,
        /// What is wrong with it.
        reason: String,
        /// What is allowed.
        allowed: String,
    },
    /// Several checks of `expect` that are wrong, each a [`ScenarioError::Key`].
    Checks {
        /// The file.
        path: PathBuf,
        /// Each bad check.
        errors: Vec<ScenarioError>,
    },
    /// The run configuration of the file is wrong.
    Config {
        /// The file.
        path: PathBuf,
        /// The configuration error (key, value, allowed).
        error: ConfigError,
    },
    /// Two scenario files of one name (their run folders would collide).
    Duplicate {
        /// The name (the file's stem).
        name: String,
        /// The first file.
        first: PathBuf,
        /// The second file.
        second: PathBuf,
    },
    /// A folder given holds no scenario file.
    Empty {
        /// The folder.
        path: PathBuf,
    },
}

impl ScenarioError {
    /// The file or folder concerned.
    pub fn path(&self) -> &Path {
        match self {
            Self::File { path, .. }
            | Self::Key { path, .. }
            | Self::Config { path, .. }
            | Self::Checks { path, .. }
            | Self::Empty { path } => path,
            Self::Duplicate { second, .. } => second,
        }
    }

    /// The exit status of a bad scenario file: 2, as for a bad config.
    pub fn exit_code(&self) -> i32 {
        2
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::File { path, reason } => write!(f, "{}: {reason}", path.display()),
            Self::Key {
                path,
                key,
                value,
                reason,
                allowed,
            } => write!(
                f,
                "{}: {key} = {value}: {reason}; allowed: {allowed}",
                path.display()
            ),
            Self::Checks { path, errors } => {
                let shown = path.display().to_string();
                write!(f, "{shown}: {} bad checks:", errors.len())?;
                errors.iter().try_for_each(|e| {
                    let text = e.to_string();
                    let text = text.strip_prefix(&format!("{shown}: ")).unwrap_or(&text);
                    write!(f, "\n  {text}")
                })
            }
            Self::Config { path, error } => write!(f, "{}: {error}", path.display()),
            Self::Duplicate {
                name,
                first,
                second,
            } => write!(
                f,
                "{}: a second scenario named {name:?} (the first is {}); each scenario's run folder is named after its file, so the names must differ",
                second.display(),
                first.display()
            ),
            Self::Empty { path } => write!(
                f,
                "{}: no scenario files (*.toml) in this folder",
                path.display()
            ),
        }
    }
}

impl std::error::Error for ScenarioError {}

impl From<ScenarioError> for HilError {
    fn from(e: ScenarioError) -> Self {
        HilError::BadInput(e.to_string())
    }
}

/// One check of a scenario, as written or by default.
#[derive(Debug, Clone, PartialEq)]
pub struct Expectation {
    /// The check's text (a default one's with ` (default)`).
    pub text: String,
    /// The parsed check.
    pub check: Check,
    /// Not written in the file: one of the defaults.
    pub implicit: bool,
}

/// A loaded, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Its name: the file's stem (`sand-loss` for `scenarios/sand-loss.toml`).
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// `scenario.description`.
    pub description: String,
    /// The run configuration.
    pub config: RunConfig,
    /// The checks, written ones first, then the defaults that apply.
    pub expectations: Vec<Expectation>,
}

pub use hil_engine::values::{short_number, Measured};

/// One check's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckResult {
    /// The check's text, as written (the JUnit test case's name).
    pub check: String,
    /// What is measured: the check without its test (`distance_m`,
    /// `max(abs(leg*_tau1)) for t in [1, 3)`).
    pub subject: String,
    /// A default check, not written in the file.
    pub implicit: bool,
    /// What was expected (`>= 2.9`, `in [1, 3)`, `completed`).
    pub expected: String,
    /// What was measured.
    pub measured: Measured,
    /// Where it was measured (`leg 2 at t = 1.2345 s`), if that says more.
    pub detail: Option<String>,
    /// Whether the check passed.
    pub passed: bool,
}

impl CheckResult {
    /// `expected >= 2.9, measured 2.1 (leg 2 at t = 1.2 s)`: the failure message.
    pub fn message(&self) -> String {
        let detail = self
            .detail
            .as_ref()
            .map_or(String::new(), |d| format!(" ({d})"));
        format!(
            "expected {}, measured {}{detail}",
            self.expected, self.measured
        )
    }
}

/// A scenario's run and its checks.
#[derive(Debug, Clone)]
pub struct Report {
    /// The scenario's name.
    pub name: String,
    /// The scenario file.
    pub file: PathBuf,
    /// The run folder (removed after a pass by [`run_all`] unless asked to keep it).
    pub dir: PathBuf,
    /// Whether the run folder is still there.
    pub kept: bool,
    /// The run's summary (as in summary.json): `status`, `problems`, every figure.
    pub summary: Summary,
    /// Why the run failed or stopped, if it did.
    pub failure: Option<String>,
    /// Wall time of the run and its evaluation [s].
    pub wall_time_s: f64,
    /// Every check, in the scenario's order.
    pub results: Vec<CheckResult>,
}

impl Report {
    /// Every check passed.
    pub fn passed(&self) -> bool {
        self.results.iter().all(|r| r.passed)
    }

    /// The checks that failed.
    pub fn failures(&self) -> impl Iterator<Item = &CheckResult> {
        self.results.iter().filter(|r| !r.passed)
    }

    /// The result of the check written `text`.
    pub fn result(&self, text: &str) -> Option<&CheckResult> {
        self.results.iter().find(|r| r.check == text)
    }

    /// A plain table of every check: check, expected, measured, result.
    pub fn table(&self) -> String {
        let rows: Vec<[String; 4]> = self
            .results
            .iter()
            .map(|r| {
                [
                    r.check.clone(),
                    r.expected.clone(),
                    r.measured.short(),
                    if r.passed { "pass" } else { "FAIL" }.to_string(),
                ]
            })
            .collect();
        let mut out = format!("scenario {} ({})\n", self.name, self.file.display());
        out += &format_table(&["check", "expected", "measured", "result"], &rows);
        out
    }

    /// Panics, with the table and every failed check's message, unless
    /// every check passed: the assertion of a `cargo test`.
    #[track_caller]
    pub fn assert_passed(&self) {
        if self.passed() {
            return;
        }
        let failed: Vec<String> = self
            .failures()
            .map(|r| format!("  {}: {}", r.check, r.message()))
            .collect();
        panic!(
            "scenario {} failed {} of {} checks:\n{}\n{}run folder: {}",
            self.name,
            failed.len(),
            self.results.len(),
            failed.join("\n"),
            self.table(),
            self.dir.display()
        );
    }
}

/// Formats rows under a header, columns padded to their widest cell.
pub fn format_table<const N: usize>(header: &[&str; N], rows: &[[String; N]]) -> String {
    let mut width = header.map(|h| h.chars().count());
    for r in rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        let mut s = String::new();
        for (i, (c, w)) in cells.iter().zip(width).enumerate() {
            if i + 1 == N {
                s += c;
            } else {
                s += &format!("{c:<w$}  ");
            }
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(header.to_vec());
    for r in rows {
        out += &line(r.iter().map(String::as_str).collect());
    }
    out
}

/// A scenario that could not be run, or a run that stopped before its logs.
#[derive(Debug)]
pub struct NotRun {
    /// The scenario's name.
    pub name: String,
    /// The scenario file.
    pub file: PathBuf,
    /// Its checks' texts (each reported as not evaluated).
    pub checks: Vec<String>,
    /// Why it did not run.
    pub error: HilError,
}

/// What became of one scenario of [`run_all`].
#[derive(Debug)]
pub enum Outcome {
    /// It ran; its checks passed or failed.
    Ran(Box<Report>),
    /// It could not run (bad input for this machine, a transport that is
    /// not there, a run that failed before writing its logs).
    NotRun(NotRun),
}

impl Outcome {
    /// The scenario's name.
    pub fn name(&self) -> &str {
        match self {
            Outcome::Ran(r) => &r.name,
            Outcome::NotRun(n) => &n.name,
        }
    }
}

fn key_error(
    path: &Path,
    key: &str,
    value: impl fmt::Display,
    reason: String,
    allowed: &str,
) -> ScenarioError {
    ScenarioError::Key {
        path: path.to_path_buf(),
        key: key.to_string(),
        value: value.to_string(),
        reason,
        allowed: allowed.to_string(),
    }
}

/// Reads and validates the scenario file at `path`.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::File {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    parse(&text, path)
}

/// Validates scenario text; `path` names it in errors, is where `base` is
/// found relative to, and gives the scenario its name (the stem).
pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    let file_err = |reason: String| ScenarioError::File {
        path: path.to_path_buf(),
        reason,
    };
    let mut doc: Table = text
        .parse()
        .map_err(|e: toml::de::Error| file_err(format!("not TOML: {e}")))?;
    let section = match doc.remove("scenario") {
        Some(Value::Table(t)) => t,
        Some(other) => {
            return Err(key_error(
                path,
                "scenario",
                other.type_str(),
                "must be a section".into(),
                "[scenario] with description, base and expect",
            ))
        }
        None => {
            return Err(key_error(
                path,
                "scenario",
                "(missing)",
                "a scenario file needs a [scenario] section with its checks".into(),
                "[scenario] with expect = [\"distance_m >= 2.9\", ...] (docs/SCENARIOS.md)",
            ))
        }
    };
    let known: Vec<&str> = KEYS.iter().map(|(k, _)| *k).collect();
    let allowed_keys = format!(
        "the keys of [scenario]: {}",
        KEYS.iter()
            .map(|(k, m)| format!("{k} ({m})"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for k in section.keys() {
        if !known.contains(&k.as_str()) {
            let hint = config::keys::closest(k, known.iter().copied())
                .map_or(String::new(), |s| format!(" (did you mean scenario.{s}?)"));
            return Err(key_error(
                path,
                &format!("scenario.{k}"),
                &section[k],
                format!("unknown key{hint}"),
                &allowed_keys,
            ));
        }
    }
    let text_key = |k: &str| -> Result<Option<String>, ScenarioError> {
        match section.get(k) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.clone())),
            Some(v) => Err(key_error(
                path,
                &format!("scenario.{k}"),
                v,
                format!("a {} is not a text", v.type_str()),
                "a text in quotes",
            )),
        }
    };
    let description = text_key("description")?.unwrap_or_default();
    if let Some(base) = text_key("base")? {
        let base_path = path.parent().unwrap_or(Path::new("")).join(&base);
        let mut merged = config::load_file(&base_path).map_err(|error| ScenarioError::Config {
            path: path.to_path_buf(),
            error,
        })?;
        overlay(&mut merged, doc);
        doc = merged;
    }
    let written: Vec<String> = match section.get("expect") {
        None => Vec::new(),
        Some(Value::Array(a)) => a
            .iter()
            .enumerate()
            .map(|(i, v)| match v {
                Value::String(s) => Ok(s.trim().to_string()),
                v => Err(key_error(
                    path,
                    &format!("scenario.expect[{i}]"),
                    v,
                    format!("a {} is not a check", v.type_str()),
                    "a check written as a text in quotes (docs/SCENARIOS.md)",
                )),
            })
            .collect::<Result<_, _>>()?,
        Some(v) => {
            return Err(key_error(
                path,
                "scenario.expect",
                v,
                format!("a {} is not a list of checks", v.type_str()),
                "a list of texts: expect = [\"distance_m >= 2.9\", \"fault_count == 0\"]",
            ))
        }
    };
    let cfg = config::build(doc).map_err(|error| ScenarioError::Config {
        path: path.to_path_buf(),
        error,
    })?;
    let shape = eval::Shape::of(&cfg);
    let mut expectations = Vec::new();
    // Every bad check is reported, not only the first.
    let mut errors = Vec::new();
    for (i, text) in written.iter().enumerate() {
        let key = format!("scenario.expect[{i}]");
        let bad = |reason: String| key_error(path, &key, format!("{text:?}"), reason, expr::FORMS);
        if written[..i].contains(text) {
            errors.push(bad(format!(
                "the same check as scenario.expect[{}]",
                written.iter().position(|w| w == text).unwrap_or(0)
            )));
            continue;
        }
        let check = match expr::parse(text) {
            Ok(c) => c,
            Err(reason) => {
                errors.push(bad(reason));
                continue;
            }
        };
        if let Err(reason) = shape.validate(&check) {
            errors.push(key_error(
                path,
                &key,
                format!("{text:?}"),
                reason,
                &shape.allowed(&check),
            ));
            continue;
        }
        expectations.push(Expectation {
            text: text.clone(),
            check,
            implicit: false,
        });
    }
    match errors.len() {
        0 => {}
        1 => return Err(errors.remove(0)),
        _ => {
            return Err(ScenarioError::Checks {
                path: path.to_path_buf(),
                errors,
            })
        }
    }
    let mentions = |f: &dyn Fn(&Check) -> bool| expectations.iter().any(|e| f(&e.check));
    let on_status = mentions(&|c| matches!(c, Check::Value { path, .. } if path == "status"));
    let on_faults = mentions(&|c| match c {
        Check::Fault { .. } => true,
        Check::Problem { kind, .. } => kind == "leg_fault",
        Check::Value { path, .. } => path == "fault_count" || path == "problems",
        _ => false,
    });
    let (status, why) = expected_status(&cfg);
    let word = status.name();
    if !on_status {
        expectations.push(Expectation {
            text: format!("status == {word} (default{why})"),
            check: expr::parse(&format!("status == {word}")).expect("the default check parses"),
            implicit: true,
        });
    }
    if !on_status && status == Status::Faulted && !on_faults {
        expectations.push(Expectation {
            text: "fault_count == 0 (default)".into(),
            check: expr::parse("fault_count == 0").expect("the default check parses"),
            implicit: true,
        });
    }
    Ok(Scenario {
        name: path
            .file_stem()
            .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned()),
        path: path.to_path_buf(),
        description,
        config: cfg,
        expectations,
    })
}

/// The default status of a run of `cfg` and why (the run's own notion of
/// expected faults: injected ones, or `run.expect_faults`).
fn expected_status(cfg: &RunConfig) -> (Status, &'static str) {
    match (cfg.faults.active(), cfg.run.expect_faults) {
        (true, _) => (Status::Faulted, ": faults are injected"),
        (false, true) => (Status::Faulted, ": run.expect_faults"),
        (false, false) => (Status::Completed, ""),
    }
}

/// Lays `top`'s sections over `base`'s, key by key (a non-table replaces).
fn overlay(base: &mut Table, top: Table) {
    for (k, v) in top {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(t)) => overlay(b, t),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// The scenario files of `paths`: files as given, folders searched
/// (recursively) for `*.toml`, in name order; each file once.
pub fn discover(paths: &[PathBuf]) -> Result<Vec<PathBuf>, ScenarioError> {
    let mut out: Vec<PathBuf> = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found = Vec::new();
            walk(p, &mut found).map_err(|e| ScenarioError::File {
                path: p.clone(),
                reason: e.to_string(),
            })?;
            if found.is_empty() {
                return Err(ScenarioError::Empty { path: p.clone() });
            }
            found.sort();
            out.extend(found);
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(ScenarioError::File {
                path: p.clone(),
                reason: "no such file or folder".into(),
            });
        }
    }
    let mut seen = std::collections::BTreeSet::new();
    out.retain(|p| seen.insert(std::fs::canonicalize(p).unwrap_or_else(|_| p.clone())));
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let p = entry?.path();
        if p.is_dir() {
            walk(&p, out)?;
        } else if p.extension().is_some_and(|e| e == "toml") {
            out.push(p);
        }
    }
    Ok(())
}

/// Loads every scenario of `paths` ([`discover`]): the scenarios, or every
/// file's error (nothing should run while one is bad).
pub fn load_all(paths: &[PathBuf]) -> Result<Vec<Scenario>, Vec<ScenarioError>> {
    let files = discover(paths).map_err(|e| vec![e])?;
    let mut ok: Vec<Scenario> = Vec::new();
    let mut bad = Vec::new();
    for f in &files {
        match load(f) {
            Ok(s) => match ok.iter().find(|o| o.name == s.name) {
                Some(first) => bad.push(ScenarioError::Duplicate {
                    name: s.name.clone(),
                    first: first.path.clone(),
                    second: s.path.clone(),
                }),
                None => ok.push(s),
            },
            Err(e) => bad.push(e),
        }
    }
    if bad.is_empty() {
        Ok(ok)
    } else {
        Err(bad)
    }
}

impl Scenario {
    /// Loads the file at `path` ([`load`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        load(path.as_ref())
    }

    /// Parses scenario text named `name` (for a test that writes its
    /// scenario inline); `base` is found relative to the current folder.
    pub fn from_text(name: &str, text: &str) -> Result<Self, ScenarioError> {
        parse(text, Path::new(&format!("{name}.toml")))
    }

    /// Runs the scenario into the run folder `dir` (a new or empty folder,
    /// or an earlier run's, whose files are replaced) through the engine's
    /// [`hil_engine::run::run`], and evaluates its checks. An error: it could not
    /// run (bad input for this machine, a missing transport, a failure
    /// before the logs were written); a run that failed, faulted or stopped
    /// later is a report whose checks say so.
    pub fn run(&self, dir: impl AsRef<Path>) -> Result<Report, HilError> {
        self.run_with(&RunOptions {
            out: dir.as_ref().to_path_buf(),
            spawn_controllers: true,
            ..RunOptions::default()
        })
    }

    /// [`Scenario::run`] with the engine's run options (`opts.out` is the run folder).
    pub fn run_with(&self, opts: &RunOptions) -> Result<Report, HilError> {
        let started = std::time::Instant::now();
        // The same check the run makes first, said in the scenario's terms.
        hil_engine::run::check_transport(&self.config.run.transport).map_err(|e| {
            let why = match e {
                HilError::BadInput(m) => m,
                e => e.to_string(),
            };
            HilError::BadInput(format!(
                "{}: run.transport = {:?} cannot be used on this machine ({why}); allowed: inproc or pty (every machine has them), or a serial device or CAN interface this machine has (`hil doctor` lists them)",
                self.path.display(),
                self.transport()
            ))
        })?;
        let outcome = hil_engine::run::run(&self.config, opts)?;
        // A faulted ending is the status checks' to judge, not a failure.
        let failure = match outcome.failure {
            None | Some(HilError::Faulted(_)) => None,
            Some(e) => Some(e.to_string()),
        };
        let mut report = self.evaluate(&opts.out, &outcome.summary, failure);
        report.wall_time_s = started.elapsed().as_secs_f64();
        Ok(report)
    }

    /// Evaluates the checks on a finished run: its folder (for ticks.csv)
    /// and summary; `failure` is the run's failure, if any.
    pub fn evaluate(&self, dir: &Path, summary: &Summary, failure: Option<String>) -> Report {
        let failure = failure.or_else(|| summary.failure.clone());
        let results = eval::evaluate(self, dir, summary, failure.as_deref());
        Report {
            name: self.name.clone(),
            file: self.path.clone(),
            dir: dir.to_path_buf(),
            kept: true,
            summary: summary.clone(),
            failure,
            wall_time_s: 0.0,
            results,
        }
    }

    /// Runs in lockstep: safe to run beside others (a real-time run is not).
    pub fn is_lockstep(&self) -> bool {
        self.config.run.mode == Mode::Lockstep
    }

    /// Whether faults are injected (`[faults]`).
    pub fn injects_faults(&self) -> bool {
        self.config.faults.active()
    }

    /// The status the run is expected to end with unless a check says
    /// otherwise: faulted when faults are injected or `run.expect_faults`
    /// is set, else completed.
    pub fn default_status(&self) -> Status {
        expected_status(&self.config).0
    }

    /// The transport's name.
    pub fn transport(&self) -> String {
        self.config.run.transport.name()
    }

    /// The qemu transport runs the firmware on an emulator.
    pub fn is_emulated(&self) -> bool {
        self.config.run.transport == TransportKind::Qemu
    }
}

/// Told of each scenario of [`run_all`] as it finishes.
pub type OnDone = Arc<dyn Fn(&Outcome) + Send + Sync>;

/// How [`run_all`] runs scenarios.
#[derive(Clone, Default)]
pub struct SuiteOptions {
    /// The folder of the run folders (one per scenario, named after it).
    pub out: PathBuf,
    /// Lockstep scenarios run at once (0: the machine's cores). Real-time
    /// scenarios run one at a time after them, alone on the machine.
    pub jobs: usize,
    /// Keep the run folders of scenarios whose checks all passed (by
    /// default only failures keep theirs).
    pub keep_passed: bool,
    /// The `hil` executable that serves the controllers over pty and CAN
    /// (default: this one).
    pub controller_exe: Option<PathBuf>,
    /// Set from outside (Ctrl-C): runs stop at the next tick, scenarios not
    /// started are not run.
    pub stop: Option<Arc<AtomicBool>>,
    /// Told of each scenario as it finishes.
    pub on_done: Option<OnDone>,
}

/// Runs every scenario (lockstep ones in parallel on `opts.jobs` threads,
/// then real-time ones one at a time) and evaluates them; the outcomes
/// come back in the scenarios' order.
pub fn run_all(scenarios: &[Scenario], opts: &SuiteOptions) -> Vec<Outcome> {
    let jobs = match opts.jobs {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let slots: Vec<Mutex<Option<Outcome>>> = scenarios.iter().map(|_| Mutex::new(None)).collect();
    let run_one = |i: usize| {
        let outcome = run_in_suite(&scenarios[i], opts);
        if let Some(f) = &opts.on_done {
            f(&outcome);
        }
        *slots[i].lock().unwrap_or_else(|p| p.into_inner()) = Some(outcome);
    };
    let lockstep: Vec<usize> = (0..scenarios.len())
        .filter(|&i| scenarios[i].is_lockstep())
        .collect();
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..jobs.min(lockstep.len()) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = lockstep.get(k) else { break };
                run_one(i);
            });
        }
    });
    for i in (0..scenarios.len()).filter(|&i| !scenarios[i].is_lockstep()) {
        run_one(i);
    }
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|p| p.into_inner())
                .expect("every scenario ran")
        })
        .collect()
}

fn run_in_suite(s: &Scenario, opts: &SuiteOptions) -> Outcome {
    let not_run = |error: HilError| {
        Outcome::NotRun(NotRun {
            name: s.name.clone(),
            file: s.path.clone(),
            checks: s.expectations.iter().map(|e| e.text.clone()).collect(),
            error,
        })
    };
    if opts
        .stop
        .as_ref()
        .is_some_and(|f| f.load(Ordering::Relaxed))
    {
        return not_run(HilError::RunFailed("interrupted before it started".into()));
    }
    let dir = opts.out.join(&s.name);
    let run_opts = RunOptions {
        out: dir.clone(),
        stop: opts.stop.clone(),
        spawn_controllers: true,
        controller_exe: opts.controller_exe.clone(),
        ..RunOptions::default()
    };
    match s.run_with(&run_opts) {
        Ok(mut r) => {
            if r.passed() && !opts.keep_passed && std::fs::remove_dir_all(&dir).is_ok() {
                r.kept = false;
            }
            Outcome::Ran(Box::new(r))
        }
        Err(e) => not_run(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(short_number(2.986234567), "2.98623");
        assert_eq!(short_number(312.45678), "312.457");
        assert_eq!(short_number(0.0231457891), "0.0231458");
        assert_eq!(short_number(17.0), "17");
        assert_eq!(short_number(-0.5), "-0.5");
        assert_eq!(short_number(1.5e-7), "1.50000e-7");
        assert_eq!(short_number(f64::NAN), "NaN");
    }
}
