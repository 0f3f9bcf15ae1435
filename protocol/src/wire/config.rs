//! The configuration exchange: Config, ConfigCommit (plant -> leg n), ConfigAck (leg n -> plant).
//!
//! Config (id 0x780 + n, 5 bytes, one per parameter, before the run):
//!
//! | bits | signal | raw | range |
//! |---|---|---|---|
//! | 0-7 | INDEX (multiplexor) | u8 | 0..PARAM_COUNT, table in [`crate::params`] |
//! | 8-39 | value (multiplexed by INDEX) | u32 or f32 raw bits | per parameter |
//!
//! ConfigCommit (id 0x7A0 + n, 6 bytes): PROTO_VERSION u8 (bits 0-7, [`PROTOCOL_VERSION`]),
//! HASH u32 (bits 8-39, [`crate::params::LegParams::hash`]), COUNT u8 (bits 40-47, = PARAM_COUNT).
//!
//! ConfigAck (id 0x7C0 + n, 6 bytes): PROTO_VERSION u8 (bits 0-7), HASH u32 (bits 8-39, the hash
//! the leg computed over what it received, missing slots as 0), RESULT u8 (bits 40-47,
//! [`AckResult`]).
//!
//! The version byte is the first byte of both frames in this and every later
//! version, so two ends of different versions refuse each other by it before
//! reading anything else: parsing a commit or an ack of another version is
//! [`Error::Version`]; a leg answers such a commit with
//! [`AckResult::VersionMismatch`], and the plant stops with the two versions
//! named.

use crate::error::{Error, Field};
use crate::params::Param;
use crate::signal::{Kind, Scale, Signal};
use crate::wire::Packet;

/// Data length of Config.
pub const LEN: u8 = 5;

/// Data length of ConfigCommit and ConfigAck.
pub const COMMIT_LEN: u8 = 6;

/// The version of this protocol: the wire layout of every frame. It changes
/// whenever a frame's identifier, length or layout does.
/// Version 1: ids `function << 7 | node`, a 2-byte Sync on 0x000.
/// Version 2: the CANopen-safe plan of [`crate::id`], a 1-byte Sync on 0x080.
/// Version 3: Sensor angles i15 (+-1.6383 rad), forces i15 (+-16,383 N).
/// Version 4: Sensor forces in counts of the new Config parameter FORCE_LSB
/// (index 24: 1, 2, 4 or 8 N; 25 parameters).
/// Version 5: the joint law and its gains, Config parameters 25-30 (LAW,
/// KD1, KD2, KI1, KI2, D_CUTOFF; 31 parameters).
pub const PROTOCOL_VERSION: u8 = 5;

const fn u(name: &'static str, field: Field, start: u8, bits: u8, c: &'static str) -> Signal {
    Signal {
        name,
        field,
        start,
        bits,
        kind: Kind::Unsigned,
        scale: Scale::ONE,
        unit: "",
        comment: c,
    }
}

/// Config: parameter index (the multiplexor).
pub const INDEX: Signal = u(
    "INDEX",
    Field::ParamIndex,
    0,
    8,
    "parameter index (multiplexor)",
);
/// Config: the 32-bit value (u32, or f32 raw bits).
pub const VALUE: Signal = u(
    "VALUE",
    Field::ParamIndex,
    8,
    32,
    "parameter value: u32 or f32 raw bits",
);
/// Commit / Ack: the sender's protocol version (the first byte in every version).
pub const VERSION: Signal = u(
    "PROTO_VERSION",
    Field::Version,
    0,
    8,
    "protocol version of the sender",
);
/// Commit / Ack: the configuration hash.
pub const HASH: Signal = u(
    "HASH",
    Field::Counter,
    8,
    32,
    "CRC-32C of the parameter set",
);
/// Commit: number of parameters sent.
pub const COUNT: Signal = u(
    "COUNT",
    Field::ParamCount,
    40,
    8,
    "number of parameters sent",
);
/// Ack: result code.
pub const RESULT: Signal = u("RESULT", Field::AckResult, 40, 8, "result (VAL_ table)");

/// Refuses a commit or ack of another version (by its first byte), then a wrong length.
fn versioned(data: &[u8]) -> Result<Packet<&[u8]>, Error> {
    match data.first() {
        Some(&got) if got != PROTOCOL_VERSION => Err(Error::Version { got }),
        _ => Packet::new_checked(data, COMMIT_LEN),
    }
}

/// One parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ConfigRepr {
    /// Which parameter.
    pub param: Param,
    /// Its 32-bit value (f32 as raw bits).
    pub raw: u32,
}

impl ConfigRepr {
    /// An f32 parameter, sent as raw bits.
    pub fn from_f32(param: Param, value: f32) -> ConfigRepr {
        ConfigRepr {
            param,
            raw: value.to_bits(),
        }
    }

    /// The value as f32 (meaningful when `param.is_float()`).
    pub fn value_f32(&self) -> f32 {
        f32::from_bits(self.raw)
    }

    /// Parses the data bytes.
    pub fn parse(data: &[u8]) -> Result<ConfigRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        let param =
            Param::from_index(p.get(&INDEX) as u8).ok_or(Error::BadCode(Field::ParamIndex))?;
        Ok(ConfigRepr {
            param,
            raw: p.get(&VALUE) as u32,
        })
    }

    /// Writes the data bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        p.set(&INDEX, self.param as i64);
        p.set(&VALUE, i64::from(self.raw));
        Ok(())
    }
}

