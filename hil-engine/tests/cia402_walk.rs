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
    /// Joint j's node-ID.
    ids: Vec<u8>,
    /// The cycle and joint whose RPDO is not sent.
    skip: Option<(u32, usize)>,
    /// From this cycle on the SYNC goes before the RPDOs (as from a
    /// master whose SYNC has a thread of its own).
    sync_first_from: Option<u32>,
    /// From this (even) cycle on, two cycles' frames go at once, the
    /// second's SYNC before the plant has stepped.
    pairs_from: Option<u32>,
    /// The master's heartbeat (node 7Fh, consumed by every drive within
    /// 100 ms) each cycle before this one, none after.
    heartbeat_until: Option<u32>,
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
            for (j, node) in self.ids.clone().into_iter().enumerate() {
                self.sdo_write(node, 0x6060, 0, 8, 1);
                let start = (self.reference(0, j) * COUNTS_PER_RAD).round() as i32;
                self.sdo_write(node, 0x607A, 0, start as u32, 4);
                let cob = 0x200 + u32::from(node);
                self.sdo_write(node, 0x1400, 1, cob | 0x8000_0000, 4);
                self.sdo_write(node, 0x1600, 0, 0, 1);
                self.sdo_write(node, 0x1600, 2, 0x607A_0020, 4);
                self.sdo_write(node, 0x1600, 0, 2, 1);
                self.sdo_write(node, 0x1400, 1, cob, 4);
                if self.heartbeat_until.is_some() {
                    self.sdo_write(node, 0x1016, 1, (0x7F << 16) | 100, 4);
                }
            }
            self.queue.push(CanFrame::new(co::NMT, &[0x01, 0]).unwrap());
        }
        let cw: u16 = match k {
            0 => 0x06,
            1 => 0x07,
            _ => 0x0F,
        };
        if self.heartbeat_until.is_some_and(|c| k < c) {
            self.queue
                .push(CanFrame::new(co::HEARTBEAT + 0x7F, &[0x05]).unwrap());
        }
        let sync_first = self.sync_first_from.is_some_and(|c| k >= c);
        if sync_first {
            self.queue.push(CanFrame::new(co::SYNC, &[]).unwrap());
        }
        for j in 0..joints {
            if self.skip == Some((k, j)) {
                continue;
            }
            let p = (self.reference(k, j) * COUNTS_PER_RAD).round() as i32;
            let mut d = cw.to_le_bytes().to_vec();
            d.extend(p.to_le_bytes());
            let id = co::RPDO1 + u16::from(self.ids[j]);
            self.queue.push(CanFrame::new(id, &d).unwrap());
        }
        if !sync_first {
            self.queue.push(CanFrame::new(co::SYNC, &[]).unwrap());
        }
    }
}

