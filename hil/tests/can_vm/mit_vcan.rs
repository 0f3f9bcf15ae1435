//! The MIT client from PyPI, unchanged, drives the twelve actuators of
//! `hil plant --profile mit` over virtual CAN in the test VM (`./dev vm`,
//! tests/vm/README.md): it enables (and so zeroes), commands, reads back
//! and disables each joint (tests/actuators/mit_vcan.py). What it read back
//! is ticks.csv's state at each cycle's start, within a count of the wire;
//! the commands before enabling and after disabling are ignored and
//! reported. Always in the VM, on any host: the route is the same.

use std::path::Path;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
const CYCLE_HZ: u32 = 200;
const CYCLES: usize = 40;
const JOINTS: usize = 12;

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn the_pypi_mit_client_drives_every_joint_over_virtual_can() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mit-vcan");
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(format!("{ROOT}/dev"))
        .current_dir(ROOT)
        .args(["vm", "--", "python", "tests/actuators/mit_vcan.py"])
        .arg(&out)
        .args([CYCLE_HZ.to_string(), CYCLES.to_string()])
        .env("HIL_BIN", env!("CARGO_BIN_EXE_hil"))
        .env("VM_TIMEOUT", "300")
        .output()
        .expect("./dev vm starts");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "./dev vm: {:?}\n{stderr}", run.status);
    assert!(stderr.contains("completed 40 ticks"), "{stderr}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["bus"]["commands_used"], CYCLES as u64 * 6);
    assert_eq!(
        summary["bus"]["frames_rejected"],
        1 + JOINTS as u64,
        "one command before enabling, twelve after disabling"
    );

    let back: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("readback.json")).unwrap()).unwrap();
    let cycles = back["cycles"].as_array().unwrap();
    assert_eq!(cycles.len(), CYCLES);
    let (header, rows) = csv(&out.join("ticks.csv"));
    assert_eq!(rows.len(), CYCLES);
    let col = |n: String| {
        header
            .iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    // One count of each field on the wire (docs/ACTUATORS.md's ranges).
    let count = [
        2.0 * 12.5 / 65535.0,
        2.0 * 50.0 / 4095.0,
        2.0 * 400.0 / 4095.0,
    ];
    let mut compared = 0;
    for (k, cycle) in cycles.iter().enumerate() {
        if k == CYCLES - 2 {
            // The disable's replies: the client's own command, then exit.
            continue;
        }
        for j in 0..JOINTS {
            let (leg, n) = (j / 2 + 1, j % 2 + 1);
            let state: Vec<f64> = cycle[j]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let theta = col(format!("leg{leg}_theta{n}"));
            let want = [
                rows[k][theta] - rows[0][theta],
                rows[k][col(format!("leg{leg}_theta{n}_dot"))],
                rows[k][col(format!("leg{leg}_tau{n}"))],
            ];
            for f in 0..3 {
                assert!(
                    (state[f] - want[f]).abs() <= count[f] + 1e-6,
                    "cycle {k}, joint {}: field {f} read back {} where ticks.csv has {}",
                    j + 1,
                    state[f],
                    want[f]
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, (CYCLES - 1) * JOINTS * 3);
    // actuators.csv: the master's side, what each joint was told.
    let (ah, arows) = csv(&out.join("actuators.csv"));
    assert_eq!((ah.len(), arows.len()), (1 + JOINTS * 9, CYCLES));
    let acol = |n: String| {
        ah.iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    for j in 1..=JOINTS {
        let (kp, kd, on) = (
            acol(format!("joint{j}_kp")),
            acol(format!("joint{j}_kd")),
            acol(format!("joint{j}_enabled")),
        );
        for (k, row) in arows.iter().enumerate().take(CYCLES - 2) {
            assert!(
                (row[kp] - 2500.0).abs() <= 5000.0 / 4095.0,
                "cycle {k}, joint {j}: kp {}",
                row[kp]
            );
            assert!(
                (row[kd] - 60.0).abs() <= 100.0 / 4095.0,
                "cycle {k}, joint {j}: kd {}",
                row[kd]
            );
            assert_eq!(row[on], 1.0, "cycle {k}, joint {j} enabled");
        }
        assert_eq!(arows[CYCLES - 1][on], 0.0, "joint {j} disabled at the end");
    }
    // Held by the actuators until disabled, then no torque.
    let last = &cycles[CYCLES - 1];
    assert!((0..JOINTS).all(|j| last[j][2].as_f64().unwrap().abs() <= count[2]));
    let held = (0..JOINTS).any(|j| cycles[CYCLES - 3][j][2].as_f64().unwrap().abs() > 10.0);
    assert!(held, "the joints carried the body while enabled");
}

/// contrib/actuators/walk.py, twice in lockstep in the VM: the hexapod walks
/// 3 s on the plan through the actuators' PD, as far as the firmware's walk
/// within 5 % and as high within 1 cm, with no fault, the same ticks.csv
/// both times.
#[test]
fn walk_py_walks_the_hexapod_on_mit_actuators_deterministically() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let (a, b) = (dir.join("walk-py-a"), dir.join("walk-py-b"));
    let walk = |out: &Path| {
        format!(
            "python contrib/actuators/walk.py --profile mit --duration 3 --out {}",
            out.display()
        )
    };
    let run = Command::new(format!("{ROOT}/dev"))
        .current_dir(ROOT)
        .args(["vm", "--", "sh", "-c"])
        .arg(format!("{} && {}", walk(&a), walk(&b)))
        .env("HIL_BIN", env!("CARGO_BIN_EXE_hil"))
        .env("VM_TIMEOUT", "600")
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
        assert_eq!(s["ticks"], 600, "3 s at the 200 Hz cycle of one bus");
        assert_eq!(s["fault_count"], 0, "{s}");
        assert_eq!(s["problems"].as_array().map(Vec::len), Some(0), "{s}");
    }
    let sha = |d: &Path| {
        use sha2::Digest;
        format!(
            "{:x}",
            sha2::Sha256::digest(std::fs::read(d.join("ticks.csv")).unwrap())
        )
    };
    assert_eq!(sha(&a), sha(&b), "two lockstep runs, one ticks.csv");
    assert_eq!(sa["log_sha256"], sha(&a));
    let (distance, height) = super::firmware_walk(3.0, "mit-walk-firmware");
    let got = |k: &str| sa[k].as_f64().unwrap_or_else(|| panic!("{k} in {sa}"));
    eprintln!(
        "walk.py: {:.4} m at {:.4} m; firmware: {distance:.4} m at {height:.4} m",
        got("distance_m"),
        got("mean_body_height_m")
    );
    assert!((got("distance_m") - distance).abs() <= 0.05 * distance);
    assert!((got("mean_body_height_m") - height).abs() <= 0.01);
}
