//! Identifier plan: `id = base(function) + node` (11 bits), safe on a bus
//! shared with CANopen (CiA 301) devices.
//!
//! Every identifier either means on this bus what CiA 301 says it means
//! (SYNC on 0x080, heartbeat on 0x700 + n), or lies in a range CiA 301
//! reserves ("restricted CAN-IDs": 0x101-0x180 and 0x780-0x7FF), which no
//! CANopen device sends or consumes. Nothing is sent on 0x000 (NMT), on
//! the EMCY, PDO or SDO identifiers, or on LSS (0x7E4/0x7E5). The node
//! field is 5 bits: legs 1..=[`MAX_LEGS`]. A CANopen device sharing the bus
//! takes a node-id above the legs' (the legs' heartbeats claim 1..=n), and
//! the legs ignore NMT commands (their filters do not pass 0x000).
//!
//! | id | function | direction | period | what a CANopen node takes it for |
//! |---|---|---|---|---|
//! | 0x080 | Sync: 1-byte counter `k mod 240 + 1` | plant -> all | 0.5 ms | SYNC with counter (CiA 301 7.2.5, counter 1..=240): the same meaning |
//! | 0x101-0x11F (0x100 + n) | Status | leg n -> plant | on change, >= 10 ms apart | restricted CAN-ID: nothing |
//! | 0x121-0x13F (0x120 + n) | Command | leg n -> plant | 0.5 ms | restricted CAN-ID: nothing |
//! | 0x141-0x15F (0x140 + n) | Sensor | plant -> leg n | 0.5 ms | restricted CAN-ID: nothing |
//! | 0x160 | Clock: the plant's 32-bit tick | plant -> all | before a re-configuration | restricted CAN-ID: nothing |
//! | 0x701-0x71F (0x700 + n) | Heartbeat: one byte, NMT state | leg n -> all | 100 ms, and a boot-up (0x00) after a reset | heartbeat / boot-up of node n: the same meaning |
//! | 0x781-0x79F (0x780 + n) | Config | plant -> leg n | before the run | restricted CAN-ID: nothing |
//! | 0x7A1-0x7BF (0x7A0 + n) | ConfigCommit | plant -> leg n | after the Config set | restricted CAN-ID: nothing |
//! | 0x7C1-0x7DF (0x7C0 + n) | ConfigAck | leg n -> plant | answer to a commit | restricted CAN-ID: nothing |
//!
//! Arbitration (lower identifier wins) orders the tick's traffic as it
//! needs: Sync starts the tick; a rare Status must reach the plant within
//! the tick; a Command late into the next tick beats that tick's Sensor
//! frames (it is older and deadline-critical); the Sensor frames contend
//! only with late commands. The exchange before the run and the
//! heartbeats have the lowest priority, as in CANopen. All of this traffic
//! sits below CANopen's NMT, SYNC, EMCY and TIME, and above its PDOs.

use crate::error::Error;

/// Node number of the plant (the robot body side).
pub const PLANT: u8 = 0;

/// Bits of the node field.
pub const NODE_BITS: u8 = 5;

/// Largest number of legs the identifier plan can address (nodes 1..=31).
pub const MAX_LEGS: u8 = (1 << NODE_BITS) - 1;

/// What a frame does; each function owns one block of 32 identifiers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Function {
    /// Tick start, plant -> all (CiA 301 SYNC).
    Sync = 0,
    /// Status / fault report, leg -> plant.
    Status = 1,
    /// Torque command, leg -> plant.
    Command = 2,
    /// Joint angles and foot force, plant -> leg.
    Sensor = 3,
    /// The plant's full tick, plant -> all.
    Clock = 4,
    /// Liveness (CiA 301 heartbeat), leg -> all.
    Heartbeat = 5,
    /// One configuration parameter, plant -> leg.
    Config = 6,
    /// End of the configuration set with its hash, plant -> leg.
    ConfigCommit = 7,
    /// The leg's hash of what it received, leg -> plant.
    ConfigAck = 8,
}

