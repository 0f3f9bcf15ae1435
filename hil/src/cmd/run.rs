//! `hil run` (plant and controllers together: the main job) and `hil plant`
//! (the plant side alone, for controllers on a real bus).

use super::args::RunArgs;
use hil_engine::run::{self, RunOptions};
use hil_engine::HilError;
use hil_report::views;
use std::io::IsTerminal;
use std::path::Path;

/// `hil run` (`spawn_controllers`) and `hil plant`.
pub fn run(args: &RunArgs, spawn_controllers: bool) -> Result<(), HilError> {
    let cfg = args.build()?;
    let opts = RunOptions {
        out: args.out.clone(),
        progress: (!args.quiet && std::io::stderr().is_terminal()).then(crate::progress::ticks),
        spawn_controllers,
        controller_exe: None,
        stop: Some(crate::interrupt::flag()),
        notify: None,
    };
    let outcome = run::run(&cfg, &opts)?;
    crate::progress::clear();
    print_summary(&outcome.summary, &opts);
    after_run(&opts.out);
    match outcome.failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

fn print_summary(s: &serde_json::Value, opts: &RunOptions) {
    // A closed stdout (e.g. `| head`) must not turn a good run into a panic.
    let mut out = std::io::stdout().lock();
    let _ = write_summary(&mut out, s, opts);
}

fn write_summary(
    out: &mut impl std::io::Write,
    s: &serde_json::Value,
    opts: &RunOptions,
) -> std::io::Result<()> {
    let f = |k: &str| s[k].as_f64().unwrap_or(f64::NAN);
    writeln!(
        out,
        "{} {} ticks ({:.3} s simulated) in {:.2} s wall: {:.1}x real time, over {}",
        s["status"].as_str().unwrap_or("?"),
        s["ticks"],
        f("simulated_time_s"),
        f("wall_time_s"),
        f("real_time_factor"),
        s["transport"].as_str().unwrap_or("?")
    )?;
    writeln!(
        out,
        "walked {:.3} m (planned {:.3} m); body height {:.4} m +- {:.4} m; foot tracking rms {:.4} m",
        f("distance_m"),
        f("planned_distance_m"),
        f("mean_body_height_m"),
        f("body_height_std_m"),
        s["tracking"]["foot_rms_m"].as_f64().unwrap_or(f64::NAN)
    )?;
    writeln!(
        out,
        "peak torque hip {:.1} N m, knee {:.1} N m; saturated ticks {}; faults {}; backlash impacts {}",
        s["peak_torque_nm"][0].as_f64().unwrap_or(f64::NAN),
        s["peak_torque_nm"][1].as_f64().unwrap_or(f64::NAN),
        s["saturated_ticks"],
        s["fault_count"],
        s["backlash_impacts"]
    )?;
    writeln!(
        out,
        "ticks.csv sha256 {}",
        s["log_sha256"].as_str().unwrap_or("?")
    )?;
    #[cfg(unix)]
    hil_engine::transport::qemu::write_figures(out, &s["firmware"])?;
    writeln!(out, "logs in {}", opts.out.display())
}

/// After `hil run`: writes the standard plots and viewer.html next to the
/// logs; a failure here is reported on stderr and does not fail the run.
pub fn after_run(dir: &Path) {
    match views::write_run_views(dir) {
        Ok(files) => say!(
            "plots in {} ({} files), viewer {}",
            dir.join("plots").display(),
            files.len().saturating_sub(1),
            dir.join("viewer.html").display()
        ),
        Err(e) => eprintln!("hil: plots and viewer not written: {e}"),
    }
}
