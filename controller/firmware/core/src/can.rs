//! The CAN frame link: a CAN controller behind the `embedded-can` traits
//! (`embedded_can::nb::Can`), its acceptance filters from the identifier
//! plan, a receive queue the RX interrupt fills and the tick work empties,
//! and a transmit backlog for replies that find every mailbox busy.
//!
//! Division of work on a board (every call is short, so the link can sit in
//! a critical-section mutex shared by the RX interrupt and the tick work):
//! - the RX interrupt (highest priority) calls [`CanLink::on_rx_interrupt`]
//!   with the timer's count: every frame waiting in the controller's FIFO
//!   moves to the queue, stamped, and the tick frame's arrival (and the
//!   plant's Clock tick) is noted for the free-running schedule
//!   ([`on_rx_interrupt_free_running`] does both);
//! - the tick work pops frames ([`CanLink::pop`]), hands them to the
//!   engine, and sends the replies ([`CanLink::send`]): [`serve`] in
//!   lockstep; [`serve_held`] and [`run_tick`] when a timer ticks;
//! - the TX-empty interrupt (or the next tick) calls [`CanLink::flush`].

use crate::engine::Engine;
use crate::filter::{is_plant_clock, is_tick_frame, AcceptanceFilters, FilterError, Filters};
use crate::meter::Meter;
use crate::tick::{FreeRunning, Lockstep, TickStart};
use embedded_can::nb::Can;
use embedded_can::{Error as _, ErrorKind, StandardId};
use protocol::Function;
use protocol::{CanFrame, Message};

/// Frames the receive queue holds (a tick brings two per leg: tick frame
/// and sensor frame; the configuration burst brings 24 per leg).
pub const RX_QUEUE: usize = 64;
/// Replies the transmit backlog holds (a tick sends at most four per leg).
pub const TX_BACKLOG: usize = 32;
/// Most frames one RX interrupt takes from the controller (its FIFO holds
/// three on bxCAN and FDCAN; a bound keeps a stuck controller from
/// holding the interrupt forever).
pub const RX_DRAIN_MAX: usize = 16;

/// A received frame and when it arrived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Received {
    /// The frame.
    pub frame: CanFrame,
    /// The timer's count when the RX interrupt took it.
    pub at: u32,
}

/// A tick frame's arrival, for the free-running schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickFrame {
    /// The timer's count when the RX interrupt took it.
    pub at: u32,
    /// Its SYNC counter (the plant's tick mod 240, plus 1).
    pub counter: u8,
}

/// Counters of the link (saturating).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkCounters {
    /// Frames moved into the receive queue.
    pub received: u32,
    /// Frames sent (handed to a mailbox).
    pub sent: u32,
    /// Frames the software filter refused (not ours, extended, remote):
    /// the hardware filter should have; nonzero means it does not.
    pub refused: u32,
    /// Frames lost because the receive queue was full.
    pub rx_queue_full: u32,
    /// Overruns the controller reported (its FIFO was full: the RX
    /// interrupt came too late).
    pub hw_overruns: u32,
    /// Other receive or transmit errors the controller reported.
    pub errors: u32,
    /// Replies lost because the transmit backlog was full.
    pub tx_dropped: u32,
    /// Most frames waiting in the receive queue at once.
    pub rx_queue_peak: u32,
}

/// A CAN controller `C` as the engine's link.
pub struct CanLink<C: Can> {
    can: C,
    filters: Filters,
    rx: heapless::Deque<Received, RX_QUEUE>,
    tx: heapless::Deque<CanFrame, TX_BACKLOG>,
    tick_frame: Option<TickFrame>,
    plant_tick: Option<u32>,
    /// Counters so far.
    pub counters: LinkCounters,
}

impl<C: Can + AcceptanceFilters> CanLink<C> {
    /// Programs `can`'s acceptance filters for `legs` and makes the link.
    pub fn new(mut can: C, legs: &[u8]) -> Result<Self, FilterError> {
        let filters = Filters::for_legs(legs)?;
        can.set_filters(filters.entries())?;
        Ok(Self::unfiltered(can, filters))
    }
}

impl<C: Can> CanLink<C> {
    /// A link whose controller's filters were set by the caller (or that
    /// has none): `filters` is applied in software only.
    pub fn unfiltered(can: C, filters: Filters) -> Self {
        Self {
            can,
            filters,
            rx: heapless::Deque::new(),
            tx: heapless::Deque::new(),
            tick_frame: None,
            plant_tick: None,
            counters: LinkCounters::default(),
        }
    }

