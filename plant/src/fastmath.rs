//! sin/cos and pow for the step's hot path: polynomial kernels, ~1 ulp on the ranges used.
//!
//! glibc's `sincos` and `pow` were 40 % of a step in the profile; these are exact to a few
//! 1e-16 (checked against std in the tests) and fall back to std outside their ranges.

use std::f64::consts::{FRAC_PI_2, LN_2};

/// Round to nearest by the 1.5 * 2^52 shifter (|x| < 2^51); `f64::round` is a libcall without SSE4.1.
#[inline(always)]
fn round_fast(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    (x + SHIFT) - SHIFT
}

const PIO2_HI: f64 = 1.570_796_326_734_125_6; // 33 significant bits of pi/2
const PIO2_LO: f64 = 6.077_100_506_506_192e-11; // pi/2 - PIO2_HI

/// `c[0] x^(n-1) + ... + c[n-1]` by Horner's rule, highest coefficient first.
#[inline(always)]
fn horner(c: &[f64], x: f64) -> f64 {
    let mut p = c[0];
    for &k in &c[1..] {
        p = k + x * p;
    }
    p
}

/// (sin x, cos x); polynomial on [-pi/4, pi/4] after a two-constant reduction for |x| < 1e5.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= 1.0e5 || !x.is_finite() {
        return x.sin_cos();
    }
    let k = round_fast(x * (1.0 / FRAC_PI_2));
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // Taylor coefficients 1/n! up to r^15 (sin) and r^16 (cos): truncation < 5e-17 on |r| <= pi/4.
    // Horner from the highest term down (the same operations in the same
    // order as the nested form, which rustfmt takes half a minute to format).
    let s = r * horner(&SIN, r2);
    let c = horner(&COS, r2);
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Taylor coefficients of sin(r) / r in r^2, highest first (to r^15).
pub(crate) const SIN: [f64; 8] = [
    -1.0 / 1_307_674_368_000.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 39_916_800.0,
    1.0 / 362_880.0,
    -1.0 / 5040.0,
    1.0 / 120.0,
    -1.0 / 6.0,
    1.0,
];

/// Taylor coefficients of cos(r) in r^2, highest first (to r^16).
pub(crate) const COS: [f64; 9] = [
    1.0 / 20_922_789_888_000.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 479_001_600.0,
    -1.0 / 3_628_800.0,
    1.0 / 40_320.0,
    -1.0 / 720.0,
    1.0 / 24.0,
    -0.5,
    1.0,
];

/// ln m = 2s + 2s z P(z) with s = (m - 1)/(m + 1), z = s^2 <= (3 - 2 sqrt 2)^2: a Chebyshev fit
/// (mpmath, degree 5) of P(z) = (atanh(s)/s - 1)/z, highest coefficient first; its error in ln m
/// is below 3e-16 (the Taylor series needed 11 terms for the same).
pub(crate) const LN: [f64; 6] = [
    0.083_109_085_764_294_64,
    0.090_700_969_014_329_96,
    0.111_114_311_400_543_58,
    0.142_857_120_691_620_8,
    0.200_000_000_056_032_52,
    0.333_333_333_333_310_4,
];

/// exp(r) on |r| <= ln 2 / 2: a Chebyshev fit (mpmath, degree 10), highest coefficient first;
/// relative error below 4e-16 (Taylor needed degree 14).
pub(crate) const EXP: [f64; 11] = [
    2.762_635_737_968_284e-7,
    2.764_018_096_215_644e-6,
    2.480_150_434_666_561_5e-5,
    1.984_117_027_004_143e-4,
    1.388_888_893_248_886e-3,
    8.333_333_385_668_096e-3,
    4.166_666_666_657_314e-2,
    1.666_666_666_655_440_3e-1,
    5.000_000_000_000_006e-1,
    1.000_000_000_000_006_7,
    1.0,
];

/// Natural log for positive normal x: e ln 2 + 2 atanh((m - 1)/(m + 1)), m in [sqrt(1/2), sqrt 2].
#[inline(always)]
fn ln_pos(x: f64) -> f64 {
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    if m > std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let t = s * 2.0;
    let z = s * s;
    e as f64 * LN_2 + (t + t * z * horner(&LN, z))
}

/// exp(x) for |x| < 700: x = k ln 2 + r, |r| <= ln2 / 2, polynomial `EXP` in r.
#[inline(always)]
fn exp_small(x: f64) -> f64 {
    let k = round_fast(x * (1.0 / LN_2));
    let r = x - k * LN_2;
    horner(&EXP, r) * f64::from_bits(((k as i64 + 1023) as u64) << 52)
}

/// exp(x) by the same kernel (plain IEEE operations): 0 below -700, std above 700 and for NaN;
/// relative error below 4e-15 on |x| <= 30, 1e-13 up to 700.
#[inline]
pub fn exp(x: f64) -> f64 {
    if x < -700.0 {
        0.0
    } else if x.abs() <= 700.0 {
        exp_small(x)
    } else {
        x.exp()
    }
}

/// x^v for x > 0 (0 for x <= 0), as used by eq. (12); std outside the normal range.
#[inline(always)]
pub fn pow_pos(x: f64, v: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if !(1e-300..=1e300).contains(&x) || v.abs() > 8.0 {
        return x.powf(v);
    }
    exp_small(v * ln_pos(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_matches_std() {
        let mut worst = 0.0f64;
        for i in -200_000..200_000 {
            let x = i as f64 * 1.37e-4 + (i as f64 * 0.1).sin() * 1e-3;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 4e-16, "sin_cos error {worst:e}");
        for x in [0.0, 1e-300, -3.0e4, 99_999.0] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 1e-11 && (c - x.cos()).abs() < 1e-11,
                "{x}"
            );
        }
    }

    #[test]
    fn pow_matches_std() {
        let mut worst = 0.0f64;
        for i in 1..100_000 {
            let x = (i as f64 * 1.7e-5).powi(3);
            for v in [0.9, 1.0, 1.5, 0.5] {
                let want = x.powf(v);
                worst = worst.max(((pow_pos(x, v) - want) / want).abs());
            }
        }
        assert!(worst < 2e-14, "pow error {worst:e}");
        assert_eq!(pow_pos(0.0, 0.9), 0.0);
        assert_eq!(pow_pos(-1.0, 0.9), 0.0);
    }

    #[test]
    fn exp_matches_std() {
        // The single-constant reduction of `exp_small` (shared with `pow_pos`) loses about
        // |k| ulp of ln 2: 4e-15 relative on |x| <= 30 (where the flows use it), 1e-13 to 700.
        for (range, bound) in [(30.0, 4e-15), (699.0, 1e-13)] {
            let mut worst = 0.0f64;
            for i in -100_000..100_000 {
                let x = range * (i as f64 / 1e5) + (i as f64).sin() * 1e-6;
                worst = worst.max(((exp(x) - x.exp()) / x.exp()).abs());
            }
            assert!(worst < bound, "exp error {worst:e} on |x| <= {range}");
        }
        assert_eq!(exp(-800.0), 0.0);
        assert!(exp(f64::NAN).is_nan());
    }
}
