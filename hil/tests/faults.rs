//! Fault injection: one test per fault kind, each showing the robot's and
//! the controllers' documented response.

mod common;

use serde_json::Value;

fn with_faults(name: &str, sets: &[&str]) -> (std::path::PathBuf, Value) {
    let dir = common::scratch(name);
    let mut args: Vec<&str> = vec!["--expect-faults"];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let s = common::run(&dir, &args);
    (dir, s)
}

/// A run with faults expected: "faulted" exactly when it lists problems
/// (and every problem names its kind and tick), "completed" otherwise.
fn outcome(s: &Value) -> &str {
    let problems = s["problems"].as_array().unwrap();
    assert_eq!(s["faults_expected"], true);
    for p in problems {
        assert!(p["kind"].is_string() && p["tick"].is_u64(), "{p}");
    }
    let want = if problems.is_empty() {
        "completed"
    } else {
        "faulted"
    };
    assert_eq!(s["status"], want, "{problems:?}");
    s["status"].as_str().unwrap()
}

fn injected(s: &Value, kind: &str) -> u64 {
    s["faults_injected"][kind].as_u64().unwrap_or(0)
}

fn baseline_hash() -> String {
    let dir = common::scratch("faults-baseline");
    common::run(&dir, &[])["log_sha256"]
        .as_str()
        .unwrap()
        .to_string()
}

#[test]
fn five_percent_random_loss_still_walks() {
    let (dir, s) = with_faults(
        "faults-loss",
        &[
            "faults.down_loss=0.05",
            "faults.up_loss=0.05",
            "faults.seed=7",
        ],
    );
    assert_eq!(outcome(&s), "faulted");
    assert!(injected(&s, "loss") > 1000, "{}", s["faults_injected"]);
    assert!(s["missing_commands"].as_u64().unwrap() > 100);
    let d = s["distance_m"].as_f64().unwrap();
    assert!((d - 3.0).abs() < 0.3, "walked {d} m with 5 % loss");
    let h = s["mean_body_height_m"].as_f64().unwrap();
    assert!((h - 0.9).abs() < 0.05, "height {h}");
    // Every injected fault is in faults.csv with its tick.
    let csv = std::fs::read_to_string(dir.join("faults.csv")).unwrap();
    assert_eq!(csv.lines().count() as u64 - 1, injected(&s, "loss"));
    // Deterministic from the seed.
    let (_, again) = with_faults(
        "faults-loss-again",
        &[
            "faults.down_loss=0.05",
            "faults.up_loss=0.05",
            "faults.seed=7",
        ],
    );
    assert_eq!(s["log_sha256"], again["log_sha256"]);
}

#[test]
fn burst_loss_and_corruption_are_counted_and_survived() {
    let (_, s) = with_faults(
        "faults-burst",
        &[
            "faults.up_burst_enter=0.002",
            "faults.up_burst_exit=0.3",
            "faults.down_corrupt=0.01",
        ],
    );
    assert_eq!(outcome(&s), "faulted");
    assert!(injected(&s, "burst") > 10, "{}", s["faults_injected"]);
    assert!(injected(&s, "corrupt") > 10, "{}", s["faults_injected"]);
}

