//! `bus.profile = "mit"` in lockstep against a master behind a `Port`: it
//! zeroes and enables each of the twelve actuators, then every cycle sends
//! each one a set point (hold the zero, kp and kd) and reads its reply.
//! The robot stands on the actuators' own loop; each reply's position is
//! the joint's angle in ticks.csv less its zero (within one count of the
//! wire); bad frames are ignored, counted and never stop the plant. The
//! profile's DBC decodes bus.log in cantools to the same values.

use hil_engine::transport::{Link, LinkError, LinkStats, Port, PortInfo};
use protocol::mit::{self, Command, Ranges, Request, SetPoint};
use protocol::CanFrame;
use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

const JOINTS: usize = 12;
const KP: f32 = 2500.0;
const KD: f32 = 60.0;

#[derive(Default)]
struct Seen {
    /// Per tick, the position each joint replied with to its command [rad].
    positions: Vec<[f32; JOINTS]>,
    /// Replies to frames that were not set points.
    other_replies: usize,
}

struct Master {
    ranges: Ranges,
    out: Vec<CanFrame>,
    started: bool,
    stats: LinkStats,
    seen: Rc<RefCell<Seen>>,
    /// The frames of this cycle's replies so far.
    tick: [f32; JOINTS],
    replied: usize,
    bad_sent: bool,
}

impl Master {
    fn send_to(&mut self, joint: usize, data: &[u8]) {
        self.out
            .push(CanFrame::new(joint as u16 + 1, data).expect("a frame"));
    }
}

impl Port for Master {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        self.stats.frames_out += frames.len() as u64;
        if frames.is_empty() {
            // A cycle opens (the actuators speak only when spoken to).
            if !self.started {
                self.started = true;
                for j in 0..JOINTS {
                    self.send_to(j, &mit::special(Request::Zero).unwrap());
                    self.send_to(j, &mit::special(Request::Enter).unwrap());
                }
            }
            if !self.bad_sent {
                // What a drive ignores: a short frame, an unknown id.
                self.bad_sent = true;
                self.out.push(CanFrame::new(3, &[1, 2, 3]).unwrap());
                self.out.push(CanFrame::new(0x55, &[0; 8]).unwrap());
            }
            let hold = SetPoint {
                p: 0.0,
                v: 0.0,
                kp: KP,
                kd: KD,
                t: 0.0,
            };
            let data = Command::from_set_point(&hold, &self.ranges).bytes();
            for j in 0..JOINTS {
                self.send_to(j, &data);
            }
            return Ok(());
        }
        for f in frames {
            let (id, state) = mit::parse_reply(f.payload(), &self.ranges)
                .map_err(|e| LinkError::Io(format!("a reply of 6 bytes: {e:?}")))?;
            assert_eq!(f.raw_id(), 0, "replies on CAN_MASTER");
            let j = usize::from(id) - 1;
            self.tick[j] = state.p;
            self.replied += 1;
        }
        // Zero and enter are answered too; a cycle's set points are the last twelve.
        if self.replied >= JOINTS && self.replied.is_multiple_of(JOINTS) {
            let mut s = self.seen.borrow_mut();
            if self.replied > JOINTS && s.positions.is_empty() {
                s.other_replies = self.replied - JOINTS;
            }
            s.positions.push(self.tick);
            self.replied = 0;
        }
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        self.stats.frames_in += self.out.len() as u64;
        out.append(&mut self.out);
        Ok(())
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "vcan0",
            stats: self.stats,
            quiescent: self.out.is_empty(),
            withheld_commands: 0,
        }
    }
}

