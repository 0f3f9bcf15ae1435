//! The DBC description of the bus, generated from the same [`Signal`]s the code uses.
//!
//! `protocol/hexapod.dbc` is `dbc(6)`; a test fails when the committed file and
//! this generator differ (regenerate with `UPDATE_DBC=1 cargo test -p hil-engine --test dbc`).
//! It carries FX and FY at factor 1 (FORCE_LSB = 1 N, the default); for a
//! bus configured otherwise [`Dbc::with_force_lsb`] writes their factor
//! (`hil dbc --set controller.force_lsb_n=2`).

use core::fmt::{self, Display, Formatter, Write};

use crate::id::{pack, Function, MAX_LEGS, PLANT};
use crate::message::frame_len;
use crate::param::ForceLsb;
use crate::params::Param;
use crate::signal::{Kind, Signal};
use crate::wire::config::{self, AckResult};
use crate::wire::heartbeat::NmtState;
use crate::wire::state::{FaultCode, NodeState};
use crate::wire::{clock, command, heartbeat, sensor, status, sync};

/// The DBC text for a robot with `legs` legs (`Display` it).
#[derive(Debug, Clone, Copy)]
pub struct Dbc<'a> {
    legs: u8,
    names: Names<'a>,
    force_lsb: ForceLsb,
}

/// The names of the codes this crate carries but does not define (the
/// controller's lists of gaits, trajectories, time origins and laws), for the value tables.
#[derive(Debug, Clone, Copy)]
pub struct Names<'a> {
    /// Gait names by code (`WG`, `EPHC`, ...).
    pub gait: &'a [&'a str],
    /// Trajectory names by code (`CYCLOID`, `SINE`, ...).
    pub trajectory: &'a [&'a str],
    /// Time-origin names by code (`LIFTOFF`, `TOUCHDOWN`).
    pub time_origin: &'a [&'a str],
    /// Joint-law names by code (`FO`, `PD`, ...).
    pub law: &'a [&'a str],
}

/// The DBC for legs `1..=legs` (clamped to 1..=MAX_LEGS) and the plant.
pub fn dbc<'a>(legs: u8, names: Names<'a>) -> Dbc<'a> {
    Dbc {
        legs: legs.clamp(1, MAX_LEGS),
        names,
        force_lsb: ForceLsb::default(),
    }
}

impl<'a> Dbc<'a> {
    /// The same DBC with the Sensor frames' FX and FY scaled by `lsb` (factor
    /// and range in N for a bus configured with that FORCE_LSB; the default,
    /// and the committed file, is 1 N per count).
    pub fn with_force_lsb(self, lsb: ForceLsb) -> Dbc<'a> {
        Dbc {
            force_lsb: lsb,
            ..self
        }
    }

    /// A signal as this DBC writes it: FX and FY of the Sensor frame at the
    /// configured FORCE_LSB, every other one as it is.
    fn scaled(&self, m: &Msg, s: &Signal) -> Signal {
        let force = m.function == Function::Sensor
            && (s.field == sensor::FX.field || s.field == sensor::FY.field);
        if force {
            Signal {
                scale: crate::signal::Scale::new(self.force_lsb.newtons(), 0),
                ..*s
            }
        } else {
            *s
        }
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

/// How often a message is sent (the DBC's `GenMsgSendType` and `GenMsgCycleTime`).
#[derive(Clone, Copy, PartialEq)]
enum Send {
    /// Every `us` microseconds.
    Cyclic { us: u32 },
    /// On an event (a change, a request, before the run).
    Spontaneous,
}

/// The value names of the `GenMsgSendType` attribute.
const SEND_TYPES: [&str; 2] = ["Cyclic", "Spontaneous"];

/// One message of the DBC.
struct Msg {
    function: Function,
    node: u8,
    name: &'static str,
    sender: u8,
    rx: Rx,
    send: Send,
    comment: &'static str,
}

impl Msg {
    fn id(&self) -> u16 {
        pack(self.function, self.node).unwrap_or(0)
    }

    fn signals(&self) -> &'static [Signal] {
        match self.function {
            Function::Sync => &sync::SIGNALS,
            Function::Clock => &clock::SIGNALS,
            Function::Sensor => &sensor::SIGNALS,
            Function::Command => &command::SIGNALS,
            Function::Status => &status::SIGNALS,
            Function::Heartbeat => &heartbeat::SIGNALS,
            Function::Config => &[],
            Function::ConfigCommit => &[config::VERSION, config::HASH, config::COUNT],
            Function::ConfigAck => &[config::VERSION, config::HASH, config::RESULT],
        }
    }
}

