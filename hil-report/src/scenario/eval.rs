//! Checks against the configured run before it runs ([`Shape`]: do the
//! names, columns, legs and windows exist?) and against its outcome after
//! ([`evaluate`]: the typed summary's values, its problems and faults,
//! ticks.csv columns).

use super::expr::{Agg, Check, Cmp, Interval, Legs, Literal, Series, Test};
use super::{CheckResult, Measured, Scenario};
use crate::ticks::Ticks;
use hil_engine::config::{keys, Mode, RunConfig, TransportKind};
use hil_engine::log::columns;
use hil_engine::summary::{Status, Summary};
use hil_engine::values::{self, Kind, Only};
use std::path::Path;

/// The status words, from the typed [`Status`].
fn status_words() -> Vec<&'static str> {
    [
        Status::Completed,
        Status::Faulted,
        Status::Failed,
        Status::Stopped,
    ]
    .map(Status::name)
    .to_vec()
}

/// What a check may name in this run: the summary's values, ticks.csv's
/// columns, the legs, the duration.
pub struct Shape {
    legs: usize,
    duration_s: f64,
    ticks: u32,
    realtime: bool,
    faults: bool,
    qemu: bool,
}

impl Shape {
    /// The shape of `cfg`'s run.
    pub fn of(cfg: &RunConfig) -> Self {
        Self {
            legs: cfg.legs.len(),
            duration_s: cfg.run.duration_s,
            ticks: cfg.ticks(),
            realtime: cfg.run.mode == Mode::Realtime,
            faults: cfg.faults.active(),
            qemu: cfg.run.transport == TransportKind::Qemu,
        }
    }

    /// What the check may be, for an error about it.
    pub fn allowed(&self, check: &Check) -> String {
        match check {
            Check::Value { .. } => {
                "a summary value compared with a value of its kind (docs/SCENARIOS.md lists the values and says what each is)".into()
            }
            Check::Signal { .. } | Check::First { .. } => "a ticks.csv column of this run (`hil columns` lists them; legN_ with N a leg of the run, or leg*_ for all) and a time window inside the run".into(),
            Check::Fault { .. } => "fault [CODE] on leg N, N a leg of the run, in ticks [K0, K1] inside the run".into(),
            Check::Problem { .. } => "problem KIND [on leg N] [in ticks [K0, K1]], N a leg of the run, the ticks inside the run".into(),
        }
    }

    /// Whether the check names what exists in this run.
    pub fn validate(&self, check: &Check) -> Result<(), String> {
        match check {
            Check::Value { path, test } => self.value(path, test),
            Check::Signal { series, window, .. } | Check::First { series, window, .. } => {
                self.series(series)?;
                self.window(window.as_ref())
            }
            Check::Fault { leg, ticks, .. } => {
                self.leg(*leg)?;
                self.tick_window(ticks.as_ref())
            }
            Check::Problem { leg, ticks, .. } => {
                if let Some(l) = leg {
                    self.leg(*l)?;
                }
                self.tick_window(ticks.as_ref())
            }
        }
    }

    fn tick_window(&self, ticks: Option<&Interval>) -> Result<(), String> {
        match ticks {
            Some(i) if i.lo > f64::from(self.ticks) => Err(format!(
                "the tick window {i} starts after the run's last tick ({}; ticks are t * f_sc)",
                self.ticks
            )),
            _ => Ok(()),
        }
    }

    fn leg(&self, leg: u8) -> Result<(), String> {
        if usize::from(leg) > self.legs {
            return Err(format!(
                "leg {leg}: the run has {} legs (robot.legs)",
                self.legs
            ));
        }
        Ok(())
    }

    fn window(&self, w: Option<&Interval>) -> Result<(), String> {
        match w {
            Some(i) if i.lo >= self.duration_s => Err(format!(
                "the window t in {i} starts at or after the run's end ({} s, run.duration_s)",
                self.duration_s
            )),
            _ => Ok(()),
        }
    }

