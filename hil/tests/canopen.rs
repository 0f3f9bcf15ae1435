//! The bus beside CANopen devices: every frame of a walk's `bus.log` either
//! means what CiA 301 says its identifier means (SYNC with at most a 1-byte
//! counter, a heartbeat with a valid NMT state) or lies outside CiA 301's
//! predefined connection set; and a CANopen master (the Python `canopen`
//! package, an independent implementation) listening to the traffic sees no
//! NMT command, EMCY, SDO or LSS frame. Both read `bus.log`, not the code.

mod common;

use std::path::Path;
use std::process::Command;

/// CiA 301's predefined connection set and LSS, written out here (not
/// taken from the protocol crate): what a CANopen node takes an id for.
const PREDEFINED: [(u16, u16, &str); 16] = [
    (0x000, 0x000, "NMT"),
    (0x080, 0x080, "SYNC"),
    (0x081, 0x0FF, "EMCY"),
    (0x100, 0x100, "TIME"),
    (0x181, 0x1FF, "TPDO1"),
    (0x201, 0x27F, "RPDO1"),
    (0x281, 0x2FF, "TPDO2"),
    (0x301, 0x37F, "RPDO2"),
    (0x381, 0x3FF, "TPDO3"),
    (0x401, 0x47F, "RPDO3"),
    (0x481, 0x4FF, "TPDO4"),
    (0x501, 0x57F, "RPDO4"),
    (0x581, 0x5FF, "SDO tx"),
    (0x601, 0x67F, "SDO rx"),
    (0x701, 0x77F, "heartbeat"),
    (0x7E4, 0x7E5, "LSS"),
];

/// Counts of what the scan saw.
#[derive(Debug, Default)]
struct Scan {
    frames: usize,
    syncs: usize,
    heartbeats: usize,
    boot_ups: usize,
    other: usize,
}

/// Checks every line of `bus.log`; panics naming the first offending frame.
fn scan(log: &Path) -> Scan {
    let text = std::fs::read_to_string(log).expect("bus.log exists");
    let mut s = Scan::default();
    for (i, line) in text.lines().enumerate() {
        let at = || format!("{}:{}: {line}", log.display(), i + 1);
        let mut parts = line.split_whitespace();
        let (Some(t), Some(iface), Some(frame), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            panic!("not a candump -l line: {}", at())
        };
        assert!(t.starts_with('(') && t.ends_with(')'), "{}", at());
        assert!(!iface.is_empty(), "{}", at());
        let (id, data) = frame.split_once('#').unwrap_or_else(|| panic!("{}", at()));
        let id = u16::from_str_radix(id, 16).unwrap_or_else(|_| panic!("{}", at()));
        assert!(data.len() % 2 == 0 && data.len() <= 16, "{}", at());
        let bytes: Vec<u8> = (0..data.len() / 2)
            .map(|k| u8::from_str_radix(&data[2 * k..2 * k + 2], 16).unwrap())
            .collect();
        s.frames += 1;
        let meaning = PREDEFINED
            .iter()
            .find(|(lo, hi, _)| (*lo..=*hi).contains(&id))
            .map(|m| m.2);
        match meaning {
            Some("SYNC") => {
                assert!(
                    bytes.len() <= 1,
                    "a SYNC with {} bytes: {}",
                    bytes.len(),
                    at()
                );
                assert!(
                    bytes.first().is_none_or(|c| (1..=240).contains(c)),
                    "a SYNC counter outside 1..=240: {}",
                    at()
                );
                s.syncs += 1;
            }
            Some("heartbeat") => {
                assert!(
                    matches!(bytes.as_slice(), [0x00 | 0x04 | 0x05 | 0x7F]),
                    "not a CiA 301 heartbeat (one byte, a valid NMT state): {}",
                    at()
                );
                s.heartbeats += 1;
                s.boot_ups += usize::from(bytes[0] == 0);
            }
            Some(m) => panic!("a frame a CANopen node takes for {m}: {}", at()),
            None => s.other += 1,
        }
    }
    s
}

/// Runs the `canopen` package's master over `log`; returns its report.
fn canopen_master(log: &Path) -> String {
    let out = Command::new(testkit::python(&["canopen"]))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/scripts/canopen_listen.py"
        ))
        .arg(log)
        .output()
        .expect("the test environment's python runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "canopen master: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

#[test]
fn the_default_walk_is_safe_beside_canopen_devices() {
    let dir = common::scratch("canopen-walk");
    common::run(&dir, &[]);
    let log = dir.join("bus.log");
    let s = scan(&log);
    // 3 s at 2 kHz: a Sync per tick on each of the six buses (one per
    // leg, as `hil budget` lays them out); 6 legs' heartbeats at 10 Hz.
    assert_eq!(s.syncs, 6 * 6000, "{s:?}");
    assert!(s.heartbeats >= 6 * 29, "{s:?}");
    assert!(s.other > 2 * 6 * 6000, "{s:?}");
    let report = canopen_master(&log);
    assert!(report.contains("0x000 frames 0"), "{report}");
    for leg in 1..=6 {
        assert!(
            report.contains(&format!("node {leg} heartbeat, NMT state OPERATIONAL")),
            "{report}"
        );
    }
    assert!(!report.contains("node 7 "), "{report}");
}

#[test]
fn a_reset_leg_boots_up_as_cia301_says_and_is_configured_again() {
    // The boot-up message, the plant's Clock and a second configuration
    // are on the bus too; a CANopen master reads the boot-up as one.
    let dir = common::scratch("canopen-reset");
    let s = common::run(
        &dir,
        &[
            "--expect-faults",
            "--duration",
            "1.5",
            "--set",
            "faults.reset_leg=3",
            "--set",
            "faults.reset_at_s=1.0",
        ],
    );
    assert_eq!(s["faults_injected"]["reset"], 1, "{s}");
    assert_eq!(
        s["status"], "faulted",
        "a missing command is a fault, expected here"
    );
    // Leg 3 ran again after its reconfiguration: a few commands missing only.
    let missing = s["missing_commands"].as_u64().unwrap();
    assert!((1..50).contains(&missing), "missing commands {missing}");
    let log = dir.join("bus.log");
    let scanned = scan(&log);
    assert_eq!(scanned.boot_ups, 1, "{scanned:?}");
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains(" 703#00\n"), "no boot-up of leg 3");
    assert!(text.contains(" 160#"), "no Clock frame");
    let report = canopen_master(&log);
    assert!(report.contains("0x000 frames 0"), "{report}");
    assert!(
        report.contains("node 3 heartbeat, NMT state OPERATIONAL"),
        "{report}"
    );
}
