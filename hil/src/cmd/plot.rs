//! `hil plot DIR... --signal NAME[,NAME...] ...`: any columns of any run
//! folders, overlaid, with difference panels.

use hil_engine::HilError;
use hil_report::ticks::Ticks;
use hil_report::views;
use std::path::PathBuf;

/// Flags of `hil plot`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Run folders (or their ticks.csv), plotted together, legend by run;
    /// a truncated last line is ignored.
    #[arg(value_name = "DIR", required = true, num_args = 1..)]
    pub dirs: Vec<PathBuf>,
    /// A panel: ticks.csv columns overlaid in it, comma-separated (e.g.
    /// leg1_fy,leg2_fy); repeat for more panels. Columns of different units
    /// get a panel each, one axis per unit.
    #[arg(long = "signal", value_name = "NAME[,NAME...]", required = true)]
    pub signals: Vec<String>,
    /// Every signal in one panel (instead of one panel per --signal).
    #[arg(long)]
    pub overlay: bool,
    /// Under each panel, a panel of every other run minus the first (at the
    /// first run's times; needs two or more folders).
    #[arg(long)]
    pub diff: bool,
    /// Legend name of a run, one per folder in order (default: the folder's name).
    #[arg(long = "label", value_name = "NAME")]
    pub labels: Vec<String>,
    /// Output file, .png or .svg (default: FIRST_DIR/plots/NAME+NAME[-vs-RUN][-diff].png and .svg).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Start of the time window [s].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// End of the time window [s].
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub to: Option<f64>,
}

/// `hil plot DIR... --signal NAME[,NAME...] ...`: prints the files written.
pub fn run(args: &Args) -> Result<(), HilError> {
    let window = match (args.from, args.to) {
        (None, None) => None,
        (a, b) => Some((a.unwrap_or(f64::NEG_INFINITY), b.unwrap_or(f64::INFINITY))),
    };
    let window = match window {
        Some((a, b)) if a.is_infinite() || b.is_infinite() => {
            let ticks = Ticks::read(&args.dirs[0]).map_err(views::ticks_err)?;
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
    let mut panels = Vec::new();
    for group in &args.signals {
        let cols: Vec<String> = group.split(',').map(|c| c.trim().to_string()).collect();
        if cols.iter().any(String::is_empty) {
            return Err(HilError::BadInput(format!(
                "--signal {group:?}: an empty column name (columns are separated by single commas)"
            )));
        }
        panels.push(cols);
    }
    if args.overlay {
        panels = vec![panels.concat()];
    }
    let req = views::PlotRequest {
        dirs: args.dirs.clone(),
        labels: args.labels.clone(),
        panels,
        diff: args.diff,
        out: args.out.clone(),
        window,
    };
    for p in views::plot_signals(&req)? {
        say!("{}", p.display());
    }
    Ok(())
}
