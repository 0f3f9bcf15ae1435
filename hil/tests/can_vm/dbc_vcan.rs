//! A controller of a team's own (contrib/dbc-controller/walk.py: cantools
//! and python-can, its own DBC with Motorola signals, other identifiers
//! and scales) walks the robot of `hil plant --dbc robot.dbc --map
//! robot.map.toml` 3 s in lockstep over vcan0 in the test VM (`./dev vm`,
//! tests/vm/README.md); cantools decodes every frame of the run's bus.log
//! with that DBC. Always in the VM, on any host: the route is the same.

use std::path::Path;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

#[test]
fn a_cantools_controller_walks_the_robot_on_its_own_dbc_over_virtual_can() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("dbc-vcan");
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(format!("{ROOT}/dev"))
        .current_dir(ROOT)
        .args([
            "vm",
            "--",
            "python",
            "contrib/dbc-controller/walk.py",
            "--out",
        ])
        .arg(&out)
        .env("HIL_BIN", env!("CARGO_BIN_EXE_hil"))
        .env("VM_TIMEOUT", "400")
        .output()
        .expect("./dev vm starts");
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        run.status.success(),
        "./dev vm: {:?}\n{stdout}\n{stderr}",
        run.status
    );
    assert!(stdout.contains("completed 750 ticks"), "{stdout}\n{stderr}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    eprintln!(
        "dbc over vcan: {} m, body height {} m",
        summary["distance_m"], summary["mean_body_height_m"]
    );
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["bus"]["commands_used"], 750 * 6);
    assert_eq!(summary["bus"]["frames_rejected"], 0);
    // The firmware's default walk: 2.964 m at 0.895 m.
    let d = summary["distance_m"].as_f64().unwrap();
    assert!((d - 2.964).abs() <= 0.05 * 2.964, "{d} m");
    let h = summary["mean_body_height_m"].as_f64().unwrap();
    assert!((h - 0.895).abs() <= 0.01, "{h} m");

    // cantools decodes every frame of bus.log with the controller's DBC.
    let python = testkit::python(&["cantools"]);
    let dir = format!("{ROOT}/contrib/dbc-controller");
    let check = Command::new(python)
        .arg(format!("{dir}/check_log.py"))
        .arg(format!("{dir}/robot.dbc"))
        .arg(out.join("bus.log"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&check.stdout);
    assert!(
        check.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&check.stderr)
    );
    eprintln!("{said}");
    assert!(said.starts_with("12000 frames decoded"), "{said}");
    // Over SocketCAN both ways in 29 bits: the plant's tick and the
    // controller's torques are extended frames, the states standard.
    let log = std::fs::read_to_string(out.join("bus.log")).unwrap();
    let lines = |id: &str| log.lines().filter(|l| l.contains(id)).count();
    assert_eq!(lines(" 00FF0080#"), 750);
    assert_eq!(lines(" 0CFF0206#"), 750);
    assert_eq!(lines(" 360#"), 750);
}
