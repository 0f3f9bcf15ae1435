//! Bad input: every flag and key error names what is wrong and exits 2,
//! without a backtrace.

mod common;

fn bad(args: &[&str], must_contain: &[&str]) {
    let dir = common::scratch(&format!("cli-bad-{}", args.join("_").replace('/', "_")));
    let mut all = vec!["run", "--quiet", "--out", dir.to_str().unwrap()];
    all.extend_from_slice(args);
    let out = common::hil(&all);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "hil {all:?}: {err}");
    for m in must_contain {
        assert!(err.contains(m), "hil {all:?}: {err:?} lacks {m:?}");
    }
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    assert!(!dir.join("ticks.csv").exists(), "nothing runs on bad input");
}

#[test]
fn bad_flags_and_keys_are_named() {
    bad(
        &["--beta", "1.5"],
        &["--beta", "duty_factor", "1.5", "(0, 1)"],
    );
    bad(&["--gait", "trot"], &["--gait", "trot", "wg"]);
    bad(&["--soil", "marble"], &["marble", "compact-clay"]);
    bad(&["--joint", "rubber"], &["rubber"]);
    bad(&["--transport", "usb"], &["usb", "pty"]);
    bad(
        &["--set", "robot.body_mass_kg=-3"],
        &["robot.body_mass_kg", "-3"],
    );
    bad(&["--set", "robot.wings=2"], &["wings"]);
    bad(&["--set", "controller.alpha=[0.5, 1.2]"], &["alpha", "1.2"]);
    bad(&["--duration", "-1"], &["--duration", "-1"]);
    bad(&["--set", "nodot=1"], &["nodot"]);
    bad(&["--set", "pade.a=[1, 2, 3, 4, 5]"], &["pade.a", "Pade"]);
    // The Sensor frame's force resolution: a power of two from 1 to 8 N only.
    for v in ["3", "0", "16", "2.0"] {
        bad(
            &["--set", &format!("controller.force_lsb_n={v}")],
            &["controller.force_lsb_n", v, "one of 1, 2, 4, 8"],
        );
    }
}

#[test]
fn unreachable_plan_is_refused_before_the_run() {
    bad(
        &["--set", "locomotion.step_length_m=1.6"],
        &["leg", "unreachable", "step_length_m"],
    );
}

#[test]
fn missing_config_file_is_named() {
    bad(
        &["--config", "/nonexistent/run.toml"],
        &["/nonexistent/run.toml"],
    );
}

#[test]
fn pade_prints_table_iii() {
    let out = common::hil(&["pade", "--alpha", "0.5", "--order", "4"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a: Vec<f64> = v["a"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let b: Vec<f64> = v["b"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(a, [1.0, -2.25, 1.6875, -0.46875, 0.03515625]);
    assert_eq!(b, [1.0, -1.75, 0.9375, -0.15625, 0.00390625]);
    let out = common::hil(&["pade", "--alpha", "1.5"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn stiff_soil_at_20_khz_with_the_explicit_contact_is_refused_with_the_rate_needed() {
    // With `plant.contact_solver = "auto"` (the default) concrete's contact is stepped
    // implicitly and runs at 20 kHz; the explicit contact is refused.
    bad(
        &[
            "--soil",
            "concrete",
            "--ground",
            "linear",
            "--set",
            "plant.contact_solver=explicit",
        ],
        &["stability limit", "concrete", "controller.plant_rate_hz="],
    );
}

#[test]
fn a_leg_count_the_bus_cannot_address_is_refused() {
    bad(&["--set", "robot.legs=130"], &["robot.legs", "130"]);
}

#[test]
fn rt_host_shows_its_plan_without_changing_anything_and_refuses_a_missing_cpu() {
    let mask = std::fs::read_to_string("/sys/devices/virtual/workqueue/cpumask").ok();
    let out = common::hil(&["rt-host", "--cpu", "0"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    // One CPU: refused, naming it; two or more: the plan, nothing changed.
    match out.status.code() {
        Some(0) => assert!(
            text.contains("CPU 0 for real-time runs") && text.contains("nothing changed"),
            "{text}"
        ),
        _ => assert!(err.contains("one CPU"), "{err}"),
    }
    assert_eq!(
        std::fs::read_to_string("/sys/devices/virtual/workqueue/cpumask").ok(),
        mask
    );
    let out = common::hil(&["rt-host", "--cpu", "4000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an online CPU"));
    let out = common::hil(&["rt-host", "--workers", "sideways"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("on-cpu or off-cpu"));
}

#[test]
fn a_closed_stdout_does_not_fail_a_finished_run() {
    // `hil run | head -0`: the reader is gone before the summary is printed.
    let dir = common::scratch("cli-closed-stdout");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(["run", "--quiet", "--duration", "0.05", "--out"])
        .arg(&dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(dir.join("summary.json").exists() && dir.join("viewer.html").exists());
}
