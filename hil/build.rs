//! The source identity of this build: the git commit of the checkout it is
//! built from and whether tracked files differ from it. `hil` hands it to
//! the engine, which writes it into run.json, summary.json, run.mcap and the
//! JUnit report. Built outside a git checkout, neither is set and the
//! identity is the crate version alone.

use std::path::Path;
use std::process::Command;

fn git(root: &Path, args: &[&str]) -> Option<String> {
    // No optional locks: `status` must not rewrite the index, which would
    // make the next build rerun this script.
    let out = Command::new("git")
        .arg("--no-optional-locks")
        .arg("-C")
        .arg(root)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// Reruns this script when `path` changes (a missing path would rerun it
/// at every build, so only those that exist).
fn watch(path: &Path) {
    if path.exists() {
        println!("cargo:rerun-if-changed={}", path.display());
    }
}

fn main() {
    let manifest = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let root = Path::new(&manifest).join("..");
    println!("cargo:rerun-if-changed=build.rs");
    let Some(commit) = git(&root, &["rev-parse", "HEAD"]) else {
        return;
    };
    // Rerun when HEAD moves, the index changes or any tracked file is edited,
    // so the dirty flag is that of the sources this build compiled.
    if let Some(dir) = git(&root, &["rev-parse", "--absolute-git-dir"]) {
        let dir = Path::new(dir.trim());
        for f in ["HEAD", "index", "refs", "packed-refs"] {
            watch(&dir.join(f));
        }
    }
    if let Some(files) = git(&root, &["ls-files", "-z"]) {
        for f in files.split('\0').filter(|f| !f.is_empty()) {
            watch(&root.join(f));
        }
    }
    let dirty = git(&root, &["status", "--porcelain", "--untracked-files=no"])
        .map(|s| !s.trim().is_empty());
    println!("cargo:rustc-env=HIL_GIT_COMMIT={}", commit.trim());
    if let Some(d) = dirty {
        println!("cargo:rustc-env=HIL_GIT_DIRTY={d}");
    }
}
