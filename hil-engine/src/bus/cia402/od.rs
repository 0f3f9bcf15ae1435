//! The object dictionary of one simulated joint drive, listed once
//! ([`OBJECTS`]): the SDO server reads and writes by it, the PDO mapping is
//! checked against it, and the EDS is written from it (`hil eds`).

use protocol::canopen::Abort;

/// A value's CiA 301 data type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// INTEGER8.
    I8,
    /// INTEGER16.
    I16,
    /// INTEGER32.
    I32,
    /// UNSIGNED8.
    U8,
    /// UNSIGNED16.
    U16,
    /// UNSIGNED32.
    U32,
    /// VISIBLE_STRING (constant here).
    Str,
}

impl Type {
    /// Its size on the bus [bytes] (a string's is its text's).
    pub const fn bytes(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 => 4,
            Self::Str => 0,
        }
    }

    /// Its data type index (CiA 301 Table 44), as an EDS writes it.
    pub const fn code(self) -> u16 {
        match self {
            Self::I8 => 0x0002,
            Self::I16 => 0x0003,
            Self::I32 => 0x0004,
            Self::U8 => 0x0005,
            Self::U16 => 0x0006,
            Self::U32 => 0x0007,
            Self::Str => 0x0009,
        }
    }

    /// The range of its integers.
    pub const fn limits(self) -> (i64, i64) {
        match self {
            Self::I8 => (i8::MIN as i64, i8::MAX as i64),
            Self::I16 => (i16::MIN as i64, i16::MAX as i64),
            Self::I32 => (i32::MIN as i64, i32::MAX as i64),
            Self::U8 => (0, u8::MAX as i64),
            Self::U16 => (0, u16::MAX as i64),
            Self::U32 | Self::Str => (0, u32::MAX as i64),
        }
    }

    /// `v`'s bytes on the bus, little-endian.
    pub fn encode(self, v: i64, out: &mut [u8; 4]) -> usize {
        *out = (v as u32).to_le_bytes();
        self.bytes()
    }

    /// The value of `bytes` (exactly [`Type::bytes`] of them).
    pub fn decode(self, b: &[u8]) -> Option<i64> {
        if b.len() != self.bytes() {
            return None;
        }
        Some(match self {
            Self::I8 => i64::from(b[0] as i8),
            Self::U8 => i64::from(b[0]),
            Self::I16 => i64::from(i16::from_le_bytes([b[0], b[1]])),
            Self::U16 => i64::from(u16::from_le_bytes([b[0], b[1]])),
            Self::I32 => i64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Self::U32 => i64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            Self::Str => return None,
        })
    }
}

/// Who may read and write an entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Constant.
    Const,
    /// Read only (the drive changes it).
    Ro,
    /// Read and write.
    Rw,
}

impl Access {
    /// As an EDS writes it.
    pub const fn eds(self) -> &'static str {
        match self {
            Self::Const => "const",
            Self::Ro => "ro",
            Self::Rw => "rw",
        }
    }
}

/// An entry's default value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Init {
    /// This value.
    Value(i64),
    /// This base plus the node-ID (a COB-ID; an EDS writes `$NODEID+base`).
    NodeId(i64),
    /// This text (a VISIBLE_STRING).
    Text(&'static str),
}

/// One entry of the dictionary: an object's value or one sub-index of a
/// record or array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// Index.
    pub index: u16,
    /// Sub-index (0 of a variable; of a record or array, 0 is its count).
    pub sub: u8,
    /// Name, as the EDS names it (CiA 301 and 402's names).
    pub name: &'static str,
    /// Data type.
    pub ty: Type,
    /// Access.
    pub access: Access,
    /// It may be mapped to a PDO.
    pub pdo: bool,
    /// Default value.
    pub default: Init,
    /// Smallest value a write may give.
    pub min: i64,
    /// Largest value a write may give.
    pub max: i64,
    /// Unit of the value.
    pub unit: &'static str,
}

/// The records and arrays: index, name, and whether an array (else a record).
pub const COMPOUNDS: &[(u16, &str, bool)] = &[
    (0x1016, "Consumer heartbeat time", true),
    (0x1018, "Identity object", false),
    (0x1400, "RPDO1 communication parameter", false),
    (0x1401, "RPDO2 communication parameter", false),
    (0x1600, "RPDO1 mapping parameter", false),
    (0x1601, "RPDO2 mapping parameter", false),
    (0x1800, "TPDO1 communication parameter", false),
    (0x1801, "TPDO2 communication parameter", false),
    (0x1A00, "TPDO1 mapping parameter", false),
    (0x1A01, "TPDO2 mapping parameter", false),
    (0x608F, "Position encoder resolution", false),
    (0x60F9, "Velocity control parameter set", false),
    (0x60FB, "Position control parameter set", false),
];

