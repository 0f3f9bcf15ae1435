//! The DBC description of the bus, generated from the same [`Signal`]s the code uses.
//!
//! `protocol/hexapod.dbc` is `dbc(6)`; a test fails when the committed file and
//! this generator differ (regenerate with `UPDATE_DBC=1 cargo test -p protocol --test dbc`).

use core::fmt::{self, Display, Formatter, Write};

use crate::id::{pack, Function, MAX_LEGS, PLANT};
use crate::message::frame_len;
use crate::params::Param;
use crate::signal::{Kind, Signal};
use crate::wire::config::{self, AckResult};
use crate::wire::state::{FaultCode, NodeState};
use crate::wire::{command, heartbeat, sensor, status, sync};

/// The DBC text for a robot with `legs` legs (`Display` it).
#[derive(Debug, Clone, Copy)]
pub struct Dbc<'a> {
    legs: u8,
    names: Names<'a>,
}

/// The names of the codes this crate carries but does not define (the
/// controller's lists of gaits and trajectories), for the value tables.
#[derive(Debug, Clone, Copy)]
pub struct Names<'a> {
    /// Gait names by code (`WG`, `EPHC`, ...).
    pub gait: &'a [&'a str],
    /// Trajectory names by code (`CYCLOID`, `SINE`).
    pub trajectory: &'a [&'a str],
}

/// The DBC for legs `1..=legs` (clamped to 1..=MAX_LEGS) and the plant.
pub fn dbc<'a>(legs: u8, names: Names<'a>) -> Dbc<'a> {
    Dbc {
        legs: legs.clamp(1, MAX_LEGS),
        names,
    }
}

struct NodeName(u8);

impl Display for NodeName {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        if self.0 == PLANT {
            f.write_str("PLANT")
        } else {
            write!(f, "LEG{}", self.0)
        }
    }
}

/// Who receives a message.
#[derive(Clone, Copy)]
enum Rx {
    Plant,
    Leg(u8),
    AllLegs(u8),
}

impl Display for Rx {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match *self {
            Rx::Plant => f.write_str("PLANT"),
            Rx::Leg(n) => write!(f, "{}", NodeName(n)),
            Rx::AllLegs(n) => {
                for i in 1..=n {
                    if i > 1 {
                        f.write_char(',')?;
                    }
                    write!(f, "{}", NodeName(i))?;
                }
                Ok(())
            }
        }
    }
}

/// One message of the DBC.
struct Msg {
    function: Function,
    node: u8,
    name: &'static str,
    sender: u8,
    rx: Rx,
    comment: &'static str,
}

impl Msg {
    fn id(&self) -> u16 {
        pack(self.function, self.node).unwrap_or(0)
    }

    fn signals(&self) -> &'static [Signal] {
        match self.function {
            Function::Sync => &sync::SIGNALS,
            Function::Sensor => &sensor::SIGNALS,
            Function::Command => &command::SIGNALS,
            Function::Status => &status::SIGNALS,
            Function::Heartbeat => &heartbeat::SIGNALS,
            Function::Config => &[],
            Function::ConfigCommit => &[config::HASH, config::COUNT],
            Function::ConfigAck => &[config::HASH, config::RESULT],
        }
    }
}

fn messages(legs: u8, mut each: impl FnMut(&Msg) -> fmt::Result) -> fmt::Result {
    use Function::*;
    each(&Msg {
        function: Sync,
        node: PLANT,
        name: "SYNC",
        sender: PLANT,
        rx: Rx::AllLegs(legs),
        comment: "start of control tick k, every 0.5 ms",
    })?;
    let per_leg: [(Function, &str, bool, &str); 7] = [
        (
            Status,
            "STATUS",
            false,
            "leg state or fault change, at most every 20 ticks",
        ),
        (
            Command,
            "COMMAND",
            false,
            "joint torque commands for tick SEQ8, every tick",
        ),
        (
            Sensor,
            "SENSOR",
            true,
            "joint angles and foot force of tick SEQ4, every tick",
        ),
        (
            Config,
            "CONFIG",
            true,
            "one configuration parameter, multiplexed by INDEX, before the run",
        ),
        (
            ConfigCommit,
            "CONFIG_COMMIT",
            true,
            "end of the configuration set with its CRC-32C",
        ),
        (
            ConfigAck,
            "CONFIG_ACK",
            false,
            "the CRC-32C the leg computed and its verdict",
        ),
        (Heartbeat, "HEARTBEAT", false, "liveness at 10 Hz"),
    ];
    for (function, name, to_leg, comment) in per_leg {
        if function == Heartbeat {
            each(&Msg {
                function,
                node: PLANT,
                name,
                sender: PLANT,
                rx: Rx::AllLegs(legs),
                comment: "plant liveness at 10 Hz with the full tick counter",
            })?;
        }
        for n in 1..=legs {
            let (sender, rx) = if to_leg {
                (PLANT, Rx::Leg(n))
            } else {
                (n, Rx::Plant)
            };
            each(&Msg {
                function,
                node: n,
                name,
                sender,
                rx,
                comment,
            })?;
        }
    }
    Ok(())
}

