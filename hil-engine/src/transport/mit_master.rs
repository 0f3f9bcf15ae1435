//! An MIT master in this process: the walk's plan (the firmware's planner
//! and inverse kinematics, eq. 1-4) through the actuators' own PD, as
//! `contrib/actuators/walk.py` does with the client from PyPI. The far end
//! of a [`Port`] for `bus.profile = "mit"`: each cycle it sends every joint
//! `(theta_d - theta_d(0), theta_d_dot, kp, kd, 0)`, after zeroing and
//! enabling them at cycle 0 (the plant starts the robot on the plan, so a
//! joint's zero is its planned angle at tick 0). `hil bench` times the
//! lockstep walk with it; it is no part of a run of `hil plant`.

use super::{LinkError, LinkStats, Port, PortInfo};
use controller::config::LegConfig;
use controller::kinematics::joint_reference;
use controller::trajectory::Planner;
use protocol::mit::{self, Command, Ranges, Request, SetPoint};
use protocol::CanFrame;
use std::time::Instant;

/// The gains walk.py and this master use: kp [N m/rad], kd [N m s/rad].
pub const GAINS: (f32, f32) = (2500.0, 60.0);

/// The master.
pub struct MitMaster {
    ranges: Ranges,
    gains: (f32, f32),
    planners: Vec<(Planner, [f32; 2])>,
    /// Each leg's last reachable reference (angles, rates).
    refs: Vec<([f32; 2], [f32; 2])>,
    zero: Option<Vec<[f32; 2]>>,
    queue: Vec<CanFrame>,
    stats: LinkStats,
    /// Replies received.
    pub replies: u64,
    /// The last tick a cycle was sent for.
    cycled: Option<u32>,
}

impl MitMaster {
    /// A master for the walk of `legs` on actuators of ranges `ranges`
    /// (a run's `cfg.legs` and `cfg.bus.settings.mit_ranges`), with PD
    /// gains `gains` (kp, kd).
    pub fn new(legs: &[LegConfig], ranges: Ranges, gains: (f32, f32)) -> Self {
        Self {
            ranges,
            gains,
            planners: legs
                .iter()
                .map(|c| (Planner::new(c), c.link_lengths))
                .collect(),
            refs: vec![([0.0; 2], [0.0; 2]); legs.len()],
            zero: None,
            queue: Vec::new(),
            stats: LinkStats::default(),
            replies: 0,
            cycled: None,
        }
    }

    fn to(&mut self, joint: usize, data: &[u8]) {
        if let Ok(f) = CanFrame::new(joint as u16 + 1, data) {
            self.queue.push(f);
        }
    }

    /// Cycle `k`'s frames: the plan's references at tick `k`.
    fn cycle(&mut self, k: u32) {
        for (i, (p, links)) in self.planners.iter().enumerate() {
            if let Ok(r) = joint_reference(&p.at_tick(k), *links) {
                self.refs[i] = (r.theta, r.theta_dot);
            }
        }
        let first = self.zero.is_none();
        let zero = self
            .zero
            .get_or_insert_with(|| self.refs.iter().map(|r| r.0).collect())
            .clone();
        let mut frames = Vec::with_capacity(4 * self.refs.len());
        for (i, ((theta, rate), z)) in self.refs.iter().zip(&zero).enumerate() {
            for n in 0..2 {
                let j = 2 * i + n;
                if first {
                    frames.push((j, mit::special(Request::Zero).expect("a special frame")));
                    frames.push((j, mit::special(Request::Enter).expect("a special frame")));
                }
                let s = SetPoint {
                    p: theta[n] - z[n],
                    v: rate[n],
                    kp: self.gains.0,
                    kd: self.gains.1,
                    t: 0.0,
                };
                frames.push((j, Command::from_set_point(&s, &self.ranges).bytes()));
            }
        }
        for (j, data) in frames {
            self.to(j, &data);
        }
    }
}

impl Port for MitMaster {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        if self.cycled.is_none_or(|c| c < tick) {
            // A cycle opens with the tick's first send (the actuators speak
            // only when spoken to; replies may come with it, delayed).
            self.cycled = Some(tick);
            self.cycle(tick);
        }
        for f in frames {
            self.stats.frames_out += 1;
            self.stats.bytes_out += u64::from(f.len());
            self.replies += 1;
        }
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        for f in self.queue.drain(..) {
            self.stats.frames_in += 1;
            self.stats.bytes_in += u64::from(f.len());
            out.push(f);
        }
        Ok(())
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "can0",
            stats: self.stats,
            quiescent: self.queue.is_empty(),
            withheld_commands: 0,
        }
    }
}
