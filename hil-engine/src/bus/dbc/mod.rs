//! A user's DBC file read (issue 33, "frames from your DBC"): its messages
//! (`BO_`, standard and extended identifiers), their signals (`SG_`: start
//! bit, length, Intel or Motorola order, sign, factor and offset, range,
//! unit) and their cycle times (`BA_ "GenMsgCycleTime"`). Comments, value
//! tables, nodes and every other attribute are skipped; a multiplexed or
//! floating-point signal is refused. [`map`] names which signals carry the
//! plant's values; `crate::dbc` is the other direction (it writes this
//! project's own DBC).

pub mod map;
pub mod profile;
pub mod signal;

pub use map::{Map, MapError, Role};
pub use profile::DbcBus;
pub use signal::{ByteOrder, Signal};

use std::fmt;

/// The largest 29-bit identifier.
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;

/// A message of the DBC.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Its name.
    pub name: String,
    /// Its identifier (11 or 29 bits, without the DBC's extended flag).
    pub id: u32,
    /// A 29-bit identifier (the DBC's bit 31 set).
    pub extended: bool,
    /// Its data length [bytes], 0..=8.
    pub len: u8,
    /// The node that sends it, as written (`Vector__XXX`: none).
    pub sender: String,
    /// Its signals, in the file's order.
    pub signals: Vec<Signal>,
    /// Its cycle time (`GenMsgCycleTime`) [ms]; None: not given.
    pub cycle_ms: Option<u32>,
    /// The DBC line it was declared on (1-based).
    pub line: usize,
}

impl Message {
    /// Its identifier word on the bus (`protocol::CanFrame::id_word`: the
    /// DBC's form, bit 31 for an extended identifier).
    pub fn id_word(&self) -> u32 {
        if self.extended {
            self.id | protocol::frame::EXTENDED_FLAG
        } else {
            self.id
        }
    }

    /// A frame of this message carrying `data`.
    pub fn frame(&self, data: &[u8]) -> Result<protocol::CanFrame, protocol::Error> {
        protocol::CanFrame::with_word(self.id_word(), data)
    }

    /// Whether `frame` has this message's identifier.
    pub fn is(&self, frame: &protocol::CanFrame) -> bool {
        frame.id_word() == self.id_word()
    }

    /// Its signal named `name`.
    pub fn signal(&self, name: &str) -> Option<&Signal> {
        self.signals.iter().find(|s| s.name == name)
    }
}

/// The messages of one DBC file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Database {
    /// Its messages, in the file's order.
    pub messages: Vec<Message>,
}

/// Why a DBC was refused: the line and what is wrong there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DbcError {
    /// The line (1-based).
    pub line: usize,
    /// What is wrong, in words.
    pub what: String,
}

impl fmt::Display for DbcError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.what)
    }
}

impl std::error::Error for DbcError {}

fn err<T>(line: usize, what: impl Into<String>) -> Result<T, DbcError> {
    Err(DbcError {
        line,
        what: what.into(),
    })
}

impl Database {
    /// The message named `name`.
    pub fn message(&self, name: &str) -> Option<&Message> {
        self.messages.iter().find(|m| m.name == name)
    }

