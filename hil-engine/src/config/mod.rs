//! The run configuration: one TOML document whose sections and keys are
//! those of `reference/paper-tables.toml` wherever they overlap, plus the
//! plant's `[plant]` section and the host's `[run]` section.
//!
//! `[robot]`, `[joint]`, `[ground]`, `[[soil]]` and `[plant]` become the
//! plant's model through its typed parameter API ([`model`]); this module
//! reads `[locomotion]`, `[controller]`, `[pade]` and `[run]`, and builds
//! one controller configuration per leg.

mod faults;
pub mod keys;
pub mod model;
pub mod overrides;
pub mod section;
pub mod show;

pub use crate::error::ConfigError;

use crate::config::overrides::Override;
use crate::config::section::Section;
use controller::config::{
    Gait, JointGains, LegConfig, Recovery, SafeOutput, TimeOrigin, Trajectory,
};
use std::path::Path;
use toml::{Table, Value};

/// The sections of the host's keys (the plant's: [`model::sections`]).
pub const HOST_SECTIONS: &[&str] = &[
    "locomotion",
    "controller",
    "pade",
    "run",
    "sensor",
    "bus",
    "faults",
    "qemu",
];

/// How the plant and the controllers are paced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The plant waits for every command of tick k before it advances.
    Lockstep,
    /// The plant advances with the wall clock at the control rate.
    Realtime,
}

/// What the plant applies for a leg whose command for a tick did not arrive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissingCommand {
    /// Keep applying the last command received (zero-order hold).
    Hold,
    /// Apply zero torque.
    Zero,
}

pub use crate::transport::TransportKind;

/// Settings of the host program itself (`[run]`).
#[derive(Debug, Clone)]
pub struct RunSettings {
    /// Simulated duration [s].
    pub duration_s: f64,
    /// Lockstep or real time.
    pub mode: Mode,
    /// The transport.
    pub transport: TransportKind,
    /// How long the plant waits for a command in lockstep before it gives up [s].
    pub lockstep_timeout_s: f64,
    /// The missing-command policy (`run.missing_command`, default hold).
    pub missing_command: MissingCommand,
    /// With faults injected: how long lockstep waits for one tick's command
    /// before it applies the missing-command policy [s].
    pub command_timeout_s: f64,
    /// `hil plant`: how long to wait for the legs to answer; 0 = no limit [s].
    pub connect_timeout_s: f64,
    /// Faults are expected: a faulted run exits 0 (`run.expect_faults`).
    pub expect_faults: bool,
    /// Health check: the body (mean hip height) must stay above this [m].
    pub min_body_height_m: f64,
    /// Health check: the longest time without any leg's command [s].
    pub max_silent_s: f64,
    /// Real time only: `SCHED_FIFO` priority of the loop and the controller
    /// process (`run.rt_priority`, 1-99; 0, the default, keeps normal
    /// scheduling).
    pub rt_priority: u8,
    /// Real time only: the CPU the plant's loop and the controller process
    /// are pinned to, both on the same one (`run.cpu`; absent or -1, the
    /// default: not pinned). See `hil rt-host` for preparing that CPU.
    pub cpu: Option<usize>,
    /// Real time only: the nice value of the plant's loop and the
    /// controller process (`run.nice`, -20..19, default 0). With both
    /// spinning on one prepared CPU, 10 lets the kernel worker that moves
    /// their PTY bytes run at once instead of queueing behind them.
    pub nice: i8,
    /// Real time only: how the plant waits for a tick, and how serial links
    /// (pty, serial:PATH) wait for bytes on both sides (`run.wait`, default
    /// spin). CAN and qemu links block for replies either way.
    pub wait: Wait,
    /// The per-tick logs written (`run.log`, default csv).
    pub log: Logs,
    /// Every how many ticks a row is logged (`run.log_rate`, default 1) [tick].
    pub log_rate: u32,
    /// The leg whose plant-rate signals go to `plant.csv` (`run.plant_log`,
    /// 1-based; `None`, the default 0: no such log).
    pub plant_log: Option<u8>,
}

/// Which per-tick logs a run writes (`run.log`): the names of formats of
/// [`crate::log::FORMATS`], in its order (none: only the rows' hash).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Logs(pub Vec<&'static str>);

impl Logs {
    /// The value of `run.log`: the names joined by commas, or `none`.
    pub fn word(&self) -> String {
        if self.0.is_empty() {
            "none".into()
        } else {
            self.0.join(",")
        }
    }

    /// Whether the run writes the format named `name`.
    pub fn has(&self, name: &str) -> bool {
        self.0.contains(&name)
    }

    /// The formats, in their order.
    pub fn formats(&self) -> Vec<crate::log::rows::LogFormat> {
        self.0
            .iter()
            .filter_map(|n| crate::log::format(n).copied())
            .collect()
    }
}

/// How a real-time run waits for the next tick and for replies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// Busy-wait for the tick; serial links poll without blocking. Two cores
    /// spin, but no sleeping CPU has to be woken (on a VM that wake-up alone
    /// costs 100s of us).
    Spin,
    /// Sleep until 200 us before a tick and block in poll for replies.
    Sleep,
}

/// Everything a run needs, validated.
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// The merged document (defaults are implicit), as given plus overrides.
    pub doc: Table,
    /// The plant's model.
    pub model: plant::Model,
    /// One controller configuration per leg, leg 1 first.
    pub legs: Vec<LegConfig>,
    /// Host settings.
    pub run: RunSettings,
    /// Fault injection (`[faults]`; all off by default).
    pub faults: crate::faults::FaultConfig,
    /// What the plant's end of the bus speaks (`[bus]`).
    pub bus: BusSettings,
    /// The emulated firmware (`[qemu]`, used by `--transport qemu`).
    pub qemu: QemuSettings,
    /// The feet's force sensors (`[sensor]`).
    pub sensor: SensorSettings,
}

