//! The leg controllers as firmware for QEMU's `mps2-an386` (Cortex-M4F):
//! serial batches in over CMSDK UART0, every frame to the six
//! [`controller::node::Node`]s, their replies out as one batch, and the
//! instruction count of every controller tick measured with SysTick under
//! `qemu-system-arm -icount shift=0`.
//!
//! | module | contents |
//! |---|---|
//! | [`uart`] | the [`uart::ByteLink`] trait and the CMSDK APB UART behind it (MMIO) |
//! | [`engine`] | batches in, node replies out, per-leg and per-batch counts (no hardware) |
//! | [`meter`] | SysTick as an instruction counter: calibration, histograms, medians |
//! | [`profile`] | the self-test's per-part instruction profile of one leg's tick |
//! | [`stack`] | the stack high-water mark (the stack is painted by cortex-m-rt) |
//! | [`report`] | the end-of-run report line on semihosting stdout |
//!
//! Unsafe code appears only for MMIO, the calibration loop and the stack
//! scan; each block says why it is sound.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod engine;
pub mod meter;
pub mod profile;
pub mod report;
pub mod stack;
pub mod uart;

/// Legs served by one image (the paper's hexapod).
pub const LEGS: usize = 6;

/// The tick of the host's report request: an empty batch with this tick
/// (the plant never sends an empty batch otherwise).
pub const REPORT_REQUEST_TICK: u32 = u32::MAX;

/// Prints the panic message on semihosting stdout and exits QEMU with a failure status.
pub fn fail(info: &core::panic::PanicInfo) -> ! {
    cortex_m_semihosting::hprintln!("firmware panic: {}", info);
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
