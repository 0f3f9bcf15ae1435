//! `summary.json`: what a run did, as one typed value. The engine writes
//! it; `hil-report`, the CLI and the tests read it back through the same
//! type, so a renamed field is a compile error, not a NaN.

use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Every tick ran and nothing went wrong.
    Completed,
    /// Every tick ran, but a leg faulted, a command was missing or a sensor
    /// value was out of its field's range ([`Summary::problems`]).
    Faulted,
    /// It stopped early: a health check (the robot fell, every leg faulted,
    /// no command arrived), divergence, a lost link, a timeout.
    Failed,
    /// Stopped by the user (Ctrl-C); the logs up to there are complete.
    #[serde(alias = "interrupted")]
    Stopped,
}

impl Status {
    /// The word in summary.json.
    pub fn name(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Faulted => "faulted",
            Status::Failed => "failed",
            Status::Stopped => "stopped",
        }
    }
}

/// The kinds of [`Problem`], in the order [`Problem::kind`] lists them.
pub const PROBLEM_KINDS: &[&str] = &[
    "leg_fault",
    "missing_commands",
    "sensor_not_finite",
    "sensor_out_of_range",
    "fell",
    "all_legs_faulted",
    "silent",
    "diverged",
    "link",
    "rpdo_missing",
];

/// What went wrong in a run, of which kind, when and where.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Problem {
    /// `leg_fault`, `missing_commands`, `sensor_not_finite`,
    /// `sensor_out_of_range`, `fell`, `all_legs_faulted`, `silent`,
    /// `diverged`, `link` or `rpdo_missing` ([`PROBLEM_KINDS`]).
    pub kind: String,
    /// The first tick it was seen.
    pub tick: u32,
    /// That tick's time [s].
    pub t_s: f64,
    /// The leg (1-based), if one leg.
    pub leg: Option<u8>,
    /// What happened, in words.
    pub message: String,
}

impl PeakForce {
    /// Not measured (NaN, null in JSON).
    pub fn unmeasured() -> Self {
        Self {
            fx_abs: f64::NAN,
            fy: f64::NAN,
            fy_min: f64::NAN,
        }
    }
}

/// A field missing from an older summary.json: not measured.
fn nan() -> f64 {
    f64::NAN
}

/// `null` (what serde_json writes for a non-finite number) reads as NaN.
fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Tracking errors of the run, RMS over every leg and tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tracking {
    /// Hip position relative to the body centre, against the plan's [m].
    pub hip_rms_m: f64,
    /// Foot position relative to its hip, against the plan's [m]: the joint
    /// controller's error, flat over the run's length.
    pub foot_rms_m: f64,
    /// Hip position against the plan in the world frame [m] (includes the
    /// body lagging the plan, so it grows with the run's length).
    #[serde(default, deserialize_with = "nan_if_null")]
    pub hip_world_rms_m: f64,
    /// Foot position against the plan in the world frame [m].
    #[serde(default, deserialize_with = "nan_if_null")]
    pub foot_world_rms_m: f64,
    /// Largest hip position error against the plan (eq. 3) in the world frame [m].
    #[serde(default = "nan", deserialize_with = "nan_if_null")]
    pub hip_world_max_m: f64,
    /// Largest foot position error against the plan in the world frame [m].
    #[serde(default = "nan", deserialize_with = "nan_if_null")]
    pub foot_world_max_m: f64,
    /// Joint angles against the inverse kinematics of the plan (hip, knee) [rad].
    pub joint_rms_rad: [f64; 2],
}

/// The largest ground forces on any foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeakForce {
    /// Largest |f_x| [N].
    pub fx_abs: f64,
    /// Largest f_y [N].
    pub fy: f64,
    /// Smallest f_y (negative: the ground pulls) [N].
    #[serde(deserialize_with = "nan_if_null")]
    pub fy_min: f64,
}

/// The energy ledger at the end of the run [J].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Energy {
    /// Kinetic energy.
    pub kinetic: f64,
    /// Potential energy (gravity, springs).
    pub potential: f64,
    /// Dissipated by dampers, friction and impacts.
    pub dissipated: f64,
    /// Work done by the actuators.
    pub actuator_work: f64,
    /// Change of (kinetic + potential + dissipated - actuator work) since
    /// the start: the integrator's error.
    pub balance_drift: f64,
}

