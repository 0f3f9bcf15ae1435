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
