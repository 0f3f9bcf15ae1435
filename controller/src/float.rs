//! [`F`]: an f32 whose `+ - * /`, comparisons and conversions are IEEE-754's
//! (correctly rounded, round to nearest even), computed the target's
//! cheapest way.
//!
//! With an f32 FPU (and on the host) every operation is the plain `f32`
//! operator, so the code is what the operators give. Without one (the
//! Cortex-M3's `thumbv7m-none-eabi`, `riscv32imac`, or anywhere with the
//! feature `soft-float`; build.rs sets `cfg(soft_float)`) each operation is
//! `firmware_softfloat`'s integer routine, inlined: the compiler's own
//! calls to the soft-float ABI (`__aeabi_fmul` ...) cost a call, a frame
//! and register moves per operation, and cannot fold a constant operand's
//! unpacking, which inlining does. The results are the same bits either
//! way (IEEE-754 defines them; `firmware-softfloat`'s host tests check
//! every routine against the x86 FPU), so `ticks.csv` does not depend on
//! which path a target takes. NaN results are a quiet NaN on both paths
//! (the payload may differ; the tick never lets a NaN reach its output).
//!
//! The hot code of a tick (the math functions, the fractional filter, the
//! inverse kinematics and the law) computes in `F`; the rest uses `f32`.

use core::cmp::Ordering;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// An f32 value with the target's cheapest IEEE-754 arithmetic (the unit is the quantity's).
#[derive(Debug, Clone, Copy, Default)]
pub struct F(pub f32);

#[cfg(soft_float)]
use firmware_softfloat as sf;

impl F {
    /// The f32.
    #[inline(always)]
    pub fn get(self) -> f32 {
        self.0
    }

    /// |x| (clears the sign bit).
    #[inline(always)]
    pub fn abs(self) -> F {
        #[cfg(soft_float)]
        {
            F(f32::from_bits(self.0.to_bits() & 0x7fff_ffff))
        }
        #[cfg(not(soft_float))]
        {
            F(self.0.abs())
        }
    }

    /// |x| with the sign of `sign`.
    #[inline(always)]
    pub fn copysign(self, sign: F) -> F {
        #[cfg(soft_float)]
        {
            F(f32::from_bits(
                self.0.to_bits() & 0x7fff_ffff | sign.0.to_bits() & 0x8000_0000,
            ))
        }
        #[cfg(not(soft_float))]
        {
            F(self.0.copysign(sign.0))
        }
    }

    /// Whether the sign bit is set (-0 and negative NaNs included).
    #[inline(always)]
    pub fn is_sign_negative(self) -> bool {
        self.0.to_bits() & 0x8000_0000 != 0
    }

    /// Whether x is NaN.
    #[inline(always)]
    pub fn is_nan(self) -> bool {
        #[cfg(soft_float)]
        {
            self.0.to_bits() & 0x7fff_ffff > 0x7f80_0000
        }
        #[cfg(not(soft_float))]
        {
            self.0.is_nan()
        }
    }

    /// Whether x is neither infinite nor NaN.
    #[inline(always)]
    pub fn is_finite(self) -> bool {
        #[cfg(soft_float)]
        {
            self.0.to_bits() & 0x7fff_ffff < 0x7f80_0000
        }
        #[cfg(not(soft_float))]
        {
            self.0.is_finite()
        }
    }

    /// Whether x is +inf or -inf.
    #[inline(always)]
    pub fn is_infinite(self) -> bool {
        #[cfg(soft_float)]
        {
            self.0.to_bits() & 0x7fff_ffff == 0x7f80_0000
        }
        #[cfg(not(soft_float))]
        {
            self.0.is_infinite()
        }
    }

    /// `x as i32`: truncated toward zero, saturated, 0 for NaN.
    #[inline(always)]
    pub fn to_i32(self) -> i32 {
        #[cfg(soft_float)]
        {
            sf::to_i32(self.0.to_bits())
        }
        #[cfg(not(soft_float))]
        {
            self.0 as i32
        }
    }

    /// `i as f32`, correctly rounded.
    #[inline(always)]
    pub fn from_i32(i: i32) -> F {
        #[cfg(soft_float)]
        {
            F(f32::from_bits(sf::from_i32(i)))
        }
        #[cfg(not(soft_float))]
        {
            F(i as f32)
        }
    }

    /// `u as f32`, correctly rounded.
    #[inline(always)]
    pub fn from_u32(u: u32) -> F {
        #[cfg(soft_float)]
        {
            F(f32::from_bits(sf::from_u32(u)))
        }
        #[cfg(not(soft_float))]
        {
            F(u as f32)
        }
    }

    /// x clamped to \[lo, hi\] (`f32::clamp`: NaN stays NaN; `lo <= hi` is the caller's).
    #[inline(always)]
    pub fn clamp(self, lo: F, hi: F) -> F {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
}

/// One binary operation: the operator with an FPU, the inlined routine without.
macro_rules! binary {
    ($trait:ident, $method:ident, $op:tt, $soft:ident) => {
        impl $trait for F {
            type Output = F;
            #[inline(always)]
            fn $method(self, rhs: F) -> F {
                #[cfg(soft_float)]
                {
                    F(f32::from_bits(sf::$soft(self.0.to_bits(), rhs.0.to_bits())))
                }
                #[cfg(not(soft_float))]
                {
                    F(self.0 $op rhs.0)
                }
            }
        }
    };
}

binary!(Add, add, +, add);
binary!(Sub, sub, -, sub);
binary!(Mul, mul, *, mul);
binary!(Div, div, /, div);

impl Neg for F {
    type Output = F;
    #[inline(always)]
    fn neg(self) -> F {
        F(-self.0)
    }
}

impl PartialEq for F {
    #[inline(always)]
    fn eq(&self, other: &F) -> bool {
        #[cfg(soft_float)]
        {
            sf::eq(self.0.to_bits(), other.0.to_bits())
        }
        #[cfg(not(soft_float))]
        {
            self.0 == other.0
        }
    }
}

impl PartialOrd for F {
    #[inline(always)]
    fn partial_cmp(&self, other: &F) -> Option<Ordering> {
        if self < other {
            Some(Ordering::Less)
        } else if self > other {
            Some(Ordering::Greater)
        } else if self == other {
            Some(Ordering::Equal)
        } else {
            None
        }
    }

    #[inline(always)]
    fn lt(&self, other: &F) -> bool {
        #[cfg(soft_float)]
        {
            sf::lt(self.0.to_bits(), other.0.to_bits())
        }
        #[cfg(not(soft_float))]
        {
            self.0 < other.0
        }
    }

    #[inline(always)]
    fn le(&self, other: &F) -> bool {
        #[cfg(soft_float)]
        {
            sf::le(self.0.to_bits(), other.0.to_bits())
        }
        #[cfg(not(soft_float))]
        {
            self.0 <= other.0
        }
    }

    #[inline(always)]
    fn gt(&self, other: &F) -> bool {
        other < self
    }

    #[inline(always)]
    fn ge(&self, other: &F) -> bool {
        other <= self
    }
}
