//! `hil dbc`: the protocol's DBC (the CAN database CANdb++, SavvyCAN,
//! cantools and Wireshark read), with the controller's names for the codes;
//! with `--config` or `--set`, FX and FY at that configuration's
//! `controller.force_lsb_n`; with `bus.profile = "mit"`, the MIT
//! actuators' frames instead.

use super::args::ConfigArgs;
use hil_engine::HilError;

/// Flags of `hil dbc`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Legs of the robot (a Sensor, Command, Status, Heartbeat and Config frame each).
    #[arg(long, default_value_t = 6)]
    pub legs: u8,
    // A configuration (--config, --set) whose controller.force_lsb_n scales
    // the Sensor frames' FX and FY (default: 1 N per count, protocol/hexapod.dbc).
    #[command(flatten)]
    pub common: ConfigArgs,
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
    // With neither --config nor --set: the default configuration, 1 N.
    let cfg = a.common.build()?;
    if cfg.bus.profile.name == hil_engine::bus::dbc::profile::PROFILE.name {
        return Err(HilError::BadInput(
            "bus.profile = \"dbc\": the plant speaks your own DBC, bus.dbc; `hil dbc` writes this project's (docs/DBC.md)".into(),
        ));
    }
    if cfg.bus.profile.name == "mit" {
        let s = &cfg.bus.settings;
        say!("{}", hil_engine::dbc::mit_text(2 * a.legs, s).trim_end());
        return Ok(());
    }
    let force_lsb = cfg.legs[0].force_lsb;
    say!(
        "{}",
        hil_engine::dbc::text_for(a.legs, force_lsb).trim_end()
    );
    Ok(())
}
