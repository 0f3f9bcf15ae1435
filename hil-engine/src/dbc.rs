//! The DBC of the protocol with the controller's names for the codes it
//! carries (gaits, trajectories, time origins): `protocol/hexapod.dbc` is this text for a
//! hexapod (`hil dbc` prints it; a test keeps the file equal to it).
//! For a bus whose Sensor forces go at another FORCE_LSB, [`text_for`]
//! writes FX and FY with that factor (`hil dbc --set controller.force_lsb_n=2`).

use controller::config::{Gait, TimeOrigin, Trajectory};
use protocol::ForceLsb;

/// The DBC text for a robot with `legs` legs (FX and FY at the default 1 N per count).
pub fn text(legs: u8) -> String {
    text_for(legs, ForceLsb::default())
}

/// The DBC text for a robot with `legs` legs whose Sensor forces go at
/// `force_lsb` N per count (the factor and range of FX and FY).
pub fn text_for(legs: u8, force_lsb: ForceLsb) -> String {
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
    .with_force_lsb(force_lsb)
    .to_string()
}
