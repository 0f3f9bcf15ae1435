//! Real time: the same protocol paced by the wall clock at the control
//! rate. Tick k opens at `start + k T_s + slip`; commands that arrive before
//! the tick's deadline (80 % of the period after it opened, leaving the rest
//! for the plant's steps and the log) are applied; a missing command is
//! handled by the missing-command policy and counted, never waited for.
//!
//! The plant is the rig's clock. When the plant itself is late (its process
//! got no CPU: a kernel thread, hypervisor steal; or its own work of the
//! last tick ran long), opening a tick more than the slack `T_s - deadline`
//! late, that is a plant stall, not the controller's miss: the schedule
//! slips by the lateness, the controller still gets its whole window, and
//! the stall is counted and timed (`plant_stalls`, `max_stall_us`,
//! `slip_ms`; `overruns` counts the stalls longer than a whole period).
//! Without the slip, one 5 ms stall would count as ten misses of ticks sent
//! too late to be answered. A command read after its deadline (a late
//! wake-up) is logged but not applied, and counted (`late_commands`).

use super::tick::TickEngine;
use super::{link_failed, stopped, LoopEnd, Sinks};
use crate::bus::PlantNode;
use crate::config::{MissingCommand, RunConfig, Wait};
use crate::error::HilError;
use crate::log::summary::Stats;
use crate::summary::{Percentiles, Realtime};
use crate::transport::Port;
use plant::Plant;
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// Share of the control period the plant waits for commands.
pub const DEADLINE_SHARE: f64 = 0.8;

/// Waits until `when`: with `Wait::Sleep` a coarse sleep, then a short spin
/// for the last 200 us; with `Wait::Spin` a spin all the way.
fn sleep_until(when: Instant, wait: Wait) {
    loop {
        let now = Instant::now();
        if now >= when {
            return;
        }
        let left = when - now;
        if wait == Wait::Sleep && left > Duration::from_micros(300) {
            std::thread::sleep(left - Duration::from_micros(200));
        } else {
            // Spinning, but a runnable kernel worker (the PTY's) gets the
            // core (normal priority: the config refuses spin with FIFO).
            std::thread::yield_now();
        }
    }
}

/// Events listed in `realtime.events`, of each kind (the first ones).
const EVENTS_LISTED: usize = 32;

/// The first plant stalls and deadline misses of a run, with their times,
/// to lay beside a kernel trace (`perf sched record -k CLOCK_MONOTONIC`).
#[derive(Default)]
struct Events {
    stalls: Vec<Value>,
    misses: Vec<Value>,
}

impl Events {
    /// A stall of tick `k`, opened at `t` [s] after the start, `late` [s].
    fn stall(&mut self, k: u32, t: f64, late: f64) {
        if self.stalls.len() < EVENTS_LISTED {
            self.stalls
                .push(json!({"tick": k, "t_ms": t * 1e3, "late_us": late * 1e6}));
        }
    }

    /// A miss of tick `k`, decided at `t` [s], `legs` legs without a command.
    fn miss(&mut self, k: u32, t: f64, legs: usize) {
        if self.misses.len() < EVENTS_LISTED {
            self.misses
                .push(json!({"tick": k, "t_ms": t * 1e3, "legs": legs}));
        }
    }

    /// The summary's `realtime.events`: the start on `CLOCK_MONOTONIC` [s]
    /// and the first stalls and misses.
    fn json(&self, start_monotonic_s: f64) -> Value {
        json!({
            "start_monotonic_s": start_monotonic_s,
            "listed": EVENTS_LISTED,
            "stalls": self.stalls,
            "misses": self.misses,
        })
    }
}

