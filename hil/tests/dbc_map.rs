//! `hil plant --dbc FILE --map FILE` refuses a bad map before anything
//! runs: exit 2, the message naming the message and signal (and, for a
//! range, the range it would need); a good one passes the configuration.
//! The files are contrib/dbc-controller's, each refusal one edit of them.

use std::path::{Path, PathBuf};
use std::process::Command;

fn contrib(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../contrib/dbc-controller")
        .join(name)
}

/// `hil plant --dbc` with the DBC and map edited by `dbc_edit` and
/// `map_edit` ((from, to) pairs); its exit code and stderr.
fn plant(name: &str, dbc_edit: &[(&str, &str)], map_edit: &[(&str, &str)]) -> (i32, String) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("dbc-map-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let edit = |file: &str, edits: &[(&str, &str)]| {
        let mut text = std::fs::read_to_string(contrib(file)).unwrap();
        for (from, to) in edits {
            assert!(text.contains(from), "{file} has no {from:?}");
            text = text.replacen(from, to, 1);
        }
        let path = dir.join(file);
        std::fs::write(&path, text).unwrap();
        path
    };
    let (dbc, map) = (
        edit("robot.dbc", dbc_edit),
        edit("robot.map.toml", map_edit),
    );
    let out = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args([
            "plant",
            "--transport",
            "can:hil-no-such-if0",
            "--duration",
            "0.1",
        ])
        .arg("--dbc")
        .arg(&dbc)
        .arg("--map")
        .arg(&map)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn refused(name: &str, dbc: &[(&str, &str)], map: &[(&str, &str)], said: &[&str]) {
    let (code, err) = plant(name, dbc, map);
    assert_eq!(code, 2, "{name}: exit {code}: {err}");
    for s in said {
        assert!(err.contains(s), "{name}: {err:?} does not say {s:?}");
    }
    assert!(
        !err.contains("hil-no-such-if0"),
        "{name}: the map is refused before the bus is opened: {err}"
    );
}

#[test]
fn a_good_map_passes_to_the_bus() {
    let (code, err) = plant("good", &[], &[]);
    assert_eq!(code, 2, "{err}");
    // It got as far as the interface, which does not exist.
    assert!(err.contains("hil-no-such-if0"), "{err}");
}

#[test]
fn a_standard_and_an_extended_identifier_of_one_number_are_two() {
    // LEG2_TORQUE on the extended 0x310 (bit 31 set: 2147484432), LEG1_STATE
    // keeps the standard 0x310.
    let edits = [
        ("BO_ 2365522434 LEG2_TORQUE", "BO_ 2147484432 LEG2_TORQUE"),
        ("BO_ 2365522434 4;", "BO_ 2147484432 4;"),
    ];
    let (code, err) = plant("std-and-ext", &edits, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("hil-no-such-if0"), "{err}");
}

#[test]
fn a_signal_the_dbc_lacks() {
    refused(
        "lacks",
        &[],
        &[("LEG3_TORQUE.KNEE_TAU", "LEG3_TORQUE.KNEE_TQ")],
        &[
            "robot.map.toml",
            "leg 3 knee_torque",
            "message LEG3_TORQUE has no signal KNEE_TQ",
        ],
    );
    refused(
        "no-message",
        &[],
        &[("LEG2_STATE.HIP_ANG", "LEG2_STAT.HIP_ANG")],
        &["leg 2 hip_angle", "the DBC has no message LEG2_STAT"],
    );
}

#[test]
fn two_joints_on_one_signal() {
    refused(
        "twice",
        &[],
        &[(
            "knee_torque = \"LEG1_TORQUE.KNEE_TAU\"",
            "knee_torque = \"LEG1_TORQUE.HIP_TAU\"",
        )],
        &["leg 1 knee_torque and leg 1 hip_torque both name signal LEG1_TORQUE.HIP_TAU"],
    );
}

#[test]
fn an_identifier_used_twice() {
    // LEG2_TORQUE moved onto LEG1_TORQUE's extended identifier 0x0CFF0201
    // (the DBC writes it with bit 31: 2365522433).
    refused(
        "same-id",
        &[
            ("BO_ 2365522434 LEG2_TORQUE", "BO_ 2365522433 LEG2_TORQUE"),
            ("BO_ 2365522434 4;", "BO_ 2365522433 4;"),
        ],
        &[],
        &[
            "extended identifier 0xcff0201 is used twice: messages LEG1_TORQUE (line",
            "and LEG2_TORQUE (line",
        ],
    );
    // A standard identifier of LEG1_STATE's, 0x310 = 784, on FEET_12.
    refused(
        "same-std-id",
        &[
            ("BO_ 928 FEET_12", "BO_ 784 FEET_12"),
            ("BO_ 928 4;", "BO_ 784 4;"),
        ],
        &[],
        &[
            "identifier 0x310 is used twice: messages LEG1_STATE (line",
            "and FEET_12 (line",
        ],
    );
}

