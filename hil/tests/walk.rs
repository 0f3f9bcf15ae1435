//! The main job: the paper's default experiment walks, and says so truthfully.

mod common;

#[test]
fn default_run_walks_at_the_planned_speed_and_height() {
    let dir = common::scratch("walk-default");
    let s = common::run(&dir, &[]);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["ticks"], 6000);
    let planned = s["planned_distance_m"].as_f64().unwrap();
    let walked = s["distance_m"].as_f64().unwrap();
    assert!((planned - 3.0).abs() < 1e-9, "V_F t = {planned}");
    assert!(
        (walked - planned).abs() <= 0.05 * planned,
        "walked {walked} m, planned {planned} m"
    );
    let h_min = s["body_height_min_m"].as_f64().unwrap();
    let h_max = s["body_height_max_m"].as_f64().unwrap();
    assert!(
        (h_min - 0.9).abs() <= 0.05 && (h_max - 0.9).abs() <= 0.05,
        "body height after the first cycle in [{h_min}, {h_max}], H_B = 0.9"
    );
    assert_eq!(s["fault_count"], 0, "faults: {}", s["faults"]);
    // The summary's saturation count is the truth of the log.
    let csv = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let sat: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.ends_with("_sat1") || h.ends_with("_sat2"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(sat.len(), 12);
    let mut saturated_ticks = 0;
    let mut rows = 0;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), header.len());
        rows += 1;
        if sat.iter().any(|&i| cells[i] == "1") {
            saturated_ticks += 1;
        }
    }
    assert_eq!(rows, 6000);
    assert_eq!(s["saturated_ticks"], saturated_ticks);
    assert_eq!(
        s["log_sha256"].as_str().unwrap(),
        common::sha256(&dir.join("ticks.csv"))
    );
    for f in ["bus.log", "config.toml", "summary.json"] {
        assert!(dir.join(f).is_file(), "{f} written");
    }
}

#[test]
fn required_columns_are_present() {
    let dir = common::scratch("walk-columns");
    common::run(&dir, &["--duration", "0.05"]);
    let csv = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for c in ["t", "body_x", "body_y"] {
        assert!(header.contains(&c), "{c}");
    }
    for i in 1..=6 {
        for c in [
            "theta1", "theta2", "foot_x", "foot_y", "fx", "fy", "tau1", "tau2", "contact", "hip_x",
            "hip_y",
        ] {
            let name = format!("leg{i}_{c}");
            assert!(header.contains(&name.as_str()), "{name}");
        }
    }
    assert_eq!(csv.lines().count(), 1 + 100);
}

#[test]
fn realtime_mode_accounts_for_every_command() {
    // Figures depend on the machine and are not asserted; the ledger is:
    // every leg's command of every tick was either used or counted missing.
    let dir = common::scratch("walk-realtime");
    let s = common::run(
        &dir,
        &[
            "--mode",
            "realtime",
            "--expect-faults",
            "--duration",
            "0.25",
        ],
    );
    assert_eq!(s["mode"], "realtime");
    let rt = &s["realtime"];
    let ticks = s["ticks"].as_u64().unwrap();
    assert_eq!(ticks, 500);
    let used = rt["round_trip_us"]["n"].as_u64().unwrap();
    let missing = rt["missing_commands"].as_u64().unwrap();
    assert_eq!(used + missing, ticks * 6, "{rt}");
    assert!(rt["deadline_misses"].as_u64().unwrap() <= ticks);
    assert_eq!(rt["tick_start_jitter_us"]["n"].as_u64().unwrap(), ticks);
    // Plant stalls slip the schedule by at least the longest of them; the
    // slack before a tick counts as a stall is the period minus the deadline.
    let stalls = rt["plant_stalls"].as_u64().unwrap();
    let (slip_ms, max_us) = (
        rt["slip_ms"].as_f64().unwrap(),
        rt["max_stall_us"].as_f64().unwrap(),
    );
    assert!(stalls <= ticks, "{rt}");
    match stalls {
        0 => assert_eq!((slip_ms, max_us), (0.0, 0.0), "{rt}"),
        _ => {
            let slack = rt["period_us"].as_f64().unwrap() - rt["deadline_us"].as_f64().unwrap();
            // The slip is summed in ms, the stall in us: one stall gives
            // the same time in both, equal up to the last bit.
            assert!(
                max_us > slack && slip_ms * 1e3 >= max_us * (1.0 - 1e-12),
                "{rt}"
            );
        }
    }
    assert!(rt["machine"]["other_cpu_ms"].is_object(), "{rt}");
    assert!(rt["late_commands"].is_u64(), "{rt}");
    // The first stalls and misses are listed (at most 32 of each).
    let ev = &rt["events"];
    assert!(
        ev["start_monotonic_s"].as_f64().is_some_and(|t| t > 0.0),
        "{ev}"
    );
    assert_eq!(
        ev["stalls"].as_array().unwrap().len() as u64,
        stalls.min(32),
        "{ev}"
    );
    let misses = rt["deadline_misses"].as_u64().unwrap();
    assert_eq!(
        ev["misses"].as_array().unwrap().len() as u64,
        misses.min(32),
        "{ev}"
    );
    // Defaults: normal scheduling, spinning waits.
    assert_eq!(rt["scheduling"]["policy"], "SCHED_OTHER", "{rt}");
    assert_eq!(rt["wait"], "spin", "{rt}");
}

