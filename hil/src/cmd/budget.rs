//! `hil budget`: the CAN bus-load budget of the chosen layout.

use super::args::ConfigArgs;
use hil_engine::transport::layout::{leg_list, BusPlan};
use hil_engine::transport::TransportKind;
use hil_engine::HilError;

/// Prints the budget: one bus in detail, then every bus of the layout
/// (`--transport can:IF1,IF2,...`; without a `can:` transport, the layout
/// of one bus per leg) with its legs and load. A layout over the load
/// limit is refused when the configuration is built, naming the bus.
pub fn run(args: &ConfigArgs) -> Result<(), HilError> {
    let cfg = args.build()?;
    let n = cfg.legs.len() as u8;
    let (plan, given) = match &cfg.run.transport {
        TransportKind::Can(ifaces) => (BusPlan::new(ifaces, n).map_err(HilError::BadInput)?, true),
        _ => {
            let ifaces: Vec<String> = (0..n).map(|i| format!("can{i}")).collect();
            (BusPlan::new(&ifaces, n).map_err(HilError::BadInput)?, false)
        }
    };
    let budgets = plan.budgets();
    let busiest = budgets
        .iter()
        .max_by(|a, b| a.load.total_cmp(&b.load))
        .expect("a layout has a bus");
    crate::say!("{busiest}");
    crate::say!(
        "layout: {} leg(s) over {} bus(es){}; the identifier plan addresses at most {} legs",
        n,
        plan.ifaces.len(),
        if given {
            format!(" ({})", cfg.run.transport.name())
        } else {
            " (one bus per leg; --transport can:IF1,IF2,... for another)".to_string()
        },
        protocol::MAX_LEGS
    );
    for ((iface, legs), b) in plan.ifaces.iter().zip(&plan.legs).zip(&budgets) {
        crate::say!(
            "  bus {iface}: legs {}, {:.1} % load ({:.1} kbit/s of {} kbit/s, limit {:.0} %): {}",
            leg_list(legs),
            b.load * 100.0,
            b.bits_per_s / 1000.0,
            b.layout.bitrate_bps / 1000,
            protocol::budget::LOAD_LIMIT * 100.0,
            if b.ok() { "OK" } else { "OVER" }
        );
    }
    Ok(())
}
