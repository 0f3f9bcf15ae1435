//! The foot force sensor between the plant and the Sensor frame
//! (`sensor.force_filter`, docs/MODEL.md section 7.4): what a leg is told
//! its ground force is. The plant steps at f_sr and the legs sample at
//! f_sc; on stiff ground a landing is a pulse of a few plant steps, so a
//! point sample of the force at the tick is mostly aliasing. A real force
//! sensor (a load cell and its amplifier) averages or low-passes; this
//! models both, and the point sample for comparison.
//!
//! The sensor also keeps the largest forces of every plant step (the
//! summary's `peak_ground_force_n`: the rows, at f_sc, miss the pulses).

use plant::Plant;

/// What the Sensor frame's force is, of the forces at every plant step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceFilter {
    /// The mean over the control period that ends at the tick (a boxcar of
    /// the f_sr / f_sc plant steps since the last tick).
    Mean,
    /// A first-order low-pass at `cutoff_hz`, stepped at the plant rate:
    /// y += a (f - y), a = 1 - exp(-2 pi f_c / f_sr).
    LowPass {
        /// Its cutoff f_c [Hz].
        cutoff_hz: f64,
    },
    /// The force at the tick itself (a point sample: the earlier default).
    Sample,
}

impl ForceFilter {
    /// The filters' names (`sensor.force_filter`), in order.
    pub const NAMES: [&'static str; 3] = ["mean", "lowpass", "sample"];

    /// The filter of `name`, with `cutoff_hz` for the low-pass.
    pub fn by_name(name: &str, cutoff_hz: f64) -> Option<Self> {
        match name {
            "mean" => Some(ForceFilter::Mean),
            "lowpass" => Some(ForceFilter::LowPass { cutoff_hz }),
            "sample" => Some(ForceFilter::Sample),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            ForceFilter::Mean => "mean",
            ForceFilter::LowPass { .. } => "lowpass",
            ForceFilter::Sample => "sample",
        }
    }
}

/// The largest ground forces on any foot, over every plant step [N].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPeaks {
    /// Largest |f_x|.
    pub fx_abs: f64,
    /// Largest f_y.
    pub fy: f64,
    /// Smallest f_y (negative: the ground pulls).
    pub fy_min: f64,
}

/// Every foot's force sensor.
#[derive(Debug, Clone)]
pub struct ForceSensor {
    filter: ForceFilter,
    /// The low-pass's a per plant step.
    a: f64,
    /// Per leg: the sum since the last reading (mean), or the filter's state (low-pass).
    acc: Vec<[f64; 2]>,
    /// Plant steps summed since the last reading.
    n: u32,
    /// The low-pass's state was set from a first sample.
    started: bool,
    /// The largest forces seen at any plant step.
    pub peaks: StepPeaks,
}

impl ForceSensor {
    /// The sensors of `legs` feet, filtering as `filter` says, the plant
    /// stepping at `plant_rate_hz`.
    pub fn new(legs: usize, filter: ForceFilter, plant_rate_hz: f64) -> Self {
        let a = match filter {
            ForceFilter::LowPass { cutoff_hz } => {
                1.0 - (-2.0 * std::f64::consts::PI * cutoff_hz / plant_rate_hz).exp()
            }
            _ => 0.0,
        };
        Self {
            filter,
            a,
            acc: vec![[0.0; 2]; legs],
            n: 0,
            started: false,
            peaks: StepPeaks {
                fx_abs: 0.0,
                fy: 0.0,
                fy_min: f64::INFINITY,
            },
        }
    }

    /// The filter.
    pub fn filter(&self) -> ForceFilter {
        self.filter
    }

    fn peak(&mut self, f: [f64; 2]) {
        self.peaks.fx_abs = self.peaks.fx_abs.max(f[0].abs());
        self.peaks.fy = self.peaks.fy.max(f[1]);
        self.peaks.fy_min = self.peaks.fy_min.min(f[1]);
    }

    /// After every plant step: each foot's force.
    pub fn step(&mut self, plant: &Plant) {
        for i in 0..self.acc.len() {
            let f = plant.ground_force(i);
            self.peak(f);
            match self.filter {
                ForceFilter::Mean => {
                    self.acc[i][0] += f[0];
                    self.acc[i][1] += f[1];
                }
                ForceFilter::LowPass { .. } if self.started => {
                    self.acc[i][0] += self.a * (f[0] - self.acc[i][0]);
                    self.acc[i][1] += self.a * (f[1] - self.acc[i][1]);
                }
                // The first step before any reading: the filter starts there.
                ForceFilter::LowPass { .. } => self.acc[i] = f,
                ForceFilter::Sample => {}
            }
        }
        self.started = true;
        self.n += 1;
    }

    /// At a tick: each foot's reading into `out` [N] (the mean restarts).
    /// Before any plant step (the first tick) every filter reads the force
    /// of the start state.
    pub fn read(&mut self, plant: &Plant, out: &mut Vec<[f64; 2]>) {
        out.clear();
        let first = self.n == 0 && !self.started;
        for i in 0..self.acc.len() {
            let f = match self.filter {
                _ if first => {
                    let f = plant.ground_force(i);
                    self.peak(f);
                    if matches!(self.filter, ForceFilter::LowPass { .. }) {
                        self.acc[i] = f;
                    }
                    f
                }
                ForceFilter::Sample => plant.ground_force(i),
                ForceFilter::Mean if self.n == 0 => plant.ground_force(i),
                ForceFilter::Mean => {
                    let n = f64::from(self.n);
                    let m = [self.acc[i][0] / n, self.acc[i][1] / n];
                    self.acc[i] = [0.0; 2];
                    m
                }
                ForceFilter::LowPass { .. } => self.acc[i],
            };
            out.push(f);
        }
        self.started = true;
        self.n = 0;
    }
}
