//! Leg joint controller firmware (no_std).
#![no_std]
#![forbid(unsafe_code)]
