//! The self-test on the virt machine (see `firmware_riscv::selftest`):
//! exits QEMU with status 0 if every check passed, 1 otherwise.
#![no_std]
#![no_main]

/// Called by `_start` (firmware_riscv::rt) once the stack is set up.
#[no_mangle]
extern "C" fn firmware_main() -> ! {
    firmware_riscv::selftest::run(&board_virt::MACHINE)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    firmware_riscv::fail(info)
}
