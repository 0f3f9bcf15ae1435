//! The map (docs/DBC.md): a small TOML file naming, for each leg, the DBC
//! signals that carry the plant's values (joint angles, rates, the foot's
//! force, the tick counter: the plant sends them) and the torque commands
//! (the plant receives them), checked against the DBC before anything runs.

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;

use super::{Database, Signal};

/// The joints' names in a leg's keys (hip, knee).
pub const JOINTS: [&str; 2] = ["hip", "knee"];
/// The foot force's axes in a leg's keys (x forward, y up).
pub const AXES: [&str; 2] = ["x", "y"];

/// What a mapped signal carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A joint's angle [rad]: (leg, joint), 0-based (joint 0 hip, 1 knee); sent.
    Angle(usize, usize),
    /// A joint's rate [rad/s]: (leg, joint); sent.
    Rate(usize, usize),
    /// A foot's force [N]: (leg, axis), axis 0 x (forward), 1 y (up); sent.
    Force(usize, usize),
    /// The plant's tick counter, modulo the signal's span; sent.
    Tick,
    /// A joint's torque command [N m]: (leg, joint); received.
    Torque(usize, usize),
}

impl Role {
    /// Whether the plant sends it (else it receives it).
    pub fn sent(self) -> bool {
        !matches!(self, Role::Torque(..))
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Role::Angle(leg, joint) => write!(f, "leg {} {}_angle", leg + 1, JOINTS[joint]),
            Role::Rate(leg, joint) => write!(f, "leg {} {}_rate", leg + 1, JOINTS[joint]),
            Role::Force(leg, axis) => write!(f, "leg {} foot_force_{}", leg + 1, AXES[axis]),
            Role::Tick => f.write_str("tick.signal"),
            Role::Torque(leg, joint) => write!(f, "leg {} {}_torque", leg + 1, JOINTS[joint]),
        }
    }
}

/// One mapped signal: its role, its message and signal (indices into the
/// [`Database`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Binding {
    /// What it carries.
    pub role: Role,
    /// The message's index in [`Database::messages`].
    pub msg: usize,
    /// The signal's index in that message's signals.
    pub sig: usize,
}

/// The bounds of the plant's values (`[ranges]`), for the range check: a
/// sent signal must hold `-bound..bound`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ranges {
    /// A joint angle's bound [rad] (default pi).
    #[serde(default = "Ranges::angle")]
    pub angle_rad: f64,
    /// A joint rate's bound [rad/s] (default 50).
    #[serde(default = "Ranges::rate")]
    pub rate_rad_s: f64,
    /// A foot force component's bound [N] (default 16,383: the `hil`
    /// profile's Sensor field at its default resolution).
    #[serde(default = "Ranges::force")]
    pub force_n: f64,
}

impl Ranges {
    fn angle() -> f64 {
        std::f64::consts::PI
    }
    fn rate() -> f64 {
        50.0
    }
    fn force() -> f64 {
        16_383.0
    }
}

impl Default for Ranges {
    fn default() -> Self {
        Self {
            angle_rad: Self::angle(),
            rate_rad_s: Self::rate(),
            force_n: Self::force(),
        }
    }
}

/// A leg's keys (`[[leg]]`): each `"MESSAGE.SIGNAL"`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct LegKeys {
    hip_angle: String,
    knee_angle: String,
    hip_rate: Option<String>,
    knee_rate: Option<String>,
    foot_force_x: Option<String>,
    foot_force_y: Option<String>,
    hip_torque: String,
    knee_torque: String,
}

/// `[tick]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TickKeys {
    signal: String,
}

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    #[serde(default)]
    ranges: Ranges,
    tick: Option<TickKeys>,
    #[serde(default)]
    leg: Vec<LegKeys>,
}

/// Why a map was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MapError {
    /// What is wrong, naming the key, the message and the signal.
    pub what: String,
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.what)
    }
}

impl std::error::Error for MapError {}

fn refuse<T>(what: String) -> Result<T, MapError> {
    Err(MapError { what })
}

/// A map checked against its DBC.
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    /// The legs mapped.
    pub legs: usize,
    /// The plant's value bounds.
    pub ranges: Ranges,
    /// Every mapped signal.
    pub bindings: Vec<Binding>,
    /// The messages the plant sends (indices into the DBC's), in the DBC's order.
    pub sends: Vec<usize>,
    /// The messages the plant receives: the torque commands.
    pub receives: Vec<usize>,
    /// The cycle of the mapped messages' `GenMsgCycleTime` [Hz]; None: none given.
    pub cycle_hz: Option<f64>,
}

