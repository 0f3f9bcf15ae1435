//! Checks against the configured run before it runs ([`Shape`]: do the
//! names, columns, legs and windows exist?) and against its outcome after
//! ([`evaluate`]: summary.json values, the faults list, ticks.csv columns).

use super::expr::{Agg, Check, Cmp, Interval, Legs, Literal, Seg, Series, Test};
use super::{signals, CheckResult, Measured, Scenario};
use crate::config::{keys, Mode, RunConfig, TransportKind};
use crate::log::columns;
use crate::summary::{Status, Summary};
use serde_json::Value as Json;
use std::path::Path;

/// The default expectation on the run's status (not written in the file).
pub fn default_status() -> Check {
    Check::Value {
        path: "status".into(),
        segs: vec![Seg::Key("status".into())],
        test: Test::Cmp(Cmp::Eq, Literal::Text(DEFAULT_STATUS.into())),
    }
}

/// The marker word of [`default_status`]: completed, or with faults
/// injected also faulted.
const DEFAULT_STATUS: &str = "completed (default)";

/// The summary's entries that only some runs have: the name, whether this
/// run will have it, and which runs have it.
struct Optional {
    name: &'static str,
    present: bool,
    when: &'static str,
}

/// What a check may name in this run: summary.json's entries, ticks.csv's
/// columns, the legs, the duration.
pub struct Shape {
    /// A summary of this run's kind, every entry present (numbers null).
    summary: Json,
    optional: Vec<Optional>,
    legs: usize,
    duration_s: f64,
    ticks: u32,
}

/// The status words of this build's summary (self-updating: a word is
/// listed if summary.json's status accepts it).
fn status_words() -> Vec<&'static str> {
    ["completed", "faulted", "failed", "interrupted"]
        .into_iter()
        .filter(|w| serde_json::from_value::<Status>(Json::String((*w).into())).is_ok())
        .collect()
}

fn type_of(v: &Json) -> &'static str {
    match v {
        Json::Null | Json::Number(_) => "a number",
        Json::Bool(_) => "true or false",
        Json::String(_) => "a word",
        Json::Array(_) => "a list",
        Json::Object(_) => "a group of values",
    }
}

impl Shape {
    /// The shape of `cfg`'s run.
    pub fn of(cfg: &RunConfig) -> Self {
        let summary = serde_json::to_value(Summary::default()).expect("a summary serialises");
        let faults = cfg.faults.active();
        let optional = vec![
            Optional {
                name: "realtime",
                present: cfg.run.mode == Mode::Realtime,
                when: "real-time runs (run.mode = \"realtime\")",
            },
            Optional {
                name: "faults_injected",
                present: faults,
                when: "runs with faults injected ([faults])",
            },
            Optional {
                name: "reconfigurations",
                present: faults,
                when: "runs with faults injected ([faults])",
            },
            Optional {
                name: "firmware",
                present: cfg.run.transport == TransportKind::Qemu,
                when: "runs over --transport qemu",
            },
        ];
        Self {
            summary,
            optional,
            legs: cfg.legs.len(),
            duration_s: cfg.run.duration_s,
            ticks: cfg.ticks(),
        }
    }

