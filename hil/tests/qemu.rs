//! The firmware in the loop on every emulated machine
//! (`hil_engine::transport::firmware::MACHINES`: the Cortex-M4F mps2-an386, the
//! Cortex-M3 mps2-an385, the Cortex-M33 mps2-an505, the RISC-V rv32imac
//! virt): the 3 s default walk
//! with the leg controllers running as firmware in QEMU gives the same
//! ticks.csv, byte for byte, as the in-process run (and its bus.log after
//! the handshake), within the instruction
//! budget of the processor's class; and the firmware self-test passes on
//! each machine. These tests need the emulators and the Rust targets
//! (`./dev setup`); without them they fail, naming the install commands.

mod common;

use hil_engine::transport::firmware::{self, QemuMachine};
use hil_engine::transport::qemu::{install_command, qemu_command, spawn_logged};
use std::path::Path;
use std::time::{Duration, Instant};

fn require_qemu(m: &QemuMachine) {
    common::require_qemu(m, "these tests run the firmware under QEMU");
}

/// Machines whose class budget is not met yet, with the ceiling the test
/// holds them to so that they do not get worse. None today: since the IK
/// finds theta_1's sine and cosine from the geometry (issue 19), the RISC-V
/// virt machine costs 12,832 median / 14,880 max instructions per leg per
/// tick against 15,000 (docs/PERFORMANCE.md). Every machine is asserted
/// within its class budget.
const NOT_YET_MET: &[(&str, u64)] = &[];

fn machine(name: &str) -> &'static QemuMachine {
    firmware::machine(name).unwrap_or_else(|e| panic!("{e}"))
}

/// The walk on `m` with every joint law (`controller.law`), each against
/// its in-process walk.
fn walk_on(m: &'static QemuMachine) {
    require_qemu(m);
    for law in controller::config::Law::NAMES {
        walk_law_on(m, law);
    }
}

/// The walk with `law` on `m` against the in-process walk: the same
/// ticks.csv, the figures named after the machine, the budget of its class met.
fn walk_law_on(m: &'static QemuMachine, law: &str) {
    let host = common::scratch(&format!("qemu-walk-inproc-{}-{law}", m.name));
    let fw = common::scratch(&format!("qemu-walk-{}-{law}", m.name));
    let law_set = format!("controller.law={law}");
    let h = common::run(&host, &["--set", &law_set]);
    let set = format!("qemu.machine={}", m.name);
    let q = common::run(
        &fw,
        &["--transport", "qemu", "--set", &set, "--set", &law_set],
    );
    assert_eq!(q["status"], "completed", "{law}: {}", q["failure"]);
    assert_eq!(q["law"], law);
    assert_eq!(q["fault_count"], 0, "{law}: {}", q["faults"]);
    assert_eq!(q["transport"], "qemu");
    assert_eq!(q["ticks"], h["ticks"]);
    let (sh, sq) = (
        common::sha256(&host.join("ticks.csv")),
        common::sha256(&fw.join("ticks.csv")),
    );
    assert_eq!(
        sq, sh,
        "ticks.csv of the {law} walk on {} differs from in-process",
        m.name
    );
    assert_eq!(q["log_sha256"], h["log_sha256"]);
    // bus.log too, once the handshake is over: how often the plant repeats
    // the configuration (every 250 ms of wall time until the firmware
    // answers) depends on how fast the emulator boots, and the buses carry
    // those frames first, at t = 0; each round's 2.4 ms on a bus drains in
    // about 5.5 ms of the walk. From 1 s on every frame and its bit timing
    // are the in-process run's.
    let walk = |dir: &Path| -> Vec<String> {
        std::fs::read_to_string(dir.join("bus.log"))
            .unwrap()
            .lines()
            .filter(|l| l[1..l.find(')').unwrap()].parse::<f64>().unwrap() >= 1.0)
            .map(str::to_string)
            .collect()
    };
    let (bh, bq) = (walk(&host), walk(&fw));
    assert!(bh.len() > 60_000, "{} lines", bh.len());
    assert!(
        bh == bq,
        "bus.log of the {law} walk on {} differs from in-process after 1 s",
        m.name
    );
    let f = &q["firmware"];
    assert!(f.is_object() && f.get("error").is_none(), "firmware: {f}");
    assert_eq!(f["machine"], m.name);
    assert_eq!(f["target"], m.target);
    assert_eq!(f["fpu"], m.fpu);
    assert!(
        f["cpu"].as_str().unwrap().starts_with(m.cpu),
        "cpu {}",
        f["cpu"]
    );
    let median = f["instructions_per_tick_median"].as_u64().unwrap();
    let max = f["instructions_per_tick_max"].as_u64().unwrap();
    assert!(0 < median && median <= max, "median {median}, max {max}");
    // The budget of the processor's class, per leg and tick, over every tick of the walk.
    let budget = f["instructions_budget_per_tick"].as_u64().unwrap();
    assert_eq!(budget, u64::from(m.budget));
    eprintln!(
        "{} {law}: {median} median / {max} max instructions per leg per tick (budget {budget})",
        m.name
    );
    match NOT_YET_MET.iter().find(|(name, _)| *name == m.name) {
        None => {
            assert!(
                max <= budget,
                "{}: max {max} instructions per leg per tick > the budget {budget} of its class",
                m.name
            );
            assert_eq!(f["within_budget"], true);
        }
        Some((_, ceiling)) => {
            eprintln!(
                "{}: the class budget of {budget} is NOT met (max {max}); held to {ceiling}",
                m.name
            );
            assert_eq!(
                f["within_budget"], false,
                "{} is within budget now: drop it from NOT_YET_MET",
                m.name
            );
            assert!(
                max <= *ceiling,
                "{}: max {max} > the ceiling {ceiling}",
                m.name
            );
        }
    }
    let per_leg = f["per_leg"].as_array().unwrap();
    assert_eq!(per_leg.len(), 6);
    for leg in per_leg {
        assert_eq!(leg["ticks"], 6000, "{leg}");
    }
    let text = f["text_bytes"].as_u64().unwrap();
    assert!(text > 1024, "text {text} B holds at least the vector table");
    assert!(f["ram_bytes"].as_u64().unwrap() > 0);
    let stack = f["stack_high_water_bytes"].as_u64().unwrap();
    assert!(stack > 0 && stack < 64 * 1024, "stack high water {stack} B");
    // The meter's resolution: SysTick counts the machine's processor clock.
    assert!(f["instructions_per_systick_count"].as_f64().unwrap() >= 1.0);
}

