//! Fault injection: a [`Port`] wrapper that loses, delays, duplicates,
//! reorders and corrupts frames, silences a leg for an interval, resets a
//! controller and stalls the plant, deterministically from a seed.
//!
//! Directions: `down` is plant -> controllers (Sync, Sensor, Config),
//! `up` is controllers -> plant (Command, Status, Heartbeat, ConfigAck).
//! Every decision is drawn from one xorshift generator in frame order, so a
//! lockstep run with faults is as reproducible as one without.
//!
//! Faults act from the walk's first Sync (tick 0) on: the configuration
//! exchange before it is not disturbed (a re-configuration after a reset,
//! during the walk, is).
//!
//! Corruption: a CAN controller drops a frame whose CRC fails, so on every
//! transport a corrupted frame is dropped and counted as `corrupt`. (On the
//! serial link, the protocol's CRC-32C catches corrupted bytes the same way:
//! see `protocol::serial` and its tests.)

use crate::config::RunConfig;
use crate::error::HilError;
use crate::section::Section;
use crate::transport::{LinkError, LinkStats, Port};
use protocol::CanFrame;
use std::collections::VecDeque;
use std::time::Instant;
use toml::Table;

/// Faults of one direction.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkFaults {
    /// Independent loss probability per frame.
    pub loss: f64,
    /// Gilbert-Elliott burst loss: probability per frame of entering the bad state.
    pub burst_enter: f64,
    /// Probability per frame of leaving the bad state (every frame is lost in it).
    pub burst_exit: f64,
    /// Every frame is delivered this many ticks late.
    pub delay_ticks: u32,
    /// Probability that a frame is delivered twice.
    pub duplicate: f64,
    /// Probability that a frame swaps places with the next one.
    pub reorder: f64,
    /// Probability that a frame is corrupted (and so dropped by the receiver's CRC check).
    pub corrupt: f64,
}

impl LinkFaults {
    fn active(&self) -> bool {
        self.loss > 0.0
            || self.burst_enter > 0.0
            || self.delay_ticks > 0
            || self.duplicate > 0.0
            || self.reorder > 0.0
            || self.corrupt > 0.0
    }
}

/// The `[faults]` section, validated. Times are in control ticks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultConfig {
    /// Seed of the generator.
    pub seed: u64,
    /// Plant -> controllers.
    pub down: LinkFaults,
    /// Controllers -> plant.
    pub up: LinkFaults,
    /// Legs the link faults apply to (empty: all).
    pub legs: Vec<u8>,
    /// A leg whose frames (both directions) are dropped from tick `.1` to tick `.2` (exclusive).
    pub silence: Option<(u8, u32, u32)>,
    /// A leg whose controller is reset (power-cycled) at a tick.
    pub reset: Option<(u8, u32)>,
    /// The plant stalls at tick `.0` for as long as ticks `.0...1` take in real
    /// time: it sends nothing and does not advance, then carries on.
    pub stall: Option<(u32, u32)>,
    /// The control period [s] (to turn tick counts into wall time).
    pub period_s: f64,
}

impl FaultConfig {
    /// True when any fault is configured.
    pub fn active(&self) -> bool {
        self.down.active()
            || self.up.active()
            || self.silence.is_some()
            || self.reset.is_some()
            || self.stall.is_some()
    }
}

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

/// One injected fault, with the tick it happened in.
#[derive(Debug, Clone, PartialEq)]
pub struct Injected {
    /// Control tick.
    pub tick: u32,
    /// `loss`, `burst`, `delay`, `duplicate`, `reorder`, `corrupt`, `silence`, `reset`, `stall`.
    pub kind: &'static str,
    /// `down`, `up` or `-`.
    pub direction: &'static str,
    /// The leg concerned (0: the plant / all).
    pub leg: u8,
    /// The frame's identifier, if a frame.
    pub id: Option<u16>,
}

/// xorshift64*: small, fast, and the same everywhere.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
    fn hit(&mut self, p: f64) -> bool {
        p > 0.0 && self.unit() < p
    }
}

/// The node a frame belongs to (its sender or addressee), 0 for the plant's broadcasts.
fn node_of(f: &CanFrame) -> u8 {
    protocol::id::unpack(f.raw_id()).map_or(0, |(_, n)| n)
}

/// The port with faults injected between the plant and the transport.
pub struct FaultyPort {
    inner: Box<dyn Port>,
    cfg: FaultConfig,
    rng: Rng,
    bad: [bool; 2],
    tick: u32,
    delayed: [VecDeque<(u32, CanFrame)>; 2],
    scratch: Vec<CanFrame>,
    /// Every fault injected so far.
    pub injected: Vec<Injected>,
    reset_done: bool,
    stall_done: bool,
    /// Faults act from the walk's first Sync on; the configuration before it passes untouched.
    armed: bool,
}

impl FaultyPort {
    /// Wraps `inner`.
    pub fn new(inner: Box<dyn Port>, cfg: FaultConfig) -> Self {
        let rng = Rng::new(cfg.seed);
        Self {
            inner,
            cfg,
            rng,
            bad: [false; 2],
            tick: 0,
            delayed: [VecDeque::new(), VecDeque::new()],
            scratch: Vec::new(),
            injected: Vec::new(),
            reset_done: false,
            stall_done: false,
            armed: false,
        }
    }

    fn note(&mut self, kind: &'static str, dir: usize, f: Option<&CanFrame>) {
        self.injected.push(Injected {
            tick: self.tick,
            kind,
            direction: ["down", "up"][dir],
            leg: f.map_or(0, node_of),
            id: f.map(CanFrame::raw_id),
        });
    }

