//! Determinism: a lockstep run is bit-for-bit the same from run to run and
//! over every transport.

mod common;

#[test]
fn two_inproc_runs_give_the_same_log() {
    let a = common::scratch("det-a");
    let b = common::scratch("det-b");
    let sa = common::run(&a, &["--duration", "1.0"]);
    let sb = common::run(&b, &["--duration", "1.0"]);
    assert_eq!(sa["log_sha256"], sb["log_sha256"]);
    assert_eq!(
        std::fs::read(a.join("bus.log")).unwrap(),
        std::fs::read(b.join("bus.log")).unwrap()
    );
}

#[test]
fn pty_transport_gives_the_inproc_log_bit_for_bit() {
    let a = common::scratch("det-inproc");
    let b = common::scratch("det-pty");
    let sa = common::run(&a, &[]);
    let sb = common::run(&b, &["--transport", "pty"]);
    assert_eq!(sb["transport"], "pty");
    assert_eq!(
        sa["log_sha256"], sb["log_sha256"],
        "ticks.csv differs over pty"
    );
    assert_eq!(
        common::sha256(&a.join("ticks.csv")),
        common::sha256(&b.join("ticks.csv"))
    );
}

#[test]
fn a_changed_parameter_changes_the_log() {
    // The hash comparison above would be empty if the log ignored the run.
    let a = common::scratch("det-base");
    let b = common::scratch("det-changed");
    let sa = common::run(&a, &["--duration", "0.2"]);
    let sb = common::run(
        &b,
        &["--duration", "0.2", "--set", "controller.kp=[1500, 4001]"],
    );
    assert_ne!(sa["log_sha256"], sb["log_sha256"]);
}