/// The control period in microseconds (f_sc = 2 kHz).
const TICK_US: u32 = 500;

fn messages(legs: u8, mut each: impl FnMut(&Msg) -> fmt::Result) -> fmt::Result {
    use Function::*;
    let tick = Send::Cyclic { us: TICK_US };
    let heartbeat = Send::Cyclic {
        us: heartbeat::HEARTBEAT_PERIOD_TICKS * TICK_US,
    };
    each(&Msg {
        function: Sync,
        node: PLANT,
        name: "SYNC",
        sender: PLANT,
        rx: Rx::AllLegs(legs),
        send: tick,
        comment: "CiA 301 SYNC: start of control tick k, every 0.5 ms",
    })?;
    let per_leg: [(Function, &str, bool, Send, &str); 7] = [
        (
            Status,
            "STATUS",
            false,
            Send::Spontaneous,
            "leg state or fault change, at most every 20 ticks",
        ),
        (
            Command,
            "COMMAND",
            false,
            tick,
            "joint torque commands for tick SEQ8, every tick",
        ),
        (
            Sensor,
            "SENSOR",
            true,
            tick,
            "joint angles and foot force of tick SEQ4, every tick",
        ),
        (
            Heartbeat,
            "HEARTBEAT",
            false,
            heartbeat,
            "CiA 301 heartbeat at 10 Hz (boot-up 0x00 after a reset)",
        ),
        (
            Config,
            "CONFIG",
            true,
            Send::Spontaneous,
            "one configuration parameter, multiplexed by INDEX, before the run",
        ),
        (
            ConfigCommit,
            "CONFIG_COMMIT",
            true,
            Send::Spontaneous,
            "end of the configuration set with its CRC-32C",
        ),
        (
            ConfigAck,
            "CONFIG_ACK",
            false,
            Send::Spontaneous,
            "the CRC-32C the leg computed and its verdict",
        ),
    ];
    for (function, name, to_leg, send, comment) in per_leg {
        if function == Heartbeat {
            // The plant's Clock sits between the Sensor and Heartbeat blocks.
            each(&Msg {
                function: Clock,
                node: PLANT,
                name: "CLOCK",
                sender: PLANT,
                rx: Rx::AllLegs(legs),
                send: Send::Spontaneous,
                comment: "the plant's full tick, before a leg is configured again",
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
                send,
                comment,
            })?;
        }
    }
    Ok(())
}

/// The message's attributes: cycle time in ms (`GenMsgCycleTime`, a float
/// here so that the 0.5 ms period is 0.5, not rounded to a whole ms; also
/// in whole us in `GenMsgCycleTimeUs`), send type, frame format.
fn write_attributes(f: &mut Formatter<'_>, m: &Msg) -> fmt::Result {
    let id = m.id();
    match m.send {
        Send::Cyclic { us } => {
            writeln!(f, "BA_ \"GenMsgSendType\" BO_ {id} 0;")?;
            let ms = f64::from(us) / 1000.0;
            writeln!(f, "BA_ \"GenMsgCycleTime\" BO_ {id} {ms};")?;
            writeln!(f, "BA_ \"GenMsgCycleTimeUs\" BO_ {id} {us};")?;
        }
        Send::Spontaneous => writeln!(f, "BA_ \"GenMsgSendType\" BO_ {id} 1;")?,
    }
    writeln!(f, "BA_ \"VFrameFormat\" BO_ {id} 0;")
}

