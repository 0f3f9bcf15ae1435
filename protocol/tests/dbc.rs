//! The DBC names every frame, and the committed one (generated with the
//! controller's names, checked against the generator in hil-engine's
//! tests) decodes frames as the crate does, by an independent parser.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use protocol::wire::state::StatusByte;
use protocol::*;

fn dbc_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("hexapod.dbc")
}

#[test]
fn dbc_mentions_every_frame_of_a_hexapod() {
    // The names of the codes come from the controller; any will do here.
    let names = protocol::dbc::Names {
        gait: &["G0", "G1"],
        trajectory: &["T0"],
        time_origin: &["O0", "O1"],
        law: &["L0", "L1", "L2"],
    };
    let text = protocol::dbc::dbc(6, names).to_string();
    for f in Function::ALL {
        let nodes: Vec<u8> = (0..=6).filter(|&n| f.node_allowed(n)).collect();
        for n in nodes {
            let id = protocol::id::pack(f, n).unwrap();
            assert!(
                text.contains(&format!("\nBO_ {id} ")),
                "no BO_ for {f:?} node {n}"
            );
        }
    }
}

/// Frames with known physical values, as `id data expected-signals` lines for the Python check.
fn sample_frames() -> String {
    let mut out = String::new();
    let mut line = |m: &Message, node: u8, expect: &str| {
        let f = m.emit(node).unwrap();
        let hex: String = f.payload().iter().map(|b| format!("{b:02X}")).collect();
        writeln!(out, "{:03X} {} {}", f.raw_id(), hex, expect).unwrap();
    };
    line(&Message::Sync(SyncRepr::for_tick(70_000)), 0, "COUNTER=161");
    line(&Message::Clock(ClockRepr { tick: 70_000 }), 0, "TICK=70000");
    let s = SensorRepr {
        theta: [Some(0.5123), Some(-1.2345)],
        force_counts: [Some(-12.0), Some(480.0)],
        seq: 9,
    };
    line(
        &Message::Sensor(s),
        3,
        "THETA1=0.5123 THETA2=-1.2345 FX=-12 FY=480 SEQ4=9",
    );
    let s = SensorRepr {
        theta: [None, Some(1.6383)],
        force_counts: [Some(-16383.0), None],
        seq: 0,
    };
    line(
        &Message::Sensor(s),
        6,
        "THETA1=NOT_AVAILABLE THETA2=1.6383 FX=-16383 FY=NOT_AVAILABLE SEQ4=0",
    );
    // Every i15 field at an end of its range, each spanning a byte boundary.
    let s = SensorRepr {
        theta: [Some(-1.6383), Some(1.6383)],
        force_counts: [Some(16383.0), Some(-16383.0)],
        seq: 15,
    };
    line(
        &Message::Sensor(s),
        1,
        "THETA1=-1.6383 THETA2=1.6383 FX=16383 FY=-16383 SEQ4=15",
    );
    let c = CommandRepr {
        tau: [Some(-399.98), Some(12.34)],
        seq: 255,
        status: StatusByte {
            state: NodeState::Running,
            fault: FaultCode::None,
            saturated: [true, false],
        },
    };
    line(
        &Message::Command(c),
        1,
        "TAU1=-399.98 TAU2=12.34 SEQ8=255 STATE=RUNNING FAULT=NONE SAT1=1 SAT2=0",
    );
    let st = StatusRepr {
        status: StatusByte {
            state: NodeState::Fault,
            fault: FaultCode::Watchdog,
            saturated: [false, true],
        },
        event_tick: 123_456,
        missed: 7,
        rejected: 2,
        faults: 1,
    };
    line(
        &Message::Status(st),
        2,
        "STATE=FAULT FAULT=WATCHDOG SAT1=0 SAT2=1 EVENT_TICK=123456 MISSED=7 REJECTED=2 FAULTS=1",
    );
    line(
        &Message::Heartbeat(HeartbeatRepr {
            state: NmtState::Operational,
        }),
        1,
        "NMT_STATE=OPERATIONAL",
    );
    line(
        &Message::Heartbeat(HeartbeatRepr {
            state: NmtState::BootUp,
        }),
        5,
        "NMT_STATE=BOOT_UP",
    );
    line(
        &Message::Config(ConfigRepr::from_f32(Param::DutyFactor, 0.75)),
        4,
        "INDEX=DUTY_FACTOR DUTY_FACTOR=0.75",
    );
    line(
        &Message::Config(ConfigRepr {
            param: Param::Gait,
            // 4: the controller's fifth gait.
            raw: 4,
        }),
        4,
        "INDEX=GAIT GAIT=BEPHC",
    );
    line(
        &Message::Config(ConfigRepr {
            param: Param::Trajectory,
            // 1: the controller's second trajectory.
            raw: 1,
        }),
        4,
        "INDEX=TRAJECTORY TRAJECTORY=SINE",
    );
    line(
        &Message::Config(ConfigRepr {
            param: Param::ForceLsb,
            raw: 2,
        }),
        4,
        "INDEX=FORCE_LSB FORCE_LSB=2",
    );
    line(
        &Message::Config(ConfigRepr {
            param: Param::Law,
            // 2: the controller's third law (pid).
            raw: 2,
        }),
        4,
        "INDEX=LAW LAW=PID",
    );
    line(
        &Message::Config(ConfigRepr::from_f32(Param::Kd2, 40.0)),
        4,
        "INDEX=KD2 KD2=40",
    );
    line(
        &Message::Config(ConfigRepr::from_f32(Param::Kp2, 4000.0)),
        4,
        "INDEX=KP2 KP2=4000",
    );
    line(
        &Message::ConfigCommit(CommitRepr {
            hash: 0xDEAD_BEEF,
            count: 25,
        }),
        4,
        "PROTO_VERSION=5 HASH=3735928559 COUNT=25",
    );
    line(
        &Message::ConfigAck(AckRepr {
            hash: 7,
            result: AckResult::HashMismatch,
        }),
        4,
        "PROTO_VERSION=5 HASH=7 RESULT=HASH_MISMATCH",
    );
    out
}

