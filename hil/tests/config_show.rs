//! `hil config show [--defaults]` and `resolved.toml`: every key of the
//! host's list and the plant's, read back by Python's own TOML parser
//! (`tomllib`), and fed back as a config file that builds the same run.

mod common;

use common::{hil, scratch};
use std::process::Command;

fn stdout_ok(args: &[&str]) -> String {
    let out = hil(args);
    assert!(
        out.status.success(),
        "hil {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

/// Parses TOML with Python's tomllib and returns it as JSON.
fn python_toml(path: &std::path::Path) -> serde_json::Value {
    let py = testkit::python(&["tomllib"]);
    let out = Command::new(py)
        .args([
            "-c",
            "import json, sys, tomllib; print(json.dumps(tomllib.load(open(sys.argv[1], 'rb'))))",
            path.to_str().unwrap(),
        ])
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "tomllib refused {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("json")
}

/// The comment lines removed: what a config file holds.
fn body(text: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn config_show_lists_every_key_as_a_valid_config_file() {
    let dir = scratch("config-show");
    std::fs::create_dir_all(&dir).unwrap();
    let defaults = stdout_ok(&["config", "show", "--defaults"]);
    let file = dir.join("defaults.toml");
    std::fs::write(&file, &defaults).unwrap();
    let doc = python_toml(&file);

    // Every key of both lists, with its meaning above it.
    let mut sections = std::collections::BTreeSet::new();
    for k in hil_engine::config::keys::KEYS {
        assert!(
            doc[k.section].get(k.name).is_some(),
            "{}.{} missing from config show",
            k.section,
            k.name
        );
        assert!(
            defaults.contains(&format!("# {}\n", k.meaning)),
            "{}",
            k.name
        );
        sections.insert(k.section);
    }
    for k in plant::config::KEYS {
        assert!(
            doc[k.section].get(k.name).is_some(),
            "{} missing from config show",
            k.path()
        );
        assert!(
            defaults.contains(&format!("# {}\n", k.meaning)),
            "{}",
            k.name
        );
        sections.insert(k.section);
    }
    let keys = hil_engine::config::keys::KEYS.len() + plant::config::KEYS.len();
    let shown: usize = sections
        .iter()
        .map(|s| doc[*s].as_object().unwrap().len())
        .sum();
    assert_eq!(
        shown, keys,
        "config show lists exactly the keys of the two lists"
    );
    // Defaults as the tables print them, and the Table II soils.
    assert_eq!(doc["robot"]["body_mass_kg"], 88.0);
    assert_eq!(doc["controller"]["kp"], serde_json::json!([1500.0, 4000.0]));
    assert_eq!(doc["plant"]["integrator"], "rk2");
    assert_eq!(doc["ground"]["damping_x"], "eq13");
    let soils: Vec<&str> = doc["soil"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert!(
        soils.contains(&"concrete") && soils.contains(&"peat"),
        "{soils:?}"
    );

    // Fed back as --config, it is the same configuration.
    let again = stdout_ok(&["config", "show", "--config", file.to_str().unwrap()]);
    assert_eq!(body(&again), body(&defaults));

    // --set reaches both halves; the plant rate is one fact under two names.
    let set = stdout_ok(&[
        "config",
        "show",
        "--set",
        "plant.soil=sand",
        "--set",
        "robot.link_length_m=0.6",
        "--set",
        "plant.rate_hz=40000",
    ]);
    assert!(set.contains("\nsoil = \"sand\"\n"), "{set}");
    assert!(set.contains("\nlink_length_m = [0.6, 0.6]\n"), "{set}");
    assert!(set.contains("\nplant_rate_hz = 40000.0\n"), "{set}");
    let f2 = dir.join("set.toml");
    std::fs::write(&f2, &set).unwrap();
    let back = stdout_ok(&["config", "show", "--config", f2.to_str().unwrap()]);
    assert_eq!(body(&back), body(&set));

    // --defaults with --set is refused (exit 2), as is a misspelled plant key,
    // with a suggestion.
    let out = hil(&["config", "show", "--defaults", "--set", "plant.soil=sand"]);
    assert_eq!(out.status.code(), Some(2));
    let out = hil(&["config", "show", "--set", "plant.intgrator=rk4"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("plant.integrator"), "{err}");
}

#[test]
fn resolved_toml_holds_every_key_and_builds_the_same_run() {
    let dir = scratch("config-resolved");
    let a = dir.join("a");
    let b = dir.join("b");
    let out = hil(&[
        "run",
        "--quiet",
        "--duration",
        "0.05",
        "--soil",
        "gravel",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let resolved = a.join("resolved.toml");
    let doc = python_toml(&resolved);
    for k in plant::config::KEYS {
        assert!(doc[k.section].get(k.name).is_some(), "{} missing", k.path());
    }
    for k in hil_engine::config::keys::KEYS {
        assert!(
            doc[k.section].get(k.name).is_some(),
            "{}.{} missing",
            k.section,
            k.name
        );
    }
    assert_eq!(doc["plant"]["soil"], "gravel");
    // The resolved file as the only input gives the same ticks.csv.
    let out = hil(&[
        "run",
        "--quiet",
        "--config",
        resolved.to_str().unwrap(),
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        common::sha256(&a.join("ticks.csv")),
        common::sha256(&b.join("ticks.csv"))
    );
}
