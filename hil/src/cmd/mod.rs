//! One module per command: its flags (`Args`) and its work (`run`).

pub mod args;
pub mod bench;
pub mod budget;
pub mod columns;
pub mod controller;
pub mod dbc;
pub mod doctor;
pub mod firmware;
pub mod pade;
pub mod plot;
pub mod reproduce;
pub mod rt_host;
pub mod run;
pub mod sweep;
pub mod test;
