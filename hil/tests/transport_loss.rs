//! A transport that disappears ends the run with an error naming it, and
//! the logs up to that tick are kept.

mod common;

use std::process::{Command, Stdio};

#[test]
fn a_dead_controller_process_ends_the_run_with_its_name_and_keeps_the_logs() {
    let dir = common::scratch("transport-loss");
    let child = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args([
            "run",
            "--quiet",
            "--transport",
            "pty",
            "--duration",
            "600",
            "--out",
        ])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    common::wait_for_ticks(&dir);
    // Kill the controller side (the `hil controller` child serving the PTY).
    let config = dir.join("config.toml");
    let killed = Command::new("pkill")
        .args([
            "-KILL",
            "-f",
            &format!("controller --config {}", config.display()),
        ])
        .status()
        .unwrap();
    assert!(
        killed.success(),
        "the controller process was found and killed"
    );
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("controller process exited"), "{err}");
    assert!(err.contains("pty"), "the error names the transport: {err}");
    let s = common::summary(&dir);
    assert_eq!(s["status"], "failed");
    let rows = std::fs::read_to_string(dir.join("ticks.csv"))
        .unwrap()
        .lines()
        .count() as u64;
    assert_eq!(
        rows,
        1 + s["ticks"].as_u64().unwrap(),
        "every completed tick is logged"
    );
}
