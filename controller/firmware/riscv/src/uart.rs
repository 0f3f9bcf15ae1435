//! The byte link to the plant: the NS16550A UART of QEMU's virt machine
//! behind `firmware_core::serial::ByteLink`, and its PLIC source, which
//! wakes `wfi` when a byte arrives.

use firmware_core::serial::ByteLink;

/// An NS16550A UART (byte registers), its 16-byte FIFOs on.
pub struct Ns16550 {
    base: usize,
}

const RBR_THR: usize = 0;
const IER: usize = 1;
const FCR: usize = 2;
const LCR: usize = 3;
const LSR: usize = 5;

const IER_RX_AVAILABLE: u8 = 1 << 0;
/// FIFOs on, both cleared, receive trigger at 1 byte.
const FCR_ENABLE_CLEAR: u8 = 0b0000_0111;
/// 8 data bits, no parity, 1 stop bit.
const LCR_8N1: u8 = 0b0000_0011;
const LSR_DATA_READY: u8 = 1 << 0;
const LSR_THR_EMPTY: u8 = 1 << 5;

impl Ns16550 {
    /// The UART whose registers start at `base`.
    ///
    /// # Safety
    /// `base` must be the base of an NS16550A's register block (byte
    /// registers, one byte apart), and no other `Ns16550` for the same
    /// block may exist (this value owns it).
    pub const unsafe fn new(base: usize) -> Self {
        Self { base }
    }

    fn read(&self, offset: usize) -> u8 {
        // SAFETY: `new`'s contract makes `base + offset` (offset one of the
        // register constants above, inside the 8-byte block) a readable
        // device register owned by this value; volatile because it is MMIO.
        // Reading RBR pops the receive FIFO, which only `drain_rx`
        // (`&mut self`) does.
        unsafe { core::ptr::read_volatile((self.base + offset) as *const u8) }
    }

    fn write(&mut self, offset: usize, value: u8) {
        // SAFETY: as in `read`; `&mut self` makes this the only access in progress.
        unsafe { core::ptr::write_volatile((self.base + offset) as *mut u8, value) }
    }

    /// Whether a received byte waits in the FIFO.
    pub fn rx_ready(&self) -> bool {
        self.read(LSR) & LSR_DATA_READY != 0
    }
}

impl ByteLink for Ns16550 {
    fn enable(&mut self) {
        // QEMU does not pace the bytes by the divisor; 8N1 as any host expects.
        self.write(LCR, LCR_8N1);
        self.write(FCR, FCR_ENABLE_CLEAR);
        self.write(IER, IER_RX_AVAILABLE);
    }

    fn drain_rx(&mut self, max: usize, sink: &mut dyn FnMut(u8)) -> usize {
        // The interrupt line follows the FIFO (high while it holds a byte):
        // nothing to acknowledge at the UART. Bytes past `max` stay in the
        // FIFO, and QEMU takes no more from the host while it is full
        // (backpressure).
        let mut n = 0;
        while n < max && self.rx_ready() {
            sink(self.read(RBR_THR));
            n += 1;
        }
        n
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while self.read(LSR) & LSR_THR_EMPTY == 0 {}
            self.write(RBR_THR, b);
        }
    }
}

/// The PLIC, as far as one source routed to hart 0's machine-mode context
/// (context 0 on QEMU's virt) needs it.
pub struct Plic {
    base: usize,
    source: u32,
}

const PRIORITY: usize = 0x0000;
const ENABLE_CONTEXT0: usize = 0x2000;
const THRESHOLD_CONTEXT0: usize = 0x20_0000;
const CLAIM_CONTEXT0: usize = 0x20_0004;

impl Plic {
    /// Source `source` of the PLIC at `base`.
    ///
    /// # Safety
    /// `base` must be the base of a SiFive-compatible PLIC whose context 0
    /// is this hart's machine mode, `source` one of its sources (1..1024),
    /// and no other code may program that context.
    pub const unsafe fn new(base: usize, source: u32) -> Self {
        Self { base, source }
    }

    fn reg(&self, offset: usize) -> *mut u32 {
        (self.base + offset) as *mut u32
    }

    /// Priority 1, enabled for context 0 (threshold 0), and the machine
    /// external interrupt enabled in `mie`: a pending source then wakes
    /// `wfi`. `mstatus.MIE` stays clear, so no trap is taken.
    pub fn enable(&mut self) {
        let word = (self.source / 32) as usize * 4;
        // SAFETY: `new`'s contract: these are the PLIC's priority, enable
        // and threshold registers of context 0 (4-aligned MMIO words), which
        // only this value programs.
        unsafe {
            core::ptr::write_volatile(self.reg(PRIORITY + self.source as usize * 4), 1);
            let en = self.reg(ENABLE_CONTEXT0 + word);
            let bits = core::ptr::read_volatile(en);
            core::ptr::write_volatile(en, bits | 1 << (self.source % 32));
            core::ptr::write_volatile(self.reg(THRESHOLD_CONTEXT0), 0);
        }
        // SAFETY: sets mie.MEIE (bit 11); with mstatus.MIE clear (its reset
        // value, never set by this firmware) no interrupt is taken, so no
        // handler can run.
        unsafe { core::arch::asm!("csrs mie, {0}", in(reg) 1usize << 11, options(nomem, nostack)) };
    }

    /// Claims and completes any pending source, so that the next rising
    /// line sets it pending again.
    pub fn acknowledge(&mut self) {
        // SAFETY: context 0's claim/complete register (`new`'s contract);
        // a read claims the highest pending source (0: none), writing the
        // same number back completes it.
        unsafe {
            let claim = self.reg(CLAIM_CONTEXT0);
            let id = core::ptr::read_volatile(claim);
            if id != 0 {
                core::ptr::write_volatile(claim, id);
            }
        }
    }
}
