//! Run-time choice of the lane width: blocks of four legs in AVX2 registers when the CPU has
//! AVX2, else pairs in SSE2 registers (the x86_64 baseline; other targets run the same code).
//!
//! Both paths are the same generic source (`integrate.rs`, `block.rs`, `lanes.rs`) on `F<N>`
//! lanes: element-wise IEEE operations without FMA, so they give the same bits (tested).

use crate::blocks::{Blocks, Core};
use crate::guard::Divergence;
use crate::integrate::{finish_eval, step};
use crate::kernels::{Avx2, Portable};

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
            Dispatch::Avx2 => Avx2::detect().is_some(),
        }
    }
}

/// The per-block data at the chosen width, with the proof of AVX2 where it runs AVX2 code.
/// Only [`Engine::new`] builds it.
#[derive(Debug, Clone)]
pub(crate) enum Engine {
    Sse2(Blocks<2>),
    Avx2(Blocks<4>, Avx2),
    /// Eight legs per block (two registers whose dependency chains interleave), n = 6, 8 and n > 12.
    Avx2x8(Blocks<8>, Avx2),
    /// Twelve legs per block (three registers), n = 10, 12.
    Avx2x12(Blocks<12>, Avx2),
}

impl Engine {
    /// Blocks for `d`. Panics if the CPU cannot run `d`.
    pub(crate) fn new(
        d: Dispatch,
        legs: &[crate::state::LegState],
        mode: &[crate::state::LegMode],
    ) -> Engine {
        let avx2 = || Avx2::detect().expect("Dispatch::Avx2 requested but this CPU has no AVX2");
        match d {
            Dispatch::Sse2 => Engine::Sse2(Blocks::new(legs, mode)),
            Dispatch::Avx2 if legs.len() <= 4 => Engine::Avx2(Blocks::new(legs, mode), avx2()),
            Dispatch::Avx2 if (9..=12).contains(&legs.len()) => {
                Engine::Avx2x12(Blocks::new(legs, mode), avx2())
            }
            Dispatch::Avx2 => Engine::Avx2x8(Blocks::new(legs, mode), avx2()),
        }
    }

    /// The path in use.
    pub(crate) fn dispatch(&self) -> Dispatch {
        match self {
            Engine::Sse2(_) => Dispatch::Sse2,
            Engine::Avx2(..) | Engine::Avx2x8(..) | Engine::Avx2x12(..) => Dispatch::Avx2,
        }
    }

    /// One integration step.
    #[inline]
    pub(crate) fn step(&mut self, core: &mut Core) -> Result<(), Divergence> {
        match self {
            Engine::Sse2(b) => entry::step2(core, b, Portable),
            Engine::Avx2(b, t) => entry::step4(core, b, *t),
            Engine::Avx2x8(b, t) => entry::step8(core, b, *t),
            Engine::Avx2x12(b, t) => entry::step12(core, b, *t),
        }
    }

    /// The end-of-step evaluation alone (events, outputs, k1), as after a step.
    pub(crate) fn finish_eval(&mut self, core: &mut Core) -> Result<(), Divergence> {
        match self {
            Engine::Sse2(b) => entry::finish2(core, b, Portable),
            Engine::Avx2(b, t) => entry::finish4(core, b, *t),
            Engine::Avx2x8(b, t) => entry::finish8(core, b, *t),
            Engine::Avx2x12(b, t) => entry::finish12(core, b, *t),
        }
    }
}

/// The entry points: `integrate::step` and `integrate::finish_eval` at each width, compiled
/// for its instruction set (what they inline runs as AVX2 code too), each in a module of its
/// own so that each is a codegen unit of its own and they are optimised in parallel.
mod entry {
    use super::*;

    macro_rules! entries {
        ($($name:ident($n:literal, $k:ty) = $body:path, $(#[$tf:meta])*;)*) => {$(
            mod $name {
                use super::*;

                $(#[$tf])*
                #[inline(never)]
                fn run(core: &mut Core, b: &mut Blocks<$n>, k: $k) -> Result<(), Divergence> {
                    $body(core, b, k)
                }

                #[inline(always)]
                #[allow(unused_unsafe)]
                pub(crate) fn $name(
                    core: &mut Core,
                    b: &mut Blocks<$n>,
                    k: $k,
                ) -> Result<(), Divergence> {
                    // SAFETY: sound: an `Avx2` value `k` exists only if `Avx2::detect` found
                    // AVX2 on this CPU; the portable path needs nothing.
                    unsafe { run(core, b, k) }
                }
            }
            pub(super) use $name::$name;
        )*};
    }

    entries! {
        step2(2, Portable) = step,;
        finish2(2, Portable) = finish_eval,;
        step4(4, Avx2) = step, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))];
        finish4(4, Avx2) = finish_eval, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))];
        step8(8, Avx2) = step, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))];
        finish8(8, Avx2) = finish_eval, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))];
        step12(12, Avx2) = step, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))];
        finish12(12, Avx2) = finish_eval, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))];
    }
}
