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

use crate::bus::traffic::Traffic;
use crate::error::HilError;
use crate::transport::inproc::InprocHandle;
use crate::transport::{LinkError, Port, PortInfo};
use protocol::CanFrame;
use std::collections::VecDeque;
use std::time::Instant;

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
    /// True when any fault of this direction is configured.
    pub fn active(&self) -> bool {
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

/// The port with faults injected between the plant and the transport: a
/// [`Port`] over another `Port` (as smoltcp's `FaultInjector` is a `Device`
/// over a `Device`).
pub struct FaultInjector<P: Port> {
    inner: P,
    /// How to power-cycle a controller (`faults.reset_leg`): only an
    /// in-process link has one.
    reset: Option<InprocHandle>,
    cfg: FaultConfig,
    rng: Rng,
    bad: [bool; 2],
    tick: u32,
    delayed: [VecDeque<(u32, CanFrame)>; 2],
    scratch: Vec<CanFrame>,
    injected: Vec<Injected>,
    withheld_commands: u64,
    /// The tick and the legs whose command was withheld in it so far.
    withheld_legs: (u32, Vec<u8>),
    traffic: Traffic,
    reset_done: bool,
    stall_done: bool,
    /// Faults act from the walk's first Sync on; the configuration before it passes untouched.
    armed: bool,
}

impl<P: Port> FaultInjector<P> {
    /// Wraps `inner`, whose frames are `traffic`'s; `reset` power-cycles a
    /// controller (needed by `faults.reset_leg`, refused without it when
    /// the reset is due).
    pub fn new(inner: P, cfg: FaultConfig, reset: Option<InprocHandle>, traffic: Traffic) -> Self {
        let rng = Rng::new(cfg.seed);
        Self {
            inner,
            reset,
            cfg,
            rng,
            bad: [false; 2],
            tick: 0,
            delayed: [VecDeque::new(), VecDeque::new()],
            scratch: Vec::new(),
            injected: Vec::new(),
            withheld_commands: 0,
            withheld_legs: (0, Vec::new()),
            traffic,
            reset_done: false,
            stall_done: false,
            armed: false,
        }
    }

    /// Every fault injected so far, in order.
    pub fn injected(&self) -> &[Injected] {
        &self.injected
    }

    /// The leg of a frame (0: none).
    fn node_of(&self, f: &CanFrame) -> u8 {
        self.traffic.leg(f).unwrap_or(0)
    }

    /// Notes a fault that takes `f` out of this tick's stream (lost,
    /// corrupted, silenced or delayed): a leg whose command (any part of
    /// it: a joint's, under an actuator profile) was withheld is counted
    /// once per tick for lockstep (see [`PortInfo::withheld_commands`]).
    fn withhold(&mut self, kind: &'static str, dir: usize, f: &CanFrame) {
        if dir == 1 && (self.traffic.is_command)(f) {
            let leg = self.node_of(f);
            if self.withheld_legs.0 != self.tick {
                self.withheld_legs = (self.tick, Vec::new());
            }
            if !self.withheld_legs.1.contains(&leg) {
                self.withheld_legs.1.push(leg);
                self.withheld_commands += 1;
            }
        }
        self.note(kind, dir, Some(f));
    }

    fn note(&mut self, kind: &'static str, dir: usize, f: Option<&CanFrame>) {
        self.injected.push(Injected {
            tick: self.tick,
            kind,
            direction: ["down", "up"][dir],
            leg: f.map_or(0, |f| self.node_of(f)),
            id: f.map(CanFrame::raw_id),
        });
    }

    fn targets(&self, f: &CanFrame) -> bool {
        let n = self.node_of(f);
        self.cfg.legs.is_empty() || n == 0 || self.cfg.legs.contains(&n)
    }

    fn silenced(&self, f: &CanFrame) -> bool {
        self.cfg.silence.is_some_and(|(leg, a, b)| {
            let n = self.node_of(f);
            n == leg && (a..b).contains(&self.tick)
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
                self.withhold("silence", dir, &f);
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
                self.withhold("burst", dir, &f);
                continue;
            }
            if self.rng.hit(lf.loss) {
                self.withhold("loss", dir, &f);
                continue;
            }
            if self.rng.hit(lf.corrupt) {
                self.withhold("corrupt", dir, &f);
                continue;
            }
            if lf.delay_ticks > 0 {
                self.withhold("delay", dir, &f);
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

impl<P: Port> Port for FaultInjector<P> {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        self.tick = tick;
        self.armed |= (self.traffic.opens_walk)(tick, frames);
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
                match &self.reset {
                    Some(r) => r.reset(leg)?,
                    None => {
                        return Err(LinkError::Unavailable(format!(
                            "faults.reset_leg = {leg}: resetting a controller needs --transport inproc (this transport cannot reach the controller)"
                        )))
                    }
                }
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

    fn info(&self) -> PortInfo<'_> {
        // Delayed frames are due in a later tick, never in this one, so the
        // inner link's promptness holds.
        PortInfo {
            withheld_commands: self.withheld_commands,
            ..self.inner.info()
        }
    }
}

/// Counts of injected faults by kind, for the summary.
pub fn counts(injected: &[Injected]) -> std::collections::BTreeMap<String, u64> {
    let mut m = std::collections::BTreeMap::new();
    for i in injected {
        *m.entry(i.kind.to_string()).or_insert(0) += 1;
    }
    m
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
