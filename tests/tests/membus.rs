//! The portable firmware core over the CAN frame link, in the loop: the 3 s
//! default walk with the leg controllers as `firmware_core` devices on an
//! in-memory `embedded-can` bus (hardware acceptance filters from the
//! identifier plan, three-frame receive FIFOs, three transmit mailboxes,
//! arbitration by identifier) gives the same ticks.csv as the in-process
//! run, byte for byte.
//!
//! The plant's end of the bus is a `hil_engine::transport::Port`; after every
//! frame on the bus each device's RX interrupt runs (it moves the frame
//! from the controller's FIFO to its queue), then its tick work (frames to
//! the engine, replies to the mailboxes), as on a board where both take
//! far less than one frame time.
//!
//! The free-running firmware walks the same: six one-leg devices, each on
//! a bus of its own (the wiring `protocol::budget` asks for), tick from a
//! simulated 2 kHz timer their tick frames align, on a virtual clock where
//! the plant starts tick k at 1 ms + k 500 us and every frame takes its
//! worst-case time at 1 Mbit/s; every tick's frames come before the tick
//! starts, so the ticks.csv is again the in-process one.
//! Its run has the layout of `--transport can:fcan0,...,fcan5`: bus.log
//! names each frame's bus, and can-utils' `log2long` (canplayer's parser)
//! reads every line back.

use controller::node::NodeSettings;
use embedded_can::nb::Can as _;
use firmware_core::can::{
    on_rx_interrupt_free_running, run_tick, serve, serve_held, CanLink, LinkCounters,
};
use firmware_core::engine::Engine;
use firmware_core::filter::Filters;
use firmware_core::membus::{MemBus, MemCan};
use firmware_core::meter::NoMeter;
use firmware_core::tick::{frame_time, FreeRunConfig, FreeRunning, Lockstep, TickStats};
use hil_engine::transport::{Link, LinkError, LinkStats, Port, PortInfo};
use protocol::CanFrame;
use protocol::Function;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::Instant;

/// A lockstep answer is due in time for the command frame to end before
/// the next tick frame: 500 us - 115 us [us].
const DEADLINE_US: u32 = 385;

/// One controller board on the bus: an engine for its legs, its CAN link.
struct Device {
    engine: Engine<NoMeter, 6>,
    link: CanLink<MemCan>,
    lockstep: Lockstep,
}

/// What the devices counted, read after the run.
#[derive(Default, Debug)]
struct Seen {
    links: Vec<LinkCounters>,
    ticks: Vec<TickStats>,
    overruns: Vec<u64>,
    filters_match: Vec<bool>,
    controller_ticks: Vec<u32>,
    missed: Vec<u32>,
}

/// The plant's end of the in-memory bus.
struct MemBusPort {
    bus: MemBus,
    plant: MemCan,
    devices: Vec<Device>,
    /// A virtual clock for the RX timestamps [us]: each frame advances it
    /// by its worst-case time at 1 Mbit/s.
    now: u32,
    stats: LinkStats,
    seen: Rc<RefCell<Seen>>,
}

impl MemBusPort {
    /// Devices for `groups` of legs (one group per controller board).
    fn new(groups: &[&[u8]], seen: Rc<RefCell<Seen>>) -> Self {
        let bus = MemBus::new();
        // The plant's socket queues a whole tick (and the configuration burst).
        let plant = bus.attach(4096, 4096, 0);
        let devices = groups
            .iter()
            .map(|legs| {
                let mut engine = Engine::new();
                engine.boot(legs, NodeSettings::default()).unwrap();
                // bxCAN and FDCAN: a 3-frame FIFO, 3 mailboxes, 28 filter entries.
                let link = CanLink::new(bus.attach(3, 3, 28), legs).unwrap();
                Device {
                    engine,
                    link,
                    lockstep: Lockstep::new(DEADLINE_US),
                }
            })
            .collect();
        Self {
            bus,
            plant,
            devices,
            now: 0,
            stats: LinkStats::default(),
            seen,
        }
    }

    /// Moves frames until every mailbox is empty.
    fn settle(&mut self) {
        while let Some((_, f)) = self.bus.step() {
            let function = protocol::id::unpack(f.raw_id()).map_or(Function::Sensor, |(f, _)| f);
            self.now = self
                .now
                .wrapping_add(frame_time(function, 1_000_000, 1_000_000));
            let now = self.now;
            for d in &mut self.devices {
                d.link.on_rx_interrupt(now);
                serve(
                    &mut d.engine,
                    &mut d.link,
                    Some(&mut d.lockstep),
                    &mut || now + 20,
                );
            }
        }
    }
}

