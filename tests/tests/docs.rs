//! The documents stand on their own: every relative link of every Markdown
//! file in the repository names a file that is in it, no document points
//! outside the repository, and the README stays a short user's guide.

use std::path::{Path, PathBuf};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// Longest README (lines): the user's guide; figures and history live in docs/.
const README_MAX_LINES: usize = 199;

fn markdown(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("readable folder").flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() {
            // Build output, the Python environment and git's own files are not documents.
            if !matches!(name.as_str(), "target" | ".git" | ".venv" | "node_modules")
                && !name.starts_with("target")
            {
                markdown(&p, out);
            }
        } else if name.ends_with(".md") {
            out.push(p);
        }
    }
}

/// The targets of `[text](target)` links, without their `#anchor`.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let Some(end) = rest.find(')') else { break };
        out.push(rest[..end].to_string());
        rest = &rest[end..];
    }
    out
}

#[test]
fn every_relative_link_names_a_file_of_the_repository() {
    let root = Path::new(ROOT).canonicalize().unwrap();
    let mut files = Vec::new();
    markdown(&root, &mut files);
    assert!(files.len() > 5, "found {} Markdown files", files.len());
    let mut broken = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let rel = f.strip_prefix(&root).unwrap().display().to_string();
        for outside in ["../shared/", "shared/spec/", "../.library"] {
            if text.contains(outside) {
                broken.push(format!(
                    "{rel}: mentions {outside} (outside the repository)"
                ));
            }
        }
        for link in links(&text) {
            if link.contains("://") || link.starts_with('#') || link.starts_with("mailto:") {
                continue;
            }
            let path = link.split('#').next().unwrap();
            let target = f.parent().unwrap().join(path);
            match target.canonicalize() {
                Ok(t) if t.starts_with(&root) => {}
                Ok(t) => broken.push(format!(
                    "{rel}: ({link}) leaves the repository: {}",
                    t.display()
                )),
                Err(_) => broken.push(format!("{rel}: ({link}) names no file")),
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

#[test]
fn the_readme_is_a_short_users_guide() {
    let text = std::fs::read_to_string(Path::new(ROOT).join("README.md")).unwrap();
    let lines = text.lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines; at most {README_MAX_LINES} (move figures and history to docs/)"
    );
    // The two commands are there.
    assert!(text.contains("cargo run --release -p hil -- run"));
    assert!(text.contains("./dev test"));
}

#[test]
fn the_link_scanner_sees_links() {
    assert_eq!(
        links("see [a](docs/A.md#x) and [b](https://e.org) [c](../C.md)"),
        ["docs/A.md#x", "https://e.org", "../C.md"]
    );
}
