//! Every joint a CiA 402 drive on CANopen (`bus.profile = "cia402"`,
//! docs/CIA402.md): leg n's hip is node 2n - 1 and its knee node 2n, each
//! with its own object dictionary ([`od`], listed once), SDO server
//! ([`sdo`]), NMT and power state machine, PDOs and loops ([`drive`]); the
//! EDS is written from the dictionary ([`eds`]). The wire's frames are
//! `protocol::canopen`.
//!
//! A tick of the plant is the master's SYNC cycle. It opens with the
//! frames the drives owe (boot-up, heartbeats, EMCY); SDO requests and NMT
//! commands are served at once, whenever they come; RPDOs wait for the
//! SYNC (an event-driven one, transmission type 254 or 255, takes effect
//! at once). In lockstep the tick closes at the master's SYNC: the RPDOs
//! that came before it take effect, the TPDOs answer it with the values
//! sampled at the tick's start, and the plant advances one cycle, the
//! drives' loops running at the plant rate. A drive in operation enabled
//! expects at every SYNC each synchronous RPDO it has had there: one not
//! in yet is waited for (a master whose SYNC and RPDOs go out from two
//! threads still gets a deterministic run) until the tick's wait runs out
//! (`run.lockstep_timeout_s`, or `run.command_timeout_s` with faults
//! injected); then the drive goes on with its last values and the miss
//! is a problem, `rpdo_missing`.

pub mod drive;
pub mod eds;
pub mod od;
pub mod sdo;

use super::traffic::{NodeIds, Traffic, MAX_NODES};
use super::{BusProfile, LegCommand, Profile, Record, Reported};
use drive::Drive;
use plant::Plant;
use protocol::canopen as co;
use protocol::CanFrame;

/// `bus.profile = "cia402"`.
pub const PROFILE: Profile = Profile {
    name: "cia402",
    new: |legs, s| {
        let rate = legs.first().map_or(1.0, |c| f64::from(c.control_rate_hz));
        Box::new(Cia402::new(legs.len(), rate, s.cia402_ids))
    },
    traffic: TRAFFIC,
};

/// The drives' frames on a layout: a frame's node is its COB-ID's low 7
/// bits, its joint the node's place in `bus.cia402_ids` (NMT, SYNC and a
/// node no joint has go to every bus); per joint and cycle the default
/// PDOs, RPDO1 (4 bytes) and TPDO1 (6), and one SYNC.
pub const TRAFFIC: Traffic = Traffic {
    profile: "cia402",
    leg_of: |f, ids| {
        let id = f.raw_id();
        let node = id & 0x7F;
        if id <= co::SYNC || id > 0x7FF {
            return None;
        }
        ids.node(node, MAX_NODES).map(|j| (j / 2 + 1) as u8)
    },
    ids: NodeIds::NONE,
    load: |legs, cycle_hz, bitrate_bps| co::load(2 * u32::from(legs), cycle_hz, bitrate_bps),
    buses: |_| 1,
    // Per joint an RPDO (4 bytes) and a TPDO (6), and a SYNC.
    log_bytes_per_cycle: |legs| 2.0 * f64::from(legs) * (29.0 + 33.0) + 21.0,
    is_command: |f| f.raw_id() == co::SYNC,
    // Tick 0 is the master's set-up (NMT, SDO, the state machine).
    opens_walk: |k, _| k > 0,
    one_sender: true,
};

/// The plant's end: the drives.
pub struct Cia402 {
    drives: Vec<Drive>,
    /// The master's cycle [s].
    cycle_s: f64,
    /// A heartbeat of each drive's consumed node came this tick.
    heard: Vec<bool>,
    /// Each drive's last fault reported (to report a change once).
    reported: Vec<Option<drive::Fault>>,
    /// This tick's SYNC came.
    synced: bool,
    /// Drives waiting at this tick's SYNC for an RPDO.
    held: Vec<bool>,
    /// Each drive's SYNCs without an expected RPDO, and its entry in the
    /// record's problems.
    missed: Vec<(u32, Option<usize>)>,
    /// Frames that came after this tick's SYNC: the next tick's, taken as
    /// it opens.
    after_sync: Vec<CanFrame>,
}

