//! Heartbeat (id 0x700 + n, leg n -> all, [`HEARTBEAT_PERIOD_TICKS`], 1 byte):
//! CiA 301's heartbeat, so a CANopen master on the bus reads it as what it is.
//!
//! | bits | signal | raw | range |
//! |---|---|---|---|
//! | 0-6 | NMT_STATE | u7 | [`NmtState`]: 0x00 boot-up, 0x04 stopped, 0x05 operational, 0x7F pre-operational |
//! | 7 | (toggle bit of node guarding: always 0) | | |
//!
//! A leg sends the boot-up message (state 0x00) once after a reset (the
//! plant configures it again), then its NMT state every
//! [`HEARTBEAT_PERIOD_TICKS`]: pre-operational until its first tick,
//! operational while it runs its control loop, a latched fault included (it
//! keeps sending zero-torque Commands, as an operational node sends PDOs;
//! the fault itself is in Status). The node's own state and fault travel
//! in Status and Command; the protocol version in the configuration
//! exchange ([`crate::wire::config`]).

use crate::error::{Error, Field};
use crate::signal::{Kind, Scale, Signal};
use crate::wire::state::NodeState;
use crate::wire::Packet;

/// Data length.
pub const LEN: u8 = 1;

/// Heartbeat period in ticks (10 Hz at 2 kHz).
pub const HEARTBEAT_PERIOD_TICKS: u32 = 200;

/// The NMT state (CiA 301, table of the heartbeat's states).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum NmtState {
    /// 0x00: boot-up (sent once after a reset).
    BootUp = 0x00,
    /// 0x04: stopped.
    Stopped = 0x04,
    /// 0x05: operational.
    Operational = 0x05,
    /// 0x7F: pre-operational.
    PreOperational = 0x7F,
}

impl NmtState {
    /// Every state, by code.
    pub const ALL: [NmtState; 4] = [
        NmtState::BootUp,
        NmtState::Stopped,
        NmtState::Operational,
        NmtState::PreOperational,
    ];

    /// The state of a code (CiA 301 defines no other).
    #[inline]
    pub fn from_code(code: i64) -> Result<NmtState, Error> {
        NmtState::ALL
            .into_iter()
            .find(|s| *s as i64 == code)
            .ok_or(Error::BadCode(Field::State))
    }

    /// The NMT state a leg in `state` reports.
    pub const fn of(state: NodeState) -> NmtState {
        match state {
            NodeState::Init | NodeState::Ready => NmtState::PreOperational,
            NodeState::Running | NodeState::Fault => NmtState::Operational,
        }
    }

    /// DBC value-table name.
    pub const fn name(self) -> &'static str {
        match self {
            NmtState::BootUp => "BOOT_UP",
            NmtState::Stopped => "STOPPED",
            NmtState::Operational => "OPERATIONAL",
            NmtState::PreOperational => "PRE_OPERATIONAL",
        }
    }
}

/// The NMT state.
pub const STATE: Signal = Signal {
    name: "NMT_STATE",
    field: Field::State,
    start: 0,
    bits: 8,
    kind: Kind::Unsigned,
    scale: Scale::ONE,
    unit: "",
    comment: "CiA 301 NMT state (VAL_ table)",
};

/// Every signal, in bit order.
pub const SIGNALS: [Signal; 1] = [STATE];

/// The Heartbeat message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HeartbeatRepr {
    /// NMT state of the sender.
    pub state: NmtState,
}

impl HeartbeatRepr {
    /// Parses the data bytes (a state CiA 301 does not define is refused).
    #[inline]
    pub fn parse(data: &[u8]) -> Result<HeartbeatRepr, Error> {
        let p = Packet::new_checked(data, LEN)?;
        Ok(HeartbeatRepr {
            state: NmtState::from_code(p.get(&STATE))?,
        })
    }

    /// Writes the data bytes.
    #[inline]
    pub fn emit(&self, buf: &mut [u8]) -> Result<(), Error> {
        let mut p = Packet::new_checked(buf, LEN)?;
        p.set(&STATE, self.state as i64);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_and_bytes() {
        crate::wire::tests::check_layout(&SIGNALS, LEN);
        let mut b = [0u8; 1];
        for (s, code) in [
            (NmtState::BootUp, 0x00),
            (NmtState::Stopped, 0x04),
            (NmtState::Operational, 0x05),
            (NmtState::PreOperational, 0x7F),
        ] {
            HeartbeatRepr { state: s }.emit(&mut b).unwrap();
            assert_eq!(b, [code]);
            assert_eq!(HeartbeatRepr::parse(&b), Ok(HeartbeatRepr { state: s }));
        }
        for bad in [1u8, 2, 3, 6, 0x80, 0x85, 0xFF] {
            assert_eq!(
                HeartbeatRepr::parse(&[bad]),
                Err(Error::BadCode(Field::State))
            );
        }
        assert_eq!(NmtState::of(NodeState::Running), NmtState::Operational);
        assert_eq!(NmtState::of(NodeState::Ready), NmtState::PreOperational);
    }
}
