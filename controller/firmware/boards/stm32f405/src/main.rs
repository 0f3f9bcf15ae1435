//! One leg's controller on an STM32F405 over bxCAN1 (1 Mbit/s).
//!
//! Priorities (plain interrupts, NVIC): the CAN1 RX0 interrupt (priority 0,
//! the highest) moves each frame from the 3-deep hardware FIFO into the
//! link's queue, stamped with TIM2's microsecond count; in free-running mode
//! TIM2's compare interrupt (priority 1) starts the ticks; the tick work
//! (frames to the engine, replies to the mailboxes) runs in thread mode,
//! below both. So a frame is never lost while a controller tick computes,
//! and every shared access is one short critical section. Plain
//! interrupts rather than RTIC or embassy: two handlers and one queue need
//! no framework, the same structure serves the QEMU board, and the tick
//! path stays free of executors (its cost is what the profile measures).
#![no_std]
#![no_main]

use core::cell::{Cell, RefCell};
use cortex_m::peripheral::NVIC;
use cortex_m_rt::entry;
use critical_section::Mutex;
use defmt_rtt as _;
use firmware_arm::meter::{start_cycle_counter, DwtMeter};
use firmware_core::can::{
    on_rx_interrupt_free_running, run_tick, serve, serve_held, CanLink, SharedLink,
};
use firmware_core::engine::Engine;
use firmware_core::filter::Filters;
use firmware_core::meter::Calibration;
use firmware_core::tick::{FreeRunConfig, FreeRunning, Lockstep, TickStart};
use hal::pac::{self, interrupt, Interrupt};
use hal::prelude::*;
use panic_probe as _;
use stm32f4xx_hal as hal;

mod bxcan_link;
use bxcan_link::Bx;

include!(concat!(env!("OUT_DIR"), "/leg.rs"));

/// CAN bit rate [bit/s].
const BITRATE: u32 = 1_000_000;
/// Control rate f_sc [Hz].
const TICK_HZ: u32 = 2000;
/// TIM2's rate [Hz]: one count per microsecond.
const TIMER_HZ: u32 = 1_000_000;
/// Ticks between two report log lines (2 s).
const REPORT_TICKS: u32 = 4000;

/// The link, shared by the RX interrupt and the tick work.
static LINK: Mutex<RefCell<Option<CanLink<Bx>>>> = Mutex::new(RefCell::new(None));
/// The free-running schedule, shared by the RX and TIM2 interrupts.
static TICKER: Mutex<RefCell<Option<FreeRunning>>> = Mutex::new(RefCell::new(None));
/// A tick TIM2 started that the tick work has not taken yet.
static DUE: Mutex<Cell<Option<TickStart>>> = Mutex::new(Cell::new(None));
/// The node (only `main` uses it).
static mut ENGINE: Engine<DwtMeter, 1> = Engine::new();

/// The link through a critical section.
struct Shared;

impl SharedLink for Shared {
    type Can = Bx;
    fn with<R>(&mut self, f: impl FnOnce(&mut CanLink<Bx>) -> R) -> R {
        critical_section::with(|cs| match LINK.borrow_ref_mut(cs).as_mut() {
            Some(l) => f(l),
            None => panic!("the CAN link is used before boot"),
        })
    }
}

/// TIM2's count [us].
fn micros() -> u32 {
    // SAFETY: a read of TIM2's counter register, which has no side effect;
    // TIM2 is owned by `main` and only its CNT (read) and CCR1/SR (written
    // in the TIM2 interrupt and once at boot) are used.
    unsafe { (*pac::TIM2::ptr()).cnt().read().bits() }
}

/// Sets TIM2's compare to `at` [us].
fn compare_at(at: u32) {
    // SAFETY: CCR1 is written only here, inside a critical section (from
    // the RX or TIM2 interrupt, or at boot before interrupts are unmasked).
    unsafe { (*pac::TIM2::ptr()).ccr1().write(|w| w.bits(at)) };
}

