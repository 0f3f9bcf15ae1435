//! `actuators.csv`: what a bus profile's actuators were told and what they
//! answered, a row per logged tick (every `run.log_rate`-th), written when
//! the profile has actuators of its own (`bus.profile = "mit"`: per joint
//! J, leg 1's hip first, its set point in effect for the tick, `p_des`
//! [rad], `v_des` [rad/s], `kp` [N m/rad], `kd` [N m s/rad], `t_ff` [N m],
//! empty before the first; `enabled` (motor mode, 0 or 1); and the state
//! it replies with, `p` [rad], `v` [rad/s], `t` [N m], at the tick's start).
//! ticks.csv has the joints' angles, rates and torques as the plant sees
//! them; this is the master's side of the wire.

use crate::error::HilError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The file's name in the run folder.
pub const FILE: &str = "actuators.csv";

/// Writes `actuators.csv` as the run goes.
pub struct ActuatorLog {
    out: BufWriter<File>,
    line: String,
    values: Vec<f64>,
    path: String,
}

impl ActuatorLog {
    /// Creates `path` with the columns `columns` after `t`.
    pub fn create(path: &Path, columns: &[String]) -> Result<Self, HilError> {
        let shown = path.display().to_string();
        let f = File::create(path).map_err(|e| HilError::io(shown.clone(), e))?;
        let mut out = BufWriter::with_capacity(1 << 16, f);
        writeln!(out, "t,{}", columns.join(",")).map_err(|e| HilError::io(shown.clone(), e))?;
        Ok(Self {
            out,
            line: String::with_capacity(2048),
            values: Vec::with_capacity(columns.len()),
            path: shown,
        })
    }

    /// The row of time `t` [s], its values filled by `fill` (NaN: empty).
    pub fn row(&mut self, t: f64, fill: impl FnOnce(&mut Vec<f64>)) -> Result<(), HilError> {
        self.values.clear();
        fill(&mut self.values);
        let l = &mut self.line;
        l.clear();
        crate::log::push_float(l, t);
        for x in &self.values {
            l.push(',');
            if x.is_finite() {
                crate::log::push_float(l, *x);
            }
        }
        l.push('\n');
        self.out
            .write_all(l.as_bytes())
            .map_err(|e| HilError::io(self.path.clone(), e))
    }

    /// Flushes the file.
    pub fn finish(mut self) -> Result<(), HilError> {
        self.out
            .flush()
            .map_err(|e| HilError::io(self.path.clone(), e))
    }
}
