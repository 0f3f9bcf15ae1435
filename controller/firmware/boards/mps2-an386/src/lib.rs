//! QEMU's mps2-an386: Cortex-M4F (FPv4-SP single-precision FPU); CMSDK UART0 at 0x40004000, RX on NVIC line 0
//! (the machine's documentation and QEMU's model). Everything else is
//! `firmware_mps2`'s.
#![no_std]

/// This machine: CMSDK UART0 at 0x40004000, RX on NVIC line 0.
pub const MACHINE: firmware_mps2::Machine = firmware_mps2::Machine {
    name: "mps2-an386",
    cpu: "Cortex-M4F (FPv4-SP single-precision FPU)",
    uart_base: 0x4000_4000,
    uart_rx_irq: 0,
};
