//! Every configuration key the host reads, listed once: its section and
//! name, what it may be, its default, its unit and what it means. The
//! section readers ([`super::section`]) take range and default from here,
//! `hil config show` prints this list, and the resolved configuration
//! written beside each run is this list with the run's values. The plant's
//! keys (`[robot]`, `[joint]`, `[ground]`, `[plant]`) are the plant's own
//! list (`plant::config::KEYS`), shown with these.

/// What a key's value may be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A finite number in a range; `open` excludes both bounds.
    Number {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// The bounds themselves are excluded.
        open: bool,
    },
    /// Two numbers `[hip, knee]`, each in `[lo, hi]` (or `(lo, hi)` if `open`).
    Pair {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
        /// The bounds themselves are excluded.
        open: bool,
    },
    /// An integer in `[lo, hi]`.
    Integer {
        /// Lower bound.
        lo: i64,
        /// Upper bound.
        hi: i64,
    },
    /// An integer, one of these.
    OneOf(&'static [u32]),
    /// `true` or `false` (also `"on"` or `"off"`).
    Flag,
    /// One of these words.
    Word(&'static [&'static str]),
    /// Text checked by its reader; what it is.
    Text(&'static str),
    /// `none`, or log formats of `log::FORMATS` separated by commas (`run.log`).
    Logs,
}

impl Kind {
    /// What is allowed, in words (for errors and `hil config show`).
    pub fn allowed(&self) -> String {
        let range = |lo: f64, hi: f64, open: bool| {
            if open {
                format!("({lo}, {hi})")
            } else {
                format!("[{lo}, {hi}]")
            }
        };
        match *self {
            Kind::Number { lo, hi, open } => format!("a number in {}", range(lo, hi, open)),
            Kind::Pair { lo, hi, open } => {
                format!("two numbers [hip, knee], each in {}", range(lo, hi, open))
            }
            Kind::Integer { lo, hi } => format!("an integer in [{lo}, {hi}]"),
            Kind::OneOf(values) => {
                let v: Vec<String> = values.iter().map(u32::to_string).collect();
                format!("one of {}", v.join(", "))
            }
            Kind::Flag => "true or false (or \"on\" / \"off\")".into(),
            Kind::Word(words) => format!("one of {}", words.join(", ")),
            Kind::Text(what) => what.into(),
            Kind::Logs => {
                let names: Vec<&str> = crate::log::FORMATS.iter().map(|f| f.name).collect();
                format!(
                    "none, or one or more of {} separated by commas, e.g. {}",
                    names.join(", "),
                    names.join(",")
                )
            }
        }
    }
}

/// A default value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DefaultValue {
    /// A number.
    Number(f64),
    /// A pair `[hip, knee]`.
    Pair([f64; 2]),
    /// An integer.
    Integer(i64),
    /// A flag.
    Flag(bool),
    /// A word or text.
    Text(&'static str),
}

impl DefaultValue {
    /// As a TOML value.
    pub fn value(&self) -> toml::Value {
        match *self {
            DefaultValue::Number(x) => toml::Value::Float(x),
            DefaultValue::Pair([a, b]) => {
                toml::Value::Array(vec![toml::Value::Float(a), toml::Value::Float(b)])
            }
            DefaultValue::Integer(i) => toml::Value::Integer(i),
            DefaultValue::Flag(b) => toml::Value::Boolean(b),
            DefaultValue::Text(s) => toml::Value::String(s.into()),
        }
    }
}

/// One key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// Its section.
    pub section: &'static str,
    /// Its name inside the section.
    pub name: &'static str,
    /// What it may be.
    pub kind: Kind,
    /// Its default.
    pub default: DefaultValue,
    /// Its SI unit ("" when dimensionless).
    pub unit: &'static str,
    /// What it means (with the paper's symbol or equation where it has one).
    pub meaning: &'static str,
}

const fn key(
    section: &'static str,
    name: &'static str,
    kind: Kind,
    default: DefaultValue,
    unit: &'static str,
    meaning: &'static str,
) -> Key {
    Key {
        section,
        name,
        kind,
        default,
        unit,
        meaning,
    }
}

const fn num(lo: f64, hi: f64) -> Kind {
    Kind::Number {
        lo,
        hi,
        open: false,
    }
}

