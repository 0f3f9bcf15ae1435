//! Ctrl-C stops a run at a tick boundary and leaves complete logs up to it,
//! with the summary marked stopped and exit status 130.

mod common;

use std::process::{Command, Stdio};

#[test]
fn sigint_leaves_complete_logs_a_stopped_summary_and_exit_130() {
    let dir = common::scratch("interrupt");
    let child = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(["run", "--quiet", "--duration", "600", "--out"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    common::wait_for_ticks(&dir);
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("stopped: at tick"), "{err}");
    let s = common::summary(&dir);
    assert_eq!(s["status"], "stopped");
    let ticks = s["ticks"].as_u64().unwrap();
    assert!(ticks > 0 && ticks < 1_200_000);
    let csv = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = csv.lines();
    let columns = lines.next().unwrap().split(',').count();
    let mut rows = 0;
    for l in lines {
        assert_eq!(l.split(',').count(), columns, "row {rows} is incomplete");
        rows += 1;
    }
    assert_eq!(rows, ticks, "every tick up to the interruption is logged");
    assert!(csv.ends_with('\n'));
    assert_eq!(
        s["log_sha256"].as_str().unwrap(),
        common::sha256(&dir.join("ticks.csv"))
    );
}

#[test]
fn sigkill_leaves_a_log_whose_complete_rows_read_back() {
    let dir = common::scratch("sigkill");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(["run", "--quiet", "--duration", "600", "--out"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    common::wait_for_ticks(&dir);
    child.kill().unwrap();
    child.wait().unwrap();
    // No summary: the process had no chance. The kill may land in the
    // middle of a write, so the last line may be cut; every complete row
    // before it must be valid.
    let csv = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = csv.lines();
    let columns = lines.next().unwrap().split(',').count();
    let all: Vec<&str> = lines.collect();
    let complete: Vec<&str> = all
        .iter()
        .copied()
        .filter(|l| l.split(',').count() == columns)
        .collect();
    assert!(!complete.is_empty());
    assert!(
        all.len() - complete.len() <= 1,
        "only the last line may be cut"
    );
    assert!(
        all[..complete.len()] == complete[..],
        "the cut line, if any, is the last"
    );
    for l in &complete {
        assert!(
            l.split(',').all(|c| c.parse::<f64>().is_ok()),
            "row {l:.60}..."
        );
    }
    // hil reads it back for plots.
    let out = common::hil(&["plot", dir.to_str().unwrap(), "--signal", "body_y"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