/// Counts of a position: encoder increments per motor revolution (608Fh/1).
pub const COUNTS_PER_TURN: i64 = 1 << 16;

const U32_MAX: i64 = u32::MAX as i64;

/// One entry (the table's shorthand: a row of the table is a call).
#[allow(clippy::too_many_arguments)]
const fn e(
    index: u16,
    sub: u8,
    name: &'static str,
    ty: Type,
    access: Access,
    pdo: bool,
    default: Init,
    unit: &'static str,
) -> Entry {
    let (min, max) = ty.limits();
    Entry {
        index,
        sub,
        name,
        ty,
        access,
        pdo,
        default,
        min,
        max,
        unit,
    }
}

/// [`e`] with its own range.
const fn r(entry: Entry, min: i64, max: i64) -> Entry {
    Entry { min, max, ..entry }
}

use Access::{Const, Ro, Rw};
use Init::{NodeId, Text, Value};
use Type::{Str, I16, I32, I8, U16, U32, U8};

/// A PDO mapping entry: index, sub-index and length in bits.
pub const fn mapping(index: u16, sub: u8, bits: u8) -> i64 {
    ((index as i64) << 16) | ((sub as i64) << 8) | bits as i64
}

/// The dictionary of one joint drive, by index and sub-index.
#[rustfmt::skip]
pub const OBJECTS: &[Entry] = &[
    // CiA 301 communication profile.
    e(0x1000, 0, "Device type", U32, Const, false, Value(0x0002_0192), ""),
    e(0x1001, 0, "Error register", U8, Ro, true, Value(0), ""),
    e(0x1005, 0, "COB-ID SYNC", U32, Rw, false, Value(0x80), ""),
    e(0x1008, 0, "Manufacturer device name", Str, Const, false, Text("hil simulated joint drive"), ""),
    e(0x1016, 0, "Highest sub-index supported", U8, Const, false, Value(1), ""),
    e(0x1016, 1, "Consumer heartbeat time 1", U32, Rw, false, Value(0), "node-ID << 16 | ms"),
    e(0x1017, 0, "Producer heartbeat time", U16, Rw, false, Value(0), "ms"),
    e(0x1018, 0, "Highest sub-index supported", U8, Const, false, Value(4), ""),
    e(0x1018, 1, "Vendor-ID", U32, Const, false, Value(0), ""),
    e(0x1018, 2, "Product code", U32, Const, false, Value(402), ""),
    e(0x1018, 3, "Revision number", U32, Const, false, Value(1), ""),
    e(0x1018, 4, "Serial number", U32, Const, false, NodeId(0), ""),
    e(0x1400, 0, "Highest sub-index supported", U8, Const, false, Value(2), ""),
    e(0x1400, 1, "COB-ID used by RPDO", U32, Rw, false, NodeId(0x200), ""),
    e(0x1400, 2, "Transmission type", U8, Rw, false, Value(1), ""),
    e(0x1401, 0, "Highest sub-index supported", U8, Const, false, Value(2), ""),
    e(0x1401, 1, "COB-ID used by RPDO", U32, Rw, false, NodeId(0x8000_0300), ""),
    e(0x1401, 2, "Transmission type", U8, Rw, false, Value(1), ""),
    r(e(0x1600, 0, "Number of mapped objects", U8, Rw, false, Value(2), ""), 0, 8),
    e(0x1600, 1, "Mapping entry 1", U32, Rw, false, Value(mapping(0x6040, 0, 16)), ""),
    e(0x1600, 2, "Mapping entry 2", U32, Rw, false, Value(mapping(0x6071, 0, 16)), ""),
    e(0x1600, 3, "Mapping entry 3", U32, Rw, false, Value(0), ""),
    e(0x1600, 4, "Mapping entry 4", U32, Rw, false, Value(0), ""),
    r(e(0x1601, 0, "Number of mapped objects", U8, Rw, false, Value(2), ""), 0, 8),
    e(0x1601, 1, "Mapping entry 1", U32, Rw, false, Value(mapping(0x6040, 0, 16)), ""),
    e(0x1601, 2, "Mapping entry 2", U32, Rw, false, Value(mapping(0x607A, 0, 32)), ""),
    e(0x1601, 3, "Mapping entry 3", U32, Rw, false, Value(0), ""),
    e(0x1601, 4, "Mapping entry 4", U32, Rw, false, Value(0), ""),
    e(0x1800, 0, "Highest sub-index supported", U8, Const, false, Value(2), ""),
    e(0x1800, 1, "COB-ID used by TPDO", U32, Rw, false, NodeId(0x180), ""),
    e(0x1800, 2, "Transmission type", U8, Rw, false, Value(1), ""),
    e(0x1801, 0, "Highest sub-index supported", U8, Const, false, Value(2), ""),
    e(0x1801, 1, "COB-ID used by TPDO", U32, Rw, false, NodeId(0x8000_0280), ""),
    e(0x1801, 2, "Transmission type", U8, Rw, false, Value(1), ""),
    r(e(0x1A00, 0, "Number of mapped objects", U8, Rw, false, Value(2), ""), 0, 8),
    e(0x1A00, 1, "Mapping entry 1", U32, Rw, false, Value(mapping(0x6041, 0, 16)), ""),
    e(0x1A00, 2, "Mapping entry 2", U32, Rw, false, Value(mapping(0x6064, 0, 32)), ""),
    e(0x1A00, 3, "Mapping entry 3", U32, Rw, false, Value(0), ""),
    e(0x1A00, 4, "Mapping entry 4", U32, Rw, false, Value(0), ""),
    r(e(0x1A01, 0, "Number of mapped objects", U8, Rw, false, Value(2), ""), 0, 8),
    e(0x1A01, 1, "Mapping entry 1", U32, Rw, false, Value(mapping(0x606C, 0, 32)), ""),
    e(0x1A01, 2, "Mapping entry 2", U32, Rw, false, Value(mapping(0x6077, 0, 16)), ""),
    e(0x1A01, 3, "Mapping entry 3", U32, Rw, false, Value(0), ""),
    e(0x1A01, 4, "Mapping entry 4", U32, Rw, false, Value(0), ""),
    // Manufacturer-specific.
    e(0x2001, 0, "Torque limit time out", U16, Rw, false, Value(0), "ms (0: never)"),
    r(e(0x2002, 0, "Velocity feed forward", U16, Rw, false, Value(1000), "0.1 % of the target's rate"), 0, 1000),
    // CiA 402 drive profile.
    e(0x6040, 0, "Controlword", U16, Rw, true, Value(0), ""),
    e(0x6041, 0, "Statusword", U16, Ro, true, Value(0), ""),
    r(e(0x605A, 0, "Quick stop option code", I16, Rw, false, Value(2), ""), 0, 2),
    e(0x6060, 0, "Modes of operation", I8, Rw, true, Value(0), ""),
    e(0x6061, 0, "Modes of operation display", I8, Ro, true, Value(0), ""),
    e(0x6064, 0, "Position actual value", I32, Ro, true, Value(0), "counts"),
    e(0x6065, 0, "Following error window", U32, Rw, false, Value(1024), "counts"),
    e(0x6066, 0, "Following error time out", U16, Rw, false, Value(100), "ms"),
    e(0x606C, 0, "Velocity actual value", I32, Ro, true, Value(0), "counts/s"),
    e(0x6071, 0, "Target torque", I16, Rw, true, Value(0), "0.1 % of 6076h"),
    r(e(0x6072, 0, "Max torque", U16, Rw, false, Value(4000), "0.1 % of 6076h"), 0, 32767),
    r(e(0x6076, 0, "Motor rated torque", U32, Rw, false, Value(100_000), "mN m"), 1, U32_MAX),
    e(0x6077, 0, "Torque actual value", I16, Ro, true, Value(0), "0.1 % of 6076h"),
    e(0x607A, 0, "Target position", I32, Rw, true, Value(0), "counts"),
    e(0x608F, 0, "Highest sub-index supported", U8, Const, false, Value(2), ""),
    r(e(0x608F, 1, "Encoder increments", U32, Rw, false, Value(COUNTS_PER_TURN), "counts"), 1, U32_MAX),
    e(0x608F, 2, "Motor revolutions", U32, Const, false, Value(1), ""),
    e(0x60B1, 0, "Velocity offset", I32, Rw, true, Value(0), "counts/s"),
    e(0x60B2, 0, "Torque offset", I16, Rw, true, Value(0), "0.1 % of 6076h"),
    e(0x60F9, 0, "Highest sub-index supported", U8, Const, false, Value(2), ""),
    e(0x60F9, 1, "Velocity loop proportional gain", U32, Rw, false, Value(60_000), "mN m s/rad"),
    e(0x60F9, 2, "Velocity loop integral gain", U32, Rw, false, Value(0), "mN m/rad"),
    e(0x60FB, 0, "Highest sub-index supported", U8, Const, false, Value(1), ""),
    e(0x60FB, 1, "Position loop gain", U32, Rw, false, Value(40_000), "0.001 1/s"),
    e(0x60FF, 0, "Target velocity", I32, Rw, true, Value(0), "counts/s"),
    e(0x6502, 0, "Supported drive modes", U32, Const, false, Value(0x380), ""),
];

