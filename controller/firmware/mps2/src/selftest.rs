//! The self-test under QEMU (`firmware_selftest`'s checks and profile)
//! on an MPS2 machine: output on semihosting stdout, the profile on
//! SysTick, and the exit status through semihosting (0 if every check
//! passed, 1 otherwise).

use cortex_m_semihosting::debug;
use firmware_arm::meter::{self, SysTickMeter};

/// The self-test's `main` on `machine`: prints each check and the
/// profile, then exits QEMU (status 0 if every check passed).
pub fn run(machine: &crate::Machine) -> ! {
    let Some(mut core) = cortex_m::Peripherals::take() else {
        panic!("core peripherals taken twice");
    };
    meter::start(&mut core.SYST);
    let cal = meter::calibrate();
    let failed =
        firmware_selftest::run::<SysTickMeter>(&mut Semihosting, machine.name, machine.cpu, &cal);
    debug::exit(if failed == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}

/// Semihosting stdout as a `core::fmt::Write` sink.
struct Semihosting;

impl core::fmt::Write for Semihosting {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        cortex_m_semihosting::hprint!("{}", s);
        Ok(())
    }
}
