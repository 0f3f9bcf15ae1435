//! `hil run` (plant and controllers together: the main job) and `hil plant`
//! (the plant side alone, for controllers on a real bus).

use super::args::RunArgs;
use super::objective::Objective;
use hil_engine::run::{self, Event, RunOptions};
use hil_engine::summary::{Firmware, Summary};
use hil_engine::HilError;
use hil_report::views;
use std::io::IsTerminal;
use std::path::Path;

/// `hil run` (`spawn_controllers`) and `hil plant`.
pub fn run(args: &RunArgs, spawn_controllers: bool) -> Result<(), HilError> {
    let objective = match &args.objective {
        Some(k) => Some(Objective::parse(k, args.objective_penalty.as_deref())?),
        None => None,
    };
    let cfg = args.build()?;
    let quiet = args.quiet || objective.is_some();
    let opts = RunOptions {
        out: args.out.clone(),
        force: args.force,
        phases: false,
        extra_logs: Vec::new(),
        bus_profile: None,
        progress: (!quiet && std::io::stderr().is_terminal()).then(crate::progress::ticks),
        spawn_controllers,
        controller_exe: None,
        stop: Some(crate::interrupt::flag()),
        notify: Some({
            let profile = cfg.bus.profile.name;
            let lockstep = cfg.run.mode == hil_engine::config::Mode::Lockstep;
            std::sync::Arc::new(move |e| tell(e, !spawn_controllers, profile, lockstep))
        }),
    };
    // A refusal comes before anything is said about the run.
    run::check(&cfg, &opts)?;
    hil_engine::rundir::check(&opts.out, opts.force)?;
    tell_log_size(&cfg, args.quiet);
    let outcome = run::run(&cfg, &opts)?;
    crate::progress::clear();
    if let Some(o) = objective {
        // stdout carries the number alone; the summary goes to stderr.
        let _ = write_summary(&mut std::io::stderr().lock(), &outcome.summary, &opts);
        let value = o.outcome(&outcome.summary, outcome.failure)?;
        crate::say!("{value}");
        return Ok(());
    }
    print_summary(&outcome.summary, &opts);
    after_run(&opts.out);
    match outcome.failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The logs above which a run is warned of their size [bytes].
const LARGE_LOG_BYTES: u64 = 1 << 30;

/// Prints the expected size of the logs (not with --quiet), with a
/// warning above 1 GiB (always).
fn tell_log_size(cfg: &hil_engine::config::RunConfig, quiet: bool) {
    let sizes = cfg.expected_log_sizes();
    if sizes.is_empty() {
        return;
    }
    let total: u64 = sizes.iter().map(|(_, b)| b).sum();
    let list: Vec<String> = sizes
        .iter()
        .map(|(f, b)| format!("{f} ~{:.1} MB", *b as f64 / 1e6))
        .collect();
    let mcap_note = if cfg.run.log.has(hil_engine::log::mcap::FORMAT.name) {
        " (run.mcap before compression)"
    } else {
        ""
    };
    if !quiet {
        eprintln!(
            "hil: logs expected: {}{mcap_note}, every {} tick(s) of {}",
            list.join(", "),
            cfg.run.log_rate,
            cfg.ticks()
        );
    }
    if let Some(m) = cfg.bus_log_overload() {
        eprintln!("hil: warning: {m}");
    }
    if total > LARGE_LOG_BYTES {
        eprintln!(
            "hil: warning: the logs will take about {:.1} GB; --log-rate N keeps every Nth row; --log mcap alone is compressed on Linux; --log none writes neither",
            total as f64 / 1e9
        );
    }
}

/// Prints what the run waits for; `by_hand`: the controllers are started
/// by the user (`hil plant`), who is told when they have all answered.
fn tell(e: Event, by_hand: bool, profile: &str, lockstep: bool) {
    let actuators = profile != hil_engine::bus::PROFILES[0].name;
    match e {
        Event::WaitingForControllers { peer, legs } if profile == "dbc" => eprintln!(
            "hil plant: serving the DBC's messages for {legs} legs on {peer}; {}",
            if lockstep {
                "the run starts at the controller's first frame (no time limit unless --connect-timeout; Ctrl-C stops)"
            } else {
                "in real time the run starts now: a cycle without its commands counts them missing"
            }
        ),
        Event::WaitingForControllers { peer, legs } if actuators => eprintln!(
            "hil plant: serving {} {profile} actuators on {peer}; {}",
            2 * legs,
            if lockstep {
                "the run starts at the master's first frame (no time limit unless --connect-timeout; Ctrl-C stops)"
            } else {
                "in real time the run starts now: a cycle without its commands counts them missing"
            }
        ),
        Event::WaitingForControllers { peer, legs } => eprintln!(
            "hil plant: serving on {peer}; waiting for {legs} legs (no time limit unless --connect-timeout; Ctrl-C stops). Start the controllers with\n  hil controller --transport {peer} --legs 1-{legs}"
        ),
        Event::LegsConfigured { legs } if by_hand && !actuators => {
            eprintln!("hil plant: all {legs} legs answered; the walk starts");
        }
        _ => {}
    }
}

fn print_summary(s: &Summary, opts: &RunOptions) {
    // A closed stdout (e.g. `| head`) must not turn a good run into a panic.
    let mut out = std::io::stdout().lock();
    let _ = write_summary(&mut out, s, opts);
}

/// A microsecond figure, or "-" when there was none.
fn us(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.0}"))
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
        "walked {:.3} m (planned {:.3} m, lag {:.3} m); body height {:.4} m +- {:.4} m; foot tracking rms {:.4} m (relative to the hip)",
        s.distance_m,
        s.planned_distance_m,
        s.distance_lag_m,
        s.mean_body_height_m,
        s.body_height_std_m,
        s.tracking.foot_rms_m
    )?;
    let saturated_share = if s.ticks > 0 {
        100.0 * s.saturated_ticks as f64 / f64::from(s.ticks)
    } else {
        0.0
    };
    writeln!(
        out,
        "peak torque hip {:.1} N m, knee {:.1} N m; torque saturated in {} ticks ({saturated_share:.2} % of the run); faults {}; missing commands {}; backlash impacts {}",
        s.peak_torque_nm[0], s.peak_torque_nm[1], s.saturated_ticks, s.fault_count, s.missing_commands, s.backlash_impacts
    )?;
    if s.bus.sensor_values_saturated > 0 || s.bus.sensor_values_flagged > 0 {
        writeln!(
            out,
            "warning: sensor values sent saturated {}, sent as not available {}",
            s.bus.sensor_values_saturated, s.bus.sensor_values_flagged
        )?;
    }
    for p in s.problems.iter().take(12) {
        writeln!(
            out,
            "{}: {}",
            if s.faults_expected {
                "expected"
            } else {
                "problem"
            },
            p.message
        )?;
    }
    if s.problems.len() > 12 {
        writeln!(
            out,
            "... and {} more problems in summary.json",
            s.problems.len() - 12
        )?;
    }
    if let Some(inj) = &s.faults_injected {
        let list: Vec<String> = inj.iter().map(|(k, n)| format!("{k} {n}")).collect();
        writeln!(
            out,
            "faults injected: {}",
            if list.is_empty() {
                "none".into()
            } else {
                list.join(", ")
            }
        )?;
    }
    if let Some(rt) = &s.realtime {
        writeln!(
            out,
            "real time: round trip median {} us, p99 {} us, max {} us; deadline misses {}, late commands {}, plant stalls {} (longest {:.0} us), slip {:.2} ms",
            us(rt.round_trip_us.median), us(rt.round_trip_us.p99), us(rt.round_trip_us.max),
            rt.deadline_misses, rt.late_commands, rt.plant_stalls, rt.max_stall_us, rt.slip_ms
        )?;
        if rt.deadline_misses > 0 || rt.plant_stalls > 0 || rt.late_commands > 0 || rt.slip_ms > 0.0
        {
            writeln!(
                out,
                "warning: real time was not kept: {} deadline misses, {} plant stalls, {:.2} ms slip (see docs/REALTIME.md)",
                rt.deadline_misses, rt.plant_stalls, rt.slip_ms
            )?;
        }
    }
    if s.log_sha256.is_empty() {
        // No ticks.csv (--log mcap or none): the rows' own hash.
        writeln!(out, "no ticks.csv; rows hash {}", s.rows_hash)?;
    } else {
        writeln!(out, "ticks.csv sha256 {}", s.log_sha256)?;
    }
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
    if !dir.join("ticks.csv").is_file() {
        say!("no plots or viewer: they are drawn from ticks.csv, which this run's --log (run.log) did not write");
        return;
    }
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
