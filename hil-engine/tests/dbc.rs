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
fn the_value_tables_name_every_gait_and_trajectory() {
    let text = hil_engine::dbc::text(6);
    for g in controller::config::Gait::ALL {
        let entry = format!("{} \"{}\"", g.code(), g.name().to_ascii_uppercase());
        assert!(text.contains(&entry), "no {entry} in the GAIT table");
    }
    for t in controller::config::Trajectory::ALL {
        let entry = format!("{} \"{}\"", t.code(), t.name().to_ascii_uppercase());
        assert!(text.contains(&entry), "no {entry} in the TRAJECTORY table");
    }
}
