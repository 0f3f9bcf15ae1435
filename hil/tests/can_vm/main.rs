//! The tests on virtual CAN, one binary: where the kernel has no CAN each
//! boots the test VM (`tests/vm`), a QEMU process on one core, and cargo
//! runs the tests of one binary side by side but its binaries one after
//! another, so here two VMs run at a time on this 2-core machine instead
//! of one (docs/PERFORMANCE.md, "CI").

mod dbc_vcan;
mod mit_vcan;
mod vcan;
