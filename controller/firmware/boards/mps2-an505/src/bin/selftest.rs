//! The self-test on mps2-an505 (see `firmware_mps2::selftest`): exits QEMU
//! with status 0 if every check passed, 1 otherwise.
#![no_std]
#![no_main]

#[cortex_m_rt::entry]
fn main() -> ! {
    firmware_mps2::selftest::run(&board_mps2_an505::MACHINE)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    firmware_mps2::fail(info)
}