    fn series(&self, s: &Series) -> Result<(), String> {
        let known = || {
            let mut names: Vec<String> = columns::all(self.legs)
                .into_iter()
                .map(|(n, _)| n)
                .collect();
            names.extend(columns::LEG.iter().map(|c| format!("leg*_{}", c.name)));
            names
        };
        let hint = |given: &str| {
            let names = known();
            keys::closest(given, names.iter().map(String::as_str))
                .map_or(String::new(), |k| format!(" (did you mean {k}?)"))
        };
        match s.legs {
            Legs::Body => {
                let ok = columns::BODY
                    .iter()
                    .chain(columns::TAIL)
                    .any(|c| c.name == s.base);
                if !ok {
                    return Err(format!(
                        "no column {:?} in ticks.csv{}",
                        s.column,
                        hint(&s.column)
                    ));
                }
            }
            Legs::One(l) => {
                self.leg(l)?;
                if !columns::LEG.iter().any(|c| c.name == s.base) {
                    return Err(format!(
                        "no column {:?} in ticks.csv{}",
                        s.column,
                        hint(&s.column)
                    ));
                }
            }
            Legs::All => {
                if !columns::LEG.iter().any(|c| c.name == s.base) {
                    return Err(format!(
                        "no per-leg column {:?} in ticks.csv{}",
                        s.base,
                        hint(&s.column)
                    ));
                }
            }
        }
        Ok(())
    }

