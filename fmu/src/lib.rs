//! The plant as an FMI co-simulation FMU (FMI 2.0 and 3.0).
//!
//! `hil fmu` packages this crate's shared library with a model
//! description and the configuration it was given; an importer (FMPy,
//! OpenModelica, Simulink) loads the library and calls its FMI functions.
//! Layers: [`vars`] (the variables, listed once), [`instance`] (one
//! instance in safe Rust), `fmi2` and `fmi3` (the C functions of the two
//! standards, translating to the instance), [`xml`] (the model
//! descriptions) and [`package`] (the zip). See docs/FMU.md.

#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

mod component;
mod fmi2;
mod fmi3;
pub mod instance;
pub mod package;
pub mod vars;
pub mod xml;