#[test]
fn the_robot_stands_on_twelve_mit_actuators() {
    let mut doc = toml::Table::new();
    for set in ["run.duration_s=0.25", "bus.profile=\"mit\""] {
        hil_engine::config::overrides::Override::parse(set, "test")
            .unwrap()
            .apply(&mut doc)
            .unwrap();
    }
    let cfg = hil_engine::config::build(doc).expect("the configuration builds");
    // Twelve joints on one bus: the fastest cycle under the load limit
    // that divides 20 kHz (250 Hz would be 75 % exactly).
    assert_eq!(cfg.control_rate_hz(), 200.0);
    let ticks = cfg.ticks() as usize;
    assert_eq!(ticks, 50);
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mit-stand");
    let _ = std::fs::remove_dir_all(&out);
    let opts = hil_engine::run::RunOptions {
        out: out.clone(),
        ..Default::default()
    };
    let seen = Rc::new(RefCell::new(Seen::default()));
    let mut master = Some(Master {
        ranges: cfg.bus.settings.mit_ranges,
        out: Vec::new(),
        started: false,
        stats: LinkStats::default(),
        seen: seen.clone(),
        tick: [0.0; JOINTS],
        replied: 0,
        bad_sent: false,
    });
    let outcome = hil_engine::run::run_over(&cfg, &opts, &mut |_, _| {
        Ok(Link::of(Box::new(master.take().expect("opened once"))))
    })
    .expect("the run runs");
    assert!(outcome.failure.is_none(), "{:?}", outcome.failure);
    let s = &outcome.summary;
    assert_eq!(s.status.name(), "completed");
    assert_eq!(
        s.bus.commands_used,
        ticks as u64 * 6,
        "a leg's command: both its joints'"
    );
    assert_eq!(
        s.bus.frames_rejected, 2,
        "the short frame and the unknown id"
    );
    let seen = seen.borrow();
    assert_eq!(seen.other_replies, 2 * JOINTS, "zero and enter answered");
    assert_eq!(seen.positions.len(), ticks);
    let csv = std::fs::read_to_string(out.join("ticks.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let count = 2.0 * f64::from(cfg.bus.settings.mit_ranges.p_max) / 65535.0;
    for j in 0..JOINTS {
        let c = col(&format!("leg{}_theta{}", j / 2 + 1, j % 2 + 1));
        let zero = rows[0][c];
        for (k, row) in rows.iter().enumerate() {
            let want = row[c] - zero;
            let got = f64::from(seen.positions[k][j]);
            assert!(
                (got - want).abs() <= count + 1e-6,
                "tick {k}, joint {j}: replied {got}, ticks.csv {want}"
            );
        }
    }
    let y = col("body_y");
    let (first, last) = (rows[0][y], rows.last().unwrap()[y]);
    // Without kp it sinks 2.5 cm in this time; with it, it holds.
    assert!(
        (last - first).abs() < 0.01,
        "the actuators hold the body: {first} m -> {last} m"
    );
    // The bus log has every command and reply, on the profile's default
    // layout (the run's transport is not `can:`): one bus, can0.
    let bus = std::fs::read_to_string(out.join("bus.log")).unwrap();
    assert_eq!(
        bus.lines().filter(|l| l.contains(" can0 000#")).count(),
        ticks * 12 + 24
    );
    // cantools, with the profile's DBC, reads bus.log as protocol::mit does.
    let s = &cfg.bus.settings;
    let dbc = out.join("mit.dbc");
    std::fs::write(&dbc, hil_engine::dbc::mit_text(12, s)).unwrap();
    let python = testkit::python(&["cantools"]);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/mit_dbc.py");
    let res = std::process::Command::new(python)
        .args([
            script,
            dbc.to_str().unwrap(),
            out.join("bus.log").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&res.stdout).unwrap();
    let nums = |k: &str| -> Vec<f64> {
        got[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let r = s.mit_ranges;
    assert_eq!(got["unknown"], 1, "the frame to 0x55 alone");
    let (kp, kd) = (nums("kp"), nums("kd"));
    assert_eq!(kp.len(), ticks * 12);
    let count = |max: f32| f64::from(max) / 4095.0;
    assert!(
        kp.iter()
            .all(|x| (x - f64::from(KP)).abs() <= count(r.kp_max)),
        "KP as sent"
    );
    assert!(
        kd.iter()
            .all(|x| (x - f64::from(KD)).abs() <= count(r.kd_max)),
        "KD as sent"
    );
    let ours: Vec<(u8, f32)> = bus
        .lines()
        .filter(|l| l.contains(" can0 000#"))
        .map(|l| {
            let hex = l.rsplit('#').next().unwrap();
            let data: Vec<u8> = (0..hex.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
                .collect();
            let (id, st) = mit::parse_reply(&data, &r).unwrap();
            (id, st.p)
        })
        .collect();
    let (ids, ps) = (nums("reply_id"), nums("reply_p"));
    assert_eq!(ids.len(), ours.len());
    for (i, ((id, p), (cid, cp))) in ours.iter().zip(ids.iter().zip(&ps)).enumerate() {
        assert_eq!(f64::from(*id), *cid, "reply {i}");
        assert!(
            (f64::from(*p) - cp).abs() < 1e-5,
            "reply {i}: ours {p}, cantools {cp}"
        );
    }
}
