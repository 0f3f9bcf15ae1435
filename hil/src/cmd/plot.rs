//! `hil plot DIR --signal NAME ...`: any columns of any run folder.

use hil_engine::HilError;
use hil_report::ticks::Ticks;
use hil_report::views;
use std::path::PathBuf;

/// Flags of `hil plot`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// A run folder (or its ticks.csv); a truncated last line is ignored.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// A ticks.csv column to plot, one panel each; repeatable (e.g. leg1_fy).
    #[arg(long = "signal", value_name = "NAME", required = true)]
    pub signals: Vec<String>,
    /// Output file, .png or .svg (default: DIR/plots/NAME+NAME.png and .svg).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Start of the time window [s].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// End of the time window [s].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub to: Option<f64>,
}

/// `hil plot DIR --signal NAME ...`: prints the files written.
pub fn run(args: &Args) -> Result<(), HilError> {
    let window = match (args.from, args.to) {
        (None, None) => None,
        (a, b) => Some((a.unwrap_or(f64::NEG_INFINITY), b.unwrap_or(f64::INFINITY))),
    };
    let window = match window {
        Some((a, b)) if a.is_infinite() || b.is_infinite() => {
            let ticks = Ticks::read(&args.dir).map_err(views::ticks_err)?;
            let t = ticks.t();
            let lo = if a.is_infinite() {
                t.first().copied().unwrap_or(0.0)
            } else {
                a
            };
            let hi = if b.is_infinite() {
                t.last().copied().unwrap_or(1.0)
            } else {
                b
            };
            Some((lo, hi))
        }
        w => w,
    };
    let req = views::PlotRequest {
        dir: args.dir.clone(),
        signals: args.signals.clone(),
        out: args.out.clone(),
        window,
    };
    for p in views::plot_signals(&req)? {
        say!("{}", p.display());
    }
    Ok(())
}
