//! The Rust floor the workspace states (`rust-version`) is true: no locked
//! dependency needs a newer Rust. (CI also builds everything with exactly
//! that toolchain; this test names the culprit without installing one.)

use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// `1.88` and `1.88.0` alike: [major, minor, patch].
fn version(s: &str) -> [u32; 3] {
    let mut v = [0; 3];
    for (slot, p) in v.iter_mut().zip(s.split('.')) {
        *slot = p.parse().unwrap_or(0);
    }
    v
}

/// (highest rust_version of any package, which) in the lock of `manifest`.
fn highest_floor(manifest: &str) -> ([u32; 3], String) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--locked",
            "--manifest-path",
        ])
        .arg(format!("{ROOT}/{manifest}"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata --locked for {manifest}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    m["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .filter_map(|p| {
            let v = p["rust_version"].as_str()?;
            Some((
                version(v),
                format!(
                    "{} {} (rust-version {v})",
                    p["name"].as_str()?,
                    p["version"].as_str()?
                ),
            ))
        })
        .max()
        .expect("some package states a rust-version")
}

fn stated() -> [u32; 3] {
    let text = std::fs::read_to_string(format!("{ROOT}/Cargo.toml")).unwrap();
    let t: toml::Table = text.parse().unwrap();
    version(
        t["workspace"]["package"]["rust-version"]
            .as_str()
            .expect("workspace.package.rust-version"),
    )
}

#[test]
fn the_stated_rust_version_covers_every_locked_dependency() {
    let floor = stated();
    for manifest in ["Cargo.toml", "controller/firmware/Cargo.toml"] {
        let (need, who) = highest_floor(manifest);
        assert!(
            need <= floor,
            "{manifest}: {who} needs a newer Rust than the workspace's rust-version {floor:?}: raise rust-version (and CI's MSRV check follows it), or pin that dependency lower"
        );
    }
}