    /// The controller.
    pub fn controller(&mut self) -> &mut C {
        &mut self.can
    }

    /// The filters in force.
    pub fn filters(&self) -> &Filters {
        &self.filters
    }

    /// The RX interrupt's body: moves every waiting frame into the queue,
    /// stamped `now`; returns how many arrived. Notes the tick frame's
    /// arrival for [`CanLink::take_tick_frame`].
    pub fn on_rx_interrupt(&mut self, now: u32) -> usize {
        let mut n = 0;
        for _ in 0..RX_DRAIN_MAX {
            match self.can.receive() {
                Ok(f) => {
                    let Ok(frame) = CanFrame::from_frame(&f) else {
                        self.counters.refused = self.counters.refused.saturating_add(1);
                        continue;
                    };
                    // The protocol's identifiers are standard ones.
                    if frame.is_extended() || !self.filters.passes(frame.raw_id()) {
                        self.counters.refused = self.counters.refused.saturating_add(1);
                        continue;
                    }
                    if is_tick_frame(frame.raw_id()) {
                        if let Ok(Message::Sync(s)) = Message::parse(&frame) {
                            self.tick_frame = Some(TickFrame {
                                at: now,
                                counter: s.counter,
                            });
                        }
                    } else if is_plant_clock(frame.raw_id()) {
                        if let Ok(Message::Clock(c)) = Message::parse(&frame) {
                            self.plant_tick = Some(c.tick);
                        }
                    }
                    if self.rx.push_back(Received { frame, at: now }).is_err() {
                        self.counters.rx_queue_full = self.counters.rx_queue_full.saturating_add(1);
                        continue;
                    }
                    n += 1;
                    self.counters.received = self.counters.received.saturating_add(1);
                    self.counters.rx_queue_peak =
                        self.counters.rx_queue_peak.max(self.rx.len() as u32);
                }
                Err(nb::Error::WouldBlock) => break,
                Err(nb::Error::Other(e)) => {
                    if e.kind() == ErrorKind::Overrun {
                        self.counters.hw_overruns = self.counters.hw_overruns.saturating_add(1);
                    } else {
                        self.counters.errors = self.counters.errors.saturating_add(1);
                    }
                }
            }
        }
        n
    }

    /// The oldest received frame.
    #[inline]
    pub fn pop(&mut self) -> Option<Received> {
        self.rx.pop_front()
    }

    /// True when no received frame waits.
    pub fn rx_empty(&self) -> bool {
        self.rx.is_empty()
    }

    /// The last tick frame's arrival (once per arrival).
    pub fn take_tick_frame(&mut self) -> Option<TickFrame> {
        self.tick_frame.take()
    }

    /// The tick of the plant's last Clock frame (once per arrival).
    pub fn take_plant_tick(&mut self) -> Option<u32> {
        self.plant_tick.take()
    }

    /// Queues `frame` for transmission and sends what the mailboxes take.
    pub fn send(&mut self, frame: CanFrame) {
        if self.tx.push_back(frame).is_err() {
            self.counters.tx_dropped = self.counters.tx_dropped.saturating_add(1);
        }
        self.flush();
    }

    /// Frames waiting for a free mailbox.
    pub fn tx_backlog(&self) -> usize {
        self.tx.len()
    }

    /// Hands waiting replies to the controller until its mailboxes are full.
    /// A lower-priority frame the controller gives back to make room
    /// (bxCAN does) goes to the back of the backlog.
    pub fn flush(&mut self) {
        while let Some(&f) = self.tx.front() {
            let Some(hw) = to_hw::<C::Frame>(&f) else {
                self.tx.pop_front();
                self.counters.errors = self.counters.errors.saturating_add(1);
                continue;
            };
            match self.can.transmit(&hw) {
                Ok(displaced) => {
                    self.tx.pop_front();
                    self.counters.sent = self.counters.sent.saturating_add(1);
                    if let Some(d) = displaced {
                        self.counters.sent = self.counters.sent.saturating_sub(1);
                        match CanFrame::from_frame(&d) {
                            Ok(back) if self.tx.push_back(back).is_ok() => {}
                            _ => {
                                self.counters.tx_dropped =
                                    self.counters.tx_dropped.saturating_add(1)
                            }
                        }
                    }
                }
                Err(nb::Error::WouldBlock) => break,
                Err(nb::Error::Other(_)) => {
                    self.tx.pop_front();
                    self.counters.errors = self.counters.errors.saturating_add(1);
                }
            }
        }
    }
}