#[test]
fn a_range_too_small_names_the_range_needed() {
    // Leg 3's hip angle at 0.00001 rad per count holds +-0.32768 rad only.
    refused(
        "angle-range",
        &[(" SG_ HIP_ANG : 7|16@0- (0.0001,0) [-3.2768|3.2767] \"rad\" CTRL\n SG_ KNEE_ANG : 23|16@0- (0.0001,0) [-3.2768|3.2767] \"rad\" CTRL\n SG_ HIP_RATE : 39|16@0- (0.002,0) [-65.536|65.534] \"rad/s\" CTRL\n SG_ KNEE_RATE : 55|16@0- (0.002,0) [-65.536|65.534] \"rad/s\" CTRL\n\nBO_ 832", " SG_ HIP_ANG : 7|16@0- (1e-05,0) [0|0] \"rad\" CTRL\n SG_ KNEE_ANG : 23|16@0- (0.0001,0) [-3.2768|3.2767] \"rad\" CTRL\n SG_ HIP_RATE : 39|16@0- (0.002,0) [-65.536|65.534] \"rad/s\" CTRL\n SG_ KNEE_RATE : 55|16@0- (0.002,0) [-65.536|65.534] \"rad/s\" CTRL\n\nBO_ 832")],
        &[],
        &["leg 3 hip_angle: signal LEG3_STATE.HIP_ANG", "holds -0.32768..0.32767 rad", "it needs a range of at least -3.141592654..3.141592654 rad", "signed signal of 20 bits"],
    );
    // A rate bound beyond the rate signals' +-65.5 rad/s.
    refused(
        "rate-range",
        &[],
        &[("[tick]", "[ranges]\nrate_rad_s = 100\n\n[tick]")],
        &[
            "leg 1 hip_rate: signal LEG1_STATE.HIP_RATE",
            "holds -65.536..65.534 rad/s",
            "at least -100..100 rad/s",
        ],
    );
}

#[test]
fn a_map_for_another_robot_and_a_multiplexed_signal() {
    refused(
        "mux",
        &[(" SG_ TICK :", " SG_ TICK M :")],
        &[],
        &["robot.dbc: line 14: signal TICK is multiplexed (M)"],
    );
    refused(
        "unknown-key",
        &[],
        &[(
            "hip_angle = \"LEG1_STATE.HIP_ANG\"",
            "hip_angel = \"LEG1_STATE.HIP_ANG\"",
        )],
        &["robot.map.toml", "unknown field `hip_angel`"],
    );
}

#[test]
fn a_cycle_that_overloads_the_bus_is_refused_and_hil_budget_says_the_load() {
    let (dbc, map) = (contrib("robot.dbc"), contrib("robot.map.toml"));
    let hil = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_hil"))
            .args(args)
            .arg("--dbc")
            .arg(&dbc)
            .arg("--map")
            .arg(&map)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        (out.status.code().unwrap_or(-1), text)
    };
    let (code, said) = hil(&["budget"]);
    assert_eq!(code, 0, "{said}");
    assert!(said.contains("16 frames per cycle (10 sent by the plant, 6 commands), 2035 bits in the worst case; at 250 Hz on one bus of 1000000 bit/s: 50.9 % load"), "{said}");
    // At 500 kbit/s the 4 ms cycle's frames need 102 % of the bus.
    let (code, said) = hil(&[
        "plant",
        "--transport",
        "can:hil-no-such-if0",
        "--set",
        "bus.bitrate_bps=500000",
    ]);
    assert_eq!(code, 2, "{said}");
    assert!(said.contains("bus.cycle_hz: the DBC's 16 frames per cycle, 2035 bits in the worst case, at 250 Hz load the bus to 101.8 %"), "{said}");
    // bus.cycle_hz against the DBC's GenMsgCycleTime.
    let (code, said) = hil(&[
        "plant",
        "--transport",
        "can:hil-no-such-if0",
        "--set",
        "bus.cycle_hz=500",
    ]);
    assert_eq!(code, 2, "{said}");
    assert!(
        said.contains("500 Hz, while the DBC's mapped messages cycle at 250 Hz (GenMsgCycleTime)"),
        "{said}"
    );
}
