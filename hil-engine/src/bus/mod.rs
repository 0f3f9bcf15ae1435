//! The plant's node on the bus, behind one seam: a [`BusProfile`] turns the
//! plant's outputs into the frames that open a tick and the frames that
//! come back into the legs' joint torque commands; the engine keeps what
//! every profile reports in one [`Record`] (commands, faults, counters).
//!
//! A profile is one module and one registration: [`PROFILES`] for the ones
//! `bus.profile` names, [`crate::run::RunOptions::bus_profile`] for a
//! program's own (hil-engine/tests/bus_profile.rs adds a toy one).
//! [`hexapod`] (`hil`), this project's protocol (`protocol/`), is the
//! first; [`mit`] makes every joint an MIT-mode actuator.

pub mod cia402;
pub mod dbc;
pub mod hexapod;
pub mod mit;
pub mod sensor;
pub mod traffic;

use controller::config::LegConfig;
use plant::Plant;
use protocol::CanFrame;

/// A leg's command as decoded from the bus for one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegCommand {
    /// Joint torque commands [N m] (hip, knee), as quantised on the bus.
    pub tau: [f64; 2],
    /// The controller reported clamping its demand (hip, knee).
    pub saturated: [bool; 2],
    /// Controller state code (0 configured, 1 running, 2 faulted).
    pub state: u8,
    /// Fault code (0 none).
    pub fault: u8,
    /// The command for this tick did not arrive (the plant held the last one).
    pub missing: bool,
}

/// A fault or state change a leg reported, with the tick it was seen.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultEvent {
    /// The tick it happened: for a fault, the tick the leg reported in its
    /// Status frame; otherwise the tick in which the plant saw it.
    pub tick: u32,
    /// The tick in which the plant first saw it.
    pub seen: u32,
    /// The leg (1-based).
    pub leg: u8,
    /// The state reported.
    pub state: &'static str,
    /// The fault reported.
    pub fault: &'static str,
    /// True when the leg reported a fault (not just a state change).
    pub is_fault: bool,
}

/// Counters of the plant's receive side.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlantNodeStats {
    /// Command frames used.
    pub commands: u64,
    /// Frames rejected: stale or duplicate commands, malformed frames.
    pub rejected: u64,
    /// Status frames received.
    pub status_frames: u64,
    /// Heartbeats received.
    pub heartbeats: u64,
    /// Accepted ConfigAck frames repeated after the handshake (a leg that
    /// answered a configuration the plant sent again meanwhile).
    pub repeated_acks: u64,
    /// Sensor values sent flagged "not available" (not finite).
    pub flagged_sensor_values: u64,
    /// Sensor values beyond their field's range, sent as the range's end.
    pub saturated_sensor_values: u64,
}

/// Saturated sensor values listed with their tick (the first ones).
pub const SATURATIONS_LISTED: usize = 32;

/// A sensor value beyond its field's range, sent saturated.
#[derive(Debug, Clone, PartialEq)]
pub struct Saturation {
    /// The tick.
    pub tick: u32,
    /// The leg (1-based).
    pub leg: u8,
    /// The field (`FY`, `THETA1`, ...).
    pub signal: &'static str,
    /// The plant's value [N or rad].
    pub value: f64,
    /// The value sent, the field's end [N or rad].
    pub limit: f64,
}

/// How long the plant waits for acknowledgements before it sends the
/// configuration again to the legs that have not answered. A node that
/// boots (or a `hil controller` that opens its CAN socket) after the first
/// send still gets configured. The run's handshake (`walk::configure`) and
/// the DBC gateway's (`transport::gateway`) both.
pub const CONFIG_RETRY: std::time::Duration = std::time::Duration::from_millis(250);

/// A frame's answer to the handshake ([`BusProfile::ack`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Ack {
    /// The leg (1-based) took its configuration.
    Accepted(u8),
    /// The set arrived incomplete or garbled: it is sent again.
    Retry,
    /// The leg refused it, in words; the run fails.
    Refused(String),
}

