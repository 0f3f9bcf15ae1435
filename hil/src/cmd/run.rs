//! `hil run` (plant and controllers together: the main job) and `hil plant`
//! (the plant side alone, for controllers on a real bus).

use super::args::RunArgs;
use hil_engine::run::{self, Event, RunOptions};
use hil_engine::summary::{Firmware, Summary};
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
        notify: Some(std::sync::Arc::new(tell)),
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

/// Prints what the run waits for.
fn tell(e: Event) {
    if let Event::WaitingForControllers { peer, legs } = e {
        eprintln!(
            "hil plant: serving on {peer}; start the controllers with\n  hil controller --transport {peer} --legs 1-{legs}"
        );
    }
}

fn print_summary(s: &Summary, opts: &RunOptions) {
    // A closed stdout (e.g. `| head`) must not turn a good run into a panic.
    let mut out = std::io::stdout().lock();
    let _ = write_summary(&mut out, s, opts);
}

fn write_summary(
    out: &mut impl std::io::Write,
    s: &Summary,
    opts: &RunOptions,
) -> std::io::Result<()> {
    writeln!(
        out,
        "{} {} ticks ({:.3} s simulated) in {:.2} s wall: {:.1}x real time, over {}",
        s.status.name(),
        s.ticks,
        s.simulated_time_s,
        s.wall_time_s,
        s.real_time_factor,
        s.transport
    )?;
    writeln!(
        out,
        "walked {:.3} m (planned {:.3} m); body height {:.4} m +- {:.4} m; foot tracking rms {:.4} m",
        s.distance_m,
        s.planned_distance_m,
        s.mean_body_height_m,
        s.body_height_std_m,
        s.tracking.foot_rms_m
    )?;
    writeln!(
        out,
        "peak torque hip {:.1} N m, knee {:.1} N m; saturated ticks {}; faults {}; backlash impacts {}",
        s.peak_torque_nm[0], s.peak_torque_nm[1], s.saturated_ticks, s.fault_count, s.backlash_impacts
    )?;
    writeln!(out, "ticks.csv sha256 {}", s.log_sha256)?;
    match &s.firmware {
        None => {}
        Some(Firmware::Error { error }) => writeln!(out, "firmware figures unavailable: {error}")?,
        Some(Firmware::Figures(fw)) => {
            writeln!(
                out,
                "firmware: {} instructions per leg per tick median, {} max (budget {}); per batch of 6 legs {} median, {} max",
                fw.instructions_per_tick_median,
                fw.instructions_per_tick_max,
                fw.instructions_budget_per_tick,
                fw.instructions_per_batch_median,
                fw.instructions_per_batch_max
            )?;
            writeln!(
                out,
                "firmware image: text {} B, data {} B, bss {} B (flash {} B, static RAM {} B), stack high water {} B",
                fw.text_bytes,
                fw.data_bytes,
                fw.bss_bytes,
                fw.flash_bytes,
                fw.ram_bytes,
                fw.stack_high_water_bytes
            )?;
        }
    }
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
