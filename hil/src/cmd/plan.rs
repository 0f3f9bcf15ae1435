//! `hil plan`: every leg's joint references at every tick, as CSV.

use super::args::ConfigArgs;
use clap::Args as ClapArgs;
use hil_engine::HilError;
use std::path::PathBuf;

/// Flags of `hil plan`.
#[derive(Debug, ClapArgs)]
pub struct Args {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// The CSV file to write (`t`, then each leg's theta_d and theta_d_dot).
    #[arg(short, long, value_name = "FILE")]
    pub out: PathBuf,
}

/// Writes the plan of the configured run to `--out`.
pub fn run(args: &Args) -> Result<(), HilError> {
    let cfg = args.common.build()?;
    let path = &args.out;
    let io = |e| HilError::io(path.display().to_string(), e);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let file = std::fs::File::create(path).map_err(io)?;
    let rows = hil_report::plan::write(&cfg, std::io::BufWriter::new(file))?;
    crate::say!(
        "{}: {rows} ticks of {} legs (t, legN_theta1_d, legN_theta2_d [rad], legN_theta1_dot_d, legN_theta2_dot_d [rad/s])",
        path.display(),
        cfg.legs.len()
    );
    Ok(())
}