#[test]
fn fifty_ms_of_silence_makes_that_leg_go_safe_within_the_watchdog() {
    let (dir, s) = with_faults(
        "faults-silence",
        &[
            "faults.silence_leg=3",
            "faults.silence_from_s=1.0",
            "faults.silence_duration_s=0.05",
        ],
    );
    assert_eq!(outcome(&s), "faulted");
    assert!(injected(&s, "silence") > 0);
    let faults = s["faults"].as_array().unwrap();
    assert_eq!(faults.len(), 1, "only leg 3 faults: {faults:?}");
    let f = &faults[0];
    assert_eq!(f["leg"], 3);
    assert_eq!(f["fault"], "WATCHDOG");
    // Watchdog 4 ticks: the fifth tick without a sample faults the leg.
    let tick = f["tick"].as_u64().unwrap();
    assert!((2004..=2006).contains(&tick), "fault at tick {tick}");
    // Latched: the plant hears of it when the leg is audible again.
    let seen = f["seen_tick"].as_u64().unwrap();
    assert!(seen >= 2100);
    // One time per fault: ticks.csv's leg3_fault and leg3_state from the
    // controller's tick on, though the plant heard of it at seen_tick.
    let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (fault, state, t) = (col("leg3_fault"), col("leg3_state"), col("t"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let first = |c: usize| rows.iter().position(|r| r[c] != rows[0][c]);
    let faulted = first(fault).expect("leg3_fault never changes");
    assert_eq!(
        faulted as u64, tick,
        "first faulted row at t = {}",
        rows[faulted][t]
    );
    let watchdog = protocol::FaultCode::Watchdog as u8;
    assert_eq!(rows[faulted][fault], watchdog.to_string());
    assert_eq!(
        rows[faulted][state],
        (protocol::NodeState::Fault as u8).to_string()
    );
    assert_eq!(rows[seen as usize][fault], watchdog.to_string());
    assert_eq!(
        rows[faulted - 1][fault],
        "0",
        "no fault before the controller's tick"
    );
    // Leg 3's state changes at the fault tick, not at seen_tick.
    let state_change = rows
        .iter()
        .skip(2000)
        .position(|r| r[state] != rows[2000][state])
        .map(|p| p + 2000);
    assert_eq!(state_change, Some(faulted));
}

#[test]
fn a_reset_controller_is_reconfigured_and_resumes() {
    let (_, s) = with_faults(
        "faults-reset",
        &["faults.reset_leg=2", "faults.reset_at_s=1.0"],
    );
    assert_eq!(outcome(&s), "faulted");
    assert_eq!(injected(&s, "reset"), 1);
    let r = s["reconfigurations"].as_array().unwrap();
    assert_eq!(r.len(), 1, "{r:?}");
    assert_eq!(r[0]["leg"], 2);
    let sent = r[0]["tick_sent"].as_u64().unwrap();
    let acked = r[0]["tick_acknowledged"].as_u64().unwrap();
    assert!((2000..2010).contains(&sent) && acked >= sent, "{r:?}");
    // The gap: the commands of the ticks before it was running again.
    let missing = s["missing_commands"].as_u64().unwrap();
    assert!((1..50).contains(&missing), "missing commands {missing}");
    assert_eq!(s["fault_count"], 0);
}

#[test]
fn delayed_commands_are_stale_rejected_and_counted() {
    // Commands one tick late never match their tick (SEQ8): the plant
    // rejects every one and applies its missing-command policy (hold the
    // last, here the initial zero); the controllers, which have no clock of
    // their own in lockstep, see a consistent stream and stay running.
    let (_, s) = with_faults(
        "faults-delay",
        &["faults.up_delay_ticks=1", "run.duration_s=0.1"],
    );
    assert!(injected(&s, "delay") > 0);
    let ticks = s["ticks"].as_u64().unwrap();
    assert_eq!(ticks, 200);
    assert_eq!(s["missing_commands"].as_u64().unwrap(), ticks * 6);
    assert!(s["bus"]["frames_rejected"].as_u64().unwrap() >= (ticks - 1) * 6);
    assert_eq!(s["bus"]["commands_used"], 0);
}

#[test]
fn a_lost_sensor_stream_leaves_every_command_missing() {
    let (_, s) = with_faults(
        "faults-down-loss",
        &["faults.down_loss=1.0", "run.duration_s=0.1"],
    );
    let faults = s["faults"].as_array().unwrap();
    // No leg hears anything after its configuration: each faults on its
    // watchdog, but the plant hears of it only if a command gets through;
    // with the sensor stream gone, none does: every command is missing.
    assert_eq!(
        s["missing_commands"].as_u64().unwrap(),
        200 * 6,
        "{faults:?}"
    );
}

#[test]
fn duplicates_and_a_stall_do_not_change_the_lockstep_log() {
    let base = baseline_hash();
    let (_, s) = with_faults(
        "faults-dup",
        &["faults.up_duplicate=0.1", "faults.down_duplicate=0.1"],
    );
    assert!(injected(&s, "duplicate") > 100);
    assert!(s["bus"]["frames_rejected"].as_u64().unwrap() > 0);
    assert_eq!(
        s["log_sha256"], base,
        "duplicates must be rejected, not used twice"
    );
    let (_, s) = with_faults(
        "faults-stall",
        &["faults.stall_from_s=0.5", "faults.stall_duration_s=0.1"],
    );
    assert_eq!(injected(&s, "stall"), 1);
    assert_eq!(
        s["log_sha256"], base,
        "a stalled plant holds its state in lockstep"
    );
}

#[test]
fn reordered_frames_are_rejected_not_misused() {
    let (_, s) = with_faults("faults-reorder", &["faults.down_reorder=0.05"]);
    outcome(&s);
    assert!(injected(&s, "reorder") > 100);
    let d = s["distance_m"].as_f64().unwrap();
    assert!((d - 3.0).abs() < 0.3, "walked {d} m");
}

#[test]
fn no_command_at_all_fails_with_fell_at_the_same_tick_in_process_and_over_a_pty() {
    let mut seen = Vec::new();
    for transport in ["inproc", "pty"] {
        let dir = common::scratch(&format!("faults-fell-{transport}"));
        let out = common::hil(&[
            "run",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
            "--transport",
            transport,
            "--fault",
            "up_loss=1",
            "--duration",
            "5",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{transport}: {err}");
        assert!(err.contains("fell: body height"), "{transport}: {err}");
        // The logs up to the failure are kept, and the summary says why and when.
        let s = common::summary(&dir);
        assert_eq!(s["status"], "failed");
        let p = s["problems"].as_array().unwrap();
        let fell = p
            .iter()
            .find(|p| p["kind"] == "fell")
            .expect("a fell problem");
        let rows = std::fs::read_to_string(dir.join("ticks.csv"))
            .unwrap()
            .lines()
            .count() as u64;
        assert_eq!(rows, 1 + s["ticks"].as_u64().unwrap());
        assert!(s["ticks"].as_u64().unwrap() < 10_000, "stopped early");
        seen.push((fell["tick"].as_u64().unwrap(), s["log_sha256"].clone()));
    }
    assert_eq!(
        seen[0], seen[1],
        "the same tick and log over both transports"
    );
}

#[test]
fn a_silent_leg_is_faulted_exit_3_and_expected_exit_0() {
    let args = |dir: &std::path::Path| {
        vec![
            "run".to_string(),
            "--quiet".into(),
            "--out".into(),
            dir.to_str().unwrap().into(),
            "--fault".into(),
            "silence_leg=3".into(),
            "--fault".into(),
            "silence_from_s=1".into(),
            "--fault".into(),
            "silence_duration_s=0.1".into(),
            "--duration".into(),
            "1.5".into(),
        ]
    };
    let dir = common::scratch("faults-silent-leg");
    let a = args(&dir);
    let out = common::hil(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("from leg 3"), "{err}");
    let s = common::summary(&dir);
    assert_eq!(s["status"], "faulted");
    assert_eq!(s["problems"][0]["kind"], "missing_commands");
    assert_eq!(s["problems"][0]["leg"], 3);
    assert_eq!(s["problems"][0]["tick"], 2000);
    let dir = common::scratch("faults-silent-leg-expected");
    let mut a = args(&dir);
    a.push("--expect-faults".into());
    let out = common::hil(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = common::summary(&dir);
    assert_eq!(s["status"], "faulted");
    assert_eq!(s["faults_expected"], true);
}

#[test]
fn bad_fault_keys_are_refused() {
    let dir = common::scratch("faults-bad");
    for (set, want) in [
        ("faults.up_loss=1.5", "faults.up_loss"),
        ("faults.silence_leg=9", "faults.silence_leg"),
        ("faults.typo=1", "faults.typo"),
    ] {
        let out = common::hil(&[
            "run",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
            "--set",
            set,
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{set}: {err}");
        assert!(err.contains(want), "{set}: {err}");
    }
}

#[test]
fn the_fault_flag_is_the_faults_section() {
    let dir = common::scratch("faults-flag");
    let s = common::run(
        &dir,
        &[
            "--expect-faults",
            "--fault",
            "up_loss=0.05",
            "--fault",
            "seed=7",
            "--duration",
            "0.5",
        ],
    );
    assert!(injected(&s, "loss") > 0, "{}", s["faults_injected"]);
    let (_, same) = with_faults(
        "faults-flag-set",
        &["faults.up_loss=0.05", "faults.seed=7", "run.duration_s=0.5"],
    );
    assert_eq!(s["log_sha256"], same["log_sha256"]);
}
