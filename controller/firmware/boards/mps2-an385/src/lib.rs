//! QEMU's mps2-an385: Cortex-M3 (no FPU: f32 in software); CMSDK UART0 at 0x40004000, RX on NVIC line 0
//! (the machine's documentation and QEMU's model). Everything else is
//! `firmware_mps2`'s.
#![no_std]

/// This machine: CMSDK UART0 at 0x40004000, RX on NVIC line 0.
pub const MACHINE: firmware_mps2::Machine = firmware_mps2::Machine {
    name: "mps2-an385",
    cpu: "Cortex-M3 (no FPU: f32 in software)",
    uart_base: 0x4000_4000,
    uart_rx_irq: 0,
};
