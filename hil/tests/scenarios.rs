//! `hil test` (issue 23): the shipped scenarios pass and their JUnit report
//! is read by an independent parser (Python's `junitparser`) with one test
//! case per check; a second run measures the same values; a wrong
//! expectation fails showing what was expected and measured; a scenario
//! that cannot run exits 2 naming the file, the key and what is allowed.

mod common;

use common::{hil, scratch};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn text(out: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// `hil test ARGS --junit DIR/report.xml --out DIR/runs`: the output and the report's path.
fn hil_test(dir: &Path, args: &[&str]) -> (Output, PathBuf) {
    std::fs::create_dir_all(dir).unwrap();
    let junit = dir.join("report.xml");
    let runs = dir.join("runs");
    let mut all = vec!["test"];
    all.extend_from_slice(args);
    all.extend_from_slice(&[
        "--junit",
        junit.to_str().unwrap(),
        "--out",
        runs.to_str().unwrap(),
    ]);
    (hil(&all), junit)
}

/// The JUnit file as `junitparser` reads it: every suite with its counts
/// and every case with its result, message and output.
fn junitparser(path: &Path) -> serde_json::Value {
    const READ: &str = r#"
import json, sys
from junitparser import JUnitXml, TestSuite, Failure, Error, Skipped
xml = JUnitXml.fromfile(sys.argv[1])
suites = [xml] if isinstance(xml, TestSuite) else list(xml)
out = []
for s in suites:
    cases = []
    for c in s:
        kinds = [type(r).__name__ for r in c.result]
        cases.append({
            "name": c.name,
            "classname": c.classname,
            "result": kinds[0].lower() if kinds else "passed",
            "message": c.result[0].message if c.result else None,
            "system_out": c.system_out,
        })
    props = {p.name: p.value for p in s.properties()}
    out.append({"name": s.name, "tests": s.tests, "failures": s.failures,
                "errors": s.errors, "skipped": s.skipped, "cases": cases,
                "properties": props})
print(json.dumps(out))
"#;
    let out = Command::new(testkit::python(&["junitparser"]))
        .args(["-c", READ, path.to_str().unwrap()])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "junitparser refused {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json")
}

fn cases(report: &serde_json::Value) -> Vec<&serde_json::Value> {
    report
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| s["cases"].as_array().unwrap())
        .collect()
}

/// (suite, case, its output): what each check measured, in full precision.
fn measured(report: &serde_json::Value) -> Vec<(String, String, String)> {
    let mut v = Vec::new();
    for s in report.as_array().unwrap() {
        for c in s["cases"].as_array().unwrap() {
            v.push((
                s["name"].as_str().unwrap().to_string(),
                c["name"].as_str().unwrap().to_string(),
                c["system_out"].as_str().unwrap_or_default().to_string(),
            ));
        }
        v.push((
            s["name"].as_str().unwrap().to_string(),
            "log_sha256".into(),
            s["properties"]["log_sha256"].as_str().unwrap().to_string(),
        ));
    }
    v
}

#[test]
fn shipped_scenarios_pass_their_junit_report_parses_and_a_second_run_measures_the_same() {
    let scenarios = repo().join("scenarios");
    let loaded = hil_report::scenario::load_all(std::slice::from_ref(&scenarios))
        .unwrap_or_else(|e| panic!("the shipped scenarios load: {e:?}"));
    let checks: Vec<(String, String)> = loaded
        .iter()
        .flat_map(|s| {
            s.expectations
                .iter()
                .map(|e| (s.name.clone(), e.text.clone()))
        })
        .collect();

    let mut reports = Vec::new();
    for run in ["first", "second"] {
        let dir = scratch(&format!("scenarios-{run}"));
        let (out, junit) = hil_test(&dir, &[scenarios.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0), "{}", text(&out));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains(&format!("{} passed, 0 failed, 0 not run", checks.len())),
            "{stdout}"
        );
        let report = junitparser(&junit);
        let suites = report.as_array().unwrap();
        assert_eq!(suites.len(), loaded.len(), "one testsuite per scenario");
        for s in suites {
            assert_eq!(
                (s["failures"].as_u64(), s["errors"].as_u64()),
                (Some(0), Some(0)),
                "{s}"
            );
        }
        // One test case per check, named as written, each passed.
        let got: Vec<(String, String)> = cases(&report)
            .iter()
            .map(|c| {
                assert_eq!(c["result"], "passed", "{c}");
                (
                    c["classname"].as_str().unwrap().into(),
                    c["name"].as_str().unwrap().into(),
                )
            })
            .collect();
        assert_eq!(got, checks);
        // Passing scenarios leave no run folder behind.
        assert!(!dir.join("runs/default-walk").exists());
        reports.push(report);
    }
    // Lockstep: the same measured values, in full precision, and the same logs.
    assert_eq!(measured(&reports[0]), measured(&reports[1]));
}

