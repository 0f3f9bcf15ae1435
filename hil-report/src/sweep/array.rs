//! `--shard auto`: the shard of a job-array task, read from the variables
//! the scheduler sets (Slurm job arrays, Kubernetes Indexed Jobs), so one
//! command line serves every task of the array.
//!
//! The reading is a pure function of a variable lookup, so it is tested over
//! a map and never touches the process environment in tests.

use super::spec::Shard;
use hil_engine::HilError;

/// Slurm's task id (`--array=MIN-MAX[:STEP]`: one of MIN, MIN+STEP, ..).
pub const SLURM_ID: &str = "SLURM_ARRAY_TASK_ID";
/// Slurm's number of tasks in the array.
pub const SLURM_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
/// Slurm's lowest task id.
pub const SLURM_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// Slurm's highest task id.
pub const SLURM_MAX: &str = "SLURM_ARRAY_TASK_MAX";
/// Slurm's step between task ids (1 unless `--array=..:STEP`).
pub const SLURM_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// Kubernetes Indexed Jobs' completion index, 0-based (the count is the Job's `completions`, not in the environment).
pub const K8S_INDEX: &str = "JOB_COMPLETION_INDEX";

/// What `--shard` asked for: `auto` or `auto/N` (N: the number of shards,
/// needed under Kubernetes, checked against Slurm's count under Slurm).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Auto {
    /// The count given after `auto/`, if any.
    pub count: Option<usize>,
}

impl Auto {
    /// Parses `auto` or `auto/N`; `None` for anything else (an explicit `i/N`).
    pub fn parse(s: &str) -> Option<Result<Self, HilError>> {
        let rest = s.trim().strip_prefix("auto")?;
        if rest.is_empty() {
            return Some(Ok(Self { count: None }));
        }
        let bad = || {
            HilError::BadInput(format!(
                "--shard {s:?}: expected auto, auto/N (N >= 1: the number of tasks of the array) or i/N"
            ))
        };
        let Some(n) = rest.strip_prefix('/') else {
            return Some(Err(bad()));
        };
        Some(match n.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(Self { count: Some(n) }),
            _ => Err(bad()),
        })
    }

    /// The shard of this task from the scheduler's variables (`var` looks
    /// one up). Slurm: index `(ID - MIN) / STEP` of `COUNT`; Kubernetes:
    /// `JOB_COMPLETION_INDEX` of the count given as `auto/N`. Both present
    /// must agree.
    pub fn resolve(&self, var: impl Fn(&str) -> Option<String>) -> Result<Shard, HilError> {
        let slurm = slurm(&var)?;
        let k8s = match var(K8S_INDEX) {
            None => None,
            Some(v) => {
                let index = number(K8S_INDEX, &v)?;
                let count = match (self.count, slurm) {
                    (Some(n), _) => n,
                    (None, Some(s)) => s.count,
                    (None, None) => {
                        return Err(HilError::BadInput(format!(
                            "--shard auto: {K8S_INDEX}={index} (a Kubernetes Indexed Job) gives no count of tasks: use --shard auto/N with N the Job's completions"
                        )))
                    }
                };
                Some(checked("Kubernetes", K8S_INDEX, index, count)?)
            }
        };
        let shard = match (slurm, k8s) {
            (None, None) => {
                return Err(HilError::BadInput(format!(
                    "--shard auto: not in a job array ({SLURM_ID} of Slurm and {K8S_INDEX} of Kubernetes are both unset); outside one use --shard i/N"
                )))
            }
            (Some(s), Some(k)) if s != k => {
                return Err(HilError::BadInput(format!(
                    "--shard auto: Slurm says shard {}/{} and Kubernetes ({K8S_INDEX}) says {}/{}: unset one of them",
                    s.part, s.count, k.part, k.count
                )))
            }
            (Some(s), _) => s,
            (None, Some(k)) => k,
        };
        if let Some(n) = self.count {
            if n != shard.count {
                return Err(HilError::BadInput(format!(
                    "--shard auto/{n}: the job array has {} tasks ({SLURM_COUNT}); give auto alone or the array's count",
                    shard.count
                )));
            }
        }
        Ok(shard)
    }
}

