//! The hexapod walks on its MIT actuators: an in-process master
//! (`transport::mit_master`) sends the plan's joint references through
//! the actuators' PD; distance and mean body height are the firmware's
//! default walk's within 5 % and 1 cm.

use hil_engine::config::overrides::Override;
use hil_engine::run::{run, run_over, RunOptions};
use hil_engine::transport::mit_master::{MitMaster, GAINS};
use hil_engine::transport::Link;

fn config(sets: &[&str]) -> hil_engine::config::RunConfig {
    let mut doc = toml::Table::new();
    for s in sets {
        Override::parse(s, "test").unwrap().apply(&mut doc).unwrap();
    }
    hil_engine::config::build(doc).expect("the configuration builds")
}

#[test]
fn the_robot_walks_on_the_plan_through_mit_actuators() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let fw = config(&["run.duration_s=3", "run.log=\"none\""]);
    let opts = |name: &str| RunOptions {
        out: dir.join(name),
        force: true,
        spawn_controllers: true,
        ..Default::default()
    };
    let firmware = run(&fw, &opts("mit-walk-fw"))
        .expect("the firmware walks")
        .summary;
    let cfg = config(&[
        "run.duration_s=3",
        "run.log=\"none\"",
        "bus.profile=\"mit\"",
    ]);
    let mut master = Some(MitMaster::new(&cfg, GAINS));
    let mit = run_over(&cfg, &opts("mit-walk"), &mut |_, _| {
        Ok(Link::of(Box::new(master.take().expect("opened once"))))
    })
    .expect("the run runs");
    assert!(mit.failure.is_none(), "{:?}", mit.failure);
    let s = &mit.summary;
    eprintln!(
        "firmware: {:.4} m, height {:.4} m; mit: {:.4} m, height {:.4} m",
        firmware.distance_m, firmware.mean_body_height_m, s.distance_m, s.mean_body_height_m
    );
    assert_eq!(s.status.name(), "completed");
    assert!(
        (s.distance_m - firmware.distance_m).abs() <= 0.05 * firmware.distance_m,
        "distance {} m against the firmware's {} m",
        s.distance_m,
        firmware.distance_m
    );
    assert!((s.mean_body_height_m - firmware.mean_body_height_m).abs() <= 0.01);
}
