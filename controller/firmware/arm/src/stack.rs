//! The stack high-water mark. With cortex-m-rt's `paint-stack` feature the
//! reset handler fills everything between `_stack_end` (the end of the
//! statics) and `_stack_start` (the top of RAM) with [`PAINT`] before main;
//! the deepest word no longer painted marks the most stack ever used.

/// The paint value (cortex-m-rt's `STACK_PAINT_VALUE`).
pub const PAINT: u32 = cortex_m_rt::STACK_PAINT_VALUE;

extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
}

/// Bytes between the bottom and the top of the stack region.
pub fn size_bytes() -> u32 {
    top() - bottom()
}

fn top() -> u32 {
    core::ptr::addr_of!(_stack_start) as u32
}

fn bottom() -> u32 {
    core::ptr::addr_of!(_stack_end) as u32
}

/// The most stack used since reset [bytes]: from the top of RAM down to the
/// lowest word that is no longer painted.
pub fn high_water_bytes() -> u32 {
    cortex_m::interrupt::free(|_| scan())
}

fn scan() -> u32 {
    let sp = cortex_m::register::msp::read() & !3;
    let mut addr = bottom();
    while addr < sp {
        // SAFETY: `addr` is 4-aligned (the linker script aligns _stack_end
        // to 4) and lies in [_stack_end, sp): RAM that the linker gave to the
        // stack and that lies below the current stack pointer, so no live
        // object (no frame, no static) is there; interrupts are masked
        // (`high_water_bytes` runs this in a critical section), so no
        // exception frame is pushed there while we read.
        let word = unsafe { core::ptr::read_volatile(addr as *const u32) };
        if word != PAINT {
            break;
        }
        addr += 4;
    }
    top() - addr
}
