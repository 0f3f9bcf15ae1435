//! What every Cortex-M board shares: the meters the engine counts its work
//! on ([`meter`]: SysTick under QEMU's `-icount`, the DWT cycle counter on
//! a board), the stack high-water mark ([`stack`]), and the runtime of a
//! one-leg CAN board ([`can_leg`], the STM32 boards').
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

pub mod can_leg;
pub mod meter;
pub mod stack;
