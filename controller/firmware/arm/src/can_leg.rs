//! One leg's controller on a CAN board (the STM32 boards): the runtime
//! between the CAN RX interrupt, the tick timer's compare interrupt and the
//! tick work in thread mode. A board brings its clocks, its CAN peripheral
//! (a `firmware_core::can` controller) and its 32-bit microsecond timer
//! ([`Timer`]); it binds its two interrupts by name to [`Leg::on_rx`] and
//! [`Leg::on_timer`] and hands `main` to [`Leg::run`].
//!
//! Priorities (plain interrupts, NVIC): the RX interrupt (highest) moves
//! each frame from the hardware FIFO into the link's queue, stamped with
//! the timer's count; in free-running mode the compare interrupt (below
//! it) starts the ticks; the tick work (frames to the engine, replies to
//! the mailboxes) runs in thread mode, below both. So a frame is never lost
//! while a controller tick computes, and every shared access is one short
//! critical section. Plain interrupts rather than RTIC or embassy: two
//! handlers and one queue need no framework, and the tick path stays free
//! of executors (its cost is what the profile measures).

use core::cell::{Cell, RefCell};
use critical_section::Mutex;
use embedded_can::nb::Can;
use firmware_core::can::{
    on_rx_interrupt_free_running, run_tick, serve, serve_held, CanLink, SharedLink,
};
use firmware_core::engine::Engine;
use firmware_core::meter::{Calibration, Meter};
use firmware_core::tick::{FreeRunConfig, FreeRunning, Lockstep, TickStart};

/// Control rate f_sc [Hz].
pub const TICK_HZ: u32 = 2000;
/// The tick timer's rate [Hz]: one count per microsecond.
pub const TIMER_HZ: u32 = 1_000_000;
/// Ticks between two report log lines (2 s).
const REPORT_TICKS: u32 = 4000;

/// The board's free-running 32-bit microsecond timer with one compare.
pub trait Timer {
    /// The count now [us].
    fn micros(&self) -> u32;
    /// Sets the compare to `at` [us] (called inside a critical section).
    fn compare_at(&self, at: u32);
    /// Clears the compare's interrupt flag (in its interrupt).
    fn clear_compare(&self);
}

/// What a board serves: its leg over its link.
pub struct Setup<C: Can> {
    /// The leg (1-based).
    pub leg: u8,
    /// The CAN link, its filters set.
    pub link: CanLink<C>,
    /// The bus's bit rate [bit/s].
    pub bitrate: u32,
    /// Ticks from the timer (free-running), else one per tick frame (lockstep).
    pub free: bool,
}

/// The state the interrupts and the tick work share, each behind a
/// critical section: a board's `static` beside its engine's.
pub struct Leg<C: Can> {
    link: Mutex<RefCell<Option<CanLink<C>>>>,
    /// The free-running schedule (none: lockstep).
    ticker: Mutex<RefCell<Option<FreeRunning>>>,
    /// A tick the timer started that the tick work has not taken yet.
    due: Mutex<Cell<Option<TickStart>>>,
}

impl<C: Can> Default for Leg<C> {
    fn default() -> Self {
        Self::new()
    }
}

impl<C: Can> Leg<C> {
    /// Nothing set: the link comes with [`Leg::run`].
    pub const fn new() -> Self {
        Self {
            link: Mutex::new(RefCell::new(None)),
            ticker: Mutex::new(RefCell::new(None)),
            due: Mutex::new(Cell::new(None)),
        }
    }
}

/// The link through a critical section.
struct Shared<'a, C: Can>(&'a Leg<C>);

impl<C: Can> SharedLink for Shared<'_, C> {
    type Can = C;
    fn with<R>(&mut self, f: impl FnOnce(&mut CanLink<C>) -> R) -> R {
        critical_section::with(|cs| match self.0.link.borrow_ref_mut(cs).as_mut() {
            Some(l) => f(l),
            None => panic!("the CAN link is used before boot"),
        })
    }
}

impl<C: Can> Leg<C> {
    /// The RX interrupt's work at `now` [us]: `acknowledge` first (a
    /// controller whose flag does not clear itself), then drain the FIFO.
    pub fn on_rx(&self, timer: &impl Timer, acknowledge: impl FnOnce(&mut C)) {
        let now = timer.micros();
        critical_section::with(|cs| {
            let mut link = self.link.borrow_ref_mut(cs);
            let Some(link) = link.as_mut() else { return };
            acknowledge(link.controller());
            match self.ticker.borrow_ref_mut(cs).as_mut() {
                Some(t) => {
                    if let Some(next) = on_rx_interrupt_free_running(link, t, now) {
                        timer.compare_at(next);
                    }
                }
                None => {
                    link.on_rx_interrupt(now);
                }
            }
        });
    }

    /// The compare interrupt's work: the tick it starts, and the next compare.
    pub fn on_timer(&self, timer: &impl Timer) {
        let now = timer.micros();
        timer.clear_compare();
        critical_section::with(|cs| {
            if let Some(t) = self.ticker.borrow_ref_mut(cs).as_mut() {
                // Before the first tick frame there is no tick number: no tick.
                if let Some(start) = t.on_timer(now) {
                    self.due.borrow(cs).set(Some(start));
                }
                timer.compare_at(t.next());
            }
        });
    }

