//! The DBC reader (`hil_engine::bus::dbc`) against cantools: the same
//! messages and signals read from one file, and frames cantools encoded
//! from random raw values (both byte orders, signed and unsigned, scales
//! and offsets, 1 to 64 bits, standard and extended identifiers) decoded
//! and encoded again by the reader bit for bit.

use std::path::{Path, PathBuf};
use std::process::Command;

use hil_engine::bus::dbc::{ByteOrder, Database};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/dbc_read")
}

/// tests/dbc_read/check.py's output for `dbc`: cantools' view and its frames.
fn cantools(dbc: &Path, frames: usize, seed: u64) -> String {
    let python = testkit::python(&["cantools"]);
    let out = Command::new(python)
        .arg(dir().join("check.py"))
        .arg(dbc)
        .arg(frames.to_string())
        .arg(seed.to_string())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "check.py failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn opt(x: &str) -> Option<f64> {
    (x != "-").then(|| x.parse().unwrap())
}

#[test]
fn the_reader_sees_the_messages_and_signals_cantools_sees() {
    let path = dir().join("codec.dbc");
    let db = Database::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let text = cantools(&path, 0, 0);
    let mut msg = None;
    let mut seen = (0, 0);
    for line in text.lines() {
        let t: Vec<&str> = line.split(' ').collect();
        match t[0] {
            "M" => {
                let m = db
                    .message(t[1])
                    .unwrap_or_else(|| panic!("no message {}", t[1]));
                assert_eq!(m.id, t[2].parse::<u32>().unwrap(), "{}", m.name);
                assert_eq!(m.extended, t[3] == "1", "{}", m.name);
                assert_eq!(m.len, t[4].parse::<u8>().unwrap(), "{}", m.name);
                assert_eq!(m.cycle_ms, t[5].parse::<u32>().ok(), "{}", m.name);
                assert_eq!(m.signals.len(), db.message(t[1]).unwrap().signals.len());
                msg = Some(m);
                seen.0 += 1;
            }
            "S" => {
                let m = msg.unwrap();
                let s = m
                    .signal(t[1])
                    .unwrap_or_else(|| panic!("no signal {}", t[1]));
                let order = if t[4] == "1" {
                    ByteOrder::Intel
                } else {
                    ByteOrder::Motorola
                };
                assert_eq!(
                    (s.start, s.len, s.order),
                    (t[2].parse().unwrap(), t[3].parse().unwrap(), order),
                    "{}",
                    s.name
                );
                assert_eq!(s.signed, t[5] == "1", "{}", s.name);
                assert_eq!(
                    (s.factor, s.offset),
                    (t[6].parse().unwrap(), t[7].parse().unwrap()),
                    "{}",
                    s.name
                );
                // cantools reads [0|0] as no range, as the reader does.
                let given = s.min != 0.0 || s.max != 0.0;
                assert_eq!(given.then_some(s.min), opt(t[8]), "{}", s.name);
                assert_eq!(given.then_some(s.max), opt(t[9]), "{}", s.name);
                assert_eq!(format!("\"{}\"", s.unit), t[10..].join(" "), "{}", s.name);
                seen.1 += 1;
            }
            _ => {}
        }
    }
    assert_eq!(seen.0, db.messages.len());
    assert_eq!(
        seen.1,
        db.messages.iter().map(|m| m.signals.len()).sum::<usize>()
    );
}

#[test]
fn decode_and_encode_agree_with_cantools_bit_for_bit() {
    let path = dir().join("codec.dbc");
    let db = Database::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let text = cantools(&path, 500, 33);
    let mut frames = 0;
    for line in text.lines().filter(|l| l.starts_with("F ")) {
        let t: Vec<&str> = line.split(' ').collect();
        let m = db.message(t[1]).unwrap();
        let data: Vec<u8> = (0..t[2].len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&t[2][i..i + 2], 16).unwrap())
            .collect();
        assert_eq!(data.len(), usize::from(m.len));
        let raws: Vec<i128> = t[3].split(',').map(|x| x.parse().unwrap()).collect();
        let phys: Vec<f64> = t[4].split(',').map(|x| x.parse().unwrap()).collect();
        // cantools lists a message's signals by start bit: match them by the
        // order it printed them in (check.py's `M` block has the same order).
        let order = signal_order(&text, &m.name);
        let mut again = vec![0u8; data.len()];
        let mut from_phys = vec![0u8; data.len()];
        for (k, name) in order.iter().enumerate() {
            let s = m.signal(name).unwrap();
            assert_eq!(s.raw(&data), raws[k], "{line}: {name}'s raw value");
            let x = s.decode(&data);
            assert!(
                (x - phys[k]).abs() <= 1e-12 * phys[k].abs().max(1.0),
                "{line}: {name} decodes to {x}, cantools {}",
                phys[k]
            );
            s.put_raw(raws[k], &mut again);
            // Within 2^53 a physical value encodes back to its raw value.
            if s.len <= 52 {
                assert!(!s.encode(phys[k], &mut from_phys), "{line}: {name} clipped");
            } else {
                s.put_raw(raws[k], &mut from_phys);
            }
        }
        assert_eq!(again, data, "{line}: the raw values encoded");
        assert_eq!(from_phys, data, "{line}: the physical values encoded");
        frames += 1;
    }
    assert_eq!(frames, 500 * db.messages.len());
}

/// The signals of message `name` in check.py's order.
fn signal_order(text: &str, name: &str) -> Vec<String> {
    let head = format!("M {name} ");
    text.lines()
        .skip_while(|l| !l.starts_with(&head))
        .skip(1)
        .take_while(|l| l.starts_with("S "))
        .map(|l| l.split(' ').nth(1).unwrap().to_string())
        .collect()
}