/// The plant side of a bus protocol. The engine calls [`BusProfile::open`]
/// once per tick, [`BusProfile::take`] for every frame received in it, and
/// applies what the profile put in [`Record::cmds`].
pub trait BusProfile {
    /// The frames that open tick `k`, from the plant's outputs (the legs'
    /// sensor readings); a value the frame cannot carry is reported in `rec`.
    fn open(&mut self, k: u32, plant: &Plant, rec: &mut Record, out: &mut Vec<CanFrame>);
    /// Takes one frame received during tick `k`: a command goes to
    /// [`Record::command`], anything else it cannot use to [`Record::reject`];
    /// a frame that asks for an answer (an actuator's reply) has it in `out`,
    /// sent at once.
    fn take(&mut self, k: u32, frame: &CanFrame, rec: &mut Record, out: &mut Vec<CanFrame>);
    /// Whether `frame` carries a command (read after its tick's deadline it
    /// is logged, not applied).
    fn is_command(&self, frame: &CanFrame) -> bool;
    /// The handshake's frames for `legs` before tick 0 (`after` None) and
    /// after a leg announced a boot at tick `after`; empty: no handshake.
    fn configure(&self, _after: Option<u32>, _legs: &[LegConfig]) -> Result<Vec<CanFrame>, String> {
        Ok(Vec::new())
    }
    /// A received frame as an answer to the handshake, or None.
    fn ack(&self, _legs: &[LegConfig], _frame: &CanFrame) -> Option<Ack> {
        None
    }
    /// Whether the profile's actuators run a loop of their own at the plant
    /// rate ([`BusProfile::torque`]); if not, a tick's command is held.
    fn inner_loop(&self) -> bool {
        false
    }
    /// The joint torques [N m] (hip, knee) the actuators of leg `leg`
    /// (0-based) apply for the next plant step, from the plant's state now.
    fn torque(&mut self, _leg: usize, _plant: &Plant) -> Option<[f64; 2]> {
        None
    }
    /// The columns of `actuators.csv` (empty: no actuators of its own, no file).
    fn actuator_columns(&self) -> Vec<String> {
        Vec::new()
    }
    /// This tick's row of `actuators.csv`, a value per column (NaN: empty).
    fn actuator_row(&self, _out: &mut Vec<f64>) {}
    /// Tick `k`'s wait for its commands ran out with some missing: the
    /// profile may close the tick itself (true; its frames in `out`), as
    /// a drive goes on without a late RPDO; false: the engine's handling
    /// of a missing command applies.
    fn expire(&mut self, _k: u32, _rec: &mut Record, _out: &mut Vec<CanFrame>) -> bool {
        false
    }
}

/// The profiles' own settings (`[bus]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The MIT actuators' ranges (`bus.mit_*_max`).
    pub mit_ranges: protocol::mit::Ranges,
    /// The identifier the MIT actuators reply on (`bus.mit_master_id`).
    pub mit_master_id: u16,
    /// Without a command for this long an MIT actuator applies
    /// `mit_on_timeout` (`bus.mit_timeout_s`) [s]; 0: never.
    pub mit_timeout_s: f64,
    /// What it then does (`bus.mit_on_timeout`).
    pub mit_on_timeout: mit::OnTimeout,
    /// Its damping under `damp` (`bus.mit_damp_kd`) [N m s/rad].
    pub mit_damp_kd: f32,
    /// Each joint's CAN identifier (`bus.mit_ids`; none: leg n's hip 2n - 1, knee 2n).
    pub mit_ids: traffic::NodeIds,
    /// Each joint's CANopen node-ID (`bus.cia402_ids`; none: leg n's hip
    /// 2n - 1, knee 2n).
    pub cia402_ids: traffic::NodeIds,
    /// The DBC and its map of `bus.profile = "dbc"` (`bus.dbc`, `bus.dbc_map`).
    pub dbc: Option<std::sync::Arc<dbc::DbcBus>>,
}

impl Settings {
    /// The identifiers of profile `name`'s nodes (`bus.mit_ids`,
    /// `bus.cia402_ids`; none for the others).
    pub fn node_ids(&self, name: &str) -> traffic::NodeIds {
        match name {
            "mit" => self.mit_ids,
            "cia402" => self.cia402_ids,
            _ => traffic::NodeIds::NONE,
        }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            mit_ranges: mit::RANGES,
            mit_master_id: 0,
            mit_timeout_s: 0.0,
            mit_on_timeout: mit::OnTimeout::Zero,
            mit_damp_kd: 20.0,
            mit_ids: traffic::NodeIds::NONE,
            cia402_ids: traffic::NodeIds::NONE,
            dbc: None,
        }
    }
}

/// A bus profile as `bus.profile` names it.
#[derive(Clone, Copy)]
pub struct Profile {
    /// Its name (`bus.profile`).
    pub name: &'static str,
    /// The plant's end for a run of these legs.
    pub new: fn(&[LegConfig], &Settings) -> Box<dyn BusProfile>,
    /// Its frames on a bus layout: their legs, a bus's load.
    pub traffic: traffic::Traffic,
}

