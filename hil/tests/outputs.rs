//! What the outputs say of themselves (issue 35): a bad `--out` is refused
//! before anything is said of the run; a run without ticks.csv prints no
//! empty hash line; `hil plant --help` does not offer the in-process
//! default that `hil plant` refuses; resolved.toml holds the ground numbers
//! a soil sets; every file names the source it was built from; plant.csv
//! has ticks.csv's names, a schema and times without float noise; a plot
//! gives each unit its own axis; the messages of a misspelt sweep key, a
//! scenario given as a config and a scenario with several bad checks.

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

/// The table of `text` (a resolved.toml or `hil config show`), parsed.
fn toml_of(text: &str) -> toml::Table {
    text.parse().expect("valid TOML")
}

#[test]
fn resolved_toml_holds_the_ground_numbers_a_soil_sets() {
    let dir = common::scratch("outputs-soil");
    common::run(&dir, &["--duration", "0.05", "--set", "plant.soil=sand"]);
    let text = std::fs::read_to_string(dir.join("resolved.toml")).unwrap();
    let shown = common::hil(&["config", "show", "--set", "plant.soil=sand"]);
    let shown = String::from_utf8_lossy(&shown.stdout).to_string();
    for text in [&text, &shown] {
        let t = toml_of(text);
        let sand = t["soil"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["name"].as_str() == Some("sand"))
            .unwrap();
        let g = t["ground"].as_table().unwrap();
        for (key, soil_key) in [
            ("stiffness_x", "k_x"),
            ("stiffness_y", "k_y"),
            ("damping_x", "b_x"),
            ("damping_y", "b_y"),
        ] {
            assert_eq!(
                g[key].as_float(),
                sand[soil_key].as_float(),
                "ground.{key} is sand's {soil_key}"
            );
        }
        // Compact clay's (the default [ground]) is not what the run used.
        assert_ne!(g["stiffness_x"].as_float(), Some(1_302_152.0));
        assert!(
            text.contains("set by plant.soil = \"sand\""),
            "says which key set them"
        );
    }
    // Without a soil, a linear ground's "eq13" damping tells its number.
    let out = common::hil(&["config", "show", "--set", "plant.ground_model=linear"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .take_while(|l| !l.starts_with("damping_x ="))
        .last()
        .unwrap();
    assert!(
        line.contains("the value used: ") && line.contains("N s/m") && line.contains("eq. (13)"),
        "{line}"
    );
}

/// What git says of the checkout the tests run in: (commit, dirty).
fn git_source() -> (Option<String>, Option<bool>) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("--no-optional-locks")
            .arg("-C")
            .arg(root)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "HEAD"]);
    let dirty = commit
        .as_ref()
        .and(git(&["status", "--porcelain", "--untracked-files=no"]))
        .map(|s| !s.is_empty());
    (commit, dirty)
}

