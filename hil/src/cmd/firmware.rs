//! `hil firmware boards` and `hil firmware build --board NAME`.

use clap::Subcommand;
use hil_engine::boards;
use hil_engine::HilError;

/// Flags of `hil firmware`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: FirmwareCommand,
}

/// The `hil firmware` subcommands.
#[derive(Debug, Subcommand, Clone)]
pub enum FirmwareCommand {
    /// List every board: name, target, link, memory, runner.
    Boards,
    /// Build a board's image (release) and print its path and sizes.
    Build(BuildArgs),
}

/// Flags of `hil firmware build`.
#[derive(Debug, clap::Args, Clone)]
pub struct BuildArgs {
    /// The board (see `hil firmware boards`).
    #[arg(long)]
    pub board: String,
    /// The leg a one-leg board serves (HIL_LEG, 1..=127).
    #[arg(long)]
    pub leg: Option<u8>,
    /// Cargo features of the board crate, e.g. free-running.
    #[arg(long)]
    pub features: Option<String>,
}

/// Runs `hil firmware ...`.
pub fn run(args: &Args) -> Result<(), HilError> {
    match &args.command {
        FirmwareCommand::Boards => {
            for b in boards::boards()? {
                say!(
                    "{:<12} {:<22} flash {:>8}, RAM {:>8}  {}\n{:<12} chip: {}; runner: {}",
                    b.name,
                    b.target,
                    boards::kib(b.flash_bytes),
                    boards::kib(b.ram_bytes),
                    b.link,
                    "",
                    b.chip,
                    b.runner
                );
            }
            Ok(())
        }
        FirmwareCommand::Build(a) => {
            let (path, b) = boards::build(&boards::BuildRequest {
                board: a.board.clone(),
                leg: a.leg,
                features: a.features.clone(),
            })?;
            let s =
                hil_engine::transport::firmware::image_sizes(&path).map_err(HilError::RunFailed)?;
            let statics = s.data_bytes + s.bss_bytes;
            say!("{}", path.display());
            say!(
                "board {}: text {} B, data {} B, bss {} B; flash used {} of {} B, stack room {} B (RAM less data and bss)",
                b.name,
                s.text_bytes,
                s.data_bytes,
                s.bss_bytes,
                s.text_bytes + s.data_bytes,
                b.flash_bytes,
                b.ram_bytes.saturating_sub(statics)
            );
            Ok(())
        }
    }
}
