//! The self-test under QEMU (`firmware_selftest`'s checks and profile) on
//! the virt machine: output on semihosting stdout, the profile on
//! `minstret`, the exit status through semihosting (0 if every check
//! passed, 1 otherwise).

use crate::meter::{self, InstretMeter};
use crate::semihosting;

/// The self-test's `main` on `machine`: prints each check and the profile,
/// then exits QEMU (status 0 if every check passed).
pub fn run(machine: &crate::Machine) -> ! {
    let cal = meter::calibrate();
    let mut out = semihosting::Stdout::open();
    let failed = firmware_selftest::run::<InstretMeter>(&mut out, machine.name, machine.cpu, &cal);
    semihosting::exit(failed == 0)
}
