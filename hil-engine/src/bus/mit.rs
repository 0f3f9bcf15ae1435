//! Every joint an MIT-mode smart actuator on the bus (`bus.profile =
//! "mit"`, docs/ACTUATORS.md): leg n's hip is node 2n - 1 and its knee node
//! 2n, each listening on its node number as CAN identifier and answering
//! every frame of 8 bytes on `bus.mit_master_id` with its state
//! (`protocol::mit`). In motor mode an actuator applies, at every plant
//! step, `tau = kp (p_des - p) + kd (v_des - v) + t_ff` clamped to +-T_MAX;
//! out of it, no torque. `p` is the joint's encoder angle (`plant.encoder`)
//! less the actuator's zero, `v` its rate.
//!
//! A tick of the plant is the master's cycle: it opens with no frame (the
//! actuators speak only when spoken to), and in lockstep it closes once
//! every joint's command of the cycle arrived (in motor mode or not: a
//! master that leaves a joint disabled still has its cycle). A reply carries the state
//! at the tick's start. What real drives ignore is ignored, answered when
//! they answer it, and counted as a rejected frame: a frame not 8 bytes
//! long, a command out of motor mode, an identifier no joint has.

use super::traffic::{NodeIds, Traffic, MAX_NODES};
use super::{BusProfile, LegCommand, Profile, Record, Settings};
use plant::Plant;
use protocol::mit::{self, Ranges, Request, SetPoint, State};
use protocol::CanFrame;

/// `bus.profile = "mit"`.
pub const PROFILE: Profile = Profile {
    name: "mit",
    new: |legs, s| {
        let rate = legs.first().map_or(1.0, |c| f64::from(c.control_rate_hz));
        Box::new(Mit::new(legs.len(), s, rate))
    },
    traffic: TRAFFIC,
};

/// The actuators' frames on a layout: a command's leg is its joint's
/// (the identifier), a reply's the joint in its first byte; every joint
/// costs a command and a reply per master cycle.
pub const TRAFFIC: Traffic = Traffic {
    profile: "mit",
    leg_of: |f, ids| {
        // A reply names its joint in its first byte, a command by its identifier.
        let id = match f.payload() {
            [id, _, _, _, _, _] => u16::from(*id),
            _ => f.raw_id(),
        };
        ids.node(id, MAX_NODES).map(|j| (j / 2 + 1) as u8)
    },
    ids: NodeIds::NONE,
    load: |legs, cycle_hz, bitrate_bps| mit::load(2 * u32::from(legs), cycle_hz, bitrate_bps),
    // One bus for every joint, as a central computer's single CAN port.
    buses: |_| 1,
    // Per joint: a command (8 bytes) and its reply (6).
    log_bytes_per_cycle: |legs| 2.0 * f64::from(legs) * (37.0 + 33.0),
    is_command: |f| f.raw_id() > 0 && matches!(mit::parse(f.payload()), Ok(Request::Command(_))),
    // No handshake, but tick 0's frames enable and zero the joints: the
    // walk, and fault injection, begin with tick 1.
    opens_walk: |k, _| k > 0,
    one_sender: true,
};

/// The default ranges: the positions and speeds of AK-series drives, the
/// torque limit of Table I's actuators (joint.torque_max_nm, 400 N m) and
/// gains that reach the paper's stiffness.
pub const RANGES: Ranges = Ranges {
    p_max: 12.5,
    v_max: 50.0,
    t_max: 400.0,
    kp_max: 5000.0,
    kd_max: 100.0,
};

/// One actuator.
#[derive(Debug, Clone, Copy, Default)]
struct Joint {
    /// In motor mode.
    enabled: bool,
    /// The encoder angle that reads as zero [rad].
    zero: f64,
    /// The last set point taken in motor mode.
    set: Option<SetPoint>,
    /// Its command of this tick arrived.
    got: bool,
    /// Its encoder angle at the tick's start [rad].
    angle: f64,
    /// Its state at the tick's start (encoder angle less zero, rate, torque).
    state: State,
    /// The torque it applies [N m].
    tau: f64,
    /// A frame of 8 bytes to it arrived this tick (any: a command, enter, exit, zero).
    heard: bool,
    /// Ticks in a row closed without a frame to it.
    silent: u32,
    /// It applied the timeout policy and has heard no command since.
    timed_out: bool,
}