const fn open(lo: f64, hi: f64) -> Kind {
    Kind::Number { lo, hi, open: true }
}

const fn pair(lo: f64, hi: f64) -> Kind {
    Kind::Pair {
        lo,
        hi,
        open: false,
    }
}

const fn int(lo: i64, hi: i64) -> Kind {
    Kind::Integer { lo, hi }
}

use DefaultValue::{Flag as F, Integer as I, Number as N, Pair as P, Text as T};

/// The MIT actuators' default ranges.
const MIT: protocol::mit::Ranges = crate::bus::mit::RANGES;

/// The gaits, by name (the controller's list).
pub const GAITS: &[&str] = &controller::config::Gait::NAMES;
/// The foot transfer trajectories, by name (the controller's list).
pub const TRAJECTORIES: &[&str] = &controller::config::Trajectory::NAMES;
/// What happens at t = 0, by name (the controller's list).
pub const TIME_ORIGINS: &[&str] = &controller::config::TimeOrigin::NAMES;

/// Longest run [s] (ten hours).
pub const MAX_DURATION_S: f64 = 36000.0;

/// The host's keys, section by section.
pub const KEYS: &[Key] = &[
    // [locomotion]: Table I and the gait.
    key("locomotion", "gait", Kind::Word(GAITS), T("wg"), "",
        "the periodic gait (docs/MODEL.md section 3): wave (wg), equal phase half or full cycle (ephc, epfc), and their backward versions"),
    key("locomotion", "duty_factor", open(0.0, 1.0), N(0.5), "",
        "duty factor beta: the share of a cycle each foot is on the ground"),
    key("locomotion", "trajectory", Kind::Word(TRAJECTORIES), T("cycloid"), "",
        "foot transfer trajectory: cycloid (eq. 1a); sine (eq. 1b's y with the cycloid's x, reading A) or sine-printed (eq. 1b as printed, its [0, T) mapped onto the transfer in x and y: horizontal at contact, V_F beta / (1 - beta) there, reading B) (docs/MODEL.md section 3.3)"),
    key("locomotion", "time_origin", Kind::Word(TIME_ORIGINS), T("liftoff"), "",
        "what happens at t = 0: leg 1 lifts off (eq. 1's example) or touches down (the clock of the paper's Section V text) (docs/MODEL.md section 3.5)"),
    key("locomotion", "step_length_m", open(0.0, 100.0), N(1.0), "m", "step length L_S"),
    key("locomotion", "body_height_m", open(0.0, 100.0), N(0.9), "m", "body height H_B"),
    key("locomotion", "foot_clearance_m", num(0.0, 100.0), N(0.1), "m", "foot clearance F_C"),
    key("locomotion", "body_velocity_mps", open(0.0, 100.0), N(1.0), "m/s",
        "forward body velocity V_F (cycle time T = L_S / V_F)"),
    // [controller]: Table IV and Section V.1.
    key("controller", "kp", pair(0.0, 1e9), P([1500.0, 4000.0]), "N m/rad",
        "proportional gains K_p [hip, knee] of G_c1 (eq. 14)"),
    key("controller", "k_alpha", pair(0.0, 1e9), P([300.0, 10.0]), "N m s^alpha/rad",
        "fractional gains K_alpha [hip, knee] of G_c1 (eq. 14)"),
    key("controller", "alpha", Kind::Pair { lo: 0.0, hi: 1.0, open: true }, P([0.5, 0.5]), "",
        "fractional orders alpha [hip, knee] of G_c1 (eq. 14), realised by a 4th-order Pade approximant"),
    key("controller", "law", Kind::Word(controller::config::Law::NAMES), T("fo"), "",
        "the joint law G_c1: fo (the paper's K_p + K_alpha D^alpha, eq. 14), pd (K_p + K_d s, the rate low-passed at d_cutoff_hz) or pid (and K_i / s, with conditional-integration anti-windup); the force cascade and the limit are the same for all (config parameter LAW)"),
    key("controller", "kd", pair(0.0, 1e7), P([controller::config::PD_KD[0] as f64, controller::config::PD_KD[1] as f64]), "N m s/rad",
        "derivative gains K_d [hip, knee] of the pd and pid laws (this project's default, not the paper's)"),
    key("controller", "ki", pair(0.0, 1e9), P([controller::config::PID_KI[0] as f64, controller::config::PID_KI[1] as f64]), "N m/(rad s)",
        "integral gains K_i [hip, knee] of the pid law (this project's default)"),
    key("controller", "d_cutoff_hz", open(0.0, 1e6), N(controller::config::PD_CUTOFF_HZ as f64), "Hz",
        "cutoff of the pd and pid laws' first-order rate filter, at most control_rate_hz"),
    key("controller", "control_rate_hz", num(1.0, 1e6), N(2000.0), "Hz",
        "control rate f_sc; must divide the plant rate into whole steps"),
    key("controller", "plant_rate_hz", Kind::Number { lo: 0.0, hi: 1e7, open: true }, N(20000.0), "Hz",
        "plant rate f_sr (the paper lists it with the controller; the same as plant.rate_hz)"),
    key("controller", "force_feedback", Kind::Flag, F(true), "",
        "the force-feedback cascade tau_C = G_c1(e) - K_c2 J^T F (section 7)"),
    key("controller", "k_c2", num(0.0, 1e6), N(0.75), "",
        "gain K_c2 of the inner force loop G_c2"),
    key("controller", "force_lsb_n", Kind::OneOf(&protocol::ForceLsb::ALLOWED_N), I(1), "N",
        "newtons per count of the Sensor frame's foot force FX, FY (config parameter FORCE_LSB): 1 (+-16,383 N), 2 (+-32,766 N), 4 (+-65,532 N) or 8 (+-131,064 N); powers of two, so the scaling is exact; with the point-sampled force (sensor.force_filter = sample) the landing spikes of concrete, and of wood at 100 kHz, need 2; the default mean over the control period fits 1 (docs/PERFORMANCE.md)"),
    key("controller", "watchdog_ticks", int(1, 65535), I(4), "tick",
        "ticks without a valid Sensor frame before the leg faults (WATCHDOG)"),
    key("controller", "safe_output", Kind::Word(&["zero", "damping"]), T("zero"), "",
        "the torque of a faulted leg: zero, or damping (-K_d theta_dot)"),
    key("controller", "safe_damping", pair(0.0, 1e6), P([50.0, 10.0]), "N m s/rad",
        "K_d [hip, knee] of safe_output = damping"),
    key("controller", "recovery", Kind::Word(&["latched", "auto"]), T("latched"), "",
        "after a fault: stay faulted (latched) or resume after recovery_samples good samples (auto)"),
    key("controller", "recovery_samples", int(1, 65535), I(100), "tick",
        "good Sensor samples before an auto recovery"),
    // [sensor]: what the legs are told (docs/MODEL.md section 7.4).
    key("sensor", "force_filter", Kind::Word(&crate::bus::sensor::ForceFilter::NAMES), T("mean"), "",
        "the foot force the Sensor frame carries, of the plant's force at every step: its mean over the control period (a load cell's averaging; the default, our choice), a first-order low-pass at force_cutoff_hz, or the point sample at the tick (which aliases the landing pulses)"),
    key("sensor", "force_cutoff_hz", open(0.0, 1e8), N(500.0), "Hz",
        "cutoff f_c of force_filter = lowpass, below half the plant rate"),
    // [run]: the host.
    key("run", "duration_s", open(0.0, MAX_DURATION_S), N(3.0), "s", "simulated duration"),
    key("run", "mode", Kind::Word(&["lockstep", "realtime"]), T("lockstep"), "",
        "lockstep (deterministic: the plant waits for every command) or realtime (paced by the wall clock)"),
    key("run", "transport", Kind::Text("inproc, pty, qemu, serial:PATH or can:IFACE[,IFACE...]"), T("inproc"), "",
        "what carries the frames between the plant and the controllers (can: one bus per interface, the legs spread over them: hil budget)"),
    key("run", "lockstep_timeout_s", open(0.0, 3600.0), N(5.0), "s",
        "how long lockstep waits for a command before the run fails"),
    key("run", "missing_command", Kind::Word(&["hold", "zero"]), T("hold"), "",
        "what the plant applies for a command that did not arrive: the last one (hold) or zero torque"),
    key("run", "command_timeout_s", open(0.0, 3600.0), N(0.1), "s",
        "with faults injected: how long lockstep waits for one tick's command before the missing-command policy applies"),
    key("run", "connect_timeout_s", num(0.0, 1e6), N(0.0), "s",
        "hil plant: how long to wait for every leg's controller to answer (0: as long as it takes)"),
    key("run", "expect_faults", Kind::Flag, F(false), "",
        "faults are expected (a fault-injection run): a run that ends faulted exits 0; its status still says faulted"),
    key("run", "log", Kind::Logs, T("csv"), "",
        "the per-tick logs: ticks.csv (csv), run.mcap (mcap), both, or none (bus.log and summary.json are always written; docs/MCAP.md)"),
    key("run", "log_rate", int(1, 1_000_000), I(1), "tick",
        "write every Nth tick's row to ticks.csv and run.mcap (1: every tick); summary figures still use every tick"),
    key("run", "plant_log", int(0, protocol::id::MAX_LEGS as i64), I(0), "leg",
        "write plant.csv: this leg's link accelerations, inertial torques, motor rates and gear impacts, and all feet's vertical force, at every plant step (0: off; columns in hil-engine/src/log/plant.rs)"),
    key("run", "min_body_height_m", num(0.0, 10.0), N(0.5), "m",
        "health check: the run fails (\"fell\") when the body (mean hip height) is below this"),
    key("run", "max_silent_s", open(0.0, 3600.0), N(0.5), "s",
        "health check: the run fails (\"silent\") when no leg's command arrived for this long (simulated time, the same on every transport)"),
    key("run", "rt_priority", int(0, 99), I(0), "",
        "real time: SCHED_FIFO priority of the loop and the controller process (0: normal scheduling; needs run.wait = \"sleep\")"),
    key("run", "cpu", int(-1, crate::os::affinity::MAX_CPUS as i64 - 1), I(-1), "",
        "real time: the CPU the loop and the controller process are pinned to (-1: not pinned; see hil rt-host)"),
    key("run", "nice", int(-20, 19), I(0), "",
        "real time: nice value of the loop and the controller process"),
    key("run", "wait", Kind::Word(&["spin", "sleep"]), T("spin"), "",
        "real time: busy-wait for ticks and poll serial links (spin), or sleep and block (sleep)"),
    // [faults]: fault injection, all off.
    key("faults", "seed", int(0, i64::MAX), I(1), "", "seed of the fault generator (xorshift64*)"),
    key("faults", "legs", Kind::Text("all, or legs such as 1-6 or 1,3,5"), T("all"), "",
        "the legs the link faults apply to"),
    key("faults", "down_loss", num(0.0, 1.0), N(0.0), "", "plant -> controllers: loss probability per frame"),
    key("faults", "down_burst_enter", num(0.0, 1.0), N(0.0), "", "plant -> controllers: probability per frame of entering a loss burst (Gilbert-Elliott)"),
    key("faults", "down_burst_exit", open(0.0, 1.0), N(0.5), "", "plant -> controllers: probability per frame of leaving a loss burst"),
    key("faults", "down_delay_ticks", int(0, 10_000), I(0), "tick", "plant -> controllers: every frame delivered this many ticks late"),
    key("faults", "down_duplicate", num(0.0, 1.0), N(0.0), "", "plant -> controllers: probability a frame is delivered twice"),
    key("faults", "down_reorder", num(0.0, 1.0), N(0.0), "", "plant -> controllers: probability a frame swaps places with the next"),
    key("faults", "down_corrupt", num(0.0, 1.0), N(0.0), "", "plant -> controllers: probability a frame is corrupted (and dropped by the CRC)"),
    key("faults", "up_loss", num(0.0, 1.0), N(0.0), "", "controllers -> plant: loss probability per frame"),
    key("faults", "up_burst_enter", num(0.0, 1.0), N(0.0), "", "controllers -> plant: probability per frame of entering a loss burst"),
    key("faults", "up_burst_exit", open(0.0, 1.0), N(0.5), "", "controllers -> plant: probability per frame of leaving a loss burst"),
    key("faults", "up_delay_ticks", int(0, 10_000), I(0), "tick", "controllers -> plant: every frame delivered this many ticks late"),
    key("faults", "up_duplicate", num(0.0, 1.0), N(0.0), "", "controllers -> plant: probability a frame is delivered twice"),
    key("faults", "up_reorder", num(0.0, 1.0), N(0.0), "", "controllers -> plant: probability a frame swaps places with the next"),
    key("faults", "up_corrupt", num(0.0, 1.0), N(0.0), "", "controllers -> plant: probability a frame is corrupted (and dropped)"),
    key("faults", "silence_leg", int(0, 127), I(0), "", "a leg whose frames (both directions) are dropped for a while (0: none)"),
    key("faults", "silence_from_s", num(0.0, 1e6), N(0.0), "s", "when the silence starts"),
    key("faults", "silence_duration_s", num(0.0, 1e6), N(0.0), "s", "how long it lasts"),
    key("faults", "reset_leg", int(0, 127), I(0), "", "a leg whose controller is power-cycled (0: none; in-process only)"),
    key("faults", "reset_at_s", num(0.0, 1e6), N(0.0), "s", "when"),
    key("faults", "stall_from_s", num(0.0, 1e6), N(0.0), "s", "when the plant stalls (sends nothing, does not advance)"),
    key("faults", "stall_duration_s", num(0.0, 1e6), N(0.0), "s", "for how long (0: no stall)"),
    // [qemu]: the emulated firmware.
    // [bus]: what the plant's end speaks (hil-engine/src/bus/, docs/ACTUATORS.md);
    // the MIT ranges' defaults are bus::mit::RANGES.
    key("bus", "profile", Kind::Word(&crate::bus::NAMES), T("hil"), "",
        "what the plant's node speaks on the bus: hil (this project's protocol, the leg firmware's), mit (every joint an MIT-mode actuator), dbc (the messages of your DBC, bus.dbc, as bus.dbc_map binds them) or cia402 (every joint a CANopen CiA 402 drive, docs/CIA402.md)"),
    key("bus", "mit_p_max_rad", open(0.0, 1e3), N(MIT.p_max as f64), "rad", "mit: P_MAX, positions on the wire in [-P_MAX, P_MAX]"),
    key("bus", "mit_v_max_rad_s", open(0.0, 1e4), N(MIT.v_max as f64), "rad/s", "mit: V_MAX, speeds in [-V_MAX, V_MAX]"),
    key("bus", "mit_t_max_nm", open(0.0, 1e5), N(MIT.t_max as f64), "N m", "mit: T_MAX, torques in [-T_MAX, T_MAX], and the actuator's limit (default: joint.torque_max_nm of Table I)"),
    key("bus", "mit_kp_max", open(0.0, 1e7), N(MIT.kp_max as f64), "N m/rad", "mit: KP_MAX, kp in [0, KP_MAX]"),
    key("bus", "mit_kd_max", open(0.0, 1e5), N(MIT.kd_max as f64), "N m s/rad", "mit: KD_MAX, kd in [0, KD_MAX]"),
    key("bus", "mit_master_id", int(0, 0x7FF), I(0), "", "mit: the CAN identifier the actuators reply on (the drives' CAN_MASTER)"),
    key("bus", "mit_ids", Kind::Text("a comma-separated list of one identifier per joint, 1..255, e.g. \"11,12,21,22,...\""), T(""), "",
        "mit: each joint's CAN identifier, leg 1's hip, leg 1's knee, leg 2's hip, ... (empty: leg n's hip 2n - 1, its knee 2n)"),
    key("bus", "cia402_ids", Kind::Text("a comma-separated list of one CANopen node-ID per joint, 1..127, e.g. \"11,12,21,22,...\""), T(""), "",
        "cia402: each joint's node-ID, leg 1's hip, leg 1's knee, leg 2's hip, ... (empty: leg n's hip 2n - 1, its knee 2n)"),
    key("bus", "dbc", Kind::Text("a path to a DBC file"), T(""), "",
        "dbc: the DBC whose messages the plant speaks (docs/DBC.md; --dbc FILE)"),
    key("bus", "dbc_map", Kind::Text("a path to a map (TOML)"), T(""), "",
        "dbc: which signals of bus.dbc carry the plant's values and the torque commands (docs/DBC.md; --map FILE)"),
    key("bus", "mit_timeout_s", num(0.0, 3600.0), N(0.0), "s",
        "mit: an actuator in motor mode that hears no command for this long applies bus.mit_on_timeout, reported as a fault (0: never, as the mini cheetah firmware's CAN timeout of 0)"),
    key("bus", "mit_on_timeout", Kind::Word(&crate::bus::mit::OnTimeout::NAMES), T("zero"), "",
        "mit: what a timed-out actuator does: zero (kp, kd and t_ff 0, no torque: the mini cheetah firmware's), hold (its last set point), damp (kp 0, v_des 0, kd bus.mit_damp_kd)"),
    key("bus", "mit_damp_kd", num(0.0, 1e5), N(20.0), "N m s/rad", "mit: the damping of bus.mit_on_timeout = \"damp\""),
    key("bus", "cycle_hz", num(0.0, 1e6), N(0.0), "Hz",
        "the master's cycle, the run's tick (mit; 0: the fastest whole-Hz rate that divides the plant rate, at most controller.control_rate_hz, with every bus of the layout under the 75 % load limit); the hil profile's cycle is controller.control_rate_hz"),
    key("bus", "bitrate_bps", int(10_000, 1_000_000), I(1_000_000), "bit/s",
        "the bit rate of every bus of the layout (classic CAN, at most 1 Mbit/s): the load checks, hil budget and bus.log's frame timing"),
    key("qemu", "machine", Kind::Word(crate::transport::firmware::MACHINE_NAMES), T(crate::transport::firmware::MACHINES[0].name), "",
        "the emulated machine and processor of --transport qemu (each one's processor: README, \"Processors in the loop\"; the first is the default)"),
    key("qemu", "firmware", Kind::Text("a path to an ELF image"), T(""), "",
        "the firmware image --transport qemu runs (empty: HIL_FIRMWARE, else built from the source tree for the machine)"),
];

