//! `hil controller --legs 1-6`: the leg controllers (the host build of the
//! firmware) on one end of a bus, for a plant started elsewhere.

use super::args::ConfigArgs;
use hil_engine::run::{Event, Notify};
use hil_engine::serve_controllers;
use hil_engine::HilError;
use std::sync::Arc;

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
    let legs = hil_engine::parse_legs(&args.legs, n).map_err(HilError::BadInput)?;
    let notify: Notify = Arc::new(|e| {
        if let Event::ControllersServing {
            legs,
            transport,
            scheduling,
            refusal,
            nice,
            cpus,
        } = e
        {
            if let Some(r) = refusal {
                eprintln!("hil controller: {r}");
            }
            eprintln!(
                "hil controller: legs {legs:?} on {transport} ({scheduling}, nice {nice}, CPUs {cpus})"
            );
        }
    });
    let end = serve_controllers(&cfg, &legs, Some(&notify))?;
    eprintln!("hil controller: done: {end}");
    Ok(())
}
