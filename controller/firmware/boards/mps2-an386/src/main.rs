//! The lockstep firmware: one image serves all six legs over UART0.
//!
//! Boot: calibrate the SysTick instruction counter, enable UART0 with its
//! receive interrupt, then sleep (WFI) until bytes arrive. The receive
//! interrupt moves bytes into a ring; the main loop decodes them into
//! batches, hands each to the [`Engine`] and writes the reply. An empty
//! batch with tick `u32::MAX` asks for the report: it is printed on
//! semihosting stdout and the firmware exits QEMU with status 0. Ticks are
//! lockstep: one per received sensor batch.
#![no_std]
#![no_main]

use board_mps2_an386::uart::{CmsdkUart, UART0_BASE, UART0_RX_IRQ};
use board_mps2_an386::LEGS;
use controller::node::NodeSettings;
use core::cell::RefCell;
use core::ptr::addr_of_mut;
use cortex_m::interrupt::InterruptNumber;
use cortex_m::peripheral::NVIC;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use critical_section::Mutex;
use firmware_arm::meter::{self, SysTickMeter};
use firmware_arm::stack;
use firmware_core::engine::Engine;
use firmware_core::report::SerialReport;
use firmware_core::serial::{ByteLink, RX_RING};
use firmware_core::REPORT_REQUEST_TICK;
use heapless::Deque;
use protocol::serial::Decoder;

/// The nodes and their counters (only `main` uses it, see there).
static mut ENGINE: Engine<SysTickMeter, LEGS> = Engine::new();
/// The serial decoder (only `main` uses it).
static mut DECODER: Decoder = Decoder::new();

/// UART0, shared by the main loop (transmit) and the receive interrupt.
static UART: Mutex<RefCell<Option<CmsdkUart>>> = Mutex::new(RefCell::new(None));
/// Received bytes, filled by the interrupt, drained by the main loop.
static RX: Mutex<RefCell<Deque<u8, RX_RING>>> = Mutex::new(RefCell::new(Deque::new()));
/// Bytes dropped because the ring was full (never expected: QEMU's UART
/// holds back the next byte until DATA is read).
static RX_DROPPED: Mutex<RefCell<u32>> = Mutex::new(RefCell::new(0));

#[derive(Clone, Copy)]
struct Uart0Rx;

// SAFETY: `number` returns 0, the NVIC line of UART0 RX on mps2-an386, an
// interrupt that exists on this machine's NVIC (the trait's contract).
unsafe impl InterruptNumber for Uart0Rx {
    fn number(self) -> u16 {
        UART0_RX_IRQ
    }
}

#[entry]
fn main() -> ! {
    let Some(mut core) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken twice");
    };
    meter::start(&mut core.SYST);
    let cal = meter::calibrate();
    // SAFETY: `main` runs once and never returns, so this is the only
    // reference ever made to ENGINE and DECODER; no interrupt handler names
    // them. Both are const-initialised statics (in .bss, not built on the stack).
    let (engine, decoder) = unsafe { (&mut *addr_of_mut!(ENGINE), &mut *addr_of_mut!(DECODER)) };
    if engine
        .boot(&[1, 2, 3, 4, 5, 6], NodeSettings::default())
        .is_err()
    {
        panic!("six legs fit the engine");
    }
    firmware_core::info!(
        "firmware: {} legs on UART0, {} instructions per {} SysTick counts",
        LEGS,
        cal.instructions,
        cal.counts
    );
    // SAFETY: UART0_BASE is UART0's register block on mps2-an386, and this is
    // the only CmsdkUart ever made for it.
    let mut uart = unsafe { CmsdkUart::new(UART0_BASE) };
    uart.enable();
    critical_section::with(|cs| *UART.borrow_ref_mut(cs) = Some(uart));
    // SAFETY: unmasking may break a critical section only if one relies on
    // the interrupt staying masked; none is running here, and the handler
    // touches only the Mutex-protected statics above.
    unsafe { NVIC::unmask(Uart0Rx) };

    let mut send = |bytes: &[u8]| {
        critical_section::with(|cs| {
            if let Some(u) = UART.borrow_ref_mut(cs).as_mut() {
                u.write_all(bytes);
            }
        })
    };
    loop {
        let byte = critical_section::with(|cs| RX.borrow_ref_mut(cs).pop_front());
        let Some(b) = byte else {
            // Sleep with interrupts masked so a byte arriving between the
            // check and WFI still wakes us; SysTick stops meanwhile so idle
            // time never enters a count (and QEMU has no timer to warp to).
            critical_section::with(|cs| {
                if RX.borrow_ref(cs).is_empty() {
                    core.SYST.disable_counter();
                    cortex_m::asm::wfi();
                    core.SYST.enable_counter();
                }
            });
            continue;
        };
        let Some(Ok(batch)) = decoder.push(b) else {
            continue;
        };
        if batch.tick == REPORT_REQUEST_TICK && batch.frames.is_empty() {
            let dropped = critical_section::with(|cs| *RX_DROPPED.borrow_ref(cs));
            if dropped > 0 {
                firmware_core::warn!("firmware: {} received bytes dropped", dropped);
            }
            firmware_core::report::log_engine(engine, &cal);
            let report = SerialReport {
                engine,
                cal,
                stack_high_water: stack::high_water_bytes(),
                stack_size: stack::size_bytes(),
            };
            // A line of its own: defmt frames may precede it on stdout.
            hprintln!("\n{}", report);
            debug::exit(debug::EXIT_SUCCESS);
        }
        engine.on_batch(&batch, &mut send);
    }
}

#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn != UART0_RX_IRQ as i16 {
        return;
    }
    critical_section::with(|cs| {
        let mut rx = RX.borrow_ref_mut(cs);
        let mut dropped = 0;
        if let Some(u) = UART.borrow_ref_mut(cs).as_mut() {
            u.drain_rx(&mut |b| {
                if rx.push_back(b).is_err() {
                    dropped += 1;
                }
            });
        }
        *RX_DROPPED.borrow_ref_mut(cs) += dropped;
    });
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    board_mps2_an386::fail(info)
}