/// The position of `index`/`sub` in [`OBJECTS`], or the abort a request
/// for it gets: no such object, or no such sub-index of one.
pub const fn find(index: u16, sub: u8) -> Result<usize, Abort> {
    let mut any = false;
    let mut i = 0;
    while i < OBJECTS.len() {
        if OBJECTS[i].index == index {
            if OBJECTS[i].sub == sub {
                return Ok(i);
            }
            any = true;
        }
        i += 1;
    }
    Err(if any {
        Abort::NoSubIndex
    } else {
        Abort::NoObject
    })
}

/// The position of `index`/`sub`, which the table has (checked when the
/// program is compiled where it is a constant).
pub const fn at(index: u16, sub: u8) -> usize {
    match find(index, sub) {
        Ok(i) => i,
        Err(_) => panic!("not in the dictionary"),
    }
}

/// The values of one drive's dictionary, by [`OBJECTS`]' positions.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Values {
    node: u8,
    v: Vec<i64>,
}

impl Values {
    /// Every entry at its default, for node `node`.
    pub fn new(node: u8) -> Self {
        let v = OBJECTS
            .iter()
            .map(|e| match e.default {
                Value(x) => x,
                NodeId(base) => base + i64::from(node),
                Text(_) => 0,
            })
            .collect();
        Self { node, v }
    }