impl Cia402 {
    /// The drives of `legs` legs on node-IDs `ids` (none: 1, 2, ...), at a
    /// master cycle of `cycle_hz`.
    pub fn new(legs: usize, cycle_hz: f64, ids: NodeIds) -> Self {
        let n = 2 * legs;
        Self {
            drives: (0..n).map(|j| Drive::new(ids.id(j) as u8)).collect(),
            cycle_s: 1.0 / cycle_hz.max(1e-9),
            heard: vec![false; n],
            reported: vec![None; n],
            synced: false,
            held: vec![false; n],
            missed: vec![(0, None); n],
            after_sync: Vec::new(),
        }
    }

    /// The drive (0-based) of node `node`.
    fn drive(&self, node: u8) -> Option<usize> {
        self.drives.iter().position(|d| d.node() == node)
    }

    /// A fault a drive raised since the last look, into the record.
    fn report(&mut self, k: u32, rec: &mut Record) {
        for (j, d) in self.drives.iter().enumerate() {
            if d.fault != self.reported[j] {
                self.reported[j] = d.fault;
                match d.fault {
                    Some(f) => rec.state(k, j / 2, "FAULT", f.name(), true),
                    None => rec.state(k, j / 2, d.state.name(), "NONE", false),
                }
            }
        }
    }

    /// Drive `j` answers this tick's SYNC.
    fn sync(&mut self, j: usize, out: &mut Vec<CanFrame>) {
        self.held[j] = false;
        self.drives[j].sync(self.cycle_s, out);
    }

    /// The legs whose drives have both answered this tick's SYNC take
    /// their command.
    fn commands(&mut self, rec: &mut Record) {
        if !self.synced {
            return;
        }
        for leg in 0..rec.legs() {
            if rec.has(leg) || self.held[2 * leg] || self.held[2 * leg + 1] {
                continue;
            }
            let pair = &self.drives[2 * leg..2 * leg + 2];
            let cmd = LegCommand {
                tau: [pair[0].tau, pair[1].tau],
                state: u8::from(pair.iter().any(|d| d.state.powered())),
                ..LegCommand::default()
            };
            rec.command(leg, cmd);
        }
    }
}

impl BusProfile for Cia402 {
    fn open(&mut self, k: u32, plant: &Plant, rec: &mut Record, out: &mut Vec<CanFrame>) {
        for (j, d) in self.drives.iter_mut().enumerate() {
            let (angle, rate) = plant.encoder(j / 2);
            let (p, v) = (angle[j % 2], rate[j % 2]);
            d.sample(p, v);
            let dt = if k > 0 { self.cycle_s } else { 0.0 };
            d.tick(dt, self.heard[j], out);
            self.heard[j] = false;
        }
        self.synced = false;
        // What came after the last tick's SYNC is this tick's (a master
        // whose SYNC has a thread of its own may send on before the plant
        // has stepped), up to and with its SYNC; the rest waits again.
        let carried = std::mem::take(&mut self.after_sync);
        for f in &carried {
            self.take(k, f, rec, out);
        }
        self.report(k, rec);
        for (c, pair) in rec.cmds.iter_mut().zip(self.drives.chunks(2)) {
            c.tau = [pair[0].tau, pair[1].tau];
        }
    }