/// A leg's state change or fault, as its Status frames reported it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StateChange {
    /// The tick it happened (for a fault: the tick the leg reported).
    pub tick: u32,
    /// The tick the plant saw it.
    pub seen_tick: u32,
    /// The leg (1-based).
    pub leg: u8,
    /// The state reported.
    pub state: String,
    /// The fault reported (`NONE` for a plain state change).
    pub fault: String,
}

/// Bus traffic of the run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bus {
    /// Frames in bus.log.
    pub frames_logged: u64,
    /// Frames the plant sent.
    pub frames_to_controllers: u64,
    /// Frames the plant received.
    pub frames_from_controllers: u64,
    /// Bytes on the wire sent.
    pub bytes_out: u64,
    /// Bytes on the wire received.
    pub bytes_in: u64,
    /// Receive-side decode failures.
    pub decode_errors: u64,
    /// Command frames applied.
    pub commands_used: u64,
    /// Frames rejected (stale, duplicate, malformed).
    pub frames_rejected: u64,
    /// Status frames received.
    pub status_frames: u64,
    /// Heartbeats received.
    pub heartbeats: u64,
    /// Accepted ConfigAck frames repeated after the handshake (answers to
    /// a configuration the plant re-sent before the first answer came).
    #[serde(default)]
    pub repeated_acks: u64,
    /// Sensor values sent flagged "not available" (not finite).
    pub sensor_values_flagged: u64,
    /// Sensor values beyond their field's range, sent as its end.
    #[serde(default)]
    pub sensor_values_saturated: u64,
}

/// A sensor value beyond its field's range, sent saturated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorSaturation {
    /// The tick.
    pub tick: u32,
    /// The leg (1-based).
    pub leg: u8,
    /// The Sensor frame's field (`FX`, `FY`, `THETA1`, `THETA2`).
    pub signal: String,
    /// The plant's value [N or rad].
    pub value: f64,
    /// The value sent: the field's end [N or rad].
    pub limit: f64,
}

/// A controller configured again during the run (after a reset).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reconfiguration {
    /// The leg.
    pub leg: u8,
    /// The tick the configuration was sent.
    pub tick_sent: u32,
    /// The tick it was acknowledged (None: never).
    pub tick_acknowledged: Option<u32>,
}

/// Median, 99th percentile and maximum of a sample [us].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Percentiles {
    /// Samples.
    pub n: usize,
    /// Median.
    #[serde(default)]
    pub median: Option<f64>,
    /// 99th percentile.
    #[serde(default)]
    pub p99: Option<f64>,
    /// Maximum.
    #[serde(default)]
    pub max: Option<f64>,
}

impl Percentiles {
    /// Of `v` (sorts it).
    pub fn of(v: &mut [f64]) -> Self {
        if v.is_empty() {
            return Self {
                n: 0,
                median: None,
                p99: None,
                max: None,
            };
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Self {
            n: v.len(),
            median: Some(at(0.5)),
            p99: Some(at(0.99)),
            max: Some(v[v.len() - 1]),
        }
    }
}

/// What a real-time run measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Realtime {
    /// The control period [us].
    pub period_us: f64,
    /// The share of it the plant waits for commands [us].
    pub deadline_us: f64,
    /// Command round trips.
    pub round_trip_us: Percentiles,
    /// How late each tick opened.
    pub tick_start_jitter_us: Percentiles,
    /// Ticks with at least one missing command.
    pub deadline_misses: u64,
    /// Commands missing at their deadline.
    pub missing_commands: u64,
    /// `hold` or `zero`.
    pub missing_command_policy: String,
    /// Stalls longer than a whole period.
    pub overruns: u64,
    /// Commands read after their deadline (logged, not applied).
    pub late_commands: u64,
    /// Ticks the plant itself opened late (the schedule slipped).
    pub plant_stalls: u64,
    /// The longest stall [us].
    pub max_stall_us: f64,
    /// Total slip of the schedule [ms].
    pub slip_ms: f64,
    /// The first stalls and misses, with times (to lay beside a kernel trace).
    pub events: serde_json::Value,
    /// The scheduling the plant's loop got.
    pub scheduling: serde_json::Value,
    /// CPU pinning and where the unbound kernel workers ran.
    pub cpu: serde_json::Value,
    /// The loop's nice value.
    pub nice: i8,
    /// What else took the CPU meanwhile.
    pub machine: serde_json::Value,
    /// `spin` or `sleep`.
    pub wait: String,
}

