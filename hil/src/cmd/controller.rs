//! `hil controller --legs 1-6`: the leg controllers (the host build of the
//! firmware) on one end of a bus, for a plant started elsewhere.

use super::args::ConfigArgs;
use hil_engine::config::TransportKind;
use hil_engine::host::ControllerHost;
use hil_engine::serve::serve;
use hil_engine::transport::can::CanLink;
use hil_engine::transport::serial::SerialLink;
use hil_engine::transport::{LinkError, Port};
use hil_engine::HilError;
use std::time::Duration;

/// Flags of `hil controller`.
#[derive(Debug, clap::Args, Clone)]
pub struct Args {
    #[command(flatten)]
    pub common: ConfigArgs,
    /// Which legs this process serves, e.g. 1-6 or 1,3,5.
    #[arg(long, default_value = "1-6")]
    pub legs: String,
}

/// Serves the leg controllers on a bus until the plant goes quiet.
pub fn run(args: &Args) -> Result<(), HilError> {
    let cfg = args.common.build()?;
    let n = u8::try_from(cfg.legs.len()).unwrap_or(u8::MAX);
    let legs = hil_engine::host::parse_legs(&args.legs, n).map_err(HilError::BadInput)?;
    let link_err =
        |e: LinkError| HilError::RunFailed(format!("transport {}: {e}", cfg.run.transport.name()));
    let mut port: Box<dyn Port> = match &cfg.run.transport {
        TransportKind::Serial(path) => {
            let mut link = SerialLink::open(path, 1_000_000).map_err(link_err)?;
            link.set_busy_poll(hil_engine::run::busy_poll(&cfg));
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
    let mut host = ControllerHost::new(&legs, hil_engine::run::node_settings(&cfg));
    let realtime = cfg.run.mode == hil_engine::config::Mode::Realtime;
    let _pin = hil_engine::os::rt::Pin::to(cfg.run.cpu.filter(|_| realtime))?;
    let _nice = hil_engine::os::rt::Nice::set(if realtime { cfg.run.nice } else { 0 })?;
    let sched = match cfg.run.mode {
        hil_engine::config::Mode::Realtime => {
            hil_engine::os::rt::enter(cfg.run.rt_priority, "hil controller")
        }
        hil_engine::config::Mode::Lockstep => hil_engine::os::rt::Sched::Normal("lockstep".into()),
    };
    let cpus =
        hil_engine::os::affinity::get(0).map_or("?".into(), |c| hil_engine::os::affinity::list(&c));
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