/// The feet's force sensors (`[sensor]`, docs/MODEL.md section 7.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSettings {
    /// What the Sensor frame's force is of the plant's forces.
    pub force_filter: crate::bus::sensor::ForceFilter,
}

/// Settings of `--transport qemu` (`[qemu]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QemuSettings {
    /// The firmware ELF image to run (`qemu.firmware`, a path; relative to
    /// the current folder). Absent: `HIL_FIRMWARE`, else built from the
    /// source tree when there is one.
    pub firmware: Option<std::path::PathBuf>,
    /// The emulated machine (`qemu.machine`, one of
    /// `transport::firmware::MACHINES`; default `mps2-an386`).
    pub machine: &'static crate::transport::firmware::QemuMachine,
}

impl Default for QemuSettings {
    fn default() -> Self {
        Self {
            firmware: None,
            machine: crate::transport::firmware::default_machine(),
        }
    }
}

/// What the plant's end of the bus speaks (`[bus]`).
#[derive(Debug, Clone)]
pub struct BusSettings {
    /// The profile (`bus.profile`, default hil).
    pub profile: &'static crate::bus::Profile,
    /// The master's cycle as given (`bus.cycle_hz`) [Hz]; 0: chosen.
    pub cycle_hz: f64,
    /// Every bus's bit rate (`bus.bitrate_bps`) [bit/s].
    pub bitrate_bps: u32,
    /// The profiles' own settings.
    pub settings: crate::bus::Settings,
}

/// `bus.mit_ids`: one identifier per joint of `legs` legs, each 1..=255
/// (a reply names its joint in one byte), none twice, none the master's.
fn mit_ids(
    text: &str,
    legs: usize,
    master: u16,
) -> Result<crate::bus::traffic::NodeIds, ConfigError> {
    use crate::bus::traffic::NodeIds;
    if text.trim().is_empty() {
        if (1..=2 * legs as u16).contains(&master) {
            return Err(ConfigError::value(
                "bus.mit_master_id",
                master,
                format!("an identifier no joint listens on (the joints are 1..={}; bus.mit_ids moves them)", 2 * legs),
            ));
        }
        return Ok(NodeIds::NONE);
    }
    let ids = id_list("bus.mit_ids", text, legs, 255)?;
    let bad = |why: String| ConfigError::value("bus.mit_ids", format!("{text:?}"), why);
    if ids.contains(&master) {
        return Err(bad(format!(
            "identifiers other than the replies' bus.mit_master_id = {master}"
        )));
    }
    NodeIds::new(&ids).map_err(bad)
}

/// A list of one identifier per joint of `legs` legs for `key`, each
/// 1..=`max`, none twice.
fn id_list(key: &str, text: &str, legs: usize, max: u16) -> Result<Vec<u16>, ConfigError> {
    let bad = |why: String| ConfigError::value(key, format!("{text:?}"), why);
    let ids = text
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<u16>()
                .ok()
                .filter(|id| (1..=max).contains(id))
                .ok_or_else(|| bad(format!("identifiers 1..{max}; {:?} is not one", t.trim())))
        })
        .collect::<Result<Vec<u16>, _>>()?;
    if ids.len() != 2 * legs {
        return Err(bad(format!(
            "one identifier per joint: {} for {legs} legs, {} given",
            2 * legs,
            ids.len()
        )));
    }
    if let Some((k, id)) = ids
        .iter()
        .enumerate()
        .find(|(k, id)| ids[..*k].contains(id))
    {
        return Err(bad(format!(
            "distinct identifiers; {id} is given twice (joint {})",
            k + 1
        )));
    }
    Ok(ids)
}

/// `bus.cia402_ids`: one CANopen node-ID per joint, 1..=127, none twice.
fn cia402_ids(text: &str, legs: usize) -> Result<crate::bus::traffic::NodeIds, ConfigError> {
    use crate::bus::traffic::NodeIds;
    if text.trim().is_empty() {
        return Ok(NodeIds::NONE);
    }
    let ids = id_list("bus.cia402_ids", text, legs, 127)?;
    NodeIds::new(&ids).map_err(|why| ConfigError::value("bus.cia402_ids", format!("{text:?}"), why))
}

fn bus_settings(doc: &Table, legs: usize) -> Result<BusSettings, ConfigError> {
    let mut b = Section::open(doc, "bus")?;
    let profile = crate::bus::by_name(b.word("profile")?).unwrap_or(&crate::bus::PROFILES[0]);
    let mit_ranges = protocol::mit::Ranges {
        p_max: b.number("mit_p_max_rad")? as f32,
        v_max: b.number("mit_v_max_rad_s")? as f32,
        t_max: b.number("mit_t_max_nm")? as f32,
        kp_max: b.number("mit_kp_max")? as f32,
        kd_max: b.number("mit_kd_max")? as f32,
    };
    let mit_master_id = b.integer("mit_master_id")? as u16;
    let cycle_hz = b.number("cycle_hz")?;
    let bitrate_bps = b.integer("bitrate_bps")? as u32;
    let mit_timeout_s = b.number("mit_timeout_s")?;
    let mit_on_timeout = crate::bus::mit::OnTimeout::by_name(b.word("mit_on_timeout")?)
        .unwrap_or(crate::bus::mit::OnTimeout::Zero);
    let mit_damp_kd = b.number("mit_damp_kd")? as f32;
    let ids_text = b.text("mit_ids")?;
    let cia402_text = b.text("cia402_ids")?;
    let dbc_path = b.text("dbc")?;
    let map_path = b.text("dbc_map")?;
    b.finish()?;
    let mit_ids = mit_ids(&ids_text, legs, mit_master_id)?;
    let cia402_ids = cia402_ids(&cia402_text, legs)?;
    let dbc = dbc_bus(profile, &dbc_path, &map_path, legs)?;
    Ok(BusSettings {
        profile,
        cycle_hz,
        bitrate_bps,
        settings: crate::bus::Settings {
            mit_ranges,
            mit_master_id,
            mit_timeout_s,
            mit_on_timeout,
            mit_damp_kd,
            mit_ids,
            cia402_ids,
            dbc,
        },
    })
}