impl Function {
    /// Every function, in identifier order.
    pub const ALL: [Function; 9] = [
        Function::Sync,
        Function::Status,
        Function::Command,
        Function::Sensor,
        Function::Clock,
        Function::Heartbeat,
        Function::Config,
        Function::ConfigCommit,
        Function::ConfigAck,
    ];

    /// The first identifier of this function's block (the identifier of node 0).
    #[inline]
    pub const fn base(self) -> u16 {
        match self {
            Function::Sync => 0x080,
            Function::Status => 0x100,
            Function::Command => 0x120,
            Function::Sensor => 0x140,
            Function::Clock => 0x160,
            Function::Heartbeat => 0x700,
            Function::Config => 0x780,
            Function::ConfigCommit => 0x7A0,
            Function::ConfigAck => 0x7C0,
        }
    }

    /// The function of a code (the enum's discriminant).
    #[inline]
    pub fn from_code(code: u8) -> Option<Function> {
        Function::ALL.get(usize::from(code)).copied()
    }

    /// Which nodes may appear in this function's identifier.
    #[inline]
    pub fn node_allowed(self, node: u8) -> bool {
        match self {
            Function::Sync | Function::Clock => node == PLANT,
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
    /// One leg to the plant (a heartbeat: to every node); the node field is that leg.
    FromLeg,
}

impl Function {
    /// How this function's frames are addressed (the direction column of the
    /// identifier plan above).
    #[inline]
    pub const fn addressing(self) -> Addressing {
        match self {
            Function::Sync | Function::Clock => Addressing::Broadcast,
            Function::Sensor | Function::Config | Function::ConfigCommit => Addressing::ToLeg,
            Function::Status | Function::Command | Function::ConfigAck | Function::Heartbeat => {
                Addressing::FromLeg
            }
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
/// so the filters follow the identifier plan when it changes (nothing of
/// CANopen's passes: NMT, other nodes' heartbeats, PDOs, SDOs). Empty for a
/// node that is not a leg (0 or above [`MAX_LEGS`]).
pub fn acceptance(node: u8) -> impl Iterator<Item = Acceptance> + Clone {
    let leg = (1..=MAX_LEGS).contains(&node);
    Function::ALL.into_iter().filter_map(move |f| {
        let addressee = match f.addressing() {
            Addressing::Broadcast => PLANT,
            Addressing::ToLeg => node,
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
    Ok(function.base() | u16::from(node))
}

/// Function and node of an identifier.
#[inline]
pub fn unpack(id: u16) -> Result<(Function, u8), Error> {
    let base = id & !u16::from(MAX_LEGS);
    let function = Function::ALL
        .into_iter()
        .find(|f| f.base() == base)
        .ok_or(Error::UnknownId(id))?;
    let node = (id & u16::from(MAX_LEGS)) as u8;
    if !function.node_allowed(node) {
        return Err(Error::UnknownId(id));
    }
    Ok((function, node))
}

/// The node an identifier names (sender or addressee), if it is one of the protocol's.
#[inline]
pub fn node_of(id: u16) -> Option<u8> {
    unpack(id).ok().map(|(_, n)| n)
}

/// The identifier ranges of CiA 301's predefined connection set, with what
/// a CANopen node takes a frame there for: the plan above is checked against it.
pub const CANOPEN_PREDEFINED: [(u16, u16, &str); 16] = [
    (0x000, 0x000, "NMT node control"),
    (0x080, 0x080, "SYNC"),
    (0x081, 0x0FF, "EMCY"),
    (0x100, 0x100, "TIME"),
    (0x181, 0x1FF, "TPDO1"),
    (0x201, 0x27F, "RPDO1"),
    (0x281, 0x2FF, "TPDO2"),
    (0x301, 0x37F, "RPDO2"),
    (0x381, 0x3FF, "TPDO3"),
    (0x401, 0x47F, "RPDO3"),
    (0x481, 0x4FF, "TPDO4"),
    (0x501, 0x57F, "RPDO4"),
    (0x581, 0x5FF, "SDO server -> client"),
    (0x601, 0x67F, "SDO client -> server"),
    (0x701, 0x77F, "NMT error control (heartbeat, boot-up)"),
    (0x7E4, 0x7E5, "LSS"),
];

/// What a CANopen (CiA 301) node takes a frame with identifier `id` for, if anything.
pub fn canopen_meaning(id: u16) -> Option<&'static str> {
    CANOPEN_PREDEFINED
        .iter()
        .find(|(lo, hi, _)| (*lo..=*hi).contains(&id))
        .map(|(_, _, m)| *m)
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
        for id in 0..=crate::frame::MAX_STANDARD_ID {
            assert_eq!(seen[usize::from(id)], unpack(id).is_ok(), "{id:#05x}");
        }
    }

    #[test]
    fn canopen_meaning_only_where_the_protocol_means_the_same() {
        for f in Function::ALL {
            for node in 0..=MAX_LEGS {
                let Ok(id) = pack(f, node) else { continue };
                assert_ne!(id, 0x000);
                match (f, canopen_meaning(id)) {
                    (Function::Sync, Some("SYNC")) => {}
                    (Function::Heartbeat, Some("NMT error control (heartbeat, boot-up)")) => {}
                    (_, None) => {}
                    (f, Some(m)) => panic!("{f:?} of node {node} on {id:#05x} reads as {m}"),
                }
            }
        }
    }

    #[test]
    fn priorities_follow_the_documented_order() {
        let sync = pack(Function::Sync, 0).unwrap();
        let status = pack(Function::Status, 1).unwrap();
        let status_last = pack(Function::Status, MAX_LEGS).unwrap();
        let cmd = pack(Function::Command, 1).unwrap();
        let cmd_last = pack(Function::Command, MAX_LEGS).unwrap();
        let sensor = pack(Function::Sensor, 1).unwrap();
        let hb = pack(Function::Heartbeat, 1).unwrap();
        assert!(sync < status && status_last < cmd && cmd_last < sensor && sensor < hb);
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
                        Addressing::Broadcast => n == PLANT,
                        Addressing::ToLeg => n == node,
                        Addressing::FromLeg => false,
                    },
                    Err(_) => false,
                };
                assert_eq!(passes, wanted, "node {node}, id {id:#05x}");
            }
            assert!(!filters.iter().any(|f| f.passes(0x000)), "NMT passes");
        }
        assert_eq!(acceptance(0).count(), 0);
        assert_eq!(acceptance(MAX_LEGS + 1).count(), 0);
    }

    #[test]
    fn acceptance_follows_pack() {
        // Sync 0x080, Sensor 0x140 + n, Clock 0x160, Config/Commit 0x780/0x7A0 + n.
        let ids: heapless::Vec<u16, 8> = acceptance(3).map(|a| a.id).collect();
        assert_eq!(ids.as_slice(), [0x080, 0x143, 0x160, 0x783, 0x7A3]);
    }

    #[test]
    fn node_rules() {
        assert_eq!(pack(Function::Sync, 1), Err(Error::BadNode(1)));
        assert_eq!(pack(Function::Sensor, 0), Err(Error::BadNode(0)));
        assert_eq!(pack(Function::Sensor, 32), Err(Error::BadNode(32)));
        assert_eq!(pack(Function::Heartbeat, 0), Err(Error::BadNode(0)));
        assert_eq!(unpack(0x000), Err(Error::UnknownId(0x000)));
        assert_eq!(unpack(0x081), Err(Error::UnknownId(0x081)));
        assert_eq!(unpack(0x700), Err(Error::UnknownId(0x700)));
        assert_eq!(unpack(0x7E5), Err(Error::UnknownId(0x7E5)));
        assert_eq!(unpack(0x7FF), Err(Error::UnknownId(0x7FF)));
    }
}
