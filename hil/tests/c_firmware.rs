//! A leg firmware not written here: `contrib/c-firmware`, the six leg
//! controllers in plain C for QEMU's mps2-an386 (Cortex-M4F), built with
//! Debian's gcc-arm-none-eabi by `make -C contrib/c-firmware`, walks the
//! default 3 s walk over `--transport qemu` without a fault and reports its
//! instruction counts; and its one protocol header (`src/protocol.h`) names
//! this protocol's version, identifiers, frame lengths and parameter
//! indices. These tests need arm-none-eabi-gcc, make and qemu-system-arm
//! (`./dev setup`); without them they fail, naming the install command.

mod common;

use hil_engine::transport::firmware;
use protocol::{Function, Param};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn c_firmware_dir() -> PathBuf {
    let dir = testkit::root().join("contrib/c-firmware");
    dir.canonicalize().unwrap_or(dir)
}

/// `make -C contrib/c-firmware`; the image it builds.
fn build() -> PathBuf {
    testkit::program(
        &["arm-none-eabi-gcc"],
        "gcc-arm-none-eabi",
        "to build the C leg firmware (contrib/c-firmware)",
    );
    testkit::program(&["make"], "make", "to build contrib/c-firmware");
    let dir = c_firmware_dir();
    let t0 = Instant::now();
    let out = Command::new("make")
        .arg("-C")
        .arg(&dir)
        .output()
        .expect("make runs");
    assert!(
        out.status.success(),
        "make -C {} failed ({}):\n{}\n{}",
        dir.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let elf = dir.join("build/leg.elf");
    assert!(
        elf.is_file(),
        "make succeeded but {} is missing",
        elf.display()
    );
    let elf = elf.canonicalize().expect("the image's path");
    eprintln!(
        "built {} with make in {:.1} s",
        elf.display(),
        t0.elapsed().as_secs_f64()
    );
    elf
}

/// The last 20 lines of the emulator's output.
fn log_tail(path: &Path) -> String {
    let text = String::from_utf8_lossy(&std::fs::read(path).unwrap_or_default()).into_owned();
    firmware::tail(&text, 20)
}

fn require_qemu() {
    common::require_qemu(
        firmware::default_machine(),
        "this test runs the C firmware under QEMU",
    );
}

#[test]
fn the_c_firmware_walks_the_default_walk_under_qemu_without_a_fault() {
    require_qemu();
    let elf = build();
    let dir = common::scratch("c-firmware-walk");
    let set = format!("qemu.firmware={}", elf.display());
    let t0 = Instant::now();
    let out = common::hil(&[
        "run",
        "--quiet",
        "--transport",
        "qemu",
        "--set",
        &set,
        "--out",
        dir.to_str().unwrap(),
    ]);
    let wall = t0.elapsed().as_secs_f64();
    let qemu_log = || log_tail(&dir.join("qemu.log"));
    assert!(
        out.status.success(),
        "hil run over qemu with {} failed ({}):\n{}\n{}\nqemu.log ends:\n{}",
        elf.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
        qemu_log()
    );
    let s = common::summary(&dir);
    assert_eq!(s["status"], "completed", "{}", s["failure"]);
    assert_eq!(s["transport"], "qemu");
    assert_eq!(s["ticks"], 6000);
    assert_eq!(
        s["problems"],
        serde_json::json!([]),
        "problems: {}",
        s["problems"]
    );
    assert_eq!(s["fault_count"], 0, "faults: {}", s["faults"]);
    assert_eq!(s["faults"], serde_json::json!([]));
    assert_eq!(s["missing_commands"], 0);
    // Every leg went to RUNNING and never to FAULT.
    let changes = s["state_changes"].as_array().expect("state_changes");
    for leg in 1..=6u64 {
        assert!(
            changes
                .iter()
                .any(|c| c["leg"] == leg && c["state"] == "RUNNING"),
            "leg {leg} never ran: {changes:?}"
        );
    }
    assert!(
        changes
            .iter()
            .all(|c| c["state"] != "FAULT" && c["fault"] == "NONE"),
        "{changes:?}"
    );
    // The body walked: the plan is 3 m (1 m/s for 3 s).
    let distance = s["distance_m"].as_f64().unwrap();
    let planned = s["planned_distance_m"].as_f64().unwrap();
    assert!((planned - 3.0).abs() < 1e-9, "planned {planned} m");
    assert!(
        distance > 2.0 && distance < 3.5,
        "walked {distance:.3} m of the planned {planned} m"
    );
    let height = s["mean_body_height_m"].as_f64().unwrap();
    assert!((0.8..1.0).contains(&height), "mean body height {height} m");
    // The firmware's report was read (summary.json's `firmware`).
    let f = &s["firmware"];
    assert!(
        f.is_object() && f.get("error").is_none(),
        "no firmware figures: {f}\nqemu.log ends:\n{}",
        qemu_log()
    );
    assert_eq!(f["image"], elf.display().to_string());
    assert_eq!(f["machine"], "mps2-an386");
    // The image says what built it (not the machine's Rust target).
    assert_eq!(f["target"], "arm-none-eabi", "{f}");
    assert_eq!(s["bus"]["frames_rejected"], 0, "{}", s["bus"]);
    let per_leg = f["per_leg"].as_array().unwrap();
    assert_eq!(per_leg.len(), 6, "{f}");
    for leg in per_leg {
        assert_eq!(leg["ticks"], 6000, "{leg}");
    }
    let median = f["instructions_per_tick_median"].as_u64().unwrap();
    let max = f["instructions_per_tick_max"].as_u64().unwrap();
    assert!(0 < median && median <= max, "median {median}, max {max}");
    assert!(f["batches"].as_u64().unwrap() > 6000, "{f}");
    assert!(f["instructions_per_systick_count"].as_f64().unwrap() >= 1.0);
    let stack = f["stack_high_water_bytes"].as_u64().unwrap();
    assert!(stack > 0 && stack < 32 * 1024, "stack high water {stack} B");
    eprintln!(
        "the C firmware walked {distance:.3} m of {planned} m in {} ticks (body at {height:.4} m, {} faults, {} saturated ticks) in {wall:.1} s wall; {median} median / {max} max instructions per leg per tick (budget {}), {} B text, {} B static RAM, {stack} B stack",
        s["ticks"],
        s["fault_count"],
        s["saturated_ticks"],
        f["instructions_budget_per_tick"],
        f["text_bytes"],
        f["ram_bytes"]
    );
}

/// `#define NAME VALUE` lines of a C header whose VALUE is an integer
/// (decimal or hex, an optional `u` suffix).
fn defines(text: &str) -> BTreeMap<String, u64> {
    text.lines()
        .filter_map(|l| {
            let mut w = l.split_whitespace();
            if w.next()? != "#define" {
                return None;
            }
            let name = w.next()?;
            let v = w.next()?.trim_end_matches(['u', 'U']);
            let value = match v.strip_prefix("0x").or_else(|| v.strip_prefix("0X")) {
                Some(hex) => u64::from_str_radix(hex, 16).ok()?,
                None => v.parse().ok()?,
            };
            Some((name.to_string(), value))
        })
        .collect()
}

#[test]
fn the_c_firmware_header_names_this_protocols_version_ids_and_parameters() {
    let path = c_firmware_dir().join("src/protocol.h");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let d = defines(&text);
    let get = |name: &str| -> u64 {
        *d.get(name)
            .unwrap_or_else(|| panic!("{} defines no {name}", path.display()))
    };
    let version = get("PROTOCOL_VERSION");
    assert_eq!(
        version,
        u64::from(protocol::PROTOCOL_VERSION),
        "{} says PROTOCOL_VERSION {version}, the protocol crate is at version {}: port the change (protocol/src/wire/config.rs lists what each version changed) and set the header's version",
        path.display(),
        protocol::PROTOCOL_VERSION
    );
    // The identifiers and frame lengths.
    let functions = [
        ("ID_SYNC", Function::Sync, "LEN_SYNC"),
        ("ID_STATUS_BASE", Function::Status, "LEN_STATUS"),
        ("ID_COMMAND_BASE", Function::Command, "LEN_COMMAND"),
        ("ID_SENSOR_BASE", Function::Sensor, "LEN_SENSOR"),
        ("ID_CLOCK", Function::Clock, "LEN_CLOCK"),
        ("ID_HEARTBEAT_BASE", Function::Heartbeat, "LEN_HEARTBEAT"),
        ("ID_CONFIG_BASE", Function::Config, "LEN_CONFIG"),
        ("ID_COMMIT_BASE", Function::ConfigCommit, "LEN_COMMIT"),
        ("ID_ACK_BASE", Function::ConfigAck, "LEN_ACK"),
    ];
    for (id, function, len) in functions {
        assert_eq!(get(id), u64::from(function.base()), "{id} ({function:?})");
        assert_eq!(
            get(len),
            u64::from(protocol::message::frame_len(function)),
            "{len} ({function:?})"
        );
    }
    assert_eq!(get("NODE_PLANT"), u64::from(protocol::PLANT));
    assert_eq!(get("MAX_LEGS"), u64::from(protocol::MAX_LEGS));
    assert_eq!(
        get("STATUS_MIN_INTERVAL_TICKS"),
        u64::from(protocol::wire::status::STATUS_MIN_INTERVAL_TICKS)
    );
    assert_eq!(
        get("HEARTBEAT_PERIOD_TICKS"),
        u64::from(protocol::wire::heartbeat::HEARTBEAT_PERIOD_TICKS)
    );
    // Every parameter index the firmware reads, by its DBC name.
    let mut checked = Vec::new();
    for (name, &index) in d.iter().filter(|(n, _)| n.starts_with("PARAM_")) {
        if matches!(name.as_str(), "PARAM_COUNT_MIN" | "PARAM_SLOTS") {
            continue;
        }
        let dbc = &name["PARAM_".len()..];
        let p = Param::ALL
            .into_iter()
            .find(|p| p.describe().0 == dbc)
            .unwrap_or_else(|| panic!("{name}: the protocol has no parameter {dbc}"));
        assert_eq!(
            index, p as u64,
            "{name}: the protocol's {p:?} has index {}",
            p as u8
        );
        checked.push(format!("{dbc}={index}"));
    }
    // The firmware reads indices below PARAM_COUNT_MIN and stores up to
    // PARAM_SLOTS raw words: room for every parameter the plant sends.
    let min = get("PARAM_COUNT_MIN");
    let slots = get("PARAM_SLOTS");
    let count = protocol::PARAM_COUNT as u64;
    assert!(
        min <= count,
        "PARAM_COUNT_MIN {min} > the protocol's {count} parameters"
    );
    assert!(
        count <= slots,
        "the protocol has {count} parameters, the firmware stores {slots}"
    );
    assert!(
        d.iter()
            .filter(|(n, _)| n.starts_with("PARAM_")
                && !n.ends_with("_MIN")
                && !n.ends_with("_SLOTS"))
            .all(|(_, &i)| i < min),
        "a parameter index the firmware reads is not below PARAM_COUNT_MIN {min}"
    );
    eprintln!(
        "{}: protocol version {version}, {} identifiers and lengths, {} parameter indices ({}), {min} needed of {count} sent, {slots} slots: all as the protocol crate has them",
        path.display(),
        functions.len(),
        checked.len(),
        checked.join(" ")
    );
}

#[test]
fn the_header_parser_reads_hex_decimal_and_suffixes() {
    let d = defines("#define A 4\n#define B 0x7C0u /* x */\n#define C 1e-4f\n  #define D 25u\n");
    assert_eq!(d.get("A"), Some(&4));
    assert_eq!(d.get("B"), Some(&0x7C0));
    assert_eq!(d.get("C"), None);
    assert_eq!(d.get("D"), Some(&25));
    eprintln!("the header parser reads 4, 0x7C0u and 25u, and skips 1e-4f");
}
