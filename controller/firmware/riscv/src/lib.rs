//! The leg controllers as firmware for QEMU's RISC-V `virt` machine
//! (rv32imac: no FPU, f32 in software): serial batches in over the
//! NS16550A UART, every frame to the six nodes of a
//! [`firmware_core::engine::Engine`], their replies out as one batch, and
//! the instruction count of every controller tick read from `minstret`
//! under `qemu-system-riscv32 -icount shift=0`. The same protocol, engine,
//! report and self-test as the Arm MPS2 machines (`firmware-mps2`).
//!
//! | module | contents |
//! |---|---|
//! | [`rt`] | start-up code (gp, sp, .bss, stack paint, trap vector) and the trap handler |
//! | [`semihosting`] | the RISC-V semihosting call: stdout and exit |
//! | [`uart`] | the NS16550A UART behind `firmware_core::serial::ByteLink`, and the PLIC line that wakes WFI |
//! | [`meter`] | `minstret` as a [`firmware_core::meter::Meter`] |
//! | [`stack`] | the stack high-water mark |
//! | [`lockstep`] | the lockstep image's main loop |
//! | [`selftest`] | the self-test (`firmware_selftest`) on semihosting and `minstret` |
//!
//! No trap handler serves an interrupt: the machine runs with `mstatus.MIE`
//! clear, and the UART's PLIC line only wakes `wfi` (which returns on a
//! pending enabled interrupt whatever `MIE` says); the main loop then
//! drains the UART. Any trap is a fault: it is printed and QEMU exits with
//! status 1.
//!
//! Unsafe code appears only for MMIO, the CSR and semihosting `asm!`, the
//! start-up code and the one-time statics; each block says why it is sound.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

// Linked for its __addsf3 ... (feature libgcc), which replace compiler-builtins'.
use firmware_softfloat as _;

pub mod lockstep;
pub mod meter;
pub mod rt;
pub mod selftest;
pub mod semihosting;
pub mod stack;
pub mod uart;

/// Legs served by one image (the paper's hexapod).
pub const LEGS: usize = 6;

/// What the firmware needs to know about the machine.
#[derive(Debug, Clone, Copy)]
pub struct Machine {
    /// QEMU's machine name.
    pub name: &'static str,
    /// The processor.
    pub cpu: &'static str,
    /// Base address of the NS16550A UART that carries the serial link.
    pub uart_base: usize,
    /// Base address of the PLIC.
    pub plic_base: usize,
    /// The UART's interrupt source on the PLIC.
    pub uart_irq: u32,
}

/// Prints the panic message on semihosting stdout and exits QEMU with a failure status.
pub fn fail(info: &core::panic::PanicInfo) -> ! {
    use core::fmt::Write;
    let _ = writeln!(semihosting::Stdout::open(), "firmware panic: {info}");
    semihosting::exit(false)
}
