//! Where the tests find the outside tools they check against (Python with
//! pinned packages, Chromium, QEMU, rustup targets), and what to do when
//! one is missing: every failure names `./dev setup`, which installs them
//! all, and the one command that installs just that tool.
//!
//! A test that needs a missing tool fails; it never skips itself.

#![warn(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root folder.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The Python interpreter of the project's test environment, with each of
/// `modules` importable: `HIL_PYTHON` if set (`./dev test` sets it), else
/// `.venv/bin/python` of the repository. Panics with the way to get it.
pub fn python(modules: &[&str]) -> PathBuf {
    let venv = root().join(".venv/bin/python");
    let python = match std::env::var_os("HIL_PYTHON") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => venv.clone(),
    };
    assert!(
        python.is_file(),
        "{} is missing: the tests check against Python tools pinned in tests/requirements.txt; run `./dev setup` (it makes .venv/ and installs them; the system Python is not touched)",
        python.display()
    );
    for m in modules {
        let ok = Command::new(&python)
            .args(["-c", &format!("import {m}")])
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(
            ok,
            "{} cannot import {m}: run `./dev setup` (it installs tests/requirements.txt into .venv/)",
            python.display()
        );
    }
    python
}

/// The first of `names` found on `PATH`.
pub fn on_path(names: &[&str]) -> Option<PathBuf> {
    let paths = std::env::var_os("PATH")?;
    std::env::split_paths(&paths)
        .flat_map(|d| names.iter().map(move |n| d.join(n)))
        .find(|p| p.is_file())
}

/// A program on `PATH` (the first of `names`) that the tests need; panics
/// naming the Debian package that has it.
pub fn program(names: &[&str], debian_package: &str, why: &str) -> PathBuf {
    on_path(names).unwrap_or_else(|| {
        panic!(
            "{} is needed {why} and was not found on PATH: run `./dev setup`, or `apt-get install -y --no-install-recommends {debian_package}`",
            names[0]
        )
    })
}

/// Headless Chromium, for the viewer test.
pub fn chromium() -> PathBuf {
    program(
        &["chromium", "chromium-browser"],
        "chromium",
        "for the viewer test (headless Chromium)",
    )
}

/// What to do when a Rust target is missing.
pub fn target_hint(target: &str) -> String {
    format!(
        "the Rust target {target} is missing: run `./dev setup`, or `rustup target add {target}`"
    )
}
