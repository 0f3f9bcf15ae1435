//! Identifier layout: `id = function << 7 | node` (11 bits).
//!
//! The 4-bit function code sits in the identifier's most significant bits, so
//! arbitration (lower identifier wins) orders traffic by function first and by
//! node second. All legs can share one bus (vcan0) without two nodes ever
//! sending the same identifier: every function is sent by exactly one node
//! kind, and a leg's node number is part of its identifiers.
//!
//! Priority order (high to low) and why:
//! 1. `Sync` (0x000): starts the tick; every other frame of the tick is tied to it.
//! 2. `Status` (0x080 + n): a fault report must reach the plant within the tick;
//!    it is rare (on change, at most `STATUS_MIN_INTERVAL_TICKS` apart), so it
//!    cannot starve the cyclic traffic.
//! 3. `Command` (0x100 + n): the deadline-critical frame; a command late into the
//!    next tick must beat that tick's sensor frames, or the plant misses it.
//! 4. `Sensor` (0x180 + n): sent right after Sync; it only contends with late
//!    commands, which are older and must go first.
//! 5. `Config`, `ConfigCommit`, `ConfigAck` (0x200, 0x280, 0x300 + n): only
//!    before the run; never time-critical.
//! 6. `Heartbeat` (0x380 + n): liveness at a low rate; lowest priority (as in CANopen).
//!
//! Codes 8..=15 are reserved (and code 15 would reach 0x7F0..0x7FF, which
//! CAN 2.0A originally disallowed).

use crate::error::Error;

/// Node number of the plant (the robot body side).
pub const PLANT: u8 = 0;

/// Bits of the node field.
pub const NODE_BITS: u8 = 7;

/// Largest number of legs the identifier layout can address (nodes 1..=127).
pub const MAX_LEGS: u8 = (1 << NODE_BITS) - 1;

/// The function code, the identifier's top 4 bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Function {
    /// Tick start, plant -> all.
    Sync = 0,
    /// Status / fault report, leg -> plant.
    Status = 1,
    /// Torque command, leg -> plant.
    Command = 2,
    /// Joint angles and foot force, plant -> leg.
    Sensor = 3,
    /// One configuration parameter, plant -> leg.
    Config = 4,
    /// End of the configuration set with its hash, plant -> leg.
    ConfigCommit = 5,
    /// The leg's hash of what it received, leg -> plant.
    ConfigAck = 6,
    /// Liveness, every node.
    Heartbeat = 7,
}

impl Function {
    /// Every function, in identifier order.
    pub const ALL: [Function; 8] = [
        Function::Sync,
        Function::Status,
        Function::Command,
        Function::Sensor,
        Function::Config,
        Function::ConfigCommit,
        Function::ConfigAck,
        Function::Heartbeat,
    ];

    /// The function of a 4-bit code.
    #[inline]
    pub fn from_code(code: u8) -> Option<Function> {
        Function::ALL.get(usize::from(code)).copied()
    }

    /// Which nodes may appear in this function's identifier.
    #[inline]
    pub fn node_allowed(self, node: u8) -> bool {
        match self {
            Function::Sync => node == PLANT,
            Function::Heartbeat => node <= MAX_LEGS,
            _ => (1..=MAX_LEGS).contains(&node),
        }
    }
}

/// Who sends a function's frames and whom its node field names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Addressing {
    /// Plant to every leg; the node field is the plant's ([`PLANT`]).
    Broadcast,
    /// Plant to one leg; the node field is that leg.
    ToLeg,
    /// One leg to the plant; the node field is that leg.
    FromLeg,
    /// Sent by every node; the node field is the sender.
    FromAny,
}

impl Function {
    /// How this function's frames are addressed (the direction column of the
    /// message table in the crate docs).
    #[inline]
    pub const fn addressing(self) -> Addressing {
        match self {
            Function::Sync => Addressing::Broadcast,
            Function::Sensor | Function::Config | Function::ConfigCommit => Addressing::ToLeg,
            Function::Status | Function::Command | Function::ConfigAck => Addressing::FromLeg,
            Function::Heartbeat => Addressing::FromAny,
        }
    }
}

/// An acceptance filter entry: a frame with identifier `x` passes when
/// `x & mask == id & mask` (the form of bxCAN's and FDCAN's mask filters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Acceptance {
    /// The identifier to match (11 bits).
    pub id: u16,
    /// The bits that must match (1 = compared), 11 bits.
    pub mask: u16,
}

impl Acceptance {
    /// True when the identifier `id` passes this entry.
    #[inline]
    pub const fn passes(&self, id: u16) -> bool {
        id & self.mask == self.id & self.mask
    }
}