/// Our frame as the controller's frame type.
fn to_hw<F: embedded_can::Frame>(f: &CanFrame) -> Option<F> {
    F::new(StandardId::new(f.raw_id())?, f.payload())
}

/// Access to a [`CanLink`] that the RX interrupt shares: on a board a
/// critical section around each call, on the host the link itself.
pub trait SharedLink {
    /// The controller type.
    type Can: Can;
    /// Runs `f` on the link (inside a critical section on a board).
    fn with<R>(&mut self, f: impl FnOnce(&mut CanLink<Self::Can>) -> R) -> R;
}

impl<C: Can> SharedLink for CanLink<C> {
    type Can = C;
    fn with<R>(&mut self, f: impl FnOnce(&mut CanLink<C>) -> R) -> R {
        f(self)
    }
}

/// The tick work over a CAN link: hands every queued frame to `engine`,
/// in arrival order, and sends each reply at once. With `lockstep`, a tick
/// frame starts a tick and the first command frame sent after it ends it
/// (its time from `now`). Returns the frames handled. Each link access is
/// one short call, so the RX interrupt is held off for microseconds, never
/// for a controller tick.
pub fn serve<L: SharedLink, M: Meter, const LEGS: usize>(
    engine: &mut Engine<M, LEGS>,
    link: &mut L,
    mut lockstep: Option<&mut Lockstep>,
    now: &mut impl FnMut() -> u32,
) -> usize {
    let mut n = 0;
    while let Some(r) = link.with(|l| l.pop()) {
        n += 1;
        if let Some(ls) = lockstep.as_deref_mut() {
            if crate::filter::is_tick_frame(r.frame.raw_id()) {
                ls.on_tick_frame(r.at);
            }
        }
        let mut answered = false;
        engine.on_frame(&r.frame, &mut |reply| {
            answered |=
                protocol::id::unpack(reply.raw_id()).is_ok_and(|(f, _)| f == Function::Command);
            link.with(|l| l.send(reply));
        });
        if answered {
            if let Some(ls) = lockstep.as_deref_mut() {
                ls.on_answer(now());
            }
        }
    }
    link.with(|l| l.flush());
    n
}

/// The RX interrupt's body in free-running mode: [`CanLink::on_rx_interrupt`],
/// then the schedule learns the plant's tick and is aligned by a tick frame.
/// Returns the time of the next tick when it changed (the timer's new compare value).
pub fn on_rx_interrupt_free_running<C: Can>(
    link: &mut CanLink<C>,
    schedule: &mut FreeRunning,
    now: u32,
) -> Option<u32> {
    link.on_rx_interrupt(now);
    if let Some(tick) = link.take_plant_tick() {
        schedule.on_clock(tick);
    }
    link.take_tick_frame()
        .map(|t| schedule.on_tick_frame(t.at, t.counter))
}

/// The free-running tick work's first half: hands every queued frame to
/// `engine` without ticking (a sensor frame's sample is held for its tick)
/// and sends any reply (configuration acknowledgements). Returns the frames handled.
pub fn serve_held<L: SharedLink, M: Meter, const LEGS: usize>(
    engine: &mut Engine<M, LEGS>,
    link: &mut L,
) -> usize {
    let mut n = 0;
    while let Some(r) = link.with(|l| l.pop()) {
        n += 1;
        engine.on_frame_held(&r.frame, &mut |reply| link.with(|l| l.send(reply)));
    }
    link.with(|l| l.flush());
    n
}

/// The free-running tick work of the tick the timer started: every frame
/// that came first is handed over ([`serve_held`]), then every node runs
/// tick `start.tick` and its replies go out.
pub fn run_tick<L: SharedLink, M: Meter, const LEGS: usize>(
    engine: &mut Engine<M, LEGS>,
    link: &mut L,
    start: TickStart,
) {
    serve_held(engine, link);
    engine.tick_at(start.tick, &mut |reply| link.with(|l| l.send(reply)));
    link.with(|l| l.flush());
}
