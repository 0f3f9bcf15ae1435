//! The joint laws of `controller.law`: pd and pid walk the default 3 s
//! without fault, bit for bit alike over inproc and pty (the emulated
//! processors: tests/qemu.rs; vcan: tests/can_vm/vcan.rs), and each is the law the
//! legs ran (its ticks differ from the others').

mod common;

use std::collections::BTreeSet;

#[test]
fn pd_and_pid_walk_the_default_walk_alike_over_inproc_and_pty() {
    let mut hashes = BTreeSet::new();
    for law in ["fo", "pd", "pid"] {
        let set = format!("controller.law={law}");
        let a = common::scratch(&format!("law-{law}-inproc"));
        let b = common::scratch(&format!("law-{law}-pty"));
        let sa = common::run(&a, &["--set", &set]);
        let sb = common::run(&b, &["--set", &set, "--transport", "pty"]);
        for s in [&sa, &sb] {
            assert_eq!(s["status"], "completed", "{law}: {}", s["failure"]);
            assert_eq!(s["law"], law);
            assert_eq!(s["ticks"], 6000, "{law}");
            assert_eq!(s["fault_count"], 0, "{law}: {}", s["faults"]);
            let d = s["distance_m"].as_f64().unwrap();
            assert!((2.7..3.3).contains(&d), "{law}: walked {d} m of 3");
            let foot = s["tracking"]["foot_rms_m"].as_f64().unwrap();
            assert!(foot < 0.02, "{law}: foot RMS {foot} m");
        }
        let (ha, hb) = (
            common::sha256(&a.join("ticks.csv")),
            common::sha256(&b.join("ticks.csv")),
        );
        assert_eq!(ha, hb, "{law}: ticks.csv over pty differs from inproc");
        eprintln!("{law}: ticks.csv {ha}");
        hashes.insert(ha);
        // The legs were told the law: it is in the configuration they acked.
        let resolved = std::fs::read_to_string(a.join("resolved.toml")).unwrap();
        assert!(resolved.contains(&format!("law = \"{law}\"")), "{resolved}");
    }
    assert_eq!(hashes.len(), 3, "three laws, three different walks");
}

#[test]
fn an_unknown_law_is_refused_with_the_choices() {
    let dir = common::scratch("law-unknown");
    let out = common::hil(&[
        "run",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "controller.law=lqr",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("controller.law") && err.contains("fo") && err.contains("pid"),
        "{err}"
    );
}
