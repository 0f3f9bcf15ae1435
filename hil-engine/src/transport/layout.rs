//! Bus layouts: which leg's frames go on which CAN interface, and the
//! load each bus then carries (`--transport can:IF1,IF2,...`).
//!
//! The legs are spread over the interfaces in order, as evenly as the
//! count allows: with `m` interfaces and `n` legs, `ceil(n / m)` legs per
//! bus, leg `l` on bus `(l - 1) / ceil(n / m)` (six legs on six interfaces:
//! one each; on three: legs 1-2, 3-4, 5-6). The plant's broadcasts (Sync,
//! Clock) go on every bus. A layout whose worst-case load on some bus
//! reaches [`protocol::budget::LOAD_LIMIT`] is refused before the run.

use protocol::budget::{budget, BudgetReport, BusLayout, LOAD_LIMIT};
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
    /// The worst-case load (fraction of the bit rate) of one 1 Mbit/s bus
    /// carrying `legs` legs at a cycle of `cycle_hz`.
    pub load: fn(legs: u8, cycle_hz: f64) -> f64,
    /// Whether a frame carries a command to the plant.
    pub is_command: fn(&CanFrame) -> bool,
    /// Whether the plant's frames of a tick show the walk has begun (the
    /// handshake before it is never a target of fault injection).
    pub opens_walk: fn(&[CanFrame]) -> bool,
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
    load: |legs, cycle_hz| {
        budget(&BusLayout {
            legs_per_bus: legs,
            tick_rate_hz: cycle_hz.round() as u32,
            ..BusLayout::default()
        })
        .load
    },
    is_command: |f| {
        matches!(
            protocol::id::unpack(f.raw_id()),
            Ok((protocol::Function::Command, _))
        )
    },
    opens_walk: |frames| {
        frames.iter().any(|f| {
            protocol::id::unpack(f.raw_id()) == Ok((protocol::Function::Sync, protocol::PLANT))
        })
    },
};

/// The legs of each interface.
#[derive(Debug, Clone)]
pub struct BusPlan {
    /// The interface names, bus by bus.
    pub ifaces: Vec<String>,
    /// The legs (1-based) on each bus.
    pub legs: Vec<Vec<u8>>,
    /// Whose frames they carry.
    pub traffic: Traffic,
}

impl BusPlan {
    /// Spreads `n_legs` legs over `ifaces`; refuses more interfaces than
    /// legs (a bus would carry no leg).
    pub fn new(ifaces: &[String], n_legs: u8) -> Result<Self, String> {
        if ifaces.is_empty() {
            return Err("no CAN interface given".into());
        }
        let m = ifaces.len();
        if m > usize::from(n_legs) {
            return Err(format!(
                "{m} interfaces for {n_legs} legs: interface {} would carry no leg",
                ifaces[usize::from(n_legs)]
            ));
        }
        let per_bus = usize::from(n_legs).div_ceil(m);
        let mut legs = vec![Vec::new(); m];
        for leg in 1..=n_legs {
            legs[(usize::from(leg) - 1) / per_bus].push(leg);
        }
        Ok(Self {
            ifaces: ifaces.to_vec(),
            legs,
            traffic: HIL,
        })
    }

    /// One interface carrying every leg.
    pub fn single(iface: &str, n_legs: u8) -> Self {
        Self {
            ifaces: vec![iface.to_string()],
            legs: vec![(1..=n_legs).collect()],
            traffic: HIL,
        }
    }

    /// The same layout carrying `traffic`'s frames.
    pub fn carrying(self, traffic: Traffic) -> Self {
        Self { traffic, ..self }
    }

    /// The bus (index into `ifaces`) of leg `leg`; bus 0 for a leg it does not know.
    pub fn bus_of(&self, leg: u8) -> usize {
        self.legs.iter().position(|l| l.contains(&leg)).unwrap_or(0)
    }

    /// The buses a frame crosses: its leg's, or every bus for the plant's
    /// broadcasts (and for a frame that names no leg).
    pub fn buses_of(&self, frame: &CanFrame) -> std::ops::Range<usize> {
        if self.ifaces.len() == 1 {
            return 0..1;
        }
        match self.traffic.leg(frame) {
            Some(n) if self.legs.iter().any(|l| l.contains(&n)) => {
                let b = self.bus_of(n);
                b..b + 1
            }
            _ => 0..self.ifaces.len(),
        }
    }