    /// The node-ID.
    pub fn node(&self) -> u8 {
        self.node
    }

    /// The value of `index`/`sub` (0 for one not in the dictionary: the
    /// drive asks only for its own).
    pub fn get(&self, index: u16, sub: u8) -> i64 {
        find(index, sub).map_or(0, |i| self.v[i])
    }

    /// Sets `index`/`sub` as the drive does (no access check).
    pub fn set(&mut self, index: u16, sub: u8, value: i64) {
        if let Ok(i) = find(index, sub) {
            self.v[i] = value;
        }
    }

    /// The value at position `i` of [`OBJECTS`].
    pub fn at(&self, i: usize) -> i64 {
        self.v[i]
    }

    /// Sets the value at position `i`.
    pub fn set_at(&mut self, i: usize, value: i64) {
        self.v[i] = value;
    }

    /// The application's values back to their defaults (NMT reset node),
    /// or only the communication objects' (1000h-1FFFh: reset communication).
    pub fn reset(&mut self, communication_only: bool) {
        let fresh = Self::new(self.node);
        for (i, e) in OBJECTS.iter().enumerate() {
            if !communication_only || e.index < 0x2000 {
                self.v[i] = fresh.v[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_sorted_unique_and_its_defaults_in_range() {
        for w in OBJECTS.windows(2) {
            assert!(
                (w[0].index, w[0].sub) < (w[1].index, w[1].sub),
                "{:?}",
                w[1]
            );
        }
        let v = Values::new(127);
        for (i, e) in OBJECTS.iter().enumerate() {
            if e.ty != Type::Str {
                assert!(e.min <= v.at(i) && v.at(i) <= e.max, "{e:?}");
                let (lo, hi) = e.ty.limits();
                assert!(lo <= e.min && e.max <= hi, "{e:?}");
            }
            // Every record and array is declared with its count at sub 0.
            if e.sub > 0 {
                assert!(COMPOUNDS.iter().any(|c| c.0 == e.index), "{e:?}");
                assert_eq!(OBJECTS[find(e.index, 0).unwrap()].ty, Type::U8);
            }
        }
        assert_eq!(v.get(0x1800, 1), 0x180 + 127);
    }

    #[test]
    fn lookups_say_which_part_is_missing() {
        assert_eq!(find(0x6041, 0).map(|i| OBJECTS[i].name), Ok("Statusword"));
        assert_eq!(find(0x6041, 1), Err(Abort::NoSubIndex));
        assert_eq!(find(0x2000, 0), Err(Abort::NoObject));
    }

    #[test]
    fn values_round_trip_their_types() {
        let mut b = [0u8; 4];
        for (ty, v) in [
            (Type::I8, -5),
            (Type::I16, -30_000),
            (Type::I32, -7),
            (Type::U32, 4_000_000_000),
        ] {
            let n = ty.encode(v, &mut b);
            assert_eq!(ty.decode(&b[..n]), Some(v));
        }
        assert_eq!(Type::U16.decode(&[1]), None);
    }
}
