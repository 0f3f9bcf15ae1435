//! Log statements shared by every board: [`info!`](crate::info),
//! [`warn!`](crate::warn) and [`error!`](crate::error) take a format string
//! with `{}` placeholders only, whose arguments implement both
//! `defmt::Format` and `core::fmt::Display` (integers, `&str`, ...), so the
//! same statement compiles for either backend. With the `defmt` feature
//! they are defmt's macros (defmt-rtt on a board, semihosting under QEMU:
//! the board picks the global logger); without it they type-check their
//! arguments and compile to nothing. The calling crate depends on `defmt`
//! itself when it enables the feature (defmt's macros name `::defmt`).

/// An informational log statement.
#[cfg(feature = "defmt")]
#[macro_export]
macro_rules! info {
    ($($t:tt)*) => { ::defmt::info!($($t)*) };
}

/// A warning log statement.
#[cfg(feature = "defmt")]
#[macro_export]
macro_rules! warn {
    ($($t:tt)*) => { ::defmt::warn!($($t)*) };
}

/// An error log statement.
#[cfg(feature = "defmt")]
#[macro_export]
macro_rules! error {
    ($($t:tt)*) => { ::defmt::error!($($t)*) };
}

/// An informational log statement (no backend: checked, then dropped).
#[cfg(not(feature = "defmt"))]
#[macro_export]
macro_rules! info {
    ($($t:tt)*) => { { let _ = ::core::format_args!($($t)*); } };
}

/// A warning log statement (no backend: checked, then dropped).
#[cfg(not(feature = "defmt"))]
#[macro_export]
macro_rules! warn {
    ($($t:tt)*) => { { let _ = ::core::format_args!($($t)*); } };
}

/// An error log statement (no backend: checked, then dropped).
#[cfg(not(feature = "defmt"))]
#[macro_export]
macro_rules! error {
    ($($t:tt)*) => { { let _ = ::core::format_args!($($t)*); } };
}
