//! run.mcap read by a reader this project did not write (the Python `mcap`
//! package, with `google.protobuf` decoding the schemas embedded in the
//! file) against ticks.csv and bus.log; the file is the same byte for byte
//! from run to run; `--log` chooses the logs and the rows' hash is the same
//! whichever is chosen.

mod common;

use std::process::Command;

#[test]
fn run_mcap_reads_with_the_mcap_package_as_ticks_csv_and_bus_log() {
    let dir = common::scratch("mcap-read");
    let s = common::run(&dir, &["--duration", "0.25", "--log", "csv,mcap"]);
    assert_eq!(s["log"], "csv,mcap");
    let out = Command::new(testkit::python(&["mcap", "google.protobuf"]))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/scripts/check_mcap.py"
        ))
        .arg(&dir)
        .output()
        .expect("the test environment's python runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}\n{err}");
    assert!(text.contains(" 0 failed"), "{text}");
    // 1 + 13 channels' schema checks and counts, times, values, frames, metadata.
    let passed: usize = text
        .lines()
        .last()
        .and_then(|l| l.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(passed >= 40, "{text}");
}

#[test]
fn two_runs_give_the_same_run_mcap_byte_for_byte() {
    let a = common::scratch("mcap-det-a");
    let b = common::scratch("mcap-det-b");
    common::run(&a, &["--duration", "0.5", "--log", "mcap"]);
    common::run(&b, &["--duration", "0.5", "--log", "mcap"]);
    let (fa, fb) = (
        std::fs::read(a.join("run.mcap")).unwrap(),
        std::fs::read(b.join("run.mcap")).unwrap(),
    );
    assert!(fa.len() > 10_000, "{} bytes", fa.len());
    assert!(fa == fb, "run.mcap differs between two lockstep runs");
    assert!(!a.join("ticks.csv").exists(), "--log mcap wrote ticks.csv");
}

#[test]
fn log_none_writes_no_log_and_the_same_rows_hash() {
    let csv = common::scratch("mcap-none-csv");
    let none = common::scratch("mcap-none");
    let sc = common::run(&csv, &["--duration", "0.5"]);
    let sn = common::run(&none, &["--duration", "0.5", "--log", "none"]);
    assert_eq!(sc["log"], "csv");
    assert_eq!(sc["log_sha256"], common::sha256(&csv.join("ticks.csv")));
    assert!(!none.join("ticks.csv").exists());
    assert!(!none.join("run.mcap").exists());
    assert!(none.join("bus.log").exists());
    assert_eq!(sn["log"], "none");
    assert_eq!(sn["log_sha256"], "");
    assert_eq!(sn["rows_hash"].as_str().map(str::len), Some(16));
    assert_eq!(sn["rows_hash"], sc["rows_hash"]);
    assert_eq!(sn["ticks"], sc["ticks"]);
}

#[test]
fn log_rate_keeps_every_nth_row_and_bad_words_are_named() {
    let dir = common::scratch("mcap-rate");
    let s = common::run(&dir, &["--duration", "0.5", "--log-rate", "10"]);
    assert_eq!(s["log_rate"], 10);
    let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    // 1000 ticks: rows 0, 10, ..., 990 and the header.
    assert_eq!(text.lines().count(), 1 + 100);
    assert!(
        text.lines().nth(2).unwrap().starts_with("0.005,"),
        "{text:.200}"
    );
    let out = common::hil(&[
        "run",
        "--quiet",
        "--out",
        "/nonexistent/x",
        "--log",
        "parquet",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("run.log") && err.contains("parquet") && err.contains("csv,mcap"),
        "{err}"
    );
    let out = common::hil(&[
        "run",
        "--quiet",
        "--out",
        "/nonexistent/x",
        "--log-rate",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("run.log_rate"), "{err}");
}

#[test]
fn a_signal_check_on_a_run_without_ticks_csv_fails_naming_run_log() {
    let dir = common::scratch("mcap-scenario-nolog");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("nolog.toml");
    std::fs::write(
        &file,
        "[scenario]\ndescription = \"a signal check without ticks.csv\"\nexpect = [\"max(leg*_missing) == 0\"]\n\n[run]\nduration_s = 0.1\nlog = \"none\"\n",
    )
    .unwrap();
    let runs = dir.join("runs");
    let out = common::hil(&[
        "test",
        file.to_str().unwrap(),
        "--out",
        runs.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("did not write (run.log = \"none\")") && text.contains("FAIL"),
        "{text}"
    );
}
