//! The firmware in the loop: the 3 s default walk with the leg controllers
//! running as firmware in QEMU (mps2-an386) gives the same ticks.csv, byte
//! for byte, as the in-process run; and the firmware self-test passes under
//! QEMU. These tests need qemu-system-arm and the thumbv7em-none-eabihf
//! target; without them they fail, naming the install commands.

mod common;

use hil_engine::transport::firmware;
use hil_engine::transport::qemu::{qemu_command, spawn_logged, QEMU, QEMU_INSTALL};
use std::time::{Duration, Instant};

fn require_qemu() {
    let program = std::env::var("HIL_QEMU").unwrap_or_else(|_| QEMU.into());
    let found = std::process::Command::new(&program)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "{program} is missing: these tests run the firmware under QEMU; run `./dev setup`, or `{QEMU_INSTALL}`"
    );
}

#[test]
fn qemu_walk_logs_the_same_ticks_as_the_in_process_run() {
    require_qemu();
    let host = common::scratch("qemu-walk-inproc");
    let fw = common::scratch("qemu-walk-qemu");
    let h = common::run(&host, &[]);
    let q = common::run(&fw, &["--transport", "qemu"]);
    assert_eq!(q["status"], "completed", "{}", q["failure"]);
    assert_eq!(q["transport"], "qemu");
    assert_eq!(q["ticks"], h["ticks"]);
    let (sh, sq) = (
        common::sha256(&host.join("ticks.csv")),
        common::sha256(&fw.join("ticks.csv")),
    );
    assert_eq!(sq, sh, "ticks.csv of the qemu run differs from in-process");
    assert_eq!(q["log_sha256"], h["log_sha256"]);
    let f = &q["firmware"];
    assert!(f.is_object() && f.get("error").is_none(), "firmware: {f}");
    let median = f["instructions_per_tick_median"].as_u64().unwrap();
    let max = f["instructions_per_tick_max"].as_u64().unwrap();
    assert!(0 < median && median <= max, "median {median}, max {max}");
    // Issue 5's budget, per leg and tick, over every tick of the walk.
    let budget = f["instructions_budget_per_tick"].as_u64().unwrap();
    assert_eq!(budget, 3000);
    assert!(
        max <= budget,
        "max {max} instructions per leg per tick > {budget}"
    );
    assert_eq!(f["within_budget"], true);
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
    assert_eq!(f["instructions_per_systick_count"], 40.0);
}

#[test]
fn firmware_selftest_passes_under_qemu() {
    require_qemu();
    let image = firmware::build("selftest").unwrap_or_else(|e| panic!("{e}"));
    let dir = common::scratch("qemu-selftest");
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("selftest.log");
    // The self-test does not use the UART.
    let cmd = qemu_command(&image, "null");
    let mut child = spawn_logged(cmd, &log).unwrap_or_else(|e| panic!("{e}"));
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the self-test did not exit within 120 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = std::fs::read_to_string(&log).unwrap();
    assert!(status.success(), "self-test failed ({status}):\n{out}");
    assert!(out.contains("selftest: all checks passed"), "{out}");
    assert_eq!(out.matches("selftest ok").count(), 5, "{out}");
}
