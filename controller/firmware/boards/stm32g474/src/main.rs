//! One leg's controller on an STM32G474 over FDCAN1 (classic CAN, 1
//! Mbit/s): the clocks, TIM2 and FDCAN set up here, the rest
//! `firmware_arm::can_leg`'s (the FDCAN RX interrupt above TIM2's compare
//! interrupt above the tick work in thread mode).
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
use hal::time::RateExtU32 as _;
use panic_probe as _;
use static_cell::ConstStaticCell;
use stm32g4xx_hal as hal;

mod fdcan_link;
use fdcan_link::Fdcan;

include!(concat!(env!("OUT_DIR"), "/leg.rs"));

/// CAN bit rate [bit/s].
const BITRATE: u32 = 1_000_000;

/// What the interrupts and the tick work share.
static LEG_STATE: Leg<Fdcan> = Leg::new();
/// The node, const-initialised (in .bss, never built on the stack); `main` takes it.
static ENGINE: ConstStaticCell<Engine<DwtMeter, 1>> = ConstStaticCell::new(Engine::new());

firmware_arm::stm32_tim2!(hal::pac);

#[entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        panic!("peripherals taken twice");
    };
    // 24 MHz HSE -> PLL 170 MHz (boost mode); FDCAN from the HSE crystal.
    let pwr = dp
        .PWR
        .constrain()
        .vos(hal::pwr::VoltageScale::Range1 { enable_boost: true })
        .freeze();
    let pll = hal::rcc::PllConfig {
        mux: hal::rcc::PllSrc::HSE(24_u32.MHz()),
        m: hal::rcc::PllMDiv::DIV_6,
        n: hal::rcc::PllNMul::MUL_85,
        r: Some(hal::rcc::PllRDiv::DIV_2),
        q: None,
        p: None,
    };
    let cfg = hal::rcc::Config::pll().pll_cfg(pll).boost(true);
    let mut rcc = dp.RCC.constrain().freeze(cfg, pwr);
    start_cycle_counter(&mut cp.DCB, &mut cp.DWT);

    let _tim2 = hal::timer::Timer::new(dp.TIM2, &rcc.clocks);
    Tim2::start(rcc.clocks.apb1_tim_clk.raw() / TIMER_HZ - 1);

    let gpioa = dp.GPIOA.split(&mut rcc);
    let rx = gpioa
        .pa11
        .into_alternate()
        .speed(hal::gpio::Speed::VeryHigh);
    let tx = gpioa
        .pa12
        .into_alternate()
        .speed(hal::gpio::Speed::VeryHigh);
    let mut can = hal::can::CanExt::fdcan(dp.FDCAN1, tx, rx, &mut rcc);
    can.set_protocol_exception_handling(false);
    can.set_frame_transmit(fdcan::config::FrameTransmissionConfig::ClassicCanOnly);
    can.set_nominal_bit_timing(fdcan_link::bit_timing_24mhz_1mbit());
    let filters = match Filters::for_legs(&[LEG]) {
        Ok(f) => f,
        Err(e) => panic!("filters for leg {}: {:?}", LEG, e),
    };
    if let Err(e) = fdcan_link::set_filters(&mut can, filters.entries()) {
        panic!("FDCAN filters: {:?}", e);
    }
    can.enable_interrupt_line(fdcan::interrupt::InterruptLine::_0, true);
    can.enable_interrupt(fdcan::interrupt::Interrupt::RxFifo0NewMsg);
    let link = CanLink::unfiltered(Fdcan::new(can.into_normal()), filters);
    let free = cfg!(feature = "free-running");
    firmware_core::info!(
        "board stm32g474: leg {}, FDCAN1 {} bit/s classic, {} filter entries, {} ticks",
        LEG,
        BITRATE,
        fdcan_link::entries(LEG),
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
            cp.NVIC.set_priority(Interrupt::FDCAN1_IT0, 0x00);
            cp.NVIC.set_priority(Interrupt::TIM2, 0x10);
            NVIC::unmask(Interrupt::FDCAN1_IT0);
            if free {
                Tim2::listen();
                NVIC::unmask(Interrupt::TIM2);
            }
        }
    })
}

#[interrupt]
fn FDCAN1_IT0() {
    // Acknowledge first, then drain: a frame that lands meanwhile raises it again.
    LEG_STATE.on_rx(&Tim2, Fdcan::acknowledge_rx);
}

#[interrupt]
fn TIM2() {
    LEG_STATE.on_timer(&Tim2);
}