impl Map {
    /// Reads a map's TOML text and checks it against `db`.
    pub fn parse(text: &str, db: &Database) -> Result<Self, MapError> {
        let file: MapFile = toml::from_str(text).map_err(|e| MapError {
            what: e.to_string().trim_end().to_string(),
        })?;
        Self::check(file, db)
    }

    fn check(file: MapFile, db: &Database) -> Result<Self, MapError> {
        let n = file.leg.len();
        if !(1..=usize::from(protocol::MAX_LEGS)).contains(&n) {
            return refuse(format!(
                "{n} [[leg]] tables: a map names 1 to {} legs",
                protocol::MAX_LEGS
            ));
        }
        let r = file.ranges;
        for (key, v) in [
            ("angle_rad", r.angle_rad),
            ("rate_rad_s", r.rate_rad_s),
            ("force_n", r.force_n),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return refuse(format!("ranges.{key} = {v}: a bound above 0"));
            }
        }
        // Every key with its role, in the file's order.
        let mut keys: Vec<(Role, &str)> = Vec::new();
        if let Some(t) = &file.tick {
            keys.push((Role::Tick, &t.signal));
        }
        for (leg, k) in file.leg.iter().enumerate() {
            keys.push((Role::Angle(leg, 0), &k.hip_angle));
            keys.push((Role::Angle(leg, 1), &k.knee_angle));
            for (joint, s) in [&k.hip_rate, &k.knee_rate].into_iter().enumerate() {
                if let Some(s) = s {
                    keys.push((Role::Rate(leg, joint), s));
                }
            }
            for (axis, s) in [&k.foot_force_x, &k.foot_force_y].into_iter().enumerate() {
                if let Some(s) = s {
                    keys.push((Role::Force(leg, axis), s));
                }
            }
            keys.push((Role::Torque(leg, 0), &k.hip_torque));
            keys.push((Role::Torque(leg, 1), &k.knee_torque));
        }
        let mut bindings: Vec<Binding> = Vec::new();
        for (role, text) in keys {
            let b = bind(role, text, db)?;
            if let Some(o) = bindings.iter().find(|o| (o.msg, o.sig) == (b.msg, b.sig)) {
                return refuse(format!(
                    "{role} and {} both name signal {}: one signal carries one value",
                    o.role,
                    name(db, &b)
                ));
            }
            let sig = &db.messages[b.msg].signals[b.sig];
            if role == Role::Tick && !tick_ok(sig) {
                return refuse(format!(
                    "tick.signal: signal {} (line {}) must count whole ticks from 0: unsigned, factor 1, offset 0, [min|max] [0|0] or its whole span (it wraps at 2^length)",
                    name(db, &b),
                    sig.line
                ));
            }
            if let Some(need) = needed(role, &r) {
                check_range(role, sig, &db.messages[b.msg].name, need)?;
            }
            bindings.push(b);
        }
        // A message goes one way.
        let mut dir: BTreeMap<usize, Binding> = BTreeMap::new();
        for b in &bindings {
            match dir.get(&b.msg) {
                Some(o) if o.role.sent() != b.role.sent() => {
                    let m = &db.messages[b.msg].name;
                    let (s, t) = if o.role.sent() { (o, b) } else { (b, o) };
                    return refuse(format!(
                        "message {m} carries {} (the plant sends it) and {} (the plant receives it): a message goes one way",
                        s.role, t.role
                    ));
                }
                Some(_) => {}
                None => {
                    dir.insert(b.msg, *b);
                }
            }
        }
        // One identifier, one message, on the bus the plant speaks.
        for &i in dir.keys() {
            let m = &db.messages[i];
            if let Some(o) = db
                .messages
                .iter()
                .enumerate()
                .find(|&(j, o)| j != i && o.id == m.id && o.extended == m.extended)
            {
                let kind = if m.extended { "extended " } else { "" };
                return refuse(format!(
                    "{kind}identifier {:#x} is used twice: messages {} (line {}) and {} (line {})",
                    m.id, m.name, m.line, o.1.name, o.1.line
                ));
            }
        }
        // The cycle: every mapped message's GenMsgCycleTime, if given, agrees.
        let mut cycle: Option<(u32, &str)> = None;
        for &i in dir.keys() {
            let m = &db.messages[i];
            match (m.cycle_ms, cycle) {
                (Some(ms), Some((c, other))) if ms != c => {
                    return refuse(format!(
                        "message {} cycles every {ms} ms and message {other} every {c} ms: the plant ticks at one cycle",
                        m.name
                    ))
                }
                (Some(0), _) => {
                    return refuse(format!("message {}: GenMsgCycleTime 0 ms", m.name))
                }
                (Some(ms), None) => cycle = Some((ms, &m.name)),
                _ => {}
            }
        }
        let (sends, receives) = dir.iter().partition::<Vec<_>, _>(|(_, b)| b.role.sent());
        Ok(Self {
            legs: n,
            ranges: r,
            bindings,
            sends: sends.into_iter().map(|(&i, _)| i).collect(),
            receives: receives.into_iter().map(|(&i, _)| i).collect(),
            cycle_hz: cycle.map(|(ms, _)| 1000.0 / f64::from(ms)),
        })
    }

    /// Reads the map file at `path` and checks it against `db`; the error
    /// names the file.
    pub fn read(path: &std::path::Path, db: &Database) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text, db).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// `MESSAGE.SIGNAL` as bound.