    /// Reads a DBC's text.
    pub fn parse(text: &str) -> Result<Self, DbcError> {
        let mut db = Database::default();
        let mut cycles: Vec<(usize, u32, u32)> = Vec::new();
        for (line, stmt) in statements(text) {
            let s = stmt.trim_start();
            let keyword = s
                .split(|c: char| c.is_whitespace() || c == ':')
                .next()
                .unwrap_or("");
            match keyword {
                "BO_" => db.messages.push(message(line, s)?),
                "SG_" => {
                    let Some(m) = db.messages.last_mut() else {
                        return err(line, "SG_ before any BO_");
                    };
                    let sig = signal(line, s)?;
                    if sig.bits(usize::from(m.len)).is_none() {
                        return err(
                            line,
                            format!(
                                "signal {} ({}|{}) does not fit in message {}'s {} bytes",
                                sig.name, sig.start, sig.len, m.name, m.len
                            ),
                        );
                    }
                    if m.signal(&sig.name).is_some() {
                        return err(
                            line,
                            format!("signal {} twice in message {}", sig.name, m.name),
                        );
                    }
                    let bits = sig.bits(usize::from(m.len)).unwrap_or_default();
                    if let Some(o) = m.signals.iter().find(|o| {
                        o.bits(usize::from(m.len))
                            .unwrap_or_default()
                            .iter()
                            .any(|b| bits.contains(b))
                    }) {
                        return err(
                            line,
                            format!(
                                "signal {} overlaps signal {} in message {}",
                                sig.name, o.name, m.name
                            ),
                        );
                    }
                    m.signals.push(sig);
                }
                "SIG_VALTYPE_" => {
                    return err(line, "a floating-point signal (SIG_VALTYPE_): only integer signals are supported");
                }
                "SG_MUL_VAL_" => {
                    return err(line, "extended multiplexing (SG_MUL_VAL_) is not supported")
                }
                "BA_" => {
                    if let Some((id, ms)) = cycle_time(line, s)? {
                        cycles.push((line, id, ms));
                    }
                }
                _ => {}
            }
        }
        for (line, id, ms) in cycles {
            let Some(m) = db.messages.iter_mut().find(|m| m.id_word() == id) else {
                return err(
                    line,
                    format!("GenMsgCycleTime of BO_ {id}, which the DBC does not declare"),
                );
            };
            m.cycle_ms = Some(ms);
        }
        Ok(db)
    }