    /// The worst-case budget of each bus at the protocol's default rates.
    pub fn budgets(&self) -> Vec<BudgetReport> {
        self.legs
            .iter()
            .map(|l| {
                budget(&BusLayout {
                    legs_per_bus: l.len() as u8,
                    ..BusLayout::default()
                })
            })
            .collect()
    }

    /// The worst-case load of each bus at a cycle of `cycle_hz`.
    pub fn loads(&self, cycle_hz: f64) -> Vec<f64> {
        self.legs
            .iter()
            .map(|l| (self.traffic.load)(l.len() as u8, cycle_hz))
            .collect()
    }

    /// Refuses a layout with a bus at or over the load limit at a cycle of
    /// `cycle_hz`, naming the bus, its legs and its load.
    pub fn check(&self, cycle_hz: f64) -> Result<(), String> {
        for ((iface, legs), load) in self.ifaces.iter().zip(&self.legs).zip(self.loads(cycle_hz)) {
            if load >= LOAD_LIMIT {
                return Err(format!(
                    "bus {iface} would carry legs {} of the {} profile at {cycle_hz} Hz: {:.1} % worst-case load of {} kbit/s (limit {:.0} %); give one interface per leg, e.g. --transport can:{}",
                    leg_list(legs),
                    self.traffic.profile,
                    load * 100.0,
                    BusLayout::default().bitrate_bps / 1000,
                    LOAD_LIMIT * 100.0,
                    suggestion(&self.ifaces[0], self.legs.iter().map(Vec::len).sum())
                ));
            }
        }
        Ok(())
    }
}

/// `1-3` or `1,3,5` or `2`.
pub fn leg_list(legs: &[u8]) -> String {
    match legs {
        [] => "none".into(),
        [a] => a.to_string(),
        _ if legs.windows(2).all(|w| w[1] == w[0] + 1) => {
            format!("{}-{}", legs[0], legs[legs.len() - 1])
        }
        _ => legs.iter().map(u8::to_string).collect::<Vec<_>>().join(","),
    }
}

/// `vcan0,vcan1,...` from the first interface's name.
fn suggestion(first: &str, n: usize) -> String {
    let stem = first.trim_end_matches(|c: char| c.is_ascii_digit());
    (0..n)
        .map(|i| format!("{stem}{i}"))
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("vcan{i}")).collect()
    }

    #[test]
    fn legs_spread_in_order() {
        let p = BusPlan::new(&names(6), 6).unwrap();
        assert_eq!(p.legs, (1..=6).map(|l| vec![l]).collect::<Vec<_>>());
        assert!(p.check(2000.0).is_ok());
        let p = BusPlan::new(&names(3), 6).unwrap();
        assert_eq!(p.legs, [vec![1, 2], vec![3, 4], vec![5, 6]]);
        assert_eq!(p.bus_of(4), 1);
        let p = BusPlan::new(&names(4), 6).unwrap();
        assert_eq!(p.legs, [vec![1, 2], vec![3, 4], vec![5, 6], vec![]]);
        assert!(BusPlan::new(&names(7), 6).unwrap_err().contains("vcan6"));
    }

    #[test]
    fn an_overloaded_bus_is_refused_naming_it_and_its_load() {
        let e = BusPlan::new(&names(1), 6)
            .unwrap()
            .check(2000.0)
            .unwrap_err();
        assert!(
            e.starts_with("bus vcan0 would carry legs 1-6 of the hil profile at 2000 Hz: "),
            "{e}"
        );
        assert!(
            e.contains("% worst-case load of 1000 kbit/s (limit 75 %)"),
            "{e}"
        );
        assert!(e.contains("can:vcan0,vcan1,vcan2,vcan3,vcan4,vcan5"), "{e}");
        let e = BusPlan::new(&names(3), 6)
            .unwrap()
            .check(2000.0)
            .unwrap_err();
        assert!(
            e.contains("legs 1-2 of the hil profile at 2000 Hz: 11"),
            "{e}"
        );
    }

    #[test]
    fn broadcasts_cross_every_bus_and_leg_frames_their_own() {
        use protocol::{Message, SyncRepr};
        let p = BusPlan::new(&names(6), 6).unwrap();
        let sync = Message::Sync(SyncRepr::for_tick(3)).emit(0).unwrap();
        assert_eq!(p.buses_of(&sync), 0..6);
        let hb = CanFrame::new(0x704, &[5]).unwrap();
        assert_eq!(p.buses_of(&hb), 3..4);
        assert_eq!(leg_list(&[1, 3, 5]), "1,3,5");
    }
}
