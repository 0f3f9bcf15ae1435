//! Lane versions of the `fastmath` kernels, operation for operation the same.
//!
//! All legs of a block are evaluated at once; every lane performs exactly the IEEE operations
//! of the scalar kernel, so results are bit-identical to `fastmath`. Rounding, quadrant and
//! exponent handling use the bits of the 1.5 * 2^52 shifter instead of float-integer
//! conversions, so they stay in vector registers.
//!
//! The step itself uses [`sin_cos_cached`] and [`pow_cached`]: short polynomials around a
//! reference point (a grid angle, the centre of a depth cell) whose `fastmath` value is cached
//! per block. They are not `fastmath`'s bits, but each lane's result is a function of its own
//! argument alone, so they too do not depend on the block width or on the history.

// Index loops over 0..N: the form LLVM turns into one vector instruction per operation.
#![allow(clippy::needless_range_loop)]

use crate::fastmath;
use crate::simd::F;
use std::f64::consts::{FRAC_PI_2, LN_2};

/// Splat of a constant.
#[inline(always)]
pub fn splat<const N: usize>(x: f64) -> F<N> {
    F::splat(x)
}

/// Lanes of a row of [`Tables`]: the widest block.
pub const W: usize = 16;

/// Polynomial coefficients as rows of `W` equal lanes, read through a pointer the compiler
/// cannot see through (`Consts::tables`), so that each coefficient is an operand in memory
/// of the multiply-add instead of a broadcast into a register of its own.
#[derive(Debug)]
#[repr(align(64))]
pub struct Tables {
    ln: [[f64; W]; fastmath::LN.len()],
    exp: [[f64; W]; fastmath::EXP.len()],
    /// GRID, SHIFT, 1 / GRID, 1/24, 1/2, 1/120, 1/6 for [`sin_cos_cached`].
    grid: [[f64; W]; 7],
}

/// Rows of `W` copies of each coefficient.
pub const fn rows<const K: usize>(c: [f64; K]) -> [[f64; W]; K] {
    let mut r = [[0.0; W]; K];
    let mut i = 0;
    while i < K {
        r[i] = [c[i]; W];
        i += 1;
    }
    r
}

/// The coefficient rows of `fastmath`'s kernels.
pub static TABLES: Tables = Tables {
    ln: rows(fastmath::LN),
    exp: rows(fastmath::EXP),
    grid: rows([
        GRID,
        SHIFT,
        1.0 / GRID,
        1.0 / 24.0,
        0.5,
        1.0 / 120.0,
        1.0 / 6.0,
    ]),
};

/// The first N lanes of a row.
#[inline(always)]
fn load<const N: usize>(r: &[f64; W]) -> F<N> {
    const { assert!(N <= W) };
    F(std::array::from_fn(|l| r[l]))
}

/// Horner's rule on coefficient rows, highest first (the operations of [`horner`]).
#[inline(always)]
fn horner_rows<const N: usize>(c: &[[f64; W]], x: F<N>) -> F<N> {
    let mut p = load(&c[0]);
    for k in &c[1..] {
        p = x * p + load(k);
    }
    p
}

/// The round-to-nearest shifter 1.5 * 2^52: for |x| < 2^51, `x + SHIFT` holds round(x) in its low bits.
const SHIFT: f64 = 6_755_399_441_055_744.0;

/// (round(x) as f64, round(x) as i64 bits) per lane, as `fastmath::round_fast` rounds.
#[inline(always)]
fn round_fast<const N: usize>(x: F<N>) -> (F<N>, [u64; N]) {
    let t = x + SHIFT;
    let mut k = t.bits();
    for b in &mut k {
        *b = b.wrapping_sub(SHIFT.to_bits());
    }
    (t - SHIFT, k)
}

/// `c[0] x^(n-1) + ... + c[n-1]` by Horner's rule, highest coefficient first (as `fastmath`).
#[inline(always)]
fn horner<const N: usize>(c: &[f64], x: F<N>) -> F<N> {
    let mut p = splat(c[0]);
    for &k in &c[1..] {
        p = x * p + k;
    }
    p
}

const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;

