//! `F<N>`: N f64 lanes, one per leg of a block, as a plain array with element-wise operations.
//!
//! Every operation is the IEEE operation of the scalar code applied lane by lane (no FMA, no
//! reassociation), so a lane's result does not depend on N or on the instruction set. LLVM turns
//! the loops into SSE2 (N = 2, baseline) or AVX2 (N = 4, inside the `dispatch.rs` entry points).

// Index loops over 0..N: the form LLVM turns into one vector instruction per operation.
#![allow(clippy::needless_range_loop)]

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// N lanes of f64.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct F<const N: usize>(pub [f64; N]);

impl<const N: usize> Default for F<N> {
    fn default() -> Self {
        F([0.0; N])
    }
}

/// Applies `f` lane by lane.
#[inline(always)]
fn map<const N: usize>(a: F<N>, f: impl Fn(f64) -> f64) -> F<N> {
    let mut r = a.0;
    for x in &mut r {
        *x = f(*x);
    }
    F(r)
}

/// Combines `a` and `b` lane by lane with `f`.
#[inline(always)]
fn zip<const N: usize>(a: F<N>, b: F<N>, f: impl Fn(f64, f64) -> f64) -> F<N> {
    let mut r = a.0;
    for i in 0..N {
        r[i] = f(a.0[i], b.0[i]);
    }
    F(r)
}

impl<const N: usize> F<N> {
    /// All lanes `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> F<N> {
        F([x; N])
    }

    /// Lane mask: all-ones bits where `b` is true (for [`F::blend`]).
    #[inline(always)]
    pub fn mask(b: [bool; N]) -> F<N> {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f64::from_bits(if b[i] { u64::MAX } else { 0 });
        }
        F(r)
    }

    /// `self` is a mask: `t` where set, `f` elsewhere (bitwise select).
    #[inline(always)]
    pub fn blend(self, t: F<N>, f: F<N>) -> F<N> {
        // Masks are all ones or all zeros per lane: the sign bit decides (x86 `blendvpd`).
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = if (self.0[i].to_bits() as i64) < 0 {
                t.0[i]
            } else {
                f.0[i]
            };
        }
        F(r)
    }

    /// Mask `self & o` (lane masks).
    #[inline(always)]
    pub fn and(self, o: F<N>) -> F<N> {
        let (a, b) = (self.bits(), o.bits());
        F::from_bits(std::array::from_fn(|i| a[i] & b[i]))
    }

    /// Mask `self | o` (lane masks).
    #[inline(always)]
    pub fn or(self, o: F<N>) -> F<N> {
        let (a, b) = (self.bits(), o.bits());
        F::from_bits(std::array::from_fn(|i| a[i] | b[i]))
    }

    /// Mask `!self` (lane masks).
    #[inline(always)]
    pub fn not(self) -> F<N> {
        F::from_bits(self.bits().map(|a| !a))
    }

    /// Whether every lane of the mask `self` is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.bits().iter().fold(u64::MAX, |a, b| a & b) == u64::MAX
    }

    /// Mask of `self >= o` (clear where either is NaN).
    #[inline(always)]
    pub fn ge(self, o: F<N>) -> F<N> {
        let mut b = [false; N];
        for i in 0..N {
            b[i] = self.0[i] >= o.0[i];
        }
        F::mask(b)
    }

    /// Mask of `self == o` (clear where either is NaN).
    #[inline(always)]
    pub fn eq(self, o: F<N>) -> F<N> {
        let mut b = [false; N];
        for i in 0..N {
            b[i] = self.0[i] == o.0[i];
        }
        F::mask(b)
    }

    /// Whether lane `l` of the mask `self` is set.
    #[inline(always)]
    pub fn lane(self, l: usize) -> bool {
        self.0[l].to_bits() != 0
    }

    /// Mask of `self > o`.
    #[inline(always)]
    pub fn gt(self, o: F<N>) -> F<N> {
        let mut b = [false; N];
        for i in 0..N {
            b[i] = self.0[i] > o.0[i];
        }
        F::mask(b)
    }

    /// `self > o ? self : o` per lane (x86 `maxpd`; the second operand on NaN).
    #[inline(always)]
    pub fn fast_max(self, o: F<N>) -> F<N> {
        zip(self, o, |a, b| if a > b { a } else { b })
    }

    /// `self < o ? self : o` per lane (x86 `minpd`).
    #[inline(always)]
    pub fn fast_min(self, o: F<N>) -> F<N> {
        zip(self, o, |a, b| if a < b { a } else { b })
    }

    /// |x| per lane.
    #[inline(always)]
    pub fn abs(self) -> F<N> {
        map(self, f64::abs)
    }

    /// Bits per lane.
    #[inline(always)]
    pub fn bits(self) -> [u64; N] {
        let mut r = [0; N];
        for i in 0..N {
            r[i] = self.0[i].to_bits();
        }
        r
    }

    /// From bits per lane.
    #[inline(always)]
    pub fn from_bits(b: [u64; N]) -> F<N> {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f64::from_bits(b[i]);
        }
        F(r)
    }

    /// Whether any lane of the mask `self` is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.bits().iter().fold(0, |a, b| a | b) != 0
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for F<N> {
            type Output = F<N>;
            #[inline(always)]
            fn $f(self, o: F<N>) -> F<N> {
                zip(self, o, |a, b| a $op b)
            }
        }
        impl<const N: usize> $tr<f64> for F<N> {
            type Output = F<N>;
            #[inline(always)]
            fn $f(self, o: f64) -> F<N> {
                map(self, |a| a $op o)
            }
        }
    };
}

binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl<const N: usize> Neg for F<N> {
    type Output = F<N>;
    #[inline(always)]
    fn neg(self) -> F<N> {
        map(self, |a| -a)
    }
}

impl<const N: usize> AddAssign for F<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: F<N>) {
        *self = *self + o;
    }
}

impl<const N: usize> SubAssign for F<N> {
    #[inline(always)]
    fn sub_assign(&mut self, o: F<N>) {
        *self = *self - o;
    }
}