/// The emulated firmware's figures, or why there are none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Firmware {
    /// What the firmware reported.
    Figures(crate::transport::firmware::FirmwareFigures),
    /// Why it reported nothing.
    Error {
        /// The reason.
        error: String,
    },
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How the run ended.
    pub status: Status,
    /// Why it failed, if it did.
    pub failure: Option<String>,
    /// What went wrong, first seen first: faults, missing commands,
    /// sensor values out of range, the health check that stopped the run.
    #[serde(default)]
    pub problems: Vec<Problem>,
    /// The run was told to expect faults (`run.expect_faults`,
    /// `--expect-faults`): a faulted run exits 0.
    #[serde(default)]
    pub faults_expected: bool,
    /// Ticks completed (rows of ticks.csv).
    pub ticks: u32,
    /// Simulated time [s].
    pub simulated_time_s: f64,
    /// Wall time, logs included [s].
    pub wall_time_s: f64,
    /// Simulated over wall time.
    pub real_time_factor: f64,
    /// `lockstep` or `realtime`.
    pub mode: String,
    /// The transport (`inproc`, `pty`, `can:vcan0`, ...).
    pub transport: String,
    /// Legs.
    pub legs: usize,
    /// The gait's name.
    pub gait: String,
    /// Duty factor beta.
    pub duty_factor: f64,
    /// The foot trajectory's name.
    pub trajectory: String,
    /// The joint law's name (`controller.law`).
    pub law: String,
    /// Force feedback on.
    pub force_feedback: bool,
    /// Distance walked by the body centre [m].
    pub distance_m: f64,
    /// The plan's distance: V_F times the simulated time [m].
    pub planned_distance_m: f64,
    /// How far the body fell behind the plan: planned less walked [m].
    #[serde(default, deserialize_with = "nan_if_null")]
    pub distance_lag_m: f64,
    /// Mean body height [m].
    pub mean_body_height_m: f64,
    /// Its standard deviation [m].
    pub body_height_std_m: f64,
    /// The window of the height figures.
    pub body_height_window: String,
    /// Lowest body height after the first cycle [m].
    pub body_height_min_m: Option<f64>,
    /// Highest body height after the first cycle [m].
    pub body_height_max_m: Option<f64>,
    /// Tracking errors.
    pub tracking: Tracking,
    /// Peak |tau command| (hip, knee) over all legs [N m].
    pub peak_torque_nm: [f64; 2],
    /// Peak ground forces over every plant step (the landing pulses of
    /// stiff ground last a few plant steps).
    pub peak_ground_force_n: PeakForce,
    /// Peak ground forces over the logged rows only (at f_sc, as ticks.csv
    /// shows them; below the plant steps' peaks).
    #[serde(default = "PeakForce::unmeasured")]
    pub peak_ground_force_rows_n: PeakForce,
    /// The energy ledger.
    pub energy_j: Energy,
    /// Mean over ticks of the summed absolute actuator power [W].
    pub mean_abs_power_w: f64,
    /// The mean absolute energy per distance travelled [J/m] (docs/MODEL.md);
    /// null unless the body moved forward.
    #[serde(default = "nan", deserialize_with = "nan_if_null")]
    pub energy_per_distance_j_per_m: f64,
    /// Ticks with at least one saturated joint command.
    pub saturated_ticks: u64,
    /// Leg commands missing at their tick.
    pub missing_commands: u64,
    /// Gear impacts of all joints.
    pub backlash_impacts: u64,
    /// Faults the legs reported.
    pub faults: Vec<StateChange>,
    /// How many.
    pub fault_count: usize,
    /// Every state change the legs reported.
    pub state_changes: Vec<StateChange>,
    /// Bus traffic.
    pub bus: Bus,
    /// The first sensor values sent saturated.
    #[serde(default)]
    pub sensor_saturations: Vec<SensorSaturation>,
    /// SHA-256 of ticks.csv (lowercase hex); empty when `run.log` wrote no
    /// ticks.csv.
    pub log_sha256: String,
    /// The logs written (`run.log`: csv, mcap, csv,mcap or none).
    #[serde(default)]
    pub log: String,
    /// Every how many ticks a row was logged (`run.log_rate`) [tick].
    #[serde(default)]
    pub log_rate: u32,
    /// The logged rows' fingerprint for every `run.log` choice: FNV-1a
    /// (64-bit) over each cell's 64-bit word in ticks.csv's order (an f64's
    /// bits, an f32 widened to f64, an integer as is), 16 hex digits.
    #[serde(default)]
    pub rows_hash: String,
    /// The program that ran it: version, git commit, dirty flag.
    #[serde(default)]
    pub source: crate::source::Source,
    /// Real-time figures (real-time runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub realtime: Option<Realtime>,
    /// Injected faults by kind (runs with faults only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faults_injected: Option<BTreeMap<String, u64>>,
    /// Controllers configured again during the run (runs with faults only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reconfigurations: Option<Vec<Reconfiguration>>,
    /// The emulated firmware's figures (`--transport qemu` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub firmware: Option<Firmware>,
}