fn write_signal(f: &mut Formatter<'_>, s: &Signal, mux: &str, rx: Rx) -> fmt::Result {
    let sign = if s.is_signed() || s.kind == Kind::Float32 {
        '-'
    } else {
        '+'
    };
    write!(
        f,
        " SG_ {}{} : {}|{}@1{} (",
        s.name, mux, s.start, s.bits, sign
    )?;
    s.scale.write_physical(1, f)?;
    f.write_str(",0) [")?;
    if s.kind == Kind::Float32 {
        f.write_str("0|0")?;
    } else {
        s.scale.write_physical(s.raw_min(), f)?;
        f.write_char('|')?;
        s.scale.write_physical(s.raw_max(), f)?;
    }
    writeln!(f, "] \"{}\" {}", s.unit, rx)
}

/// The signal a Config parameter occupies in the multiplexed Config frame.
pub fn param_signal(p: Param) -> Signal {
    let (name, unit, comment) = p.describe();
    Signal {
        name,
        field: crate::error::Field::Param(p),
        start: config::VALUE.start,
        bits: config::VALUE.bits,
        kind: if p.is_float() {
            Kind::Float32
        } else {
            Kind::Unsigned
        },
        scale: crate::signal::Scale::ONE,
        unit,
        comment,
    }
}

fn param_range(p: Param, names: &Names<'_>) -> Option<(u32, u32)> {
    let last = |list: &[&str]| list.len().saturating_sub(1) as u32;
    match p {
        Param::Gait => Some((0, last(names.gait))),
        Param::Trajectory => Some((0, last(names.trajectory))),
        Param::ForceFeedback => Some((0, 1)),
        Param::LegIndex | Param::NLegs => Some((1, u32::from(MAX_LEGS))),
        Param::WatchdogTicks => Some((1, u32::MAX)),
        _ => None,
    }
}

fn write_config_signals(f: &mut Formatter<'_>, rx: Rx, names: &Names<'_>) -> fmt::Result {
    let i = &config::INDEX;
    writeln!(
        f,
        " SG_ {} M : {}|{}@1+ (1,0) [0|{}] \"\" {}",
        i.name,
        i.start,
        i.bits,
        Param::ALL.len() - 1,
        rx
    )?;
    for p in Param::ALL {
        let s = param_signal(p);
        let mux = MuxTag(p as u8);
        match param_range(p, names) {
            Some((lo, hi)) => writeln!(
                f,
                " SG_ {} {} : {}|{}@1+ (1,0) [{}|{}] \"{}\" {}",
                s.name, mux, s.start, s.bits, lo, hi, s.unit, rx
            )?,
            None => {
                let mut tag = MuxBuf::default();
                write!(tag, " {mux}")?;
                write_signal(f, &s, tag.as_str(), rx)?;
            }
        }
    }
    Ok(())
}

struct MuxTag(u8);

impl Display for MuxTag {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        write!(f, "m{}", self.0)
    }
}

/// A tiny fixed string for the multiplexer tag.
#[derive(Default)]
struct MuxBuf {
    buf: [u8; 8],
    len: usize,
}

impl MuxBuf {
    fn as_str(&self) -> &str {
        core::str::from_utf8(&self.buf[..self.len]).unwrap_or("")
    }
}

