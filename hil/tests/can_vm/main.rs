//! The tests on virtual CAN, one binary: where the kernel has no CAN each
//! boots the test VM (`tests/vm`), a QEMU process on one core, and cargo
//! runs the tests of one binary side by side but its binaries one after
//! another, so here two VMs run at a time on this 2-core machine instead
//! of one (docs/PERFORMANCE.md, "CI").

mod cia402_vcan;
mod dbc_vcan;
mod mit_vcan;
mod vcan;

use std::path::Path;

/// The firmware's default walk of `seconds`, in-process, in scratch folder
/// `name`: (distance [m], mean body height [m]).
pub fn firmware_walk(seconds: f64, name: &str) -> (f64, f64) {
    let mut doc = toml::Table::new();
    for s in [
        format!("run.duration_s={seconds}"),
        "run.log=\"none\"".into(),
    ] {
        hil_engine::config::overrides::Override::parse(&s, "test")
            .unwrap()
            .apply(&mut doc)
            .unwrap();
    }
    let cfg = hil_engine::config::build(doc).unwrap();
    let opts = hil_engine::run::RunOptions {
        out: Path::new(env!("CARGO_TARGET_TMPDIR")).join(name),
        force: true,
        spawn_controllers: true,
        ..Default::default()
    };
    let s = hil_engine::run::run(&cfg, &opts).unwrap().summary;
    (s.distance_m, s.mean_body_height_m)
}
