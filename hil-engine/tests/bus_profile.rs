//! A bus profile of one's own is one file and one registration: this file
//! is a toy profile (the plant sends each leg's two joint angles as f32 in
//! frame 0x100 + leg; a leg answers with two joint torques as f32 in frame
//! 0x200 + leg; no handshake), registered with the run
//! (`RunOptions::bus_profile`). The legs' end is a toy too: a port whose
//! far side holds every joint at its first angle by a PD law. The run
//! applies the toy's torques, logs them in ticks.csv and the toy's frames
//! in bus.log, and the robot stands.

use controller::config::LegConfig;
use hil_engine::bus::{BusProfile, LegCommand, Profile, Record};
use hil_engine::transport::{Link, LinkError, LinkStats, Port, PortInfo};
use plant::Plant;
use protocol::CanFrame;
use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

const ANGLES: u16 = 0x100;
const TORQUES: u16 = 0x200;

/// The registration.
const TOY: Profile = Profile {
    name: "toy",
    new: |_legs: &[LegConfig], _| Box::new(Toy),
    // Its frames name their leg in the identifier's low byte: each goes on
    // that leg's bus.
    traffic: hil_engine::bus::traffic::Traffic {
        profile: "toy",
        leg_of: |f, _| Some((f.raw_id() & 0xff) as u8),
        ..hil_engine::bus::traffic::HIL
    },
};

struct Toy;

fn pair(a: f32, b: f32) -> [u8; 8] {
    let mut d = [0; 8];
    d[..4].copy_from_slice(&a.to_le_bytes());
    d[4..].copy_from_slice(&b.to_le_bytes());
    d
}

fn unpair(f: &CanFrame) -> Option<[f32; 2]> {
    let d = f.payload();
    (d.len() == 8).then(|| {
        let at = |i: usize| f32::from_le_bytes(d[i..i + 4].try_into().unwrap());
        [at(0), at(4)]
    })
}

impl BusProfile for Toy {
    fn open(&mut self, _k: u32, plant: &Plant, rec: &mut Record, out: &mut Vec<CanFrame>) {
        for i in 0..rec.legs() {
            let q = plant.leg(i).encoder;
            let data = pair(q[0] as f32, q[1] as f32);
            out.push(CanFrame::from_array(ANGLES + 1 + i as u16, data, 8).unwrap());
        }
    }

    fn take(&mut self, _k: u32, frame: &CanFrame, rec: &mut Record, _out: &mut Vec<CanFrame>) {
        let leg = usize::from(frame.raw_id().wrapping_sub(TORQUES));
        match unpair(frame) {
            Some(tau) if (1..=rec.legs()).contains(&leg) => {
                let cmd = LegCommand {
                    tau: tau.map(f64::from),
                    state: 1,
                    ..LegCommand::default()
                };
                rec.command(leg - 1, cmd);
            }
            _ => rec.reject(),
        }
    }

    fn is_command(&self, frame: &CanFrame) -> bool {
        frame.raw_id() & 0xF00 == TORQUES
    }
}

/// The legs' end: a PD law holding each joint at its first angle [N m/rad, N m s/rad].
const KP: f32 = 400.0;
const KD: f32 = 8.0;

#[derive(Default)]
struct Legs {
    /// The first angles, the last angles, per leg.
    hold: Vec<Option<([f32; 2], [f32; 2])>>,
    replies: Vec<CanFrame>,
    stats: LinkStats,
    /// Leg 1's hip torque sent for each tick.
    sent: Rc<RefCell<Vec<f32>>>,
}

impl Port for Legs {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        for f in frames {
            self.stats.frames_out += 1;
            let leg = usize::from(f.raw_id() - ANGLES);
            let q = unpair(f).ok_or(LinkError::Io("an angles frame of 8 bytes".into()))?;
            if self.hold.len() < leg {
                self.hold.resize(leg, None);
            }
            let (q0, last) = self.hold[leg - 1].get_or_insert((q, q));
            let tau: [f32; 2] =
                std::array::from_fn(|j| KP * (q0[j] - q[j]) - KD * (q[j] - last[j]) * 2000.0);
            *last = q;
            if leg == 1 {
                self.sent.borrow_mut().push(tau[0]);
            }
            let reply = CanFrame::from_array(TORQUES + leg as u16, pair(tau[0], tau[1]), 8);
            self.replies.push(reply.unwrap());
        }
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        self.stats.frames_in += self.replies.len() as u64;
        out.append(&mut self.replies);
        Ok(())
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "toy0",
            stats: self.stats,
            quiescent: self.replies.is_empty(),
            withheld_commands: 0,
        }
    }
}

#[test]
fn a_toy_profile_of_ones_own_carries_the_run() {
    let mut doc = toml::Table::new();
    hil_engine::config::overrides::Override::parse("run.duration_s=0.25", "test")
        .unwrap()
        .apply(&mut doc)
        .unwrap();
    let cfg = hil_engine::config::build(doc).expect("the configuration builds");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("toy-bus");
    let _ = std::fs::remove_dir_all(&out);
    let opts = hil_engine::run::RunOptions {
        out: out.clone(),
        bus_profile: Some(TOY),
        ..Default::default()
    };
    let sent = Rc::new(RefCell::new(Vec::new()));
    let legs = Legs {
        sent: sent.clone(),
        ..Legs::default()
    };
    let mut legs = Some(legs);
    let outcome = hil_engine::run::run_over(&cfg, &opts, &mut |_, _| {
        Ok(Link::of(Box::new(legs.take().expect("opened once"))))
    })
    .expect("the run runs");
    assert!(outcome.failure.is_none(), "{:?}", outcome.failure);
    let s = &outcome.summary;
    assert_eq!(s.status.name(), "completed");
    assert_eq!(s.bus.commands_used, 500 * 6);
    assert_eq!(s.bus.frames_rejected, 0);
    let csv = std::fs::read_to_string(out.join("ticks.csv")).expect("ticks.csv");
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (tau, y) = (col("leg1_tau1"), col("body_y"));
    let sent = sent.borrow();
    assert_eq!(
        sent.len(),
        500,
        "one toy command a tick for 0.25 s at 2 kHz"
    );
    let mut last_y = 0.0;
    for (k, row) in csv.lines().skip(1).enumerate() {
        let c: Vec<&str> = row.split(',').collect();
        let logged: f64 = c[tau].parse().unwrap();
        assert_eq!(
            logged,
            f64::from(sent[k]),
            "tick {k}: the toy's torque applied"
        );
        last_y = c[y].parse().unwrap();
    }
    assert!(last_y > 0.8, "held up by the toy law: body at {last_y} m");
    // The toy's frames are the bus log: six angle frames and six torque frames a tick.
    let bus = std::fs::read_to_string(out.join("bus.log")).expect("bus.log");
    let count = |id: &str| bus.lines().filter(|l| l.contains(id)).count();
    assert_eq!(
        count(" can0 101#"),
        500,
        "{}",
        bus.lines().next().unwrap_or("")
    );
    // The default layout of its traffic (HIL's): one bus per leg, can0..can5,
    // each leg's frames on its own.
    assert_eq!(count(" can5 206#"), 500);
    assert_eq!(count(" can0 206#"), 0);
    // No handshake: nothing else was sent.
    assert_eq!(bus.lines().count(), 500 * 12);
}
