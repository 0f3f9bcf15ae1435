//! What every Cortex-M board shares: the meters the engine counts its work
//! on ([`meter`]: SysTick under QEMU's `-icount`, the DWT cycle counter on
//! a board) and the stack high-water mark ([`stack`]).
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod meter;
pub mod stack;
