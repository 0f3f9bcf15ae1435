//! QEMU's RISC-V virt machine (riscv32): NS16550A UART0 at 0x10000000 on
//! PLIC source 10, the PLIC at 0x0c000000 (QEMU's model). Everything else
//! is `firmware_riscv`'s.
#![no_std]

/// This machine.
pub const MACHINE: firmware_riscv::Machine = firmware_riscv::Machine {
    name: "virt",
    cpu: "RISC-V rv32imac (no FPU: f32 in software), machine mode",
    uart_base: 0x1000_0000,
    plic_base: 0x0c00_0000,
    uart_irq: 10,
};
