//! `hil sweep`, `hil sweep merge`, `hil sweep plot`.

use hil_engine::config::overrides::Override;
use hil_engine::HilError;
use hil_report::sweep::{self, Axis, Shard, Sweep, SweepOptions};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Flags of `hil sweep` (run a sweep), or one of its subcommands.
#[derive(Debug, clap::Args, Clone)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    /// merge or plot (without one: run the sweep).
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// The sweep to run.
    #[command(flatten)]
    pub run: SweepRunArgs,
}

/// `hil sweep merge` and `hil sweep plot`.
#[derive(Debug, clap::Subcommand, Clone)]
pub enum SweepAction {
    /// Join the tables of shards (or of resumed parts) into one, in point order.
    Merge(MergeArgs),
    /// Heat-map (--x and --y) or line plot (--x) of one index; prints the best point.
    Plot(PlotArgs),
}

/// Flags of a sweep run.
#[derive(Debug, clap::Args, Clone, Default)]
pub struct SweepRunArgs {
    /// A TOML config file every point starts from.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Fix one config key for every point; repeatable.
    #[arg(long = "set", value_name = "SECTION.KEY=VALUE")]
    pub set: Vec<String>,
    /// Sweep a key over a list, e.g. controller.kp[0]=[1000,1500,2000] or locomotion.gait=wg,epfc; repeatable.
    #[arg(long = "set-grid", value_name = "KEY=LIST")]
    pub grid: Vec<String>,
    /// Sweep a key over n values from lo to hi inclusive, e.g. controller.k_alpha[0]=100:500:5; repeatable (after the --set-grid keys).
    #[arg(long = "range", value_name = "KEY=LO:HI:N")]
    pub range: Vec<String>,
    /// Output folder: sweep.csv, sweep.toml, points/, runs/.
    #[arg(short, long, value_name = "DIR", default_value = "hil-sweep")]
    pub out: PathBuf,
    /// Run only every N-th point starting at i (0-based: 0/N .. N-1/N), into --out.
    /// `auto`: i and N from the job array (Slurm's SLURM_ARRAY_TASK_*; `auto/N`
    /// under Kubernetes Indexed Jobs, i = JOB_COMPLETION_INDEX), into OUT/shard-i-of-N.
    #[arg(long, value_name = "i/N|auto|auto/N")]
    pub shard: Option<String>,
    /// Parallel runs (default: the machine's cores).
    #[arg(short, long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Simulated seconds per point (run.duration_s).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Keep every point's ticks.csv and bus.log under runs/ (default: summary.json and config.toml only).
    #[arg(long)]
    pub keep_runs: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Flags of `hil sweep merge`.
#[derive(Debug, clap::Args, Clone)]
pub struct MergeArgs {
    /// The tables to join (sweep.csv of each shard).
    #[arg(value_name = "CSV", required = true)]
    pub inputs: Vec<PathBuf>,
    /// The joined table.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: PathBuf,
}

/// Flags of `hil sweep plot`.
#[derive(Debug, clap::Args, Clone)]
pub struct PlotArgs {
    /// A sweep table (sweep.csv).
    #[arg(value_name = "CSV")]
    pub csv: PathBuf,
    /// The index to plot, a column of the table.
    #[arg(long, default_value = "tracking.foot_rms_m")]
    pub index: String,
    /// The key on the x axis.
    #[arg(long)]
    pub x: String,
    /// The key on the y axis (a heat-map); without it, a line plot.
    #[arg(long)]
    pub y: Option<String>,
    /// Output file, .png or .svg (default: next to the table, named after the index and keys).
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// The best point has the highest value (default: the lowest).
    #[arg(long)]
    pub max: bool,
    /// Use only rows where a condition holds, e.g. saturated_ticks=0 or peak_torque_nm[0]<400; repeatable.
    #[arg(long = "where", value_name = "COLUMN<=VALUE")]
    pub conditions: Vec<String>,
}

impl SweepRunArgs {
    /// The validated sweep: base from --config, --set and --duration; axes
    /// from --set-grid then --range.
    pub fn sweep(&self) -> Result<Sweep, HilError> {
        let mut base = match &self.config {
            Some(p) => hil_engine::config::load_file(p)?,
            None => toml::Table::new(),
        };
        for s in &self.set {
            Override::parse(s, "--set")?.apply(&mut base)?;
        }
        if let Some(d) = &self.duration {
            Override::parse(&format!("run.duration_s={d}"), "--duration")?.apply(&mut base)?;
        }
        let mut axes = Vec::new();
        for g in &self.grid {
            axes.push(Axis::grid(g)?);
        }
        for r in &self.range {
            axes.push(Axis::range(r)?);
        }
        Sweep::new(base, axes)
    }

