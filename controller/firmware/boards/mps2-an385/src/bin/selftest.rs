//! The self-test on mps2-an385 (see `firmware_mps2::selftest`): exits QEMU
//! with status 0 if every check passed, 1 otherwise.
#![no_std]
#![no_main]

// The f32 routines (__aeabi_fadd ...) this soft-float image calls.
use firmware_softfloat as _;

#[cortex_m_rt::entry]
fn main() -> ! {
    firmware_mps2::selftest::run(&board_mps2_an385::MACHINE)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    firmware_mps2::fail(info)
}