impl Default for Summary {
    /// A summary of nothing: no ticks, every figure NaN, status completed.
    fn default() -> Self {
        let nan = f64::NAN;
        Self {
            status: Status::Completed,
            failure: None,
            problems: Vec::new(),
            faults_expected: false,
            ticks: 0,
            simulated_time_s: 0.0,
            wall_time_s: 0.0,
            real_time_factor: nan,
            mode: "lockstep".into(),
            transport: "inproc".into(),
            legs: 0,
            gait: String::new(),
            duty_factor: nan,
            trajectory: String::new(),
            law: String::new(),
            force_feedback: false,
            distance_m: nan,
            planned_distance_m: nan,
            distance_lag_m: nan,
            mean_body_height_m: nan,
            body_height_std_m: nan,
            body_height_window: String::new(),
            body_height_min_m: None,
            body_height_max_m: None,
            tracking: Tracking {
                hip_rms_m: nan,
                foot_rms_m: nan,
                hip_world_rms_m: nan,
                foot_world_rms_m: nan,
                hip_world_max_m: nan,
                foot_world_max_m: nan,
                joint_rms_rad: [nan; 2],
            },
            peak_torque_nm: [nan; 2],
            peak_ground_force_n: PeakForce::unmeasured(),
            peak_ground_force_rows_n: PeakForce::unmeasured(),
            energy_j: Energy {
                kinetic: nan,
                potential: nan,
                dissipated: nan,
                actuator_work: nan,
                balance_drift: nan,
            },
            mean_abs_power_w: nan,
            energy_per_distance_j_per_m: nan,
            saturated_ticks: 0,
            missing_commands: 0,
            backlash_impacts: 0,
            faults: Vec::new(),
            fault_count: 0,
            state_changes: Vec::new(),
            bus: Bus {
                frames_logged: 0,
                frames_to_controllers: 0,
                frames_from_controllers: 0,
                bytes_out: 0,
                bytes_in: 0,
                decode_errors: 0,
                commands_used: 0,
                frames_rejected: 0,
                status_frames: 0,
                heartbeats: 0,
                repeated_acks: 0,
                sensor_values_flagged: 0,
                sensor_values_saturated: 0,
            },
            sensor_saturations: Vec::new(),
            log_sha256: String::new(),
            log: String::new(),
            log_rate: 1,
            rows_hash: String::new(),
            source: crate::source::get().clone(),
            realtime: None,
            faults_injected: None,
            reconfigurations: None,
            firmware: None,
        }
    }
}

impl Summary {
    /// Reads `summary.json` text.
    pub fn parse(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| format!("summary.json: {e}"))
    }

    /// Reads a run folder's `summary.json`.
    pub fn read(dir: &std::path::Path) -> Result<Self, String> {
        let path = dir.join("summary.json");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The JSON text written to `summary.json` (pretty, newline-terminated).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary serialises") + "\n"
    }
}