/// End of the parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CommitRepr {
    /// Hash of the set the plant sent.
    pub hash: u32,
    /// Number of parameters the plant sent.
    pub count: u8,
}

impl CommitRepr {
    /// Parses the data bytes (another protocol version is [`Error::Version`]).
    pub fn parse(data: &[u8]) -> Result<CommitRepr, Error> {
        let p = versioned(data)?;
        Ok(CommitRepr {
            hash: p.get(&HASH) as u32,
            count: p.get(&COUNT) as u8,
        })
    }

    /// Writes the data bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, COMMIT_LEN)?;
        p.set(&VERSION, i64::from(PROTOCOL_VERSION));
        p.set(&HASH, i64::from(self.hash));
        p.set(&COUNT, i64::from(self.count));
        Ok(())
    }
}

/// The leg's verdict on a parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum AckResult {
    /// 0: complete, valid, hash matches: the leg is Ready.
    Accepted = 0,
    /// 1: the hash computed differs from the commit's.
    HashMismatch = 1,
    /// 2: a parameter is missing or the count differs.
    Incomplete = 2,
    /// 3: a value was refused (see [`crate::params::LegParams::from_raw`]).
    InvalidValue = 3,
    /// 4: the commit was of another protocol version (the ack's VERSION is the leg's).
    VersionMismatch = 4,
}

impl AckResult {
    /// Every result, by code.
    pub const ALL: [AckResult; 5] = [
        AckResult::Accepted,
        AckResult::HashMismatch,
        AckResult::Incomplete,
        AckResult::InvalidValue,
        AckResult::VersionMismatch,
    ];

    /// DBC value-table name.
    pub const fn name(self) -> &'static str {
        match self {
            AckResult::Accepted => "ACCEPTED",
            AckResult::HashMismatch => "HASH_MISMATCH",
            AckResult::Incomplete => "INCOMPLETE",
            AckResult::InvalidValue => "INVALID_VALUE",
            AckResult::VersionMismatch => "VERSION_MISMATCH",
        }
    }
}

/// The leg's acknowledgement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AckRepr {
    /// Hash the leg computed over what it received.
    pub hash: u32,
    /// Verdict.
    pub result: AckResult,
}

impl AckRepr {
    /// Parses the data bytes (another protocol version is [`Error::Version`]).
    pub fn parse(data: &[u8]) -> Result<AckRepr, Error> {
        let p = versioned(data)?;
        let code = p.get(&RESULT) as usize;
        Ok(AckRepr {
            hash: p.get(&HASH) as u32,
            result: *AckResult::ALL
                .get(code)
                .ok_or(Error::BadCode(Field::AckResult))?,
        })
    }

    /// Writes the data bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, COMMIT_LEN)?;
        p.set(&VERSION, i64::from(PROTOCOL_VERSION));
        p.set(&HASH, i64::from(self.hash));
        p.set(&RESULT, self.result as i64);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_and_bytes() {
        use crate::wire::tests::check_layout;
        check_layout(&[INDEX, VALUE], LEN);
        check_layout(&[VERSION, HASH, COUNT], COMMIT_LEN);
        check_layout(&[VERSION, HASH, RESULT], COMMIT_LEN);
        let c = ConfigRepr::from_f32(Param::DutyFactor, 0.5);
        let mut b = [0u8; 5];
        c.emit(&mut b).unwrap();
        let mut want = [4u8, 0, 0, 0, 0];
        want[1..].copy_from_slice(&0.5f32.to_bits().to_le_bytes());
        assert_eq!(b, want);
        assert_eq!(ConfigRepr::parse(&b), Ok(c));
        b[0] = crate::params::PARAM_COUNT as u8;
        assert_eq!(
            ConfigRepr::parse(&b),
            Err(Error::BadCode(Field::ParamIndex))
        );
        let a = AckRepr {
            hash: 0x0102_0304,
            result: AckResult::InvalidValue,
        };
        let mut b = [0u8; 6];
        a.emit(&mut b).unwrap();
        assert_eq!(b, [PROTOCOL_VERSION, 4, 3, 2, 1, 3]);
        assert_eq!(AckRepr::parse(&b), Ok(a));
        b[5] = 5;
        assert_eq!(AckRepr::parse(&b), Err(Error::BadCode(Field::AckResult)));
        // Another version is refused by its first byte, whatever its length.
        // Versions 3 and 4 (24 and 25 parameters) among them: their
        // commits of a valid length are refused, not read as part of our 31.
        assert_eq!(PROTOCOL_VERSION, 5);
        let next = PROTOCOL_VERSION + 1;
        for other in [
            [1u8, 4, 3, 2, 1].as_slice(),
            &[3, 0xDD, 0xCC, 0xBB, 0xAA, 24],
            &[4, 0xDD, 0xCC, 0xBB, 0xAA, 25],
            &[next, 0, 0, 0, 0, 0, 0, 0],
        ] {
            assert_eq!(AckRepr::parse(other), Err(Error::Version { got: other[0] }));
            assert_eq!(
                CommitRepr::parse(other),
                Err(Error::Version { got: other[0] })
            );
        }
        let c = CommitRepr {
            hash: 0xAABB_CCDD,
            count: 23,
        };
        c.emit(&mut b).unwrap();
        assert_eq!(b, [PROTOCOL_VERSION, 0xDD, 0xCC, 0xBB, 0xAA, 23]);
        assert_eq!(CommitRepr::parse(&b), Ok(c));
    }
}
