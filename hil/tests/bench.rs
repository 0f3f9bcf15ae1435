//! `hil bench --short`: the JSON object has the required figures and the
//! table prints every section. No speed is asserted beyond being measured;
//! what is asserted is what the figures are: the walking plant is the walk
//! (its replay gives the walk's body position at every tick), the phases
//! account for the loop's time.

use std::process::Command;

fn bench(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_hil"))
        .arg("bench")
        .args(args)
        .output()
        .expect("the hil binary runs");
    assert!(
        out.status.success(),
        "hil bench {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

fn positive(v: &serde_json::Value, what: &str) -> f64 {
    let x = v
        .as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"));
    assert!(x.is_finite() && x > 0.0, "{what} = {x}");
    x
}

#[test]
fn short_json_has_the_required_figures() {
    let text = bench(&["--short", "--json"]);
    let r: serde_json::Value = serde_json::from_str(&text).expect("one JSON object");
    assert!(r.is_object());
    for what in ["stand", "walk"] {
        let steps = positive(
            &r[format!("plant_{what}_steps_per_s")],
            "plant_*_steps_per_s",
        );
        let rtf = positive(&r[format!("plant_{what}_rtf")], "plant_*_rtf");
        assert!(
            (steps / rtf - 20_000.0).abs() < 1e-6 * steps,
            "RTF at 20 kHz ({what})"
        );
    }
    let walking = &r["lockstep"]["walking_plant"];
    assert_eq!(walking["identical_to_walk"], true, "{walking}");
    assert_eq!(walking["steps_per_run"], 60_000, "3 s at 20 kHz");
    assert!(walking["gear_impacts"].as_u64().unwrap() > 100, "{walking}");
    // The phases: every one measured, together the loop's time.
    for log in ["csv", "none", "mcap", "csv,mcap"] {
        let p = &r["lockstep"]["phases"][log];
        let shares = p["shares"].as_object().expect("shares");
        let sum: f64 = shares.values().map(|v| v.as_f64().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-9, "{log}: shares sum to {sum}");
        // With no log the rows are still made: `rows_hash` is of them.
        for key in [
            "plant",
            "controllers",
            "frames",
            "bookkeeping",
            "rows",
            "bus_log",
        ] {
            positive(&shares[key], key);
        }
        assert_eq!(shares["plant_log"], 0.0, "{log}: no plant.csv");
        let csv_thread = p["csv_writer_thread_share"].as_f64().unwrap();
        assert_eq!(log.contains("csv"), csv_thread > 0.0, "{log}: {p}");
        let mcap_thread = p["mcap_writer_thread_share"].as_f64().unwrap();
        assert_eq!(log.contains("mcap"), mcap_thread > 0.0, "{log}: {p}");
    }
    assert_eq!(r["phase_shares"], r["lockstep"]["phases"]["csv"]["shares"]);
    assert_eq!(r["mujoco"]["available"], false);
    positive(&r["lockstep_rtf"], "lockstep_rtf");
    let none = positive(&r["lockstep_rtf_none"], "lockstep_rtf_none");
    let mcap = positive(&r["lockstep_rtf_mcap"], "lockstep_rtf_mcap");
    positive(&r["lockstep_rtf_csv_mcap"], "lockstep_rtf_csv_mcap");
    // The ratio is reported, not asserted (a timed figure on a shared machine).
    let ratio = positive(
        &r["lockstep"]["ratios"]["mcap_over_none"],
        "lockstep.ratios.mcap_over_none",
    );
    assert!((ratio - mcap / none).abs() < 1e-9 * ratio);
    positive(&r["controller_ns_per_tick"], "controller_ns_per_tick");
    let legs: Vec<u64> = r["plant"]["legs"]
        .as_array()
        .expect("plant.legs")
        .iter()
        .map(|row| {
            positive(&row["ns_per_leg_step"], "ns_per_leg_step");
            row["legs"].as_u64().unwrap()
        })
        .collect();
    assert_eq!(legs, [4, 6, 8, 12]);
    assert_eq!(r["plant"]["legs"][0]["per_leg_cost_vs_4_legs"], 1.0);
    // The PTY run either measured its round trips or says why it could not.
    let pty = &r["realtime_pty"];
    if pty["error"].is_null() {
        positive(&pty["round_trip_us"]["p99"], "pty p99");
        assert!(pty["deadline_misses"].is_u64());
    }
    let can = &r["realtime_vcan"];
    match can["available"].as_bool() {
        Some(false) => assert!(can["reason"]
            .as_str()
            .unwrap()
            .contains("not available on this kernel")),
        Some(true) => assert!(can["round_trip_us"].is_object() || can["error"].is_string()),
        None => panic!("realtime_vcan.available missing: {can}"),
    }
}

#[test]
fn short_table_prints_every_section() {
    let text = bench(&["--short"]);
    for part in [
        "plant:",
        "hexapod plant, standing:",
        "the replay is the walk, tick for tick",
        "where the walk's time goes",
        "MuJoCo: not asked for",
        "controller tick on the host:",
        "default lockstep walk",
        "the walk by log",
        "run.mcap alone over no log",
        "real time over PTY",
        "real time over vcan",
    ] {
        assert!(text.contains(part), "missing {part:?} in\n{text}");
    }
    assert_eq!(
        text.lines()
            .filter(|l| l.trim_start().starts_with("12 "))
            .count(),
        1
    );
}

#[test]
fn a_mujoco_python_without_mujoco_is_refused_before_any_run() {
    let out = Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(["bench", "--short", "--mujoco", "/nonexistent/python"])
        .output()
        .expect("the hil binary runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--mujoco /nonexistent/python"), "{err}");
    assert!(err.contains("cannot import mujoco"), "{err}");
    assert!(out.stdout.is_empty());
}
