//! The simulated CiA 402 drive's EDS (`hil eds`, docs/CIA402.md): the
//! committed contrib/actuators/cia402.eds is what `hil eds` writes, and the
//! canopen package (pinned in tests/requirements.txt) reads from it, for a
//! node-ID, every entry of the dictionary it was written from: name, data
//! type, access, default, limits, PDO mapping.

use hil_engine::bus::cia402::od::{Access, Init, Type, COMPOUNDS, OBJECTS};
use std::path::PathBuf;
use std::process::Command;

fn committed() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../contrib/actuators/cia402.eds")
}

#[test]
fn the_committed_eds_is_what_hil_eds_writes() {
    let out = Command::new(env!("CARGO_BIN_EXE_hil"))
        .arg("eds")
        .output()
        .unwrap();
    assert!(out.status.success());
    let committed = std::fs::read_to_string(committed()).unwrap();
    assert!(
        String::from_utf8_lossy(&out.stdout) == committed,
        "contrib/actuators/cia402.eds is stale: hil eds > contrib/actuators/cia402.eds"
    );
}

#[test]
fn the_canopen_package_reads_every_entry_from_the_eds() {
    const NODE: i64 = 5;
    let expected: Vec<serde_json::Value> = OBJECTS
        .iter()
        .map(|e| {
            let default = match e.default {
                Init::Value(v) => serde_json::json!(v),
                Init::NodeId(b) => serde_json::json!(b + NODE),
                Init::Text(t) => serde_json::json!(t),
            };
            let limited = e.ty != Type::Str && (e.min, e.max) != e.ty.limits();
            serde_json::json!({
                "index": e.index, "sub": e.sub, "name": e.name,
                "type": e.ty.code(),
                "access": match e.access { Access::Const => "const", Access::Ro => "ro", Access::Rw => "rw" },
                "default": default, "pdo": e.pdo,
                "min": if limited { serde_json::json!(e.min) } else { serde_json::Value::Null },
                "max": if limited { serde_json::json!(e.max) } else { serde_json::Value::Null },
                "compound": COMPOUNDS.iter().any(|c| c.0 == e.index),
            })
        })
        .collect();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("eds");
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("expected.json");
    std::fs::write(&json, serde_json::to_string(&expected).unwrap()).unwrap();
    let script = r#"
import json, sys
import canopen
od = canopen.import_od(sys.argv[1], node_id=int(sys.argv[3]))
n = 0
for e in json.load(open(sys.argv[2])):
    obj = od[e["index"]]
    var = obj[e["sub"]] if e["compound"] else obj
    where = f'{e["index"]:04X}sub{e["sub"]}'
    got = (var.name, var.data_type, var.access_type, var.default, var.pdo_mappable, var.min, var.max)
    want = (e["name"], e["type"], e["access"], e["default"], e["pdo"], e["min"], e["max"])
    if got != want:
        sys.exit(f"{where}: canopen reads {got}, the dictionary has {want}")
    n += 1
print(n, "entries read alike")
"#;
    let out = Command::new(testkit::python(&["canopen"]))
        .args(["-c", script])
        .arg(committed())
        .arg(&json)
        .arg(NODE.to_string())
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(said.trim(), format!("{} entries read alike", OBJECTS.len()));
}

#[test]
fn docs_actuators_lists_every_entry_of_the_dictionary() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/ACTUATORS.md"),
    )
    .unwrap();
    for e in OBJECTS {
        let row = format!("| {:04X}h/{} | {} |", e.index, e.sub, e.name);
        assert!(doc.contains(&row), "docs/ACTUATORS.md has no row {row}");
    }
}
