//! The configuration exchange: Config, ConfigCommit (plant -> leg n), ConfigAck (leg n -> plant).
//!
//! Config (id 0x200 + n, 5 bytes, one per parameter, before the run):
//!
//! | bits | signal | raw | range |
//! |---|---|---|---|
//! | 0-7 | INDEX (multiplexor) | u8 | 0..PARAM_COUNT, table in [`crate::params`] |
//! | 8-39 | value (multiplexed by INDEX) | u32 or f32 raw bits | per parameter |
//!
//! ConfigCommit (id 0x280 + n, 5 bytes): HASH u32 (bits 0-31, [`crate::params::LegParams::hash`]),
//! COUNT u8 (bits 32-39, = PARAM_COUNT).
//!
//! ConfigAck (id 0x300 + n, 5 bytes): HASH u32 (bits 0-31, the hash the leg computed over
//! what it received, missing slots as 0), RESULT u8 (bits 32-39, [`AckResult`]).

use crate::error::{Error, Field};
use crate::params::Param;
use crate::signal::{Kind, Scale, Signal};
use crate::wire::Packet;

/// Data length of all three messages.
pub const LEN: u8 = 5;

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
/// Commit / Ack: the configuration hash.
pub const HASH: Signal = u(
    "HASH",
    Field::Counter,
    0,
    32,
    "CRC-32C of the parameter set",
);
/// Commit: number of parameters sent.
pub const COUNT: Signal = u(
    "COUNT",
    Field::ParamCount,
    32,
    8,
    "number of parameters sent",
);
/// Ack: result code.
pub const RESULT: Signal = u("RESULT", Field::AckResult, 32, 8, "result (VAL_ table)");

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
    /// Parses the data bytes.
    pub fn parse(data: &[u8]) -> Result<CommitRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(CommitRepr {
            hash: p.get(&HASH) as u32,
            count: p.get(&COUNT) as u8,
        })
    }

    /// Writes the data bytes.
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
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
}

impl AckResult {
    /// Every result, by code.
    pub const ALL: [AckResult; 4] = [
        AckResult::Accepted,
        AckResult::HashMismatch,
        AckResult::Incomplete,
        AckResult::InvalidValue,
    ];

    /// DBC value-table name.
    pub const fn name(self) -> &'static str {
        match self {
            AckResult::Accepted => "ACCEPTED",
            AckResult::HashMismatch => "HASH_MISMATCH",
            AckResult::Incomplete => "INCOMPLETE",
            AckResult::InvalidValue => "INVALID_VALUE",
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
    /// Parses the data bytes.
    pub fn parse(data: &[u8]) -> Result<AckRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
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
        let mut p = Packet::new_checked(buf, LEN)?;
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
        check_layout(&[HASH, COUNT], LEN);
        check_layout(&[HASH, RESULT], LEN);
        let c = ConfigRepr::from_f32(Param::DutyFactor, 0.5);
        let mut b = [0u8; 5];
        c.emit(&mut b).unwrap();
        let mut want = [4u8, 0, 0, 0, 0];
        want[1..].copy_from_slice(&0.5f32.to_bits().to_le_bytes());
        assert_eq!(b, want);
        assert_eq!(ConfigRepr::parse(&b), Ok(c));
        b[0] = 23;
        assert_eq!(
            ConfigRepr::parse(&b),
            Err(Error::BadCode(Field::ParamIndex))
        );
        let a = AckRepr {
            hash: 0x0102_0304,
            result: AckResult::InvalidValue,
        };
        a.emit(&mut b).unwrap();
        assert_eq!(b, [4, 3, 2, 1, 3]);
        assert_eq!(AckRepr::parse(&b), Ok(a));
        b[4] = 4;
        assert_eq!(AckRepr::parse(&b), Err(Error::BadCode(Field::AckResult)));
    }
}
