//! `hil dbc`: the protocol's DBC (the CAN database CANdb++, SavvyCAN,
//! cantools and Wireshark read), with the controller's names for the codes.

use hil_engine::HilError;

/// Flags of `hil dbc`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Legs of the robot (a Sensor, Command, Status, Heartbeat and Config frame each).
    #[arg(long, default_value_t = 6)]
    pub legs: u8,
}

/// Prints the DBC.
pub fn run(a: &Args) -> Result<(), HilError> {
    if a.legs == 0 || a.legs > protocol::MAX_LEGS {
        return Err(HilError::BadInput(format!(
            "--legs {}: allowed 1..={}",
            a.legs,
            protocol::MAX_LEGS
        )));
    }
    say!("{}", hil_engine::dbc::text(a.legs).trim_end());
    Ok(())
}