/// What an actuator does when its master falls silent (`bus.mit_on_timeout`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnTimeout {
    /// kp, kd and t_ff zero: no torque (the mini cheetah firmware's).
    Zero,
    /// Its last set point, as if the master had not stopped.
    Hold,
    /// kp zero, v_des zero, kd `bus.mit_damp_kd`: it brakes.
    Damp,
}

impl OnTimeout {
    /// The names `bus.mit_on_timeout` takes, in the enum's order.
    pub const NAMES: [&'static str; 3] = ["zero", "hold", "damp"];

    /// The policy named `name`.
    pub fn by_name(name: &str) -> Option<Self> {
        [Self::Zero, Self::Hold, Self::Damp]
            .into_iter()
            .zip(Self::NAMES)
            .find(|(_, n)| *n == name)
            .map(|(p, _)| p)
    }

    /// The state a timed-out leg reports.
    fn state(self) -> &'static str {
        match self {
            Self::Zero => "TIMEOUT_ZERO",
            Self::Hold => "TIMEOUT_HOLD",
            Self::Damp => "TIMEOUT_DAMP",
        }
    }
}

/// The plant's end: the actuators.
pub struct Mit {
    ranges: Ranges,
    master: u16,
    joints: Vec<Joint>,
    /// Ticks without a command after which an enabled actuator applies
    /// `on_timeout` (0: never).
    timeout_ticks: u32,
    on_timeout: OnTimeout,
    damp_kd: f32,
    /// The joints' identifiers (`bus.mit_ids`).
    ids: NodeIds,
}

impl Mit {
    /// The actuators of `legs` legs, whose master's cycle is `cycle_hz`.
    pub fn new(legs: usize, s: &Settings, cycle_hz: f64) -> Self {
        Self {
            ranges: s.mit_ranges,
            master: s.mit_master_id,
            joints: vec![Joint::default(); 2 * legs],
            // Whole ticks, not one more for a product's rounding (0.05 s x 200 Hz).
            timeout_ticks: (s.mit_timeout_s * cycle_hz - 1e-9).ceil().max(0.0) as u32,
            on_timeout: s.mit_on_timeout,
            damp_kd: s.mit_damp_kd,
            ids: s.mit_ids,
        }
    }

    /// Counts the ticks each enabled joint went without a frame; one
    /// silent for the timeout applies the policy, reported at tick `k`.
    fn watch(&mut self, k: u32, rec: &mut Record) {
        if self.timeout_ticks == 0 {
            return;
        }
        for (j, joint) in self.joints.iter_mut().enumerate() {
            // Any frame resets a drive's timeout, as the firmware's does.
            joint.silent = if joint.heard { 0 } else { joint.silent + 1 };
            if !joint.enabled || joint.timed_out || joint.silent < self.timeout_ticks {
                continue;
            }
            joint.timed_out = true;
            match self.on_timeout {
                OnTimeout::Hold => {}
                OnTimeout::Zero => joint.set = Some(SetPoint::default()),
                OnTimeout::Damp => {
                    joint.set = Some(SetPoint {
                        kd: self.damp_kd,
                        ..SetPoint::default()
                    })
                }
            }
            rec.state(k, j / 2, self.on_timeout.state(), "MASTER_TIMEOUT", true);
        }
    }

    /// The joint (0-based) that listens on `id`.
    fn joint(&self, id: u16) -> Option<usize> {
        self.ids.node(id, self.joints.len())
    }

    /// Joint angle and rate as the actuator's encoder reads them.
    fn sense(plant: &Plant, j: usize) -> (f64, f64) {
        let (angle, rate) = plant.encoder(j / 2);
        (angle[j % 2], rate[j % 2])
    }
}

impl BusProfile for Mit {
    fn open(&mut self, k: u32, plant: &Plant, rec: &mut Record, _out: &mut Vec<CanFrame>) {
        if k > 0 {
            self.watch(k, rec);
        }
        for j in 0..self.joints.len() {
            let (p, v) = Self::sense(plant, j);
            let joint = &mut self.joints[j];
            joint.got = false;
            joint.heard = false;
            joint.angle = p;
            joint.state = State {
                p: (p - joint.zero) as f32,
                v: v as f32,
                t: joint.tau as f32,
            };
        }
        // The row's torques are the actuators' at the tick's start, whether
        // or not the master's command comes.
        for (c, pair) in rec.cmds.iter_mut().zip(self.joints.chunks(2)) {
            c.tau = [pair[0].tau, pair[1].tau];
        }
    }

