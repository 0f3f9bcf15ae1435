//! The lockstep image on mps2-an385 (see `firmware_mps2::lockstep`).
#![no_std]
#![no_main]

// The f32 routines (__aeabi_fadd ...) this soft-float image calls.
use firmware_softfloat as _;

use board_mps2_an385::MACHINE;

#[cortex_m_rt::entry]
fn main() -> ! {
    // SAFETY: called once, from the reset entry point, on the machine MACHINE describes.
    unsafe { firmware_mps2::lockstep::run(&MACHINE) }
}

#[cortex_m_rt::exception]
unsafe fn DefaultHandler(irqn: i16) {
    firmware_mps2::lockstep::on_interrupt(irqn);
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    firmware_mps2::fail(info)
}