    /// Boots the leg of `setup` on `engine` and serves it for ever.
    /// `unmask` enables the board's two interrupts, once the shared state
    /// is set. Inlined into the board's `main`, whose frame holds the link
    /// until it moves into the shared state (one frame, not two, on the
    /// stack under the tick work).
    #[inline(always)]
    pub fn run<M: Meter, const N: usize>(
        &self,
        engine: &mut Engine<M, N>,
        setup: Setup<C>,
        timer: &impl Timer,
        unmask: impl FnOnce(),
    ) -> ! {
        let Setup {
            leg,
            link,
            bitrate,
            free,
        } = setup;
        if engine.boot(&[leg], Default::default()).is_err() {
            panic!("leg {} is not a leg node", leg);
        }
        let schedule = FreeRunConfig::for_bus(TIMER_HZ, TICK_HZ, bitrate);
        critical_section::with(|cs| {
            self.link.borrow_ref_mut(cs).replace(link);
            if free {
                let fr = FreeRunning::new(schedule, timer.micros());
                timer.compare_at(fr.next());
                self.ticker.borrow_ref_mut(cs).replace(fr);
            }
        });
        unmask();
        // Lockstep: the answer is due in time to end before the next tick frame.
        let mut lockstep = Lockstep::new(schedule.period.saturating_sub(
            firmware_core::tick::frame_time(protocol::Function::Command, TIMER_HZ, bitrate),
        ));
        let mut micros = || timer.micros();
        let mut next_report = REPORT_TICKS;
        loop {
            if free {
                // The tick the timer started, numbered by the schedule:
                // frames that came first go to the node (samples held),
                // then the tick runs.
                if let Some(start) = critical_section::with(|cs| self.due.borrow(cs).take()) {
                    run_tick(engine, &mut Shared(self), start);
                    let done = timer.micros();
                    critical_section::with(|cs| {
                        if let Some(t) = self.ticker.borrow_ref_mut(cs).as_mut() {
                            t.on_work_done(done);
                        }
                    });
                } else {
                    serve_held(engine, &mut Shared(self));
                }
            } else {
                serve(engine, &mut Shared(self), Some(&mut lockstep), &mut micros);
            }
            let ticks = engine.nodes().first().map_or(0, |n| n.counters().ticks);
            if ticks >= next_report {
                next_report = ticks.saturating_add(REPORT_TICKS);
                firmware_core::report::log_engine(engine, &Calibration::UNIT);
                Shared(self).with(|l| firmware_core::report::log_can(&l.counters));
                let stats = if free {
                    critical_section::with(|cs| self.ticker.borrow_ref(cs).map(|t| t.stats))
                } else {
                    Some(lockstep.stats)
                };
                if let Some(s) = stats {
                    firmware_core::report::log_ticks(&s);
                }
            }
            // Sleep with interrupts masked so one arriving between the
            // check and WFI still wakes us.
            critical_section::with(|cs| {
                let idle = self
                    .link
                    .borrow_ref(cs)
                    .as_ref()
                    .is_none_or(|l| l.rx_empty())
                    && self.due.borrow(cs).get().is_none();
                if idle {
                    cortex_m::asm::wfi();
                }
            });
        }
    }
}

/// `struct Tim2`, the [`Timer`] of an STM32's TIM2 (32-bit, the same
/// registers on the F4 and G4 families) from the chip's `pac`, and
/// `Tim2::start(psc)`, which sets it free-running at 1 MHz from its clock
/// divided by `psc + 1`.
#[macro_export]
macro_rules! stm32_tim2 {
    ($pac:path) => {
        /// TIM2, free-running at 1 MHz; CC1 schedules free-running ticks.
        struct Tim2;

        impl Tim2 {
            /// Sets TIM2 free-running from its enabled and reset state.
            fn start(psc: u32) {
                use $pac as pac;
                // SAFETY: TIM2 was just enabled and reset by the HAL's
                // `Timer::new`, which the caller owns; these are its
                // configuration writes, before any interrupt.
                unsafe {
                    let t = &*pac::TIM2::ptr();
                    t.psc().write(|w| w.bits(psc));
                    t.arr().write(|w| w.bits(u32::MAX));
                    t.egr().write(|w| w.bits(1));
                    t.cr1().write(|w| w.bits(1));
                }
            }

            /// Enables the compare interrupt (CC1IE).
            fn listen() {
                use $pac as pac;
                // SAFETY: DIER is written once, at boot, before TIM2's
                // interrupt is unmasked.
                unsafe { (*pac::TIM2::ptr()).dier().write(|w| w.bits(1 << 1)) };
            }
        }

        impl $crate::can_leg::Timer for Tim2 {
            fn micros(&self) -> u32 {
                use $pac as pac;
                // SAFETY: a read of TIM2's counter register, which has no
                // side effect; only CNT (read) and CCR1/SR (written by this
                // type) are used after boot.
                unsafe { (*pac::TIM2::ptr()).cnt().read().bits() }
            }

            fn compare_at(&self, at: u32) {
                use $pac as pac;
                // SAFETY: CCR1 is written only here, inside a critical
                // section (from the RX or TIM2 interrupt, or at boot before
                // interrupts are unmasked).
                unsafe { (*pac::TIM2::ptr()).ccr1().write(|w| w.bits(at)) };
            }

            fn clear_compare(&self) {
                use $pac as pac;
                // SAFETY: clears CC1IF in TIM2's status register
                // (write-0-to-clear of that one bit); only the TIM2
                // interrupt calls this.
                unsafe { (*pac::TIM2::ptr()).sr().write(|w| w.bits(!(1 << 1))) };
            }
        }
    };
}
