//! Single-precision elementary functions for the tick: range reduction plus
//! minimax polynomials (fitted by this project with a Remez exchange in f64),
//! and a correctly rounded square root.
//!
//! | function | method | error bound (measured in `tests/math.rs`) |
//! |---|---|---|
//! | [`sin_cos`], [`sin`], [`cos`] | Cody-Waite reduction by pi/2 (two-part constant), then odd degree-7 / even degree-6 minimax polynomials on \[-pi/4, pi/4\] (fit error 1.2e-9 / 2.8e-8) | <= 1e-6 absolute for \|x\| <= 1000 (measured 1.4e-7) |
//! | [`atan2`] | octant reduction to \[0, 1\], then `atan(t) = pi/4 + atan((t-1)/(t+1))` above tan(pi/8), odd degree-9 minimax polynomial on \[-tan(pi/8), tan(pi/8)\] (fit error 7e-9); one division | <= 1e-6 absolute (measured 2.7e-7) |
//! | [`sqrt`] | correctly rounded (the IEEE-754 square root, 0.5 ulp): `libm::sqrtf` | 0.5 ulp (host: every f32 checked; each target's self-test checks 13,000 roots bit for bit) |
//!
//! # One result on every target, the cheapest way on each
//! `ticks.csv` must be the same bits on the host and on every processor, so
//! each function is defined by its result, and each target computes that
//! result the way that is cheap there:
//! - sin, cos, atan2 are the polynomials above, evaluated in f32 in exactly
//!   the order written. IEEE-754 makes each `+`, `-`, `*`, `/` correctly
//!   rounded, so the hardware of an FPU, the compiler's software routines
//!   on a processor without one, and the firmware's faster software routines
//!   (`controller/firmware/softfloat`) all give the same bits.
//! - sqrt is correctly rounded, and so unique: `libm::sqrtf` everywhere
//!   (the hardware instruction on x86-64 and AArch64; an integer root
//!   elsewhere: 40-80 instructions on the M4F and M33, 120 on the M3, where
//!   the former multiply-only Newton sqrt cost 1,280 in software floats).
//!
//! Why not `libm` for sin/cos/atan2 or `f32::sqrt`: `libm::sinf`/`cosf`
//! evaluate in f64, software on the M4F and M33; `libm::sqrtf` has no Arm
//! hardware path (libm 0.2.16 selects an arch routine only for x86 SSE2,
//! aarch64 and wasm) and falls back to the integer root; and `f32::sqrt`
//! (`vsqrt.f32` through LLVM's `llvm.sqrt`) is not available from `core` on
//! stable Rust 1.95 (`core_float_math` is unstable), while inline `vsqrt`
//! would need `unsafe`, which this crate forbids.

use crate::float::F;
use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// High part of pi/2 (8 significant bits, so `k * PIO2_HI` is exact for |k| < 2^16).
const PIO2_HI: f32 = 1.570_312_5;
/// Low part of pi/2: `pi/2 - PIO2_HI` rounded to f32 (residual 2.6e-12).
#[allow(clippy::excessive_precision)] // the f64 fit, rounded to f32 by the compiler
const PIO2_LO: f32 = 4.838_267_9e-4;
/// 2/pi.
const FRAC_2_PI: f32 = 0.636_619_75;
/// tan(pi/8), the switch point of the atan reduction.
const TAN_PI_8: f32 = 0.414_213_57;

