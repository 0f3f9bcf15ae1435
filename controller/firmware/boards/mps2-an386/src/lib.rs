//! The leg controllers as firmware for QEMU's `mps2-an386` (Cortex-M4F):
//! serial batches in over CMSDK UART0, every frame to the six nodes of a
//! [`firmware_core::engine::Engine`], their replies out as one batch, and
//! the instruction count of every controller tick measured with SysTick
//! under `qemu-system-arm -icount shift=0`.
//!
//! | module | contents |
//! |---|---|
//! | [`uart`] | the CMSDK APB UART behind `firmware_core::serial::ByteLink` (MMIO) |
//!
//! The engine, the report and the profile are `firmware_core`'s; the
//! SysTick meter and the stack scan are `firmware_arm`'s. Log statements
//! (`firmware_core::info!` ...) are defmt frames on semihosting stdout
//! (defmt-semihosting); the report line and the exit status use
//! semihosting directly: this machine is an emulator, never a board.
//!
//! Unsafe code appears only for MMIO; each block says why it is sound.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

// The defmt global logger: semihosting stdout (QEMU's stdout).
use defmt_semihosting as _;

pub mod uart;

/// Legs served by one image (the paper's hexapod).
pub const LEGS: usize = 6;

/// Prints the panic message on semihosting stdout and exits QEMU with a failure status.
pub fn fail(info: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::hprintln!("firmware panic: {}", info);
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
