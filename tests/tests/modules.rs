//! No import cycle between the modules of any crate of the workspace.
//!
//! For each crate, every `crate::a::b` and `super::x` path in the code (not
//! in comments) is an edge from the module that writes it to the module it
//! names. An edge between a module and its own ancestor or descendant is
//! how Rust nests (a parent declares its children; a child uses its
//! parent's types) and is not counted. Every other edge is lifted to the two
//! sibling modules under their common parent, and the siblings of each
//! parent must form a DAG. A failure prints the cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// The crates checked: their `src/` folders.
const CRATES: &[&str] = &[
    "protocol",
    "controller",
    "controller/firmware/core",
    "plant",
    "hil-engine",
    "hil-report",
    "hil",
    "tests/testkit",
];

type Module = Vec<String>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module a file is (`src/a/b.rs` and `src/a/b/mod.rs` are `a::b`;
/// `lib.rs`, `main.rs` and `src/bin/*.rs` are the root).
fn module_of(src: &Path, file: &Path) -> Module {
    let rel = file.strip_prefix(src).expect("under src");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    if parts.first().is_some_and(|p| p == "bin") {
        return Vec::new();
    }
    let last = parts.pop().expect("a file name");
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

/// The code of a file without `//` comments (doc comments included).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            // A `//` inside a string literal is rare in this code base and
            // only loses an edge, never invents one.
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path that starts with `crate::` or `super::`, as written: the
/// segments after it (braces of a `use` list expanded one level).
fn paths(code: &str) -> Vec<(bool, Vec<String>)> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    for (start, is_super) in code
        .match_indices("crate::")
        .map(|(i, _)| (i, false))
        .chain(code.match_indices("super::").map(|(i, _)| (i, true)))
    {
        // Not `$crate::` and not part of a longer identifier.
        if start > 0 {
            let b = bytes[start - 1];
            if b == b'$' || b.is_ascii_alphanumeric() || b == b'_' {
                continue;
            }
        }
        let mut rest = &code[start..];
        let mut supers = 0usize;
        while let Some(r) = rest.strip_prefix("super::") {
            supers += 1;
            rest = r;
        }
        if !is_super {
            rest = rest.strip_prefix("crate::").unwrap_or(rest);
        } else if supers == 0 {
            continue;
        }
        let head: Vec<String> = rest
            .split("::")
            .map(|s| {
                s.chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect::<String>()
            })
            .take_while(|s| !s.is_empty())
            .collect();
        let mut segs = head;
        // `use crate::a::{b, c::d}`: one path per item of the braces.
        let after: String = segs.iter().map(|s| format!("{s}::")).collect();
        let brace = rest
            .strip_prefix(after.as_str())
            .and_then(|r| r.strip_prefix('{'));
        let prefix = vec!["super".to_string(); supers];
        match brace {
            Some(inner) => {
                let inner = &inner[..inner.find('}').unwrap_or(inner.len())];
                for item in inner.split(',') {
                    let mut p = prefix.clone();
                    p.extend(segs.iter().cloned());
                    p.extend(
                        item.trim()
                            .split("::")
                            .map(|s| {
                                s.chars()
                                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                                    .collect::<String>()
                            })
                            .take_while(|s| !s.is_empty()),
                    );
                    out.push((is_super, p));
                }
            }
            None => {
                let mut p = prefix;
                p.append(&mut segs);
                out.push((is_super, p));
            }
        }
    }
    out
}

/// The deepest existing module a path names, from module `from`.
fn resolve(from: &Module, path: &[String], modules: &BTreeSet<Module>) -> Option<Module> {
    let mut base: Module = Vec::new();
    let mut segs = path;
    if path.first().is_some_and(|s| s == "super") {
        base = from.clone();
        while segs.first().is_some_and(|s| s == "super") {
            base.pop()?;
            segs = &segs[1..];
        }
    }
    let mut best = None;
    let mut m = base.clone();
    if modules.contains(&m) {
        best = Some(m.clone());
    }
    for s in segs {
        m.push(s.clone());
        if modules.contains(&m) {
            best = Some(m.clone());
        } else {
            break;
        }
    }
    best
}

fn is_prefix(a: &Module, b: &Module) -> bool {
    a.len() <= b.len() && a[..] == b[..a.len()]
}

/// The sibling edges of one crate: parent -> (from child -> to children).
fn sibling_edges(src: &Path) -> BTreeMap<Module, BTreeMap<String, BTreeSet<String>>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeSet<Module> = files.iter().map(|f| module_of(src, f)).collect();
    let mut edges: BTreeMap<Module, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for f in &files {
        let from = module_of(src, f);
        let text = std::fs::read_to_string(f).expect("readable source");
        for (_, p) in paths(&code(&text)) {
            let Some(to) = resolve(&from, &p, &modules) else {
                continue;
            };
            if is_prefix(&from, &to) || is_prefix(&to, &from) {
                continue;
            }
            let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
            edges
                .entry(from[..common].to_vec())
                .or_default()
                .entry(from[common].clone())
                .or_default()
                .insert(to[common].clone());
        }
    }
    edges
}

