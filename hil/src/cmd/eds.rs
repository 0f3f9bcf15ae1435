//! `hil eds`: the electronic data sheet (CiA 306) of the simulated CiA 402
//! joint drive, for CANopen masters (the canopen package, ros2_canopen, a
//! PLC's configuration tool): one file for every joint, node-dependent
//! defaults as `$NODEID+base` (docs/CIA402.md).

use hil_engine::HilError;

/// Prints the EDS.
pub fn run() -> Result<(), HilError> {
    say!("{}", hil_engine::bus::cia402::eds::text().trim_end());
    Ok(())
}