    /// What the check may be, for an error about it.
    pub fn allowed(&self, check: &Check) -> &'static str {
        match check {
            Check::Value { .. } => "a summary.json value by its dotted path (distance_m, tracking.foot_rms_m, peak_torque_nm[0], bus.frames_rejected), compared with a value of its kind (docs/SCENARIOS.md lists them)",
            Check::Signal { .. } | Check::First { .. } => "a ticks.csv column of this run (`hil columns` lists them; legN_ with N a leg of the run, or leg*_ for all) and a time window inside the run",
            Check::Fault { .. } => "fault [CODE] on leg N, N a leg of the run, in ticks [K0, K1] inside the run",
        }
    }

    /// Whether the check names what exists in this run.
    pub fn validate(&self, check: &Check) -> Result<(), String> {
        match check {
            Check::Value { path, segs, test } => self.value(path, segs, test),
            Check::Signal { series, window, .. } | Check::First { series, window, .. } => {
                self.series(series)?;
                self.window(window.as_ref())
            }
            Check::Fault { leg, ticks, .. } => {
                self.leg(*leg)?;
                match ticks {
                    Some(i) if i.lo > f64::from(self.ticks) => Err(format!(
                        "the tick window {i} starts after the run's last tick ({}; ticks are t * f_sc)",
                        self.ticks
                    )),
                    _ => Ok(()),
                }
            }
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

    fn value(&self, path: &str, segs: &[Seg], test: &Test) -> Result<(), String> {
        let mut at = &self.summary;
        let mut where_ = String::new();
        for (i, seg) in segs.iter().enumerate() {
            match seg {
                Seg::Key(k) => {
                    let Json::Object(map) = at else {
                        return Err(format!(
                            "{where_} is {}, it has no .{k}",
                            type_of(at)
                        ));
                    };
                    match map.get(k) {
                        Some(v) => at = v,
                        None if i == 0 => {
                            if let Some(o) = self.optional.iter().find(|o| o.name == k) {
                                if o.present {
                                    return Ok(()); // its inside is checked when the run is
                                }
                                return Err(format!(
                                    "summary.json has {k} only in {}, and this scenario's run is not one",
                                    o.when
                                ));
                            }
                            let mut names: Vec<&str> = map.keys().map(String::as_str).collect();
                            names.extend(self.optional.iter().map(|o| o.name));
                            let hint = keys::closest(k, names.iter().copied())
                                .map_or(String::new(), |s| format!(" (did you mean {s}?)"));
                            return Err(format!(
                                "summary.json has no value {k}{hint}; its values are {}",
                                names.join(", ")
                            ));
                        }
                        None => {
                            let names: Vec<&str> = map.keys().map(String::as_str).collect();
                            let hint = keys::closest(k, names.iter().copied())
                                .map_or(String::new(), |s| format!(" (did you mean {where_}.{s}?)"));
                            return Err(format!(
                                "summary.json has no {where_}.{k}{hint}; {where_} has {}",
                                names.join(", ")
                            ));
                        }
                    }
                    if !where_.is_empty() {
                        where_.push('.');
                    }
                    where_.push_str(k);
                }
                Seg::Index(n) => {
                    let Json::Array(list) = at else {
                        return Err(format!("{where_} is {}, not a list", type_of(at)));
                    };
                    if list.is_empty() {
                        return Ok(()); // a list of this run's events: checked when it has run
                    }
                    at = list.get(*n).ok_or_else(|| {
                        format!("{where_}[{n}]: {where_} has {} elements", list.len())
                    })?;
                    where_.push_str(&format!("[{n}]"));
                }
            }
        }
        match (at, test) {
            (Json::Object(map), _) => Err(format!(
                "{path} is a group of values, not one: {}",
                map.keys()
                    .map(|k| format!("{path}.{k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
            (Json::Array(list), _) if !list.is_empty() => Err(format!(
                "{path} is a list: name an element, {path}[0] .. {path}[{}]",
                list.len() - 1
            )),
            (Json::Array(_), _) => Err(format!(
                "{path} is a list: name an element and a value in it ({path}[0]....)"
            )),
            (Json::Null | Json::Number(_), Test::Cmp(_, Literal::Number(_)) | Test::In(_)) => {
                Ok(())
            }
            (Json::String(_), Test::Cmp(_, Literal::Text(w))) => {
                if path == "status" {
                    let words = status_words();
                    if !words.contains(&w.as_str()) {
                        return Err(format!(
                            "status {w:?}: a run's status is one of {}",
                            words.join(", ")
                        ));
                    }
                }
                Ok(())
            }
            (Json::Bool(_), Test::Cmp(_, Literal::Bool(_))) => Ok(()),
            (v, t) => Err(format!(
                "{path} is {}: `{t}` does not compare with it",
                type_of(v)
            )),
        }
    }
}

/// A value of summary.json by its path.
fn lookup<'a>(summary: &'a Json, segs: &[Seg]) -> Result<&'a Json, String> {
    let mut at = summary;
    let mut where_ = String::new();
    for seg in segs {
        let next = match seg {
            Seg::Key(k) => {
                where_ += &if where_.is_empty() {
                    k.clone()
                } else {
                    format!(".{k}")
                };
                at.get(k)
            }
            Seg::Index(n) => {
                where_ += &format!("[{n}]");
                at.get(n)
            }
        };
        at = next.ok_or_else(|| format!("summary.json of this run has no {where_}"))?;
    }
    Ok(at)
}

fn test_number(test: &Test, x: f64) -> bool {
    match test {
        Test::Cmp(op, Literal::Number(b)) => op.holds(x, *b),
        Test::In(i) => i.contains(x),
        Test::Cmp(..) => false,
    }
}

fn value_result(summary: &Json, segs: &[Seg], test: &Test) -> (Measured, bool) {
    let v = match lookup(summary, segs) {
        Ok(v) => v,
        Err(why) => return (Measured::Absent(why), false),
    };
    match (v, test) {
        (Json::Number(n), _) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            (Measured::Number(x), test_number(test, x))
        }
        (Json::Null, _) => (
            Measured::Absent("null in summary.json: not a finite number, or not measured in this run".into()),
            false,
        ),
        (Json::String(s), Test::Cmp(op, Literal::Text(w))) => {
            let same = s == w;
            (Measured::Text(s.clone()), same == (*op == Cmp::Eq))
        }
        (Json::Bool(b), Test::Cmp(op, Literal::Bool(w))) => {
            let same = b == w;
            (Measured::Bool(*b), same == (*op == Cmp::Eq))
        }
        (Json::String(s), _) => (Measured::Text(s.clone()), false),
        (Json::Bool(b), _) => (Measured::Bool(*b), false),
        (other, _) => (Measured::Text(other.to_string()), false),
    }
}

/// One series' values in a window, with the leg and time of each.
struct Samples<'a> {
    cols: &'a signals::Columns,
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
            self.columns
                .iter()
                .map(move |(leg, name)| (*leg, r, self.value(self.cols.cols[name][r])))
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
        return (Measured::Absent("no rows of ticks.csv in the window".into()), None);
    }
    match agg {
        Agg::Max | Agg::Min => {
            let mut best: Option<(Option<u8>, usize, f64)> = None;
            for (leg, r, x) in s.iter() {
                if x.is_nan() {
                    return (
                        Measured::Number(f64::NAN),
                        Some(format!("NaN {}", place(leg, s.cols.t[r]))),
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
            (Measured::Number(x), Some(place(leg, s.cols.t[r])))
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
    let json = serde_json::to_value(summary).expect("a summary serialises");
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
        Ok(signals::Columns {
            t: Vec::new(),
            cols: Default::default(),
        })
    } else {
        signals::read(&dir.join("ticks.csv"), &wanted)
    };
    s.expectations
        .iter()
        .map(|e| {
            let (subject, expected, measured, detail, passed) = match &e.check {
                Check::Value { path, segs, test } if e.implicit && path == "status" => {
                    let _ = (segs, test);
                    let also = s.injects_faults();
                    let st = summary.status.name();
                    let passed = st == "completed" || (also && st == "faulted");
                    (
                        "status".to_string(),
                        if also {
                            "completed (or faulted: faults are injected)".to_string()
                        } else {
                            "completed".to_string()
                        },
                        Measured::Text(st.to_string()),
                        failure.map(str::to_string),
                        passed,
                    )
                }
                Check::Value { path, segs, test } => {
                    let (m, ok) = value_result(&json, segs, test);
                    let detail = (path == "status" && !ok)
                        .then(|| failure.map(str::to_string))
                        .flatten();
                    (path.clone(), test.to_string(), m, detail, ok)
                }
                Check::Signal {
                    agg,
                    series,
                    test,
                    window,
                } => {
                    let subject = format!("{}({series}){}", agg.name(), window_text(window.as_ref()));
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
                                rows: rows_in(&c.t, window.as_ref()),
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
                        Err(why) => (subject, expected, Measured::Absent(why.clone()), None, false),
                        Ok(c) => {
                            let samples = Samples {
                                cols: c,
                                series,
                                rows: rows_in(&c.t, window.as_ref()),
                                columns: series.columns(legs),
                            };
                            let hit = samples.iter().find(|(_, _, x)| cmp.holds(*x, *threshold));
                            let (m, detail) = match hit {
                                Some((leg, r, x)) => (
                                    Measured::Number(c.t[r]),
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
                                .map(|f| format!("{} at tick {} (seen at {})", f.fault, f.tick, f.seen_tick))
                                .collect::<Vec<_>>()
                                .join("; "),
                        )
                    };
                    (subject, expected, measured, None, ok)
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
