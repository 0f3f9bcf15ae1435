//! RISC-V semihosting (the Arm semihosting calls, entered with the
//! `slli x0, x0, 0x1f; ebreak; srai x0, x0, 7` sequence): what QEMU's
//! `-semihosting-config enable=on,target=native` serves. Used for the
//! report line, the self-test's output and the exit status: this machine
//! is an emulator, never a board.

/// SYS_OPEN.
const SYS_OPEN: usize = 0x01;
/// SYS_WRITE.
const SYS_WRITE: usize = 0x05;
/// SYS_EXIT.
const SYS_EXIT: usize = 0x18;
/// ADP_Stopped_ApplicationExit: SYS_EXIT's reason for a normal exit (status
/// 0); any other reason exits with status 1 (32-bit semihosting carries no code).
const ADP_STOPPED_APPLICATION_EXIT: usize = 0x2_0026;
/// ADP_Stopped_RunTimeErrorUnknown: the failure exit.
const ADP_STOPPED_RUN_TIME_ERROR: usize = 0x2_0023;

/// One semihosting call: operation `op`, parameter `arg` (a value or the
/// address of a parameter block); returns the result.
#[inline(never)]
fn call(op: usize, arg: usize) -> usize {
    let ret;
    // SAFETY: the three instructions, uncompressed and 16-aligned (so they
    // never straddle a page, as QEMU requires to recognise them), make QEMU
    // perform operation `op`: it reads the parameter block at `arg` (every
    // caller passes a live, initialised block of the operation's layout,
    // whose pointers are valid for the lengths given) and writes only a0.
    // Outside a semihosting-enabled QEMU the `ebreak` traps to `_trap`.
    unsafe {
        core::arch::asm!(
            ".option push",
            ".option norvc",
            ".balign 16",
            "slli x0, x0, 0x1f",
            "ebreak",
            "srai x0, x0, 7",
            ".option pop",
            inlateout("a0") op => ret,
            in("a1") arg,
            options(nostack),
        );
    }
    ret
}

/// The host's stdout (the console, ":tt" opened for writing).
pub struct Stdout(usize);

impl Stdout {
    /// Opens the console for writing.
    pub fn open() -> Stdout {
        let name = b":tt\0";
        // Mode 4 is "w"; the length excludes the NUL.
        let block = [name.as_ptr() as usize, 4, 3];
        Stdout(call(SYS_OPEN, block.as_ptr() as usize))
    }
}

impl core::fmt::Write for Stdout {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let block = [self.0, s.as_ptr() as usize, s.len()];
        // SYS_WRITE returns the number of bytes NOT written.
        if call(SYS_WRITE, block.as_ptr() as usize) == 0 {
            Ok(())
        } else {
            Err(core::fmt::Error)
        }
    }
}

/// Exits QEMU: status 0 if `success`, else 1.
pub fn exit(success: bool) -> ! {
    let reason = if success {
        ADP_STOPPED_APPLICATION_EXIT
    } else {
        ADP_STOPPED_RUN_TIME_ERROR
    };
    call(SYS_EXIT, reason);
    // Not reached under QEMU; elsewhere there is nothing left to do.
    loop {
        core::hint::spin_loop();
    }
}