/// A DBC's frames must keep their bus under the load limit at the cycle.
fn dbc_load(bus: &BusSettings, cycle_hz: f64) -> Result<(), ConfigError> {
    let Some(d) = &bus.settings.dbc else {
        return Ok(());
    };
    let load = d.load(cycle_hz, bus.bitrate_bps);
    if load > protocol::budget::LOAD_LIMIT {
        return Err(ConfigError::conflict(
            "bus.cycle_hz",
            format!(
                "the DBC's {} frames per cycle, {} bits in the worst case, at {cycle_hz} Hz load the bus to {:.1} % of bus.bitrate_bps = {} bit/s, above the {:.0} % limit (a longer GenMsgCycleTime, or fewer or shorter messages)",
                d.frames_per_cycle(),
                d.bits_per_cycle(),
                100.0 * load,
                bus.bitrate_bps,
                100.0 * protocol::budget::LOAD_LIMIT
            ),
        ));
    }
    Ok(())
}

/// `bus.dbc` and `bus.dbc_map` read and checked against each other and
/// the run's `legs` (docs/DBC.md); None unless `bus.profile = "dbc"`.
fn dbc_bus(
    profile: &crate::bus::Profile,
    dbc: &str,
    map: &str,
    legs: usize,
) -> Result<Option<std::sync::Arc<crate::bus::dbc::DbcBus>>, ConfigError> {
    use crate::bus::dbc::{Database, DbcBus, Map};
    let is_dbc = profile.name == crate::bus::dbc::profile::PROFILE.name;
    if !is_dbc {
        if let Some((key, v)) = [("bus.dbc", dbc), ("bus.dbc_map", map)]
            .into_iter()
            .find(|(_, v)| !v.is_empty())
        {
            return Err(ConfigError::conflict(
                key,
                format!(
                    "{v:?} is read with bus.profile = \"dbc\" only (this run's is {:?})",
                    profile.name
                ),
            ));
        }
        return Ok(None);
    }
    for (key, v) in [("bus.dbc", dbc), ("bus.dbc_map", map)] {
        if v.is_empty() {
            return Err(ConfigError::value(key, "\"\"", "a file: bus.profile = \"dbc\" needs bus.dbc and bus.dbc_map (--dbc FILE --map FILE)"));
        }
    }
    let file = |path: &str, reason: String| ConfigError::File {
        path: std::path::PathBuf::from(path),
        reason,
    };
    let text = std::fs::read_to_string(dbc).map_err(|e| file(dbc, e.to_string()))?;
    let db = Database::parse(&text).map_err(|e| file(dbc, e.to_string()))?;
    let text = std::fs::read_to_string(map).map_err(|e| file(map, e.to_string()))?;
    let m = Map::parse(&text, &db).map_err(|e| file(map, e.to_string()))?;
    if m.legs != legs {
        return Err(file(
            map,
            format!("{} [[leg]] tables for a run of {legs} legs", m.legs),
        ));
    }
    Ok(Some(std::sync::Arc::new(DbcBus { db, map: m })))
}

