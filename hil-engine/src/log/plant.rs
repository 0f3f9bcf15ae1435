//! `plant.csv`: one leg's joint signals (and every foot's force) at
//! every plant step (`run.plant_log`),
//! for what the 2 kHz rows cannot show: the gear impacts' chattering lies
//! above the control rate's Nyquist frequency. Its columns ([`COLUMNS`],
//! listed once: the header, `plant.schema.json` and `hil columns --plant`)
//! carry ticks.csv's names for ticks.csv's quantities (`theta1_ddot`,
//! `tau_i1`, `impacts1`, without the `legN_` of the leg logged).

use crate::error::HilError;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// One column of `plant.csv`: name, unit, type (as ticks.schema.json names
/// them), meaning.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// Header name.
    pub name: &'static str,
    /// SI unit, empty for a count.
    pub unit: &'static str,
    /// `f64` or `int`.
    pub cell: &'static str,
    /// What it is.
    pub meaning: &'static str,
}

const fn col(
    name: &'static str,
    unit: &'static str,
    cell: &'static str,
    meaning: &'static str,
) -> Column {
    Column {
        name,
        unit,
        cell,
        meaning,
    }
}

/// The columns of `plant.csv`, in file order.
pub const COLUMNS: [Column; 10] = [
    col("t", "s", "f64", "plant time at the end of the step: n / f_sr after step n"),
    col("theta1_ddot", "rad/s^2", "f64", "hip angular acceleration"),
    col("theta2_ddot", "rad/s^2", "f64", "knee angular acceleration"),
    col("tau_i1", "N m", "f64", "hip inertial torque H(theta) theta_ddot (eq. 5)"),
    col("tau_i2", "N m", "f64", "knee inertial torque H(theta) theta_ddot (eq. 5)"),
    col("motor1_dot", "rad/s", "f64", "hip motor rate (after the gear, before the transmission)"),
    col("motor2_dot", "rad/s", "f64", "knee motor rate (after the gear, before the transmission)"),
    col("impacts1", "", "int", "hip gear impacts so far (backlash, eq. 9)"),
    col("impacts2", "", "int", "knee gear impacts so far (backlash, eq. 9)"),
    col("fy_feet", "N", "f64", "the vertical ground force on all feet (the weight check at the plant rate: its mean against m g)"),
];

/// Every foot's columns after [`COLUMNS`], named `legN_` + these (ticks.csv's names).
pub const FOOT_COLUMNS: [Column; 2] = [
    col("fx", "N", "f64", "ground force on the foot, x (eq. 11-13), at every plant step"),
    col("fy", "N", "f64", "ground force on the foot, y (eq. 11-13), at every plant step: the landing pulses the 2 kHz rows alias"),
];

/// Every column of `plant.csv` of a robot of `legs` legs, with its full name.
pub fn columns(legs: usize) -> Vec<(String, Column)> {
    let mut v: Vec<(String, Column)> = COLUMNS.iter().map(|c| (c.name.to_string(), *c)).collect();
    for i in 1..=legs {
        v.extend(
            FOOT_COLUMNS
                .iter()
                .map(|c| (format!("leg{i}_{}", c.name), *c)),
        );
    }
    v
}

/// The header line of `plant.csv` of a robot of `legs` legs.
pub fn header(legs: usize) -> String {
    columns(legs)
        .into_iter()
        .map(|(n, _)| n)
        .collect::<Vec<_>>()
        .join(",")
}

/// `plant.schema.json`: every column of `plant.csv` (name, unit, type, meaning).
pub fn schema_json(leg: u8, legs: usize) -> serde_json::Value {
    let cols: Vec<serde_json::Value> = columns(legs)
        .into_iter()
        .map(|(name, c)| serde_json::json!({"name": name, "unit": c.unit, "type": c.cell, "meaning": c.meaning}))
        .collect();
    serde_json::json!({
        "file": "plant.csv",
        "rows": format!("one per plant step, of leg {leg} (run.plant_log); fy_feet sums every foot; legN_fx, legN_fy every foot's own"),
        "columns": cols,
    })
}

/// Writes `plant.csv` as the plant steps.
pub struct PlantLog {
    /// The leg logged, 0-based.
    leg: usize,
    out: BufWriter<File>,
    line: String,
    path: String,
}

impl PlantLog {
    /// Creates `path` for leg `leg` (0-based) of `legs` and writes its header.
    pub fn create(path: &Path, leg: usize, legs: usize) -> Result<Self, HilError> {
        let shown = path.display().to_string();
        let f = File::create(path).map_err(|e| HilError::io(shown.clone(), e))?;
        let mut out = BufWriter::with_capacity(1 << 16, f);
        writeln!(out, "{}", header(legs)).map_err(|e| HilError::io(shown.clone(), e))?;
        Ok(Self {
            leg,
            out,
            line: String::with_capacity(256),
            path: shown,
        })
    }

    /// Writes the row of the step `plant` just took.
    pub fn row(&mut self, plant: &plant::Plant) -> Result<(), HilError> {
        let o = plant.leg(self.leg);
        let l = &mut self.line;
        l.clear();
        // n / f_sr, not n times 1 / f_sr: the time's text without float noise.
        crate::log::push_float(l, plant.steps() as f64 / plant.model().plant.rate_hz);
        for x in [o.theta_ddot, o.tau_inertial, o.motor_dot].iter().flatten() {
            l.push(',');
            crate::log::push_float(l, *x);
        }
        for n in o.backlash_impacts {
            let _ = write!(l, ",{n}");
        }
        l.push(',');
        crate::log::push_float(
            l,
            plant.legs().iter().map(|o| o.ground_force[1]).sum::<f64>(),
        );
        for o in plant.legs() {
            for x in o.ground_force {
                l.push(',');
                crate::log::push_float(l, x);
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
