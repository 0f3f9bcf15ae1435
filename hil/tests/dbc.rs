//! The candump log decodes with the DBC, by an independent parser
//! (Python cantools), to the values of ticks.csv within each signal's scale.

mod common;

use std::process::Command;

#[test]
fn bus_log_decodes_with_the_dbc_to_the_csv_values() {
    let dir = common::scratch("dbc-walk");
    // ticks.csv's fx, fy are the plant's force at the tick: the Sensor
    // frames carry that with the point-sampled sensor.
    common::run(
        &dir,
        &["--duration", "0.5", "--set", "sensor.force_filter=sample"],
    );
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let out = Command::new(testkit::python(&["cantools"]))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/scripts/decode_candump.py"
        ))
        .arg(format!("{root}/protocol/hexapod.dbc"))
        .arg(&dir)
        .output()
        .expect("the test environment's python runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}\n{err}");
    assert!(text.contains(" 0 failed"), "{text}");
    // 1000 ticks x 6 legs, 2 command signals + 4 sensor signals each.
    assert!(text.contains("36000 passed"), "{text}");
}

#[test]
fn bus_log_at_2_n_per_count_decodes_with_the_dbc_hil_dbc_writes_for_it() {
    // `hil dbc` with the run's configuration writes FX and FY at factor 2;
    // cantools then reads the newtons of ticks.csv (within a count, 1 N) from
    // the bus log, whose Sensor forces are counts of 2 N.
    let dir = common::scratch("dbc-walk-lsb2");
    let set = ["--set", "controller.force_lsb_n=2"];
    common::run(
        &dir,
        &[
            "--duration",
            "0.5",
            set[0],
            set[1],
            "--set",
            "sensor.force_filter=sample",
        ],
    );
    let dbc = common::hil(&["dbc", set[0], set[1]]);
    assert!(
        dbc.status.success(),
        "{}",
        String::from_utf8_lossy(&dbc.stderr)
    );
    let text = String::from_utf8_lossy(&dbc.stdout).to_string();
    assert!(
        text.contains(" SG_ FY : 45|15@1- (2,0) [-32766|32766] \"N\""),
        "{text}"
    );
    let path = dir.join("lsb2.dbc");
    std::fs::write(&path, text).unwrap();
    let decode = |dbc: &std::path::Path| {
        Command::new(testkit::python(&["cantools"]))
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/scripts/decode_candump.py"
            ))
            .arg(dbc)
            .arg(&dir)
            .output()
            .expect("the test environment's python runs")
    };
    let out = decode(&path);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("36000 passed, 0 failed"), "{stdout}");
    // The control: the committed DBC (1 N per count) reads half the forces.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let out = decode(std::path::Path::new(&format!(
        "{root}/protocol/hexapod.dbc"
    )));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        !out.status.success() && stdout.contains("MISMATCH"),
        "{stdout}"
    );
}
