//! `hil config show [--defaults]`: every configuration key with its value,
//! unit, allowed range and meaning, from the key lists that validate it
//! (the host's and the plant's). The output is a valid config file.

use super::args::ConfigArgs;
use hil_engine::config::{self, show, show::Header};
use hil_engine::HilError;
use toml::Table;

/// Flags of `hil config`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: ConfigCommand,
}

/// The `hil config` subcommands.
#[derive(Debug, clap::Subcommand, Clone)]
pub enum ConfigCommand {
    /// Print every key with the value a run would use (--config, --set and --transport applied), its unit, range and meaning, as a config file.
    Show(ShowArgs),
}

/// Flags of `hil config show`.
#[derive(Debug, clap::Args, Clone)]
pub struct ShowArgs {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// Print the defaults (the paper's Tables I-IV), ignoring --config and --set.
    #[arg(long, conflicts_with_all = ["config", "set", "transport"])]
    pub defaults: bool,
}

/// Runs `hil config ...`.
pub fn run(args: &Args) -> Result<(), HilError> {
    match &args.command {
        ConfigCommand::Show(a) => show(a),
    }
}

fn show(a: &ShowArgs) -> Result<(), HilError> {
    let cfg = if a.defaults {
        config::build(Table::new())?
    } else {
        a.common.build()?
    };
    let header = if a.defaults {
        Header::Defaults
    } else {
        Header::Flags
    };
    crate::say!("{}", show::render(&cfg, header));
    Ok(())
}
