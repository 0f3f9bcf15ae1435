//! The hexapod walks on its MIT actuators: an in-process master
//! (`transport::mit_master`) sends the plan's joint references through
//! the actuators' PD; distance and mean body height are the firmware's
//! default walk's within 5 % and 1 cm.

use hil_engine::config::overrides::Override;
use hil_engine::run::{run, run_over, RunOptions};
use hil_engine::transport::mit_master::{MitMaster, GAINS};
use hil_engine::transport::Link;

fn config(sets: &[&str]) -> hil_engine::config::RunConfig {
    let mut doc = toml::Table::new();
    for s in sets {
        Override::parse(s, "test").unwrap().apply(&mut doc).unwrap();
    }
    hil_engine::config::build(doc).expect("the configuration builds")
}

/// A run of `cfg` with the in-process MIT master, gains [`GAINS`].
fn walk(cfg: &hil_engine::config::RunConfig, opts: &RunOptions) -> hil_engine::run::RunOutcome {
    let mut master = Some(MitMaster::new(
        &cfg.legs,
        cfg.bus.settings.mit_ranges,
        GAINS,
    ));
    run_over(cfg, opts, &mut |_, _| {
        Ok(Link::of(Box::new(master.take().expect("opened once"))))
    })
    .expect("the run runs")
}

#[test]
fn the_robot_walks_on_the_plan_through_mit_actuators() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let fw = config(&["run.duration_s=3", "run.log=\"none\""]);
    let opts = |name: &str| RunOptions {
        out: dir.join(name),
        force: true,
        spawn_controllers: true,
        ..Default::default()
    };
    let firmware = run(&fw, &opts("mit-walk-fw"))
        .expect("the firmware walks")
        .summary;
    let cfg = config(&[
        "run.duration_s=3",
        "run.log=\"none\"",
        "bus.profile=\"mit\"",
    ]);
    let mit = walk(&cfg, &opts("mit-walk"));
    assert!(mit.failure.is_none(), "{:?}", mit.failure);
    let s = &mit.summary;
    eprintln!(
        "firmware: {:.4} m, height {:.4} m; mit: {:.4} m, height {:.4} m",
        firmware.distance_m, firmware.mean_body_height_m, s.distance_m, s.mean_body_height_m
    );
    assert_eq!(s.status.name(), "completed");
    assert!(
        (s.distance_m - firmware.distance_m).abs() <= 0.05 * firmware.distance_m,
        "distance {} m against the firmware's {} m",
        s.distance_m,
        firmware.distance_m
    );
    assert!((s.mean_body_height_m - firmware.mean_body_height_m).abs() <= 0.01);
}

/// Leg 1's commands silenced for 0.5 s from t = 1 s: after
/// `bus.mit_timeout_s` its actuators apply `bus.mit_on_timeout`, a fault in
/// summary.json's problems with its tick; the rest of the robot walks on,
/// and leg 1 takes its commands again when they come back.
#[test]
fn a_silent_master_times_the_actuators_out_by_the_policy() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let mut torques = Vec::new();
    for policy in ["zero", "hold", "damp"] {
        let cfg = config(&[
            "run.duration_s=2",
            "bus.profile=\"mit\"",
            "bus.mit_timeout_s=0.05",
            &format!("bus.mit_on_timeout=\"{policy}\""),
            "faults.silence_leg=1",
            "faults.silence_from_s=1",
            "faults.silence_duration_s=0.5",
        ]);
        let out = dir.join(format!("mit-timeout-{policy}"));
        let opts = RunOptions {
            out: out.clone(),
            force: true,
            ..Default::default()
        };
        let o = walk(&cfg, &opts);
        let s = &o.summary;
        assert_eq!(s.status.name(), "faulted", "{policy}: {:?}", s.problems);
        let p: Vec<_> = s
            .problems
            .iter()
            .filter(|p| p.kind == "leg_fault")
            .collect();
        assert_eq!(p.len(), 1, "{policy}: {:?}", s.problems);
        // Silent from tick 200; ten ticks of 5 ms without a command.
        assert_eq!((p[0].tick, p[0].leg), (210, Some(1)), "{policy}");
        assert!(p[0].message.contains("MASTER_TIMEOUT"), "{}", p[0].message);
        assert!(
            s.state_changes
                .iter()
                .any(|c| c.leg == 1 && c.state == "RUNNING" && c.tick == 300),
            "{policy}: {:?}",
            s.state_changes
        );
        // Leg 1's hip torque in the timeout, tick 250.
        let csv = std::fs::read_to_string(out.join("ticks.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let c = header.iter().position(|h| *h == "leg1_tau1").unwrap();
        let v = header.iter().position(|h| *h == "leg1_theta1_dot").unwrap();
        let row: Vec<&str> = csv.lines().nth(1 + 250).unwrap().split(',').collect();
        torques.push(row[c].parse::<f64>().unwrap());
        if policy == "damp" {
            // kd 20 against the joint's rate: a brake.
            let (tau, rate) = (torques[2], row[v].parse::<f64>().unwrap());
            assert!(
                rate.abs() > 0.01 && tau * rate < 0.0,
                "damp: {tau} N m at {rate} rad/s"
            );
            assert!(
                (tau + 20.0 * rate).abs() < 0.5 * (20.0 * rate).abs(),
                "damp: {tau} N m at {rate} rad/s"
            );
        }
    }
    let [zero, hold, damp] = torques[..] else {
        unreachable!()
    };
    assert_eq!(zero, 0.0, "zero: no torque");
    assert!(
        hold.abs() > 1.0,
        "hold: the last set point still pulls ({hold} N m)"
    );
    assert!(damp != 0.0 && damp != hold, "damp brakes ({damp} N m)");
}

/// In real time (`run.mode = "realtime"`) the same master walks the robot
/// too: the plant paces by the wall clock, the actuators' loop as in
/// lockstep.
#[test]
fn the_mit_walk_runs_in_real_time() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let cfg = config(&[
        "run.duration_s=1",
        "run.mode=\"realtime\"",
        "run.log=\"none\"",
        "bus.profile=\"mit\"",
    ]);
    let opts = RunOptions {
        out: dir.join("mit-realtime"),
        force: true,
        ..Default::default()
    };
    let o = walk(&cfg, &opts);
    let s = &o.summary;
    assert!(o.failure.is_none(), "{:?}", o.failure);
    assert_eq!(s.status.name(), "completed", "{:?}", s.problems);
    assert_eq!(s.ticks, 200);
    assert!(s.distance_m > 0.9, "walked {} m in 1 s", s.distance_m);
}

