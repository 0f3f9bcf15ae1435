//! The candump log decodes with the DBC, by an independent parser
//! (Python cantools), to the values of ticks.csv within each signal's scale.

mod common;

use std::process::Command;

#[test]
fn bus_log_decodes_with_the_dbc_to_the_csv_values() {
    let dir = common::scratch("dbc-walk");
    common::run(&dir, &["--duration", "0.5"]);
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
