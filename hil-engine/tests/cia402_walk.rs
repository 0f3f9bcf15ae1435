//! The hexapod walks on CiA 402 drives (`bus.profile = "cia402"`,
//! docs/CIA402.md): a CANopen master in this file, behind a `Port`, sets
//! every drive up by SDO (mode 8, cyclic synchronous position; RPDO1
//! remapped to controlword and target position as the canopen package
//! remaps: disable, clear, map, count, enable), starts them by NMT, takes
//! them through the state machine by RPDO and sends the plan's joint
//! angles each SYNC; the drives' own position and velocity loops walk the
//! robot 3 s within 5 % and 1 cm of the firmware's default walk, and two
//! runs give the same ticks.csv.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;

use controller::kinematics::joint_reference;
use controller::trajectory::Planner;
use hil_engine::config::overrides::Override;
use hil_engine::run::{run, run_over, RunOptions};
use hil_engine::transport::{Link, LinkError, LinkStats, Port, PortInfo};
use protocol::canopen as co;
use protocol::CanFrame;

fn config(sets: &[&str]) -> hil_engine::config::RunConfig {
    let mut doc = toml::Table::new();
    for s in sets {
        Override::parse(s, "test").unwrap().apply(&mut doc).unwrap();
    }
    hil_engine::config::build(doc).expect("the configuration builds")
}

/// Counts of a position per radian: 608Fh/1's default, 2^16 per turn.
const COUNTS_PER_RAD: f64 = 65536.0 / std::f64::consts::TAU;

/// What the master heard, kept past the run.
#[derive(Debug, Default)]
struct Heard {
    /// SDO answers: acknowledged, aborted (the frames).
    acks: usize,
    aborts: Vec<CanFrame>,
    /// Each node's statusword and position as its TPDO1 last said.
    status: Vec<(u16, i32)>,
    tpdos: u64,
    /// Boot-up frames.
    boots: usize,
}

/// The master.
struct Master {
    planners: Vec<(Planner, [f32; 2])>,
    queue: Vec<CanFrame>,
    stats: LinkStats,
    cycled: Option<u32>,
    heard: Rc<RefCell<Heard>>,
}

impl Master {
    fn sdo_write(&mut self, node: u8, index: u16, sub: u8, value: u32, bytes: usize) {
        let i = index.to_le_bytes();
        let v = value.to_le_bytes();
        let cs = 0x23 | (((4 - bytes) as u8) << 2);
        let d = [cs, i[0], i[1], sub, v[0], v[1], v[2], v[3]];
        self.queue
            .push(CanFrame::new(co::SDO_RX + u16::from(node), &d).unwrap());
    }

    /// Joint `j`'s reference angle at tick `k` [rad].
    fn reference(&self, k: u32, j: usize) -> f64 {
        let (p, links) = &self.planners[j / 2];
        joint_reference(&p.at_tick(k), *links).map_or(0.0, |r| f64::from(r.theta[j % 2]))
    }

    fn cycle(&mut self, k: u32) {
        let joints = 2 * self.planners.len();
        if k == 0 {
            for node in 1..=joints as u8 {
                let j = usize::from(node) - 1;
                self.sdo_write(node, 0x6060, 0, 8, 1);
                let start = (self.reference(0, j) * COUNTS_PER_RAD).round() as i32;
                self.sdo_write(node, 0x607A, 0, start as u32, 4);
                let cob = 0x200 + u32::from(node);
                self.sdo_write(node, 0x1400, 1, cob | 0x8000_0000, 4);
                self.sdo_write(node, 0x1600, 0, 0, 1);
                self.sdo_write(node, 0x1600, 2, 0x607A_0020, 4);
                self.sdo_write(node, 0x1600, 0, 2, 1);
                self.sdo_write(node, 0x1400, 1, cob, 4);
            }
            self.queue.push(CanFrame::new(co::NMT, &[0x01, 0]).unwrap());
        }
        let cw: u16 = match k {
            0 => 0x06,
            1 => 0x07,
            _ => 0x0F,
        };
        for j in 0..joints {
            let p = (self.reference(k, j) * COUNTS_PER_RAD).round() as i32;
            let mut d = cw.to_le_bytes().to_vec();
            d.extend(p.to_le_bytes());
            self.queue
                .push(CanFrame::new(co::RPDO1 + j as u16 + 1, &d).unwrap());
        }
        self.queue.push(CanFrame::new(co::SYNC, &[]).unwrap());
    }
}