/// Runs the walk paced by the wall clock.
#[allow(clippy::too_many_arguments)]
pub fn run_loop(
    cfg: &RunConfig,
    plant: &mut Plant,
    port: &mut dyn Port,
    node: &mut PlantNode,
    sinks: &mut Sinks,
    stats: &mut Stats,
    progress: &mut dyn FnMut(u32, Option<super::RealtimeTally>) -> bool,
) -> Result<(LoopEnd, Realtime), HilError> {
    let ticks = cfg.ticks();
    let period = Duration::from_secs_f64(1.0 / cfg.control_rate_hz());
    let wait = period.mul_f64(DEADLINE_SHARE);
    let zero = cfg.run.missing_command == MissingCommand::Zero;
    let mut eng = TickEngine::new(cfg, super::bus_plan(cfg, port, node));
    let mut latency = Vec::with_capacity(ticks as usize * cfg.legs.len());
    let mut jitter = Vec::with_capacity(ticks as usize);
    let (mut misses, mut missing_commands, mut overruns) = (0u64, 0u64, 0u64);
    let mut late_commands = 0u64;
    // Pinned first, so that the priority is asked for on the loop's CPU.
    let _pin = crate::os::rt::Pin::to(cfg.run.cpu)?;
    let _nice = crate::os::rt::Nice::set(cfg.run.nice)?;
    let cpu = crate::os::rt::Pin::json(cfg.run.cpu);
    let sched = crate::os::rt::enter(cfg.run.rt_priority);
    // Every way out of the loop, errors included, drops the priority again.
    let _restore = crate::os::rt::Restore::after(&sched);
    let machine = crate::os::rt::MachineLoad::start();
    let start = Instant::now() + Duration::from_millis(5);
    let start_monotonic = crate::os::rt::monotonic_s() + 0.005;
    let mut events = Events::default();
    let slack = period - wait;
    let (mut slip, mut stalls, mut max_stall) = (Duration::ZERO, 0u64, Duration::ZERO);
    let mut end = None;
    for k in 0..ticks {
        let mut open_at = start + period * k + slip;
        if Instant::now() > open_at + period {
            overruns += 1;
        }
        sleep_until(open_at, cfg.run.wait);
        let opened = Instant::now();
        let late = opened - open_at;
        jitter.push(late.as_secs_f64() * 1e6);
        if late > slack {
            stalls += 1;
            events.stall(k, (opened - start).as_secs_f64(), late.as_secs_f64());
            max_stall = max_stall.max(late);
            slip += late;
            open_at = opened;
        }
        let t_wall = (opened - start).as_secs_f64();
        eng.open(k, t_wall, plant, node, &mut sinks.bus)?;
        if let Err(e) = port.send(k, &eng.out) {
            end = Some(link_failed(cfg, k, e));
            break;
        }
        let sent = Instant::now();
        // A tick whose frames took long to send still polls once (a
        // non-blocking read at the deadline).
        let deadline = (open_at + wait).max(Instant::now());
        let mut polled = false;
        while !node.complete() && (!polled || Instant::now() < deadline) {
            polled = true;
            eng.got.clear();
            if let Err(e) = port.recv(deadline, &mut eng.got) {
                end = Some(link_failed(cfg, k, e));
                break;
            }
            let before = node.rec.stats.commands;
            let at = Instant::now();
            let t = (at - start).as_secs_f64();
            if at > deadline {
                // Read after the deadline (a wake-up that came late): the
                // frames are logged, but a command in them missed its tick.
                late_commands += eng.take_late(k, t, node, &mut sinks.bus)? as u64;
            } else {
                eng.take(k, t, node, &mut sinks.bus)?;
            }
            if !eng.replies.is_empty() {
                if let Err(e) = port.send(k, &eng.replies) {
                    end = Some(link_failed(cfg, k, e));
                    break;
                }
            }
            let rtt = (at - sent).as_secs_f64() * 1e6;
            for _ in before..node.rec.stats.commands {
                latency.push(rtt);
            }
        }
        if end.is_some() {
            break;
        }
        // A drive that waited in vain for an RPDO goes on without it.
        let t = (Instant::now() - start).as_secs_f64();
        if !node.complete() && eng.expire(k, t, node, &mut sinks.bus)? {
            if let Err(e) = port.send(k, &eng.replies) {
                end = Some(link_failed(cfg, k, e));
                break;
            }
        }
        if !node.complete() {
            let legs = node.missing_legs().len();
            misses += 1;
            missing_commands += legs as u64;
            events.miss(k, (Instant::now() - start).as_secs_f64(), legs);
            node.apply_missing_policy(zero);
        }
        if let Some(e) = eng.close(k, plant, node, sinks, stats)? {
            let mut e = stopped(k + 1, e);
            e.problem = eng.problem.take();
            end = Some(e);
            break;
        }
        if !progress(k + 1, Some(super::RealtimeTally { misses, stalls })) {
            end = Some(LoopEnd {
                ticks: k + 1,
                interrupted: true,
                ..LoopEnd::default()
            });
            break;
        }
    }
    let end = end.unwrap_or(LoopEnd {
        ticks,
        ..LoopEnd::default()
    });
    let report = Realtime {
        period_us: period.as_secs_f64() * 1e6,
        deadline_us: wait.as_secs_f64() * 1e6,
        round_trip_us: Percentiles::of(&mut latency),
        tick_start_jitter_us: Percentiles::of(&mut jitter),
        deadline_misses: misses,
        missing_commands,
        missing_command_policy: if zero { "zero" } else { "hold" }.into(),
        overruns,
        late_commands,
        plant_stalls: stalls,
        max_stall_us: max_stall.as_secs_f64() * 1e6,
        slip_ms: slip.as_secs_f64() * 1e3,
        events: events.json(start_monotonic),
        scheduling: sched.json(),
        cpu,
        nice: cfg.run.nice,
        machine: machine.json(),
        wait: match cfg.run.wait {
            Wait::Spin => "spin",
            Wait::Sleep => "sleep",
        }
        .into(),
    };
    Ok((end, report))
}
