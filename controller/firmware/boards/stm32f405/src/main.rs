//! One leg's controller on an STM32F405 over bxCAN1 (1 Mbit/s): the
//! clocks, TIM2 and bxCAN set up here, the rest `firmware_arm::can_leg`'s
//! (the CAN1 RX0 interrupt above TIM2's compare interrupt above the tick
//! work in thread mode).
#![no_std]
#![no_main]

use cortex_m::peripheral::NVIC;
use cortex_m_rt::entry;
use defmt_rtt as _;
use firmware_arm::can_leg::{Leg, Setup, TIMER_HZ};
use firmware_arm::meter::{start_cycle_counter, DwtMeter};
use firmware_core::can::CanLink;
use firmware_core::engine::Engine;
use firmware_core::filter::Filters;
use hal::pac::{self, interrupt, Interrupt};
use hal::prelude::*;
use panic_probe as _;
use static_cell::ConstStaticCell;
use stm32f4xx_hal as hal;

mod bxcan_link;
use bxcan_link::Bx;

include!(concat!(env!("OUT_DIR"), "/leg.rs"));

/// CAN bit rate [bit/s].
const BITRATE: u32 = 1_000_000;

/// What the interrupts and the tick work share.
static LEG_STATE: Leg<Bx> = Leg::new();
/// The node, const-initialised (in .bss, never built on the stack); `main` takes it.
static ENGINE: ConstStaticCell<Engine<DwtMeter, 1>> = ConstStaticCell::new(Engine::new());

firmware_arm::stm32_tim2!(hal::pac);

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

    let _tim2 = hal::timer::Timer::new(dp.TIM2, &mut rcc);
    let psc = rcc.clocks.timclk1().raw() / TIMER_HZ - 1;
    Tim2::start(psc);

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
    let free = cfg!(feature = "free-running");
    firmware_core::info!(
        "board stm32f405: leg {}, bxCAN1 {} bit/s, {} filter entries, {} ticks",
        LEG,
        BITRATE,
        bxcan_link::entries(LEG),
        if free { "free-running" } else { "lockstep" }
    );
    let setup = Setup {
        leg: LEG,
        link,
        bitrate: BITRATE,
        free,
    };
    LEG_STATE.run(ENGINE.take(), setup, &Tim2, || {
        // SAFETY: the handlers touch only LEG_STATE, which is set; no
        // critical section relies on these lines being masked.
        unsafe {
            cp.NVIC.set_priority(Interrupt::CAN1_RX0, 0x00);
            cp.NVIC.set_priority(Interrupt::TIM2, 0x10);
            NVIC::unmask(Interrupt::CAN1_RX0);
            if free {
                Tim2::listen();
                NVIC::unmask(Interrupt::TIM2);
            }
        }
    })
}

#[interrupt]
fn CAN1_RX0() {
    // bxCAN's FIFO-pending interrupt clears itself as the FIFO empties.
    LEG_STATE.on_rx(&Tim2, |_| {});
}

#[interrupt]
fn TIM2() {
    LEG_STATE.on_timer(&Tim2);
}
