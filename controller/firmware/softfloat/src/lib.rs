//! IEEE-754 binary32 arithmetic in integer operations, for processors
//! without an f32 FPU (the Cortex-M3's thumbv7m, rv32imac).
//!
//! Each of [`add`], [`sub`], [`mul`], [`div`] returns the correctly rounded
//! result (round to nearest, ties to even; subnormals in and out; a NaN
//! result is the default quiet NaN `0x7fc0_0000`, as compiler-builtins
//! gives), so it has the same bits as an FPU's instruction and as the
//! compiler's own software routines: a controller that evaluates the same
//! expression in the same order gets the same result on every target.
//! What differs is the cost: the hot path is short (one 32x32->64 multiply
//! and one rounding for a product, four 32-bit divides for a quotient), and
//! the comparisons are two integer compares. The host tests check every
//! operation against the host's hardware f32 on special values, on every
//! exponent pair near the rounding and overflow edges, and on random
//! inputs. [`to_i32`], [`from_i32`] and [`from_u32`] are Rust's `as`
//! conversions between f32 and the 32-bit integers, also checked against the host's.
//!
//! With the feature `aeabi` the crate exports them under the Arm RTABI's
//! names (`__aeabi_fadd` ...): linked into a soft-float Arm image they
//! replace compiler-builtins' routines for every f32 operation the
//! compiler emits.
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]

const SIGN: u32 = 0x8000_0000;
const ABS: u32 = 0x7fff_ffff;
const INF: u32 = 0x7f80_0000;
/// The default quiet NaN (what compiler-builtins returns for an invalid operation).
pub const QNAN: u32 = 0x7fc0_0000;
const MANT: u32 = 0x007f_ffff;
const HIDDEN: u32 = 0x0080_0000;

#[inline(always)]
fn is_nan(a: u32) -> bool {
    a & ABS > INF
}

/// True when `|a|` is 0, infinite or NaN (`|a| - 1` wraps below 0).
#[inline(always)]
fn special(abs: u32) -> bool {
    abs.wrapping_sub(1) >= INF - 1
}

/// `|a|` (finite, nonzero) as `m 2^e` with `m` in [2^23, 2^24).
#[inline(always)]
fn unpack(abs: u32) -> (i32, u32) {
    let e = (abs >> 23) as i32;
    let m = abs & MANT;
    if e != 0 {
        (e - 150, m | HIDDEN)
    } else {
        let s = m.leading_zeros() - 8;
        (-149 - s as i32, m << s)
    }
}

/// The binary32 nearest to `(m + t) 2^e` with sign `sign`, where `m > 0`
/// and `t` is 0 if `sticky` is false, else some value in (0, 1).
#[inline(always)]
fn round_pack(sign: u32, e: i32, m: u64, sticky: bool) -> u32 {
    let lz = m.leading_zeros() as i32;
    let m = m << lz;
    let e = e - lz;
    // m 2^e with bit 63 of m set: the biased exponent if the result is normal.
    let b = e + 63 + 127;
    if b >= 255 {
        return sign | INF;
    }
    let (q, rest, half) = if b >= 1 {
        ((m >> 40) as u32, m & ((1 << 40) - 1), 1u64 << 39)
    } else {
        // Subnormal: m 2^e / 2^-149 = m >> s, s >= 41.
        let s = (-(e + 149)) as u32;
        match s {
            65.. => return sign,
            64 => (0, m, 1 << 63),
            _ => ((m >> s) as u32, m & ((1 << s) - 1), 1 << (s - 1)),
        }
    };
    let up = rest > half || (rest == half && (sticky || q & 1 == 1));
    // A normal q carries its hidden bit into the exponent field (so the
    // field is b - 1 + 1), and a round-up that overflows q moves it on by
    // one, to infinity at the top: both by plain addition.
    let field = if b >= 1 { ((b - 1) as u32) << 23 } else { 0 };
    sign | (field + q + u32::from(up))
}

/// The normal binary32 with sign `sign`, biased exponent `b` (1..=254) and
/// significand `sig / 2^31` (`sig` in [2^31, 2^32), any inexact part
/// below it jammed into its low bits): the hot path's rounding, all in
/// 32-bit operations.
#[inline(always)]
fn round32(sign: u32, b: u32, sig: u32) -> u32 {
    let q = sig >> 8;
    // Round half to even: the low byte plus 0x7f carries out exactly when
    // it is above one half, and when it is one half and q is odd.
    let up = ((sig & 0xff) + 0x7f + (q & 1)) >> 8;
    sign | (((b - 1) << 23) + q + up)
}