fn name(db: &Database, b: &Binding) -> String {
    let m = &db.messages[b.msg];
    format!("{}.{}", m.name, m.signals[b.sig].name)
}

/// The binding of `role` to `"MESSAGE.SIGNAL"`.
fn bind(role: Role, text: &str, db: &Database) -> Result<Binding, MapError> {
    let Some((m, s)) = text.split_once('.') else {
        return refuse(format!("{role} = {text:?}: write \"MESSAGE.SIGNAL\""));
    };
    let Some(msg) = db.messages.iter().position(|x| x.name == m) else {
        return refuse(format!("{role} = {text:?}: the DBC has no message {m}"));
    };
    let Some(sig) = db.messages[msg].signals.iter().position(|x| x.name == s) else {
        return refuse(format!("{role} = {text:?}: message {m} has no signal {s}"));
    };
    Ok(Binding { role, msg, sig })
}

/// The values the plant sends on a signal of `role`, lowest and highest
/// (None: it receives it).
fn needed(role: Role, r: &Ranges) -> Option<(f64, f64)> {
    let b = match role {
        Role::Angle(..) => r.angle_rad,
        Role::Rate(..) => r.rate_rad_s,
        Role::Force(..) => r.force_n,
        Role::Tick | Role::Torque(..) => return None,
    };
    Some((-b, b))
}

/// Refuses a signal whose range cannot hold `lo..hi`, saying what it would need.
fn check_range(role: Role, sig: &Signal, msg: &str, (lo, hi): (f64, f64)) -> Result<(), MapError> {
    let (a, b) = sig.range();
    // Half a count of slack: a value that rounds to the end is carried.
    let slack = 0.5 * sig.factor.abs();
    if a <= lo + slack && b >= hi - slack {
        return Ok(());
    }
    let unit = if sig.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", sig.unit)
    };
    let span = (lo - sig.offset).abs().max((hi - sig.offset).abs()) / sig.factor.abs();
    let bits = (span + 1.0).log2().ceil() as u32 + 1;
    let (a, b, lo, hi) = (num(a), num(b), num(lo), num(hi));
    let mut what = format!(
        "{role}: signal {msg}.{} (line {}) holds {a}..{b}{unit}; the plant sends {lo}..{hi}{unit}: it needs a range of at least {lo}..{hi}{unit}, at factor {} and offset {} a signed signal of {bits} bits",
        sig.name, sig.line, sig.factor, sig.offset
    );
    if sig.min != 0.0 || sig.max != 0.0 {
        what.push_str(&format!(" and [min|max] at least [{lo}|{hi}]"));
    }
    refuse(what)
}

/// `x` to ten significant digits, for a message.
fn num(x: f64) -> String {
    let r: f64 = format!("{x:.9e}").parse().unwrap_or(x);
    format!("{r}")
}

