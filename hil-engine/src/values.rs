//! The summary's values by name, held once: the names a scenario check
//! (`distance_m >= 2.9`), a sweep's columns (`hil-report`'s `INDICES`),
//! `hil objective` and the plots use. Each entry is read from the typed
//! [`Summary`] by a function, so a renamed field is a compile error here
//! and not a check that silently measures nothing. docs/SCENARIOS.md lists
//! the same table (a test keeps them together).

use crate::summary::{Firmware, Percentiles, Realtime, Summary};
use std::fmt;

/// What a check measured.
#[derive(Debug, Clone, PartialEq)]
pub enum Measured {
    /// A number.
    Number(f64),
    /// true or false.
    Bool(bool),
    /// A word or text (a status, faults with their ticks).
    Text(String),
    /// `first(...)`: the condition never held in the window.
    Never,
    /// Nothing to measure, and why (a value this run did not measure, no
    /// rows in the window, an unreadable ticks.csv).
    Absent(String),
}

impl fmt::Display for Measured {
    /// Numbers in full (shortest round-trip) precision.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Measured::Number(x) => write!(f, "{x}"),
            Measured::Bool(b) => write!(f, "{b}"),
            Measured::Text(t) => write!(f, "{t}"),
            Measured::Never => write!(f, "never"),
            Measured::Absent(why) => write!(f, "absent ({why})"),
        }
    }
}

impl Measured {
    /// Short form for a table: numbers to 6 significant digits.
    pub fn short(&self) -> String {
        match self {
            Measured::Number(x) => short_number(*x),
            Measured::Absent(why) => format!("absent: {why}"),
            m => m.to_string(),
        }
    }
}

/// `x` to 6 significant digits, without trailing zeros (integers as integers).
pub fn short_number(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == x.trunc() && x.abs() < 1e15 {
        return format!("{x:.0}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..15).contains(&magnitude) {
        return format!("{x:.5e}");
    }
    let decimals = (5 - magnitude).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// What kind of value an entry is, and so what it compares with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number: `<`, `<=`, `>`, `>=`, `==`, `!=` a number, or `in [LO, HI]`.
    Number,
    /// A word (`completed`, `pty`, a hash): `==` or `!=` a word.
    Word,
    /// `true` or `false`: `==` or `!=`.
    Bool,
}

/// Which runs have the value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Only {
    /// Every run.
    Always,
    /// Real-time runs (`run.mode = "realtime"`).
    Realtime,
    /// Runs with faults injected (`[faults]`).
    Faults,
    /// Runs over `--transport qemu` (the firmware's figures).
    Qemu,
}

impl Only {
    /// The runs, in words (for an error).
    pub fn runs(self) -> &'static str {
        match self {
            Only::Always => "every run",
            Only::Realtime => "real-time runs (run.mode = \"realtime\")",
            Only::Faults => "runs with faults injected ([faults])",
            Only::Qemu => "runs over the qemu transport (run.transport = \"qemu\")",
        }
    }
}

/// One value a check may name.
#[derive(Clone, Copy)]
pub struct Entry {
    /// Its name in a check (summary.json's path to it).
    pub name: &'static str,
    /// Number, word or true/false.
    pub kind: Kind,
    /// Its unit (empty: a count or no unit).
    pub unit: &'static str,
    /// What it is.
    pub meaning: &'static str,
    /// Which runs have it.
    pub only: Only,
    /// Reads it from a summary.
    pub get: fn(&Summary) -> Measured,
}

fn n(x: f64) -> Measured {
    Measured::Number(x)
}

fn count(x: u64) -> Measured {
    Measured::Number(x as f64)
}

fn word(w: &str) -> Measured {
    Measured::Text(w.to_string())
}

fn opt(x: Option<f64>, why: &str) -> Measured {
    x.map_or_else(|| Measured::Absent(why.into()), Measured::Number)
}

fn rt(s: &Summary, f: fn(&Realtime) -> Measured) -> Measured {
    s.realtime
        .as_ref()
        .map_or_else(|| Measured::Absent("not a real-time run".into()), f)
}

fn pct(p: &Percentiles, f: fn(&Percentiles) -> Option<f64>) -> Measured {
    opt(f(p), "no samples")
}

fn fw(s: &Summary, f: fn(&crate::transport::firmware::FirmwareFigures) -> Measured) -> Measured {
    match &s.firmware {
        Some(Firmware::Figures(x)) => f(x),
        Some(Firmware::Error { error }) => {
            Measured::Absent(format!("the firmware gave no figures: {error}"))
        }
        None => Measured::Absent("not a run over the qemu transport".into()),
    }
}