/// The frames leg `node` must receive, as hardware acceptance filters: every
/// identifier the plant sends to this leg or to all legs, each matched
/// exactly (mask 0x7FF). Computed from [`pack`] and [`Function::addressing`],
/// so the filters follow the identifier plan when it changes. Empty for a
/// node that is not a leg (0 or above [`MAX_LEGS`]).
pub fn acceptance(node: u8) -> impl Iterator<Item = Acceptance> + Clone {
    let leg = (1..=MAX_LEGS).contains(&node);
    Function::ALL.into_iter().filter_map(move |f| {
        let addressee = match f.addressing() {
            Addressing::Broadcast => PLANT,
            Addressing::ToLeg => node,
            // A leg listens to the plant's heartbeat only (it learns the
            // tick from it); other legs' heartbeats are not for it.
            Addressing::FromAny => PLANT,
            Addressing::FromLeg => return None,
        };
        let id = pack(f, addressee).ok().filter(|_| leg)?;
        Some(Acceptance {
            id,
            mask: crate::frame::MAX_STANDARD_ID,
        })
    })
}

/// The identifier of `function` for `node`, refusing nodes the function does not allow.
#[inline]
pub fn pack(function: Function, node: u8) -> Result<u16, Error> {
    if !function.node_allowed(node) {
        return Err(Error::BadNode(node));
    }
    Ok((u16::from(function as u8) << NODE_BITS) | u16::from(node))
}

/// Function and node of an identifier.
#[inline]
pub fn unpack(id: u16) -> Result<(Function, u8), Error> {
    if id > crate::frame::MAX_STANDARD_ID {
        return Err(Error::UnknownId(id));
    }
    let function = Function::from_code((id >> NODE_BITS) as u8).ok_or(Error::UnknownId(id))?;
    let node = (id & u16::from(MAX_LEGS)) as u8;
    if !function.node_allowed(node) {
        return Err(Error::BadNode(node));
    }
    Ok((function, node))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_and_round_trip() {
        let mut seen = [false; 2048];
        for f in Function::ALL {
            for node in 0..=MAX_LEGS {
                if let Ok(id) = pack(f, node) {
                    assert!(!seen[usize::from(id)], "duplicate id {id:#x}");
                    seen[usize::from(id)] = true;
                    assert_eq!(unpack(id), Ok((f, node)));
                }
            }
        }
    }

    #[test]
    fn priorities_follow_the_documented_order() {
        let sync = pack(Function::Sync, 0).unwrap();
        let status = pack(Function::Status, MAX_LEGS).unwrap();
        let cmd = pack(Function::Command, 1).unwrap();
        let cmd_last = pack(Function::Command, MAX_LEGS).unwrap();
        let sensor = pack(Function::Sensor, 1).unwrap();
        let hb = pack(Function::Heartbeat, 0).unwrap();
        assert!(sync < status && status < cmd && cmd_last < sensor && sensor < hb);
    }

    #[test]
    fn acceptance_passes_exactly_the_frames_the_plant_sends_a_leg() {
        for node in 1..=MAX_LEGS {
            let filters: heapless::Vec<Acceptance, 8> = acceptance(node).collect();
            assert_eq!(filters.len(), 5, "node {node}");
            for id in 0..=crate::frame::MAX_STANDARD_ID {
                let passes = filters.iter().any(|f| f.passes(id));
                let wanted = match unpack(id) {
                    Ok((f, n)) => match f.addressing() {
                        Addressing::Broadcast | Addressing::FromAny => n == PLANT,
                        Addressing::ToLeg => n == node,
                        Addressing::FromLeg => false,
                    },
                    Err(_) => false,
                };
                assert_eq!(passes, wanted, "node {node}, id {id:#05x}");
            }
        }
        assert_eq!(acceptance(0).count(), 0);
        assert_eq!(acceptance(MAX_LEGS + 1).count(), 0);
    }

    #[test]
    fn acceptance_follows_pack() {
        // Today's plan: Sync 0x000, Sensor/Config/Commit 0x180/0x200/0x280 + n,
        // the plant's Heartbeat 0x380.
        let ids: heapless::Vec<u16, 8> = acceptance(3).map(|a| a.id).collect();
        let want = [
            pack(Function::Sync, PLANT).unwrap(),
            pack(Function::Sensor, 3).unwrap(),
            pack(Function::Config, 3).unwrap(),
            pack(Function::ConfigCommit, 3).unwrap(),
            pack(Function::Heartbeat, PLANT).unwrap(),
        ];
        assert_eq!(ids.as_slice(), want);
    }

    #[test]
    fn node_rules() {
        assert_eq!(pack(Function::Sync, 1), Err(Error::BadNode(1)));
        assert_eq!(pack(Function::Sensor, 0), Err(Error::BadNode(0)));
        assert_eq!(pack(Function::Sensor, 128), Err(Error::BadNode(128)));
        assert!(pack(Function::Heartbeat, 0).is_ok());
        assert_eq!(unpack(0x001), Err(Error::BadNode(1)));
        assert_eq!(unpack(0x400), Err(Error::UnknownId(0x400)));
        assert_eq!(unpack(0x7FF), Err(Error::UnknownId(0x7FF)));
    }
}