impl Port for MemBusPort {
    fn send(&mut self, _tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        for f in frames {
            self.plant
                .transmit(f)
                .map_err(|e| LinkError::Io(format!("plant transmit: {e:?}")))?;
            self.stats.frames_out += 1;
            self.stats.bytes_out += u64::from(f.len());
        }
        self.settle();
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        while let Ok(f) = self.plant.receive() {
            self.stats.frames_in += 1;
            self.stats.bytes_in += u64::from(f.len());
            out.push(f);
        }
        Ok(())
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "membus0",
            stats: self.stats,
            quiescent: self.bus.idle() && self.plant.rx_pending() == 0,
            withheld_commands: 0,
        }
    }
}

impl Drop for MemBusPort {
    fn drop(&mut self) {
        let mut s = self.seen.borrow_mut();
        for d in &mut self.devices {
            let legs: Vec<u8> = d.engine.nodes().iter().map(|n| n.leg()).collect();
            let want = Filters::for_legs(&legs).unwrap();
            s.filters_match
                .push(d.link.controller().filters().as_deref() == Some(want.entries()));
            s.overruns.push(d.link.controller().overruns());
            s.links.push(d.link.counters);
            s.ticks.push(d.lockstep.stats);
            s.controller_ticks
                .extend(d.engine.nodes().iter().map(|n| n.counters().ticks));
        }
    }
}

/// One free-running one-leg device on its own bus with the plant.
struct FreeDevice {
    bus: MemBus,
    plant: MemCan,
    engine: Engine<NoMeter, 1>,
    link: CanLink<MemCan>,
    schedule: FreeRunning,
}

/// The plant's end of six buses, one per leg, each with a free-running device.
struct FreeBusPort {
    devices: Vec<FreeDevice>,
    /// The virtual clock [us].
    now: u32,
    stats: LinkStats,
    seen: Rc<RefCell<Seen>>,
}

impl FreeBusPort {
    fn new(seen: Rc<RefCell<Seen>>) -> Self {
        let cfg = FreeRunConfig::for_bus(1_000_000, 2000, 1_000_000);
        let devices = (1..=6u8)
            .map(|leg| {
                let bus = MemBus::new();
                let plant = bus.attach(4096, 4096, 0);
                let mut engine = Engine::new();
                engine.boot(&[leg], NodeSettings::default()).unwrap();
                let link = CanLink::new(bus.attach(3, 3, 28), &[leg]).unwrap();
                FreeDevice {
                    bus,
                    plant,
                    engine,
                    link,
                    schedule: FreeRunning::new(cfg, 0),
                }
            })
            .collect();
        Self {
            devices,
            now: 0,
            stats: LinkStats::default(),
            seen,
        }
    }
}

impl FreeDevice {
    /// The timer's ticks due by `until`: each runs its tick's work.
    fn timer_until(&mut self, until: u32) {
        while self.schedule.next() <= until {
            let at = self.schedule.next();
            if let Some(start) = self.schedule.on_timer(at) {
                run_tick(&mut self.engine, &mut self.link, start);
                while self.bus.step().is_some() {}
                self.schedule.on_work_done(at + 30);
            }
        }
    }
}

impl Port for FreeBusPort {
    fn send(&mut self, tick: u32, frames: &[CanFrame]) -> Result<(), LinkError> {
        // The plant's tick starts on time unless the bus is still busy.
        let start = self.now.max(1000 + 500 * tick);
        let mut end = start;
        for d in &mut self.devices {
            let leg = d.engine.nodes()[0].leg();
            let mut t = start;
            for f in frames {
                let Ok((function, node)) = protocol::id::unpack(f.raw_id()) else {
                    continue;
                };
                if node != protocol::PLANT && node != leg {
                    continue;
                }
                d.plant
                    .transmit(f)
                    .map_err(|e| LinkError::Io(format!("plant transmit: {e:?}")))?;
                self.stats.frames_out += 1;
                self.stats.bytes_out += u64::from(f.len());
                t += frame_time(function, 1_000_000, 1_000_000);
                // The timer may fire while the frame is on the bus.
                d.timer_until(t - 1);
                d.bus.step();
                on_rx_interrupt_free_running(&mut d.link, &mut d.schedule, t);
                serve_held(&mut d.engine, &mut d.link);
                while d.bus.step().is_some() {}
            }
            // Every tick of this slot runs before the next slot's frames.
            d.timer_until(start + 499);
            end = end.max(t);
        }
        self.now = end.max(start + 500);
        Ok(())
    }

    fn recv(&mut self, _deadline: Instant, out: &mut Vec<CanFrame>) -> Result<(), LinkError> {
        for d in &mut self.devices {
            while let Ok(f) = d.plant.receive() {
                self.stats.frames_in += 1;
                self.stats.bytes_in += u64::from(f.len());
                out.push(f);
            }
        }
        Ok(())
    }

