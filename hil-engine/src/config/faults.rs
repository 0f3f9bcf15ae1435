//! The `[faults]` section: fault injection, all off by default.

use super::section::Section;
use crate::error::ConfigError;
use crate::faults::{FaultConfig, LinkFaults};
use toml::Table;

fn link(s: &mut Section, dir: &str) -> Result<LinkFaults, ConfigError> {
    macro_rules! key {
        ($name:literal) => {
            match dir {
                "down" => concat!("down_", $name),
                _ => concat!("up_", $name),
            }
        };
    }
    Ok(LinkFaults {
        loss: s.number(key!("loss"))?,
        burst_enter: s.number(key!("burst_enter"))?,
        burst_exit: s.number(key!("burst_exit"))?,
        delay_ticks: s.integer(key!("delay_ticks"))? as u32,
        duplicate: s.number(key!("duplicate"))?,
        reorder: s.number(key!("reorder"))?,
        corrupt: s.number(key!("corrupt"))?,
    })
}

/// Reads `[faults]` (all off by default). `n_legs` bounds leg numbers, `rate` converts seconds to ticks.
pub fn parse(doc: &Table, n_legs: usize, rate: f64) -> Result<FaultConfig, ConfigError> {
    let mut s = Section::open(doc, "faults")?;
    let n = n_legs as i64;
    let seed = s.integer("seed")? as u64;
    let down = link(&mut s, "down")?;
    let up = link(&mut s, "up")?;
    let ticks = |x: f64| (x * rate).round() as u32;
    let legs_raw = s.text("legs")?;
    let legs = if legs_raw == "all" {
        Vec::new()
    } else {
        crate::host::parse_legs(&legs_raw, n as u8)
            .map_err(|e| ConfigError::value("faults.legs", format!("{legs_raw:?}"), e))?
    };
    let leg = |s: &mut Section, key: &'static str| -> Result<i64, ConfigError> {
        let l = s.integer(key)?;
        if l > n {
            return Err(ConfigError::value(
                format!("faults.{key}"),
                l,
                format!("0 (none) or a leg in 1..={n}"),
            ));
        }
        Ok(l)
    };
    let silence_leg = leg(&mut s, "silence_leg")?;
    let silence_from = s.number("silence_from_s")?;
    let silence_for = s.number("silence_duration_s")?;
    let reset_leg = leg(&mut s, "reset_leg")?;
    let reset_at = s.number("reset_at_s")?;
    let stall_from = s.number("stall_from_s")?;
    let stall_for = s.number("stall_duration_s")?;
    s.finish()?;
    let window = |leg: i64, from: f64, dur: f64, what: &str| -> Result<_, ConfigError> {
        match (leg, dur > 0.0) {
            (0, false) => Ok(None),
            (0, true) => Err(ConfigError::conflict(
                format!("faults.{what}_leg"),
                format!("faults.{what}_duration_s = {dur} needs the leg (1..={n})"),
            )),
            (_, false) => Err(ConfigError::conflict(
                format!("faults.{what}_duration_s"),
                format!("faults.{what}_leg = {leg} needs a duration > 0"),
            )),
            (l, true) => Ok(Some((l as u8, ticks(from), ticks(from + dur)))),
        }
    };
    Ok(FaultConfig {
        seed,
        down,
        up,
        legs,
        silence: window(silence_leg, silence_from, silence_for, "silence")?,
        reset: (reset_leg > 0).then(|| (reset_leg as u8, ticks(reset_at))),
        stall: (stall_for > 0.0).then(|| (ticks(stall_from), ticks(stall_from + stall_for))),
        period_s: 1.0 / rate,
    })
}