    fn take(&mut self, k: u32, frame: &CanFrame, rec: &mut Record, out: &mut Vec<CanFrame>) {
        let id = frame.raw_id();
        let node = (id & 0x7F) as u8;
        // After the SYNC, only the RPDO a waiting drive lacks is this
        // tick's, and while one waits SDO and NMT are served at once (the
        // master may wait for an answer before it sends that RPDO).
        let waiting = self.held.iter().any(|&h| h);
        let awaited = || {
            self.drives
                .iter()
                .zip(&self.held)
                .any(|(d, &h)| h && d.missing_rpdo().is_some_and(|r| d.rpdo_of(id) == Some(r)))
        };
        let service = co::parse_nmt(frame).is_some() || id & !0x7F == co::SDO_RX;
        if self.synced && !awaited() && !(waiting && service) {
            self.after_sync.push(*frame);
            return;
        }
        if let Some((cmd, node)) = co::parse_nmt(frame) {
            for d in self.drives.iter_mut() {
                if node == 0 || d.node() == node {
                    d.nmt(cmd);
                    out.append(&mut d.outbox);
                }
            }
            return;
        }
        if id == co::SYNC {
            self.synced = true;
            for j in 0..self.drives.len() {
                if self.drives[j].missing_rpdo().is_some() {
                    self.held[j] = true;
                } else {
                    self.sync(j, out);
                }
            }
            self.commands(rec);
            self.report(k, rec);
            return;
        }
        match (id & !0x7F, self.drive(node)) {
            (co::SDO_RX, Some(j)) => match self.drives[j].sdo(frame.payload()) {
                Some(answer) => out.push(answer),
                None if frame.len() != 8 => rec.reject(),
                None => {}
            },
            (co::HEARTBEAT, _) => {
                for (j, d) in self.drives.iter().enumerate() {
                    if d.consumes() == Some(node) {
                        self.heard[j] = true;
                    }
                }
            }
            _ => {
                let hit =
                    (0..self.drives.len()).find_map(|j| self.drives[j].rpdo_of(id).map(|r| (j, r)));
                match hit {
                    Some((j, r)) if self.drives[j].rpdo(r, frame.payload()) => {
                        out.append(&mut self.drives[j].outbox);
                        // The RPDO a drive waited for at this tick's SYNC.
                        if self.held[j] && self.drives[j].missing_rpdo().is_none() {
                            self.sync(j, out);
                            self.commands(rec);
                        }
                    }
                    _ => rec.reject(),
                }
            }
        }
        self.report(k, rec);
    }

    fn is_command(&self, frame: &CanFrame) -> bool {
        frame.raw_id() == co::SYNC
    }

    fn expire(&mut self, k: u32, rec: &mut Record, out: &mut Vec<CanFrame>) -> bool {
        if !self.synced {
            return false;
        }
        for j in 0..self.drives.len() {
            if !self.held[j] {
                continue;
            }
            let r = self.drives[j].missing_rpdo().unwrap_or(0);
            let node = self.drives[j].node();
            let (n, slot) = &mut self.missed[j];
            *n += 1;
            let message = format!(
                "node {node} (leg {}): RPDO{} missing at {n} SYNC(s), the first at tick {{first}}; the drive went on with its last values",
                j / 2 + 1,
                r + 1
            );
            match *slot {
                Some(i) => {
                    let p = &mut rec.reported[i];
                    p.message = message.replace("{first}", &p.tick.to_string());
                }
                None => {
                    *slot = Some(rec.reported.len());
                    rec.reported.push(Reported {
                        kind: "rpdo_missing",
                        tick: k,
                        leg: Some((j / 2 + 1) as u8),
                        message: message.replace("{first}", &k.to_string()),
                    });
                }
            }
            self.sync(j, out);
        }
        self.commands(rec);
        self.report(k, rec);
        true
    }

    fn inner_loop(&self) -> bool {
        true
    }

    fn torque(&mut self, leg: usize, plant: &Plant) -> Option<[f64; 2]> {
        let dt = plant.model().dt();
        let (angle, rate) = plant.encoder(leg);
        let mut tau = [0.0; 2];
        for (k, t) in tau.iter_mut().enumerate() {
            *t = self.drives[2 * leg + k].torque(angle[k], rate[k], dt);
        }
        Some(tau)
    }

    fn actuator_columns(&self) -> Vec<String> {
        let names = ["nmt", "state", "mode", "statusword", "p", "v", "t"];
        (1..=self.drives.len())
            .flat_map(|j| names.iter().map(move |n| format!("joint{j}_{n}")))
            .collect()
    }

    fn actuator_row(&self, out: &mut Vec<f64>) {
        for d in &self.drives {
            out.push(f64::from(d.nmt as u8));
            out.push(f64::from(d.state.statusword_bits()));
            out.push(d.od.get(0x6061, 0) as f64);
            out.push(d.od.get(0x6041, 0) as f64);
            out.extend([0x6064, 0x606C, 0x6077].map(|i| d.od.get(i, 0) as f64));
        }
    }
}
