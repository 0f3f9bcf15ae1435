//! QEMU's mps2-an505: Cortex-M33 (FPv5-SP single-precision FPU), secure state; CMSDK UART0 at 0x50200000 (secure alias of 0x40200000), RX on NVIC line 32
//! (the machine's documentation and QEMU's model). Everything else is
//! `firmware_mps2`'s.
#![no_std]

/// This machine: CMSDK UART0 at 0x50200000 (secure alias of 0x40200000), RX on NVIC line 32.
pub const MACHINE: firmware_mps2::Machine = firmware_mps2::Machine {
    name: "mps2-an505",
    cpu: "Cortex-M33 (FPv5-SP single-precision FPU), secure state",
    uart_base: 0x5020_0000,
    uart_rx_irq: 32,
};