    fn targets(&self, f: &CanFrame) -> bool {
        let n = node_of(f);
        self.cfg.legs.is_empty() || n == 0 || self.cfg.legs.contains(&n)
    }

    fn silenced(&self, f: &CanFrame) -> bool {
        self.cfg.silence.is_some_and(|(leg, a, b)| {
            let n = node_of(f);
            n == leg && (a..b).contains(&self.tick) && !matches!(f.raw_id() >> 7, 0)
        })
    }

    /// Applies one direction's faults to `frames`; survivors go to `out` in order.
    fn filter(&mut self, dir: usize, frames: &[CanFrame], out: &mut Vec<CanFrame>) {
        let lf = if dir == 0 { self.cfg.down } else { self.cfg.up };
        let mut i = 0;
        while i < frames.len() {
            let f = frames[i];
            i += 1;
            if self.silenced(&f) {
                self.note("silence", dir, Some(&f));
                continue;
            }
            if !self.targets(&f) {
                out.push(f);
                continue;
            }
            if self.bad[dir] {
                if self.rng.hit(lf.burst_exit) {
                    self.bad[dir] = false;
                }
            } else if self.rng.hit(lf.burst_enter) {
                self.bad[dir] = true;
            }
            if self.bad[dir] {
                self.note("burst", dir, Some(&f));
                continue;
            }
            if self.rng.hit(lf.loss) {
                self.note("loss", dir, Some(&f));
                continue;
            }
            if self.rng.hit(lf.corrupt) {
                self.note("corrupt", dir, Some(&f));
                continue;
            }
            if lf.delay_ticks > 0 {
                self.note("delay", dir, Some(&f));
                self.delayed[dir].push_back((self.tick + lf.delay_ticks, f));
                continue;
            }
            if i < frames.len() && self.rng.hit(lf.reorder) {
                self.note("reorder", dir, Some(&f));
                out.push(frames[i]);
                out.push(f);
                i += 1;
                continue;
            }
            out.push(f);
            if self.rng.hit(lf.duplicate) {
                self.note("duplicate", dir, Some(&f));
                out.push(f);
            }
        }
    }

    fn release(&mut self, dir: usize, out: &mut Vec<CanFrame>) {
        while let Some(&(at, f)) = self.delayed[dir].front() {
            if at > self.tick {
                break;
            }
            self.delayed[dir].pop_front();
            out.push(f);
        }
    }
}

impl Port for FaultyPort {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        self.tick = tick;
        self.armed |= frames.iter().any(|f| f.raw_id() == 0);
        if !self.armed {
            return self.inner.send(tick, frames);
        }
        if let Some((leg, at)) = self.cfg.reset {
            if !self.reset_done && tick >= at && tick > 0 {
                self.reset_done = true;
                self.injected.push(Injected {
                    tick,
                    kind: "reset",
                    direction: "-",
                    leg,
                    id: None,
                });
                self.inner.reset_node(leg)?;
            }
        }
        if let Some((a, b)) = self.cfg.stall {
            if !self.stall_done && tick >= a {
                self.stall_done = true;
                self.injected.push(Injected {
                    tick,
                    kind: "stall",
                    direction: "-",
                    leg: 0,
                    id: None,
                });
                std::thread::sleep(std::time::Duration::from_secs_f64(
                    f64::from(b - a) * self.cfg.period_s,
                ));
            }
        }
        let mut out = std::mem::take(&mut self.scratch);
        out.clear();
        self.release(0, &mut out);
        self.filter(0, frames, &mut out);
        let r = self.inner.send(tick, &out);
        self.scratch = out;
        r
    }

    fn recv(&mut self, deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        if !self.armed {
            return self.inner.recv(deadline, out);
        }
        let mut fresh = Vec::new();
        self.inner.recv(deadline, &mut fresh)?;
        self.release(1, out);
        self.filter(1, &fresh, out);
        Ok(())
    }

    fn iface(&self) -> &str {
        self.inner.iface()
    }

    fn stats(&self) -> LinkStats {
        self.inner.stats()
    }

    fn reset_node(&mut self, leg: u8) -> Result<(), LinkError> {
        self.inner.reset_node(leg)
    }

    fn quiescent(&self) -> bool {
        // Delayed frames are due in a later tick, never in this one.
        self.inner.quiescent()
    }

    fn injected_faults(&self) -> Vec<Injected> {
        self.injected.clone()
    }

    fn firmware(&mut self) -> Option<Result<crate::transport::firmware::FirmwareFigures, String>> {
        self.inner.firmware()
    }
}

/// Counts of injected faults by kind, for the summary.
pub fn counts(injected: &[Injected]) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for i in injected {
        let e = m.entry(i.kind.to_string()).or_insert(serde_json::json!(0));
        *e = serde_json::json!(e.as_u64().unwrap_or(0) + 1);
    }
    serde_json::Value::Object(m)
}

/// Writes `faults.csv`: one row per injected fault (`rate` = control rate, for `t`).
pub fn write_csv(path: &std::path::Path, injected: &[Injected], rate: f64) -> Result<(), HilError> {
    let mut s = String::from("tick,t,kind,direction,leg,id\n");
    for i in injected {
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            i.tick,
            f64::from(i.tick) / rate,
            i.kind,
            i.direction,
            i.leg,
            i.id.map_or(String::new(), |id| format!("{id:03X}"))
        ));
    }
    std::fs::write(path, s).map_err(|e| HilError::io(path.display().to_string(), e))
}

/// Builds the fault configuration of a run (all off when `[faults]` is absent).
pub fn of_run(cfg: &RunConfig) -> Result<FaultConfig, HilError> {
    parse(&cfg.doc, cfg.legs.len(), cfg.control_rate_hz())
}
