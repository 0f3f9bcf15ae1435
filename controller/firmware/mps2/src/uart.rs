//! The byte link to the plant: the CMSDK APB UART of the MPS2 machines
//! behind `firmware_core::serial::ByteLink`.

use firmware_core::serial::ByteLink;

/// ARM CMSDK APB UART (as emulated by QEMU on the MPS2 machines: one byte
/// each way, no FIFO).
pub struct CmsdkUart {
    base: usize,
}

const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
const INTCLEAR: usize = 0x0C;
const BAUDDIV: usize = 0x10;

const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;
const INT_RX_OVERRUN: u32 = 1 << 3;

impl CmsdkUart {
    /// The UART whose registers start at `base`.
    ///
    /// # Safety
    /// `base` must be the base of a CMSDK APB UART's register block, and no
    /// other `CmsdkUart` for the same block may exist (this value owns it).
    pub const unsafe fn new(base: usize) -> Self {
        Self { base }
    }

    fn read(&self, offset: usize) -> u32 {
        // SAFETY: `new`'s contract makes `base + offset` (offset one of the
        // register constants above, all 4-aligned and inside the 4 KiB block)
        // a readable device register owned by this value; volatile because it
        // is MMIO. Reading DATA has the side effect of emptying the receive
        // buffer, which only `drain_rx` and `enable` (both `&mut self`) do.
        unsafe { core::ptr::read_volatile((self.base + offset) as *const u32) }
    }

    fn write(&mut self, offset: usize, value: u32) {
        // SAFETY: as in `read`: an owned, aligned device register; `&mut self`
        // makes this the only access in progress.
        unsafe { core::ptr::write_volatile((self.base + offset) as *mut u32, value) }
    }
}

impl ByteLink for CmsdkUart {
    fn enable(&mut self) {
        // Any divider >= 16 is valid; QEMU does not pace the bytes by it.
        self.write(BAUDDIV, 16);
        self.write(CTRL, CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
        // Reading DATA once after enabling makes QEMU ask its chardev for
        // input now (otherwise the first byte waited about a second).
        let _ = self.read(DATA);
        self.write(INTCLEAR, INT_RX | INT_RX_OVERRUN);
    }

    fn drain_rx(&mut self, max: usize, sink: &mut dyn FnMut(u8)) -> usize {
        // Acknowledge first, then drain: a byte that lands after the last
        // STATE read raises the interrupt again instead of being acknowledged
        // unseen (QEMU's emulator thread delivers bytes while we run, and
        // holds back the next one until DATA is read, so a lost interrupt
        // would stall the link).
        self.write(INTCLEAR, INT_RX | INT_RX_OVERRUN);
        let mut n = 0;
        while n < max && self.read(STATE) & STATE_RX_FULL != 0 {
            sink(self.read(DATA) as u8);
            n += 1;
        }
        n
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while self.read(STATE) & STATE_TX_FULL != 0 {}
            self.write(DATA, u32::from(b));
        }
    }
}