    /// The run options.
    pub fn options(&self) -> Result<SweepOptions, HilError> {
        let (shard, out) = match &self.shard {
            None => (Shard::ALL, self.out.clone()),
            Some(s) => match sweep::array::Auto::parse(s) {
                None => (Shard::parse(s)?, self.out.clone()),
                Some(auto) => {
                    let shard = auto?.resolve(|k| std::env::var(k).ok())?;
                    (shard, self.out.join(shard.dir_name()))
                }
            },
        };
        if self.jobs == Some(0) {
            return Err(HilError::BadInput("--jobs 0: at least one".into()));
        }
        Ok(SweepOptions {
            out,
            shard,
            jobs: self.jobs,
            keep_runs: self.keep_runs,
            progress: (!self.quiet && std::io::stderr().is_terminal())
                .then(crate::progress::points),
            stop: Some(crate::interrupt::flag()),
        })
    }
}

/// Prints a line; a closed stdout (e.g. `| head`) is not an error.
fn say(text: String) {
    crate::say!("{text}");
}

fn describe(b: &sweep::figures::Best, index: &str) -> String {
    let at = b
        .keys
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(" ");
    format!("best {index} = {} at point {}: {at}", b.value, b.point)
}

/// `hil sweep ...`.
pub fn run(args: &Args) -> Result<(), HilError> {
    match &args.action {
        Some(SweepAction::Merge(m)) => {
            let r = sweep::table::merge(&m.inputs, &m.out)?;
            say(format!(
                "{} points from {} tables into {}{}",
                r.rows,
                m.inputs.len(),
                m.out.display(),
                r.total
                    .map_or(String::new(), |n| format!(" (the sweep has {n})"))
            ));
            if r.missing.is_empty() {
                return Ok(());
            }
            let mut list: Vec<String> = r.missing.iter().take(20).map(usize::to_string).collect();
            if r.missing.len() > 20 {
                list.push("...".into());
            }
            Err(HilError::RunFailed(format!(
                "{} point(s) missing from the merged table: {} (run the shards that own them, then merge again)",
                r.missing.len(),
                list.join(", ")
            )))
        }
        Some(SweepAction::Plot(p)) => plot_cmd(p),
        None => {
            let sweep = args.run.sweep()?;
            let opts = args.run.options()?;
            super::out_folder("--out", &opts.out)?;
            let r = sweep::run_sweep(&sweep, &opts)?;
            say(format!(
                "{} points in the sweep, {} in this shard: {} run now, {} already done; {} rows not completed; table {}",
                r.total, r.in_shard, r.ran, r.skipped, r.not_completed, r.csv.display()
            ));
            let res = sweep::figures::Results::read(&r.csv)?;
            if let Some(b) = res.best(sweep::DEFAULT_INDEX, false)? {
                say(describe(&b, sweep::DEFAULT_INDEX));
            }
            Ok(())
        }
    }
}

fn plot_cmd(p: &PlotArgs) -> Result<(), HilError> {
    let mut res = sweep::figures::Results::read(&p.csv)?;
    for c in &p.conditions {
        res.filter(c)?;
    }
    let safe = |s: &str| s.replace(['[', ']'], "").replace('.', "_");
    let default = |name: String| {
        p.csv
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join(name)
    };
    match &p.y {
        Some(y) => {
            let out = p.out.clone().unwrap_or_else(|| {
                default(format!("{}-{}-{}.png", safe(&p.index), safe(&p.x), safe(y)))
            });
            let h = sweep::figures::heatmap(&res, &p.index, &p.x, y, p.max, &out)?;
            say(format!(
                "heat-map of {} over {} x {} ({} of {} cells with a value{}) in {}",
                p.index,
                p.x,
                y,
                h.filled.0,
                h.filled.1,
                if h.log { ", log colour scale" } else { "" },
                out.display()
            ));
        }
        None => {
            let out = p
                .out
                .clone()
                .unwrap_or_else(|| default(format!("{}-{}.png", safe(&p.index), safe(&p.x))));
            let n = sweep::figures::line_plot(&res, &p.index, &p.x, &out)?;
            say(format!(
                "line plot of {} against {} ({n} lines) in {}",
                p.index,
                p.x,
                out.display()
            ));
        }
    }
    match res.best(&p.index, p.max)? {
        Some(b) => say(describe(&b, &p.index)),
        None => say(format!("no completed point has a value of {}", p.index)),
    }
    Ok(())
}
