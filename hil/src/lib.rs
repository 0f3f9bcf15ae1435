//! HIL host library.
