//! docs/ARCHITECTURE.md held true: each crate knows exactly the crates of
//! ours its row of the crate table says; no import cycle between the modules
//! of any crate; in the crates with a layer table, every module uses only
//! modules of lower layers; each list of names is written in its one place.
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
    "fmu",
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

/// The layer table of `### Inside KRATE` in docs/ARCHITECTURE.md: each row's
/// layer number and its modules (the backticked words of its second cell).
fn documented_layers(doc: &str, krate: &str) -> Vec<(usize, Vec<String>)> {
    let heading = format!("### Inside {krate}\n");
    let Some(at) = doc.find(&heading) else {
        return Vec::new();
    };
    let body = &doc[at + heading.len()..];
    let body = &body[..body.find("\n#").unwrap_or(body.len())];
    body.lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let layer = cells.get(1)?.parse::<usize>().ok()?;
            let mods = cells
                .get(2)?
                .split('`')
                .skip(1)
                .step_by(2)
                .map(str::to_string)
                .collect();
            Some((layer, mods))
        })
        .collect()
}

/// What breaks the table `layers` in the crate at `src`: a top-level module
/// the table lacks or names twice, a name with no module, and every use of a
/// module of the same or a higher layer (with the file that makes it).
fn layer_violations(src: &Path, layers: &[(usize, Vec<String>)]) -> Vec<String> {
    let mut out = Vec::new();
    let mut layer_of: BTreeMap<&str, usize> = BTreeMap::new();
    for (n, mods) in layers {
        for m in mods {
            if layer_of.insert(m, *n).is_some() {
                out.push(format!("`{m}` is in the table twice"));
            }
        }
    }
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeSet<Module> = files.iter().map(|f| module_of(src, f)).collect();
    let top: BTreeSet<&str> = modules
        .iter()
        .filter_map(|m| m.first().map(String::as_str))
        .collect();
    for m in &top {
        if !layer_of.contains_key(m) {
            out.push(format!("module `{m}` is in no layer of the table"));
        }
    }
    for m in layer_of.keys() {
        if !top.contains(m) {
            out.push(format!("the table names `{m}`, which is no module"));
        }
    }
    for f in &files {
        let from = module_of(src, f);
        let Some(a) = from.first() else { continue };
        let text = std::fs::read_to_string(f).expect("readable source");
        for (_, p) in paths(&code(&text)) {
            let Some(to) = resolve(&from, &p, &modules) else {
                continue;
            };
            let Some(b) = to.first() else { continue };
            if a == b {
                continue;
            }
            if let (Some(la), Some(lb)) = (layer_of.get(a.as_str()), layer_of.get(b.as_str())) {
                if lb >= la {
                    let file = f.strip_prefix(src).unwrap_or(f).display();
                    out.push(format!(
                        "`{a}` (layer {la}) uses `{b}` (layer {lb}) in {file}: `crate::{}`",
                        to.join("::")
                    ));
                }
            }
        }
    }
    out.sort();
    out.dedup();
    out
}

/// The crates with a layer table, and their sources.
const LAYERED: &[(&str, &str)] = &[("hil-engine", "hil-engine"), ("hil-report", "hil-report")];

#[test]
fn every_module_uses_only_modules_of_lower_layers_as_the_architecture_says() {
    let doc = std::fs::read_to_string(Path::new(ROOT).join("docs/ARCHITECTURE.md"))
        .expect("docs/ARCHITECTURE.md");
    let mut found = Vec::new();
    for (name, dir) in LAYERED {
        let layers = documented_layers(&doc, name);
        assert!(
            layers.len() >= 3,
            "docs/ARCHITECTURE.md has no layer table under `### Inside {name}`"
        );
        for v in layer_violations(&Path::new(ROOT).join(dir).join("src"), &layers) {
            found.push(format!("{name}: {v}"));
        }
    }
    assert!(
        found.is_empty(),
        "the code and docs/ARCHITECTURE.md's layers disagree:\n{}",
        found.join("\n")
    );
}