impl std::fmt::Debug for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

/// The profiles `bus.profile` may name (the first is the default).
pub const PROFILES: [Profile; 4] = [
    hexapod::PROFILE,
    mit::PROFILE,
    dbc::profile::PROFILE,
    cia402::PROFILE,
];

/// Their names, in [`PROFILES`]' order.
pub const NAMES: [&str; PROFILES.len()] = {
    let mut names = [""; PROFILES.len()];
    let mut i = 0;
    while i < PROFILES.len() {
        names[i] = PROFILES[i].name;
        i += 1;
    }
    names
};

/// The profile named `name`.
pub fn by_name(name: &str) -> Option<&'static Profile> {
    PROFILES.iter().find(|p| p.name == name)
}

/// What the plant's end saw and sent in a run, whatever the profile: the
/// tick's commands, the legs' reported states, the counters.
pub struct Record {
    n: usize,
    /// This tick's commands (one slot per leg).
    pub cmds: Vec<LegCommand>,
    got: Vec<bool>,
    /// Each leg's last state, fault, and whether that is a fault (every
    /// leg starts INIT with no fault, CiA 301's first state).
    last_state: Vec<(&'static str, &'static str, bool)>,
    /// Fault and state changes seen so far.
    pub events: Vec<FaultEvent>,
    /// Counters.
    pub stats: PlantNodeStats,
    /// Legs (1-based) that announced a boot and must be configured again.
    pub needs_config: Vec<u8>,
    /// The first sensor values sent saturated.
    pub saturations: Vec<Saturation>,
    /// The first value sent as "not available": tick, leg, field.
    pub first_flagged: Option<(u32, u8, &'static str)>,
    /// Re-configurations: (tick sent, leg, tick acknowledged).
    pub reconfigured: Vec<(u32, u8, Option<u32>)>,
    /// The largest magnitude of a force sent saturated [N] (0: none).
    pub largest_saturated_force_n: f64,
    /// Faults a leg dated before the plant heard them, not yet taken by
    /// the rows ([`Record::take_dated`]).
    dated: Vec<Dated>,
    /// Each foot's force sensor reading for this tick's Sensor frame [N]
    /// ([`sensor::ForceSensor::read`]).
    pub force: Vec<[f64; 2]>,
    /// What a profile found wrong that no field above says (an RPDO
    /// missing at a SYNC), for summary.json's problems.
    pub reported: Vec<Reported>,
}

/// A problem a profile found: its kind (`summary::PROBLEM_KINDS`), the
/// first tick, the leg (1-based) if one, in words.
#[derive(Debug, Clone, PartialEq)]
pub struct Reported {
    /// Its kind, e.g. `rpdo_missing`.
    pub kind: &'static str,
    /// The first tick it was seen.
    pub tick: u32,
    /// The leg (1-based), if one.
    pub leg: Option<u8>,
    /// What happened, in words.
    pub message: String,
}

/// A fault a leg dated before the plant heard of it: the leg's state and
/// fault codes held from `tick` on, though the plant heard them at `seen`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dated {
    /// The leg (0-based).
    pub idx: usize,
    /// The tick the leg says the fault happened.
    pub tick: u32,
    /// The tick the plant heard of it.
    pub seen: u32,
    /// The state code the leg reported (as ticks.csv writes it).
    pub state: u8,
    /// The fault code the leg reported.
    pub fault: u8,
}