    /// Reads the DBC file at `path`; the error names the file and the line.
    pub fn read(path: &std::path::Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The file's statements with the line each starts on: a line, joined
/// with the next ones while a quoted string is open (a comment may span lines).
fn statements(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (i, l) in text.lines().enumerate() {
        let (start, mut s) = open.take().unwrap_or((i + 1, String::new()));
        if !s.is_empty() {
            s.push('\n');
        }
        s.push_str(l);
        let mut quoted = false;
        let mut esc = false;
        for c in s.chars() {
            match c {
                '\\' if quoted && !esc => esc = true,
                '"' if !esc => quoted = !quoted,
                _ => esc = false,
            }
            if c != '\\' {
                esc = false;
            }
        }
        if quoted {
            open = Some((start, s));
        } else {
            out.push((start, s));
        }
    }
    out.extend(open);
    out
}

/// `BO_ <id> <name>: <len> <sender>`.
fn message(line: usize, s: &str) -> Result<Message, DbcError> {
    let rest = s["BO_".len()..].trim();
    let (head, tail) = rest
        .split_once(':')
        .ok_or(())
        .or_else(|()| err(line, "BO_ without ':' (BO_ <id> <name>: <length> <sender>)"))?;
    let mut head = head.split_whitespace();
    let (Some(id), Some(name), None) = (head.next(), head.next(), head.next()) else {
        return err(line, "BO_ needs an identifier and a name before ':'");
    };
    let raw: u32 = id.parse().or_else(|_| {
        err(
            line,
            format!("BO_ {name}: identifier {id:?} is not a number"),
        )
    })?;
    let mut tail = tail.split_whitespace();
    let len: u8 = match tail.next().map(str::parse::<u8>) {
        Some(Ok(n)) if n <= 8 => n,
        Some(Ok(n)) => {
            return err(
                line,
                format!(
                    "message {name}: {n} bytes, at most 8 (classic CAN; CAN FD is not supported)"
                ),
            )
        }
        _ => return err(line, format!("message {name}: no length after ':'")),
    };
    let extended = raw & 0x8000_0000 != 0;
    let id = raw & 0x7FFF_FFFF;
    if extended && id > MAX_EXTENDED_ID {
        return err(
            line,
            format!("message {name}: identifier {id:#x} beyond 29 bits"),
        );
    }
    if !extended && id > 0x7FF {
        return err(
            line,
            format!("message {name}: identifier {id:#x} beyond 11 bits without the extended flag (bit 31)"),
        );
    }
    Ok(Message {
        name: name.to_string(),
        id,
        extended,
        len,
        sender: tail.next().unwrap_or("Vector__XXX").to_string(),
        signals: Vec::new(),
        cycle_ms: None,
        line,
    })
}

/// `SG_ <name> [M|m<n>] : <start>|<len>@<order><sign> (<factor>,<offset>) [<min>|<max>] "<unit>" <receivers>`.
fn signal(line: usize, s: &str) -> Result<Signal, DbcError> {
    let rest = s["SG_".len()..].trim();
    let Some((head, tail)) = rest.split_once(':') else {
        return err(line, "SG_ without ':'");
    };
    let mut head = head.split_whitespace();
    let Some(name) = head.next() else {
        return err(line, "SG_ without a name");
    };
    if let Some(m) = head.next() {
        return err(
            line,
            format!("signal {name} is multiplexed ({m}): multiplexed signals are not supported"),
        );
    }
    let bad = |what: &str| err(line, format!("signal {name}: {what}"));
    let tail = tail.trim();
    // <start>|<len>@<order><sign>
    let (layout, tail) = tail.split_once(' ').unwrap_or((tail, ""));
    let Some((start, rest)) = layout.split_once('|') else {
        return bad("no <start>|<length>@<order><sign>");
    };
    let Some((len, order)) = rest.split_once('@') else {
        return bad("no @<order><sign> after the length");
    };
    let (Ok(start), Ok(len)) = (start.parse::<u16>(), len.parse::<u16>()) else {
        return bad("start bit and length must be whole numbers");
    };
    if !(1..=64).contains(&len) {
        return bad(&format!("length {len}, not 1..64"));
    }
    let (order, signed) = match order {
        "1+" => (ByteOrder::Intel, false),
        "1-" => (ByteOrder::Intel, true),
        "0+" => (ByteOrder::Motorola, false),
        "0-" => (ByteOrder::Motorola, true),
        o => return bad(&format!("@{o}: the order is 0 or 1 and the sign + or -")),
    };
    // (<factor>,<offset>)
    let tail = tail.trim_start();
    let Some(tail) = tail.strip_prefix('(') else {
        return bad("no (factor,offset)");
    };
    let Some((scale, tail)) = tail.split_once(')') else {
        return bad("(factor,offset) not closed");
    };
    let Some((factor, offset)) = scale.split_once(',') else {
        return bad("(factor,offset) needs both");
    };
    let (Ok(factor), Ok(offset)) = (factor.trim().parse::<f64>(), offset.trim().parse::<f64>())
    else {
        return bad(&format!("({scale}): factor and offset must be numbers"));
    };
    if factor == 0.0 || !factor.is_finite() || !offset.is_finite() {
        return bad(&format!("({scale}): the factor must be finite and not 0"));
    }
    // [<min>|<max>]
    let tail = tail.trim_start();
    let Some(tail) = tail.strip_prefix('[') else {
        return bad("no [min|max]");
    };
    let Some((range, tail)) = tail.split_once(']') else {
        return bad("[min|max] not closed");
    };
    let Some((min, max)) = range.split_once('|') else {
        return bad("[min|max] needs both");
    };
    let (Ok(min), Ok(max)) = (min.trim().parse::<f64>(), max.trim().parse::<f64>()) else {
        return bad(&format!("[{range}]: min and max must be numbers"));
    };
    // "<unit>"
    let tail = tail.trim_start();
    let unit = match tail.strip_prefix('"').and_then(|t| t.split_once('"')) {
        Some((u, _)) => u.to_string(),
        None => return bad("no \"unit\""),
    };
    Ok(Signal {
        name: name.to_string(),
        start,
        len,
        order,
        signed,
        factor,
        offset,
        min,
        max,
        unit,
        line,
    })
}

/// `BA_ "GenMsgCycleTime" BO_ <id> <ms>;`: the DBC identifier and the time;
/// None for any other attribute.
fn cycle_time(line: usize, s: &str) -> Result<Option<(u32, u32)>, DbcError> {
    let mut t = s.trim_end().trim_end_matches(';').split_whitespace();
    if t.nth(1) != Some("\"GenMsgCycleTime\"") {
        return Ok(None);
    }
    match (
        t.next(),
        t.next().map(str::parse::<u32>),
        t.next().map(str::parse::<f64>),
    ) {
        (Some("BO_"), Some(Ok(id)), Some(Ok(ms))) if ms >= 0.0 && ms.fract() == 0.0 => {
            Ok(Some((id, ms as u32)))
        }
        _ => err(
            line,
            "GenMsgCycleTime: expected BA_ \"GenMsgCycleTime\" BO_ <id> <whole ms>;",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DBC: &str = r#"VERSION ""

NS_ :
	CM_
	BA_DEF_

BS_:

BU_: PLANT CTRL

BO_ 256 STATE: 8 PLANT
 SG_ ANGLE : 7|16@0- (0.0001,0) [-3.2768|3.2767] "rad" CTRL
 SG_ COUNT : 16|8@1+ (1,0) [0|0] "" CTRL

BO_ 2566848512 EXT: 4 CTRL
 SG_ TAU : 0|16@1- (0.02,-1.5) [0|0] "N m" PLANT

CM_ SG_ 256 ANGLE "a comment
over two lines";
VAL_ 256 COUNT 0 "zero" 1 "one" ;
BA_DEF_ BO_  "GenMsgCycleTime" INT 0 65535;
BA_ "GenMsgCycleTime" BO_ 256 5;
BA_ "GenMsgCycleTime" BO_ 2566848512 10;
BA_ "Other" BO_ 256 3;
"#;

    #[test]
    fn reads_messages_signals_and_cycle_times() {
        let db = Database::parse(DBC).unwrap();
        assert_eq!(db.messages.len(), 2);
        let m = db.message("STATE").unwrap();
        assert_eq!(
            (m.id, m.extended, m.len, m.cycle_ms, m.line),
            (256, false, 8, Some(5), 11)
        );
        let a = m.signal("ANGLE").unwrap();
        assert_eq!(
            (a.start, a.len, a.order, a.signed),
            (7, 16, ByteOrder::Motorola, true)
        );
        assert_eq!(
            (a.factor, a.min, a.max, a.unit.as_str()),
            (0.0001, -3.2768, 3.2767, "rad")
        );
        let e = db.message("EXT").unwrap();
        assert_eq!(
            (e.id, e.extended, e.cycle_ms),
            (0x18FF_0000, true, Some(10))
        );
        assert_eq!(e.signals[0].offset, -1.5);
    }

    #[test]
    fn any_cut_or_mangled_file_is_read_or_refused_without_a_panic() {
        for cut in (0..DBC.len()).filter(|&i| DBC.is_char_boundary(i)) {
            let _ = Database::parse(&DBC[..cut]);
            let mangled: String = DBC[..cut]
                .chars()
                .chain(DBC[cut..].chars().skip(3))
                .collect();
            let _ = Database::parse(&mangled);
        }
    }

    #[test]
    fn refusals_name_the_line() {
        let mux = DBC.replace("SG_ COUNT :", "SG_ COUNT m1 :");
        let e = Database::parse(&mux).unwrap_err();
        assert_eq!(e.line, 13);
        assert!(e.what.contains("COUNT is multiplexed"), "{e}");
        let wide = DBC.replace("16|8@1+", "60|8@1+");
        assert!(Database::parse(&wide)
            .unwrap_err()
            .what
            .contains("does not fit"));
        let bad = DBC.replace("@0-", "@2-");
        assert_eq!(Database::parse(&bad).unwrap_err().line, 12);
        let fd = DBC.replace("STATE: 8", "STATE: 64");
        assert!(Database::parse(&fd).unwrap_err().what.contains("at most 8"));
        let big = DBC.replace("BO_ 256 STATE", "BO_ 4096 STATE");
        assert!(Database::parse(&big)
            .unwrap_err()
            .what
            .contains("beyond 11 bits"));
        let overlap = DBC.replace("16|8@1+", "8|8@1+");
        assert!(Database::parse(&overlap)
            .unwrap_err()
            .what
            .contains("COUNT overlaps signal ANGLE"));
        let float = format!("{DBC}SIG_VALTYPE_ 256 ANGLE : 1;\n");
        assert!(Database::parse(&float)
            .unwrap_err()
            .what
            .contains("floating-point"));
    }
}
