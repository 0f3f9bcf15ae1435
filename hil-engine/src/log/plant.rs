//! `plant.csv`: one leg's joint signals (and the feet's vertical force) at
//! every plant step (`run.plant_log`),
//! for what the 2 kHz rows cannot show: the gear impacts' chattering lies
//! above the control rate's Nyquist frequency.
//!
//! | column | unit | meaning |
//! |---|---|---|
//! | `t` | s | plant time at the end of the step |
//! | `theta1_ddot`, `theta2_ddot` | rad/s^2 | link accelerations (hip, knee) |
//! | `tau1_I`, `tau2_I` | N m | joint rows of H q'' (the inertial torque) |
//! | `motor1_dot`, `motor2_dot` | rad/s | motor rates |
//! | `impacts1`, `impacts2` | | cumulative backlash gear impacts |
//! | `fy_feet` | N | the vertical ground force on all feet (the weight check at the plant rate: its mean against m g) |

use crate::error::HilError;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The header line of `plant.csv`.
pub const HEADER: &str =
    "t,theta1_ddot,theta2_ddot,tau1_I,tau2_I,motor1_dot,motor2_dot,impacts1,impacts2,fy_feet";

/// Writes `plant.csv` as the plant steps.
pub struct PlantLog {
    /// The leg logged, 0-based.
    leg: usize,
    out: BufWriter<File>,
    line: String,
    path: String,
}

impl PlantLog {
    /// Creates `path` for leg `leg` (0-based) and writes its header.
    pub fn create(path: &Path, leg: usize) -> Result<Self, HilError> {
        let shown = path.display().to_string();
        let f = File::create(path).map_err(|e| HilError::io(shown.clone(), e))?;
        let mut out = BufWriter::with_capacity(1 << 16, f);
        writeln!(out, "{HEADER}").map_err(|e| HilError::io(shown.clone(), e))?;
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
        crate::log::push_float(l, plant.time());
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
