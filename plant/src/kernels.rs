//! The two heavy leaves of a plant step, the kinematics and the right-hand side of eq. (6)
//! (`block::kinematics`, `block::rhs`), compiled once per lane width and instruction set and
//! called from the step, not inlined into it.
//!
//! A step evaluates them at up to a dozen places (the stages of RK2 and RK4, the located
//! backlash closures, the end-of-step evaluation). Inlined at every one, as the rest of the
//! step is, they made each width's step several hundred kilobytes of code, most of the
//! plant's build time. A call costs a few cycles beside an evaluation of N legs.
//!
//! [`Avx2`] is the proof that the CPU runs AVX2 (only [`Avx2::detect`] makes one), so the
//! AVX2 kernels are safe to call through it.

use crate::block::{self, BlockMode, Consts, Extra, Kin, Out};
use crate::dynamics::Chain;
use crate::lanes::{PowRef, TrigRef};
use crate::leg::Params;
use crate::simd::F;
use crate::state::BlockState;

/// The kernels of one lane width `N` for one instruction set.
pub(crate) trait Kernels<const N: usize>: Copy {
    /// `block::kinematics`: foot position, velocity and J_F of the block's legs.
    fn kinematics(
        self,
        ch: &Chain,
        k: &Consts,
        s: &BlockState<N>,
        trig: &mut [TrigRef<N>; 2],
    ) -> Kin<N>;

    /// `block::rhs`: eq. (6), the state derivative into `d` and the torque terms.
    #[allow(clippy::too_many_arguments)]
    fn rhs(
        self,
        p: &Params,
        k: &Consts,
        s: &BlockState<N>,
        pm: &BlockMode<N>,
        f_body: [F<N>; 2],
        kin: &Kin<N>,
        pow: &mut [PowRef<N>; 2],
        d: &mut BlockState<N>,
    ) -> Extra<N>;

    /// A Runge-Kutta stage: the kinematics and `block::rhs` at `s`, the derivative alone
    /// into `d` (what only the torque terms or the outputs need is not computed).
    #[allow(clippy::too_many_arguments)]
    fn stage<O: Out<N>>(
        self,
        p: &Params,
        k: &Consts,
        s: &BlockState<N>,
        pm: &BlockMode<N>,
        f_body: [F<N>; 2],
        trig: &mut [TrigRef<N>; 2],
        pow: &mut [PowRef<N>; 2],
        d: O,
    );
}

/// The portable kernels: SSE2 pairs on x86_64 (its baseline), the same code elsewhere.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

/// Proof that this CPU runs AVX2: only [`Avx2::detect`] makes one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2 {
    _detected: (),
}

impl Avx2 {
    /// `Some` if this CPU runs AVX2 (detected at run time).
    pub(crate) fn detect() -> Option<Avx2> {
        #[cfg(target_arch = "x86_64")]
        let yes = std::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let yes = false;
        yes.then_some(Avx2 { _detected: () })
    }
}

/// The kernels of width `$n` for `$ty`, in module `$m` (a codegen unit of its own), each
/// function compiled with the attributes `$tf` (the instruction set).
macro_rules! kernels {
    ($ty:ty, $n:literal, $m:ident, $(#[$tf:meta])*) => {
        mod $m {
            use super::*;

            $(#[$tf])*
            #[inline(never)]
            pub(super) fn kinematics(
                ch: &Chain,
                k: &Consts,
                s: &BlockState<$n>,
                trig: &mut [TrigRef<$n>; 2],
            ) -> Kin<$n> {
                block::kinematics(ch, k, s, trig)
            }

            $(#[$tf])*
            #[inline(never)]
            #[allow(clippy::too_many_arguments)]
            pub(super) fn rhs(
                p: &Params,
                k: &Consts,
                s: &BlockState<$n>,
                pm: &BlockMode<$n>,
                f_body: [F<$n>; 2],
                kin: &Kin<$n>,
                pow: &mut [PowRef<$n>; 2],
                d: &mut BlockState<$n>,
            ) -> Extra<$n> {
                block::rhs(p, k, s, pm, f_body, kin, pow, d)
            }

            $(#[$tf])*
            #[inline(never)]
            #[allow(clippy::too_many_arguments)]
            pub(super) fn stage<O: Out<$n>>(
                p: &Params,
                k: &Consts,
                s: &BlockState<$n>,
                pm: &BlockMode<$n>,
                f_body: [F<$n>; 2],
                trig: &mut [TrigRef<$n>; 2],
                pow: &mut [PowRef<$n>; 2],
                d: O,
            ) {
                let kin = block::kinematics(&p.chain, k, s, trig);
                block::rhs(p, k, s, pm, f_body, &kin, pow, d);
            }
        }

        impl Kernels<$n> for $ty {
            #[inline(always)]
            #[allow(unused_unsafe)]
            fn kinematics(
                self,
                ch: &Chain,
                k: &Consts,
                s: &BlockState<$n>,
                trig: &mut [TrigRef<$n>; 2],
            ) -> Kin<$n> {
                // SAFETY: sound: for `Avx2` the value `self` exists only if `Avx2::detect`
                // found AVX2 on this CPU; the portable kernels need nothing.
                unsafe { $m::kinematics(ch, k, s, trig) }
            }

            #[inline(always)]
            #[allow(unused_unsafe)]
            fn rhs(
                self,
                p: &Params,
                k: &Consts,
                s: &BlockState<$n>,
                pm: &BlockMode<$n>,
                f_body: [F<$n>; 2],
                kin: &Kin<$n>,
                pow: &mut [PowRef<$n>; 2],
                d: &mut BlockState<$n>,
            ) -> Extra<$n> {
                // SAFETY: sound for the same reason.
                unsafe { $m::rhs(p, k, s, pm, f_body, kin, pow, d) }
            }

            #[inline(always)]
            #[allow(unused_unsafe)]
            fn stage<O: Out<$n>>(
                self,
                p: &Params,
                k: &Consts,
                s: &BlockState<$n>,
                pm: &BlockMode<$n>,
                f_body: [F<$n>; 2],
                trig: &mut [TrigRef<$n>; 2],
                pow: &mut [PowRef<$n>; 2],
                d: O,
            ) {
                // SAFETY: sound for the same reason.
                unsafe { $m::stage(p, k, s, pm, f_body, trig, pow, d) }
            }
        }
    };
}

kernels!(Portable, 2, portable2,);
kernels!(Avx2, 4, avx2_4, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]);
kernels!(Avx2, 8, avx2_8, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]);
kernels!(Avx2, 12, avx2_12, #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]);
