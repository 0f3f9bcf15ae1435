//! Start-up: `_start` (the ELF entry, where QEMU's reset vector jumps with
//! `-bios none`) sets gp and sp, zeroes .bss, paints the stack with
//! [`crate::stack::PAINT`], points `mtvec` at the trap handler and calls
//! the image's `firmware_main` (an `extern "C" fn() -> !` the board's
//! binary defines). Symbols from link.x: `__global_pointer$`,
//! `_stack_start` (top of RAM), `__sbss`/`__ebss`, `_stack_end` (= `__ebss`).

core::arch::global_asm!(
    ".section .text.start, \"ax\"",
    ".globl _start",
    "_start:",
    ".option push",
    ".option norelax",
    "la gp, __global_pointer$",
    ".option pop",
    "la sp, _stack_start",
    // Zero .bss (QEMU's loader already does; a reset must not rely on it).
    "la t0, __sbss",
    "la t1, __ebss",
    "1:",
    "bgeu t0, t1, 2f",
    "sw zero, 0(t0)",
    "addi t0, t0, 4",
    "j 1b",
    "2:",
    // Paint the stack region below sp (all of it: nothing runs yet).
    "la t0, _stack_end",
    "li t2, 0xCCCCCCCC",
    "3:",
    "bgeu t0, sp, 4f",
    "sw t2, 0(t0)",
    "addi t0, t0, 4",
    "j 3b",
    "4:",
    "la t0, _trap",
    "csrw mtvec, t0",
    "call firmware_main",
    "5:",
    "j 5b",
    // The trap vector (direct mode: 4-aligned): every trap lands here on
    // the current stack and goes to `trap`, which never returns.
    ".section .text.trap, \"ax\"",
    ".balign 4",
    ".globl _trap",
    "_trap:",
    "csrr a0, mcause",
    "csrr a1, mepc",
    "csrr a2, mtval",
    "call {trap}",
    "6:",
    "j 6b",
    trap = sym trap,
);

/// Any trap (none is expected: no interrupt is enabled in `mstatus`):
/// prints its cause and address, exits QEMU with status 1.
extern "C" fn trap(mcause: usize, mepc: usize, mtval: usize) -> ! {
    use core::fmt::Write;
    let _ = writeln!(
        crate::semihosting::Stdout::open(),
        "firmware trap: mcause {mcause:#x} mepc {mepc:#010x} mtval {mtval:#x}"
    );
    crate::semihosting::exit(false)
}
