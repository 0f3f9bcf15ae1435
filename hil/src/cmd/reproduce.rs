//! `hil reproduce`: every experiment of the paper's Section V.

use hil_engine::HilError;
use hil_report::reproduce::{reproduce, ReproduceOptions};
use std::path::PathBuf;

/// Flags of `hil reproduce`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    /// Output folder for REPRODUCTION.md, the figures and runs/.
    #[arg(short, long, value_name = "DIR", default_value = "hil-reproduce")]
    pub out: PathBuf,
    /// Experiments run in parallel (default: the machine's cores).
    #[arg(short, long, value_name = "N", alias = "threads")]
    pub jobs: Option<usize>,
}

/// `hil reproduce`: runs, writes, and prints one line per claim.
pub fn run(args: &Args) -> Result<(), HilError> {
    let threads = match args.jobs {
        Some(0) => return Err(HilError::BadInput("--jobs 0: give at least 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(2, |n| n.get()),
    };
    super::out_folder("--out", &args.out)?;
    let (runs, bytes) = hil_report::reproduce::expected_logs()?;
    eprintln!(
        "hil reproduce: {runs} runs on {threads} thread(s); their logs (ticks.csv, bus.log, plant.csv) take about {:.1} GB in {}",
        bytes as f64 / 1e9,
        args.out.join("runs").display()
    );
    let r = reproduce(&ReproduceOptions {
        out: args.out.clone(),
        threads,
    })?;
    for c in &r.claims {
        let figs = if c.figures.is_empty() {
            c.title.to_lowercase()
        } else {
            format!(
                "fig {}",
                c.figures
                    .iter()
                    .map(u8::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        say!("{figs}: {} ({})", c.verdict, c.reason);
    }
    say!(
        "{} pictures, report {} (runs {:.1} s, total {:.1} s on {threads} threads)",
        r.figures.len(),
        r.report.display(),
        r.runs_wall_s,
        r.total_wall_s
    );
    Ok(())
}
