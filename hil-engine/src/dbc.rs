//! The DBC of the protocol with the controller's names for the codes it
//! carries (gaits, trajectories, time origins): `protocol/hexapod.dbc` is this text for a
//! hexapod (`hil dbc` prints it; a test keeps the file equal to it).

use controller::config::{Gait, TimeOrigin, Trajectory};

/// The DBC text for a robot with `legs` legs.
pub fn text(legs: u8) -> String {
    let upper = |names: &[&str]| -> Vec<String> {
        // DBC value names as identifiers: `sine-printed` is SINE_PRINTED.
        names
            .iter()
            .map(|n| n.to_ascii_uppercase().replace('-', "_"))
            .collect()
    };
    let gait = upper(&Gait::NAMES);
    let trajectory = upper(&Trajectory::NAMES);
    let gait: Vec<&str> = gait.iter().map(String::as_str).collect();
    let trajectory: Vec<&str> = trajectory.iter().map(String::as_str).collect();
    let time_origin = upper(&TimeOrigin::NAMES);
    let time_origin: Vec<&str> = time_origin.iter().map(String::as_str).collect();
    protocol::dbc::dbc(
        legs,
        protocol::dbc::Names {
            gait: &gait,
            trajectory: &trajectory,
            time_origin: &time_origin,
        },
    )
    .to_string()
}
