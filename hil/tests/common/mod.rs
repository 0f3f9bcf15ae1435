//! Helpers for the CLI tests: run the real `hil` binary into a scratch folder.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh output folder under the target dir, removed first if present.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Runs `hil ARGS`, returning its output.
pub fn hil(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(args)
        .output()
        .expect("the hil binary runs")
}

/// Runs `hil run --quiet --out DIR ARGS` and returns the parsed summary; panics with the output on failure.
pub fn run(dir: &Path, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["run", "--quiet", "--out", dir.to_str().unwrap()];
    all.extend_from_slice(args);
    let out = hil(&all);
    assert!(
        out.status.success(),
        "hil {all:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    summary(dir)
}

/// Reads DIR/summary.json.
pub fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json exists");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// SHA-256 of a file, lowercase hex, computed independently of hil's own hash.
pub fn sha256(path: &Path) -> String {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(path).expect("file exists");
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Waits (at most 60 s) until a run writing into `dir` has flushed ticks.csv past 100 kB.
pub fn wait_for_ticks(dir: &Path) {
    let t0 = std::time::Instant::now();
    while std::fs::metadata(dir.join("ticks.csv")).map_or(0, |m| m.len()) < 100_000 {
        assert!(
            t0.elapsed() < std::time::Duration::from_secs(60),
            "the run never wrote ticks.csv"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Fails, naming `./dev setup` and the install command, unless the QEMU
/// program of machine `m` runs (`HIL_QEMU` overrides it); `what`: what needs it.
pub fn require_qemu(m: &hil_engine::transport::firmware::QemuMachine, what: &str) {
    let program = std::env::var("HIL_QEMU").unwrap_or_else(|_| m.program.into());
    let found = Command::new(&program)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        found,
        "{program} is missing: {what} ({}); run `./dev setup`, or `{}`",
        m.name,
        hil_engine::transport::qemu::install_command(m)
    );
}