#[entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        panic!("peripherals taken twice");
    };
    // 8 MHz HSE -> PLL 168 MHz; APB1 42 MHz (bxCAN's clock), its timers 84 MHz.
    let mut rcc = dp.RCC.freeze(
        hal::rcc::Config::hse(8_u32.MHz())
            .sysclk(168_u32.MHz())
            .pclk1(42_u32.MHz()),
    );
    start_cycle_counter(&mut cp.DCB, &mut cp.DWT);

    // TIM2: 32-bit, free-running at 1 MHz; CC1 schedules free-running ticks.
    let _tim2 = hal::timer::Timer::new(dp.TIM2, &mut rcc);
    let psc = rcc.clocks.timclk1().raw() / TIMER_HZ - 1;
    // SAFETY: TIM2 was just enabled and reset by `Timer::new`, which this
    // code owns; these are its configuration writes, before any interrupt.
    unsafe {
        let t = &*pac::TIM2::ptr();
        t.psc().write(|w| w.bits(psc));
        t.arr().write(|w| w.bits(u32::MAX));
        t.egr().write(|w| w.bits(1));
        t.cr1().write(|w| w.bits(1));
    }

    let gpiob = dp.GPIOB.split(&mut rcc);
    let can = dp.CAN1.can((gpiob.pb9, gpiob.pb8), &mut rcc);
    let mut can = bxcan::Can::builder(can)
        .set_bit_timing(bxcan_link::BTR_42MHZ_1MBIT)
        .leave_disabled();
    let filters = match Filters::for_legs(&[LEG]) {
        Ok(f) => f,
        Err(e) => panic!("filters for leg {}: {:?}", LEG, e),
    };
    if let Err(e) = bxcan_link::set_filters(&mut can, filters.entries()) {
        panic!("bxCAN filters: {:?}", e);
    }
    can.enable_interrupt(bxcan::Interrupt::Fifo0MessagePending);
    if nb::block!(can.enable_non_blocking()).is_err() {
        panic!("bxCAN did not start");
    }
    let link = CanLink::unfiltered(Bx::new(can), filters);

    // SAFETY: `main` runs once and never returns, so this is the only
    // reference ever made to ENGINE; no interrupt handler names it.
    let engine = unsafe { &mut *core::ptr::addr_of_mut!(ENGINE) };
    if engine.boot(&[LEG], Default::default()).is_err() {
        panic!("leg {} is not a leg node", LEG);
    }
    let free = cfg!(feature = "free-running");
    let schedule = FreeRunConfig::for_bus(TIMER_HZ, TICK_HZ, BITRATE);
    critical_section::with(|cs| {
        LINK.borrow_ref_mut(cs).replace(link);
        if free {
            let fr = FreeRunning::new(schedule, micros());
            compare_at(fr.next());
            TICKER.borrow_ref_mut(cs).replace(fr);
        }
    });
    firmware_core::info!(
        "board stm32f405: leg {}, bxCAN1 {} bit/s, {} filter entries, {} ticks",
        LEG,
        BITRATE,
        bxcan_link::entries(LEG),
        if free { "free-running" } else { "lockstep" }
    );
    // SAFETY: the handlers touch only the critical-section statics above,
    // which are set; no critical section relies on these lines being masked.
    unsafe {
        cp.NVIC.set_priority(Interrupt::CAN1_RX0, 0x00);
        cp.NVIC.set_priority(Interrupt::TIM2, 0x10);
        NVIC::unmask(Interrupt::CAN1_RX0);
        if free {
            (*pac::TIM2::ptr()).dier().write(|w| w.bits(1 << 1));
            NVIC::unmask(Interrupt::TIM2);
        }
    }

    // Lockstep: the answer is due in time to end before the next tick frame.
    let mut lockstep = Lockstep::new(schedule.period.saturating_sub(
        firmware_core::tick::frame_time(protocol::Function::Command, TIMER_HZ, BITRATE),
    ));
    let mut next_report = REPORT_TICKS;
    loop {
        if free {
            // The tick TIM2 started, numbered by the schedule: frames that
            // came first go to the node (samples held), then the tick runs.
            if let Some(start) = critical_section::with(|cs| DUE.borrow(cs).take()) {
                run_tick(engine, &mut Shared, start);
                let done = micros();
                critical_section::with(|cs| {
                    if let Some(t) = TICKER.borrow_ref_mut(cs).as_mut() {
                        t.on_work_done(done);
                    }
                });
            } else {
                serve_held(engine, &mut Shared);
            }
        } else {
            serve(engine, &mut Shared, Some(&mut lockstep), &mut micros);
        }
        let ticks = engine.nodes().first().map_or(0, |n| n.counters().ticks);
        if ticks >= next_report {
            next_report = ticks.saturating_add(REPORT_TICKS);
            firmware_core::report::log_engine(engine, &Calibration::UNIT);
            Shared.with(|l| firmware_core::report::log_can(&l.counters));
            let stats = if free {
                critical_section::with(|cs| TICKER.borrow_ref(cs).map(|t| t.stats))
            } else {
                Some(lockstep.stats)
            };
            if let Some(s) = stats {
                firmware_core::report::log_ticks(&s);
            }
        }
        // Sleep with interrupts masked so one arriving between the check and
        // WFI still wakes us.
        critical_section::with(|cs| {
            let idle = LINK.borrow_ref(cs).as_ref().is_none_or(|l| l.rx_empty())
                && DUE.borrow(cs).get().is_none();
            if idle {
                cortex_m::asm::wfi();
            }
        });
    }
}

#[interrupt]
fn CAN1_RX0() {
    let now = micros();
    critical_section::with(|cs| {
        let mut link = LINK.borrow_ref_mut(cs);
        let Some(link) = link.as_mut() else { return };
        // bxCAN's FIFO-pending interrupt clears itself as the FIFO empties.
        match TICKER.borrow_ref_mut(cs).as_mut() {
            Some(t) => {
                if let Some(next) = on_rx_interrupt_free_running(link, t, now) {
                    compare_at(next);
                }
            }
            None => {
                link.on_rx_interrupt(now);
            }
        }
    });
}

#[interrupt]
fn TIM2() {
    let now = micros();
    // SAFETY: clears CC1IF in TIM2's status register (write-0-to-clear of
    // that one bit); only this handler writes SR.
    unsafe { (*pac::TIM2::ptr()).sr().write(|w| w.bits(!(1 << 1))) };
    critical_section::with(|cs| {
        if let Some(t) = TICKER.borrow_ref_mut(cs).as_mut() {
            // Before the first tick frame there is no tick number: no tick.
            if let Some(start) = t.on_timer(now) {
                DUE.borrow(cs).set(Some(start));
            }
            compare_at(t.next());
        }
    });
}
