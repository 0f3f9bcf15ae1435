//! protocol::mit against the MIT protocol's real client from PyPI
//! (mini-cheetah-motor-driver-socketcan, unchanged but for its socket I/O):
//! the command bytes it sends are ours for the same set point, it reads
//! back from our replies the state we encoded, and its enable, disable and
//! set-zero frames are the special frames we parse.

use protocol::mit::{self, Command, Ranges, Request, SetPoint, State};
use std::process::Command as Process;

/// AK80-6 V1.1: the client's default drive type, and ours.
const TYPE: &str = "AK80_6_V1p1";
/// The client's AXIS_DIRECTION for it: its positions, speeds and torques
/// are the drive's negated (the drive's frames are in the drive's own sense).
const AXIS: f32 = -1.0;

#[test]
fn the_pypi_client_and_protocol_mit_agree_on_every_frame() {
    let r = Ranges::AK80_6;
    let sets: Vec<SetPoint> = (0..40)
        .map(|i| {
            let x = i as f32 / 39.0;
            SetPoint {
                p: -12.0 + 24.0 * x,
                v: 20.0 - 40.0 * x,
                kp: 490.0 * x,
                kd: 4.9 * (1.0 - x),
                t: -11.0 + 22.0 * x * x,
            }
        })
        .collect();
    let states: Vec<State> = sets
        .iter()
        .map(|s| State {
            p: s.p * 0.9,
            v: -s.v * 0.5,
            t: s.t * 0.7,
        })
        .collect();
    let hex = |b: &[u8]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
    let cases: Vec<serde_json::Value> = sets
        .iter()
        .zip(&states)
        .map(|(s, st)| {
            serde_json::json!({
                "command": [s.p, s.v, s.kp, s.kd, s.t],
                "reply": hex(&mit::reply(1, st, &r)),
            })
        })
        .collect();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("mit");
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("cases.json");
    let doc = serde_json::json!({"motor_type": TYPE, "cases": cases});
    std::fs::write(&spec, doc.to_string()).unwrap();
    let python = testkit::python(&["motor_driver.canmotorlib"]);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/mit_client.py");
    let out = Process::new(&python)
        .arg(script)
        .arg(&spec)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    for (i, (s, st)) in sets.iter().zip(&states).enumerate() {
        let sent = got[i]["sent"][0].as_str().unwrap();
        let drive = SetPoint {
            p: AXIS * s.p,
            v: AXIS * s.v,
            t: AXIS * s.t,
            ..*s
        };
        let ours = Command::from_set_point(&drive, &r);
        // Our f32 arithmetic and the client's f64 may truncate one count apart.
        let theirs = match mit::parse(&hex_bytes(sent)) {
            Ok(Request::Command(c)) => c,
            other => panic!("case {i}: {other:?}"),
        };
        for (a, b, what) in [
            (ours.p, theirs.p, "p"),
            (ours.v, theirs.v, "v"),
            (ours.kp, theirs.kp, "kp"),
            (ours.kd, theirs.kd, "kd"),
            (ours.t, theirs.t, "t"),
        ] {
            assert!(
                a.abs_diff(b) <= 1,
                "case {i}: {what} ours {a}, the client's {b}"
            );
        }
        let state: Vec<f64> = got[i]["state"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let (_, ours) = mit::parse_reply(&mit::reply(1, st, &r), &r).unwrap();
        for (a, b) in [(ours.p, state[0]), (ours.v, state[1]), (ours.t, state[2])] {
            let a = f64::from(AXIS * a);
            assert!(
                (a - b).abs() < 1e-5,
                "case {i}: state ours {a}, the client's {b}"
            );
        }
    }
    let call = |name: &str| {
        got.iter()
            .find(|g| g["call"] == name)
            .map(|g| {
                g["sent"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|s| mit::parse(&hex_bytes(s.as_str().unwrap())).unwrap())
                    .collect::<Vec<_>>()
            })
            .unwrap()
    };
    // enable_motor zeroes first; disable_motor commands zero, then exits.
    assert_eq!(call("enable_motor"), [Request::Zero, Request::Enter]);
    assert_eq!(call("set_zero_position"), [Request::Zero]);
    let off = call("disable_motor");
    assert_eq!(off.len(), 2);
    assert_eq!(off[1], Request::Exit);
    match off[0] {
        Request::Command(c) => {
            let s = c.set_point(&r);
            assert!(
                s.p.abs() < 1e-3 && s.kp == 0.0 && s.kd == 0.0 && s.t.abs() < 3e-3,
                "{s:?}"
            );
        }
        other => panic!("{other:?}"),
    }
}

fn hex_bytes(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}