/// The raw values a receiver accepts where they are fewer than the bits
/// hold: the SYNC counter (1..=240), the NMT state (0..=0x7F).
fn valid_range(s: &Signal) -> Option<(i64, i64)> {
    if s.name == sync::COUNTER.name && s.field == sync::COUNTER.field {
        Some((1, i64::from(crate::seq::SYNC_COUNTER_MAX)))
    } else if s.name == heartbeat::STATE.name && s.field == heartbeat::STATE.field {
        Some((0, 0x7F))
    } else {
        None
    }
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
    } else if let Some((lo, hi)) = valid_range(s) {
        write!(f, "{lo}|{hi}")?;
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
        Param::TimeOrigin => Some((0, last(names.time_origin))),
        Param::ForceFeedback => Some((0, 1)),
        Param::LegIndex | Param::NLegs => Some((1, u32::from(MAX_LEGS))),
        Param::WatchdogTicks => Some((1, u32::MAX)),
        Param::ForceLsb => Some((1, 8)),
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
    if matches!(m.function, Function::Sync | Function::Clock) {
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
        write!(
            f,
            "VERSION \"hexapod-hil protocol {}\"\n\n\nNS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\tSIG_VALTYPE_\n\nBS_:\n\nBU_: PLANT",
            config::PROTOCOL_VERSION
        )?;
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
                write_signal(f, &self.scaled(m, s), "", m.rx)?;
            }
            f.write_char('\n')
        })?;
        f.write_str("\n")?;
        writeln!(
            f,
            "CM_ \"Hexapod HIL bus, generated by the protocol crate; id = base(function) + node, CANopen-safe (protocol::id). GenMsgCycleTime is in ms, a FLOAT: the 0.5 ms messages carry 0.5 (GenMsgCycleTimeUs 500).\";"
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
        f.write_str("BA_DEF_ \"BusType\" STRING ;\n")?;
        f.write_str("BA_DEF_ \"DBName\" STRING ;\n")?;
        f.write_str("BA_DEF_ BO_ \"GenMsgCycleTime\" FLOAT 0 65535;\n")?;
        f.write_str("BA_DEF_ BO_ \"GenMsgCycleTimeUs\" INT 0 65535000;\n")?;
        f.write_str("BA_DEF_ BO_ \"GenMsgSendType\" ENUM ")?;
        for (i, t) in SEND_TYPES.iter().enumerate() {
            if i > 0 {
                f.write_char(',')?;
            }
            write!(f, "\"{t}\"")?;
        }
        f.write_str(";\n")?;
        f.write_str("BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\";\n")?;
        f.write_str("BA_DEF_DEF_ \"BusType\" \"CAN\";\n")?;
        f.write_str("BA_DEF_DEF_ \"DBName\" \"\";\n")?;
        f.write_str("BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n")?;
        f.write_str("BA_DEF_DEF_ \"GenMsgCycleTimeUs\" 0;\n")?;
        f.write_str("BA_DEF_DEF_ \"GenMsgSendType\" \"Spontaneous\";\n")?;
        f.write_str("BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n")?;
        f.write_str("BA_ \"BusType\" \"CAN\";\n")?;
        f.write_str("BA_ \"DBName\" \"hexapod\";\n")?;
        messages(self.legs, |m| write_attributes(f, m))?;
        messages(self.legs, |m| {
            let id = m.id();
            for s in m.signals() {
                if let Some(na) = s.raw_na() {
                    write_values(f, id, s.name, &mut core::iter::once((na, "NOT_AVAILABLE")))?;
                }
                match (m.function, s.name) {
                    (Function::Heartbeat, _) => write_values(
                        f,
                        id,
                        s.name,
                        &mut NmtState::ALL.iter().map(|x| (*x as i64, x.name())),
                    )?,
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
                    "TIME_ORIGIN",
                    &mut self
                        .names
                        .time_origin
                        .iter()
                        .enumerate()
                        .map(|(i, n)| (i as i64, *n)),
                )?;
                write_values(
                    f,
                    id,
                    "LAW",
                    &mut self
                        .names
                        .law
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