#[test]
fn every_file_of_a_run_names_the_source_it_was_built_from() {
    let (commit, dirty) = git_source();
    let dir = common::scratch("outputs-source");
    let s = common::run(&dir, &["--duration", "0.05", "--log", "csv,mcap"]);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    for src in [&run["source"], &s["source"]] {
        assert_eq!(src["version"], concat!("hil ", env!("CARGO_PKG_VERSION")));
        assert_eq!(src["git_commit"].as_str(), commit.as_deref(), "{src}");
        // The flag is the build's; the tests build from this checkout as it is.
        assert_eq!(src["git_dirty"].as_bool(), dirty, "{src}");
    }
    // run.mcap's header record: its library string, as any reader shows it.
    let mcap = std::fs::read(dir.join("run.mcap")).unwrap();
    let want = match &commit {
        Some(c) => format!("(git {c}"),
        None => "(not built from a git checkout)".into(),
    };
    assert!(
        mcap.windows(want.len()).any(|w| w == want.as_bytes()),
        "run.mcap's header names {want}"
    );
    let v = common::hil(&["--version"]);
    assert!(String::from_utf8_lossy(&v.stdout).contains(&want), "{v:?}");
    // The JUnit report's properties.
    let sc = dir.join("one.toml");
    std::fs::write(
        &sc,
        "[run]\nduration_s = 0.05\n[scenario]\ndescription = \"x\"\nexpect = [\"ticks == 100\"]\n",
    )
    .unwrap();
    let junit = dir.join("junit.xml");
    let out = common::hil(&[
        "test",
        sc.to_str().unwrap(),
        "--out",
        dir.join("t").to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("name=\"hil_source\""), "{xml}");
    if let Some(c) = &commit {
        assert!(
            xml.contains(&format!("name=\"git_commit\" value=\"{c}\"")),
            "{xml}"
        );
    }
}

#[test]
fn plant_csv_has_ticks_csv_names_a_schema_and_clean_times() {
    let dir = common::scratch("outputs-plant-csv");
    common::run(&dir, &["--duration", "0.01", "--set", "run.plant_log=2"]);
    let text = std::fs::read_to_string(dir.join("plant.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("plant.schema.json")).unwrap())
            .unwrap();
    let names: Vec<&str> = schema["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(header, names, "the schema lists the header's columns");
    // A quantity ticks.csv has carries ticks.csv's name (without legN_).
    let ticks = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let ticks_cols: Vec<&str> = ticks.lines().next().unwrap().split(',').collect();
    for c in [
        "theta1_ddot",
        "theta2_ddot",
        "tau_i1",
        "tau_i2",
        "impacts1",
        "impacts2",
    ] {
        assert!(header.contains(&c), "plant.csv has {c}");
        assert!(
            ticks_cols.contains(&format!("leg2_{c}").as_str()),
            "ticks.csv has leg2_{c}"
        );
    }
    assert!(!header.iter().any(|c| c.ends_with("_I")), "{header:?}");
    // t = n / 20 kHz, written as its shortest text: no 0.00015000000000000001.
    let mut n = 0u32;
    for line in lines {
        n += 1;
        let t = line.split(',').next().unwrap();
        assert_eq!(t, format!("{}", f64::from(n) / 20_000.0), "row {n}");
    }
    assert_eq!(n, 200, "0.01 s at 20 kHz");
    let cols = common::hil(&["columns", "--plant"]);
    assert!(String::from_utf8_lossy(&cols.stdout).contains("tau_i1"));
}

#[test]
fn a_plot_gives_each_unit_its_own_axis() {
    let dir = common::scratch("outputs-plot-units");
    common::run(&dir, &["--duration", "0.05"]);
    let svg = dir.join("mixed.svg");
    let out = common::hil(&[
        "plot",
        dir.to_str().unwrap(),
        "--signal",
        "leg1_fy,leg1_theta1,leg2_fy",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(!text.contains("[N, rad]"), "one axis for two units");
    assert!(
        text.contains("[N]") && text.contains("[rad]"),
        "an axis per unit"
    );
}

#[test]
fn a_misspelt_sweep_key_gets_the_did_you_mean_of_set() {
    let dir = common::scratch("outputs-sweep-key");
    let out = common::hil(&[
        "sweep",
        "--range",
        "controller.kpp[0]=1:2:2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("did you mean controller.kp?"), "{err}");
    assert_eq!(err.matches("controller.kpp[0] = 1").count(), 0, "{err}");
    // A known key whose values are all bad says so once.
    let out = common::hil(&[
        "sweep",
        "--range",
        "controller.kp[0]=-5:-1:2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.matches("controller.kp[0]").count(), 1, "{err}");
}

#[test]
fn a_scenario_file_given_as_a_config_points_to_hil_test() {
    let dir = common::scratch("outputs-scenario-config");
    let sc = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/silent-leg.toml");
    let out = common::hil(&["run", "--config", sc, "--out", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("hil test"), "{err}");
    assert!(!err.contains("unknown section"), "{err}");
}

#[test]
fn a_scenario_with_three_bad_checks_reports_all_three_briefly() {
    let dir = common::scratch("outputs-bad-checks");
    std::fs::create_dir_all(&dir).unwrap();
    let sc = dir.join("bad.toml");
    std::fs::write(
        &sc,
        "[scenario]\ndescription = \"x\"\nexpect = [\"distnce_m >= 1\", \"fault_cont == 0\", \"peak_torqe_nm[0] < 3\"]\n",
    )
    .unwrap();
    let out = common::hil(&[
        "test",
        sc.to_str().unwrap(),
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for (i, hint) in ["distance_m", "fault_count", "peak_torque_nm[0]"]
        .iter()
        .enumerate()
    {
        assert!(err.contains(&format!("scenario.expect[{i}]")), "{err}");
        assert!(err.contains(&format!("did you mean {hint}?")), "{err}");
    }
    // A did-you-mean, not the list of every value besides it.
    assert!(!err.contains("mean_abs_power_w"), "{err}");
}

#[test]
fn bus_log_is_a_possible_bus_laid_out_as_hil_budget_says() {
    let dir = common::scratch("outputs-bus-log");
    common::run(&dir, &["--duration", "1.0"]);
    // The layout hil budget gives for this configuration.
    let budget = common::hil(&["budget"]);
    let budget = String::from_utf8_lossy(&budget.stdout).to_string();
    let buses: Vec<String> = budget
        .lines()
        .filter_map(|l| l.trim().strip_prefix("bus "))
        .map(|l| l.split(':').next().unwrap().to_string())
        .collect();
    assert_eq!(
        buses,
        (0..6).map(|i| format!("can{i}")).collect::<Vec<_>>(),
        "{budget}"
    );
    // Each leg's frames on its own bus, the plant's Sync on every bus.
    let log = std::fs::read_to_string(dir.join("bus.log")).unwrap();
    let mut syncs = [0usize; 6];
    for line in log.lines() {
        let mut f = line.split_whitespace();
        let (_, iface, frame) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
        let bus = buses
            .iter()
            .position(|b| b == iface)
            .unwrap_or_else(|| panic!("{line}"));
        let id = u16::from_str_radix(frame.split('#').next().unwrap(), 16).unwrap();
        match protocol::id::unpack(id) {
            Ok((protocol::Function::Sync, _)) => syncs[bus] += 1,
            Ok((_, leg)) if leg > 0 => assert_eq!(usize::from(leg), bus + 1, "{line}"),
            _ => {}
        }
    }
    assert_eq!(syncs, [2000; 6], "a Sync per tick on every bus");
    // A bus could carry it: python-can reads it, and no frame on a bus ends
    // sooner after the one before than its unstuffed length at 1 Mbit/s.
    let out = std::process::Command::new(testkit::python(&["can"]))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/scripts/check_bus_timing.py"
        ))
        .arg(dir.join("bus.log"))
        .arg("1000000")
        .arg(buses.join(","))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("possible bus"), "{text}");
}

#[test]
fn the_bit_rate_is_a_key_the_budget_the_checks_and_bus_log_follow() {
    let text = |o: &std::process::Output| {
        format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    };
    let half = "bus.bitrate_bps=500000";
    // hil budget reckons at the key's rate: one leg's 2 kHz traffic is
    // 64 % of 1 Mbit/s, over the limit at 500 kbit/s.
    let b = common::hil(&["budget", "--set", half]);
    let t = text(&b);
    assert!(b.status.success(), "{t}");
    assert!(t.contains("of 500 kbit/s") && t.contains("OVER"), "{t}");
    // A can: layout at that rate is refused before the run, naming the rate.
    let cans = "can:vcan0,vcan1,vcan2,vcan3,vcan4,vcan5";
    let r = common::hil(&[
        "run",
        "--out",
        "/nonexistent/x",
        "--transport",
        cans,
        "--set",
        half,
    ]);
    let t = text(&r);
    assert_eq!(r.status.code(), Some(2), "{t}");
    assert!(t.contains("500 kbit/s") && t.contains("bus vcan0"), "{t}");
    // An actuator master's default cycle halves with the rate (200 -> 100 Hz).
    let m = common::hil(&["budget", "--set", "bus.profile=mit", "--set", half]);
    let t = text(&m);
    assert!(
        t.contains("master cycle 100 Hz") && t.contains("of 500 kbit/s"),
        "{t}"
    );
    // In-process the run goes on, warned that its log's buses are
    // overloaded, and bus.log is timed at 500 kbit/s: a possible bus at
    // that rate, its frames falling behind their ticks.
    let last_end = |dir: &std::path::Path| {
        let log = std::fs::read_to_string(dir.join("bus.log")).unwrap();
        let line = log.lines().last().unwrap().to_string();
        line[1..line.find(')').unwrap()].parse::<f64>().unwrap()
    };
    let dir = common::scratch("outputs-bitrate");
    let out = common::hil(&[
        "run",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
        "--duration",
        "0.2",
        "--set",
        half,
    ]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    assert!(
        t.contains("warning: bus.log") && t.contains("bus can0 carries 128.8 %"),
        "{t}"
    );
    let slow = last_end(&dir);
    // A tick's three frames take about 560 us of its 500 there: 400 ticks
    // leave the last ones more than 20 ms behind.
    assert!(slow > 0.22, "the last frame at 500 kbit/s ends at {slow} s");
    let check = |rate: &str| {
        let o = std::process::Command::new(testkit::python(&["can"]))
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/scripts/check_bus_timing.py"
            ))
            .arg(dir.join("bus.log"))
            .arg(rate)
            .arg("can0,can1,can2,can3,can4,can5")
            .output()
            .unwrap();
        text(&o)
    };
    assert!(
        check("500000").contains("possible bus"),
        "{}",
        check("500000")
    );
    // At 1 Mbit/s the last tick's frames end within it.
    let fast = common::scratch("outputs-bitrate-1m");
    common::run(&fast, &["--duration", "0.2"]);
    let end = last_end(&fast);
    assert!(
        (0.1995..=0.2).contains(&end),
        "the last frame at 1 Mbit/s ends at {end} s"
    );
}