/// The master's cycle [Hz], the run's tick: the hil profile's is the
/// control rate; an actuator profile's is `bus.cycle_hz`, or the fastest
/// whole-Hz rate that divides the plant rate, at most the control rate,
/// with every bus of the layout under the load limit (`can:IF1,...`; any
/// other link is one bus). Either way each bus of a `can:` layout must stay
/// under the limit, before anything runs.
fn master_cycle(
    bus: &BusSettings,
    transport: &TransportKind,
    model: &plant::Model,
    legs: &[LegConfig],
) -> Result<f64, ConfigError> {
    use crate::transport::layout::BusPlan;
    let n = legs.len() as u8;
    let control = f64::from(legs[0].control_rate_hz);
    let mut given = bus.cycle_hz;
    // A DBC's GenMsgCycleTime is the cycle, unless bus.cycle_hz gives it.
    if let Some(hz) = bus.settings.dbc.as_ref().and_then(|d| d.map.cycle_hz) {
        if given != 0.0 && given != hz {
            return Err(ConfigError::conflict(
                "bus.cycle_hz",
                format!("{given} Hz, while the DBC's mapped messages cycle at {hz} Hz (GenMsgCycleTime)"),
            ));
        }
        given = hz;
    }
    let plan = match transport {
        TransportKind::Can(ifaces) => BusPlan::new(ifaces, n)
            .map_err(|m| ConfigError::conflict("run.transport", m))?
            .carrying(bus.profile.traffic),
        _ => BusPlan::default_for(bus.profile.traffic, n),
    }
    .at_bitrate(bus.bitrate_bps);
    let is_can = matches!(transport, TransportKind::Can(_));
    if bus.profile.name == crate::bus::PROFILES[0].name {
        if given != 0.0 && given != control {
            return Err(ConfigError::conflict(
                "bus.cycle_hz",
                format!("{given} Hz: the hil profile's cycle is controller.control_rate_hz = {control} Hz (bus.cycle_hz sets an actuator master's, with bus.profile = \"mit\")"),
            ));
        }
        if is_can {
            plan.check(control)
                .map_err(|m| ConfigError::conflict("run.transport", m))?;
        }
        return Ok(control);
    }
    let plant_hz = model.plant.rate_hz;
    let whole = |x: f64| (x - x.round()).abs() < 1e-9;
    if given != 0.0 {
        if !whole(plant_hz / given) {
            return Err(ConfigError::value(
                "bus.cycle_hz",
                given,
                format!(
                    "a rate that divides the plant rate {plant_hz} Hz into a whole number of steps"
                ),
            ));
        }
        plan.check(given)
            .map_err(|m| ConfigError::conflict("bus.cycle_hz", m))?;
        return Ok(given);
    }
    // Candidates: plant_hz / steps for whole steps, from the control rate
    // down to 1 Hz; the first whole-Hz one under the load limit.
    let first = (plant_hz / control - 1e-9).ceil().max(1.0) as u64;
    let mut over = None;
    for steps in first..=(plant_hz.floor() as u64).max(first) {
        let f = (plant_hz / steps as f64 * 1e6).round() / 1e6;
        if !whole(f) || f < 1.0 {
            continue;
        }
        let f = f.round();
        match plan.check(f) {
            Ok(()) => return Ok(f),
            Err(m) => over = Some(m),
        }
    }
    Err(ConfigError::conflict(
        "bus.cycle_hz",
        match over {
            Some(m) => format!("no whole-Hz cycle keeps every bus under the load limit; the slowest tried: {m}"),
            None => format!("no whole-Hz rate of at least 1 Hz divides the plant rate {plant_hz} Hz into whole steps; give bus.cycle_hz"),
        },
    ))
}

/// Every key of `section`, the engine's and the plant model's, in their order.
pub(crate) fn key_names(section: &str) -> Vec<&'static str> {
    keys::of_section(section)
        .map(|k| k.name)
        .chain(
            plant::config::KEYS
                .iter()
                .filter(|k| k.section == section)
                .map(|k| k.name),
        )
        .collect()
}

fn qemu_settings(doc: &Table) -> Result<QemuSettings, ConfigError> {
    let mut q = Section::open(doc, "qemu")?;
    let firmware = q.text("firmware")?;
    let machine = q.word("machine")?;
    q.finish()?;
    let machine = crate::transport::firmware::machine(machine)
        .map_err(|e| ConfigError::value("qemu.machine", machine, e))?;
    if firmware.is_empty() {
        return Ok(QemuSettings {
            firmware: None,
            machine,
        });
    }
    let path = std::path::PathBuf::from(&firmware);
    if !path.is_file() {
        return Err(ConfigError::value(
            "qemu.firmware",
            format!("{firmware:?}"),
            format!(
                "an ELF image of the firmware that exists (no such file; build one with `hil firmware build --board {}` in a source checkout)",
                machine.name
            ),
        ));
    }
    let path = std::path::absolute(&path).unwrap_or(path);
    Ok(QemuSettings {
        firmware: Some(path),
        machine,
    })
}

impl RunConfig {
    /// Where bus.log's default layout (a link that is not `can:`, whose
    /// layout is checked before the run) is over the load limit at the
    /// run's tick: a sentence naming the bus and its load. Its frames then
    /// fall ever further behind their ticks in bus.log; the run itself is
    /// not delayed.
    pub fn bus_log_overload(&self) -> Option<String> {
        if matches!(self.run.transport, TransportKind::Can(_)) {
            return None;
        }
        let n = self.legs.len() as u8;
        let plan = crate::transport::layout::BusPlan::default_for(self.bus.profile.traffic, n)
            .at_bitrate(self.bus.bitrate_bps);
        let rate = self.control_rate_hz();
        let (i, load) = plan
            .loads(rate)
            .into_iter()
            .enumerate()
            // The busiest, the first of equals.
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))?;
        (load >= protocol::budget::LOAD_LIMIT).then(|| {
            format!(
                "bus.log lays the frames out as `hil budget` does, and at {rate} Hz bus {} carries {:.1} % of its bit rate at worst (limit {:.0} %): its frames fall ever further behind their ticks in bus.log (the run itself is not delayed)",
                plan.ifaces[i],
                load * 100.0,
                protocol::budget::LOAD_LIMIT * 100.0
            )
        })
    }

    /// The expected size of each log `run.log` chooses: (file, bytes),
    /// estimated before the run from the columns (each format's estimate).
    pub fn expected_log_sizes(&self) -> Vec<(&'static str, u64)> {
        let rows = f64::from(self.ticks()).div_euclid(f64::from(self.run.log_rate.max(1))) + 1.0;
        let mut sizes = crate::log::expected_sizes(&self.run.log.formats(), rows, self.legs.len());
        // bus.log is written by every run, every frame of every cycle.
        let per_cycle = (self.bus.profile.traffic.log_bytes_per_cycle)(self.legs.len() as u8);
        sizes.push(("bus.log", (per_cycle * f64::from(self.ticks())) as u64));
        if self.run.plant_log.is_some() {
            // One line of ten numbers per plant step (about 150 bytes).
            let steps = f64::from(self.ticks()) * f64::from(self.steps_per_tick());
            sizes.push(("plant.csv", (150.0 * steps) as u64));
        }
        sizes
    }

    /// Number of control ticks of the run.
    pub fn ticks(&self) -> u32 {
        (self.run.duration_s * self.control_rate_hz()).round() as u32
    }

    /// The control rate f_sc [Hz].
    pub fn control_rate_hz(&self) -> f64 {
        f64::from(self.legs[0].control_rate_hz)
    }

    /// Plant steps per control tick (10 for the paper).
    pub fn steps_per_tick(&self) -> u32 {
        (1.0 / (self.model.dt() * self.control_rate_hz())).round() as u32
    }
}

