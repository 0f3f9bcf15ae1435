//! The leg controllers as firmware for QEMU's MPS2 machines: serial batches
//! in over a CMSDK UART, every frame to the six nodes of a
//! [`firmware_core::engine::Engine`], their replies out as one batch, and
//! the instruction count of every controller tick measured with SysTick
//! under `qemu-system-arm -icount shift=0`. One crate for every machine;
//! a board crate (`boards/mps2-*`) names its [`Machine`] and memory map.
//!
//! | module | contents |
//! |---|---|
//! | [`uart`] | the CMSDK APB UART behind `firmware_core::serial::ByteLink` (MMIO) |
//! | [`lockstep`] | the lockstep image's main loop and RX interrupt |
//! | [`selftest`] | the self-test: Pade table, math error bounds, ticks vs the host build, profile |
//!
//! The engine, the report and the profile are `firmware_core`'s; the
//! SysTick meter and the stack scan are `firmware_arm`'s. Log statements
//! (`firmware_core::info!` ...) are defmt frames on semihosting stdout
//! (defmt-semihosting); the report line and the exit status use
//! semihosting directly: these machines are emulators, never boards.
//!
//! Unsafe code appears only for MMIO and the one-time statics; each block
//! says why it is sound.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

// The defmt global logger: semihosting stdout (QEMU's stdout).
use defmt_semihosting as _;

pub mod lockstep;
pub mod selftest;
pub mod uart;

/// Reference data computed on the host at build time (build.rs).
pub mod reference {
    include!(concat!(env!("OUT_DIR"), "/reference.rs"));
}

/// Legs served by one image (the paper's hexapod).
pub const LEGS: usize = 6;

/// What differs between the MPS2 machines for this firmware.
#[derive(Debug, Clone, Copy)]
pub struct Machine {
    /// QEMU's machine name.
    pub name: &'static str,
    /// The processor.
    pub cpu: &'static str,
    /// Base address of the UART that carries the serial link (as the
    /// processor sees it: the secure alias on a TrustZone machine).
    pub uart_base: usize,
    /// NVIC line of that UART's receive interrupt.
    pub uart_rx_irq: u16,
}

/// Prints the panic message on semihosting stdout and exits QEMU with a failure status.
pub fn fail(info: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::hprintln!("firmware panic: {}", info);
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