/// (sin x, cos x) per lane, identical to [`fastmath::sin_cos`].
#[inline(always)]
pub fn sin_cos<const N: usize>(x: F<N>) -> (F<N>, F<N>) {
    // |x| < 1e5 on every lane (false for NaN), else std per lane as the scalar kernel.
    if !splat(1.0e5).gt(x.abs()).all() {
        let (mut s, mut c) = (x, x);
        for l in 0..N {
            (s.0[l], c.0[l]) = fastmath::sin_cos(x.0[l]);
        }
        return (s, c);
    }
    let (k, ki) = round_fast(x * (1.0 / FRAC_PI_2));
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    let s = r * horner(&fastmath::SIN, r2);
    let c = horner(&fastmath::COS, r2);
    // Quadrant k mod 4: odd swaps sin and cos; sin negates in 2, 3 and cos in 1, 2.
    let (sb, cb) = (s.bits(), c.bits());
    let (mut so, mut co) = ([0; N], [0; N]);
    for l in 0..N {
        let q = ki[l];
        let swap = (q & 1).wrapping_neg();
        let (a, b) = (
            (sb[l] & !swap) | (cb[l] & swap),
            (cb[l] & !swap) | (sb[l] & swap),
        );
        so[l] = a ^ ((q & 2) << 62);
        co[l] = b ^ ((q.wrapping_add(1) & 2) << 62);
    }
    (F::from_bits(so), F::from_bits(co))
}

/// Grid of the reference angles of [`sin_cos_cached`]: k / `GRID` rad, k an integer.
const GRID: f64 = 128.0;

/// |k| bound of the grid path (|x| below about 1e5 rad, as [`fastmath::sin_cos`]'s own range).
const GRID_MAX: f64 = 1.0e5 * GRID;

/// sin and cos at the reference angles k / `GRID` of the lanes: a cache of pure values.
///
/// `key[l]` is k as a float (NaN: nothing cached); `s`, `c` are `fastmath::sin_cos(k / GRID)`.
#[derive(Debug, Clone, Copy)]
pub struct TrigRef<const N: usize> {
    key: F<N>,
    s: F<N>,
    c: F<N>,
}

impl<const N: usize> Default for TrigRef<N> {
    fn default() -> Self {
        TrigRef {
            key: splat(f64::NAN),
            s: splat(0.0),
            c: splat(0.0),
        }
    }
}

/// (sin x, cos x) per lane from the nearest grid angle: with k = round(GRID x), d = x - k / GRID,
/// sin x = s_k + (s_k (cos d - 1) + c_k sin d), cos x = c_k + (c_k (cos d - 1) - s_k sin d),
/// where (s_k, c_k) = `fastmath::sin_cos(k / GRID)` and |d| <= 1 / 256 (Taylor to d^5 and d^4:
/// truncation below 5e-18). Lanes with |k| >= `GRID_MAX` (or NaN) take `fastmath::sin_cos(x)`.
///
/// Each lane's result is a function of its own x alone: `cache` only saves recomputing
/// (s_k, c_k) while k stays the same, which it does for many steps (the angles move by about
/// 1e-4 rad per step), so the result does not depend on the block width or on the history.
#[inline(always)]
pub fn sin_cos_cached<const N: usize>(x: F<N>, cache: &mut TrigRef<N>, t: &Tables) -> (F<N>, F<N>) {
    let g = |i: usize| load::<N>(&t.grid[i]);
    // k = round(GRID x) by the shifter, as `round_fast`.
    let k = (x * g(0) + g(1)) - g(1);
    // Keys are stored only inside the grid range, so equal keys mean every lane is inside.
    if k.eq(cache.key).all() {
        return from_grid(x, k, cache, t);
    }
    refresh(x, k, cache, t)
}

/// The grid formula of [`sin_cos_cached`] with the cached (s_k, c_k).
#[inline(always)]
fn from_grid<const N: usize>(x: F<N>, k: F<N>, cache: &TrigRef<N>, t: &Tables) -> (F<N>, F<N>) {
    let g = |i: usize| load::<N>(&t.grid[i]);
    let d = x - k * g(2);
    let z = d * d;
    let cm1 = z * (z * g(3) - g(4));
    let sd = d + d * z * (z * g(5) - g(6));
    let (sk, ck) = (cache.s, cache.c);
    (sk + (sk * cm1 + ck * sd), ck + (ck * cm1 - sk * sd))
}

