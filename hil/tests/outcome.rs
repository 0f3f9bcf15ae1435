//! Run folders and pre-run checks: a reused `--out` holds only the new
//! run's files; bad folders and devices are refused with exit 2 before
//! anything runs, and no folder is left behind; tracking is measured
//! relative to the body, so it stays flat with the run's length.

mod common;

use std::path::Path;

fn code(args: &[&str]) -> (Option<i32>, String) {
    let out = common::hil(args);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_reused_out_holds_only_the_new_runs_files() {
    let dir = common::scratch("outcome-reuse");
    let d = dir.to_str().unwrap();
    // A faulted run leaves faults.csv ...
    let (c, err) = code(&[
        "run",
        "--quiet",
        "-o",
        d,
        "--duration",
        "0.2",
        "--expect-faults",
        "--fault",
        "up_loss=0.1",
    ]);
    assert_eq!(c, Some(0), "{err}");
    assert!(dir.join("faults.csv").exists());
    std::fs::write(dir.join("my-notes.txt"), "mine").unwrap();
    // ... which the next run into the same folder removes; the user's file stays.
    let (c, err) = code(&["run", "--quiet", "-o", d, "--duration", "0.2"]);
    assert_eq!(c, Some(0), "{err}");
    assert!(
        !dir.join("faults.csv").exists(),
        "an earlier run's faults.csv survived"
    );
    assert!(dir.join("my-notes.txt").exists());
    let s = common::summary(&dir);
    assert!(s["faults_injected"].is_null());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["hil_version"], env!("CARGO_PKG_VERSION"));
    assert!(run["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a == "--duration"));
    assert!(run["start_time_utc"].as_str().unwrap().ends_with('Z'));
}

#[test]
fn a_foreign_folder_is_refused_unless_forced() {
    let dir = common::scratch("outcome-foreign");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("thesis.tex"), "x").unwrap();
    let d = dir.to_str().unwrap();
    let (c, err) = code(&["run", "--quiet", "-o", d, "--duration", "0.1"]);
    assert_eq!(c, Some(2), "{err}");
    assert!(
        err.contains("not a run folder") && err.contains("thesis.tex"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "the folder was touched"
    );
    let (c, err) = code(&["run", "--quiet", "-o", d, "--duration", "0.1", "--force"]);
    assert_eq!(c, Some(0), "{err}");
    assert!(dir.join("summary.json").exists() && dir.join("thesis.tex").exists());
}

#[test]
fn bad_folders_and_devices_exit_2_and_leave_no_folder() {
    let base = common::scratch("outcome-pre");
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let fresh = |n: &str| base.join(n);
    let cases: Vec<(Vec<String>, &str, Option<&Path>)> = vec![
        (
            vec!["-o".into(), file.display().to_string()],
            "is a file",
            None,
        ),
        // Not creatable even for root.
        (
            vec!["-o".into(), "/proc/hil-out".into()],
            "cannot be created",
            None,
        ),
        (
            vec![
                "-o".into(),
                fresh("serial").display().to_string(),
                "--transport".into(),
                "serial:/dev/nonexistent".into(),
            ],
            "no such device",
            Some(&base),
        ),
        (
            vec![
                "-o".into(),
                fresh("can").display().to_string(),
                "--transport".into(),
                // One bus per leg (the layout rule), none of them present.
                "can:nosuch0,nosuch1,nosuch2,nosuch3,nosuch4,nosuch5".into(),
            ],
            "no such network interface nosuch0, nosuch1",
            Some(&base),
        ),
    ];
    for (args, want, _) in &cases {
        let mut all = vec!["run", "--quiet", "--duration", "0.1"];
        all.extend(args.iter().map(String::as_str));
        let (c, err) = code(&all);
        assert_eq!(c, Some(2), "{all:?}: {err}");
        assert!(err.contains(want), "{all:?}: {err}");
    }
    assert!(
        !fresh("serial").exists() && !fresh("can").exists(),
        "a half run folder was left"
    );
    assert!(!Path::new("/proc/hil-out").exists());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
}

#[test]
fn a_fall_height_at_or_above_the_planned_body_height_is_refused() {
    let dir = common::scratch("outcome-fall-height");
    let (c, err) = code(&[
        "run",
        "--quiet",
        "-o",
        dir.to_str().unwrap(),
        "--set",
        "locomotion.body_height_m=0.45",
    ]);
    assert_eq!(c, Some(2), "{err}");
    assert!(
        err.contains("run.min_body_height_m") && err.contains("0.4500 m"),
        "{err}"
    );
    assert!(!dir.exists());
}

#[test]
fn foot_tracking_relative_to_the_hip_is_flat_over_3_and_30_s() {
    let a = common::scratch("outcome-track-3");
    let b = common::scratch("outcome-track-30");
    let s3 = common::run(&a, &["--duration", "3"]);
    let s30 = common::run(&b, &["--duration", "30"]);
    let f = |s: &serde_json::Value, k: &str| s["tracking"][k].as_f64().unwrap();
    for k in ["foot_rms_m", "hip_rms_m"] {
        let (x, y) = (f(&s3, k), f(&s30, k));
        assert!(
            (y / x - 1.0).abs() < 0.1,
            "{k}: {x} m over 3 s, {y} m over 30 s"
        );
    }
    // The world-frame figure grows with the body's lag, which is reported apart.
    assert!(f(&s30, "foot_world_rms_m") > 3.0 * f(&s3, "foot_world_rms_m"));
    let lag = s30["distance_lag_m"].as_f64().unwrap();
    let d = s30["planned_distance_m"].as_f64().unwrap() - s30["distance_m"].as_f64().unwrap();
    assert!((lag - d).abs() < 1e-9 && lag > 0.0, "lag {lag}");
}

/// `hil plant` in one terminal, `hil controller` started by hand 10 s later
/// in another: the plant waits, says where and what to run, and walks the
/// same `ticks.csv` as in-process once every leg has answered.
#[cfg(unix)]
#[test]
fn a_controller_started_10_s_after_the_plant_walks_as_in_process() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let base = common::scratch("outcome-two-terminals-inproc");
    let want = common::run(&base, &["--duration", "0.5"])["log_sha256"].clone();
    let dir = common::scratch("outcome-two-terminals");
    let mut plant = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args([
            "plant",
            "--quiet",
            "--transport",
            "pty",
            "--duration",
            "0.5",
            "--out",
        ])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(plant.stderr.take().unwrap());
    let mut said = String::new();
    let mut command = None;
    while command.is_none() {
        let mut line = String::new();
        assert!(
            err.read_line(&mut line).unwrap() > 0,
            "the plant said: {said}"
        );
        said.push_str(&line);
        if let Some(c) = line.trim().strip_prefix("hil controller ") {
            command = Some(c.to_string());
        }
    }
    assert!(said.contains("waiting for 6 legs"), "{said}");
    std::thread::sleep(std::time::Duration::from_secs(10));
    let args: Vec<&str> = command.as_deref().unwrap().split_whitespace().collect();
    let mut controller = Command::new(env!("CARGO_BIN_EXE_hil"))
        .arg("controller")
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let status = plant.wait().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut err, &mut rest).unwrap();
    // The controller ends by itself once the plant has gone (within its
    // idle timeout); a kill only if it hangs.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while controller.try_wait().unwrap().is_none() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let _ = controller.kill();
    let _ = controller.wait();
    let mut told = String::new();
    std::io::Read::read_to_string(controller.stderr.as_mut().unwrap(), &mut told).unwrap();
    assert!(status.success(), "{said}{rest}");
    assert!(rest.contains("all 6 legs answered"), "{rest}");
    // The ordinary end in words, not a debug print of an error.
    assert!(told.contains("hil controller: done: the plant"), "{told}");
    assert!(!told.contains("Closed("), "{told}");
    assert_eq!(common::summary(&dir)["log_sha256"], want);
}

#[cfg(unix)]
#[test]
fn a_plant_with_a_connect_timeout_gives_up_naming_the_legs() {
    let dir = common::scratch("outcome-connect-timeout");
    let out = common::hil(&[
        "plant",
        "--quiet",
        "--transport",
        "pty",
        "--connect-timeout",
        "0.5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no configuration acknowledgement from leg(s) 1, 2, 3, 4, 5, 6 within 0.5 s"),
        "{err}"
    );
}
