//! contrib/actuators/walk.py --profile cia402, twice in lockstep in the
//! test VM (`./dev vm`, one vcan): the canopen package (pinned in
//! tests/requirements.txt), with the EDS of `hil eds`, sets every joint's
//! CiA 402 drive up by NMT and SDO, remaps RPDO1 (canopen's PDO save),
//! switches the drives on by SDO and walks the hexapod 3 s in CSP from
//! `hil plan`'s references, one RPDO per drive and a SYNC a cycle: no
//! fault, as far as the firmware's walk within 5 % and as high within
//! 1 cm, one ticks.csv both times, and no SDO abort in bus.log.

use std::path::Path;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

#[test]
fn walk_py_walks_the_hexapod_on_cia402_drives_through_the_canopen_package() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let (a, b) = (dir.join("cia402-walk-py-a"), dir.join("cia402-walk-py-b"));
    let walk = |out: &Path| {
        format!(
            "python contrib/actuators/walk.py --profile cia402 --duration 3 --out {}",
            out.display()
        )
    };
    let run = Command::new(format!("{ROOT}/dev"))
        .current_dir(ROOT)
        .args(["vm", "--", "sh", "-c"])
        .arg(format!("{} && {}", walk(&a), walk(&b)))
        .env("HIL_BIN", env!("CARGO_BIN_EXE_hil"))
        .env("VM_TIMEOUT", "900")
        .output()
        .expect("./dev vm starts");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "./dev vm: {:?}\n{stderr}", run.status);
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap()
    };
    let (sa, sb) = (summary(&a), summary(&b));
    for s in [&sa, &sb] {
        assert_eq!(s["status"], "completed", "{s}");
        assert_eq!(s["ticks"], 750, "3 s at the 250 Hz SYNC cycle");
        assert_eq!(s["fault_count"], 0, "{s}");
        assert_eq!(s["problems"].as_array().map(Vec::len), Some(0), "{s}");
        assert_eq!(s["bus"]["frames_rejected"], 0, "{s}");
    }
    let read = |d: &Path| std::fs::read(d.join("ticks.csv")).unwrap();
    assert!(read(&a) == read(&b), "two lockstep runs, two ticks.csv");
    // The master's SDO requests are in bus.log, and no drive aborted one.
    let log = std::fs::read_to_string(a.join("bus.log")).unwrap();
    let frames: Vec<(u16, &str)> = log
        .lines()
        .filter_map(|l| {
            let (id, data) = l.rsplit_once(' ')?.1.split_once('#')?;
            Some((u16::from_str_radix(id, 16).ok()?, data))
        })
        .collect();
    let sdo = |lo: u16| {
        frames
            .iter()
            .filter(move |(id, _)| (lo + 1..=lo + 12).contains(id))
    };
    assert!(
        sdo(0x600).count() >= 12 * 10,
        "{} SDO requests",
        sdo(0x600).count()
    );
    assert_eq!(
        sdo(0x580).count(),
        sdo(0x600).count(),
        "every request answered"
    );
    let aborts: Vec<_> = sdo(0x580).filter(|(_, d)| d.starts_with("80")).collect();
    assert!(aborts.is_empty(), "SDO aborts: {aborts:?}");
    let (distance, height) = super::firmware_walk(3.0, "cia402-walk-firmware");
    let got = |k: &str| sa[k].as_f64().unwrap_or_else(|| panic!("{k} in {sa}"));
    eprintln!(
        "walk.py --profile cia402: {:.4} m at {:.4} m; firmware: {distance:.4} m at {height:.4} m",
        got("distance_m"),
        got("mean_body_height_m")
    );
    assert!((got("distance_m") - distance).abs() <= 0.05 * distance);
    assert!((got("mean_body_height_m") - height).abs() <= 0.01);
}