/// [`sin_cos_cached`] when a key changed: recomputes the grid values (NaN keys outside the
/// grid range, whose lanes take `fastmath::sin_cos(x)`).
#[inline(never)]
fn refresh<const N: usize>(x: F<N>, k: F<N>, cache: &mut TrigRef<N>, t: &Tables) -> (F<N>, F<N>) {
    let inside = splat(GRID_MAX).gt(k.abs());
    let (s, c) = sin_cos(inside.blend(k, splat(0.0)) * (1.0 / GRID));
    *cache = TrigRef {
        key: inside.blend(k, splat(f64::NAN)),
        s,
        c,
    };
    let (gs, gc) = from_grid(x, inside.blend(k, splat(0.0)), cache, t);
    if inside.all() {
        return (gs, gc);
    }
    let (fs, fc) = sin_cos(x);
    (inside.blend(gs, fs), inside.blend(gc, fc))
}

/// Per-block caches of [`sin_cos_cached`] (theta1, theta2) and [`pow_cached`] (x and y damping).
#[derive(Debug, Clone, Copy, Default)]
pub struct Cache<const N: usize> {
    /// Reference angles of the link angles.
    pub trig: [TrigRef<N>; 2],
    /// Reference depths of the two ground axes.
    pub pow: [PowRef<N>; 2],
}

/// Bits of x dropped by the key of [`pow_cached`]: the key is sign, exponent and 7 mantissa bits.
const POW_SHIFT: u32 = 45;

/// A key no x has (keys are below 2^19).
const NO_KEY: u64 = u64::MAX;

/// x0^v and 1 / x0 at the reference depths x0 of the lanes: a cache of pure values.
#[derive(Debug, Clone, Copy)]
pub struct PowRef<const N: usize> {
    key: [u64; N],
    p: F<N>,
    inv: F<N>,
}

impl<const N: usize> Default for PowRef<N> {
    fn default() -> Self {
        PowRef {
            key: [NO_KEY; N],
            p: splat(0.0),
            inv: splat(0.0),
        }
    }
}

/// Rows of binom(v, 6), ..., binom(v, 1), highest first: (1 + u)^v = 1 + u q(u) to degree 6.
pub fn binomial_rows(v: f64) -> [[f64; W]; 6] {
    let mut c = [1.0; 7];
    for i in 1..7 {
        c[i] = c[i - 1] * (v - (i - 1) as f64) / i as f64;
    }
    rows([c[6], c[5], c[4], c[3], c[2], c[1]])
}

/// x^v per lane for x >= 0 from the reference depth of x's cell, for 0 < v <= 3 (the validated
/// range of the ground exponents): the cells are the 128 equal parts of each binade (the key:
/// x's bits above the top 7 of the mantissa), x0 the cell's centre, u = x / x0 - 1 (|u| <= 1/257),
/// x^v = x0^v + x0^v (u q(u)) with `binom` = [`binomial_rows`]`(v)` (truncation below 3e-19);
/// x0^v is [`pow_pos`]. The cell of +0 (x below 2^-1029) gives 0; subnormal, negative,
/// infinite and NaN lanes take `fastmath::pow_pos(x, v)`.
///
/// As in [`sin_cos_cached`], each lane's result is a function of its own x alone; the cache only
/// saves recomputing x0^v while x stays in its cell.
#[inline(always)]
pub fn pow_cached<const N: usize>(
    x: F<N>,
    v: f64,
    binom: &[[f64; W]; 6],
    cache: &mut PowRef<N>,
    t: &Tables,
) -> F<N> {
    let xb = x.bits();
    let key: [u64; N] = std::array::from_fn(|l| xb[l] >> POW_SHIFT);
    let mut diff = 0;
    for l in 0..N {
        diff |= key[l] ^ cache.key[l];
    }
    if diff == 0 {
        return pow_grid(x, binom, cache);
    }
    pow_refresh(x, v, key, binom, cache, t)
}

/// The cell formula of [`pow_cached`] with the cached x0^v and 1 / x0.
#[inline(always)]
fn pow_grid<const N: usize>(x: F<N>, binom: &[[f64; W]; 6], cache: &PowRef<N>) -> F<N> {
    let u = x * cache.inv - 1.0;
    let q = horner_rows(binom, u);
    cache.p + cache.p * (u * q)
}

