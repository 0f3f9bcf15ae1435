//! The plant speaks a team's DBC (`bus.profile = "dbc"`, docs/DBC.md):
//! contrib/dbc-controller/robot.dbc (Motorola signals, its own identifiers
//! and scales, a 4 ms cycle) bound by robot.map.toml. A torque master in
//! this file, behind a `Port`, reads the plant's frames with the DBC and
//! answers each tick with a PD on the plan's joint references; the robot
//! walks in lockstep and cantools decodes every frame of bus.log with
//! the DBC.

use std::path::PathBuf;
use std::sync::Arc;

use controller::kinematics::joint_reference;
use controller::trajectory::Planner;
use hil_engine::bus::dbc::{DbcBus, Role};
use hil_engine::config::overrides::Override;
use hil_engine::run::{run_over, RunOptions};
use hil_engine::transport::{Link, LinkError, LinkStats, Port, PortInfo};
use protocol::CanFrame;

fn contrib(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../contrib/dbc-controller")
        .join(name);
    p.display().to_string()
}

fn config(sets: &[&str]) -> hil_engine::config::RunConfig {
    let mut doc = toml::Table::new();
    let dbc = format!("bus.dbc={:?}", contrib("robot.dbc"));
    let map = format!("bus.dbc_map={:?}", contrib("robot.map.toml"));
    for s in ["bus.profile=\"dbc\"", &dbc, &map]
        .into_iter()
        .chain(sets.iter().copied())
    {
        Override::parse(s, "test").unwrap().apply(&mut doc).unwrap();
    }
    hil_engine::config::build(doc).expect("the configuration builds")
}

/// A PD master on the DBC's frames: tau = kp (theta_d - theta) + kd (theta_d' - theta').
struct Master {
    bus: Arc<DbcBus>,
    planners: Vec<(Planner, [f32; 2])>,
    gains: (f64, f64),
    /// Each joint's angle and rate as last read [rad, rad/s].
    state: Vec<[f64; 2]>,
    queue: Vec<CanFrame>,
    stats: LinkStats,
    /// Frames of the plant's that are not the DBC's, or of the wrong length.
    strangers: u64,
}

impl Master {
    fn answer(&mut self, frames: &[CanFrame]) {
        let db = &self.bus.db;
        let mut tick = None;
        for f in frames {
            let Some(i) = db.messages.iter().position(|m| m.is(f)) else {
                self.strangers += 1;
                continue;
            };
            if f.payload().len() != usize::from(db.messages[i].len) {
                self.strangers += 1;
            }
            for b in self.bus.map.bindings.iter().filter(|b| b.msg == i) {
                let x = db.messages[i].signals[b.sig].decode(f.payload());
                match b.role {
                    Role::Angle(l, j) => self.state[2 * l + j][0] = x,
                    Role::Rate(l, j) => self.state[2 * l + j][1] = x,
                    Role::Tick => tick = Some(x as u32),
                    _ => {}
                }
            }
        }
        let Some(k) = tick else { return };
        // The tick counter wraps at 2^16; this walk is shorter.
        let mut tau = vec![0.0; self.state.len()];
        for (l, (p, links)) in self.planners.iter().enumerate() {
            if let Ok(r) = joint_reference(&p.at_tick(k), *links) {
                for j in 0..2 {
                    let [q, w] = self.state[2 * l + j];
                    tau[2 * l + j] = self.gains.0 * (f64::from(r.theta[j]) - q)
                        + self.gains.1 * (f64::from(r.theta_dot[j]) - w);
                }
            }
        }
        for &i in &self.bus.map.receives {
            let m = &db.messages[i];
            let mut data = vec![0u8; usize::from(m.len)];
            for b in self.bus.map.bindings.iter().filter(|b| b.msg == i) {
                if let Role::Torque(l, j) = b.role {
                    m.signals[b.sig].encode(tau[2 * l + j], &mut data);
                }
            }
            self.queue.push(m.frame(&data).unwrap());
        }
    }
}

impl Port for Master {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        self.answer(frames);
        Ok(())
    }
    fn recv(
        &mut self,
        _deadline: std::time::Instant,
        out: &mut Vec<CanFrame>,
    ) -> Result<(), LinkError> {
        out.append(&mut self.queue);
        Ok(())
    }
    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "dbc0",
            stats: self.stats,
            quiescent: true,
            withheld_commands: 0,
        }
    }
}

#[test]
fn the_robot_walks_on_the_teams_dbc_in_lockstep() {
    let cfg = config(&["run.duration_s=3", "run.log=\"none\""]);
    let bus = cfg
        .bus
        .settings
        .dbc
        .clone()
        .expect("the DBC profile's files");
    assert_eq!(
        cfg.control_rate_hz(),
        250.0,
        "the DBC's GenMsgCycleTime, 4 ms"
    );
    let mut master = Some(Master {
        planners: cfg
            .legs
            .iter()
            .map(|c| (Planner::new(c), c.link_lengths))
            .collect(),
        state: vec![[0.0; 2]; 2 * cfg.legs.len()],
        bus,
        gains: (2500.0, 60.0),
        queue: Vec::new(),
        stats: LinkStats::default(),
        strangers: 0,
    });
    let opts = RunOptions {
        out: PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dbc-walk"),
        force: true,
        ..Default::default()
    };
    let o = run_over(&cfg, &opts, &mut |_, _| {
        Ok(Link::of(Box::new(master.take().expect("opened once"))))
    })
    .expect("the run runs");
    let s = &o.summary;
    eprintln!(
        "dbc walk: {:?}, {:.4} m, body height {:.4} m, {} commands, {} rejected, problems {:?}",
        s.status.name(),
        s.distance_m,
        s.mean_body_height_m,
        s.bus.commands_used,
        s.bus.frames_rejected,
        s.problems
    );
    assert!(o.failure.is_none(), "{:?}", o.failure);
    assert_eq!(s.status.name(), "completed", "{:?}", s.problems);
    assert_eq!(s.bus.frames_rejected, 0);
    // The firmware's default walk: 2.964 m at 0.895 m.
    assert!(
        (s.distance_m - 2.964).abs() <= 0.05 * 2.964,
        "{} m",
        s.distance_m
    );
    assert!(
        (s.mean_body_height_m - 0.895).abs() <= 0.01,
        "{} m",
        s.mean_body_height_m
    );
    // cantools decodes every frame of bus.log with the team's DBC.
    let python = testkit::python(&["cantools"]);
    let out = std::process::Command::new(python)
        .arg(contrib("check_log.py"))
        .arg(contrib("robot.dbc"))
        .arg(opts.out.join("bus.log"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    eprintln!("{said}");
    assert!(
        out.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(said.starts_with("12000 frames decoded"), "{said}");
    // The tick and the torques are extended frames, the states standard.
    let log = std::fs::read_to_string(opts.out.join("bus.log")).unwrap();
    let lines = |id: &str| log.lines().filter(|l| l.contains(id)).count();
    assert_eq!(lines(" 00FF0080#"), 750);
    assert_eq!(lines(" 0CFF0201#"), 750);
    assert_eq!(lines(" 310#"), 750);
}
