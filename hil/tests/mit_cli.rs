//! The MIT profile on the command line: `hil budget --profile mit` gives
//! each bus's joints and load at the chosen master cycle; a cycle over the
//! load limit, and the commands that run this project's leg firmware, are
//! refused with the reason (exit 2).

use std::process::Command;

fn hil(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(args)
        .output()
        .expect("hil runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn budget_chooses_the_fastest_cycle_under_the_load_limit() {
    let (code, out, err) = hil(&["budget", "--profile", "mit", "--transport", "can:vxcan1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("master cycle 200 Hz"), "{out}");
    assert!(
        out.contains("bus vxcan1: legs 1-6, joints 1,2,3,4,5,6,7,8,9,10,11,12, 60.0 % load"),
        "{out}"
    );
    let six = "can:vcan0,vcan1,vcan2,vcan3,vcan4,vcan5";
    let (code, out, err) = hil(&["budget", "--profile", "mit", "--transport", six]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("master cycle 1250 Hz"), "{out}");
    assert!(
        out.contains("bus vcan5: legs 6, joints 11,12, 62.5 % load"),
        "{out}"
    );
    let (code, _, err) = hil(&[
        "budget",
        "--profile",
        "mit",
        "--transport",
        "can:vxcan1",
        "--set",
        "bus.cycle_hz=250",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("bus.cycle_hz: bus vxcan1 would carry legs 1-6 of the mit profile at 250 Hz: 75.0 % worst-case load"), "{err}");
    let (code, _, err) = hil(&["budget", "--profile", "mit", "--set", "bus.cycle_hz=300"]);
    assert_eq!(code, 2);
    assert!(err.contains("divides the plant rate 20000 Hz"), "{err}");
    // A plant rate whose period is not exact in binary (1 / 25 kHz).
    let (code, out, err) = hil(&[
        "budget",
        "--profile",
        "mit",
        "--set",
        "controller.plant_rate_hz=25000",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("master cycle 200 Hz") && out.contains("125 plant steps per cycle"),
        "{out}"
    );
    let (code, _, err) = hil(&["budget", "--profile", "mit", "--set", "bus.mit_master_id=3"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bus.mit_master_id") && err.contains("an identifier no joint listens on"),
        "{err}"
    );
    let (code, _, err) = hil(&["budget", "--set", "bus.cycle_hz=1000"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("the hil profile's cycle is controller.control_rate_hz"),
        "{err}"
    );
}

#[test]
fn the_firmware_commands_refuse_the_mit_profile_with_the_reason() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mit-cli");
    let out = dir.to_str().unwrap();
    let (code, _, err) = hil(&["run", "--profile", "mit", "--out", out, "--force"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`hil run` starts this project's leg controllers"),
        "{err}"
    );
    let (code, _, err) = hil(&[
        "plant",
        "--profile",
        "mit",
        "--transport",
        "pty",
        "--out",
        out,
        "--force",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("give --transport can:IF"), "{err}");
    let (code, _, err) = hil(&[
        "controller",
        "--profile",
        "mit",
        "--transport",
        "can:vcan0",
        "--legs",
        "1-6",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("`hil controller` runs this project's leg firmware"),
        "{err}"
    );
    let (code, _, err) = hil(&["budget", "--profile", "ethercat"]);
    assert_eq!(code, 2);
    assert!(err.contains("one of hil, mit, dbc, cia402"), "{err}");
}

#[test]
fn the_joints_take_the_identifiers_of_bus_mit_ids() {
    let ids = "11,12,21,22,31,32,41,42,51,52,61,62";
    let set = format!("bus.mit_ids=\"{ids}\"");
    let six = "can:vcan0,vcan1,vcan2,vcan3,vcan4,vcan5";
    let (code, out, err) = hil(&[
        "budget",
        "--profile",
        "mit",
        "--transport",
        six,
        "--set",
        &set,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("bus vcan2: legs 3, joints 31,32, "), "{out}");
    let (code, out, err) = hil(&["dbc", "--profile", "mit", "--set", &set]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("BO_ 62 MIT_COMMAND_JOINT12: 8 MASTER"),
        "{out}"
    );
    for (bad, why) in [
        ("1,2,3", "one identifier per joint: 12 for 6 legs, 3 given"),
        ("1,2,3,4,5,6,7,8,9,10,11,11", "11 is given twice (joint 12)"),
        (
            "0,2,3,4,5,6,7,8,9,10,11,12",
            "identifiers 1..255; \"0\" is not one",
        ),
        ("1,2,3,4,5,6,7,8,9,10,11,300", "\"300\" is not one"),
    ] {
        let set = format!("bus.mit_ids=\"{bad}\"");
        let (code, _, err) = hil(&["budget", "--profile", "mit", "--set", &set]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("bus.mit_ids") && err.contains(why),
            "{bad}: {err}"
        );
    }
    let (code, _, err) = hil(&[
        "budget",
        "--profile",
        "mit",
        "--set",
        "bus.mit_ids=\"1,2,3,4,5,6,7,8,9,10,11,12\"",
        "--set",
        "bus.mit_master_id=5",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("other than the replies' bus.mit_master_id = 5"),
        "{err}"
    );
}
