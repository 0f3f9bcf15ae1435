//! The sweep: a base configuration and the axes whose cartesian product are
//! the points (the first axis varies slowest), with the checks made before
//! any run and the shard a machine takes.

use super::axis::Axis;
use hil_engine::config::{self, Mode, RunConfig, TransportKind};
use hil_engine::HilError;
use toml::{Table, Value};

/// The largest number of points a sweep may have.
pub const MAX_POINTS: usize = 10_000_000;

/// Which points one machine runs: those with `index % count == part`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based (as Kubernetes indexed jobs and `$SLURM_ARRAY_TASK_ID` from 0).
    pub part: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { part: 0, count: 1 };

    /// Parses `i/N` with `0 <= i < N`.
    pub fn parse(s: &str) -> Result<Self, HilError> {
        let bad = || {
            HilError::BadInput(format!(
                "--shard {s:?}: expected i/N with 0 <= i < N (0-based, e.g. 0/4 .. 3/4)"
            ))
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let part: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || part >= count {
            return Err(bad());
        }
        Ok(Self { part, count })
    }

    /// The folder of this shard under a sweep's output folder with `--shard auto`: `shard-I-of-N`.
    pub fn dir_name(&self) -> String {
        format!("shard-{}-of-{}", self.part, self.count)
    }

    /// Whether point `index` belongs to this shard.
    pub fn owns(&self, index: usize) -> bool {
        index % self.count == self.part
    }
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The configuration every point starts from (config file, --set, --duration).
    pub base: Table,
    /// The base, built (defaults for element keys).
    pub base_cfg: RunConfig,
    /// The axes, in the order given.
    pub axes: Vec<Axis>,
}

impl Sweep {
    /// Checks the base and every axis before any run: the base must build,
    /// run lockstep in-process, keys must not repeat, and every axis must
    /// have at least one value that builds on the base (so an unknown key or
    /// a key with only bad values is an error that names it). A value that
    /// builds alone but not with the others becomes a row with status `invalid`.
    pub fn new(mut base: Table, axes: Vec<Axis>) -> Result<Self, HilError> {
        if axes.is_empty() {
            return Err(HilError::BadInput(
                "a sweep needs at least one --set-grid or --range".into(),
            ));
        }
        pin_lockstep(&mut base)?;
        let base_cfg = config::build(base.clone())
            .map_err(|e| HilError::BadInput(format!("the sweep's base config: {e}")))?;
        for (i, a) in axes.iter().enumerate() {
            let name = a.name();
            if axes[..i].iter().any(|b| b.name() == name) {
                return Err(HilError::BadInput(format!("{name}: swept twice")));
            }
            if (a.key.section == "run") && (a.key.key == "mode" || a.key.key == "transport") {
                return Err(HilError::BadInput(format!(
                    "{name}: sweep points always run lockstep in-process"
                )));
            }
            let mut first_err = None;
            let mut any_ok = false;
            for v in &a.values {
                let mut doc = base.clone();
                let built = a.key.apply(&mut doc, v).and_then(|()| config::build(doc));
                match built {
                    Ok(_) => any_ok = true,
                    // A key nobody reads is wrong whatever the value.
                    Err(
                        e @ (config::ConfigError::UnknownKey { .. }
                        | config::ConfigError::UnknownSection { .. }),
                    ) => return Err(HilError::BadInput(e.to_string())),
                    Err(e) => {
                        first_err.get_or_insert(e.to_string());
                    }
                }
            }
            if !any_ok {
                return Err(HilError::BadInput(format!(
                    "{name}: no value of this key gives a valid config; the first: {}",
                    first_err.unwrap_or_default()
                )));
            }
        }
        let total = axes
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()))
            .filter(|&t| t <= MAX_POINTS)
            .ok_or_else(|| {
                HilError::BadInput(format!("the sweep has more than {MAX_POINTS} points"))
            })?;
        debug_assert!(total >= 1);
        Ok(Self {
            base,
            base_cfg,
            axes,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether the sweep has no points (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of point `index` (one per axis; the last axis varies fastest).
    pub fn values(&self, index: usize) -> Vec<&Value> {
        let mut rest = index;
        let mut out: Vec<&Value> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let n = a.values.len();
                let v = &a.values[rest % n];
                rest /= n;
                v
            })
            .collect();
        out.reverse();
        out
    }

    /// The configuration document of point `index`.
    pub fn doc(&self, index: usize) -> Result<Table, HilError> {
        let mut doc = self.base.clone();
        for (a, v) in self.axes.iter().zip(self.values(index)) {
            a.key.apply(&mut doc, v)?;
        }
        Ok(doc)
    }

    /// The column names of the axes.
    pub fn key_names(&self) -> Vec<String> {
        self.axes.iter().map(Axis::name).collect()
    }

    /// A text that identifies the sweep (base and axes), kept as `sweep.toml`
    /// so that resuming into a folder of another sweep is refused.
    pub fn identity(&self) -> String {
        let mut axes = Table::new();
        for a in &self.axes {
            axes.insert(a.name(), Value::Array(a.values.clone()));
        }
        let mut t = Table::new();
        t.insert("base".into(), Value::Table(self.base.clone()));
        t.insert("axes".into(), Value::Table(axes));
        let order: Vec<Value> = self.key_names().into_iter().map(Value::String).collect();
        t.insert("axis_order".into(), Value::Array(order));
        format!(
            "# hil sweep: the base configuration and the swept keys (do not edit: resumption compares it)\n{}",
            toml::to_string(&t).unwrap_or_default()
        )
    }
}

