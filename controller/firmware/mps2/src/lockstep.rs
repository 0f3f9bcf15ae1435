//! The lockstep firmware: one image serves all six legs over one UART.
//!
//! Boot: calibrate the SysTick instruction counter, enable UART0 with its
//! receive interrupt, then sleep (WFI) until bytes arrive. The receive
//! interrupt moves bytes into a ring; the main loop decodes them into
//! batches, hands each to the [`Engine`] and writes the reply. An empty
//! batch with tick `u32::MAX` asks for the report: it is printed on
//! semihosting stdout and the firmware exits QEMU with status 0. Ticks are
//! lockstep: one per received sensor batch.

use crate::uart::CmsdkUart;
use crate::{Machine, LEGS};
use controller::node::NodeSettings;
use core::cell::RefCell;
use core::ptr::addr_of_mut;
use cortex_m::interrupt::InterruptNumber;
use cortex_m::peripheral::NVIC;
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
/// Bytes dropped because the ring was full (never expected: the drain
/// takes no more than the room left, and the UART holds back the rest).
static RX_DROPPED: Mutex<RefCell<u32>> = Mutex::new(RefCell::new(0));

/// The NVIC line of the UART's receive interrupt (set once by [`run`]).
static RX_IRQ: Mutex<core::cell::Cell<Option<u16>>> = Mutex::new(core::cell::Cell::new(None));

#[derive(Clone, Copy)]
struct UartRx(u16);

// SAFETY: `number` returns the machine's UART RX line (`Machine::uart_rx_irq`,
// from the machine's documentation and QEMU's model), an interrupt that
// exists on that machine's NVIC (the trait's contract).
unsafe impl InterruptNumber for UartRx {
    fn number(self) -> u16 {
        self.0
    }
}

/// The lockstep image's `main` on `machine`: never returns (the report
/// request exits QEMU).
///
/// # Safety
/// Call once, from the reset entry point (`#[entry]`): it takes the core
/// peripherals and the engine's statics, and `machine` must describe the
/// machine it runs on (the UART's registers and interrupt line).
pub unsafe fn run(machine: &Machine) -> ! {
    let Some(mut core) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken twice");
    };
    meter::start(&mut core.SYST);
    let cal = meter::calibrate();
    // SAFETY: `run` runs once (its contract) and never returns, so this is
    // the only reference ever made to ENGINE and DECODER; no interrupt
    // handler names them. Both are const-initialised statics (in .bss, not
    // built on the stack).
    let (engine, decoder) = unsafe { (&mut *addr_of_mut!(ENGINE), &mut *addr_of_mut!(DECODER)) };
    if engine
        .boot(&[1, 2, 3, 4, 5, 6], NodeSettings::default())
        .is_err()
    {
        panic!("six legs fit the engine");
    }
    firmware_core::info!(
        "firmware: {} legs on {}'s UART0, {} instructions per {} SysTick counts",
        LEGS,
        machine.name,
        cal.instructions,
        cal.counts
    );
    // SAFETY: `machine.uart_base` is the UART's register block on this
    // machine (`run`'s contract), and this is the only CmsdkUart made for it.
    let mut uart = unsafe { CmsdkUart::new(machine.uart_base) };
    uart.enable();
    critical_section::with(|cs| {
        *UART.borrow_ref_mut(cs) = Some(uart);
        RX_IRQ.borrow(cs).set(Some(machine.uart_rx_irq));
    });
    // SAFETY: unmasking may break a critical section only if one relies on
    // the interrupt staying masked; none is running here, and the handler
    // touches only the Mutex-protected statics above.
    unsafe { NVIC::unmask(UartRx(machine.uart_rx_irq)) };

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
            // Bytes the UART held back while the ring was full are taken
            // first (they raise no new interrupt).
            critical_section::with(|cs| {
                if drain(cs) == 0 && RX.borrow_ref(cs).is_empty() {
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
                rx_dropped: dropped,
            };
            // A line of its own: defmt frames may precede it on stdout.
            hprintln!("\n{}", report);
            debug::exit(debug::EXIT_SUCCESS);
        }
        engine.on_batch(&batch, &mut send);
    }
}

/// The body of the board's `DefaultHandler`: the UART's receive interrupt
/// moves the received bytes into the ring; any other interrupt is ignored.
pub fn on_interrupt(irqn: i16) {
    critical_section::with(|cs| {
        if RX_IRQ.borrow(cs).get().map(i32::from) == Some(i32::from(irqn)) {
            drain(cs);
        }
    });
}

/// Moves received bytes from the UART into the ring while it has room (the
/// UART holds back the rest: backpressure); returns how many moved.
fn drain(cs: critical_section::CriticalSection) -> usize {
    let mut rx = RX.borrow_ref_mut(cs);
    let room = rx.capacity() - rx.len();
    let mut dropped = 0;
    let n = match UART.borrow_ref_mut(cs).as_mut() {
        Some(u) => u.drain_rx(room, &mut |b| {
            if rx.push_back(b).is_err() {
                dropped += 1;
            }
        }),
        None => 0,
    };
    *RX_DROPPED.borrow_ref_mut(cs) += dropped;
    n
}
