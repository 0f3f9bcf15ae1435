//! Bus layouts: which leg's frames go on which CAN interface, and the
//! load each bus then carries (`--transport can:IF1,IF2,...`).
//!
//! The legs are spread over the interfaces in order, as evenly as the
//! count allows: with `m` interfaces and `n` legs, `ceil(n / m)` legs per
//! bus, leg `l` on bus `(l - 1) / ceil(n / m)` (six legs on six interfaces:
//! one each; on three: legs 1-2, 3-4, 5-6). The plant's broadcasts (Sync,
//! Clock) go on every bus. A layout whose worst-case load on some bus
//! reaches [`protocol::budget::LOAD_LIMIT`] is refused before the run.

pub use crate::bus::traffic::Traffic;
use crate::bus::traffic::HIL;
use protocol::budget::{budget, BudgetReport, BusLayout, LOAD_LIMIT};
use protocol::CanFrame;

/// The legs of each interface.
#[derive(Debug, Clone)]
pub struct BusPlan {
    /// The interface names, bus by bus.
    pub ifaces: Vec<String>,
    /// The legs (1-based) on each bus.
    pub legs: Vec<Vec<u8>>,
    /// Whose frames they carry.
    pub traffic: Traffic,
    /// Every bus's bit rate [bit/s] (`bus.bitrate_bps`).
    pub bitrate_bps: u32,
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
            bitrate_bps: BusLayout::default().bitrate_bps,
        })
    }

    /// One interface carrying every leg.
    pub fn single(iface: &str, n_legs: u8) -> Self {
        Self {
            ifaces: vec![iface.to_string()],
            legs: vec![(1..=n_legs).collect()],
            traffic: HIL,
            bitrate_bps: BusLayout::default().bitrate_bps,
        }
    }

    /// The same layout with every bus at `bitrate_bps` [bit/s].
    pub fn at_bitrate(self, bitrate_bps: u32) -> Self {
        Self {
            bitrate_bps,
            ..self
        }
    }

    /// The default layout of `traffic` for `n_legs` legs on a link that is
    /// not `can:IF1,...` (in-process, serial, QEMU): `traffic.buses` buses
    /// named can0, can1, ..., the layout `hil budget` shows; bus.log
    /// follows it.
    pub fn default_for(traffic: Traffic, n_legs: u8) -> Self {
        let m = (traffic.buses)(n_legs).clamp(1, usize::from(n_legs.max(1)));
        let ifaces: Vec<String> = (0..m).map(|i| format!("can{i}")).collect();
        Self::new(&ifaces, n_legs)
            .unwrap_or_else(|_| Self::single("can0", n_legs))
            .carrying(traffic)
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

    /// The worst-case budget of each bus at the protocol's default rates
    /// and this layout's bit rate.
    pub fn budgets(&self) -> Vec<BudgetReport> {
        self.legs
            .iter()
            .map(|l| {
                budget(&BusLayout {
                    legs_per_bus: l.len() as u8,
                    bitrate_bps: self.bitrate_bps,
                    ..BusLayout::default()
                })
            })
            .collect()
    }

    /// The worst-case load of each bus at a cycle of `cycle_hz`.
    pub fn loads(&self, cycle_hz: f64) -> Vec<f64> {
        self.legs
            .iter()
            .map(|l| (self.traffic.load)(l.len() as u8, cycle_hz, self.bitrate_bps))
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
                    self.bitrate_bps / 1000,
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

    #[test]
    fn mit_frames_go_on_their_joints_bus() {
        use crate::bus::traffic::NodeIds;
        let p = BusPlan::new(&names(6), 6)
            .unwrap()
            .carrying(crate::bus::mit::TRAFFIC);
        // Joint 5 is leg 3's hip: its command and its reply (first byte 5).
        let cmd = CanFrame::new(5, &[0; 8]).unwrap();
        let reply = CanFrame::new(0, &[5, 0, 0, 0, 0, 0]).unwrap();
        assert_eq!((p.buses_of(&cmd), p.buses_of(&reply)), (2..3, 2..3));
        // A joint no leg has: every bus, as a frame naming no leg.
        assert_eq!(p.buses_of(&CanFrame::new(40, &[0; 8]).unwrap()), 0..6);
        let ids: Vec<u16> = (0..12).map(|j| 100 + j).collect();
        let p = p.carrying(crate::bus::mit::TRAFFIC.with_ids(NodeIds::new(&ids).unwrap()));
        let cmd = CanFrame::new(111, &[0; 8]).unwrap();
        let reply = CanFrame::new(0, &[111, 0, 0, 0, 0, 0]).unwrap();
        assert_eq!((p.buses_of(&cmd), p.buses_of(&reply)), (5..6, 5..6));
    }
}