/// `a + b` (binary32 bits), correctly rounded.
#[inline(always)]
pub fn add(a: u32, b: u32) -> u32 {
    let (aa, ab) = (a & ABS, b & ABS);
    if !special(aa) && !special(ab) {
        let (x, y) = if aa >= ab { (a, b) } else { (b, a) };
        let (bx, by) = ((x & ABS) >> 23, (y & ABS) >> 23);
        if by != 0 {
            // Both normal (the hot path, 32-bit): significands at bits 29..6,
            // y aligned with the bits shifted out jammed into bit 0
            // (SoftFloat's shift-right-jam); the sum or difference
            // normalized to bit 31.
            let mx = (x & MANT | HIDDEN) << 6;
            let my = (y & MANT | HIDDEN) << 6;
            let d = bx - by;
            let my = if d >= 31 {
                1
            } else {
                let t = my >> d;
                t | u32::from(t << d != my)
            };
            let m = if (x ^ y) & SIGN != 0 {
                mx - my
            } else {
                mx + my
            };
            if m == 0 {
                return 0;
            }
            let lz = m.leading_zeros();
            // The leading bit was at 29 + c: the exponent moves by c = 2 - lz.
            let b = (bx + 2).wrapping_sub(lz);
            if (1..=254).contains(&b) {
                return round32(x & SIGN, b, m << lz);
            }
        }
    } else if ab == 0 && aa.wrapping_sub(1) < INF {
        // x + 0 = x for x nonzero and not NaN (zeros are common operands in
        // a tick: an unloaded foot's force, a support foot's velocity).
        return a;
    } else if aa == 0 && ab.wrapping_sub(1) < INF {
        return b;
    }
    add_slow(a, b)
}

/// [`add`] off the hot path: zeros, subnormals, infinities, NaN, and
/// results that overflow or are subnormal.
#[cold]
#[inline(never)]
fn add_slow(a: u32, b: u32) -> u32 {
    let (aa, ab) = (a & ABS, b & ABS);
    if special(aa) || special(ab) {
        if is_nan(a) || is_nan(b) {
            return QNAN;
        }
        if aa == INF {
            return if ab == INF && (a ^ b) & SIGN != 0 {
                QNAN
            } else {
                a
            };
        }
        if ab == INF {
            return b;
        }
        if aa == 0 {
            // (+0) + (-0) = +0; (-0) + (-0) = -0.
            return if ab == 0 { a & b } else { b };
        }
        return a;
    }
    // x the larger magnitude: its sign is the result's (unless it cancels).
    let (x, y) = if aa >= ab { (a, b) } else { (b, a) };
    let (ex, mx) = unpack(x & ABS);
    let (ey, my) = unpack(y & ABS);
    let d = (ex - ey) as u32;
    let mx = u64::from(mx) << 39;
    let my = u64::from(my) << 39;
    // y aligned to x; the bits shifted out survive as a sticky bit 0, far
    // below the rounding position (only an exponent gap of 0 or 1 can
    // cancel leading bits, and then nothing was shifted out).
    let my = if d >= 63 {
        1
    } else {
        let t = my >> d;
        t | u64::from(t << d != my)
    };
    let m = if (x ^ y) & SIGN != 0 {
        mx - my
    } else {
        mx + my
    };
    if m == 0 {
        return 0;
    }
    round_pack(x & SIGN, ex - 39, m, false)
}

/// `a - b` (binary32 bits), correctly rounded.
#[inline(always)]
pub fn sub(a: u32, b: u32) -> u32 {
    add(a, b ^ SIGN)
}

/// `a * b` (binary32 bits), correctly rounded.
#[inline(always)]
pub fn mul(a: u32, b: u32) -> u32 {
    let sign = (a ^ b) & SIGN;
    let (aa, ab) = (a & ABS, b & ABS);
    let (ea, eb) = (aa >> 23, ab >> 23);
    if ea.wrapping_sub(1) < 254 && eb.wrapping_sub(1) < 254 {
        // Both normal (the hot path): one 32x32->64 multiply of the
        // significands at bits 31..8; the product's high word is in
        // [2^30, 2^32), its low word jams into bit 0.
        let p = u64::from((aa & MANT | HIDDEN) << 8) * u64::from((ab & MANT | HIDDEN) << 8);
        let (hi, lo) = ((p >> 32) as u32, p as u32);
        let hi = hi | u32::from(lo != 0);
        let top = hi >> 31;
        let b = (ea + eb + top).wrapping_sub(127);
        if (1..=254).contains(&b) {
            return round32(sign, b, hi << (1 - top));
        }
    } else if (aa == 0 && ab < INF) || (ab == 0 && aa < INF) {
        // 0 times a finite value: a zero of the product's sign.
        return sign;
    }
    mul_slow(a, b)
}