    fn info(&self) -> PortInfo<'_> {
        PortInfo {
            iface: "membus-free0..5",
            stats: self.stats,
            quiescent: self
                .devices
                .iter()
                .all(|d| d.bus.idle() && d.plant.rx_pending() == 0),
            withheld_commands: 0,
        }
    }
}

impl Drop for FreeBusPort {
    fn drop(&mut self) {
        let mut s = self.seen.borrow_mut();
        for d in &mut self.devices {
            s.links.push(d.link.counters);
            s.ticks.push(d.schedule.stats);
            s.controller_ticks
                .extend(d.engine.nodes().iter().map(|n| n.counters().ticks));
            s.missed
                .extend(d.engine.nodes().iter().map(|n| n.counters().missed));
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&p);
    p
}

fn opts(out: &Path) -> hil_engine::run::RunOptions {
    hil_engine::run::RunOptions {
        force: false,
        phases: false,
        extra_logs: Vec::new(),
        bus_profile: None,
        out: out.to_path_buf(),
        progress: None,
        spawn_controllers: true,
        controller_exe: None,
        stop: None,
        notify: None,
    }
}

/// The default walk in-process, and over the bus with `groups`; returns both summaries.
fn walk(groups: &[&[u8]], name: &str) -> (Summary, Summary, Seen) {
    let groups: Vec<Vec<u8>> = groups.iter().map(|g| g.to_vec()).collect();
    walk_over(name, None, &move |seen| {
        let g: Vec<&[u8]> = groups.iter().map(|g| g.as_slice()).collect();
        Box::new(MemBusPort::new(&g, seen))
    })
}

/// The default walk in-process, and over the port `make` makes (with
/// `run.transport = transport`, if given: the bus layout bus.log follows).
fn walk_over(
    name: &str,
    transport: Option<&str>,
    make: &dyn Fn(Rc<RefCell<Seen>>) -> Box<dyn Port>,
) -> (Summary, Summary, Seen) {
    let cfg = hil_engine::config::build(toml::Table::new()).expect("default config");
    let mut doc = toml::Table::new();
    if let Some(t) = transport {
        let mut run = toml::Table::new();
        run.insert("transport".into(), toml::Value::String(t.into()));
        doc.insert("run".into(), toml::Value::Table(run));
    }
    let bus_cfg = hil_engine::config::build(doc).expect("the layout's config");
    let inproc = scratch(&format!("{name}-inproc"));
    let h = hil_engine::run::run(&cfg, &opts(&inproc)).expect("in-process run");
    assert!(h.failure.is_none(), "{:?}", h.failure);
    let bus = scratch(&format!("{name}-membus"));
    let seen = Rc::new(RefCell::new(Seen::default()));
    let s2 = seen.clone();
    let b = hil_engine::run::run_over(&bus_cfg, &opts(&bus), &mut |_, _| {
        Ok(Link::of(make(s2.clone())))
    })
    .expect("membus run");
    drop(s2);
    assert!(b.failure.is_none(), "{:?}", b.failure);
    let same = std::fs::read(inproc.join("ticks.csv")).unwrap()
        == std::fs::read(bus.join("ticks.csv")).unwrap();
    assert!(
        same,
        "ticks.csv over the in-memory CAN bus differs from in-process"
    );
    let seen = Rc::try_unwrap(seen)
        .expect("the port was dropped")
        .into_inner();
    (summary(&h.summary), summary(&b.summary), seen)
}

/// The summary fields the tests compare.
#[derive(Debug, PartialEq)]
struct Summary {
    status: String,
    ticks: u64,
    sha: String,
}

fn summary(v: &hil_engine::summary::Summary) -> Summary {
    Summary {
        status: v.status.name().into(),
        ticks: u64::from(v.ticks),
        sha: v.log_sha256.clone(),
    }
}

#[test]
fn six_one_leg_boards_on_one_bus_walk_as_in_process() {
    let (h, b, seen) = walk(&[&[1], &[2], &[3], &[4], &[5], &[6]], "membus-six");
    assert_eq!(h.status, "completed");
    assert_eq!(b, h, "same status, ticks and log_sha256");
    eprintln!(
        "ticks.csv sha256 over the in-memory CAN bus and in-process: {}",
        b.sha
    );
    assert_eq!(b.ticks, 6000);
    assert_eq!(seen.links.len(), 6);
    for (i, c) in seen.links.iter().enumerate() {
        // The hardware filters kept every other leg's frames out, nothing was lost.
        assert_eq!(
            (
                c.refused,
                c.hw_overruns,
                c.rx_queue_full,
                c.tx_dropped,
                c.errors
            ),
            (0, 0, 0, 0, 0),
            "board {i}: {c:?}"
        );
        // Its own frames only: the Config frames and their commit, then a
        // tick frame and a sensor frame a tick.
        assert_eq!(
            c.received,
            protocol::params::PARAM_COUNT as u32 + 1 + 2 * 6000,
            "board {i}"
        );
        assert!(seen.filters_match[i]);
        assert_eq!(seen.overruns[i], 0);
        assert_eq!(seen.ticks[i].ticks, 6000);
    }
    // Six legs share one bus here (a layout `--transport can:` refuses: the
    // budget, protocol::budget, gives each leg its own bus at 1 Mbit/s):
    // gives each leg its own: leg 1 answers in time, leg 6's sensor frame
    // comes after five sensor and five command frames, past the deadline.
    assert_eq!(seen.ticks[0].late, 0, "{:?}", seen.ticks[0]);
    assert_eq!(seen.ticks[5].late, 6000, "{:?}", seen.ticks[5]);
    assert_eq!(seen.controller_ticks, vec![6000; 6]);
}

#[test]
fn one_board_serving_six_legs_walks_as_in_process() {
    let (h, b, seen) = walk(&[&[1, 2, 3, 4, 5, 6]], "membus-one");
    assert_eq!(b, h);
    let c = seen.links[0];
    assert_eq!(
        (c.refused, c.hw_overruns, c.rx_queue_full),
        (0, 0, 0),
        "{c:?}"
    );
    assert_eq!(seen.controller_ticks, vec![6000; 6]);
}

#[test]
fn free_running_boards_one_bus_per_leg_walk_as_in_process() {
    // The layout of `--transport can:fcan0,...,fcan5`: one bus per leg.
    let ifaces = "fcan0,fcan1,fcan2,fcan3,fcan4,fcan5";
    let (h, b, seen) = walk_over("membus-free", Some(&format!("can:{ifaces}")), &|seen| {
        Box::new(FreeBusPort::new(seen))
    });
    assert_eq!(b, h, "same status, ticks and log_sha256");
    assert_eq!(b.ticks, 6000);
    // bus.log names each frame's bus: a leg's frames on its own, the
    // plant's Sync on all six.
    let log = std::fs::read_to_string(
        Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("membus-free-membus")
            .join("bus.log"),
    )
    .unwrap();
    let mut syncs = [0usize; 6];
    for line in log.lines() {
        let mut f = line.split_whitespace();
        let (_, iface, frame) = (f.next().unwrap(), f.next().unwrap(), f.next().unwrap());
        let bus = ifaces.split(',').position(|i| i == iface);
        let bus = bus.unwrap_or_else(|| panic!("interface {iface:?}: {line}"));
        let id = u16::from_str_radix(frame.split('#').next().unwrap(), 16).unwrap();
        match protocol::id::unpack(id) {
            Ok((Function::Sync, _)) => syncs[bus] += 1,
            Ok((_, leg)) => assert_eq!(usize::from(leg), bus + 1, "{line}"),
            Err(_) => panic!("{line}"),
        }
    }
    assert_eq!(syncs, [6000; 6]);
    // can-utils reads it as canplayer does (the same line parser): every
    // line, with its interface, identifier and length.
    let log2long = testkit::program(
        &["log2long"],
        "can-utils",
        "to read bus.log as canplayer does",
    );
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("membus-free-membus/bus.log");
    let out = std::process::Command::new(log2long)
        .stdin(std::fs::File::open(&path).unwrap())
        .output()
        .expect("log2long runs");
    assert!(out.status.success());
    let long = String::from_utf8_lossy(&out.stdout);
    assert_eq!(long.lines().count(), log.lines().count());
    for (ours, theirs) in log.lines().zip(long.lines()) {
        let mut o = ours.split_whitespace();
        let (t, iface, frame) = (o.next().unwrap(), o.next().unwrap(), o.next().unwrap());
        let (id, data) = frame.split_once('#').unwrap();
        let want = [t, iface, id, &format!("[{}]", data.len() / 2)];
        let got: Vec<&str> = theirs.split_whitespace().take(4).collect();
        assert_eq!(got, want, "{ours} -> {theirs}");
    }
    for (i, t) in seen.ticks.iter().enumerate() {
        // Every tick ran from the timer, numbered by the schedule, with its
        // sample there in time; one alignment at the first tick frame.
        assert_eq!(
            (t.ticks, t.late_frames, t.overruns, t.late, t.resyncs),
            (6000, 0, 0, 0, 1),
            "leg {}: {t:?}",
            i + 1
        );
    }
    assert_eq!(seen.controller_ticks, vec![6000; 6]);
    assert_eq!(seen.missed, vec![0; 6]);
}