#[test]
fn realtime_priority_is_granted_or_refused_with_the_reason_and_bad_values_are_refused() {
    let dir = common::scratch("walk-realtime-fifo");
    let s = common::run(
        &dir,
        &[
            // A noisy shared machine may miss deadlines: missing commands
            // are then faults, expected here (this test is about scheduling).
            "--expect-faults",
            "--mode",
            "realtime",
            "--duration",
            "0.05",
            "--set",
            "run.rt_priority=20",
            "--set",
            "run.wait=\"sleep\"",
        ],
    );
    let sched = &s["realtime"]["scheduling"];
    match sched["policy"].as_str().unwrap() {
        "SCHED_FIFO" => assert_eq!(sched["priority"], 20, "{sched}"),
        "SCHED_OTHER" => assert!(
            sched["reason"].as_str().unwrap().contains("refused"),
            "{sched}"
        ),
        other => panic!("policy {other}"),
    }
    assert_eq!(s["realtime"]["wait"], "sleep");
    let bad = common::scratch("walk-rt-bad");
    let out = common::hil(&[
        "run",
        "--set",
        "run.rt_priority=120",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("run.rt_priority") && err.contains("[0, 99]"),
        "{err}"
    );
    // FIFO with spinning (the default wait) is refused, naming both keys.
    let out = common::hil(&[
        "run",
        "--mode",
        "realtime",
        "--set",
        "run.rt_priority=20",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("run.rt_priority = 20") && err.contains("run.wait"),
        "{err}"
    );
}

#[test]
fn realtime_pinning_and_nice_reach_both_ends_and_bad_values_are_refused() {
    // Over a PTY, so the controller process (pinned by itself from the same
    // config) serves the plant from the same CPU: the first this test may use.
    let cpu = hil_engine::os::affinity::get(0).unwrap()[0];
    let dir = common::scratch("walk-realtime-pinned");
    let s = common::run(
        &dir,
        &[
            // A noisy shared machine may miss deadlines: missing commands
            // are then faults, expected here (this test is about scheduling).
            "--expect-faults",
            "--mode",
            "realtime",
            "--transport",
            "pty",
            "--duration",
            "0.1",
            "--set",
            &format!("run.cpu={cpu}"),
            "--set",
            "run.nice=5",
        ],
    );
    let rt = &s["realtime"];
    assert_eq!(rt["cpu"]["pinned"], cpu, "{rt}");
    assert_eq!(rt["nice"], 5, "{rt}");
    let log = std::fs::read_to_string(dir.join("controller.log")).unwrap();
    assert!(log.contains(&format!("nice 5, CPUs {cpu})")), "{log}");
    assert!(rt["cpu"]["unbound_workers"].is_string(), "{rt}");
    assert_eq!(
        rt["round_trip_us"]["n"].as_u64().unwrap() + rt["missing_commands"].as_u64().unwrap(),
        200 * 6,
        "{rt}"
    );
    let bad = common::scratch("walk-rt-cpu-bad");
    for (set, want) in [
        (
            "run.cpu=1023",
            "run.cpu = 1023: CPU 1023 is not one this process may run on",
        ),
        ("run.cpu=5000", "run.cpu"),
        ("run.nice=30", "[-20, 19]"),
    ] {
        let out = common::hil(&[
            "run",
            "--mode",
            "realtime",
            "--set",
            set,
            "--out",
            bad.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{set}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{set}: {err}");
    }
}
