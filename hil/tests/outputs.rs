//! What the outputs say of themselves (issue 35, item 9 in part): a bad
//! `--out` is refused before anything is said of the run; a run without
//! ticks.csv prints no empty hash line; `hil plant --help` does not offer
//! the in-process default that `hil plant` refuses.

mod common;

#[test]
fn a_bad_out_is_refused_before_the_logs_are_announced() {
    let dir = common::scratch("outputs-file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"mine").unwrap();
    let out = common::hil(&["run", "--out", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("is a file, not a folder"), "{err}");
    assert!(!err.contains("logs expected"), "{err}");
    assert_eq!(std::fs::read(&file).unwrap(), b"mine");
}

#[test]
fn a_run_without_ticks_csv_prints_its_rows_hash_not_an_empty_sha() {
    let dir = common::scratch("outputs-mcap");
    let out = common::hil(&[
        "run",
        "--log",
        "mcap",
        "--duration",
        "0.05",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!text.contains("ticks.csv sha256"), "{text}");
    let hash = common::summary(&dir)["rows_hash"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        text.contains(&format!("no ticks.csv; rows hash {hash}")),
        "{text}"
    );
}

#[test]
fn plant_help_names_the_buses_it_takes() {
    let out = common::hil(&["plant", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("--transport"))
        .unwrap();
    assert!(!line.contains("default inproc"), "{line}");
    assert!(line.contains("pty, qemu, serial:PATH or can:"), "{line}");
}

/// `--out` naming a file, and a JUnit report that cannot be written, are
/// refused before any work, exit 2 with a sentence, in every command.
#[test]
fn every_command_refuses_an_unusable_output_before_its_work() {
    let dir = common::scratch("outputs-paths");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"mine").unwrap();
    let f = file.to_str().unwrap();
    let junit = file.join("report.xml");
    let scenarios = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios");
    for (args, says) in [
        (
            vec!["reproduce", "--out", f],
            format!("--out {f}: is a file, not a folder"),
        ),
        (
            vec![
                "sweep",
                "--quiet",
                "--out",
                f,
                "--set-grid",
                "locomotion.duty_factor=[0.5,0.6]",
                "--duration",
                "0.25",
            ],
            format!("--out {f}: is a file, not a folder"),
        ),
        (
            vec!["test", scenarios, "--junit", junit.to_str().unwrap()],
            "--junit".to_string(),
        ),
    ] {
        let out = common::hil(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(&says), "{args:?}: {err}");
        assert!(
            !String::from_utf8_lossy(&out.stdout).contains("passed"),
            "{args:?} ran first"
        );
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"mine");
}

/// `hil plot` on a misspelt column names the closest one; on a run that
/// wrote run.mcap alone it says so instead of "No such file".
#[test]
fn plot_names_the_closest_column_and_an_mcap_only_run() {
    let dir = common::scratch("outputs-plot");
    let d = dir.to_str().unwrap();
    let out = common::hil(&["run", "--duration", "0.05", "--out", d]);
    assert!(out.status.success());
    let out = common::hil(&["plot", d, "--signal", "leg1_thta1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("did you mean leg1_theta1"), "{err}");
    let out = common::hil(&["run", "--duration", "0.05", "--log", "mcap", "--out", d]);
    assert!(out.status.success());
    let out = common::hil(&["plot", d, "--signal", "leg1_theta1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("this run wrote run.mcap only") && !err.contains("No such file"),
        "{err}"
    );
}