/// [`pow_cached`] when a key changed: recomputes the cells (`NO_KEY` where x is off the grid).
#[inline(never)]
fn pow_refresh<const N: usize>(
    x: F<N>,
    v: f64,
    key: [u64; N],
    binom: &[[f64; W]; 6],
    cache: &mut PowRef<N>,
    t: &Tables,
) -> F<N> {
    let zero: [bool; N] = std::array::from_fn(|l| key[l] == 0);
    // Sign 0 and a normal exponent (1..=2046).
    let grid: [bool; N] = std::array::from_fn(|l| zero[l] || (1..=2046).contains(&(key[l] >> 7)));
    let x0 = F::from_bits(std::array::from_fn(|l| {
        if grid[l] && !zero[l] {
            (key[l] << POW_SHIFT) | (1 << (POW_SHIFT - 1))
        } else {
            1.0f64.to_bits()
        }
    }));
    let z = F::mask(zero);
    *cache = PowRef {
        key: std::array::from_fn(|l| if grid[l] { key[l] } else { NO_KEY }),
        p: z.blend(splat(0.0), pow_pos(x0, v, t)),
        inv: z.blend(splat(0.0), splat(1.0) / x0),
    };
    let mut out = pow_grid(x, binom, cache);
    for l in 0..N {
        if !grid[l] {
            out.0[l] = fastmath::pow_pos(x.0[l], v);
        }
    }
    out
}