/// sin(x)/x = S(x^2) on \[-pi/4, pi/4\] (Remez, absolute error of x S 1.2e-9).
#[allow(clippy::excessive_precision)] // the f64 fit, rounded to f32 by the compiler
const SIN: [f32; 4] = [
    0.999_999_986_179_305_7,
    -0.166_666_367_542_672_92,
    0.008_331_584_605_649_466,
    -0.000_194_621_169_307_369_52,
];
/// cos(x) = C(x^2) on \[-pi/4, pi/4\] (Remez, absolute error 2.8e-8).
#[allow(clippy::excessive_precision)] // the f64 fit, rounded to f32 by the compiler
const COS: [f32; 4] = [
    0.999_999_972_423_327_6,
    -0.499_998_566_958_637_6,
    0.041_655_026_884_886_93,
    -0.001_358_590_851_649_239_6,
];
/// atan(t)/t = A(t^2) on \[-tan(pi/8), tan(pi/8)\] (Remez, absolute error of t A 7.1e-9).
#[allow(clippy::excessive_precision)] // the f64 fit, rounded to f32 by the compiler
const ATAN: [f32; 5] = [
    0.999_999_824_804_111_5,
    -0.333_315_827_587_037_7,
    0.199_490_166_636_155_5,
    -0.136_546_643_311_501_32,
    0.074_760_637_025_159_02,
];

/// Round to the nearest integer (ties away from zero); saturates outside i32.
#[inline(always)]
fn round_i32(x: F) -> i32 {
    (x + F(0.5).copysign(x)).to_i32()
}

/// Both sin(x) and cos(x) from one range reduction; NaN for non-finite x.
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    let (s, c) = sin_cos_f(F(x));
    (s.0, c.0)
}

/// [`sin_cos`] in [`F`] arithmetic.
#[inline]
pub(crate) fn sin_cos_f(x: F) -> (F, F) {
    if !x.is_finite() {
        return (F(f32::NAN), F(f32::NAN));
    }
    let k = round_i32(x * F(FRAC_2_PI));
    let kf = F::from_i32(k);
    let r = (x - kf * F(PIO2_HI)) - kf * F(PIO2_LO);
    let u = r * r;
    let s = r * (F(SIN[0]) + u * (F(SIN[1]) + u * (F(SIN[2]) + u * F(SIN[3]))));
    let c = F(COS[0]) + u * (F(COS[1]) + u * (F(COS[2]) + u * F(COS[3])));
    match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin(x) in f32 (see the module table for the error bound).
#[inline]
pub fn sin(x: f32) -> f32 {
    sin_cos(x).0
}

/// cos(x) in f32 (see the module table for the error bound).
#[inline]
pub fn cos(x: f32) -> f32 {
    sin_cos(x).1
}

/// atan2(y, x) in (-pi, pi], the angle of the vector (x, y); NaN if either is NaN.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    atan2_f(F(y), F(x)).0
}

/// [`atan2`] in [`F`] arithmetic.
#[inline]
pub(crate) fn atan2_f(y: F, x: F) -> F {
    if y.is_nan() || x.is_nan() {
        return F(f32::NAN);
    }
    let ax = x.abs();
    let ay = y.abs();
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // num <= den; angle of (den, num) in [0, pi/4].
    let a = if den == F(0.0) {
        F(0.0)
    } else if den.is_infinite() {
        if num.is_infinite() {
            F(FRAC_PI_4)
        } else {
            F(0.0)
        }
    } else if num > F(TAN_PI_8) * den {
        F(FRAC_PI_4) + atan_poly((num - den) / (num + den))
    } else {
        atan_poly(num / den)
    };
    let a = if swap { F(FRAC_PI_2) - a } else { a };
    let a = if x.is_sign_negative() { F(PI) - a } else { a };
    a.copysign(y)
}

/// atan(t) for |t| <= tan(pi/8).
#[inline(always)]
fn atan_poly(t: F) -> F {
    let u = t * t;
    t * (F(ATAN[0]) + u * (F(ATAN[1]) + u * (F(ATAN[2]) + u * (F(ATAN[3]) + u * F(ATAN[4])))))
}

/// The correctly rounded square root (IEEE-754 `squareRoot`); NaN for
/// negative or NaN input, +inf for +inf, -0 for -0. `libm::sqrtf` on every
/// target: the hardware instruction on x86-64 and AArch64, elsewhere an
/// integer table-and-Goldschmidt root that is correctly rounded too (40 to
/// 80 instructions on the M4F and M33, 120 on the M3).
#[inline]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}