/// A non-negative integer variable.
fn number(name: &str, v: &str) -> Result<usize, HilError> {
    v.trim().parse().map_err(|_| {
        HilError::BadInput(format!(
            "--shard auto: {name}={v:?} is not a non-negative integer"
        ))
    })
}

/// The shard `index` of `count`, or an error naming where they came from.
fn checked(who: &str, from: &str, index: usize, count: usize) -> Result<Shard, HilError> {
    if count == 0 || index >= count {
        return Err(HilError::BadInput(format!(
            "--shard auto: {who} task index {index} (from {from}) is out of range for {count} tasks (0..{count})"
        )));
    }
    Ok(Shard { part: index, count })
}

/// Slurm's shard, if `SLURM_ARRAY_TASK_ID` is set. The ids must be a
/// regular range `MIN, MIN+STEP, .., MAX` of COUNT tasks (`--array=0-7`,
/// `--array=1-8:2`); a list such as `--array=1,4,9` is refused, since its
/// index cannot be told from the variables.
fn slurm(var: &impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, HilError> {
    let Some(id) = var(SLURM_ID) else {
        return Ok(None);
    };
    let need = |name: &str| {
        var(name).ok_or_else(|| {
            HilError::BadInput(format!(
                "--shard auto: {SLURM_ID} is set but {name} is not (Slurm sets both in an array job)"
            ))
        })
    };
    let id = number(SLURM_ID, &id)?;
    let count = number(SLURM_COUNT, &need(SLURM_COUNT)?)?;
    let min = number(SLURM_MIN, &need(SLURM_MIN)?)?;
    let step = match var(SLURM_STEP) {
        Some(s) => number(SLURM_STEP, &s)?,
        None => 1,
    };
    if step == 0 {
        return Err(HilError::BadInput(format!("--shard auto: {SLURM_STEP}=0")));
    }
    if id < min {
        return Err(HilError::BadInput(format!(
            "--shard auto: {SLURM_ID}={id} is below {SLURM_MIN}={min}"
        )));
    }
    let irregular = || {
        HilError::BadInput(format!(
            "--shard auto: the array's task ids are not a regular range MIN-MAX:STEP ({SLURM_ID}={id}, {SLURM_MIN}={min}, {SLURM_STEP}={step}, {SLURM_COUNT}={count}); submit with --array=A-B or A-B:S, or use --shard i/N"
        ))
    };
    if (id - min) % step != 0 {
        return Err(irregular());
    }
    if let Some(max) = var(SLURM_MAX) {
        let max = number(SLURM_MAX, &max)?;
        if count == 0 || max != min + step * (count - 1) {
            return Err(irregular());
        }
    }
    checked("Slurm", SLURM_ID, (id - min) / step, count).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn resolve(spec: &str, vars: &[(&str, &str)]) -> Result<Shard, String> {
        let map: HashMap<String, String> = vars
            .iter()
            .map(|(k, v)| ((*k).to_string(), (*v).to_string()))
            .collect();
        Auto::parse(spec)
            .expect("an auto spec")
            .map_err(|e| e.to_string())?
            .resolve(|k| map.get(k).cloned())
            .map_err(|e| e.to_string())
    }

    fn slurm(
        id: &str,
        min: &str,
        max: &str,
        step: &str,
        count: &str,
    ) -> Vec<(&'static str, String)> {
        vec![
            (SLURM_ID, id.into()),
            (SLURM_MIN, min.into()),
            (SLURM_MAX, max.into()),
            (SLURM_STEP, step.into()),
            (SLURM_COUNT, count.into()),
        ]
    }

    fn with<'a>(v: &'a [(&'static str, String)]) -> Vec<(&'static str, &'a str)> {
        v.iter().map(|(k, v)| (*k, v.as_str())).collect()
    }

    #[test]
    fn parse_tells_auto_from_explicit() {
        assert!(Auto::parse("1/4").is_none());
        assert_eq!(Auto::parse("auto").unwrap().unwrap(), Auto { count: None });
        assert_eq!(
            Auto::parse("auto/8").unwrap().unwrap(),
            Auto { count: Some(8) }
        );
        for bad in ["auto/0", "auto/x", "auto8", "auto/"] {
            let e = Auto::parse(bad).unwrap().unwrap_err().to_string();
            assert!(e.contains("auto/N"), "{bad}: {e}");
        }
    }

    #[test]
    fn slurm_index_is_id_minus_min() {
        let v = slurm("5", "3", "6", "1", "4");
        assert_eq!(resolve("auto", &with(&v)), Ok(Shard { part: 2, count: 4 }));
        // Without MAX and STEP (older Slurm): step 1.
        let v = [(SLURM_ID, "1"), (SLURM_MIN, "0"), (SLURM_COUNT, "2")];
        assert_eq!(resolve("auto", &v), Ok(Shard { part: 1, count: 2 }));
        // auto/N must agree with the array.
        let v = slurm("0", "0", "1", "1", "2");
        assert_eq!(
            resolve("auto/2", &with(&v)),
            Ok(Shard { part: 0, count: 2 })
        );
        let e = resolve("auto/3", &with(&v)).unwrap_err();
        assert!(e.contains("has 2 tasks"), "{e}");
    }

    #[test]
    fn slurm_steps_are_divided_and_lists_refused() {
        // --array=0-7:2: ids 0 2 4 6.
        let v = slurm("6", "0", "6", "2", "4");
        assert_eq!(resolve("auto", &with(&v)), Ok(Shard { part: 3, count: 4 }));
        let v = slurm("3", "1", "7", "2", "4");
        assert_eq!(resolve("auto", &with(&v)), Ok(Shard { part: 1, count: 4 }));
        // --array=1,4,9: Slurm reports MIN 1, MAX 9, COUNT 3; no regular range.
        let v = slurm("4", "1", "9", "1", "3");
        let e = resolve("auto", &with(&v)).unwrap_err();
        assert!(e.contains("not a regular range"), "{e}");
        let v = slurm("3", "0", "6", "2", "4");
        let e = resolve("auto", &with(&v)).unwrap_err();
        assert!(e.contains("not a regular range"), "{e}");
    }

    #[test]
    fn kubernetes_needs_the_count() {
        let v = [(K8S_INDEX, "2")];
        assert_eq!(resolve("auto/3", &v), Ok(Shard { part: 2, count: 3 }));
        let e = resolve("auto", &v).unwrap_err();
        assert!(e.contains("auto/N"), "{e}");
        let e = resolve("auto/2", &v).unwrap_err();
        assert!(e.contains("out of range"), "{e}");
    }

    #[test]
    fn both_must_agree_and_one_must_be_there() {
        let mut v = slurm("1", "0", "1", "1", "2");
        v.push((K8S_INDEX, "1".into()));
        assert_eq!(resolve("auto", &with(&v)), Ok(Shard { part: 1, count: 2 }));
        v.last_mut().unwrap().1 = "0".into();
        let e = resolve("auto", &with(&v)).unwrap_err();
        assert!(
            e.contains("Slurm says shard 1/2") && e.contains("0/2"),
            "{e}"
        );
        let e = resolve("auto", &[]).unwrap_err();
        assert!(e.contains("not in a job array"), "{e}");
    }

    #[test]
    fn bad_values_are_named() {
        let e = resolve("auto", &[(SLURM_ID, "x")]).unwrap_err();
        assert!(e.contains(SLURM_ID), "{e}");
        let e = resolve("auto", &[(SLURM_ID, "1")]).unwrap_err();
        assert!(e.contains(SLURM_COUNT), "{e}");
        let e = resolve("auto", &[(K8S_INDEX, "-1")]).unwrap_err();
        assert!(e.contains(K8S_INDEX), "{e}");
        let v = slurm("2", "3", "4", "1", "2");
        let e = resolve("auto", &with(&v)).unwrap_err();
        assert!(e.contains("below"), "{e}");
    }
}
