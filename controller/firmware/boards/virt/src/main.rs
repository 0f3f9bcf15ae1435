//! The lockstep image on the virt machine (see `firmware_riscv::lockstep`).
#![no_std]
#![no_main]

use board_virt::MACHINE;

/// Called by `_start` (firmware_riscv::rt) once the stack is set up.
#[no_mangle]
extern "C" fn firmware_main() -> ! {
    // SAFETY: called once, by the start-up code, on the machine MACHINE describes.
    unsafe { firmware_riscv::lockstep::run(&MACHINE) }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    firmware_riscv::fail(info)
}
