//! `Message`: every frame of the protocol, parsed from and emitted to a [`CanFrame`].

use crate::error::Error;
use crate::frame::CanFrame;
use crate::id::{pack, unpack, Function};
use crate::signal::RangePolicy;
use crate::wire::clock::{self, ClockRepr};
use crate::wire::command::{self, CommandRepr};
use crate::wire::config::{self, AckRepr, CommitRepr, ConfigRepr};
use crate::wire::heartbeat::{self, HeartbeatRepr};
use crate::wire::sensor::{self, SensorRepr};
use crate::wire::status::{self, StatusRepr};
use crate::wire::sync::{self, SyncRepr};

/// Any message of the protocol (the node lives in the identifier).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message {
    /// Tick start, plant -> all.
    Sync(SyncRepr),
    /// The plant's full tick, plant -> all.
    Clock(ClockRepr),
    /// Joint angles and foot force, plant -> leg.
    Sensor(SensorRepr),
    /// Torque command, leg -> plant.
    Command(CommandRepr),
    /// Status / fault report, leg -> plant.
    Status(StatusRepr),
    /// Liveness, every node.
    Heartbeat(HeartbeatRepr),
    /// One configuration parameter, plant -> leg.
    Config(ConfigRepr),
    /// End of the parameter set, plant -> leg.
    ConfigCommit(CommitRepr),
    /// The leg's verdict and hash, leg -> plant.
    ConfigAck(AckRepr),
}

impl Message {
    /// The function code of this message.
    #[inline]
    pub fn function(&self) -> Function {
        match self {
            Message::Sync(_) => Function::Sync,
            Message::Clock(_) => Function::Clock,
            Message::Sensor(_) => Function::Sensor,
            Message::Command(_) => Function::Command,
            Message::Status(_) => Function::Status,
            Message::Heartbeat(_) => Function::Heartbeat,
            Message::Config(_) => Function::Config,
            Message::ConfigCommit(_) => Function::ConfigCommit,
            Message::ConfigAck(_) => Function::ConfigAck,
        }
    }

    /// Parses a frame (never panics; any defect is an [`Error`]).
    pub fn parse(frame: &CanFrame) -> Result<Message, Error> {
        Message::parse_addressed(frame).map(|(_, m)| m)
    }

    /// Parses a frame and returns the node its identifier names with the message.
    #[inline]
    pub fn parse_addressed(frame: &CanFrame) -> Result<(u8, Message), Error> {
        let (function, node) = unpack(frame.raw_id())?;
        let d = frame.payload();
        let m = match function {
            Function::Sync => Message::Sync(SyncRepr::parse(d)?),
            Function::Clock => Message::Clock(ClockRepr::parse(d)?),
            Function::Sensor => Message::Sensor(SensorRepr::parse(d)?),
            Function::Command => Message::Command(CommandRepr::parse(d)?),
            Function::Status => Message::Status(StatusRepr::parse(d)?),
            Function::Heartbeat => Message::Heartbeat(HeartbeatRepr::parse(d)?),
            Function::Config => Message::Config(ConfigRepr::parse(d)?),
            Function::ConfigCommit => Message::ConfigCommit(CommitRepr::parse(d)?),
            Function::ConfigAck => Message::ConfigAck(AckRepr::parse(d)?),
        };
        Ok((node, m))
    }

    /// The frame of this message for `node`, refusing out-of-range values.
    #[inline]
    pub fn emit(&self, node: u8) -> Result<CanFrame, Error> {
        self.emit_with(node, RangePolicy::Refuse)
    }

    /// The frame of this message for `node`; out-of-range values follow `policy`.
    ///
    /// `node` is the sender for leg -> plant messages and Heartbeat, the
    /// destination leg for plant -> leg messages, and must be 0 for Sync.
    #[inline]
    pub fn emit_with(&self, node: u8, policy: RangePolicy) -> Result<CanFrame, Error> {
        let id = pack(self.function(), node)?;
        let mut buf = [0u8; 8];
        let len = match self {
            Message::Sync(r) => r
                .emit(&mut buf[..usize::from(sync::LEN)])
                .map(|_| sync::LEN),
            Message::Clock(r) => r
                .emit(&mut buf[..usize::from(clock::LEN)])
                .map(|_| clock::LEN),
            Message::Sensor(r) => r
                .emit(&mut buf[..usize::from(sensor::LEN)], policy)
                .map(|_| sensor::LEN),
            Message::Command(r) => r
                .emit(&mut buf[..usize::from(command::LEN)], policy)
                .map(|_| command::LEN),
            Message::Status(r) => r
                .emit(&mut buf[..usize::from(status::LEN)])
                .map(|_| status::LEN),
            Message::Heartbeat(r) => r
                .emit(&mut buf[..usize::from(heartbeat::LEN)])
                .map(|_| heartbeat::LEN),
            Message::Config(r) => r
                .emit(&mut buf[..usize::from(config::LEN)])
                .map(|_| config::LEN),
            Message::ConfigCommit(r) => r
                .emit(&mut buf[..usize::from(config::COMMIT_LEN)])
                .map(|_| config::COMMIT_LEN),
            Message::ConfigAck(r) => r
                .emit(&mut buf[..usize::from(config::COMMIT_LEN)])
                .map(|_| config::COMMIT_LEN),
        }?;
        CanFrame::from_array(id, buf, len)
    }
}

/// Data length of each function's frame.
pub const fn frame_len(function: Function) -> u8 {
    match function {
        Function::Sync => sync::LEN,
        Function::Clock => clock::LEN,
        Function::Sensor => sensor::LEN,
        Function::Command => command::LEN,
        Function::Status => status::LEN,
        Function::Heartbeat => heartbeat::LEN,
        Function::Config => config::LEN,
        Function::ConfigCommit | Function::ConfigAck => config::COMMIT_LEN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::heartbeat::NmtState;

    #[test]
    fn node_and_length_rules() {
        let s = Message::Sync(SyncRepr::for_tick(7));
        assert_eq!(s.emit(1), Err(Error::BadNode(1)));
        let f = s.emit(0).unwrap();
        assert_eq!((f.raw_id(), f.payload()), (0x080, [8u8].as_slice()));
        assert_eq!(Message::parse_addressed(&f), Ok((0, s)));
        let hb = Message::Heartbeat(HeartbeatRepr {
            state: NmtState::Operational,
        });
        let f = hb.emit(5).unwrap();
        assert_eq!((f.raw_id(), f.payload()), (0x705, [5u8].as_slice()));
        // A heartbeat id with a clock-sized payload is refused, not misread.
        let bad = CanFrame::new(0x705, &[0, 0, 0, 0]).unwrap();
        assert_eq!(
            Message::parse(&bad),
            Err(Error::BadLength {
                expected: 1,
                actual: 4
            })
        );
        for id in [0x000, 0x081, 0x500, 0x700] {
            assert_eq!(
                Message::parse(&CanFrame::new(id, &[]).unwrap()),
                Err(Error::UnknownId(id))
            );
        }
    }

    #[test]
    fn every_function_has_its_length() {
        for f in Function::ALL {
            let len = frame_len(f);
            assert!((1..=8).contains(&len));
        }
    }
}
