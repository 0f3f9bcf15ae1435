//! `bus.profile = "dbc"`: the plant's end speaks a user's DBC as the map
//! (docs/DBC.md) binds it. Each tick opens with every message the plant
//! sends (joint angles and rates from the encoders, the feet's force
//! sensors' readings, the tick counter); the tick completes, in lockstep,
//! when every mapped torque command has arrived. A frame of a command
//! message whose length is not the DBC's, an identifier the map does not
//! receive, or a joint's second command in a tick is rejected (counted).

use std::sync::Arc;

use super::map::{Map, Role};
use super::Database;
use crate::bus::traffic::{NodeIds, Traffic};
use crate::bus::{BusProfile, LegCommand, Profile, Record, Saturation};
use plant::Plant;
use protocol::CanFrame;

/// A DBC and its map, checked against each other (`bus.dbc`, `bus.dbc_map`).
#[derive(Debug, Clone, PartialEq)]
pub struct DbcBus {
    /// The DBC.
    pub db: Database,
    /// The map.
    pub map: Map,
}

/// `bus.profile = "dbc"`.
pub const PROFILE: Profile = Profile {
    name: "dbc",
    new: |legs, s| match &s.dbc {
        Some(bus) => Box::new(Dbc::new(bus.clone(), legs)),
        // The configuration refuses the profile without its files.
        None => Box::new(Dbc::new(Arc::new(DbcBus::empty()), legs)),
    },
    traffic: TRAFFIC,
};

/// The DBC's frames on a layout: one bus, every frame on it (the map
/// does not tie a message to one leg); their load is the configuration's
/// check ([`DbcBus::load`]), as `Traffic` holds no map.
pub const TRAFFIC: Traffic = Traffic {
    profile: "dbc",
    leg_of: |_, _| None,
    ids: NodeIds::NONE,
    load: |_, _, _| 0.0,
    buses: |_| 1,
    // Per leg about two 8-byte frames each way.
    log_bytes_per_cycle: |legs| 4.0 * f64::from(legs) * 37.0,
    // Without the map here the fault injector sees no command frames.
    is_command: |_| false,
    opens_walk: |_, _| true,
    one_sender: true,
};

impl DbcBus {
    /// The frames of one cycle: the messages the plant sends and the
    /// commands it receives, each once.
    pub fn frames_per_cycle(&self) -> usize {
        self.map.sends.len() + self.map.receives.len()
    }

    /// One cycle's worst-case bits on the bus, stuff bits and interframe
    /// space included (`protocol::budget::frame_bits_worst`).
    pub fn bits_per_cycle(&self) -> u32 {
        self.map
            .sends
            .iter()
            .chain(&self.map.receives)
            .map(|&i| {
                let m = &self.db.messages[i];
                if m.extended {
                    protocol::budget::frame_bits_worst_ext(m.len)
                } else {
                    protocol::budget::frame_bits_worst(m.len)
                }
            })
            .sum()
    }

    /// The worst-case load (fraction of `bitrate_bps`) of one bus carrying
    /// every frame at a cycle of `cycle_hz`.
    pub fn load(&self, cycle_hz: f64, bitrate_bps: u32) -> f64 {
        f64::from(self.bits_per_cycle()) * cycle_hz / f64::from(bitrate_bps)
    }

    fn empty() -> Self {
        Self {
            db: Database::default(),
            map: Map {
                legs: 0,
                ranges: Default::default(),
                bindings: Vec::new(),
                sends: Vec::new(),
                receives: Vec::new(),
                cycle_hz: None,
            },
        }
    }
}

/// The plant's end of the DBC.
pub struct Dbc {
    bus: Arc<DbcBus>,
    /// Each joint's torque command [N m] (leg-major: leg 1's hip, knee, ...).
    tau: Vec<f64>,
    /// Each joint's command of this tick arrived.
    got: Vec<bool>,
    /// Each leg's actuator limit (`joint.torque_max_nm`, eq. 7) [N m]: a
    /// command beyond it is reported saturated, as the firmware reports its own.
    tau_max: Vec<f64>,
}

impl Dbc {
    /// The plant's end of `bus` for `legs`.
    pub fn new(bus: Arc<DbcBus>, legs: &[controller::config::LegConfig]) -> Self {
        Self {
            bus,
            tau: vec![0.0; 2 * legs.len()],
            got: vec![false; 2 * legs.len()],
            tau_max: legs.iter().map(|c| f64::from(c.torque_max)).collect(),
        }
    }