/// Injected faults of one kind (0 if none of that kind was injected).
fn injected(s: &Summary, kind: &str) -> Measured {
    s.faults_injected.as_ref().map_or_else(
        || Measured::Absent("no faults injected".into()),
        |m| count(m.get(kind).copied().unwrap_or(0)),
    )
}

const fn e(
    name: &'static str,
    kind: Kind,
    unit: &'static str,
    meaning: &'static str,
    only: Only,
    get: fn(&Summary) -> Measured,
) -> Entry {
    Entry {
        name,
        kind,
        unit,
        meaning,
        only,
        get,
    }
}

use Kind::{Bool, Number as Num, Word};
use Only::{Always as A, Faults as F, Qemu as Q, Realtime as R};

/// Every value a check may name, in summary.json's order.
pub const VALUES: &[Entry] = &[
    e("status", Word, "", "how the run ended: completed, faulted, failed or stopped", A, |s| word(s.status.name())),
    e("problems", Num, "", "how many problems the run had (leg faults, missing commands, sensor values out of range, the check that stopped it); see `problem KIND`", A, |s| count(s.problems.len() as u64)),
    e("faults_expected", Bool, "", "the run was told to expect faults (run.expect_faults)", A, |s| Measured::Bool(s.faults_expected)),
    e("ticks", Num, "", "control ticks completed (rows of ticks.csv)", A, |s| count(u64::from(s.ticks))),
    e("simulated_time_s", Num, "s", "simulated time", A, |s| n(s.simulated_time_s)),
    e("wall_time_s", Num, "s", "wall time (not deterministic: depends on the machine)", A, |s| n(s.wall_time_s)),
    e("real_time_factor", Num, "", "simulated over wall time (not deterministic)", A, |s| n(s.real_time_factor)),
    e("mode", Word, "", "lockstep or realtime", A, |s| word(&s.mode)),
    e("transport", Word, "", "the transport (inproc, pty, can:vcan0, qemu, ...)", A, |s| word(&s.transport)),
    e("legs", Num, "", "legs of the robot", A, |s| count(s.legs as u64)),
    e("gait", Word, "", "the gait's name", A, |s| word(&s.gait)),
    e("duty_factor", Num, "", "duty factor beta", A, |s| n(s.duty_factor)),
    e("trajectory", Word, "", "the foot trajectory's name", A, |s| word(&s.trajectory)),
    e("law", Word, "", "the joint law's name (controller.law)", A, |s| word(&s.law)),
    e("force_feedback", Bool, "", "force feedback on", A, |s| Measured::Bool(s.force_feedback)),
    e("distance_m", Num, "m", "distance walked by the body centre", A, |s| n(s.distance_m)),
    e("planned_distance_m", Num, "m", "the plan's distance, V_F times the simulated time", A, |s| n(s.planned_distance_m)),
    e("distance_lag_m", Num, "m", "planned less walked distance", A, |s| n(s.distance_lag_m)),
    e("mean_body_height_m", Num, "m", "mean body height (after the first gait cycle)", A, |s| n(s.mean_body_height_m)),
    e("body_height_std_m", Num, "m", "standard deviation of the body height", A, |s| n(s.body_height_std_m)),
    e("body_height_min_m", Num, "m", "lowest body height after the first gait cycle", A, |s| opt(s.body_height_min_m, "the run is shorter than one gait cycle")),
    e("body_height_max_m", Num, "m", "highest body height after the first gait cycle", A, |s| opt(s.body_height_max_m, "the run is shorter than one gait cycle")),
    e("tracking.hip_rms_m", Num, "m", "RMS hip position error relative to the body centre", A, |s| n(s.tracking.hip_rms_m)),
    e("tracking.foot_rms_m", Num, "m", "RMS foot position error relative to its hip", A, |s| n(s.tracking.foot_rms_m)),
    e("tracking.hip_world_rms_m", Num, "m", "RMS hip position error in the world frame", A, |s| n(s.tracking.hip_world_rms_m)),
    e("tracking.foot_world_rms_m", Num, "m", "RMS foot position error in the world frame", A, |s| n(s.tracking.foot_world_rms_m)),
    e("tracking.hip_world_max_m", Num, "m", "largest hip position error in the world frame (against eq. 3)", A, |s| n(s.tracking.hip_world_max_m)),
    e("tracking.foot_world_max_m", Num, "m", "largest foot position error in the world frame", A, |s| n(s.tracking.foot_world_max_m)),
    e("tracking.joint_rms_rad[0]", Num, "rad", "RMS hip joint angle error", A, |s| n(s.tracking.joint_rms_rad[0])),
    e("tracking.joint_rms_rad[1]", Num, "rad", "RMS knee joint angle error", A, |s| n(s.tracking.joint_rms_rad[1])),
    e("peak_torque_nm[0]", Num, "N m", "peak |tau command| of the hips", A, |s| n(s.peak_torque_nm[0])),
    e("peak_torque_nm[1]", Num, "N m", "peak |tau command| of the knees", A, |s| n(s.peak_torque_nm[1])),
    e("peak_ground_force_n.fx_abs", Num, "N", "largest |f_x| on any foot, over every plant step", A, |s| n(s.peak_ground_force_n.fx_abs)),
    e("peak_ground_force_n.fy", Num, "N", "largest f_y on any foot, over every plant step", A, |s| n(s.peak_ground_force_n.fy)),
    e("peak_ground_force_n.fy_min", Num, "N", "smallest f_y on any foot, over every plant step", A, |s| n(s.peak_ground_force_n.fy_min)),
    e("peak_ground_force_rows_n.fx_abs", Num, "N", "largest |f_x| on any foot in the logged rows (at f_sc)", A, |s| n(s.peak_ground_force_rows_n.fx_abs)),
    e("peak_ground_force_rows_n.fy", Num, "N", "largest f_y on any foot in the logged rows (at f_sc)", A, |s| n(s.peak_ground_force_rows_n.fy)),
    e("peak_ground_force_rows_n.fy_min", Num, "N", "smallest f_y on any foot in the logged rows (at f_sc)", A, |s| n(s.peak_ground_force_rows_n.fy_min)),
    e("energy_j.kinetic", Num, "J", "kinetic energy at the end", A, |s| n(s.energy_j.kinetic)),
    e("energy_j.potential", Num, "J", "potential energy at the end", A, |s| n(s.energy_j.potential)),
    e("energy_j.dissipated", Num, "J", "energy dissipated by dampers, friction and impacts", A, |s| n(s.energy_j.dissipated)),
    e("energy_j.actuator_work", Num, "J", "work done by the actuators", A, |s| n(s.energy_j.actuator_work)),
    e("energy_j.balance_drift", Num, "J", "the energy ledger's drift (the integrator's error)", A, |s| n(s.energy_j.balance_drift)),
    e("mean_abs_power_w", Num, "W", "mean summed absolute actuator power", A, |s| n(s.mean_abs_power_w)),
    e("energy_per_distance_j_per_m", Num, "J/m", "mean absolute energy per distance travelled: the actuators' summed |power| integrated over the run, over the distance (docs/MODEL.md)", A, |s| n(s.energy_per_distance_j_per_m)),
    e("saturated_ticks", Num, "", "ticks with at least one saturated joint command", A, |s| count(s.saturated_ticks)),
    e("missing_commands", Num, "", "leg commands missing at their tick", A, |s| count(s.missing_commands)),
    e("backlash_impacts", Num, "", "gear impacts of all joints", A, |s| count(s.backlash_impacts)),
    e("fault_count", Num, "", "faults the legs reported (see `fault [CODE] on leg N`)", A, |s| count(s.fault_count as u64)),
    e("state_changes", Num, "", "state changes the legs reported", A, |s| count(s.state_changes.len() as u64)),
    e("bus.frames_logged", Num, "", "frames in bus.log", A, |s| count(s.bus.frames_logged)),
    e("bus.frames_to_controllers", Num, "", "frames the plant sent", A, |s| count(s.bus.frames_to_controllers)),
    e("bus.frames_from_controllers", Num, "", "frames the plant received", A, |s| count(s.bus.frames_from_controllers)),
    e("bus.bytes_out", Num, "B", "bytes on the wire sent", A, |s| count(s.bus.bytes_out)),
    e("bus.bytes_in", Num, "B", "bytes on the wire received", A, |s| count(s.bus.bytes_in)),
    e("bus.decode_errors", Num, "", "receive-side decode failures", A, |s| count(s.bus.decode_errors)),
    e("bus.commands_used", Num, "", "command frames applied", A, |s| count(s.bus.commands_used)),
    e("bus.frames_rejected", Num, "", "frames rejected (stale, duplicate, malformed)", A, |s| count(s.bus.frames_rejected)),
    e("bus.status_frames", Num, "", "Status frames received", A, |s| count(s.bus.status_frames)),
    e("bus.heartbeats", Num, "", "heartbeats received", A, |s| count(s.bus.heartbeats)),
    e("bus.repeated_acks", Num, "", "accepted configuration answers repeated after the handshake (the plant re-sent the configuration before the first answer came; not rejected)", A, |s| count(s.bus.repeated_acks)),
    e("bus.sensor_values_flagged", Num, "", "sensor values sent as not available (not finite)", A, |s| count(s.bus.sensor_values_flagged)),
    e("bus.sensor_values_saturated", Num, "", "sensor values beyond their field, sent as its end", A, |s| count(s.bus.sensor_values_saturated)),
    e("sensor_saturations", Num, "", "sensor saturations listed in summary.json (the first ones)", A, |s| count(s.sensor_saturations.len() as u64)),
    e("realtime.deadline_misses", Num, "", "ticks with at least one missing command", R, |s| rt(s, |r| count(r.deadline_misses))),
    e("realtime.missing_commands", Num, "", "commands missing at their deadline", R, |s| rt(s, |r| count(r.missing_commands))),
    e("realtime.overruns", Num, "", "stalls longer than a whole period", R, |s| rt(s, |r| count(r.overruns))),
    e("realtime.late_commands", Num, "", "commands read after their deadline", R, |s| rt(s, |r| count(r.late_commands))),
    e("realtime.plant_stalls", Num, "", "ticks the plant opened late", R, |s| rt(s, |r| count(r.plant_stalls))),
    e("realtime.max_stall_us", Num, "us", "the longest stall", R, |s| rt(s, |r| n(r.max_stall_us))),
    e("realtime.slip_ms", Num, "ms", "total slip of the schedule", R, |s| rt(s, |r| n(r.slip_ms))),
    e("realtime.round_trip_us.median", Num, "us", "median command round trip", R, |s| rt(s, |r| pct(&r.round_trip_us, |p| p.median))),
    e("realtime.round_trip_us.p99", Num, "us", "99th percentile command round trip", R, |s| rt(s, |r| pct(&r.round_trip_us, |p| p.p99))),
    e("realtime.round_trip_us.max", Num, "us", "longest command round trip", R, |s| rt(s, |r| pct(&r.round_trip_us, |p| p.max))),
    e("realtime.tick_start_jitter_us.median", Num, "us", "median lateness of a tick's start", R, |s| rt(s, |r| pct(&r.tick_start_jitter_us, |p| p.median))),
    e("realtime.tick_start_jitter_us.p99", Num, "us", "99th percentile lateness of a tick's start", R, |s| rt(s, |r| pct(&r.tick_start_jitter_us, |p| p.p99))),
    e("realtime.tick_start_jitter_us.max", Num, "us", "largest lateness of a tick's start", R, |s| rt(s, |r| pct(&r.tick_start_jitter_us, |p| p.max))),
    e("faults_injected.loss", Num, "", "frames lost at random", F, |s| injected(s, "loss")),
    e("faults_injected.burst", Num, "", "frames lost in bursts", F, |s| injected(s, "burst")),
    e("faults_injected.delay", Num, "", "frames delayed", F, |s| injected(s, "delay")),
    e("faults_injected.duplicate", Num, "", "frames duplicated", F, |s| injected(s, "duplicate")),
    e("faults_injected.reorder", Num, "", "frames reordered", F, |s| injected(s, "reorder")),
    e("faults_injected.corrupt", Num, "", "frames corrupted", F, |s| injected(s, "corrupt")),
    e("faults_injected.silence", Num, "", "frames dropped while a leg is silenced", F, |s| injected(s, "silence")),
    e("faults_injected.reset", Num, "", "controller resets", F, |s| injected(s, "reset")),
    e("faults_injected.stall", Num, "", "controller stalls", F, |s| injected(s, "stall")),
    e("reconfigurations", Num, "", "controllers configured again during the run", F, |s| count(s.reconfigurations.as_ref().map_or(0, Vec::len) as u64)),
    e("firmware.instructions_per_tick_median", Num, "", "median instructions per leg per controller tick", Q, |s| fw(s, |f| count(f.instructions_per_tick_median))),
    e("firmware.instructions_per_tick_max", Num, "", "most instructions of one leg in one controller tick", Q, |s| fw(s, |f| count(f.instructions_per_tick_max))),
    e("firmware.within_budget", Bool, "", "the most instructions of a tick are within the budget", Q, |s| fw(s, |f| Measured::Bool(f.within_budget))),
    e("log_sha256", Word, "", "SHA-256 of ticks.csv (lockstep: the run's fingerprint)", A, |s| word(&s.log_sha256)),
];

/// The entry named `name`.
pub fn find(name: &str) -> Option<&'static Entry> {
    VALUES.iter().find(|e| e.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_read_a_default_summary() {
        let s = Summary::default();
        for (i, v) in VALUES.iter().enumerate() {
            assert!(
                VALUES[..i].iter().all(|w| w.name != v.name),
                "{} twice",
                v.name
            );
            let m = (v.get)(&s);
            let optional = v.only != Only::Always
                || matches!(v.name, "body_height_min_m" | "body_height_max_m");
            let fits = match (v.kind, &m) {
                (Kind::Number, Measured::Number(_))
                | (Kind::Word, Measured::Text(_))
                | (Kind::Bool, Measured::Bool(_)) => true,
                (_, Measured::Absent(_)) => optional,
                _ => false,
            };
            assert!(fits, "{}: {m:?}", v.name);
        }
    }
}