/// contrib/actuators/node402.py in the test VM: the canopen package's
/// `BaseNode402`, built from the project's EDS, takes every joint through
/// NMT to operational, reads and writes by SDO (expedited and segmented
/// both ways), remaps all four PDOs (canopen's PDO save, read back), sets
/// the mode and drives the state machine to operation enabled by PDO
/// (event-driven RPDO1, statusword from TPDO1), then runs CSP on the plan
/// and CST; every TPDO it read back (24 a cycle) and every SDO read of the
/// actual values equals ticks.csv and actuators.csv at its tick.
#[test]
fn base_node_402_runs_every_joint_through_nmt_sdo_pdo_csp_and_cst() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let (out, json) = (dir.join("cia402-node402"), dir.join("cia402-node402.json"));
    let run = Command::new(format!("{ROOT}/dev"))
        .current_dir(ROOT)
        .args(["vm", "--", "python", "contrib/actuators/node402.py"])
        .args(["--duration", "1", "--cst-ticks", "60", "--out"])
        .arg(&out)
        .arg("--received")
        .arg(&json)
        .env("HIL_BIN", env!("CARGO_BIN_EXE_hil"))
        .env("VM_TIMEOUT", "900")
        .output()
        .expect("./dev vm starts");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "./dev vm: {:?}\n{stderr}", run.status);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["ticks"], 250);
    assert_eq!(s["fault_count"], 0, "{s}");
    assert_eq!(s["bus"]["frames_rejected"], 0, "{s}");
    let got: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(got["syncs"], 250);

    let table = |name: &str| -> (Vec<String>, Vec<Vec<f64>>) {
        let text = std::fs::read_to_string(out.join(name)).unwrap();
        let mut lines = text.lines();
        let head = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| {
                l.split(',')
                    .map(|x| x.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        (head, rows)
    };
    let (th, ticks) = table("ticks.csv");
    let (ah, acts) = table("actuators.csv");
    let col = |h: &[String], name: &str| {
        h.iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let counts = 65536.0 / std::f64::consts::TAU;
    // What the plant's rows say joint `node` (1-based) reads at tick k:
    // statusword, mode, torque (0.1 % of 100 N m), position, velocity.
    let expected = |node: usize, k: usize| -> [i64; 5] {
        let (leg, n) = ((node - 1) / 2 + 1, (node - 1) % 2 + 1);
        let t = |c: &str| ticks[k][col(&th, &format!("leg{leg}_{c}"))];
        let a = |c: &str| acts[k][col(&ah, &format!("joint{node}_{c}"))] as i64;
        [
            a("statusword"),
            a("mode"),
            (t(&format!("tau{n}")) / 0.1).round() as i64,
            (t(&format!("theta{n}")) * counts).round() as i64,
            (t(&format!("theta{n}_dot")) * counts).round() as i64,
        ]
    };
    let le = |b: &[u8]| -> i64 {
        let mut x = [0u8; 8];
        x[..b.len()].copy_from_slice(b);
        let v = i64::from_le_bytes(x);
        let bits = 8 * b.len() as u32;
        (v << (64 - bits)) >> (64 - bits)
    };
    let hex = |v: &serde_json::Value| -> Vec<Vec<u8>> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|h| {
                let h = h.as_str().unwrap();
                (0..h.len())
                    .step_by(2)
                    .map(|i| u8::from_str_radix(&h[i..i + 2], 16).unwrap())
                    .collect()
            })
            .collect()
    };
    let mut modes = std::collections::BTreeSet::new();
    for node in 1..=12usize {
        let t1 = hex(&got["tpdo"][format!("{:03X}", 0x180 + node)]);
        let t2 = hex(&got["tpdo"][format!("{:03X}", 0x280 + node)]);
        assert_eq!(
            (t1.len(), t2.len()),
            (250, 250),
            "node {node}: a TPDO1 and a TPDO2 each SYNC"
        );
        for (k, (a, b)) in t1.iter().zip(&t2).enumerate() {
            // The remapped layouts: 2 + 1 + 2 bytes and 4 + 4.
            assert_eq!((a.len(), b.len()), (5, 8), "node {node} tick {k}");
            let read = [
                le(&a[0..2]) & 0xFFFF,
                le(&a[2..3]),
                le(&a[3..5]),
                le(&b[0..4]),
                le(&b[4..8]),
            ];
            assert_eq!(
                read,
                expected(node, k),
                "node {node}, the TPDOs answering tick {k}'s SYNC"
            );
            modes.insert(read[1]);
        }
        let last = le(&t1[249][0..2]) & 0x6F;
        assert_eq!(last, 0x27, "node {node} ends in operation enabled");
        assert_eq!(le(&t1[249][2..3]), 10, "node {node} ends in CST");
    }
    assert!(
        modes.contains(&8) && modes.contains(&10),
        "CSP and CST: {modes:?}"
    );
    let sdo = got["sdo"].as_array().unwrap();
    assert!(sdo.len() >= 3, "{sdo:?}");
    for r in sdo {
        let (node, k) = (
            r["node"].as_u64().unwrap() as usize,
            r["tick"].as_u64().unwrap() as usize,
        );
        let e = expected(node, k);
        let v = |i: &str| r["values"][i].as_i64().unwrap();
        assert_eq!(
            [v("0x6041"), v("0x6077"), v("0x6064"), v("0x606c")],
            [e[0], e[2], e[3], e[4]],
            "SDO reads of node {node} at tick {k}"
        );
    }
    // bus.log's PDOs decoded by contrib/actuators/pdo_log.py (canopen's PDO
    // maps from the EDS, following the remapping in the log): the same
    // values, TPDO by TPDO.
    let decoded = Command::new(testkit::python(&["canopen"]))
        .arg(format!("{ROOT}/contrib/actuators/pdo_log.py"))
        .arg(out.join("bus.log"))
        .output()
        .expect("pdo_log.py runs");
    assert!(
        decoded.status.success(),
        "{}",
        String::from_utf8_lossy(&decoded.stderr)
    );
    let mut by: std::collections::BTreeMap<(usize, String), Vec<i64>> = Default::default();
    for line in String::from_utf8_lossy(&decoded.stdout).lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        by.entry((f[1].parse().unwrap(), f[4].to_string()))
            .or_default()
            .push(f[5].parse().unwrap());
    }
    for node in 1..=12usize {
        let seq = |name: &str| {
            by.get(&(node, name.to_string()))
                .cloned()
                .unwrap_or_default()
        };
        let names = [
            "Statusword",
            "Modes of operation display",
            "Torque actual value",
            "Position actual value",
            "Velocity actual value",
        ];
        for (i, name) in names.iter().enumerate() {
            let want: Vec<i64> = (0..250).map(|k| expected(node, k)[i]).collect();
            assert_eq!(seq(name), want, "node {node}: {name} decoded from bus.log");
        }
        assert_eq!(
            seq("Target position").len(),
            250,
            "node {node}: RPDO2 each cycle"
        );
    }
    // The set-up's SDO transfers in bus.log: a segmented upload of the
    // device name (1008h) and a segmented download (6065h), each node's.
    let log = std::fs::read_to_string(out.join("bus.log")).unwrap();
    let frames: Vec<(u16, String)> = log
        .lines()
        .filter_map(|l| {
            let (id, data) = l.rsplit_once(' ')?.1.split_once('#')?;
            Some((u16::from_str_radix(id, 16).ok()?, data.to_string()))
        })
        .collect();
    for node in 1..=12u16 {
        let answers = |prefix: &str| {
            frames
                .iter()
                .any(|(id, d)| *id == 0x580 + node && d.starts_with(prefix))
        };
        let asks = |prefix: &str| {
            frames
                .iter()
                .any(|(id, d)| *id == 0x600 + node && d.starts_with(prefix))
        };
        assert!(
            answers("41081000"),
            "node {node}: segmented upload of 1008h"
        );
        assert!(asks("21656000"), "node {node}: segmented download of 6065h");
        assert!(
            !frames
                .iter()
                .any(|(id, d)| *id == 0x580 + node && d.starts_with("80")),
            "node {node}: an SDO abort"
        );
    }
}