impl Record {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            cmds: vec![LegCommand::default(); n],
            got: vec![false; n],
            last_state: vec![("INIT", "NONE", false); n],
            events: Vec::new(),
            stats: PlantNodeStats::default(),
            needs_config: Vec::new(),
            saturations: Vec::new(),
            first_flagged: None,
            reconfigured: Vec::new(),
            largest_saturated_force_n: 0.0,
            dated: Vec::new(),
            force: vec![[0.0; 2]; n],
            reported: Vec::new(),
        }
    }

    /// Whether leg `idx`'s (0-based) command for this tick was taken.
    pub fn has(&self, idx: usize) -> bool {
        self.got.get(idx).copied().unwrap_or(false)
    }

    /// Legs served.
    pub fn legs(&self) -> usize {
        self.n
    }

    /// Leg `idx`'s (0-based) command for this tick; false, and counted as
    /// rejected, when the leg's command for this tick was taken already.
    pub fn command(&mut self, idx: usize, cmd: LegCommand) -> bool {
        if idx >= self.n || self.got[idx] {
            self.stats.rejected += 1;
            return false;
        }
        self.got[idx] = true;
        self.stats.commands += 1;
        self.cmds[idx] = LegCommand {
            missing: false,
            ..cmd
        };
        true
    }

    /// The last command of leg `idx` (0-based), held or received.
    pub fn last(&self, idx: usize) -> LegCommand {
        self.cmds[idx]
    }

    /// A frame the profile could not use.
    pub fn reject(&mut self) {
        self.stats.rejected += 1;
    }

    /// Leg `idx` (0-based) reports `state` and `fault` at tick `k`: a
    /// change is an event (a fault when `is_fault`).
    pub fn state(
        &mut self,
        k: u32,
        idx: usize,
        state: &'static str,
        fault: &'static str,
        is_fault: bool,
    ) {
        if idx < self.n && self.last_state[idx] != (state, fault, is_fault) {
            self.last_state[idx] = (state, fault, is_fault);
            self.events.push(FaultEvent {
                tick: k,
                seen: k,
                leg: (idx + 1) as u8,
                state,
                fault,
                is_fault,
            });
        }
    }

    /// Leg `leg` (1-based) says its last fault, reported with the codes
    /// `state` and `fault`, happened at `tick` (it may have happened while
    /// the plant could not hear it).
    pub fn fault_dated(&mut self, leg: u8, tick: u32, state: u8, fault: u8) {
        if let Some(ev) = self.events.iter_mut().rev().find(|e| e.leg == leg) {
            if ev.is_fault && tick < ev.tick {
                ev.tick = tick;
                self.dated.push(Dated {
                    idx: usize::from(leg).saturating_sub(1),
                    tick,
                    seen: ev.seen,
                    state,
                    fault,
                });
            }
        }
    }

    /// The faults dated earlier than heard since the last call.
    pub fn take_dated(&mut self) -> std::vec::Drain<'_, Dated> {
        self.dated.drain(..)
    }

    /// A value of leg `leg` (1-based) beyond its field, sent as `limit`.
    pub fn saturated(&mut self, s: Saturation, is_force: bool) {
        self.stats.saturated_sensor_values += 1;
        if is_force {
            self.largest_saturated_force_n = self.largest_saturated_force_n.max(s.value.abs());
        }
        if self.saturations.len() < SATURATIONS_LISTED {
            self.saturations.push(s);
        }
    }

    /// A value of leg `leg` (1-based) sent as "not available".
    pub fn flagged(&mut self, k: u32, leg: u8, signal: &'static str) {
        self.stats.flagged_sensor_values += 1;
        if self.first_flagged.is_none() {
            self.first_flagged = Some((k, leg, signal));
        }
    }

    /// Leg `leg` (1-based) announced a boot at tick `k`: it is configured
    /// again, and its state is the first one (INIT, no fault).
    pub fn booted(&mut self, k: u32, leg: u8) {
        let idx = usize::from(leg).wrapping_sub(1);
        if idx < self.n && !self.needs_config.contains(&leg) {
            self.state(k, idx, "INIT", "NONE", false);
            self.needs_config.push(leg);
        }
    }

    /// Leg `leg` acknowledged its re-configuration at tick `k`; false when
    /// none was pending.
    pub fn reconfigured(&mut self, k: u32, leg: u8) -> bool {
        match self
            .reconfigured
            .iter_mut()
            .rev()
            .find(|(_, l, done)| *l == leg && done.is_none())
        {
            Some(r) => {
                r.2 = Some(k);
                true
            }
            None => false,
        }
    }

    /// A new tick: every leg's command is missing until it arrives.
    pub(crate) fn new_tick(&mut self) {
        for (c, g) in self.cmds.iter_mut().zip(self.got.iter_mut()) {
            *g = false;
            c.missing = true;
        }
    }
}

/// The plant's node on the bus for one run: a profile and its record.
pub struct PlantNode {
    profile: Box<dyn BusProfile>,
    /// What it saw and sent.
    pub rec: Record,
    /// Its frames on a bus layout.
    pub traffic: traffic::Traffic,
    /// The feet's force sensors (the Sensor frame's force).
    pub sensor: sensor::ForceSensor,
}

impl PlantNode {
    /// A node for `n` legs speaking `profile`.
    pub fn new(n: usize, profile: Box<dyn BusProfile>) -> Self {
        Self {
            profile,
            rec: Record::new(n),
            traffic: traffic::HIL,
            sensor: sensor::ForceSensor::new(n, sensor::ForceFilter::Sample, 1.0),
        }
    }

