//! Run-time choice of the lane width: blocks of four legs in AVX2 registers when the CPU has
//! AVX2, else pairs in SSE2 registers (the x86_64 baseline; other targets run the same code).
//!
//! Both paths are the same generic source (`integrate.rs`, `block.rs`, `lanes.rs`) on `F<N>`
//! lanes: element-wise IEEE operations without FMA, so they give the same bits (tested).

use crate::blocks::{Blocks, Core};
use crate::guard::Divergence;
use crate::integrate::{finish_eval, step};

/// Which SIMD path steps the plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dispatch {
    /// Two legs per register (SSE2, any x86_64; portable elsewhere).
    Sse2,
    /// Four legs per register (AVX2, detected at run time).
    Avx2,
}

impl Dispatch {
    /// The widest path this CPU runs.
    pub fn detect() -> Dispatch {
        if Dispatch::Avx2.available() {
            Dispatch::Avx2
        } else {
            Dispatch::Sse2
        }
    }

    /// Whether this CPU can run the path.
    pub fn available(self) -> bool {
        match self {
            Dispatch::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            Dispatch::Avx2 => std::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Dispatch::Avx2 => false,
        }
    }
}

/// The per-block data at the chosen width. Only [`Engine::new`] builds it.
#[derive(Debug, Clone)]
pub(crate) enum Engine {
    Sse2(Blocks<2>),
    /// Invariant (both AVX2 variants): built only after `Dispatch::Avx2.available()` returned true.
    Avx2(Blocks<4>),
    /// Eight legs per block (two registers whose dependency chains interleave), n = 6, 8 and n > 12.
    Avx2x8(Blocks<8>),
    /// Twelve legs per block (three registers), n = 10, 12.
    Avx2x12(Blocks<12>),
}

impl Engine {
    /// Blocks for `d`. Panics if the CPU cannot run `d`.
    pub(crate) fn new(
        d: Dispatch,
        legs: &[crate::state::LegState],
        mode: &[crate::state::LegMode],
    ) -> Engine {
        assert!(
            d.available(),
            "{d:?} requested but this CPU does not support it"
        );
        match d {
            Dispatch::Sse2 => Engine::Sse2(Blocks::new(legs, mode)),
            Dispatch::Avx2 if legs.len() <= 4 => Engine::Avx2(Blocks::new(legs, mode)),
            Dispatch::Avx2 if (9..=12).contains(&legs.len()) => {
                Engine::Avx2x12(Blocks::new(legs, mode))
            }
            Dispatch::Avx2 => Engine::Avx2x8(Blocks::new(legs, mode)),
        }
    }

    /// The path in use.
    pub(crate) fn dispatch(&self) -> Dispatch {
        match self {
            Engine::Sse2(_) => Dispatch::Sse2,
            Engine::Avx2(_) | Engine::Avx2x8(_) | Engine::Avx2x12(_) => Dispatch::Avx2,
        }
    }

    /// One integration step.
    #[inline]
    pub(crate) fn step(&mut self, core: &mut Core) -> Result<(), Divergence> {
        match self {
            Engine::Sse2(b) => sse2::step2(core, b),
            // SAFETY: sound: an `Avx2` engine exists only if `Dispatch::available` detected
            // AVX2 at run time (`Engine::new` asserts it), so the CPU executes AVX2 code.
            Engine::Avx2(b) => unsafe { avx2::step4(core, b) },
            // SAFETY: sound for the same reason.
            Engine::Avx2x8(b) => unsafe { avx2::step8(core, b) },
            // SAFETY: sound for the same reason.
            Engine::Avx2x12(b) => unsafe { avx2::step12(core, b) },
        }
    }

    /// The end-of-step evaluation alone (events, outputs, k1), as after a step.
    pub(crate) fn finish_eval(&mut self, core: &mut Core) -> Result<(), Divergence> {
        match self {
            Engine::Sse2(b) => sse2::finish2(core, b),
            // SAFETY: sound: as in `step`, AVX2 was detected before this engine was built.
            Engine::Avx2(b) => unsafe { avx2::finish4(core, b) },
            // SAFETY: sound for the same reason.
            Engine::Avx2x8(b) => unsafe { avx2::finish8(core, b) },
            // SAFETY: sound for the same reason.
            Engine::Avx2x12(b) => unsafe { avx2::finish12(core, b) },
        }
    }
}

/// One module per entry point: the compiler gives each module its own codegen unit, so the
/// large, fully inlined steps of each width are optimised in parallel, not one after another.
macro_rules! entries {
    ($($(#[$attr:meta])* [$($q:tt)*] fn $name:ident($n:literal) = $body:path;)*) => {$(
        mod $name {
            use super::*;
            $(#[$attr])*
            #[inline(never)]
            pub(crate) $($q)* fn $name(core: &mut Core, b: &mut Blocks<$n>) -> Result<(), Divergence> {
                $body(core, b)
            }
        }
        pub(super) use $name::$name;
    )*};
}

/// The SSE2 path (two legs per register), each entry in a module of its own (see `entries`).
mod sse2 {
    use super::*;
    entries! {
        /// `integrate::step` on pairs (SSE2, the x86_64 baseline; portable elsewhere).
        [] fn step2(2) = step;
        /// `integrate::finish_eval` on pairs.
        [] fn finish2(2) = finish_eval;
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    entries! {
        /// `integrate::step` on blocks of four, compiled for AVX2.
        #[target_feature(enable = "avx2")] [] fn step4(4) = step;
        /// `integrate::finish_eval` on blocks of four, compiled for AVX2.
        #[target_feature(enable = "avx2")] [] fn finish4(4) = finish_eval;
        /// `integrate::step` on blocks of eight, compiled for AVX2.
        #[target_feature(enable = "avx2")] [] fn step8(8) = step;
        /// `integrate::finish_eval` on blocks of eight, compiled for AVX2.
        #[target_feature(enable = "avx2")] [] fn finish8(8) = finish_eval;
        /// `integrate::step` on blocks of twelve, compiled for AVX2.
        #[target_feature(enable = "avx2")] [] fn step12(12) = step;
        /// `integrate::finish_eval` on blocks of twelve, compiled for AVX2.
        #[target_feature(enable = "avx2")] [] fn finish12(12) = finish_eval;
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod avx2 {
    use super::*;
    entries! {
        /// Never called: `Dispatch::Avx2` is unavailable off x86_64.
        [unsafe] fn step4(4) = step;
        /// Never called.
        [unsafe] fn finish4(4) = finish_eval;
        /// Never called.
        [unsafe] fn step8(8) = step;
        /// Never called.
        [unsafe] fn finish8(8) = finish_eval;
        /// Never called.
        [unsafe] fn step12(12) = step;
        /// Never called.
        [unsafe] fn finish12(12) = finish_eval;
    }
}