/// Whether a signal can carry the tick counter: unsigned whole counts
/// from 0 over its whole span (the counter wraps at 2^length).
pub fn tick_ok(sig: &Signal) -> bool {
    let (_, top) = sig.raw_range();
    !sig.signed && sig.factor == 1.0 && sig.offset == 0.0 && sig.range() == (0.0, top as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DBC: &str = r#"
BO_ 288 FB1: 8 PLANT
 SG_ HIP_POS : 7|16@0- (0.0001,0) [0|0] "rad" CTRL
 SG_ KNEE_POS : 23|16@0- (0.0001,0) [0|0] "rad" CTRL
 SG_ HIP_VEL : 39|16@0- (0.01,0) [0|0] "rad/s" CTRL
 SG_ SMALL : 55|8@0- (0.0001,0) [0|0] "rad" CTRL
BO_ 544 CMD1: 4 CTRL
 SG_ HIP_TAU : 0|16@1- (0.02,0) [0|0] "N m" PLANT
 SG_ KNEE_TAU : 16|16@1- (0.02,0) [0|0] "N m" PLANT
BO_ 544 DUP: 1 CTRL
 SG_ X : 0|8@1+ (1,0) [0|0] "" PLANT
BO_ 80 SYNC: 1 PLANT
 SG_ TICK : 0|8@1+ (1,0) [0|0] "" CTRL
BA_ "GenMsgCycleTime" BO_ 288 1;
"#;

    const MAP: &str = r#"
[tick]
signal = "SYNC.TICK"
[[leg]]
hip_angle = "FB1.HIP_POS"
knee_angle = "FB1.KNEE_POS"
hip_rate = "FB1.HIP_VEL"
hip_torque = "CMD1.HIP_TAU"
knee_torque = "CMD1.KNEE_TAU"
"#;

    fn db() -> Database {
        // Without the duplicate of CMD1's identifier, but for the test of it.
        Database::parse(&DBC.replace("BO_ 544 DUP", "BO_ 545 DUP")).unwrap()
    }

    fn refused(map: &str, db: &Database) -> String {
        Map::parse(map, db).unwrap_err().what
    }

    #[test]
    fn a_good_map_binds_each_key_and_each_direction() {
        let m = Map::parse(MAP, &db()).unwrap();
        assert_eq!(m.legs, 1);
        assert_eq!(m.bindings.len(), 6);
        let names = |v: &[usize]| {
            v.iter()
                .map(|&i| db().messages[i].name.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&m.sends), ["FB1", "SYNC"]);
        assert_eq!(names(&m.receives), ["CMD1"]);
        assert_eq!(m.cycle_hz, Some(1000.0));
    }

    #[test]
    fn bad_maps_are_refused_naming_the_signal() {
        let db = db();
        let e = refused(&MAP.replace("CMD1.KNEE_TAU", "CMD1.NOPE"), &db);
        assert!(
            e.contains("leg 1 knee_torque") && e.contains("message CMD1 has no signal NOPE"),
            "{e}"
        );
        let e = refused(&MAP.replace("CMD1.KNEE_TAU", "CMD9.KNEE_TAU"), &db);
        assert!(e.contains("the DBC has no message CMD9"), "{e}");
        let e = refused(&MAP.replace("FB1.KNEE_POS", "FB1.HIP_POS"), &db);
        assert!(
            e.contains("leg 1 knee_angle and leg 1 hip_angle both name signal FB1.HIP_POS"),
            "{e}"
        );
        let e = refused(&MAP.replace("FB1.KNEE_POS", "FB1.SMALL"), &db);
        assert!(
            e.contains("FB1.SMALL (line 6) holds -0.0128..0.0127 rad")
                && e.contains("at least -3.141592654..3.141592654 rad")
                && e.contains("signed signal of 16 bits"),
            "{e}"
        );
        let e = refused(
            &MAP.replace("hip_rate = \"FB1.HIP_VEL\"", "hip_rate = \"CMD1.HIP_TAU\""),
            &db,
        );
        assert!(e.contains("both name signal CMD1.HIP_TAU"), "{e}");
        let e = refused(&MAP.replace("SYNC.TICK", "FB1.SMALL"), &db);
        assert!(
            e.contains("tick.signal: signal FB1.SMALL (line 6) must count whole ticks"),
            "{e}"
        );
        let e = refused(&format!("{MAP}bogus = 1\n"), &db);
        assert!(e.contains("unknown field `bogus`"), "{e}");
        let dup = Database::parse(DBC).unwrap();
        let e = refused(MAP, &dup);
        assert!(
            e.contains("identifier 0x220 is used twice: messages CMD1 (line 7) and DUP (line 10)"),
            "{e}"
        );
        let e = refused(&format!("[ranges]\nrate_rad_s = 400\n{MAP}"), &db);
        assert!(
            e.contains("leg 1 hip_rate: signal FB1.HIP_VEL")
                && e.contains("at least -400..400 rad/s"),
            "{e}"
        );
    }
}