/// The self-test on `m`: every check passes, the process exits 0.
fn selftest_on(m: &'static QemuMachine) {
    require_qemu(m);
    let image = firmware::build(m, "selftest").unwrap_or_else(|e| panic!("{e}"));
    let dir = common::scratch(&format!("qemu-selftest-{}", m.name));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("selftest.log");
    // The self-test does not use the UART.
    let cmd = qemu_command(m, &image, "null");
    let mut child = spawn_logged(cmd, &log, &install_command(m)).unwrap_or_else(|e| panic!("{e}"));
    let deadline = Instant::now() + Duration::from_secs(300);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the self-test on {} did not exit within 300 s", m.name);
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = String::from_utf8_lossy(&std::fs::read(&log).unwrap()).into_owned();
    assert!(
        status.success(),
        "self-test on {} failed ({status}):\n{out}",
        m.name
    );
    assert!(out.contains(&format!("selftest on {}", m.name)), "{out}");
    assert!(out.contains("selftest: all checks passed"), "{out}");
    assert_eq!(out.matches("selftest ok").count(), 5, "{out}");
}

#[test]
fn every_machine_has_a_test() {
    let names: Vec<&str> = firmware::MACHINES.iter().map(|m| m.name).collect();
    assert_eq!(names, ["mps2-an386", "mps2-an385", "mps2-an505", "virt"]);
}

#[test]
fn walk_on_mps2_an386_cortex_m4f_logs_the_in_process_ticks() {
    walk_on(machine("mps2-an386"));
}

#[test]
fn walk_on_mps2_an385_cortex_m3_logs_the_in_process_ticks() {
    walk_on(machine("mps2-an385"));
}

#[test]
fn walk_on_mps2_an505_cortex_m33_logs_the_in_process_ticks() {
    walk_on(machine("mps2-an505"));
}

#[test]
fn walk_on_virt_rv32imac_logs_the_in_process_ticks() {
    walk_on(machine("virt"));
}

#[test]
fn selftest_passes_on_mps2_an386() {
    selftest_on(machine("mps2-an386"));
}

#[test]
fn selftest_passes_on_mps2_an385() {
    selftest_on(machine("mps2-an385"));
}

#[test]
fn selftest_passes_on_mps2_an505() {
    selftest_on(machine("mps2-an505"));
}

#[test]
fn selftest_passes_on_virt() {
    selftest_on(machine("virt"));
}

#[test]
fn an_unknown_machine_is_refused_with_the_list() {
    let out = common::hil(&[
        "run",
        "--quiet",
        "--transport",
        "qemu",
        "--set",
        "qemu.machine=mps2-an999",
        "--out",
        common::scratch("qemu-bad-machine").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("mps2-an999") && err.contains("mps2-an505"),
        "{err}"
    );
}