/// [`mul`] off the hot path.
#[cold]
#[inline(never)]
fn mul_slow(a: u32, b: u32) -> u32 {
    let sign = (a ^ b) & SIGN;
    let (aa, ab) = (a & ABS, b & ABS);
    if special(aa) || special(ab) {
        if is_nan(a) || is_nan(b) {
            return QNAN;
        }
        if aa == INF || ab == INF {
            return if aa == 0 || ab == 0 { QNAN } else { sign | INF };
        }
        return sign;
    }
    let (ea, ma) = unpack(aa);
    let (eb, mb) = unpack(ab);
    round_pack(sign, ea + eb, u64::from(ma) * u64::from(mb), false)
}

/// `a / b` (binary32 bits), correctly rounded.
#[inline(always)]
pub fn div(a: u32, b: u32) -> u32 {
    let sign = (a ^ b) & SIGN;
    let (aa, ab) = (a & ABS, b & ABS);
    let (ea, eb) = (aa >> 23, ab >> 23);
    if ea.wrapping_sub(1) < 254 && eb.wrapping_sub(1) < 254 {
        let (q, r) = quotient(aa & MANT | HIDDEN, ab & MANT | HIDDEN);
        // q in (2^30, 2^32): rounded in 32 bits.
        let top = q >> 31;
        let b = (ea + 126 + top).wrapping_sub(eb);
        if (1..=254).contains(&b) {
            return round32(sign, b, (q | u32::from(r != 0)) << (1 - top));
        }
    }
    div_slow(a, b)
}

/// [`div`] off the hot path.
#[cold]
#[inline(never)]
fn div_slow(a: u32, b: u32) -> u32 {
    let sign = (a ^ b) & SIGN;
    let (aa, ab) = (a & ABS, b & ABS);
    if special(aa) || special(ab) {
        if is_nan(a) || is_nan(b) {
            return QNAN;
        }
        return match (aa, ab) {
            (INF, INF) | (0, 0) => QNAN,
            (INF, _) | (_, 0) => sign | INF,
            _ => sign,
        };
    }
    let (ea, ma) = unpack(aa);
    let (eb, mb) = unpack(ab);
    let (q, r) = quotient(ma, mb);
    round_pack(sign, ea - eb - 31, u64::from(q), r != 0)
}

/// `floor(ma 2^31 / mb)` and the remainder's nonzero-ness, for `ma`, `mb`
/// in [2^23, 2^24).
#[inline(always)]
fn quotient(ma: u32, mb: u32) -> (u32, u32) {
    // q = floor(ma 2^31 / mb), 8 bits at a time by 32-bit division (each
    // partial dividend stays below 2^32 because the remainder is below mb < 2^24).
    let x = ma << 7;
    let q1 = x / mb;
    let x = (x - q1 * mb) << 8;
    let q2 = x / mb;
    let x = (x - q2 * mb) << 8;
    let q3 = x / mb;
    let x = (x - q3 * mb) << 8;
    let q4 = x / mb;
    let r = x - q4 * mb;
    ((q1 << 24) | (q2 << 16) | (q3 << 8) | q4, r)
}

/// `a as i32` (binary32 bits in): truncated toward zero, saturated to
/// `i32::MIN`/`i32::MAX`, 0 for NaN (Rust's `as` conversion).
#[inline(always)]
pub fn to_i32(a: u32) -> i32 {
    let abs = a & ABS;
    let e = abs >> 23;
    if e < 127 {
        // |a| < 1: zeros and subnormals too.
        return 0;
    }
    if e >= 127 + 31 {
        // |a| >= 2^31, infinities, NaN.
        return if abs > INF {
            0
        } else if a & SIGN != 0 {
            i32::MIN
        } else {
            i32::MAX
        };
    }
    // |a| = m 2^(e - 150), the integer part exact in 32 bits (e - 150 <= 7).
    let m = abs & MANT | HIDDEN;
    let v = if e >= 150 {
        m << (e - 150)
    } else {
        m >> (150 - e)
    };
    if a & SIGN != 0 {
        (v as i32).wrapping_neg()
    } else {
        v as i32
    }
}