/// Runs tests/check_dbc.py with the test environment's Python and cantools
/// (`./dev setup` installs them); without them the test fails and says how
/// to get them.
#[test]
fn cantools_parses_the_dbc_and_decodes_like_the_crate() {
    let python = testkit::python(&["cantools"]);
    let dir = std::env::temp_dir().join(format!("protocol-dbc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let frames = dir.join("frames.txt");
    std::fs::write(&frames, sample_frames()).unwrap();
    let out = check_dbc(&python, &dbc_path(), &frames);
    let _ = std::fs::remove_dir_all(&dir);
    assert_cantools_passed(&out);
}

/// tests/check_dbc.py (cantools) on `dbc` and the frame list `frames`.
fn check_dbc(python: &Path, dbc: &Path, frames: &Path) -> std::process::Output {
    Command::new(python)
        .arg(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/check_dbc.py"))
        .arg(dbc)
        .arg(frames)
        .output()
        .unwrap()
}

fn assert_cantools_passed(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "cantools check failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A DBC written for FORCE_LSB = 2 N (`Dbc::with_force_lsb`, what `hil dbc`
/// writes for such a config) decodes the Sensor frames of such a bus to
/// newtons, by cantools; the committed one (factor 1) reads their counts.
#[test]
fn cantools_decodes_forces_in_newtons_with_a_dbc_of_that_force_lsb() {
    let names = protocol::dbc::Names {
        gait: &["G0"],
        trajectory: &["T0"],
        time_origin: &["O0"],
        law: &["L0"],
    };
    let text = protocol::dbc::dbc(6, names)
        .with_force_lsb(ForceLsb::N2)
        .to_string();
    assert!(
        text.contains(" SG_ FX : 30|15@1- (2,0) [-32766|32766] \"N\" LEG1\n")
            && text.contains(" SG_ FY : 45|15@1- (2,0) [-32766|32766] \"N\" LEG1\n"),
        "{text}"
    );
    let committed = std::fs::read_to_string(dbc_path()).unwrap();
    assert!(committed.contains(" SG_ FX : 30|15@1- (1,0) [-16383|16383] \"N\" LEG1\n"));
    let dir = std::env::temp_dir().join(format!("protocol-dbc-lsb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dbc = dir.join("lsb2.dbc");
    std::fs::write(&dbc, &text).unwrap();
    let mut frames = String::new();
    for (force, expect) in [
        ([Some(-12.0), Some(480.0)], "FX=-12 FY=480"),
        ([Some(32766.0), Some(-32766.0)], "FX=32766 FY=-32766"),
        ([None, Some(2.0)], "FX=NOT_AVAILABLE FY=2"),
    ] {
        let s = SensorRepr::from_newtons([Some(0.5), Some(-0.25)], force, ForceLsb::N2, 7);
        let f = Message::Sensor(s).emit(2).unwrap();
        let hex: String = f.payload().iter().map(|b| format!("{b:02X}")).collect();
        writeln!(
            frames,
            "{:03X} {hex} THETA1=0.5 THETA2=-0.25 {expect} SEQ4=7",
            f.raw_id()
        )
        .unwrap();
    }
    let list = dir.join("frames.txt");
    std::fs::write(&list, frames).unwrap();
    let out = check_dbc(&testkit::python(&["cantools"]), &dbc, &list);
    let _ = std::fs::remove_dir_all(&dir);
    assert_cantools_passed(&out);
}