    /// The receive message (index into the DBC) of `frame`'s identifier.
    fn command_message(&self, frame: &CanFrame) -> Option<usize> {
        let db = &self.bus.db;
        self.bus
            .map
            .receives
            .iter()
            .copied()
            .find(|&i| db.messages[i].is(frame))
    }
}

/// The Saturation's name of a role's value.
fn field(role: Role) -> &'static str {
    match role {
        Role::Angle(_, 0) => "HIP_ANGLE",
        Role::Angle(..) => "KNEE_ANGLE",
        Role::Rate(_, 0) => "HIP_RATE",
        Role::Rate(..) => "KNEE_RATE",
        Role::Force(_, 0) => "FOOT_FORCE_X",
        Role::Force(..) => "FOOT_FORCE_Y",
        Role::Tick => "TICK",
        Role::Torque(..) => "TORQUE",
    }
}

impl BusProfile for Dbc {
    /// Every message the plant sends, its signals from the plant's outputs;
    /// a value beyond its signal's range is sent as the range's end and
    /// counted, one not finite as the signal's offset and flagged.
    fn open(&mut self, k: u32, plant: &Plant, rec: &mut Record, out: &mut Vec<CanFrame>) {
        self.got.iter_mut().for_each(|g| *g = false);
        let bus = &*self.bus;
        for &i in &bus.map.sends {
            let m = &bus.db.messages[i];
            let mut data = [0u8; 8];
            let data = &mut data[..usize::from(m.len)];
            for b in bus.map.bindings.iter().filter(|b| b.msg == i) {
                let s = &m.signals[b.sig];
                let (value, leg) = match b.role {
                    Role::Tick => {
                        // The counter wraps at 2^length (a signal up to 64 bits).
                        let span = s.raw_range().1 + 1;
                        s.put_raw(i128::from(k) % span, data);
                        continue;
                    }
                    Role::Angle(leg, j) if leg < rec.legs() => (plant.encoder(leg).0[j], leg),
                    Role::Rate(leg, j) if leg < rec.legs() => (plant.encoder(leg).1[j], leg),
                    Role::Force(leg, a) if leg < rec.legs() => (rec.force[leg][a], leg),
                    _ => continue,
                };
                if s.encode(value, data) {
                    let node = (leg + 1) as u8;
                    if value.is_finite() {
                        let (lo, hi) = s.range();
                        let limit = value.clamp(lo, hi);
                        let sat = Saturation {
                            tick: k,
                            leg: node,
                            signal: field(b.role),
                            value,
                            limit,
                        };
                        rec.saturated(sat, matches!(b.role, Role::Force(..)));
                    } else {
                        rec.flagged(k, node, field(b.role));
                    }
                }
            }
            out.extend(m.frame(data).ok());
        }
        // The row's torques until the commands come: the ones held.
        for (leg, c) in rec.cmds.iter_mut().enumerate() {
            if 2 * leg + 1 < self.tau.len() {
                c.tau = [self.tau[2 * leg], self.tau[2 * leg + 1]];
            }
        }
    }

    /// A command message: each mapped torque taken, a leg's command once
    /// both its joints' arrived this tick.
    fn take(&mut self, _k: u32, frame: &CanFrame, rec: &mut Record, _out: &mut Vec<CanFrame>) {
        let Some(i) = self.command_message(frame) else {
            rec.reject();
            return;
        };
        let bus = Arc::clone(&self.bus);
        let m = &bus.db.messages[i];
        if frame.payload().len() != usize::from(m.len) {
            rec.reject();
            return;
        }
        let mut fresh = false;
        for b in bus.map.bindings.iter().filter(|b| b.msg == i) {
            let Role::Torque(leg, j) = b.role else {
                continue;
            };
            let slot = 2 * leg + j;
            if slot >= self.got.len() || self.got[slot] {
                continue;
            }
            self.tau[slot] = m.signals[b.sig].decode(frame.payload());
            self.got[slot] = true;
            fresh = true;
            if self.got[2 * leg] && self.got[2 * leg + 1] {
                let tau = [self.tau[2 * leg], self.tau[2 * leg + 1]];
                let max = self.tau_max.get(leg).copied().unwrap_or(f64::INFINITY);
                let cmd = LegCommand {
                    tau,
                    saturated: tau.map(|t| t.abs() > max),
                    state: 1,
                    ..LegCommand::default()
                };
                rec.command(leg, cmd);
            }
        }
        if !fresh {
            // Every joint it carries had its command this tick.
            rec.reject();
        }
    }

    fn is_command(&self, frame: &CanFrame) -> bool {
        self.command_message(frame).is_some()
    }
}