impl Port for Master {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        let mut h = self.heard.borrow_mut();
        for f in frames {
            self.stats.frames_out += 1;
            let (base, node) = (f.raw_id() & !0x7F, f.raw_id() & 0x7F);
            let joint = self.ids.iter().position(|&n| u16::from(n) == node);
            match (base, joint) {
                (co::SDO_TX, _) if f.payload()[0] == 0x60 => h.acks += 1,
                (co::SDO_TX, _) => h.aborts.push(*f),
                (co::TPDO1, Some(j)) => {
                    let d = f.payload();
                    let sw = u16::from_le_bytes([d[0], d[1]]);
                    let p = i32::from_le_bytes([d[2], d[3], d[4], d[5]]);
                    h.status[j] = (sw, p);
                    h.tpdos += 1;
                }
                (co::HEARTBEAT, _) if f.payload() == [0] => h.boots += 1,
                _ => {}
            }
        }
        drop(h);
        if self.cycled.is_none_or(|c| c < tick) {
            self.cycled = Some(tick);
            match self.pairs_from {
                Some(c) if tick >= c && tick % 2 == 1 => {}
                Some(c) if tick >= c => {
                    self.cycle(tick);
                    self.cycle(tick + 1);
                }
                _ => self.cycle(tick),
            }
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

/// How the master differs from the plain one.
#[derive(Default, Clone)]
struct Quirks {
    /// Node-IDs (empty: 1, 2, ...).
    ids: Vec<u8>,
    skip: Option<(u32, usize)>,
    sync_first_from: Option<u32>,
    pairs_from: Option<u32>,
    heartbeat_until: Option<u32>,
}

fn walk(
    cfg: &hil_engine::config::RunConfig,
    name: &str,
) -> (hil_engine::run::RunOutcome, PathBuf, Rc<RefCell<Heard>>) {
    walk_with(cfg, name, Quirks::default())
}

fn walk_with(
    cfg: &hil_engine::config::RunConfig,
    name: &str,
    q: Quirks,
) -> (hil_engine::run::RunOutcome, PathBuf, Rc<RefCell<Heard>>) {
    let joints = 2 * cfg.legs.len();
    let ids = if q.ids.is_empty() {
        (1..=joints as u8).collect()
    } else {
        q.ids
    };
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
        ids,
        skip: q.skip,
        sync_first_from: q.sync_first_from,
        pairs_from: q.pairs_from,
        heartbeat_until: q.heartbeat_until,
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

/// Drives in operation enabled wait at a SYNC for the RPDO they expect: a
/// master whose SYNC goes out before its RPDOs (two threads) gets the
/// same run, ticks.csv byte for byte, and so does one a cycle ahead (the
/// frames after a tick's SYNC are the next tick's); one that leaves an RPDO out gets
/// the drive going on without it after the tick's wait, and the miss as
/// the problem `rpdo_missing` (status faulted), the run to its end.
#[test]
fn a_late_rpdo_is_waited_for_and_a_missing_one_reported() {
    let cfg = config(&["run.duration_s=1", "bus.profile=\"cia402\""]);
    let (o, plain, _) = walk(&cfg, "cia402-in-order");
    assert_eq!(
        o.summary.status.name(),
        "completed",
        "{:?}",
        o.summary.problems
    );
    let late = Quirks {
        sync_first_from: Some(5),
        ..Quirks::default()
    };
    let (o, sync_first, heard) = walk_with(&cfg, "cia402-sync-first", late);
    assert_eq!(
        o.summary.status.name(),
        "completed",
        "{:?}",
        o.summary.problems
    );
    assert_eq!(heard.borrow().tpdos, 12 * 250);
    let read = |d: &PathBuf| std::fs::read(d.join("ticks.csv")).unwrap();
    assert!(
        read(&plain) == read(&sync_first),
        "the late RPDOs changed the run"
    );
    // Two cycles at once: what follows a tick's SYNC is the next tick's.
    let ahead = Quirks {
        pairs_from: Some(6),
        ..Quirks::default()
    };
    let (o, pairs, heard) = walk_with(&cfg, "cia402-pairs", ahead);
    assert_eq!(
        o.summary.status.name(),
        "completed",
        "{:?}",
        o.summary.problems
    );
    assert_eq!((o.summary.ticks, o.summary.bus.frames_rejected), (250, 0));
    assert_eq!(heard.borrow().tpdos, 12 * 250);
    assert!(read(&plain) == read(&pairs), "a SYNC ahead changed the run");

    let cfg = config(&[
        "run.duration_s=1",
        "bus.profile=\"cia402\"",
        "run.lockstep_timeout_s=0.2",
    ]);
    let skip = Quirks {
        skip: Some((100, 2)),
        ..Quirks::default()
    };
    let (o, _, heard) = walk_with(&cfg, "cia402-rpdo-missing", skip);
    let s = &o.summary;
    assert_eq!(s.ticks, 250, "the run goes on to its end");
    assert_eq!(s.status.name(), "faulted");
    let missing: Vec<_> = s
        .problems
        .iter()
        .filter(|p| p.kind == "rpdo_missing")
        .collect();
    assert_eq!(missing.len(), 1, "{:?}", s.problems);
    assert_eq!((missing[0].tick, missing[0].leg), (100, Some(2)));
    assert!(missing[0].message.contains("node 3") && missing[0].message.contains("RPDO1"));
    assert_eq!(s.fault_count, 0, "{:?}", s.faults);
    // Node 3 answered that SYNC too, after the wait.
    assert_eq!(heard.borrow().tpdos, 12 * 250);
}

/// `bus.cia402_ids` moves the drives: a master on those node-IDs walks
/// the robot, the same run; a bad list is refused naming the key.
#[test]
fn the_drives_answer_on_bus_cia402_ids() {
    let ids: Vec<u8> = (1..=6)
        .flat_map(|leg| [10 * leg + 1, 10 * leg + 2])
        .collect();
    let list = ids.iter().map(u8::to_string).collect::<Vec<_>>().join(",");
    let cfg = config(&["run.duration_s=0.5", "bus.profile=\"cia402\""]);
    let (_, plain, _) = walk(&cfg, "cia402-ids-plain");
    let set = format!("bus.cia402_ids=\"{list}\"");
    let moved = config(&["run.duration_s=0.5", "bus.profile=\"cia402\"", &set]);
    let q = Quirks {
        ids: ids.clone(),
        ..Quirks::default()
    };
    let (o, out, heard) = walk_with(&moved, "cia402-ids", q);
    assert_eq!(
        o.summary.status.name(),
        "completed",
        "{:?}",
        o.summary.problems
    );
    assert_eq!(o.summary.bus.frames_rejected, 0);
    assert_eq!(heard.borrow().boots, 12);
    let read = |d: &PathBuf| std::fs::read(d.join("ticks.csv")).unwrap();
    assert!(read(&plain) == read(&out));
    let log = std::fs::read_to_string(out.join("bus.log")).unwrap();
    assert!(
        log.contains(" 1BE#"),
        "leg 6's knee answers on node 62 (TPDO1 1BEh)"
    );
    for (bad, why) in [
        ("1,2,3", "one identifier per joint"),
        ("1,2,3,4,5,6,7,8,9,10,11,128", "identifiers 1..127"),
        ("1,2,3,4,5,6,7,8,9,10,11,11", "given twice"),
    ] {
        let mut doc = toml::Table::new();
        for s in [
            "bus.profile=\"cia402\"".to_string(),
            format!("bus.cia402_ids=\"{bad}\""),
        ] {
            Override::parse(&s, "test")
                .unwrap()
                .apply(&mut doc)
                .unwrap();
        }
        let e = hil_engine::config::build(doc).expect_err(bad).to_string();
        assert!(
            e.contains("bus.cia402_ids") && e.contains(why),
            "{bad}: {e}"
        );
    }
}

/// In real time (`run.mode = "realtime"`) the same master walks the robot
/// on the drives: the plant paces by the wall clock.
#[test]
fn the_cia402_walk_runs_in_real_time() {
    let cfg = config(&[
        "run.duration_s=1",
        "run.mode=\"realtime\"",
        "run.log=\"none\"",
        "bus.profile=\"cia402\"",
    ]);
    let started = std::time::Instant::now();
    let (o, _, heard) = walk(&cfg, "cia402-realtime");
    let s = &o.summary;
    assert!(o.failure.is_none(), "{:?}", o.failure);
    assert_eq!(s.status.name(), "completed", "{:?}", s.problems);
    assert_eq!(s.ticks, 250);
    assert!(s.realtime.is_some(), "a real-time tally");
    assert!(
        started.elapsed().as_secs_f64() >= 0.95,
        "paced by the wall clock"
    );
    assert!(s.distance_m > 0.8, "walked {} m in 1 s", s.distance_m);
    assert_eq!(heard.borrow().tpdos, 12 * 250);
}

/// A drive's fault is a problem with its tick: the master's heartbeat,
/// consumed by every drive within 100 ms (1016h), stops after cycle 100;
/// 25 SYNC cycles (100 ms at 250 Hz) later every drive faults with EMCY
/// 8130h, each leg a `leg_fault` at that tick, and the run stops failed
/// (every leg faulted).
#[test]
fn a_silent_master_faults_the_drives_by_their_heartbeat_consumer() {
    let cfg = config(&["run.duration_s=1", "bus.profile=\"cia402\""]);
    let q = Quirks {
        heartbeat_until: Some(100),
        ..Quirks::default()
    };
    let (o, out, heard) = walk_with(&cfg, "cia402-heartbeat", q);
    let s = &o.summary;
    // Every leg faulted: the run stops there, failed.
    assert_eq!(s.status.name(), "failed", "{:?}", s.problems);
    assert!(s.problems.iter().any(|p| p.kind == "all_legs_faulted"));
    assert!(heard.borrow().aborts.is_empty());
    let faults: Vec<_> = s
        .problems
        .iter()
        .filter(|p| p.kind == "leg_fault")
        .collect();
    assert_eq!(faults.len(), 6, "{:?}", s.problems);
    for p in &faults {
        assert!(p.message.contains("HEARTBEAT_TIMEOUT"), "{}", p.message);
        // Silent from tick 100's close: over 100 ms at the open of tick 126.
        assert!((125..=127).contains(&p.tick), "{p:?}");
    }
    let log = std::fs::read_to_string(out.join("bus.log")).unwrap();
    for node in 1..=12 {
        let emcy = format!(" {:03X}#3081", 0x80 + node);
        assert!(log.contains(&emcy), "node {node}: EMCY 8130h");
    }
}

/// Frame-level fault injection works on this bus: lost frames from the
/// master (a SYNC, an RPDO) are waited for `run.command_timeout_s`, then
/// the tick goes on (a lost RPDO: the drive without it, `rpdo_missing`);
/// every loss is in faults.csv, and the same seed gives the same run.
#[test]
fn lost_frames_on_the_cia402_bus_are_injected_deterministically() {
    let mut runs = Vec::new();
    for i in 0..2 {
        let cfg = config(&[
            "run.duration_s=1",
            "bus.profile=\"cia402\"",
            "faults.up_loss=0.002",
            "run.expect_faults=true",
        ]);
        let (o, out, _) = walk_with(&cfg, &format!("cia402-loss-{i}"), Quirks::default());
        assert!(o.failure.is_none(), "{:?}", o.failure);
        runs.push((o.summary, out));
    }
    let (s, out) = &runs[0];
    assert_eq!(s.status.name(), "faulted");
    assert!(s.faults_expected);
    assert_eq!(s.ticks, 250);
    let csv = std::fs::read_to_string(out.join("faults.csv")).unwrap();
    let losses = csv.lines().filter(|l| l.contains("loss")).count();
    assert!(losses > 0, "{csv}");
    let kinds: std::collections::BTreeSet<&str> =
        s.problems.iter().map(|p| p.kind.as_str()).collect();
    assert!(
        kinds
            .iter()
            .all(|k| ["rpdo_missing", "missing_commands"].contains(k)),
        "{:?}",
        s.problems
    );
    assert!(!kinds.is_empty());
    assert!(s.distance_m > 0.8, "walked {} m", s.distance_m);
    let read = |d: &PathBuf| std::fs::read(d.join("ticks.csv")).unwrap();
    assert!(read(out) == read(&runs[1].1), "the same seed, the same run");
}
