//! The stack high-water mark: `_start` (rt.rs) fills everything between
//! `_stack_end` (the end of the statics) and `_stack_start` (the top of
//! RAM) with [`PAINT`] before `firmware_main`; the deepest word no longer
//! painted marks the most stack ever used.

/// The paint value (the same as cortex-m-rt's).
pub const PAINT: u32 = 0xCCCC_CCCC;

extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
}

fn top() -> usize {
    core::ptr::addr_of!(_stack_start) as usize
}

fn bottom() -> usize {
    core::ptr::addr_of!(_stack_end) as usize
}

/// Bytes between the bottom and the top of the stack region.
pub fn size_bytes() -> u32 {
    (top() - bottom()) as u32
}

/// The most stack used since reset [bytes]: from the top of RAM down to the
/// lowest word that is no longer painted.
pub fn high_water_bytes() -> u32 {
    let sp: usize;
    // SAFETY: reading the stack pointer register has no side effect.
    unsafe { core::arch::asm!("mv {0}, sp", out(reg) sp, options(nomem, nostack)) };
    let mut addr = bottom();
    while addr < sp & !3 {
        // SAFETY: `addr` is 4-aligned (link.x aligns _stack_end to 16) and
        // lies in [_stack_end, sp): RAM that link.x gave to the stack and
        // that lies below the current stack pointer, so no live object is
        // there; no interrupt is enabled (lib.rs), so nothing is pushed
        // there while we read.
        let word = unsafe { core::ptr::read_volatile(addr as *const u32) };
        if word != PAINT {
            break;
        }
        addr += 4;
    }
    (top() - addr) as u32
}
