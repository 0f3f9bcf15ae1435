//! `protocol/hexapod.dbc` is what the generator writes with the
//! controller's names (regenerate: `UPDATE_DBC=1 cargo test -p hil-engine
//! --test dbc`, or `hil dbc > protocol/hexapod.dbc`).

use std::path::PathBuf;

#[test]
fn committed_dbc_matches_the_generator() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../protocol/hexapod.dbc");
    let generated = hil_engine::dbc::text(6);
    if std::env::var_os("UPDATE_DBC").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).expect("protocol/hexapod.dbc missing");
    assert!(
        committed == generated,
        "protocol/hexapod.dbc differs from the generator; regenerate with UPDATE_DBC=1 cargo test -p hil-engine --test dbc"
    );
}

#[test]
fn the_value_tables_name_every_gait_trajectory_and_time_origin() {
    let text = hil_engine::dbc::text(6);
    // A DBC value name is the controller's name in upper case, `-` as `_`.
    let dbc_name = |n: &str| n.to_ascii_uppercase().replace('-', "_");
    for g in controller::config::Gait::ALL {
        let entry = format!("{} \"{}\"", g.code(), dbc_name(g.name()));
        assert!(text.contains(&entry), "no {entry} in the GAIT table");
    }
    for t in controller::config::Trajectory::ALL {
        let entry = format!("{} \"{}\"", t.code(), dbc_name(t.name()));
        assert!(text.contains(&entry), "no {entry} in the TRAJECTORY table");
    }
    assert!(text.contains("TRAJECTORY 0 \"CYCLOID\" 1 \"SINE\" 2 \"SINE_PRINTED\" ;"));
    for o in controller::config::TimeOrigin::ALL {
        let entry = format!("{} \"{}\"", o.code(), dbc_name(o.name()));
        assert!(text.contains(&entry), "no {entry} in the TIME_ORIGIN table");
    }
    assert!(text.contains("TIME_ORIGIN 0 \"LIFTOFF\" 1 \"TOUCHDOWN\" ;"));
}