/// Reads a config file (TOML) into a table: the one TOML reader.
pub fn load_file(path: &Path) -> Result<Table, ConfigError> {
    let file = |reason: String| ConfigError::File {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| file(e.to_string()))?;
    text.parse::<Table>().map_err(|e| file(e.to_string()))
}

/// Applies overrides in order (later ones win).
pub fn apply_overrides(doc: &mut Table, overrides: &[Override]) -> Result<(), ConfigError> {
    overrides.iter().try_for_each(|o| o.apply(doc))
}

/// The default of a pair key (`[hip, knee]`, Tables I and IV), for an
/// override of one element.
pub fn default_array(section: &str, key: &str) -> Option<Vec<Value>> {
    let pair = |v: [f64; 2]| Some(v.iter().map(|x| Value::Float(*x)).collect());
    if let Some(k) = keys::find(section, key) {
        return match k.default {
            keys::DefaultValue::Pair(p) => pair(p),
            _ => None,
        };
    }
    let m = plant::Model::paper_default();
    let j = &m.joint;
    match (section, key) {
        ("robot", "link_length_m") => pair(m.robot.link_length_m),
        ("robot", "link_mass_kg") => pair(m.robot.link_mass_kg),
        ("joint", "motor_inertia") => pair(j.motor_inertia),
        ("joint", "motor_friction") => pair(j.motor_friction),
        ("joint", "transmission_stiffness") => pair(j.transmission_stiffness),
        ("joint", "transmission_damping") => pair(j.transmission_damping),
        ("joint", "transmission_inertia") => pair(j.transmission_inertia),
        ("joint", "backlash_rad") => pair(j.backlash_rad),
        ("joint", "restitution") => pair(j.restitution),
        _ => None,
    }
}

/// The error for `section.key` when no part of the tool reads it (with
/// the closest section or key), `None` for a known key.
pub fn unknown(section: &str, key: &str) -> Option<ConfigError> {
    let sections: Vec<&str> = HOST_SECTIONS
        .iter()
        .copied()
        .chain(model::sections())
        .collect();
    if !sections.contains(&section) {
        return Some(ConfigError::UnknownSection {
            section: section.into(),
            suggestion: keys::closest(section, sections.iter().copied()).map(str::to_string),
            known: sections.iter().map(|s| s.to_string()).collect(),
        });
    }
    let known = key_names(section);
    if known.contains(&key) || section == "soil" {
        return None;
    }
    Some(ConfigError::UnknownKey {
        section: section.into(),
        key: key.into(),
        suggestion: keys::closest(key, known.iter().copied()).map(str::to_string),
        known: known.iter().map(|s| s.to_string()).collect(),
    })
}

/// Refuses a section no part of the tool reads, naming the closest one.
fn check_sections(doc: &Table) -> Result<(), ConfigError> {
    let known: Vec<&str> = HOST_SECTIONS
        .iter()
        .copied()
        .chain(model::sections())
        .collect();
    for section in doc.keys() {
        if section == "scenario" {
            return Err(ConfigError::ScenarioFile);
        }
        if !known.contains(&section.as_str()) {
            return Err(ConfigError::UnknownSection {
                section: section.clone(),
                suggestion: keys::closest(section, known.iter().copied()).map(str::to_string),
                known: known.iter().map(|s| s.to_string()).collect(),
            });
        }
    }
    Ok(())
}