/// With `bus.mit_ids` the joints listen and reply on those identifiers: a
/// master on them walks the robot, frame for frame the same run.
#[test]
fn the_joints_listen_on_bus_mit_ids() {
    use hil_engine::transport::{LinkError, Port, PortInfo};
    use protocol::CanFrame;
    /// The in-process master with its joint i spoken to on `ids[i]`.
    struct Renamed(MitMaster, Vec<u16>, Vec<CanFrame>);
    impl Port for Renamed {
        fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
            for f in frames {
                let j = self
                    .1
                    .iter()
                    .position(|&id| id == u16::from(f.payload()[0]))
                    .expect("a reply from a listed joint");
                assert_eq!(f.raw_id(), 0);
                let mut d = f.payload().to_vec();
                d[0] = j as u8 + 1;
                self.0.send(tick, &[CanFrame::new(0, &d).unwrap()])?;
            }
            if frames.is_empty() {
                self.0.send(tick, frames)?;
            }
            Ok(())
        }
        fn recv(
            &mut self,
            deadline: std::time::Instant,
            out: &mut Vec<CanFrame>,
        ) -> Result<(), LinkError> {
            self.2.clear();
            self.0.recv(deadline, &mut self.2)?;
            for f in &self.2 {
                out.push(CanFrame::new(self.1[usize::from(f.raw_id()) - 1], f.payload()).unwrap());
            }
            Ok(())
        }
        fn info(&self) -> PortInfo<'_> {
            self.0.info()
        }
    }
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let mut hashes = Vec::new();
    for ids in ["", "11,12,21,22,31,32,41,42,51,52,61,62"] {
        let cfg = config(&[
            "run.duration_s=0.5",
            "bus.profile=\"mit\"",
            &format!("bus.mit_ids=\"{ids}\""),
        ]);
        let list: Vec<u16> = (0..12).map(|j| cfg.bus.settings.mit_ids.id(j)).collect();
        let opts = RunOptions {
            out: dir.join(format!("mit-ids-{}", ids.len())),
            force: true,
            ..Default::default()
        };
        let mut master = Some(Renamed(
            MitMaster::new(&cfg.legs, cfg.bus.settings.mit_ranges, GAINS),
            list,
            Vec::new(),
        ));
        let o = run_over(&cfg, &opts, &mut |_, _| {
            Ok(Link::of(Box::new(master.take().expect("opened once"))))
        })
        .expect("the run runs");
        assert_eq!(
            o.summary.status.name(),
            "completed",
            "{:?}",
            o.summary.problems
        );
        assert_eq!(o.summary.bus.frames_rejected, 0);
        hashes.push(o.summary.log_sha256.clone());
    }
    assert_eq!(hashes[0], hashes[1]);
}

/// Fault injection on the MIT bus: 2 % of the master's frames lost. A leg
/// whose joint command was lost misses its tick, the actuators keep their
/// last set point; the robot walks on, and the same seed gives the same run.
#[test]
fn lost_frames_on_the_mit_bus_are_injected_deterministically() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let mut runs = Vec::new();
    for i in 0..2 {
        let cfg = config(&[
            "run.duration_s=1",
            "bus.profile=\"mit\"",
            "faults.up_loss=0.02",
            "run.expect_faults=true",
        ]);
        let opts = RunOptions {
            out: dir.join(format!("mit-loss-{i}")),
            force: true,
            ..Default::default()
        };
        let o = walk(&cfg, &opts);
        assert!(o.failure.is_none(), "{:?}", o.failure);
        runs.push(o.summary);
    }
    let s = &runs[0];
    // Expected faults: the missing commands are the run's one problem.
    assert_eq!(s.status.name(), "faulted");
    assert!(s.faults_expected);
    assert!(
        s.problems.iter().all(|p| p.kind == "missing_commands"),
        "{:?}",
        s.problems
    );
    assert!(s.missing_commands > 0, "some legs missed a tick");
    assert!(s.distance_m > 0.9, "walked {} m", s.distance_m);
    assert_eq!(s.log_sha256, runs[1].log_sha256);
    // Tick 0 enables and zeroes: spared by the faults, every joint is on.
    let a = std::fs::read_to_string(dir.join("mit-loss-0/actuators.csv")).unwrap();
    let header: Vec<&str> = a.lines().next().unwrap().split(',').collect();
    let last: Vec<&str> = a.lines().last().unwrap().split(',').collect();
    for j in 1..=12 {
        let c = header
            .iter()
            .position(|h| *h == format!("joint{j}_enabled"))
            .unwrap();
        assert_eq!(
            last[c].parse::<f64>(),
            Ok(1.0),
            "joint {j} in motor mode at the end"
        );
    }
}
