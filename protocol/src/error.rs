//! The small error enum of the wire layer.

use core::fmt;

use crate::param::Param;

/// A named field of a message, for errors that say which value is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// Sync: the CiA 301 SYNC counter (tick mod 240, plus 1).
    SyncCounter,
    /// Clock: the plant's full tick.
    Tick,
    /// Sensor: hip angle theta_1.
    Theta1,
    /// Sensor: knee angle theta_2.
    Theta2,
    /// Sensor: foot force, x component.
    Fx,
    /// Sensor: foot force, y component.
    Fy,
    /// Sensor: 4-bit sequence (tick mod 16).
    Seq4,
    /// Command: hip torque tau_1.
    Tau1,
    /// Command: knee torque tau_2.
    Tau2,
    /// Command: 8-bit sequence (tick mod 256).
    Seq8,
    /// Node state code.
    State,
    /// Fault code.
    Fault,
    /// Saturation flag of a joint.
    Saturated,
    /// Status: a counter or the fault tick.
    Counter,
    /// ConfigCommit / ConfigAck: protocol version.
    Version,
    /// Config: parameter index.
    ParamIndex,
    /// Config: the value of one parameter.
    Param(Param),
    /// Config commit: number of parameters.
    ParamCount,
    /// Config ack: result code.
    AckResult,
}

/// What is wrong with a frame or a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Error {
    /// The identifier does not carry a known function code.
    UnknownId(u16),
    /// The node number is not allowed for this message (plant-only, leg-only, > MAX_LEGS).
    BadNode(u8),
    /// The data length differs from the message's fixed length.
    BadLength {
        /// Length the message requires.
        expected: u8,
        /// Length received.
        actual: u8,
    },
    /// A value lies outside its field's range (emit refused it).
    OutOfRange(Field),
    /// A value that is not one of the few its field allows (FORCE_LSB: 1, 2,
    /// 4, 8; the message lists them, so the error stays small).
    NotAllowed {
        /// The field.
        field: Field,
        /// The value given.
        value: u32,
    },
    /// A code is not in its field's table (state, fault, parameter index, ...).
    BadCode(Field),
    /// An identifier beyond 11 bits (29 for an extended frame), more than 8
    /// data bytes, or a remote frame: not a data frame this bus carries.
    NotDataFrame,
    /// A ConfigCommit or ConfigAck of another protocol version (its first
    /// byte); its other bytes are not read, their layout may differ.
    Version {
        /// The version the frame carries.
        got: u8,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::UnknownId(id) => write!(f, "unknown identifier 0x{id:03X}"),
            Error::BadNode(n) => write!(f, "node {n} not allowed for this message"),
            Error::BadLength { expected, actual } => {
                write!(f, "data length {actual}, expected {expected}")
            }
            Error::OutOfRange(field) => write!(f, "{field:?} out of range"),
            Error::NotAllowed { field, value } => {
                let allowed: &[u32] = match field {
                    Field::Param(crate::param::Param::ForceLsb) => {
                        &crate::param::ForceLsb::ALLOWED_N
                    }
                    _ => &[],
                };
                write!(f, "{field:?} = {value} is not allowed: one of ")?;
                for (i, a) in allowed.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                Ok(())
            }
            Error::BadCode(field) => write!(f, "{field:?}: code not in table"),
            Error::NotDataFrame => f.write_str("not a CAN data frame of at most 8 bytes"),
            Error::Version { got } => {
                write!(f, "protocol version {got}, not the one this end speaks")
            }
        }
    }
}
