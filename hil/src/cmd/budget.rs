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
    if let Some(d) = &cfg.bus.settings.dbc {
        let hz = cfg.control_rate_hz();
        crate::say!(
            "dbc: {} frames per cycle ({} sent by the plant, {} commands), {} bits in the worst case; at {hz} Hz on one bus of {} bit/s: {:.1} % load (limit {:.0} %)",
            d.frames_per_cycle(),
            d.map.sends.len(),
            d.map.receives.len(),
            d.bits_per_cycle(),
            cfg.bus.bitrate_bps,
            100.0 * d.load(hz, cfg.bus.bitrate_bps),
            100.0 * protocol::budget::LOAD_LIMIT
        );
        return Ok(());
    }
    if cfg.bus.profile.name != hil_engine::bus::PROFILES[0].name {
        return actuators(&cfg);
    }
    let (plan, given) = match &cfg.run.transport {
        TransportKind::Can(ifaces) => (BusPlan::new(ifaces, n).map_err(HilError::BadInput)?, true),
        _ => (BusPlan::default_for(cfg.bus.profile.traffic, n), false),
    };
    let plan = plan.at_bitrate(cfg.bus.bitrate_bps);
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

/// An actuator profile's budget: the master's cycle (the run's tick) and,
/// bus by bus, the joints and their load: a command and a reply per joint
/// and cycle. Without a `can:` transport the layout is one bus.
fn actuators(cfg: &hil_engine::config::RunConfig) -> Result<(), HilError> {
    let n = cfg.legs.len() as u8;
    let ids = cfg.bus.settings.node_ids(cfg.bus.profile.name);
    let traffic = cfg.bus.profile.traffic.with_ids(ids);
    let plan = match &cfg.run.transport {
        TransportKind::Can(ifaces) => BusPlan::new(ifaces, n)
            .map_err(HilError::BadInput)?
            .carrying(traffic),
        _ => BusPlan::default_for(traffic, n),
    }
    .at_bitrate(cfg.bus.bitrate_bps);
    let cycle = cfg.control_rate_hz();
    let per_joint = if traffic.profile == hil_engine::bus::cia402::PROFILE.name {
        format!(
            "RPDO1 and TPDO1 (the default PDOs: 4 and 6 data bytes), {} bits worst case, and one SYNC a cycle",
            protocol::canopen::JOINT_BITS_PER_CYCLE
        )
    } else {
        format!(
            "a command and a reply, {} bits worst case (8 and 6 data bytes)",
            protocol::mit::JOINT_BITS_PER_CYCLE
        )
    };
    crate::say!(
        "profile {}: master cycle {cycle} Hz ({}), {} plant steps per cycle; per joint and cycle {per_joint}, stuffing and interframe space included",
        traffic.profile,
        if cfg.bus.cycle_hz == 0.0 {
            "bus.cycle_hz = 0: the fastest that keeps every bus under the limit"
        } else {
            "bus.cycle_hz"
        },
        cfg.steps_per_tick(),
    );
    crate::say!(
        "layout: {} joint(s) of {n} leg(s) over {} bus(es) ({})",
        2 * usize::from(n),
        plan.ifaces.len(),
        match &cfg.run.transport {
            TransportKind::Can(_) => cfg.run.transport.name(),
            _ => "one bus; --transport can:IF1,IF2,... for another".to_string(),
        }
    );
    for ((iface, legs), load) in plan.ifaces.iter().zip(&plan.legs).zip(plan.loads(cycle)) {
        let joints: Vec<String> = legs
            .iter()
            .flat_map(|&l| [2 * usize::from(l) - 2, 2 * usize::from(l) - 1])
            .map(|j| ids.id(j).to_string())
            .collect();
        crate::say!(
            "  bus {iface}: legs {}, joints {}, {:.1} % load ({:.1} kbit/s of {} kbit/s, limit {:.0} %): {}",
            leg_list(legs),
            joints.join(","),
            load * 100.0,
            load * f64::from(plan.bitrate_bps) / 1000.0,
            plan.bitrate_bps / 1000,
            protocol::budget::LOAD_LIMIT * 100.0,
            if load < protocol::budget::LOAD_LIMIT { "OK" } else { "OVER" }
        );
    }
    Ok(())
}
