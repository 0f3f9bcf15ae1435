//! `hil run --dbc FILE --map FILE`: this project's leg firmware behind the
//! DBC gateway (hil-engine/src/transport/gateway.rs, docs/DBC.md). The
//! plant speaks contrib/dbc-controller/robot.dbc (4 ms, 250 Hz), the
//! gateway turns its frames into the firmware's Sync and Sensor frames and
//! the firmware's Command frames into the DBC's torque messages. The robot
//! walks as the default walk does, cantools decodes every frame of bus.log
//! with the DBC, a PTY link gives the same ticks as in-process, and a CAN
//! bus is refused with the reason.

mod common;

use common::{hil, run, scratch};
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const DBC: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../contrib/dbc-controller/robot.dbc"
);
const MAP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../contrib/dbc-controller/robot.map.toml"
);

fn dbc_args<'a>(more: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["--dbc", DBC, "--map", MAP];
    v.extend_from_slice(more);
    v
}

#[test]
fn the_firmware_walks_behind_the_dbc_gateway() {
    let t0 = std::time::Instant::now();
    let dir = scratch("dbc-run-3s");
    let s = run(&dir, &dbc_args(&["--duration", "3"]));
    let dbc_wall = t0.elapsed().as_secs_f64();
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["fault_count"], 0, "{s}");
    assert_eq!(s["problems"].as_array().map(Vec::len), Some(0), "{s}");
    assert_eq!(s["ticks"], 750, "3 s at the DBC's 4 ms cycle");
    assert_eq!(s["bus"]["frames_rejected"], 0, "{s}");
    assert_eq!(s["bus"]["commands_used"], 750 * 6, "{s}");
    assert_eq!(s["missing_commands"], 0, "{s}");
    // The firmware's own frames are counted through the gateway.
    assert!(s["bus"]["heartbeats"].as_u64().unwrap() > 0, "{s}");

    // The same firmware and law at the same 250 Hz without the DBC (the
    // hil profile's own frames), and the default walk (2 kHz), computed here.
    let t1 = std::time::Instant::now();
    let same = run(
        &scratch("dbc-run-250"),
        &["--duration", "3", "--set", "controller.control_rate_hz=250"],
    );
    let same_wall = t1.elapsed().as_secs_f64();
    let base = run(&scratch("dbc-run-base"), &["--duration", "3"]);
    let num = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
    let (d, h) = (num(&s, "distance_m"), num(&s, "mean_body_height_m"));
    let (d1, h1) = (num(&same, "distance_m"), num(&same, "mean_body_height_m"));
    let (d0, h0) = (num(&base, "distance_m"), num(&base, "mean_body_height_m"));
    eprintln!(
        "hil run --dbc: {d:.4} m at {h:.4} m ({dbc_wall:.1} s); the 250 Hz firmware walk: {d1:.4} m at {h1:.4} m ({same_wall:.1} s); the default 2 kHz walk: {d0:.4} m at {h0:.4} m"
    );
    // The gateway costs the walk only the DBC's resolution.
    assert!(
        (d - d1).abs() <= 0.01 * d1,
        "{d} m behind the gateway, {d1} m the same firmware at 250 Hz"
    );
    assert!((h - h1).abs() <= 0.002, "{h} m, {h1} m");
    // The rate does more: the fractional-order law at 250 Hz walks ahead of
    // its 2 kHz walk (3.20 m against 2.96 m in 3 s, docs/DBC.md).
    assert!(
        (d - d0).abs() <= 0.10 * d0,
        "{d} m behind the gateway, {d0} m the default walk"
    );
    assert!((h - h0).abs() <= 0.01, "{h} m, {h0} m");

    // bus.log is the DBC's side: cantools decodes every frame with robot.dbc.
    let python = testkit::python(&["cantools"]);
    let check = Command::new(python)
        .arg(format!("{ROOT}/contrib/dbc-controller/check_log.py"))
        .arg(DBC)
        .arg(dir.join("bus.log"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&check.stdout);
    assert!(
        check.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&check.stderr)
    );
    eprintln!("{said}");
    // 10 messages from the plant and 6 torque messages a tick.
    assert!(said.starts_with("12000 frames decoded"), "{said}");
}

#[test]
fn a_pty_link_gives_the_same_ticks_as_in_process() {
    let a = scratch("dbc-run-inproc");
    let b = scratch("dbc-run-pty");
    let sa = run(&a, &dbc_args(&["--duration", "1"]));
    let sb = run(&b, &dbc_args(&["--duration", "1", "--transport", "pty"]));
    assert_eq!(sb["transport"], "pty");
    for s in [&sa, &sb] {
        assert_eq!(s["status"], "completed", "{s}");
        assert_eq!(s["bus"]["frames_rejected"], 0, "{s}");
    }
    let ta = std::fs::read(a.join("ticks.csv")).unwrap();
    let tb = std::fs::read(b.join("ticks.csv")).unwrap();
    assert!(ta.len() > 10_000);
    assert!(ta == tb, "ticks.csv differs between inproc and pty");
}

#[test]
fn a_can_bus_is_refused_with_the_reason() {
    let dir = scratch("dbc-run-can");
    let out = hil(&[
        "run",
        "--quiet",
        "--dbc",
        DBC,
        "--map",
        MAP,
        "--duration",
        "1",
        "--transport",
        "can:vcan0",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("hil plant --dbc"), "{err}");
    assert!(err.contains("firmware's own frames"), "{err}");
    assert!(!dir.join("summary.json").exists());
}
