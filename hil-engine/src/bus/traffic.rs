//! What a bus profile's frames are to a bus layout (`transport::layout`):
//! the leg a frame belongs to, the load a bus of legs carries, which
//! frames are commands, when the walk begins, and the nodes' identifiers.

use protocol::budget::{budget, BusLayout};
use protocol::CanFrame;

/// The most nodes a profile's list of identifiers names (two per leg).
pub const MAX_NODES: usize = 2 * protocol::MAX_LEGS as usize;

/// The CAN identifiers of a profile's nodes, in order (an actuator
/// profile's joints: leg 1's hip, leg 1's knee, leg 2's hip, ...); empty:
/// the profile's own numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeIds {
    ids: [u16; MAX_NODES],
    len: u8,
}

impl NodeIds {
    /// No list: the profile numbers its nodes itself.
    pub const NONE: NodeIds = NodeIds {
        ids: [0; MAX_NODES],
        len: 0,
    };

    /// The list `ids` (at most [`MAX_NODES`]).
    pub fn new(ids: &[u16]) -> Result<Self, String> {
        if ids.len() > MAX_NODES {
            return Err(format!("{} identifiers, at most {MAX_NODES}", ids.len()));
        }
        let mut n = Self::NONE;
        n.ids[..ids.len()].copy_from_slice(ids);
        n.len = ids.len() as u8;
        Ok(n)
    }

    /// The identifiers, in node order (empty: none given).
    pub fn as_slice(&self) -> &[u16] {
        &self.ids[..usize::from(self.len)]
    }

    /// Node `i`'s (0-based) identifier: the list's, else `i + 1`.
    pub fn id(&self, i: usize) -> u16 {
        self.as_slice().get(i).copied().unwrap_or(i as u16 + 1)
    }

    /// The node (0-based) with identifier `id` among `n` nodes.
    pub fn node(&self, id: u16, n: usize) -> Option<usize> {
        match self.as_slice() {
            [] => usize::from(id).checked_sub(1).filter(|&i| i < n),
            ids => ids.iter().position(|&x| x == id).filter(|&i| i < n),
        }
    }
}

/// What a bus profile's frames are to a layout: the leg a frame belongs
/// to, and the load a bus of legs carries.
#[derive(Clone, Copy)]
pub struct Traffic {
    /// The profile's name (`bus.profile`), for messages.
    pub profile: &'static str,
    /// The leg (1-based) a frame belongs to, given the nodes' identifiers;
    /// None: every bus (the plant's broadcasts, a frame that names no leg).
    pub leg_of: fn(&CanFrame, &NodeIds) -> Option<u8>,
    /// The nodes' identifiers (`bus.mit_ids`).
    pub ids: NodeIds,
    /// The worst-case load (fraction of the bit rate) of one bus at
    /// `bitrate_bps` carrying `legs` legs at a cycle of `cycle_hz`.
    pub load: fn(legs: u8, cycle_hz: f64, bitrate_bps: u32) -> f64,
    /// The buses of the default layout of `legs` legs (a link that is not
    /// `can:IF1,...`): as `hil budget --profile P` lays them out.
    pub buses: fn(legs: u8) -> usize,
    /// About how many bytes of bus.log one cycle of `legs` legs writes
    /// (a line is about 21 bytes and two per data byte), for the size a
    /// run announces.
    pub log_bytes_per_cycle: fn(legs: u8) -> f64,
    /// Whether a frame carries a command to the plant.
    pub is_command: fn(&CanFrame) -> bool,
    /// Whether tick `k`, opening with the plant's `frames`, shows the walk
    /// has begun (the handshake before it is never a target of fault
    /// injection).
    pub opens_walk: fn(k: u32, frames: &[CanFrame]) -> bool,
    /// The far end is one sender, a master: its frames of a batch go on
    /// the bus (and into bus.log) in the order it sent them, as one
    /// transmit queue sends them. Else (a node per leg) frames sent
    /// together go in arbitration order.
    pub one_sender: bool,
}

impl Traffic {
    /// The leg (1-based) `frame` belongs to; None: every bus.
    pub fn leg(&self, frame: &CanFrame) -> Option<u8> {
        (self.leg_of)(frame, &self.ids)
    }

    /// The same traffic, its nodes on the identifiers `ids`.
    pub fn with_ids(self, ids: NodeIds) -> Self {
        Self { ids, ..self }
    }
}

impl std::fmt::Debug for Traffic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Traffic({})", self.profile)
    }
}

/// This project's protocol: a frame's leg is its identifier's node, its
/// load the protocol's budget (`protocol::budget`).
pub const HIL: Traffic = Traffic {
    profile: "hil",
    leg_of: |f, _| protocol::id::node_of(f.raw_id()).filter(|&n| n != protocol::PLANT),
    ids: NodeIds::NONE,
    load: |legs, cycle_hz, bitrate_bps| {
        budget(&BusLayout {
            legs_per_bus: legs,
            tick_rate_hz: cycle_hz.round() as u32,
            bitrate_bps,
            ..BusLayout::default()
        })
        .load
    },
    // One bus per leg: two legs exceed the load limit at 2 kHz.
    buses: |legs| usize::from(legs),
    // Per leg: Sync on its bus (1 byte), Sensor (8), Command (6).
    log_bytes_per_cycle: |legs| f64::from(legs) * (23.0 + 37.0 + 33.0),
    is_command: |f| {
        matches!(
            protocol::id::unpack(f.raw_id()),
            Ok((protocol::Function::Command, _))
        )
    },
    opens_walk: |_, frames| {
        frames.iter().any(|f| {
            protocol::id::unpack(f.raw_id()) == Ok((protocol::Function::Sync, protocol::PLANT))
        })
    },
    one_sender: false,
};