#[test]
fn a_planted_upward_import_breaks_the_layers() {
    let dir = std::env::temp_dir().join(format!("modlayers-{}", std::process::id()));
    let src = dir.join("src");
    std::fs::create_dir_all(src.join("high")).unwrap();
    std::fs::write(src.join("lib.rs"), "mod low;\nmod mid;\nmod high;\n").unwrap();
    std::fs::write(src.join("low.rs"), "pub struct L;\n").unwrap();
    std::fs::write(src.join("mid.rs"), "use crate::low::L;\n").unwrap();
    std::fs::write(src.join("high/mod.rs"), "mod part;\n").unwrap();
    std::fs::write(src.join("high/part.rs"), "use crate::{low::L, mid};\n").unwrap();
    let doc = "### Inside toy\n\n| layer | modules | holds |\n|---|---|---|\n\
               | 1 | `low` | |\n| 2 | `mid` | |\n| 3 | `high` | |\n\n## Next\n";
    let layers = documented_layers(doc, "toy");
    assert_eq!(layers.len(), 3);
    assert_eq!(layer_violations(&src, &layers), Vec::<String>::new());
    // The plant: the lowest module reaches up to the highest.
    std::fs::write(src.join("low.rs"), "pub struct L(crate::high::H);\n").unwrap();
    assert_eq!(
        layer_violations(&src, &layers),
        ["`low` (layer 1) uses `high` (layer 3) in low.rs: `crate::high`"]
    );
    // Two modules of one layer may not use each other either.
    std::fs::write(src.join("low.rs"), "pub struct L;\n").unwrap();
    let flat = documented_layers(
        "### Inside toy\n| 1 | `low`, `mid` | |\n| 2 | `high` | |\n",
        "toy",
    );
    assert_eq!(
        layer_violations(&src, &flat),
        ["`mid` (layer 1) uses `low` (layer 1) in mid.rs: `crate::low`"]
    );
    // A module the table forgets, and a name that is no module.
    let missing = documented_layers("### Inside toy\n| 1 | `low`, `gone` | |\n", "toy");
    let v = layer_violations(&src, &missing);
    assert!(
        v.contains(&"module `mid` is in no layer of the table".to_string()),
        "{v:?}"
    );
    assert!(
        v.contains(&"the table names `gone`, which is no module".to_string()),
        "{v:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The "knows" column of the crate table: package name -> the crates of ours it names.
fn documented_knows(doc: &str) -> BTreeMap<String, BTreeSet<String>> {
    let at = doc
        .find("| crate | what it is | knows |")
        .expect("the crate table");
    doc[at..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let name = cells.get(1)?.split('`').nth(1)?.to_string();
            let knows = cells.get(3)?;
            if *knows == "everything" {
                return None;
            }
            let ours: BTreeSet<String> = knows
                .split('`')
                .skip(1)
                .step_by(2)
                // A crate's name, not a file or a type named beside it.
                .filter(|w| w.chars().all(|c| c.is_ascii_lowercase() || c == '-'))
                .map(str::to_string)
                .collect();
            Some((name, ours))
        })
        .collect()
}

#[test]
fn each_crate_knows_exactly_what_the_crate_table_says() {
    let doc = std::fs::read_to_string(Path::new(ROOT).join("docs/ARCHITECTURE.md"))
        .expect("docs/ARCHITECTURE.md");
    let table = documented_knows(&doc);
    assert!(table.len() >= 7, "the crate table: {table:?}");
    let ws: toml::Table = std::fs::read_to_string(Path::new(ROOT).join("Cargo.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let mut dirs: Vec<String> = ws["workspace"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap().to_string())
        .collect();
    dirs.push("controller/firmware/core".into());
    let mut found = Vec::new();
    let mut checked = 0;
    for d in dirs {
        let manifest: toml::Table =
            std::fs::read_to_string(Path::new(ROOT).join(&d).join("Cargo.toml"))
                .unwrap()
                .parse()
                .unwrap();
        let name = manifest["package"]["name"].as_str().unwrap().to_string();
        let Some(want) = table.get(&name) else {
            continue;
        };
        checked += 1;
        let mut have = BTreeSet::new();
        let mut deps = vec![manifest.get("dependencies")];
        if let Some(t) = manifest.get("target").and_then(|t| t.as_table()) {
            deps.extend(t.values().map(|v| v.get("dependencies")));
        }
        for table in deps.into_iter().flatten().filter_map(|t| t.as_table()) {
            for (dep, spec) in table {
                if spec.get("path").is_some() {
                    have.insert(dep.clone());
                }
            }
        }
        if &have != want {
            found.push(format!(
                "{name}: Cargo.toml's path dependencies {have:?}, the table says {want:?}"
            ));
        }
    }
    assert!(checked >= 7, "only {checked} crates of the table found");
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The non-test code of a file: everything before its `#[cfg(test)]` (this
/// code base keeps its unit tests at the end of a file), comments removed.
fn non_test_code(text: &str) -> String {
    code(&text[..text.find("#[cfg(test)]").unwrap_or(text.len())])
}

/// The string literals of a list written as `["a", "b", ...]` or as
/// `name: "a"` fields in `text` after `from`.
fn quoted_after(text: &str, from: &str, until: &str) -> Vec<String> {
    let at = text.find(from).unwrap_or_else(|| panic!("no {from:?}"));
    let rest = &text[at + from.len()..];
    let rest = &rest[..rest.find(until).unwrap_or(rest.len())];
    rest.split('"')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The names of `names` that `text` writes as string literals.
fn written<'a>(text: &str, names: &'a [String]) -> Vec<&'a String> {
    names
        .iter()
        .filter(|n| text.contains(&format!("\"{n}\"")))
        .collect()
}

#[test]
fn each_list_of_names_is_written_in_its_one_place() {
    // The facts docs/ARCHITECTURE.md's "Facts listed once" says are held
    // once, each list read from its one place. A file elsewhere that writes
    // three of a list's names (or all, for a shorter list) as string
    // literals, outside its tests, holds a copy of the list.
    let read = |p: &str| std::fs::read_to_string(Path::new(ROOT).join(p)).expect(p);
    let firmware = "hil-engine/src/transport/firmware.rs";
    let machines: Vec<String> = quoted_after(&read(firmware), "pub const MACHINES", "];")
        .into_iter()
        .filter(|s| read(firmware).contains(&format!("name: \"{s}\"")))
        .collect();
    assert_eq!(machines.len(), 4, "the QEMU machines: {machines:?}");
    // A planted copy is seen; a comment or a test module is not code.
    let planted = "const M: [&str; 3] = [\"mps2-an386\", \"mps2-an385\", \"virt\"];";
    assert_eq!(written(&non_test_code(planted), &machines).len(), 3);
    let hidden = format!("// {planted}\n#[cfg(test)]\nmod tests {{ {planted} }}");
    assert!(written(&non_test_code(&hidden), &machines).is_empty());
    let config = "controller/src/config.rs";
    let mut facts = vec![(firmware, "the QEMU machines", machines)];
    for (what, ty) in [
        ("the gaits", "Gait"),
        ("the trajectories", "Trajectory"),
        ("the time origins", "TimeOrigin"),
    ] {
        let text = read(config);
        let at = text
            .find(&format!("impl {ty} {{"))
            .unwrap_or_else(|| panic!("impl {ty}"));
        let names = quoted_after(&text[at..], "pub const NAMES", "];");
        assert!(names.len() >= 2, "{what}: {names:?}");
        facts.push((config, what, names));
    }
    let mut found = Vec::new();
    for krate in CRATES {
        let mut files = Vec::new();
        rust_files(&Path::new(ROOT).join(krate).join("src"), &mut files);
        for f in files {
            let rel = f
                .strip_prefix(Path::new(ROOT).join("."))
                .unwrap_or(&f)
                .to_string_lossy()
                .into_owned();
            let text = non_test_code(&std::fs::read_to_string(&f).unwrap());
            for (place, what, names) in &facts {
                if rel.ends_with(place) {
                    continue;
                }
                let written = written(&text, names);
                if written.len() >= names.len().min(3) {
                    found.push(format!(
                        "{rel} writes {what} {written:?} again (their place: {place})"
                    ));
                }
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}