    /// The same node, its feet's forces read through `sensor`.
    pub fn sensing(self, sensor: sensor::ForceSensor) -> Self {
        Self { sensor, ..self }
    }

    /// The same node, its frames routed as `traffic` says.
    pub fn carrying(self, traffic: traffic::Traffic) -> Self {
        Self { traffic, ..self }
    }

    /// The frames that open tick `k`; every leg's command is missing until it arrives.
    pub fn tick_frames(&mut self, k: u32, plant: &Plant, out: &mut Vec<CanFrame>) {
        out.clear();
        self.sensor.read(plant, &mut self.rec.force);
        // Before the profile opens: a profile may take a command carried
        // over from the last tick as it opens this one.
        self.rec.new_tick();
        self.profile.open(k, plant, &mut self.rec, out);
    }

    /// Takes one frame received during tick `k`; its answer, if any, in `out`.
    pub fn on_frame(&mut self, k: u32, frame: &CanFrame, out: &mut Vec<CanFrame>) {
        self.profile.take(k, frame, &mut self.rec, out);
    }

    /// Whether the actuators run a loop of their own ([`BusProfile::inner_loop`]).
    pub fn inner_loop(&self) -> bool {
        self.profile.inner_loop()
    }

    /// The columns of `actuators.csv` ([`BusProfile::actuator_columns`]).
    pub fn actuator_columns(&self) -> Vec<String> {
        self.profile.actuator_columns()
    }

    /// This tick's row of `actuators.csv` ([`BusProfile::actuator_row`]).
    pub fn actuator_row(&self, out: &mut Vec<f64>) {
        self.profile.actuator_row(out)
    }

    /// The torques of leg `leg` for the next plant step ([`BusProfile::torque`]).
    pub fn torque(&mut self, leg: usize, plant: &Plant) -> Option<[f64; 2]> {
        self.profile.torque(leg, plant)
    }

    /// Tick `k`'s wait ran out with commands missing: whether the profile
    /// closed the tick ([`BusProfile::expire`]), its frames in `out`.
    pub fn expire(&mut self, k: u32, out: &mut Vec<CanFrame>) -> bool {
        out.clear();
        self.profile.expire(k, &mut self.rec, out)
    }

    /// Whether `frame` carries a command.
    pub fn is_command(&self, frame: &CanFrame) -> bool {
        self.profile.is_command(frame)
    }

    /// The handshake's frames ([`BusProfile::configure`]).
    pub fn configure(
        &self,
        after: Option<u32>,
        legs: &[LegConfig],
    ) -> Result<Vec<CanFrame>, String> {
        self.profile.configure(after, legs)
    }

    /// A frame as an answer to the handshake ([`BusProfile::ack`]).
    pub fn ack(&self, legs: &[LegConfig], frame: &CanFrame) -> Option<Ack> {
        self.profile.ack(legs, frame)
    }

    /// For legs whose command did not arrive this tick: hold the last
    /// command (`zero = false`) or command zero torque (`zero = true`).
    /// Either way the slot is marked missing in the log.
    /// Actuators with a loop of their own keep to it: their torque is theirs.
    pub fn apply_missing_policy(&mut self, zero: bool) {
        let zero = zero && !self.profile.inner_loop();
        for (c, g) in self.rec.cmds.iter_mut().zip(&self.rec.got) {
            if !*g {
                c.missing = true;
                if zero {
                    c.tau = [0.0; 2];
                }
            }
        }
    }

    /// Legs served.
    pub fn legs(&self) -> usize {
        self.rec.n
    }

    /// Legs whose last reported state is a fault.
    pub fn faulted_legs(&self) -> usize {
        self.rec.last_state.iter().filter(|s| s.2).count()
    }

    /// Legs whose command for this tick arrived.
    pub fn answered(&self) -> usize {
        self.rec.got.iter().filter(|&&g| g).count()
    }

    /// True when any leg's command for this tick arrived.
    pub fn any_command(&self) -> bool {
        self.rec.got.iter().any(|&g| g)
    }

    /// True when every leg's command for this tick arrived.
    pub fn complete(&self) -> bool {
        self.rec.got.iter().all(|&g| g)
    }

    /// Legs (1-based) whose command for this tick is missing.
    pub fn missing_legs(&self) -> Vec<usize> {
        (0..self.rec.n)
            .filter(|&i| !self.rec.got[i])
            .map(|i| i + 1)
            .collect()
    }
}
