//! What each subcommand does.

use crate::cli::{Cli, Command, ControllerArgs, PadeArgs, RunArgs};
use crate::config::TransportKind;
use crate::error::HilError;
use crate::host::ControllerHost;
use crate::run::{self, RunOptions};
use crate::serve::serve;
use crate::transport::can::CanLink;
use crate::transport::serial::SerialLink;
use crate::transport::{LinkError, Port};
use std::io::IsTerminal;
use std::time::Duration;

/// Runs the parsed command line.
pub fn dispatch(cli: Cli) -> Result<(), HilError> {
    match cli.command {
        Command::Run(args) => run_cmd(&args),
        Command::Pade(args) => pade_cmd(&args),
        Command::Budget(args) => {
            let cfg = args.build()?;
            let layout = protocol::budget::BusLayout::default();
            crate::say!("{}", protocol::budget::budget(&layout));
            crate::say!(
                "legs: {} (one bus per leg; the identifier layout addresses at most {})",
                cfg.legs.len(),
                protocol::MAX_LEGS
            );
            Ok(())
        }
        Command::Plant(args) => run_with(&args, false),
        Command::Reproduce(args) => crate::reproduce::reproduce_cmd(&args),
        Command::Plot(args) => crate::views::plot_cmd(&args),
        Command::Bench(args) => crate::bench::bench_cmd(&args),
        Command::RtHost(args) => crate::rt_host::rt_host_cmd(&args),
        Command::Sweep(args) => crate::sweep::sweep_cmd(&args),
        Command::Firmware(args) => crate::firmware_cmd::firmware_cmd(&args),
        Command::Doctor => {
            crate::say!("{}", crate::doctor::report().trim_end());
            Ok(())
        }
        Command::Controller(args) => controller_cmd(&args),
    }
}

fn run_cmd(args: &RunArgs) -> Result<(), HilError> {
    run_with(args, true)
}

fn run_with(args: &RunArgs, spawn_controllers: bool) -> Result<(), HilError> {
    let cfg = args.build()?;
    let opts = RunOptions {
        out: args.out.clone(),
        progress: !args.quiet && std::io::stderr().is_terminal(),
        spawn_controllers,
        controller_exe: None,
    };
    let outcome = run::run(&cfg, &opts)?;
    print_summary(&outcome.summary, &opts);
    crate::views::after_run(&opts.out);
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
    crate::transport::qemu::write_figures(out, &s["firmware"])?;
    writeln!(out, "logs in {}", opts.out.display())
}

fn controller_cmd(args: &ControllerArgs) -> Result<(), HilError> {
    let cfg = args.common.build()?;
    let n = u8::try_from(cfg.legs.len()).unwrap_or(u8::MAX);
    let legs = crate::host::parse_legs(&args.legs, n).map_err(HilError::BadInput)?;
    let link_err =
        |e: LinkError| HilError::RunFailed(format!("transport {}: {e}", cfg.run.transport.name()));
    let mut port: Box<dyn Port> = match &cfg.run.transport {
        TransportKind::Serial(path) => {
            let mut link = SerialLink::open(path, 1_000_000).map_err(link_err)?;
            link.set_busy_poll(crate::run::busy_poll(&cfg));
            Box::new(link)
        }
        TransportKind::Can(iface) => Box::new(CanLink::open(iface).map_err(link_err)?),
        other => {
            return Err(HilError::BadInput(format!(
                "--transport {}: `hil controller` serves a bus: serial:PATH or can:IFACE",
                other.name()
            )))
        }
    };
    let mut host = ControllerHost::new(&legs, crate::run::node_settings(&cfg));
    let realtime = cfg.run.mode == crate::config::Mode::Realtime;
    let _pin = crate::rt::Pin::to(cfg.run.cpu.filter(|_| realtime))?;
    let _nice = crate::rt::Nice::set(if realtime { cfg.run.nice } else { 0 })?;
    let sched = match cfg.run.mode {
        crate::config::Mode::Realtime => crate::rt::enter(cfg.run.rt_priority, "hil controller"),
        crate::config::Mode::Lockstep => crate::rt::Sched::Normal("lockstep".into()),
    };
    let cpus = crate::affinity::get(0).map_or("?".into(), |c| crate::affinity::list(&c));
    eprintln!(
        "hil controller: legs {:?} on {} ({}, nice {}, CPUs {cpus})",
        legs,
        cfg.run.transport.name(),
        sched.json(),
        if realtime { cfg.run.nice } else { 0 },
    );
    let end = serve(
        port.as_mut(),
        &mut host,
        Duration::from_secs(30),
        Duration::from_secs_f64(cfg.run.lockstep_timeout_s.max(1.0) * 2.0),
    )?;
    eprintln!("hil controller: stopped: {end:?}");
    Ok(())
}

fn pade_cmd(a: &PadeArgs) -> Result<(), HilError> {
    let t = controller::pade::pade(a.alpha, a.order)
        .map_err(|e| HilError::BadInput(format!("--alpha/--order: {e}")))?;
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    crate::say!("{{\"a\": [{}], \"b\": [{}]}}", list(t.a()), list(t.b()));
    Ok(())
}