/// `i as f32` (binary32 bits out), correctly rounded (Rust's `as` conversion).
#[inline(always)]
pub fn from_i32(i: i32) -> u32 {
    (i as u32 & SIGN) | from_u32(i.unsigned_abs())
}

/// `u as f32` (binary32 bits out), correctly rounded (Rust's `as` conversion).
#[inline(always)]
pub fn from_u32(u: u32) -> u32 {
    if u == 0 {
        return 0;
    }
    let lz = u.leading_zeros();
    // u = (u << lz) 2^-lz with bit 31 set: biased exponent 127 + 31 - lz;
    // every bit below the kept 24 is in the low byte, so nothing is lost.
    round32(0, 158 - lz, u << lz)
}

/// A key whose signed order is the order of the (non-NaN) values; +0 and -0 share 0.
#[inline(always)]
fn key(a: u32) -> i32 {
    if a & SIGN != 0 {
        -((a & ABS) as i32)
    } else {
        a as i32
    }
}

/// `a == b` (false if either is NaN; +0 equals -0).
#[inline(always)]
pub fn eq(a: u32, b: u32) -> bool {
    !is_nan(a) && !is_nan(b) && key(a) == key(b)
}

/// `a < b` (false if either is NaN).
#[inline(always)]
pub fn lt(a: u32, b: u32) -> bool {
    !is_nan(a) && !is_nan(b) && key(a) < key(b)
}

/// `a <= b` (false if either is NaN).
#[inline(always)]
pub fn le(a: u32, b: u32) -> bool {
    !is_nan(a) && !is_nan(b) && key(a) <= key(b)
}

/// True if `a` or `b` is NaN.
#[inline(always)]
pub fn unordered(a: u32, b: u32) -> bool {
    is_nan(a) || is_nan(b)
}

/// The Arm RTABI's single-precision routines (feature `aeabi`), for a
/// soft-float image: the compiler calls these names for every f32 `+`,
/// `-`, `*`, `/`, comparison and conversion from and to 32-bit integers
/// (`__aeabi_f2iz`'s out-of-range results are the RTABI's to choose:
/// these saturate, as compiler-builtins' do).
#[cfg(feature = "aeabi")]
#[allow(unsafe_code)]
mod aeabi {
    // SAFETY (every `#[no_mangle]` below): each symbol replaces the
    // compiler-builtins routine of the same name, whose contract (RTABI
    // sections 4.1.1-4.1.2: IEEE-754 binary32 arithmetic, round to nearest,
    // the comparison results 1/0, conversions) it implements exactly, with the same
    // signature in the base (soft-float) procedure call standard that the
    // compiler's calls use; no other code refers to these names. Nothing
    // here touches memory.
    #[no_mangle]
    extern "C" fn __aeabi_fadd(a: f32, b: f32) -> f32 {
        f32::from_bits(super::add(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fsub(a: f32, b: f32) -> f32 {
        f32::from_bits(super::sub(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_frsub(a: f32, b: f32) -> f32 {
        f32::from_bits(super::sub(b.to_bits(), a.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fmul(a: f32, b: f32) -> f32 {
        f32::from_bits(super::mul(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fdiv(a: f32, b: f32) -> f32 {
        f32::from_bits(super::div(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fcmpeq(a: f32, b: f32) -> i32 {
        i32::from(super::eq(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fcmplt(a: f32, b: f32) -> i32 {
        i32::from(super::lt(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fcmple(a: f32, b: f32) -> i32 {
        i32::from(super::le(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fcmpge(a: f32, b: f32) -> i32 {
        i32::from(super::le(b.to_bits(), a.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fcmpgt(a: f32, b: f32) -> i32 {
        i32::from(super::lt(b.to_bits(), a.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_fcmpun(a: f32, b: f32) -> i32 {
        i32::from(super::unordered(a.to_bits(), b.to_bits()))
    }
    #[no_mangle]
    extern "C" fn __aeabi_f2iz(a: f32) -> i32 {
        super::to_i32(a.to_bits())
    }
    #[no_mangle]
    extern "C" fn __aeabi_i2f(i: i32) -> f32 {
        f32::from_bits(super::from_i32(i))
    }
    #[no_mangle]
    extern "C" fn __aeabi_ui2f(u: u32) -> f32 {
        f32::from_bits(super::from_u32(u))
    }
}