/// x^v per lane for x > 0 (0 for x <= 0), identical to [`fastmath::pow_pos`].
#[inline(always)]
pub fn pow_pos<const N: usize>(x: F<N>, v: f64, tables: &Tables) -> F<N> {
    // Every lane x <= 0 or 1e-300 <= x <= 1e300 (false for NaN), else the scalar kernel per lane.
    let normal = splat(0.0)
        .ge(x)
        .or(x.ge(splat(1e-300)).and(splat(1e300).ge(x)));
    if !normal.all() || v.abs() > 8.0 {
        return F(x.0.map(|a| fastmath::pow_pos(a, v)));
    }
    // ln: exponent and mantissa from the bits (lanes with x <= 0 are masked at the end).
    const TWO52: f64 = 4_503_599_627_370_496.0;
    let xb = x.bits();
    let (mut mb, mut eb) = ([0; N], [0; N]);
    for l in 0..N {
        mb[l] = (xb[l] & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000;
        eb[l] = TWO52.to_bits() | ((xb[l] >> 52) & 0x7ff);
    }
    let m0 = F::from_bits(mb);
    // The biased exponent as an exact float: 2^52 + e_b - 2^52 - 1023.
    let e0 = (F::from_bits(eb) - TWO52) - 1023.0;
    let big = m0.gt(splat(std::f64::consts::SQRT_2));
    let m = big.blend(m0 * 0.5, m0);
    let e = big.blend(e0 + 1.0, e0);
    let s = (m - 1.0) / (m + 1.0);
    let t = s * 2.0;
    let z = s * s;
    let ln = e * LN_2 + (t + t * z * horner_rows(&tables.ln, z));
    // exp of v ln x.
    let y = ln * v;
    let (k, ki) = round_fast(y * (1.0 / LN_2));
    let r = y - k * LN_2;
    let q = horner_rows(&tables.exp, r);
    let mut sc = [0; N];
    for l in 0..N {
        sc[l] = ki[l].wrapping_add(1023) << 52;
    }
    let out = q * F::from_bits(sc);
    // Lanes with x <= 0 give 0.
    x.gt(splat(0.0)).blend(out, splat(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check<const N: usize>() {
        for i in -20_000..20_000 {
            let xs: [f64; N] = std::array::from_fn(|l| {
                let a = i as f64 * 1.37e-3 + (i as f64 * 0.1).sin() * 1e-3;
                a * (1.0 - 1.7 * l as f64) + 0.3 * l as f64
            });
            let (s, c) = sin_cos(F(xs));
            for (l, x) in xs.into_iter().enumerate() {
                let (ss, cc) = fastmath::sin_cos(x);
                assert_eq!(s.0[l].to_bits(), ss.to_bits(), "sin {x}");
                assert_eq!(c.0[l].to_bits(), cc.to_bits(), "cos {x}");
            }
            let ds: [f64; N] = std::array::from_fn(|l| match (i + l as i32) % 3 {
                0 => 0.0,
                1 => xs[l].abs() * 1e-3,
                _ => -xs[l] * 1e-4,
            });
            for v in [0.9, 1.5, 0.5] {
                let p = pow_pos(F(ds), v, &TABLES);
                for (l, d) in ds.into_iter().enumerate() {
                    let want = fastmath::pow_pos(d, v);
                    assert_eq!(p.0[l].to_bits(), want.to_bits(), "{d}^{v}");
                }
            }
        }
    }

    #[test]
    fn grid_sin_cos_is_accurate_and_independent_of_the_cache() {
        let mut cache = TrigRef::<4>::default();
        let mut worst = 0.0f64;
        for i in -200_000..200_000 {
            let base = i as f64 * 1.37e-4 + (i as f64 * 0.1).sin() * 1e-3;
            let xs = [base, base * -0.7 + 0.01, base * 1e-3, base * 3.1 - 2.0];
            let (s, c) = sin_cos_cached(F(xs), &mut cache, &TABLES);
            let (s0, c0) = sin_cos_cached(F(xs), &mut TrigRef::default(), &TABLES);
            assert_eq!((s.bits(), c.bits()), (s0.bits(), c0.bits()), "{xs:?}");
            for (l, x) in xs.into_iter().enumerate() {
                worst = worst
                    .max((s.0[l] - x.sin()).abs())
                    .max((c.0[l] - x.cos()).abs());
            }
        }
        assert!(worst < 4e-16, "grid sin_cos error {worst:e}");
        // Outside the grid range and non-finite lanes: fastmath's own kernel, lane by lane.
        let xs = [1.0e5, -3.0e7, f64::NAN, 0.5];
        let (s, c) = sin_cos_cached(F(xs), &mut cache, &TABLES);
        for (l, x) in xs.into_iter().enumerate().take(3) {
            let (ss, cc) = fastmath::sin_cos(x);
            assert_eq!(
                (s.0[l].to_bits(), c.0[l].to_bits()),
                (ss.to_bits(), cc.to_bits())
            );
        }
        assert!((s.0[3] - 0.5f64.sin()).abs() < 4e-16);
    }

    #[test]
    fn cached_pow_is_accurate_and_independent_of_the_cache() {
        for v in [0.9, 1.5, 0.5, 0.25, 2.0, 3.0] {
            let binom = binomial_rows(v);
            let mut cache = PowRef::<4>::default();
            let mut worst = 0.0f64;
            for i in 1..100_000 {
                let a = (i as f64 * 1.7e-5).powi(3);
                let xs = [a, a * 1.001, 2e-3 * (i as f64 * 1e-3).sin().abs(), a * 0.37];
                let p = pow_cached(F(xs), v, &binom, &mut cache, &TABLES);
                let p0 = pow_cached(F(xs), v, &binom, &mut PowRef::default(), &TABLES);
                assert_eq!(p.bits(), p0.bits(), "{xs:?}");
                for (l, x) in xs.into_iter().enumerate() {
                    let want = x.powf(v);
                    if want != 0.0 {
                        worst = worst.max(((p.0[l] - want) / want).abs());
                    }
                }
            }
            assert!(worst < 2e-14, "pow error {worst:e} (v = {v})");
        }
        // Zero gives 0; negative, subnormal, infinite and NaN lanes fastmath's own kernel.
        let xs = [0.0, -1.0, 1e-309, f64::INFINITY];
        let p = pow_cached(
            F(xs),
            0.9,
            &binomial_rows(0.9),
            &mut PowRef::default(),
            &TABLES,
        );
        assert_eq!(p.0[0], 0.0);
        for (l, x) in xs.into_iter().enumerate().skip(1) {
            assert_eq!(p.0[l].to_bits(), fastmath::pow_pos(x, 0.9).to_bits(), "{x}");
        }
        let tiny = pow_cached(
            F([1e-310; 2]),
            0.9,
            &binomial_rows(0.9),
            &mut PowRef::default(),
            &TABLES,
        );
        assert_eq!(tiny.0[0], 0.0, "below 2^-1029: the cell of 0");
        let p = pow_cached(
            F([f64::NAN; 2]),
            0.9,
            &binomial_rows(0.9),
            &mut PowRef::default(),
            &TABLES,
        );
        assert!(p.0[0].is_nan());
    }

    #[test]
    fn lanes_equal_scalar_bits() {
        check::<2>();
        check::<4>();
    }
}