impl Port for Master {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        let mut h = self.heard.borrow_mut();
        for f in frames {
            self.stats.frames_out += 1;
            let (base, node) = (f.raw_id() & !0x7F, usize::from(f.raw_id() & 0x7F));
            match base {
                co::SDO_TX if f.payload()[0] == 0x60 => h.acks += 1,
                co::SDO_TX => h.aborts.push(*f),
                co::TPDO1 if node >= 1 && node <= h.status.len() => {
                    let d = f.payload();
                    let sw = u16::from_le_bytes([d[0], d[1]]);
                    let p = i32::from_le_bytes([d[2], d[3], d[4], d[5]]);
                    h.status[node - 1] = (sw, p);
                    h.tpdos += 1;
                }
                co::HEARTBEAT if f.payload() == [0] => h.boots += 1,
                _ => {}
            }
        }
        drop(h);
        if self.cycled.is_none_or(|c| c < tick) {
            self.cycled = Some(tick);
            self.cycle(tick);
        }
        Ok(())
    }

    fn recv(&mut self, _: std::time::Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        self.stats.frames_in += self.queue.len() as u64;
        out.append(&mut self.queue);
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

fn walk(
    cfg: &hil_engine::config::RunConfig,
    name: &str,
) -> (hil_engine::run::RunOutcome, PathBuf, Rc<RefCell<Heard>>) {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let opts = RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    let mut master = Some(Master {
        planners: cfg
            .legs
            .iter()
            .map(|c| (Planner::new(c), c.link_lengths))
            .collect(),
        queue: Vec::new(),
        stats: LinkStats::default(),
        cycled: None,
        heard: Rc::new(RefCell::new(Heard {
            status: vec![(0, 0); 2 * cfg.legs.len()],
            ..Heard::default()
        })),
    });
    let heard = Rc::clone(&master.as_ref().unwrap().heard);
    let o = run_over(cfg, &opts, &mut |_, _| {
        Ok(Link::of(Box::new(master.take().expect("opened once"))))
    })
    .expect("the run runs");
    (o, out, heard)
}

#[test]
fn the_robot_walks_on_cia402_drives_in_csp() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let fw = run(
        &config(&["run.duration_s=3", "run.log=\"none\""]),
        &RunOptions {
            out: dir.join("cia402-fw"),
            force: true,
            spawn_controllers: true,
            ..Default::default()
        },
    )
    .expect("the firmware walks")
    .summary;
    let cfg = config(&["run.duration_s=3", "bus.profile=\"cia402\""]);
    assert_eq!(cfg.control_rate_hz(), 250.0, "the fastest cycle under 75 %");
    let (o, out, heard) = walk(&cfg, "cia402-walk");
    let s = &o.summary;
    eprintln!(
        "cia402 CSP walk: {:?}, {:.4} m (firmware {:.4}), body height {:.4} m (firmware {:.4}), {} SYNCs taken, {} rejected, problems {:?}",
        s.status.name(),
        s.distance_m,
        fw.distance_m,
        s.mean_body_height_m,
        fw.mean_body_height_m,
        s.bus.commands_used,
        s.bus.frames_rejected,
        s.problems
    );
    assert!(o.failure.is_none(), "{:?}", o.failure);
    assert_eq!(s.status.name(), "completed", "{:?}", s.problems);
    assert_eq!(s.fault_count, 0, "{:?}", s.faults);
    assert_eq!(s.bus.frames_rejected, 0);
    assert!(
        (s.distance_m - fw.distance_m).abs() <= 0.05 * fw.distance_m,
        "{} m against {} m",
        s.distance_m,
        fw.distance_m
    );
    assert!(
        (s.mean_body_height_m - fw.mean_body_height_m).abs() <= 0.01,
        "{} m against {} m",
        s.mean_body_height_m,
        fw.mean_body_height_m
    );
    // Every drive booted, took its 7 SDO writes, answered every SYNC with
    // TPDO1, and ends in operation enabled.
    let h = heard.borrow();
    assert_eq!(h.boots, 12);
    assert!(h.aborts.is_empty(), "aborted: {:02x?}", h.aborts);
    assert_eq!(h.acks, 12 * 7);
    assert_eq!(h.tpdos, 12 * 750);
    for (sw, _) in &h.status {
        assert_eq!(sw & 0x6F, 0x27, "statusword {sw:#06x}");
    }
    // Deterministic: the same walk twice, the same ticks.csv.
    let (_, again, _) = walk(&cfg, "cia402-walk-again");
    let read = |d: &PathBuf| std::fs::read(d.join("ticks.csv")).unwrap();
    assert!(read(&out) == read(&again), "two lockstep runs differ");
}
