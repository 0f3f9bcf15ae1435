//! `hil budget`: the CAN bus-load budget of the chosen layout.

use super::args::ConfigArgs;
use hil_engine::HilError;

/// Prints the budget.
pub fn run(args: &ConfigArgs) -> Result<(), HilError> {
    let cfg = args.build()?;
    let layout = protocol::budget::BusLayout::default();
    crate::say!("{}", protocol::budget::budget(&layout));
    crate::say!(
        "legs: {} (one bus per leg; the identifier layout addresses at most {})",
        cfg.legs.len(),
        protocol::MAX_LEGS
    );
    Ok(())
}
