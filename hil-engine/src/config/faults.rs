//! The `[faults]` section: fault injection, all off by default.

use super::section::Section;
use crate::error::HilError;
use crate::faults::{FaultConfig, LinkFaults};
use toml::Table;

fn link(s: &mut Section, dir: &str) -> Result<LinkFaults, HilError> {
    macro_rules! key {
        ($name:literal) => {
            match dir {
                "down" => concat!("down_", $name),
                _ => concat!("up_", $name),
            }
        };
    }
    Ok(LinkFaults {
        loss: s.number(key!("loss"), 0.0, 0.0, 1.0, false)?,
        burst_enter: s.number(key!("burst_enter"), 0.0, 0.0, 1.0, false)?,
        burst_exit: s.number(key!("burst_exit"), 0.5, 0.0, 1.0, true)?,
        delay_ticks: s.integer(key!("delay_ticks"), 0, 0, 10_000)? as u32,
        duplicate: s.number(key!("duplicate"), 0.0, 0.0, 1.0, false)?,
        reorder: s.number(key!("reorder"), 0.0, 0.0, 1.0, false)?,
        corrupt: s.number(key!("corrupt"), 0.0, 0.0, 1.0, false)?,
    })
}

/// Reads `[faults]` (all off by default). `n_legs` bounds leg numbers, `rate` converts seconds to ticks.
pub fn parse(doc: &Table, n_legs: usize, rate: f64) -> Result<FaultConfig, HilError> {
    let mut s = Section::open(doc, "faults")?;
    let n = n_legs as i64;
    let seed = s.integer("seed", 1, 0, i64::MAX)? as u64;
    let down = link(&mut s, "down")?;
    let up = link(&mut s, "up")?;
    let ticks = |x: f64| (x * rate).round() as u32;
    let legs_raw = s.string("legs", "all")?;
    let legs = if legs_raw == "all" {
        Vec::new()
    } else {
        crate::host::parse_legs(&legs_raw, n as u8)
            .map_err(|e| HilError::BadInput(format!("faults.legs: {e}")))?
    };
    let silence_leg = s.integer("silence_leg", 0, 0, n)?;
    let silence_from = s.number("silence_from_s", 0.0, 0.0, 1e6, false)?;
    let silence_for = s.number("silence_duration_s", 0.0, 0.0, 1e6, false)?;
    let reset_leg = s.integer("reset_leg", 0, 0, n)?;
    let reset_at = s.number("reset_at_s", 0.0, 0.0, 1e6, false)?;
    let stall_from = s.number("stall_from_s", 0.0, 0.0, 1e6, false)?;
    let stall_for = s.number("stall_duration_s", 0.0, 0.0, 1e6, false)?;
    s.finish()?;
    let window = |leg: i64, from: f64, dur: f64, what: &str| -> Result<_, HilError> {
        match (leg, dur > 0.0) {
            (0, false) => Ok(None),
            (0, true) => Err(HilError::BadInput(format!(
                "faults.{what}_duration_s = {dur}: set faults.{what}_leg to the leg (1..={n})"
            ))),
            (_, false) => Err(HilError::BadInput(format!(
                "faults.{what}_leg = {leg}: set faults.{what}_duration_s > 0"
            ))),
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