/// The sections these keys fill, in the order `hil config show` prints them.
pub const SECTIONS: &[&str] = &[
    "locomotion",
    "controller",
    "run",
    "sensor",
    "bus",
    "faults",
    "qemu",
];

/// The key `section.name`.
pub fn find(section: &str, name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.section == section && k.name == name)
}

/// The keys of `section`.
pub fn of_section(section: &str) -> impl Iterator<Item = &'static Key> + '_ {
    KEYS.iter().filter(move |k| k.section == section)
}

pub use crate::spell::closest;

/// Every key of this list with its value in `doc`, or its default where
/// `doc` does not set it: the resolved host configuration of a run.
pub fn resolved(doc: &toml::Table) -> toml::Table {
    let mut out = toml::Table::new();
    for k in KEYS {
        let given = doc
            .get(k.section)
            .and_then(toml::Value::as_table)
            .and_then(|t| t.get(k.name));
        let v = given.cloned().unwrap_or_else(|| k.default.value());
        out.entry(k.section)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .expect("a section is a table")
            .insert(k.name.into(), v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_once_and_its_default_allowed() {
        for (i, k) in KEYS.iter().enumerate() {
            assert!(
                KEYS[..i]
                    .iter()
                    .all(|o| (o.section, o.name) != (k.section, k.name)),
                "{}.{} listed twice",
                k.section,
                k.name
            );
            assert!(SECTIONS.contains(&k.section), "{}", k.section);
            assert!(
                !k.meaning.is_empty(),
                "{}.{} has no meaning",
                k.section,
                k.name
            );
        }
    }

    #[test]
    fn the_force_resolutions_are_the_protocols() {
        let k = find("controller", "force_lsb_n").unwrap();
        assert_eq!(k.default, DefaultValue::Integer(1));
        assert_eq!(k.kind.allowed(), "one of 1, 2, 4, 8");
    }

    #[test]
    fn misspellings_find_their_key() {
        let names = ["duty_factor", "gait", "trajectory", "step_length_m"];
        assert_eq!(closest("duty_facter", names), Some("duty_factor"));
        assert_eq!(closest("Gait", names), Some("gait"));
        assert_eq!(closest("trajcetory", names), Some("trajectory"));
        assert_eq!(closest("completely_else", names), None);
    }
}