/// Sets `run.mode = lockstep` and `run.transport = inproc`, refusing others.
fn pin_lockstep(base: &mut Table) -> Result<(), HilError> {
    if let Ok(cfg) = config::build(base.clone()) {
        if cfg.run.mode != Mode::Lockstep || cfg.run.transport != TransportKind::Inproc {
            return Err(HilError::BadInput(
                "run.mode/run.transport: sweep points always run lockstep in-process; remove them from the config".into(),
            ));
        }
    }
    let run = base
        .entry("run".to_string())
        .or_insert_with(|| Value::Table(Table::new()));
    if let Value::Table(r) = run {
        r.insert("mode".into(), Value::String("lockstep".into()));
        r.insert("transport".into(), Value::String("inproc".into()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::axis::show;

    fn sweep(axes: &[&str]) -> Result<Sweep, HilError> {
        let axes = axes
            .iter()
            .map(|a| Axis::grid(a))
            .collect::<Result<Vec<_>, _>>()?;
        Sweep::new(Table::new(), axes)
    }

    #[test]
    fn points_are_row_major() {
        let s = sweep(&["controller.kp[0]=[1000,2000]", "locomotion.gait=wg,epfc,bw"]).unwrap();
        assert_eq!(s.len(), 6);
        let shown = |i| s.values(i).iter().map(|v| show(v)).collect::<Vec<_>>();
        assert_eq!(shown(0), ["1000", "wg"]);
        assert_eq!(shown(1), ["1000", "epfc"]);
        assert_eq!(shown(5), ["2000", "bw"]);
        let doc = s.doc(4).unwrap();
        assert_eq!(doc["locomotion"]["gait"].as_str(), Some("epfc"));
        assert_eq!(doc["controller"]["kp"][0].as_integer(), Some(2000));
    }

    #[test]
    fn bad_keys_are_named_before_any_run() {
        let e = sweep(&["controller.kpp=[1,2]"]).unwrap_err().to_string();
        assert!(e.contains("controller.kpp"), "{e}");
        let e = sweep(&["locomotion.gait=zz,yy"]).unwrap_err().to_string();
        assert!(e.contains("locomotion.gait"), "{e}");
        let e = sweep(&["run.mode=realtime"]).unwrap_err().to_string();
        assert!(e.contains("lockstep"), "{e}");
        let e = sweep(&["controller.kp[0]=1", "controller.kp[0]=2"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("twice"), "{e}");
        // One good value is enough: the bad one becomes a row.
        assert!(sweep(&["locomotion.gait=wg,zz"]).is_ok());
    }

    #[test]
    fn shards_partition_the_points() {
        assert!(Shard::parse("2/2").is_err());
        assert!(Shard::parse("1/0").is_err());
        let a = Shard::parse("0/3").unwrap();
        let b = Shard::parse("1/3").unwrap();
        let c = Shard::parse("2/3").unwrap();
        for i in 0..30 {
            assert_eq!([a, b, c].iter().filter(|s| s.owns(i)).count(), 1);
        }
        assert!(Shard::ALL.owns(7));
    }
}