    fn value(&self, path: &str, test: &Test) -> Result<(), String> {
        let Some(v) = values::find(path) else {
            // A close name, else the list (not both: the list is long).
            let hint = keys::closest(path, values::VALUES.iter().map(|v| v.name)).map_or_else(
                || {
                    format!(
                        "; the values: {}",
                        values::VALUES
                            .iter()
                            .map(|v| v.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                },
                |s| format!(" (did you mean {s}?)"),
            );
            return Err(format!("no summary value {path}{hint}"));
        };
        let present = match v.only {
            Only::Always => true,
            Only::Realtime => self.realtime,
            Only::Faults => self.faults,
            Only::Qemu => self.qemu,
        };
        if !present {
            return Err(format!(
                "{path} is measured only in {}, and this scenario's run is not one",
                v.only.runs()
            ));
        }
        match (v.kind, test) {
            (Kind::Number, Test::Cmp(_, Literal::Number(_)) | Test::In(_)) => Ok(()),
            (Kind::Bool, Test::Cmp(_, Literal::Bool(_))) => Ok(()),
            (Kind::Word, Test::Cmp(_, Literal::Text(w))) => {
                let words = status_words();
                if path == "status" && !words.contains(&w.as_str()) {
                    return Err(format!(
                        "status {w:?}: a run's status is one of {}",
                        words.join(", ")
                    ));
                }
                Ok(())
            }
            (kind, t) => Err(format!(
                "{path} is {}: `{t}` does not compare with it",
                match kind {
                    Kind::Number => "a number",
                    Kind::Word => "a word",
                    Kind::Bool => "true or false",
                }
            )),
        }
    }
}

fn test_number(test: &Test, x: f64) -> bool {
    match test {
        Test::Cmp(op, Literal::Number(b)) => op.holds(x, *b),
        Test::In(i) => i.contains(x),
        Test::Cmp(..) => false,
    }
}

/// A summary value held to its test.
fn value_result(summary: &Summary, path: &str, test: &Test) -> (Measured, bool) {
    let Some(v) = values::find(path) else {
        return (Measured::Absent(format!("no summary value {path}")), false);
    };
    let m = (v.get)(summary);
    let ok = match (&m, test) {
        (Measured::Number(x), _) => test_number(test, *x),
        (Measured::Text(s), Test::Cmp(op, Literal::Text(w))) => (s == w) == (*op == Cmp::Eq),
        (Measured::Bool(b), Test::Cmp(op, Literal::Bool(w))) => (b == w) == (*op == Cmp::Eq),
        _ => false,
    };
    (m, ok)
}

/// The run's problems in a few words (`missing_commands at tick 2001 (leg 3); ...`).
fn problems_text(summary: &Summary) -> String {
    if summary.problems.is_empty() {
        return "no problems".into();
    }
    summary
        .problems
        .iter()
        .map(|p| {
            format!(
                "{} at tick {}{}",
                p.kind,
                p.tick,
                p.leg.map_or(String::new(), |l| format!(" (leg {l})"))
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// One series' values in a window, with the leg and time of each.
struct Samples<'a> {
    cols: &'a Ticks,
    series: &'a Series,
    rows: Vec<usize>,
    columns: Vec<(Option<u8>, String)>,
}

impl Samples<'_> {
    fn value(&self, x: f64) -> f64 {
        if self.series.abs {
            x.abs()
        } else {
            x
        }
    }

    /// (leg, row, value) in row order, legs in order within a row.
    fn iter(&self) -> impl Iterator<Item = (Option<u8>, usize, f64)> + '_ {
        self.rows.iter().flat_map(move |&r| {
            self.columns.iter().map(move |(leg, name)| {
                (
                    *leg,
                    r,
                    self.value(self.cols.col(name).map_or(f64::NAN, |c| c[r])),
                )
            })
        })
    }
}

fn place(leg: Option<u8>, t: f64) -> String {
    match leg {
        Some(l) => format!("leg {l} at t = {t} s"),
        None => format!("at t = {t} s"),
    }
}

fn aggregate(agg: Agg, s: &Samples<'_>) -> (Measured, Option<String>) {
    if s.rows.is_empty() {
        return (
            Measured::Absent("no rows of ticks.csv in the window".into()),
            None,
        );
    }
    match agg {
        Agg::Max | Agg::Min => {
            let mut best: Option<(Option<u8>, usize, f64)> = None;
            for (leg, r, x) in s.iter() {
                if x.is_nan() {
                    return (
                        Measured::Number(f64::NAN),
                        Some(format!("NaN {}", place(leg, s.cols.t()[r]))),
                    );
                }
                let better = match best {
                    None => true,
                    Some((_, _, b)) => (agg == Agg::Max && x > b) || (agg == Agg::Min && x < b),
                };
                if better {
                    best = Some((leg, r, x));
                }
            }
            let (leg, r, x) = best.expect("a window with rows has values");
            (Measured::Number(x), Some(place(leg, s.cols.t()[r])))
        }
        Agg::Mean | Agg::Rms => {
            let (mut sum, mut n) = (0.0f64, 0usize);
            for (_, _, x) in s.iter() {
                sum += if agg == Agg::Rms { x * x } else { x };
                n += 1;
            }
            let m = sum / n as f64;
            let v = if agg == Agg::Rms { m.sqrt() } else { m };
            (Measured::Number(v), Some(format!("{n} values")))
        }
    }
}

/// The rows whose time lies in the window (all rows without one).
fn rows_in(t: &[f64], window: Option<&Interval>) -> Vec<usize> {
    (0..t.len())
        .filter(|&r| window.is_none_or(|w| w.contains(t[r])))
        .collect()
}

fn window_text(w: Option<&Interval>) -> String {
    w.map_or(String::new(), |w| format!(" for t in {w}"))
}

/// Every check of `s` on its run in `dir` with `summary`.
pub fn evaluate(
    s: &Scenario,
    dir: &Path,
    summary: &Summary,
    failure: Option<&str>,
) -> Vec<CheckResult> {
    let legs = s.config.legs.len();
    // The columns the signal checks read, once.
    let mut wanted: Vec<String> = Vec::new();
    for e in &s.expectations {
        if let Check::Signal { series, .. } | Check::First { series, .. } = &e.check {
            for (_, c) in series.columns(legs) {
                if !wanted.contains(&c) {
                    wanted.push(c);
                }
            }
        }
    }
    let cols = if wanted.is_empty() {
        Ticks::parse("t\n").map_err(|e| e.to_string())
    } else if !dir.join("ticks.csv").is_file() && !summary.log.is_empty() {
        Err(format!(
            "the signal checks read ticks.csv, which this run did not write (run.log = \"{}\"); set run.log to \"csv\" or \"csv,mcap\"",
            summary.log
        ))
    } else {
        // Every column a check names is in the file, or every such check says which is not.
        Ticks::read(dir).map_err(|e| e.to_string()).and_then(|t| {
            match wanted.iter().find_map(|c| t.col(c).err()) {
                Some(e) => Err(e.to_string()),
                None => Ok(t),
            }
        })
    };
    s.expectations
        .iter()
        .map(|e| {
            let (subject, expected, measured, detail, passed) = match &e.check {
                Check::Value { path, test } => {
                    let (m, ok) = value_result(summary, path, test);
                    // What made a run end as it did, where it says more.
                    let detail = (path == "status" && !ok).then(|| match failure {
                        Some(f) => format!("{f}; {}", problems_text(summary)),
                        None => problems_text(summary),
                    });
                    (path.clone(), test.to_string(), m, detail, ok)
                }
                Check::Signal {
                    agg,
                    series,
                    test,
                    window,
                } => {
                    let subject =
                        format!("{}({series}){}", agg.name(), window_text(window.as_ref()));
                    match &cols {
                        Err(why) => (
                            subject,
                            test.to_string(),
                            Measured::Absent(why.clone()),
                            None,
                            false,
                        ),
                        Ok(c) => {
                            let samples = Samples {
                                cols: c,
                                series,
                                rows: rows_in(c.t(), window.as_ref()),
                                columns: series.columns(legs),
                            };
                            let (m, detail) = aggregate(*agg, &samples);
                            let ok = matches!(m, Measured::Number(x) if test_number(test, x));
                            (subject, test.to_string(), m, detail, ok)
                        }
                    }
                }
                Check::First {
                    series,
                    cmp,
                    threshold,
                    test,
                    window,
                } => {
                    let subject = format!(
                        "first({series} {} {threshold}){}",
                        cmp.symbol(),
                        window_text(window.as_ref())
                    );
                    let expected = test.as_ref().map_or("never".to_string(), Test::to_string);
                    match &cols {
                        Err(why) => (
                            subject,
                            expected,
                            Measured::Absent(why.clone()),
                            None,
                            false,
                        ),
                        Ok(c) => {
                            let samples = Samples {
                                cols: c,
                                series,
                                rows: rows_in(c.t(), window.as_ref()),
                                columns: series.columns(legs),
                            };
                            let hit = samples.iter().find(|(_, _, x)| cmp.holds(*x, *threshold));
                            let (m, detail) = match hit {
                                Some((leg, r, x)) => (
                                    Measured::Number(c.t()[r]),
                                    Some(match leg {
                                        Some(l) => format!("leg {l}, value {x}"),
                                        None => format!("value {x}"),
                                    }),
                                ),
                                None if samples.rows.is_empty() => (
                                    Measured::Absent("no rows of ticks.csv in the window".into()),
                                    None,
                                ),
                                None => (Measured::Never, None),
                            };
                            let ok = match (test, &m) {
                                (None, Measured::Never) => true,
                                (Some(t), Measured::Number(x)) => test_number(t, *x),
                                _ => false,
                            };
                            (subject, expected, m, detail, ok)
                        }
                    }
                }
                Check::Fault { code, leg, ticks } => {
                    let name = code.as_deref().unwrap_or("any");
                    let subject = match code {
                        Some(c) => format!("fault {c} on leg {leg}"),
                        None => format!("fault on leg {leg}"),
                    };
                    let expected = match ticks {
                        Some(w) => format!("{name} fault at a tick in {w}"),
                        None => format!("{name} fault"),
                    };
                    let on_leg: Vec<_> = summary.faults.iter().filter(|f| f.leg == *leg).collect();
                    let ok = on_leg.iter().any(|f| {
                        code.as_ref().is_none_or(|c| *c == f.fault)
                            && ticks.is_none_or(|w| w.contains(f64::from(f.tick)))
                    });
                    let measured = if on_leg.is_empty() {
                        Measured::Text(format!("no fault on leg {leg}"))
                    } else {
                        Measured::Text(
                            on_leg
                                .iter()
                                .map(|f| {
                                    format!(
                                        "{} at tick {} (seen at {})",
                                        f.fault, f.tick, f.seen_tick
                                    )
                                })
                                .collect::<Vec<_>>()
                                .join("; "),
                        )
                    };
                    (subject, expected, measured, None, ok)
                }
                Check::Problem { kind, leg, ticks } => {
                    let subject = match leg {
                        Some(l) => format!("problem {kind} on leg {l}"),
                        None => format!("problem {kind}"),
                    };
                    let expected = match ticks {
                        Some(w) => format!("a {kind} problem from a tick in {w}"),
                        None => format!("a {kind} problem"),
                    };
                    let ok = summary.problems.iter().any(|p| {
                        p.kind == *kind
                            && leg.is_none_or(|l| p.leg == Some(l))
                            && ticks.is_none_or(|w| w.contains(f64::from(p.tick)))
                    });
                    let measured = Measured::Text(problems_text(summary));
                    let detail = summary
                        .problems
                        .iter()
                        .find(|p| p.kind == *kind)
                        .map(|p| p.message.clone());
                    (subject, expected, measured, detail, ok)
                }
            };
            CheckResult {
                check: e.text.clone(),
                subject,
                implicit: e.implicit,
                expected,
                measured,
                detail,
                passed,
            }
        })
        .collect()
}
