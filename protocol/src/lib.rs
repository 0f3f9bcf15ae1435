//! CAN / serial protocol (no_std).
#![no_std]
#![forbid(unsafe_code)]
