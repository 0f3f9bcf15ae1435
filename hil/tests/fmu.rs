//! `hil fmu` judged by FMPy, an FMI importer this project did not write
//! (tests/scripts/check_fmu.py): the FMU of either standard validates;
//! driven by a PD of the script's own it stands 3 s with the weight on its
//! feet; fed a run's torques it gives that run's ticks.csv bit for bit; bad
//! calls get FMI's error status and a message naming what was wrong.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds the FMU of FMI `version` into `dir`.
fn fmu(dir: &Path, version: &str, extra: &[&str]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join(format!("hexapod{version}.fmu"));
    let mut args = vec!["fmu", "--fmi", version, "--out", path.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = common::hil(&args);
    assert!(
        out.status.success(),
        "hil {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains(&format!("FMI {version}.0")));
    path
}

/// Runs FMPy's python with `args`; its output, after asserting success.
fn python(args: &[&str]) -> String {
    let out = Command::new(testkit::python(&["fmpy"]))
        .args(args)
        .output()
        .expect("the test environment's python runs");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "python {args:?}:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

fn check(mode: &str, fmu: &Path, extra: &[&str]) -> String {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scripts/check_fmu.py");
    let mut args = vec![script, mode, fmu.to_str().unwrap()];
    args.extend_from_slice(extra);
    let text = python(&args);
    assert!(text.contains("\n0 failed"), "{text}");
    text
}

#[test]
fn both_standards_validate_with_fmpy_and_stand_under_a_pd_of_fmpys_master() {
    let dir = common::scratch("fmu-stand");
    for v in ["2", "3"] {
        let f = fmu(&dir, v, &[]);
        let text = python(&["-m", "fmpy", "validate", f.to_str().unwrap()]);
        assert!(text.contains("No problems found"), "FMI {v}: {text}");
        let text = check("stand", &f, &[]);
        assert!(text.contains("faulted False, fell False"), "{text}");
    }
}

#[test]
fn fed_a_runs_torques_the_fmu_gives_its_ticks_csv_bit_for_bit() {
    let dir = common::scratch("fmu-replay");
    let run = dir.join("run");
    common::run(&run, &["--duration", "1"]);
    for v in ["2", "3"] {
        let f = fmu(&dir, v, &[]);
        let text = check("replay", &f, &[run.to_str().unwrap()]);
        assert!(text.contains("2000 rows x 90 outputs equal"), "{text}");
    }
    // The FMU of another configuration is another plant: a soil changes it.
    let f = fmu(&dir.join("sand"), "2", &["--set", "plant.soil=sand"]);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scripts/check_fmu.py");
    let out = Command::new(testkit::python(&["fmpy"]))
        .args([script, "replay", f.to_str().unwrap(), run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        !out.status.success(),
        "the sand FMU reproduced the default ground's run"
    );
}

#[test]
fn bad_calls_get_fmis_error_status_and_a_message_naming_them() {
    let dir = common::scratch("fmu-errors");
    for v in ["2", "3"] {
        let f = fmu(&dir, v, &[]);
        let text = check("errors", &f, &[]);
        assert!(text.contains("joint.backlash_rad[0] = 7"), "{text}");
        assert!(text.contains("not a whole number of plant steps"), "{text}");
        assert!(text.contains("before ExitInitializationMode"), "{text}");
    }
}

#[test]
fn bad_flags_and_a_missing_library_are_refused_before_any_work() {
    let dir = common::scratch("fmu-flags");
    std::fs::create_dir_all(&dir).unwrap();
    let out_fmu = dir.join("x.fmu");
    let o = out_fmu.to_str().unwrap();
    for (args, words) in [
        (vec!["fmu", "--fmi", "4", "--out", o], "--fmi 4"),
        (
            vec!["fmu", "--out", dir.join("x.zip").to_str().unwrap()],
            ".fmu",
        ),
        (vec!["fmu", "--out", dir.to_str().unwrap()], "is a folder"),
        (
            vec!["fmu", "--out", o, "--set", "joint.backlash_rad=9"],
            "joint.backlash_rad",
        ),
    ] {
        let out = common::hil(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: {err}");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(["fmu", "--out", o])
        .env("HIL_FMU_LIBRARY", dir.join("none.so"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("HIL_FMU_LIBRARY") && err.contains("none.so"),
        "{err}"
    );
    assert!(!out_fmu.exists(), "a refused call wrote the FMU");
}