    fn take(&mut self, k: u32, frame: &CanFrame, rec: &mut Record, out: &mut Vec<CanFrame>) {
        let Some(j) = self.joint(frame.raw_id()) else {
            rec.reject();
            return;
        };
        let Ok(req) = mit::parse(frame.payload()) else {
            // A frame of another length: no answer, as a drive gives none.
            rec.reject();
            return;
        };
        let r = self.ranges;
        let joint = &mut self.joints[j];
        joint.heard = true;
        match req {
            Request::Enter => joint.enabled = true,
            Request::Exit => {
                joint.enabled = false;
                joint.set = None;
            }
            Request::Zero => {
                joint.zero = joint.angle;
                joint.state.p = 0.0;
            }
            Request::Command(c) => {
                // Out of motor mode a command is answered and ignored, as a
                // drive does; it is still the master's word for the cycle.
                if joint.enabled {
                    joint.set = Some(c.set_point(&r));
                    if joint.timed_out {
                        joint.timed_out = false;
                        rec.state(k, j / 2, "RUNNING", "NONE", false);
                    }
                } else {
                    rec.reject();
                }
                if !joint.got {
                    joint.got = true;
                    let leg = j / 2;
                    let pair = &self.joints[2 * leg..2 * leg + 2];
                    if pair.iter().all(|x| x.got) {
                        let cmd = LegCommand {
                            tau: [pair[0].tau, pair[1].tau],
                            state: u8::from(pair.iter().any(|x| x.enabled)),
                            ..LegCommand::default()
                        };
                        rec.command(leg, cmd);
                    }
                }
            }
        }
        let joint = &self.joints[j];
        let data = mit::reply(self.ids.id(j) as u8, &joint.state, &r);
        out.extend(CanFrame::new(self.master, &data).ok());
    }

    fn is_command(&self, frame: &CanFrame) -> bool {
        self.joint(frame.raw_id()).is_some()
            && matches!(mit::parse(frame.payload()), Ok(Request::Command(_)))
    }

    fn inner_loop(&self) -> bool {
        true
    }

    fn actuator_columns(&self) -> Vec<String> {
        let names = [
            "p_des", "v_des", "kp", "kd", "t_ff", "enabled", "p", "v", "t",
        ];
        (1..=self.joints.len())
            .flat_map(|j| names.iter().map(move |n| format!("joint{j}_{n}")))
            .collect()
    }

    fn actuator_row(&self, out: &mut Vec<f64>) {
        for j in &self.joints {
            match j.set {
                Some(s) => out.extend([s.p, s.v, s.kp, s.kd, s.t].map(f64::from)),
                None => out.extend([f64::NAN; 5]),
            }
            out.push(f64::from(u8::from(j.enabled)));
            out.extend([j.state.p, j.state.v, j.state.t].map(f64::from));
        }
    }

    /// `kp (p_des - p) + kd (v_des - v) + t_ff`, clamped to +-T_MAX, for
    /// each joint of `leg` in motor mode with a set point; else 0.
    fn torque(&mut self, leg: usize, plant: &Plant) -> Option<[f64; 2]> {
        let t_max = f64::from(self.ranges.t_max);
        // The leg's sensor once for both joints (this runs at every plant step).
        let (angle, rate) = plant.encoder(leg);
        let mut tau = [0.0; 2];
        for (k, t) in tau.iter_mut().enumerate() {
            let (p, v) = (angle[k], rate[k]);
            let joint = &mut self.joints[2 * leg + k];
            *t = match (joint.enabled, joint.set) {
                (true, Some(s)) => {
                    let e = f64::from(s.p) - (p - joint.zero);
                    let u = f64::from(s.kp) * e
                        + f64::from(s.kd) * (f64::from(s.v) - v)
                        + f64::from(s.t);
                    u.clamp(-t_max, t_max)
                }
                _ => 0.0,
            };
            joint.tau = *t;
        }
        Some(tau)
    }
}