impl Write for MuxBuf {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.buf.len() {
            return Err(fmt::Error);
        }
        self.buf[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

fn write_msg_name(f: &mut Formatter<'_>, m: &Msg) -> fmt::Result {
    if m.function == Function::Sync {
        f.write_str(m.name)
    } else {
        write!(f, "{}_{}", m.name, NodeName(m.node))
    }
}

fn write_values(
    f: &mut Formatter<'_>,
    id: u16,
    signal: &str,
    table: &mut dyn Iterator<Item = (i64, &str)>,
) -> fmt::Result {
    write!(f, "VAL_ {id} {signal}")?;
    for (v, name) in table {
        write!(f, " {v} \"{name}\"")?;
    }
    writeln!(f, " ;")
}

impl Display for Dbc<'_> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        f.write_str("VERSION \"hexapod-hil protocol 1\"\n\n\nNS_ :\n\tCM_\n\tVAL_\n\tSIG_VALTYPE_\n\nBS_:\n\nBU_: PLANT")?;
        for n in 1..=self.legs {
            write!(f, " {}", NodeName(n))?;
        }
        f.write_str("\n\n")?;
        messages(self.legs, |m| {
            f.write_str("BO_ ")?;
            write!(f, "{} ", m.id())?;
            write_msg_name(f, m)?;
            writeln!(f, ": {} {}", frame_len(m.function), NodeName(m.sender))?;
            if m.function == Function::Config {
                write_config_signals(f, m.rx, &self.names)?;
            }
            for s in m.signals() {
                write_signal(f, s, "", m.rx)?;
            }
            f.write_char('\n')
        })?;
        f.write_str("\n")?;
        writeln!(
            f,
            "CM_ \"Hexapod HIL bus, generated by the protocol crate; id = function << 7 | node.\";"
        )?;
        for n in 0..=self.legs {
            let what = if n == PLANT {
                "the plant (robot body side)"
            } else {
                "leg controller"
            };
            writeln!(f, "CM_ BU_ {} \"{}\";", NodeName(n), what)?;
        }
        messages(self.legs, |m| {
            writeln!(f, "CM_ BO_ {} \"{}\";", m.id(), m.comment)?;
            for s in m.signals() {
                writeln!(f, "CM_ SG_ {} {} \"{}\";", m.id(), s.name, s.comment)?;
            }
            if m.function == Function::Config {
                writeln!(
                    f,
                    "CM_ SG_ {} {} \"{}\";",
                    m.id(),
                    config::INDEX.name,
                    config::INDEX.comment
                )?;
                for p in Param::ALL {
                    let s = param_signal(p);
                    writeln!(f, "CM_ SG_ {} {} \"{}\";", m.id(), s.name, s.comment)?;
                }
            }
            Ok(())
        })?;
        messages(self.legs, |m| {
            let id = m.id();
            for s in m.signals() {
                if let Some(na) = s.raw_na() {
                    write_values(f, id, s.name, &mut core::iter::once((na, "NOT_AVAILABLE")))?;
                }
                match (m.function, s.name) {
                    (_, "STATE") => write_values(
                        f,
                        id,
                        "STATE",
                        &mut NodeState::ALL.iter().map(|x| (*x as i64, x.name())),
                    )?,
                    (_, "FAULT") => write_values(
                        f,
                        id,
                        "FAULT",
                        &mut FaultCode::ALL.iter().map(|x| (*x as i64, x.name())),
                    )?,
                    (Function::ConfigAck, "RESULT") => write_values(
                        f,
                        id,
                        "RESULT",
                        &mut AckResult::ALL.iter().map(|x| (*x as i64, x.name())),
                    )?,
                    _ => {}
                }
            }
            if m.function == Function::Config {
                write_values(
                    f,
                    id,
                    "INDEX",
                    &mut Param::ALL.iter().map(|p| (*p as i64, p.describe().0)),
                )?;
                write_values(
                    f,
                    id,
                    "GAIT",
                    &mut self
                        .names
                        .gait
                        .iter()
                        .enumerate()
                        .map(|(i, n)| (i as i64, *n)),
                )?;
                write_values(
                    f,
                    id,
                    "TRAJECTORY",
                    &mut self
                        .names
                        .trajectory
                        .iter()
                        .enumerate()
                        .map(|(i, n)| (i as i64, *n)),
                )?;
                write_values(
                    f,
                    id,
                    "FORCE_FEEDBACK",
                    &mut [(0, "OFF"), (1, "ON")].into_iter(),
                )?;
            }
            Ok(())
        })?;
        messages(self.legs, |m| {
            if m.function == Function::Config {
                for p in Param::ALL.into_iter().filter(|p| p.is_float()) {
                    writeln!(f, "SIG_VALTYPE_ {} {} : 1;", m.id(), p.describe().0)?;
                }
            }
            Ok(())
        })
    }
}
