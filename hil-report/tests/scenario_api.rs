//! The scenario API from `cargo test`: an example a firmware team can copy
//! into its own crate (with `hil-engine` as a dev-dependency). Load a
//! scenario (a file, or text written inline), run it in lockstep into a run
//! folder, assert on it: `assert_passed` panics with every failed check's
//! expected and measured values, the table and the run folder.
//! docs/SCENARIOS.md ("From Rust") explains each step.

use hil_report::scenario::{self, Measured, Scenario};
use std::path::{Path, PathBuf};

/// A run folder for `name` under the target dir (an earlier run's is replaced).
fn run_folder(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// The issue's example, shortened to 1 s: on sand, with 5 % frame loss,
/// the robot still walks and no leg faults. (Its third wish, the hip torque
/// under 350 N m, does not hold on sand: two landings in 0.4-0.6 s and one
/// at 0.95 s reach the actuator's 400 N m; the checks say how often, and that
/// it holds between them.)
#[test]
fn on_sand_with_frame_loss_the_robot_still_walks() {
    let s = Scenario::from_text(
        "sand-loss",
        r#"
[run]
duration_s = 1.0

[plant]
soil = "sand"

[faults]
seed = 7
down_loss = 0.05
up_loss = 0.05

[scenario]
expect = [
  "distance_m >= 0.9",                            # 0.984932
  "fault_count == 0",                             # 0
  "saturated_ticks <= 20",                        # 3
  "max(abs(leg*_tau1)) < 350 for t in [0.6, 0.9)",  # 181.5
]
"#,
    )
    .expect("the scenario is valid");
    let report = s.run(run_folder("sand-loss")).expect("the scenario runs");
    report.assert_passed();

    // Beyond the checks: the typed summary and each check's measured value.
    assert_eq!(report.summary.status.name(), "faulted"); // lost commands are missing ones
    assert!(report
        .summary
        .faults_injected
        .as_ref()
        .is_some_and(|m| m["loss"] > 0));
    let distance = report
        .result("distance_m >= 0.9")
        .expect("a check of that text");
    assert!(
        matches!(distance.measured, Measured::Number(d) if d < 1.1),
        "{distance:?}"
    );
}

/// A shipped scenario file, loaded and run as `hil test` runs it.
#[test]
fn a_shipped_scenario_file_passes() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/silent-leg.toml");
    let s = scenario::load(&file).expect("the file is valid");
    s.run(run_folder("silent-leg"))
        .expect("it runs")
        .assert_passed();
}

/// What a failing check says: `assert_passed` panics with the expected and
/// measured values (here caught, to show the message).
#[test]
fn a_failing_check_says_what_was_expected_and_measured() {
    let s = Scenario::from_text(
        "too-far",
        "[run]\nduration_s = 0.25\n\n[scenario]\nexpect = [\"distance_m >= 30\"]\n",
    )
    .unwrap();
    let report = s.run(run_folder("too-far")).unwrap();
    assert!(!report.passed());
    let panic = std::panic::catch_unwind(|| report.assert_passed()).expect_err("it fails");
    let message = panic.downcast_ref::<String>().expect("a message");
    assert!(
        message.contains("distance_m >= 30: expected >= 30, measured 0."),
        "{message}"
    );
    assert!(message.contains("run folder:"), "{message}");
}

/// A mistake in a scenario is refused when it loads, naming the key and
/// what is allowed, before anything runs.
#[test]
fn a_bad_check_is_refused_when_loaded() {
    let e = Scenario::from_text("bad", "[scenario]\nexpect = [\"max(leg9_fy) < 1\"]\n")
        .expect_err("leg 9 of six");
    let text = e.to_string();
    assert!(text.contains("bad.toml: scenario.expect[0]"), "{text}");
    assert!(text.contains("the run has 6 legs"), "{text}");
    assert_eq!(e.exit_code(), 2);
}
