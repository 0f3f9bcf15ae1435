//! The lockstep firmware: one image serves all six legs over one UART.
//!
//! Boot: calibrate the `minstret` meter, enable the UART and its PLIC
//! source, then sleep (WFI) until bytes arrive. The main loop drains the
//! UART into the serial decoder, hands each batch to the [`Engine`] and
//! writes the reply. An empty batch with tick `u32::MAX` asks for the
//! report: it is printed on semihosting stdout and the firmware exits QEMU
//! with status 0. Ticks are lockstep: one per received sensor batch.

use crate::meter::{self, InstretMeter};
use crate::uart::{Ns16550, Plic};
use crate::{semihosting, stack, Machine, LEGS};
use controller::node::NodeSettings;
use core::fmt::Write;
use core::ptr::addr_of_mut;
use firmware_core::engine::Engine;
use firmware_core::report::SerialReport;
use firmware_core::serial::{ByteLink, RX_RING};
use firmware_core::REPORT_REQUEST_TICK;
use protocol::serial::Decoder;

/// The nodes and their counters (only `run` uses it, see there).
static mut ENGINE: Engine<InstretMeter, LEGS> = Engine::new();
/// The serial decoder (only `run` uses it).
static mut DECODER: Decoder = Decoder::new();

/// The lockstep image's `main` on `machine`: never returns (the report
/// request exits QEMU).
///
/// # Safety
/// Call once, from `firmware_main`, and `machine` must describe the machine
/// it runs on (the UART's and the PLIC's registers and the UART's source).
pub unsafe fn run(machine: &Machine) -> ! {
    let cal = meter::calibrate();
    // SAFETY: `run` runs once (its contract) and never returns, so these
    // are the only references ever made to ENGINE and DECODER; no trap
    // handler names them. Both are const-initialised statics (in .bss).
    let (engine, decoder) = unsafe { (&mut *addr_of_mut!(ENGINE), &mut *addr_of_mut!(DECODER)) };
    if engine
        .boot(&[1, 2, 3, 4, 5, 6], NodeSettings::default())
        .is_err()
    {
        panic!("six legs fit the engine");
    }
    // SAFETY: `machine` describes this machine (`run`'s contract), and
    // these are the only handles made for the UART and the PLIC context.
    let (mut uart, mut plic) = unsafe {
        (
            Ns16550::new(machine.uart_base),
            Plic::new(machine.plic_base, machine.uart_irq),
        )
    };
    uart.enable();
    plic.enable();
    // The UART's FIFO is the receive buffer: the loop takes at most a
    // ring's worth of bytes between batches, and a full FIFO holds the
    // host back (no byte is ever dropped).
    let mut bytes = [0u8; RX_RING];
    loop {
        let n = {
            let mut n = 0;
            uart.drain_rx(bytes.len(), &mut |b| {
                bytes[n] = b;
                n += 1;
            });
            n
        };
        if n == 0 {
            // Sleep until the UART's line rises. Acknowledge first, then
            // look again: a byte that arrived before the acknowledgement is
            // seen here, one after it sets the source pending, and a
            // pending enabled interrupt makes `wfi` return at once.
            plic.acknowledge();
            if !uart.rx_ready() {
                // SAFETY: `wfi` only waits; it returns on any pending
                // enabled interrupt (mie.MEIE), which traps to nothing
                // because mstatus.MIE is clear.
                unsafe { core::arch::asm!("wfi", options(nomem, nostack)) };
            }
            continue;
        }
        for &b in &bytes[..n] {
            let Some(Ok(batch)) = decoder.push(b) else {
                continue;
            };
            if batch.tick == REPORT_REQUEST_TICK && batch.frames.is_empty() {
                let report = SerialReport {
                    engine,
                    cal,
                    stack_high_water: stack::high_water_bytes(),
                    stack_size: stack::size_bytes(),
                    rx_dropped: 0,
                };
                let _ = writeln!(semihosting::Stdout::open(), "\n{report}");
                semihosting::exit(true);
            }
            engine.on_batch(&batch, &mut |reply: &[u8]| uart.write_all(reply));
        }
    }
}
