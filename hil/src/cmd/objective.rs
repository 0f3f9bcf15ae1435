//! `hil run --objective KEY`: one number from the run's summary on stdout,
//! for an optimiser (Optuna, nevergrad, a shell loop) to minimise or
//! maximise. The keys are the number entries of the scenario checks' table
//! ([`values::VALUES`]), so both name the same values the same way.
//!
//! The contract: the value is printed only for a run whose status is
//! `completed` and whose value is finite. Any other run prints nothing on
//! stdout and exits non-zero (the run's own code, or 3 for a faulted run
//! that `--expect-faults` would have let exit 0), unless
//! `--objective-penalty X` is given: then it prints X and exits 0. An
//! optimiser never receives the value of a faulted run.

use hil_engine::summary::{Status, Summary};
use hil_engine::values::Measured;
use hil_engine::values::{self, Entry, Kind};
use hil_engine::HilError;

/// What `--objective` and `--objective-penalty` asked for, checked before the run.
#[derive(Clone, Copy)]
pub struct Objective {
    /// The summary value printed.
    pub entry: &'static Entry,
    /// Printed instead for a run that did not complete (a number, finite).
    pub penalty: Option<f64>,
}

/// The names of the number values, the keys `--objective` takes.
fn number_keys() -> impl Iterator<Item = &'static str> {
    values::VALUES
        .iter()
        .filter(|e| e.kind == Kind::Number)
        .map(|e| e.name)
}

impl Objective {
    /// Checks the key (a number value of the summary) and the penalty.
    pub fn parse(key: &str, penalty: Option<&str>) -> Result<Self, HilError> {
        let entry = match values::find(key) {
            Some(e) if e.kind == Kind::Number => e,
            Some(e) => {
                return Err(HilError::BadInput(format!(
                    "--objective {key}: not a number ({}: {}); the number keys are: {}",
                    e.name,
                    e.meaning,
                    number_keys().collect::<Vec<_>>().join(", ")
                )))
            }
            None => {
                let hint = hil_engine::config::keys::closest(key, number_keys())
                    .map_or(String::new(), |k| format!(" (did you mean {k}?)"));
                return Err(HilError::BadInput(format!(
                    "--objective {key:?}: not a value of the summary{hint}; the keys are: {}",
                    number_keys().collect::<Vec<_>>().join(", ")
                )));
            }
        };
        let penalty = match penalty {
            None => None,
            Some(p) => match p.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => Some(x),
                _ => {
                    return Err(HilError::BadInput(format!(
                        "--objective-penalty {p:?}: expected a finite number"
                    )))
                }
            },
        };
        Ok(Self { entry, penalty })
    }

    /// The text for stdout (the value or the penalty), or the error to exit
    /// with. `failure`: the run's own error, if it returned one.
    pub fn outcome(&self, s: &Summary, failure: Option<HilError>) -> Result<String, HilError> {
        let name = self.entry.name;
        let bad = |why: String, failure: Option<HilError>| {
            match self.penalty {
            Some(p) => {
                eprintln!("hil: --objective {name}: {why}; printing the penalty {p}");
                Ok(format!("{p}"))
            }
            None => Err(failure.unwrap_or_else(|| {
                HilError::Faulted(format!(
                    "--objective {name}: {why}; no value printed (give --objective-penalty X to print X instead)"
                ))
            })),
        }
        };
        if s.status != Status::Completed {
            return bad(format!("the run ended {}", s.status.name()), failure);
        }
        if let Some(e) = failure {
            return bad(format!("the run failed: {e}"), Some(e));
        }
        match (self.entry.get)(s) {
            Measured::Number(x) if x.is_finite() => Ok(format!("{x}")),
            Measured::Number(x) => bad(format!("the value is {x}"), None),
            Measured::Absent(why) => Err(HilError::BadInput(format!(
                "--objective {name}: this run has no such value: {why} ({} only)",
                self.entry.only.runs()
            ))),
            other => Err(HilError::RunFailed(format!(
                "--objective {name}: not a number: {other:?}"
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_the_number_values_with_a_hint() {
        assert!(Objective::parse("tracking.foot_rms_m", None).is_ok());
        let e = Objective::parse("traking.foot_rms_m", None)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("did you mean tracking.foot_rms_m?"), "{e}");
        assert!(e.contains("distance_lag_m"), "{e}");
        let e = Objective::parse("status", None).err().unwrap().to_string();
        assert!(e.contains("not a number"), "{e}");
        for p in ["x", "nan", "inf"] {
            let e = Objective::parse("distance_m", Some(p))
                .err()
                .unwrap()
                .to_string();
            assert!(e.contains("--objective-penalty"), "{e}");
        }
    }

    #[test]
    fn only_a_completed_run_gives_its_value() {
        let o = Objective::parse("distance_m", None).unwrap();
        let mut s = Summary {
            distance_m: 0.25,
            ..Summary::default()
        };
        s.status = Status::Completed;
        assert_eq!(o.outcome(&s, None).unwrap(), "0.25");
        s.status = Status::Faulted;
        let e = o.outcome(&s, None).unwrap_err();
        assert_eq!(e.exit_code(), 3, "{e}");
        let failed = HilError::RunFailed("fell".into());
        s.status = Status::Failed;
        assert_eq!(o.outcome(&s, Some(failed)).unwrap_err().exit_code(), 1);
        let o = Objective::parse("distance_m", Some("1e3")).unwrap();
        assert_eq!(o.outcome(&s, None).unwrap(), "1000");
        s.status = Status::Completed;
        s.distance_m = f64::NAN;
        assert_eq!(o.outcome(&s, None).unwrap(), "1000");
    }
}