/// Validates the document and builds the run configuration.
pub fn build(mut doc: Table) -> Result<RunConfig, ConfigError> {
    check_sections(&doc)?;
    let original = doc.clone();
    // The paper lists the plant rate under [controller]; hand it to the plant.
    let plant_rate = controller_plant_rate(&doc)?;
    if let Some(rate) = plant_rate {
        let plant = doc
            .entry("plant".to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        if let Value::Table(p) = plant {
            if let Some(own) = p.get("rate_hz") {
                if own.as_float().or(own.as_integer().map(|i| i as f64)) != Some(rate) {
                    return Err(ConfigError::conflict(
                        "controller.plant_rate_hz",
                        format!("{rate} and plant.rate_hz = {own} disagree: give one"),
                    ));
                }
            }
            p.insert("rate_hz".into(), Value::Float(rate));
        }
    }
    let model = model::read(&doc)?;
    let mut legs = leg_configs(&doc, &model)?;
    let run = run_settings(&doc)?;
    let bus = bus_settings(&doc, legs.len())?;
    let cycle = master_cycle(&bus, &run.transport, &model, &legs)?;
    dbc_load(&bus, cycle)?;
    for c in &mut legs {
        // The tick is the master's cycle.
        c.control_rate_hz = cycle as f32;
    }
    check_rates(&model, &legs)?;
    check_stability(&model, &legs)?;
    let planned = f64::from(legs[0].body_height);
    if run.min_body_height_m >= planned {
        // Else the health check would call a walk at its planned height a fall.
        return Err(ConfigError::conflict(
            "run.min_body_height_m",
            format!(
                "{} m is not below the planned body height locomotion.body_height_m = {planned:.4} m",
                run.min_body_height_m
            ),
        ));
    }
    if let Some(leg) = run.plant_log.filter(|&l| usize::from(l) > legs.len()) {
        return Err(ConfigError::value(
            "run.plant_log",
            leg,
            format!("a leg of this robot, 1..={} (0: no plant.csv)", legs.len()),
        ));
    }
    let faults = faults::parse(&doc, legs.len(), f64::from(legs[0].control_rate_hz))?;
    if faults.reset.is_some() && run.transport != TransportKind::Inproc {
        return Err(ConfigError::conflict(
            "faults.reset_leg",
            format!(
                "resetting a controller needs --transport inproc (over {} the host cannot power-cycle the controller)",
                run.transport.name()
            ),
        ));
    }
    let qemu = qemu_settings(&doc)?;
    let sensor = sensor_settings(&doc, model.plant.rate_hz)?;
    Ok(RunConfig {
        doc: original,
        model,
        legs,
        run,
        faults,
        bus,
        qemu,
        sensor,
    })
}

/// `[sensor]`: the force filter, its cutoff below the plant's Nyquist rate.
fn sensor_settings(doc: &Table, plant_rate_hz: f64) -> Result<SensorSettings, ConfigError> {
    let mut s = Section::open(doc, "sensor")?;
    let name = s.word("force_filter")?;
    let cutoff_hz = s.number("force_cutoff_hz")?;
    s.finish()?;
    let force_filter = crate::bus::sensor::ForceFilter::by_name(name, cutoff_hz)
        .unwrap_or(crate::bus::sensor::ForceFilter::Mean);
    if name == "lowpass" && cutoff_hz >= plant_rate_hz / 2.0 {
        return Err(ConfigError::conflict(
            "sensor.force_cutoff_hz",
            format!(
                "{cutoff_hz} Hz is not below half the plant rate ({} Hz): the low-pass is stepped at plant.rate_hz",
                plant_rate_hz / 2.0
            ),
        ));
    }
    Ok(SensorSettings { force_filter })
}

/// Every key of the host's list and of the plant's with the value `cfg`
/// uses (given or default), and the soils: a configuration file that builds
/// the same run (`resolved.toml`, `hil config show`).
pub fn resolved(cfg: &RunConfig) -> Table {
    let mut all = keys::resolved(&cfg.doc);
    // The plant rate is one fact with two names; the plant's is the one used.
    if let Some(Value::Table(c)) = all.get_mut("controller") {
        c.insert(
            "plant_rate_hz".into(),
            Value::Float(cfg.model.plant.rate_hz),
        );
    }
    all.extend(model::resolved(&cfg.model));
    all
}

fn controller_plant_rate(doc: &Table) -> Result<Option<f64>, ConfigError> {
    let Some(Value::Table(c)) = doc.get("controller") else {
        return Ok(None);
    };
    if c.get("plant_rate_hz").is_none() {
        return Ok(None);
    }
    Section::open(doc, "controller")?
        .number("plant_rate_hz")
        .map(Some)
}

fn check_rates(model: &plant::Model, legs: &[LegConfig]) -> Result<(), ConfigError> {
    let ratio = 1.0 / (model.dt() * f64::from(legs[0].control_rate_hz));
    if (ratio - ratio.round()).abs() > 1e-9 || ratio.round() < 1.0 {
        return Err(ConfigError::value(
            "controller.control_rate_hz",
            legs[0].control_rate_hz,
            format!(
                "a rate that divides the plant rate {} Hz into a whole number of steps (the paper: 20000 / 2000 = 10)",
                1.0 / model.dt()
            ),
        ));
    }
    Ok(())
}

/// Refuses a plant rate below the integrator's stability limit estimated
/// from the model (`plant::stable_rate_estimate`). The stiff soils of
/// Table II (concrete, wood) need far more than 20 kHz with the explicit
/// contact; `plant.contact_solver = "auto"` steps their contact implicitly,
/// and the estimate then charges the ground with what that form needs. The
/// message gives the rate.
fn check_stability(model: &plant::Model, legs: &[LegConfig]) -> Result<(), ConfigError> {
    let est = plant::stability::rate_estimate(model);
    let rate = 1.0 / model.dt();
    if rate >= est.rate_hz {
        return Ok(());
    }
    let f_sc = f64::from(legs[0].control_rate_hz);
    let needed = (est.rate_hz / f_sc).ceil() * f_sc;
    Err(ConfigError::value(
        "controller.plant_rate_hz",
        rate,
        format!(
            "a rate at or above the stability limit of the explicit integrator for this model: about {:.0} Hz, set by the {} (soil {}); use --set controller.plant_rate_hz={needed} (a multiple of the {f_sc} Hz control rate) or a softer soil",
            est.rate_hz,
            est.limiting,
            model.plant.soil.as_deref().unwrap_or("from [ground]"),
        ),
    ))
}

/// Reads `[locomotion]`, `[controller]`, `[pade]` and the geometry of
/// `[robot]`/`[joint]` (already validated by the plant) into leg configs.
fn leg_configs(doc: &Table, model: &plant::Model) -> Result<Vec<LegConfig>, ConfigError> {
    let n = model.n_legs();
    let n_u8 = u8::try_from(n)
        .ok()
        .filter(|&n| n <= protocol::MAX_LEGS)
        .ok_or_else(|| {
            ConfigError::value(
                "robot.legs",
                n,
                format!(
                    "at most {} legs (the bus layout's node numbers)",
                    protocol::MAX_LEGS
                ),
            )
        })?;
    let mut loc = Section::open(doc, "locomotion")?;
    let gait = Gait::parse(loc.word("gait")?).expect("the key list holds the controller's gaits");
    let duty_factor = loc.number("duty_factor")?;
    let trajectory = Trajectory::parse(loc.word("trajectory")?)
        .expect("the key list holds the controller's trajectories");
    let time_origin = TimeOrigin::parse(loc.word("time_origin")?)
        .expect("the key list holds the controller's time origins");
    let step_length = loc.number("step_length_m")?;
    let body_height = loc.number("body_height_m")?;
    let foot_clearance = loc.number("foot_clearance_m")?;
    let body_velocity = loc.number("body_velocity_mps")?;
    loc.finish()?;

    let mut c = Section::open(doc, "controller")?;
    let law = controller::config::Law::parse(c.word("law")?)
        .expect("the key list holds the controller's laws");
    let kd = c.pair("kd")?;
    let ki = c.pair("ki")?;
    let d_cutoff_hz = c.number("d_cutoff_hz")?;
    let kp = c.pair("kp")?;
    let k_alpha = c.pair("k_alpha")?;
    let alpha = c.pair("alpha")?;
    let control_rate_hz = c.number("control_rate_hz")?;
    c.number("plant_rate_hz")?; // handed to the plant by `build`
    let force_feedback = c.flag("force_feedback")?;
    let k_c2 = c.number("k_c2")?;
    let force_lsb = protocol::ForceLsb::from_newtons(c.one_of("force_lsb_n")?)
        .expect("the key list holds the protocol's force resolutions");
    let watchdog_ticks = c.integer("watchdog_ticks")?;
    let safe = c.word("safe_output")?;
    let safe_kd = c.pair("safe_damping")?;
    let recovery = c.word("recovery")?;
    let recovery_samples = c.integer("recovery_samples")?;
    c.finish()?;

    check_pade_section(doc, alpha)?;

    // The geometry and the saturation the controller plans with are the
    // plant's (validated) numbers.
    let r = &model.robot;
    let (link_lengths, stroke_pitch, foot_offset, torque_max) = (
        r.link_length_m.map(|l| l as f32),
        r.stroke_pitch_m as f32,
        r.foot_offset_m as f32,
        model.joint.torque_max_nm as f32,
    );

    let mut out = Vec::with_capacity(n);
    for leg in 1..=n_u8 {
        let cfg = LegConfig {
            leg,
            n_legs: n_u8,
            gait,
            trajectory,
            time_origin,
            duty_factor: duty_factor as f32,
            step_length: step_length as f32,
            body_height: body_height as f32,
            foot_clearance: foot_clearance as f32,
            body_velocity: body_velocity as f32,
            stroke_pitch,
            foot_offset,
            link_lengths,
            law,
            gains: [0, 1].map(|j| JointGains {
                kp: kp[j] as f32,
                k_alpha: k_alpha[j] as f32,
                alpha: alpha[j] as f32,
                kd: kd[j] as f32,
                ki: ki[j] as f32,
            }),
            d_cutoff_hz: d_cutoff_hz as f32,
            torque_max,
            force_feedback,
            k_c2: k_c2 as f32,
            force_lsb,
            control_rate_hz: control_rate_hz as f32,
            watchdog_ticks: watchdog_ticks as u16,
            safe_output: if safe == "damping" {
                SafeOutput::Damping {
                    kd: [safe_kd[0] as f32, safe_kd[1] as f32],
                }
            } else {
                SafeOutput::Zero
            },
            recovery: if recovery == "auto" {
                Recovery::AutoAfter(recovery_samples as u16)
            } else {
                Recovery::Latched
            },
        };
        cfg.validate()
            .map_err(|e| ConfigError::conflict("locomotion", format!("leg {leg}: {e}")))?;
        out.push(cfg);
    }
    Ok(out)
}

/// `[pade]` is reference data: if given, it must equal what the controller
/// computes for the configured alpha (order 4), to 1e-9.
fn check_pade_section(doc: &Table, alpha: [f64; 2]) -> Result<(), ConfigError> {
    let Some(p) = doc.get("pade") else {
        return Ok(());
    };
    let p = p.as_table().ok_or_else(|| ConfigError::NotASection {
        section: "pade".into(),
        found: p.type_str().into(),
    })?;
    let table = controller::pade::pade(alpha[0], 4)
        .map_err(|e| ConfigError::value("controller.alpha", alpha[0], format!("{e:?}")))?;
    for k in p.keys() {
        if k != "a" && k != "b" {
            return Err(ConfigError::UnknownKey {
                section: "pade".into(),
                key: k.clone(),
                suggestion: keys::closest(k, ["a", "b"]).map(str::to_string),
                known: vec!["a".into(), "b".into()],
            });
        }
    }
    for (name, want) in [("a", table.a()), ("b", table.b())] {
        let Some(v) = p.get(name) else { continue };
        let given: Vec<f64> = v
            .as_array()
            .map(|arr| {
                arr.iter()
                    .filter_map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                    .collect()
            })
            .unwrap_or_default();
        let same = given.len() == want.len()
            && given
                .iter()
                .zip(want.iter())
                .all(|(g, w)| (g - w).abs() < 1e-9);
        if !same {
            return Err(ConfigError::value(
                format!("pade.{name}"),
                v,
                format!(
                    "the [4/4] Pade approximant for alpha = {}: {want:?} (the coefficients are computed, not configured)",
                    alpha[0]
                ),
            ));
        }
    }
    Ok(())
}

fn run_settings(doc: &Table) -> Result<RunSettings, ConfigError> {
    let mut r = Section::open(doc, "run")?;
    let duration_s = r.number("duration_s")?;
    let mode = match r.word("mode")? {
        "realtime" => Mode::Realtime,
        _ => Mode::Lockstep,
    };
    let t = r.text("transport")?;
    let transport = TransportKind::parse(&t).map_err(|_| {
        ConfigError::value(
            "run.transport",
            format!("{t:?}"),
            keys::find("run", "transport").map_or(String::new(), |k| k.kind.allowed()),
        )
    })?;
    let lockstep_timeout_s = r.number("lockstep_timeout_s")?;
    let missing_command = match r.word("missing_command")? {
        "zero" => MissingCommand::Zero,
        _ => MissingCommand::Hold,
    };
    let command_timeout_s = r.number("command_timeout_s")?;
    let connect_timeout_s = r.number("connect_timeout_s")?;
    let expect_faults = r.flag("expect_faults")?;
    let min_body_height_m = r.number("min_body_height_m")?;
    let max_silent_s = r.number("max_silent_s")?;
    let rt_priority = r.integer("rt_priority")? as u8;
    let nice = r.integer("nice")? as i8;
    let cpu = usize::try_from(r.integer("cpu")?).ok();
    let wait = match r.word("wait")? {
        "sleep" => Wait::Sleep,
        _ => Wait::Spin,
    };
    let log = Logs(r.logs("log")?);
    let log_rate = r.integer("log_rate")? as u32;
    let plant_log = u8::try_from(r.integer("plant_log")?)
        .ok()
        .filter(|&l| l > 0);
    if rt_priority > 0 && wait == Wait::Spin {
        return Err(ConfigError::value(
            "run.rt_priority",
            rt_priority,
            "0 unless run.wait = \"sleep\": a SCHED_FIFO thread that spins starves the kernel worker that moves the link's bytes and is throttled by the kernel for milliseconds",
        ));
    }
    r.finish()?;
    Ok(RunSettings {
        duration_s,
        mode,
        transport,
        lockstep_timeout_s,
        missing_command,
        command_timeout_s,
        connect_timeout_s,
        expect_faults,
        min_body_height_m,
        max_silent_s,
        rt_priority,
        cpu,
        nice,
        wait,
        log,
        log_rate,
        plant_log,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The key list's defaults are the paper's (Tables I and IV, as the
    /// controller's own default holds them and reference/paper-tables.toml
    /// prints them).
    #[test]
    fn the_key_list_holds_the_papers_defaults() {
        let cfg = build(Table::new()).unwrap();
        let base = LegConfig::paper_default(1, 6);
        assert_eq!(cfg.legs[0], base);
        let paper: Table = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../reference/paper-tables.toml"
        ))
        .unwrap()
        .parse()
        .unwrap();
        let mut checked = 0;
        for k in keys::KEYS {
            let Some(v) = paper.get(k.section).and_then(|s| s.get(k.name)) else {
                continue;
            };
            let as_f64 = |v: &Value| v.as_float().or(v.as_integer().map(|i| i as f64));
            let same = match (k.default, v) {
                (keys::DefaultValue::Number(x), v) => as_f64(v) == Some(x),
                (keys::DefaultValue::Pair(p), Value::Array(a)) => {
                    a.iter().map(as_f64).collect::<Vec<_>>() == p.map(Some).to_vec()
                }
                (keys::DefaultValue::Text(t), Value::String(s)) => t == s,
                _ => false,
            };
            assert!(
                same,
                "{}.{}: default {:?}, the paper {v}",
                k.section, k.name, k.default
            );
            checked += 1;
        }
        assert!(
            checked >= 10,
            "only {checked} keys checked against the paper"
        );
    }

    /// `run.plant_log` names a leg of the robot or 0 (off); anything else
    /// is refused with the key.
    #[test]
    fn plant_log_names_a_leg_of_this_robot() {
        let cfg = build(Table::new()).unwrap();
        assert_eq!(cfg.run.plant_log, None);
        let doc: Table = "[run]\nplant_log = 6\n".parse().unwrap();
        assert_eq!(build(doc).unwrap().run.plant_log, Some(6));
        let doc: Table = "[robot]\nlegs = 4\n[run]\nplant_log = 5\n".parse().unwrap();
        let e = build(doc).unwrap_err().to_string();
        assert!(e.contains("run.plant_log") && e.contains("1..=4"), "{e}");
        let doc: Table = "[run]\nplant_log = -1\n".parse().unwrap();
        let e = build(doc).unwrap_err().to_string();
        assert!(e.contains("run.plant_log"), "{e}");
    }

    #[test]
    fn unknown_sections_and_keys_name_the_closest() {
        let doc: Table = "[locomtion]\nduty_factor = 0.4\n".parse().unwrap();
        let e = build(doc).unwrap_err().to_string();
        assert!(e.contains("did you mean [locomotion]"), "{e}");
        let doc: Table = "[run]\nDuration_s = 1\n".parse().unwrap();
        let e = build(doc).unwrap_err();
        assert_eq!(e.key().as_deref(), Some("run.Duration_s"));
        assert!(e.to_string().contains("did you mean run.duration_s"), "{e}");
    }
}
