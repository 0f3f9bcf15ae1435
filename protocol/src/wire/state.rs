//! Node state, fault codes and the status byte shared by Command and Status.

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::Packet;

/// State of a node (2-bit code in the status byte, 8-bit in the heartbeat).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum NodeState {
    /// 0: booted, not configured.
    #[default]
    Init = 0,
    /// 1: configuration accepted, waiting for the first Sync.
    Ready = 1,
    /// 2: running the control loop.
    Running = 2,
    /// 3: stopped by a fault (see the fault code); commands are zero torque.
    Fault = 3,
}

impl NodeState {
    /// Every state, by code.
    pub const ALL: [NodeState; 4] = [
        NodeState::Init,
        NodeState::Ready,
        NodeState::Running,
        NodeState::Fault,
    ];

    /// The state of a code.
    #[inline]
    pub fn from_code(code: i64) -> Result<NodeState, Error> {
        usize::try_from(code)
            .ok()
            .and_then(|i| NodeState::ALL.get(i).copied())
            .ok_or(Error::BadCode(Field::State))
    }

    /// DBC value-table name.
    pub const fn name(self) -> &'static str {
        match self {
            NodeState::Init => "INIT",
            NodeState::Ready => "READY",
            NodeState::Running => "RUNNING",
            NodeState::Fault => "FAULT",
        }
    }
}

/// Fault code (4 bits; 8..=15 reserved and refused).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum FaultCode {
    /// 0: no fault.
    #[default]
    None = 0,
    /// 1: no valid Sensor frame for `watchdog_ticks` ticks.
    Watchdog = 1,
    /// 2: a Sensor frame was stale or reordered (sequence mismatch).
    StaleSensor = 2,
    /// 3: a Sensor field carried "not available".
    SensorNotAvailable = 3,
    /// 4: the configuration was refused.
    ConfigInvalid = 4,
    /// 5: the control law produced a non-finite value.
    NotFinite = 5,
    /// 6: the planner could not reach a foot target (MODEL.md section 2).
    Planning = 6,
    /// 7: the tick overran its time budget.
    Overrun = 7,
}

impl FaultCode {
    /// Every fault code, by code.
    pub const ALL: [FaultCode; 8] = [
        FaultCode::None,
        FaultCode::Watchdog,
        FaultCode::StaleSensor,
        FaultCode::SensorNotAvailable,
        FaultCode::ConfigInvalid,
        FaultCode::NotFinite,
        FaultCode::Planning,
        FaultCode::Overrun,
    ];

    /// The fault of a code.
    #[inline]
    pub fn from_code(code: i64) -> Result<FaultCode, Error> {
        usize::try_from(code)
            .ok()
            .and_then(|i| FaultCode::ALL.get(i).copied())
            .ok_or(Error::BadCode(Field::Fault))
    }

    /// DBC value-table name.
    pub const fn name(self) -> &'static str {
        match self {
            FaultCode::None => "NONE",
            FaultCode::Watchdog => "WATCHDOG",
            FaultCode::StaleSensor => "STALE_SENSOR",
            FaultCode::SensorNotAvailable => "SENSOR_NOT_AVAILABLE",
            FaultCode::ConfigInvalid => "CONFIG_INVALID",
            FaultCode::NotFinite => "NOT_FINITE",
            FaultCode::Planning => "PLANNING",
            FaultCode::Overrun => "OVERRUN",
        }
    }
}

/// The status byte: state (bits 0-1), fault (bits 2-5), saturation flags (bits 6, 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct StatusByte {
    /// Node state.
    pub state: NodeState,
    /// Current fault (None unless state is Fault, or a warning).
    pub fault: FaultCode,
    /// Joint j's demand was clamped to +-torque_max this tick (eq. 7), j = 1, 2.
    pub saturated: [bool; 2],
}

/// The four signals of a status byte whose first bit is `start`.
pub const fn status_signals(start: u8) -> [Signal; 4] {
    const fn sig(name: &'static str, field: Field, start: u8, bits: u8, c: &'static str) -> Signal {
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
    [
        sig("STATE", Field::State, start, 2, "node state (VAL_ table)"),
        sig(
            "FAULT",
            Field::Fault,
            start + 2,
            4,
            "fault code (VAL_ table)",
        ),
        sig(
            "SAT1",
            Field::Saturated,
            start + 6,
            1,
            "hip demand clamped to torque_max (eq. 7)",
        ),
        sig(
            "SAT2",
            Field::Saturated,
            start + 7,
            1,
            "knee demand clamped to torque_max (eq. 7)",
        ),
    ]
}

impl StatusByte {
    /// Reads a status byte laid out by `signals`.
    #[inline(always)]
    pub fn parse<T: AsRef<[u8]>>(p: &Packet<T>, signals: &[Signal; 4]) -> Result<Self, Error> {
        Ok(StatusByte {
            state: NodeState::from_code(p.get(&signals[0]))?,
            fault: FaultCode::from_code(p.get(&signals[1]))?,
            saturated: [p.get(&signals[2]) == 1, p.get(&signals[3]) == 1],
        })
    }

    /// Writes a status byte laid out by `signals`.
    #[inline(always)]
    pub fn emit<T: AsRef<[u8]> + AsMut<[u8]>>(&self, p: &mut Packet<T>, signals: &[Signal; 4]) {
        p.set(&signals[0], self.state as i64);
        p.set(&signals[1], self.fault as i64);
        p.set(&signals[2], i64::from(self.saturated[0]));
        p.set(&signals[3], i64::from(self.saturated[1]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_unknown_are_refused() {
        for s in NodeState::ALL {
            assert_eq!(NodeState::from_code(s as i64), Ok(s));
        }
        for f in FaultCode::ALL {
            assert_eq!(FaultCode::from_code(f as i64), Ok(f));
        }
        assert_eq!(NodeState::from_code(4), Err(Error::BadCode(Field::State)));
        assert_eq!(FaultCode::from_code(8), Err(Error::BadCode(Field::Fault)));
        assert_eq!(FaultCode::from_code(-1), Err(Error::BadCode(Field::Fault)));
    }

    #[test]
    fn status_byte_bits() {
        let sig = status_signals(0);
        let mut b = [0u8; 1];
        let s = StatusByte {
            state: NodeState::Fault,
            fault: FaultCode::Overrun,
            saturated: [false, true],
        };
        s.emit(&mut Packet::new_unchecked(&mut b[..]), &sig);
        assert_eq!(b[0], 0b1001_1111);
        assert_eq!(
            StatusByte::parse(&Packet::new_unchecked(&b[..]), &sig),
            Ok(s)
        );
    }
}