/// A cycle in `g`, if there is one.
fn cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in g.get(n).into_iter().flatten() {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let at = stack.iter().position(|s| s == m).unwrap_or(0);
                    let mut c = stack[at..].to_vec();
                    c.push(m.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, g, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Every set of modules that import each other in a circle (the strongly
/// connected components with more than one module), each listed once.
fn circles(g: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let nodes: BTreeSet<&String> = g.keys().chain(g.values().flatten()).collect();
    let reach = |from: &String| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.clone()];
        while let Some(n) = todo.pop() {
            for m in g.get(&n).into_iter().flatten() {
                if seen.insert(m.clone()) {
                    todo.push(m.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> =
        nodes.iter().map(|n| (*n, reach(n))).collect();
    let mut out: Vec<Vec<String>> = Vec::new();
    for n in &nodes {
        let mut c: Vec<String> = nodes
            .iter()
            .filter(|m| reached[*n].contains(**m) && reached[**m].contains(*n))
            .map(|m| (*m).clone())
            .collect();
        c.sort();
        if c.len() > 1 && !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let mut found = Vec::new();
    let mut edges_seen = 0;
    for krate in CRATES {
        let src = Path::new(ROOT).join(krate).join("src");
        assert!(src.is_dir(), "{} is not a folder", src.display());
        for (parent, g) in sibling_edges(&src) {
            edges_seen += g.values().map(BTreeSet::len).sum::<usize>();
            let at = if parent.is_empty() {
                "crate".to_string()
            } else {
                parent.join("::")
            };
            if let Some(c) = cycle(&g) {
                found.push(format!("{krate}: in {at}: {}", c.join(" -> ")));
                for set in circles(&g) {
                    found.push(format!(
                        "  {krate}: in {at}, these import each other: {}",
                        set.join(", ")
                    ));
                }
            }
        }
    }
    assert!(
        edges_seen > 50,
        "only {edges_seen} edges found: the scanner is broken"
    );
    assert!(found.is_empty(), "import cycles:\n{}", found.join("\n"));
}

#[test]
fn the_scanner_finds_a_planted_cycle() {
    let dir = std::env::temp_dir().join(format!("modcycle-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    std::fs::write(src.join("lib.rs"), "mod a;\nmod b;\n").unwrap();
    std::fs::write(
        src.join("a.rs"),
        "use crate::b::x::Thing; // crate::c is a comment\n",
    )
    .unwrap();
    std::fs::write(src.join("b/mod.rs"), "pub mod x;\n").unwrap();
    std::fs::write(
        src.join("b/x.rs"),
        "use crate::{a::Other, b};\nuse super::super::a;\n",
    )
    .unwrap();
    let e = sibling_edges(&src);
    let root = &e[&Vec::<String>::new()];
    assert_eq!(
        cycle(root),
        Some(vec!["a".to_string(), "b".to_string(), "a".to_string()])
    );
    assert_eq!(circles(root), vec![vec!["a".to_string(), "b".to_string()]]);
    let _ = std::fs::remove_dir_all(&dir);
}