#[test]
fn a_wrong_expectation_fails_showing_expected_and_measured() {
    let dir = scratch("scenario-wrong");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("too-far.toml");
    std::fs::write(
        &file,
        "[run]\nduration_s = 0.5\n\n[scenario]\nexpect = [\"distance_m >= 30\", \"ticks == 1000\"]\n",
    )
    .unwrap();
    let (out, junit) = hil_test(&dir, &[file.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "a failed check: exit 1\n{}",
        text(&out)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("1 failed"), "{stdout}");
    let report = junitparser(&junit);
    let s = &report[0];
    assert_eq!(
        (
            s["tests"].as_u64(),
            s["failures"].as_u64(),
            s["errors"].as_u64()
        ),
        (Some(3), Some(1), Some(0)),
        "{s}"
    );
    let c = cases(&report);
    assert_eq!(c[0]["name"], "distance_m >= 30");
    assert_eq!(c[0]["result"], "failure");
    let message = c[0]["message"].as_str().unwrap();
    assert!(
        message.starts_with("expected >= 30, measured 0."),
        "{message}"
    );
    assert_eq!(
        (c[1]["name"].as_str(), c[1]["result"].as_str()),
        (Some("ticks == 1000"), Some("passed"))
    );
    assert_eq!(c[2]["name"], "status == completed (default)");
    // The failure's run folder is kept, and named in the report.
    let kept = dir.join("runs/too-far");
    assert!(kept.join("summary.json").is_file());
    assert!(c[0]["system_out"]
        .as_str()
        .unwrap()
        .contains("measured: 0."));
}

#[test]
fn a_scenario_that_cannot_run_exits_2_naming_the_file_the_key_and_what_is_allowed() {
    let dir = scratch("scenario-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &str, &[&str]); 3] = [
        (
            "misspelled-value.toml",
            "[scenario]\nexpect = [\"distanse_m >= 1\"]\n",
            &["scenario.expect[0]", "did you mean distance_m?", "allowed:"],
        ),
        (
            "bad-key.toml",
            "[run]\nduraton_s = 1\n\n[scenario]\nexpect = [\"distance_m >= 1\"]\n",
            &["duraton_s", "duration_s"],
        ),
        (
            "no-device.toml",
            "[run]\ntransport = \"serial:/dev/hil-no-such-device\"\n\n[scenario]\nexpect = [\"distance_m >= 1\"]\n",
            &["run.transport", "no such device", "allowed:"],
        ),
    ];
    for (name, body, says) in cases {
        let file = dir.join(name);
        std::fs::write(&file, body).unwrap();
        let (out, junit) = hil_test(
            &dir.join(name.trim_end_matches(".toml")),
            &[file.to_str().unwrap()],
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {}", text(&out));
        assert!(
            stderr.contains(file.to_str().unwrap()),
            "{name} names its file: {stderr}"
        );
        for s in says {
            assert!(stderr.contains(s), "{name}: {s:?} in {stderr}");
        }
        // The report marks it an error, not a failed check.
        let report = junitparser(&junit);
        let c = self::cases(&report);
        assert!(
            !c.is_empty() && c.iter().all(|c| c["result"] == "error"),
            "{name}: {report}"
        );
        assert_eq!(report[0]["failures"].as_u64(), Some(0));
    }
}

#[test]
fn docs_list_every_summary_value_and_problem_kind() {
    let doc = std::fs::read_to_string(repo().join("docs/SCENARIOS.md")).expect("docs/SCENARIOS.md");
    for v in hil_engine::values::VALUES {
        assert!(
            doc.contains(&format!("| `{}` |", v.name)),
            "docs/SCENARIOS.md lacks the value {}",
            v.name
        );
    }
    for k in hil_engine::summary::PROBLEM_KINDS {
        assert!(
            doc.contains(&format!("`{k}`")),
            "docs/SCENARIOS.md lacks the problem kind {k}"
        );
    }
}
