//! `hil doctor`: what this machine offers the transports.

use hil_engine::HilError;

/// Prints the findings.
pub fn run() -> Result<(), HilError> {
    crate::say!("{}", hil_engine::doctor::report().trim_end());
    Ok(())
}
