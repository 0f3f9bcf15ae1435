//! `hil bench`: the speed of plant, controller, lockstep walk and real-time
//! round trips on this machine.

use hil_engine::HilError;
use hil_report::bench;

/// Flags of `hil bench`.
#[derive(Debug, clap::Args, Clone, Default)]
pub struct Args {
    /// Fewer repetitions and a 1 s real-time run instead of 10 s (for CI).
    #[arg(long)]
    pub short: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// A config override for the real-time runs only, e.g. `--rt-set run.cpu=1
    /// --rt-set run.nice=10` on a CPU prepared by `hil rt-host --apply`; repeatable.
    #[arg(long = "rt-set", value_name = "SECTION.KEY=VALUE")]
    pub rt_set: Vec<String>,
    /// A Python with the `mujoco` package (e.g. a venv's bin/python): time MuJoCo on the
    /// same hexapod (contrib/mujoco) in this run, beside the standing and the walking plant.
    #[arg(long, value_name = "PYTHON")]
    pub mujoco: Option<std::path::PathBuf>,
}

/// `hil bench [--short] [--json]`.
pub fn run(args: &Args) -> Result<(), HilError> {
    // A bad --rt-set fails here, not as an error row after minutes of runs.
    let mut sets = vec!["run.mode=\"realtime\"".to_string()];
    sets.extend(args.rt_set.iter().cloned());
    bench::config_with(&sets).map_err(|e| match e {
        HilError::BadInput(m) => HilError::BadInput(format!("--rt-set: {m}")),
        e => e,
    })?;
    if let Some(py) = &args.mujoco {
        let ok = std::process::Command::new(py)
            .args(["-c", "import mujoco"])
            .output()
            .map_err(|e| e.to_string())
            .and_then(|o| {
                o.status.success().then_some(()).ok_or_else(|| {
                    String::from_utf8_lossy(&o.stderr)
                        .lines()
                        .last()
                        .unwrap_or("")
                        .to_string()
                })
            });
        if let Err(why) = ok {
            return Err(HilError::BadInput(format!(
                "--mujoco {}: that Python cannot import mujoco ({why}); e.g. python3 -m venv /tmp/mj && /tmp/mj/bin/pip install mujoco==4.0.1 (contrib/mujoco/README.md)",
                py.display()
            )));
        }
    }
    let opts = bench::BenchOptions {
        short: args.short,
        controller_exe: None,
        scratch: std::env::temp_dir().join(format!("hil-bench-{}", std::process::id())),
        rt_set: args.rt_set.clone(),
        mujoco: args.mujoco.clone(),
    };
    let report = bench::run_bench(&opts)?;
    let text = if args.json {
        serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"
    } else {
        bench::table(&report)
    };
    use std::io::Write as _;
    // A closed stdout (e.g. `| head`) is not a failed benchmark.
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    Ok(())
}
