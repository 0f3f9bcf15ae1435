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

use super::{BusProfile, LegCommand, Profile, Record, Settings};
use crate::transport::layout::Traffic;
use plant::{EncoderSide, Plant};
use protocol::mit::{self, Ranges, Request, SetPoint, State};
use protocol::CanFrame;

/// `bus.profile = "mit"`.
pub const PROFILE: Profile = Profile {
    name: "mit",
    new: |legs, s| Box::new(Mit::new(legs.len(), s)),
    traffic: TRAFFIC,
};

/// The actuators' frames on a layout: a command's leg is its joint's
/// (the identifier), a reply's the joint in its first byte; every joint
/// costs a command and a reply per master cycle.
pub const TRAFFIC: Traffic = Traffic {
    profile: "mit",
    leg_of: |f| {
        let joint = match f.payload() {
            [id, _, _, _, _, _] => *id,
            _ => u8::try_from(f.raw_id()).ok()?,
        };
        joint.checked_add(1).map(|j| j / 2).filter(|&l| l > 0)
    },
    load: |legs, cycle_hz| mit::load(2 * u32::from(legs), cycle_hz, BUS_BITRATE_BPS),
};

/// The bit rate the layout's loads are reckoned at [bit/s].
pub const BUS_BITRATE_BPS: u32 = 1_000_000;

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
}

/// The plant's end: the actuators.
pub struct Mit {
    ranges: Ranges,
    master: u16,
    joints: Vec<Joint>,
    encoder: Option<EncoderSide>,
}

impl Mit {
    /// The actuators of `legs` legs.
    pub fn new(legs: usize, s: &Settings) -> Self {
        Self {
            ranges: s.mit_ranges,
            master: s.mit_master_id,
            joints: vec![Joint::default(); 2 * legs],
            encoder: None,
        }
    }

    /// The joint (0-based) that listens on `id`.
    fn joint(&self, id: u16) -> Option<usize> {
        let j = usize::from(id).checked_sub(1)?;
        (j < self.joints.len()).then_some(j)
    }

    /// Joint angle and rate as the actuator's encoder reads them.
    fn sense(&self, plant: &Plant, j: usize) -> (f64, f64) {
        let o = plant.leg(j / 2);
        let k = j % 2;
        match self.encoder {
            Some(EncoderSide::Motor) => (o.encoder[k], o.motor_dot[k]),
            _ => (o.encoder[k], o.theta_dot[k]),
        }
    }
}

impl BusProfile for Mit {
    fn open(&mut self, _k: u32, plant: &Plant, _rec: &mut Record, _out: &mut Vec<CanFrame>) {
        self.encoder.get_or_insert(plant.model().plant.encoder);
        for j in 0..self.joints.len() {
            let (p, v) = self.sense(plant, j);
            let joint = &mut self.joints[j];
            joint.got = false;
            joint.angle = p;
            joint.state = State {
                p: (p - joint.zero) as f32,
                v: v as f32,
                t: joint.tau as f32,
            };
        }
    }

    fn take(&mut self, _k: u32, frame: &CanFrame, rec: &mut Record, out: &mut Vec<CanFrame>) {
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
        let data = mit::reply((j + 1) as u8, &joint.state, &r);
        out.extend(CanFrame::new(self.master, &data).ok());
    }

    fn is_command(&self, frame: &CanFrame) -> bool {
        self.joint(frame.raw_id()).is_some()
            && matches!(mit::parse(frame.payload()), Ok(Request::Command(_)))
    }

    fn inner_loop(&self) -> bool {
        true
    }

    /// `kp (p_des - p) + kd (v_des - v) + t_ff`, clamped to +-T_MAX, for
    /// each joint of `leg` in motor mode with a set point; else 0.
    fn torque(&mut self, leg: usize, plant: &Plant) -> Option<[f64; 2]> {
        let t_max = f64::from(self.ranges.t_max);
        let mut tau = [0.0; 2];
        for (k, t) in tau.iter_mut().enumerate() {
            let j = 2 * leg + k;
            let (p, v) = self.sense(plant, j);
            let joint = &mut self.joints[j];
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
