//! Two-lane (SSE2) versions of the `fastmath` kernels, operation for operation the same.
//!
//! Both legs of a pair are evaluated at once; every lane performs exactly the IEEE
//! operations of the scalar kernel, so results are bit-identical to `fastmath`.

use crate::fastmath;
use std::f64::consts::{FRAC_PI_2, LN_2};
use wide::{f64x2, CmpGt};

/// Two f64 lanes, one per leg of a pair.
pub type F2 = f64x2;

/// Splat of a constant.
#[inline(always)]
pub fn splat(x: f64) -> F2 {
    F2::splat(x)
}

/// All-ones lane mask for `true`, zero for `false` (for [`F2::blend`]).
#[inline(always)]
pub fn mask(a: bool, b: bool) -> F2 {
    let m = |x: bool| if x { f64::from_bits(u64::MAX) } else { 0.0 };
    F2::new([m(a), m(b)])
}

#[inline(always)]
fn round_fast(x: F2) -> F2 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    (x + SHIFT) - SHIFT
}

const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;

/// (sin x, cos x) per lane, identical to [`fastmath::sin_cos`].
#[inline(always)]
pub fn sin_cos(x: F2) -> (F2, F2) {
    let xa = x.to_array();
    if !(xa[0].abs() < 1.0e5 && xa[1].abs() < 1.0e5) {
        let (a, b) = (fastmath::sin_cos(xa[0]), fastmath::sin_cos(xa[1]));
        return (F2::new([a.0, b.0]), F2::new([a.1, b.1]));
    }
    let k = round_fast(x * (1.0 / FRAC_PI_2));
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    let s = r
        * (r2
            * (r2
                * (r2
                    * (r2
                        * (r2
                            * (r2
                                * (r2 * (-1.0 / 1_307_674_368_000.0) + 1.0 / 6_227_020_800.0)
                                + -1.0 / 39_916_800.0)
                            + 1.0 / 362_880.0)
                        + -1.0 / 5040.0)
                    + 1.0 / 120.0)
                + -1.0 / 6.0)
            + 1.0);
    let c = r2
        * (r2
            * (r2
                * (r2
                    * (r2
                        * (r2
                            * (r2
                                * (r2 * (1.0 / 20_922_789_888_000.0)
                                    + -1.0 / 87_178_291_200.0)
                                + 1.0 / 479_001_600.0)
                            + -1.0 / 3_628_800.0)
                        + 1.0 / 40_320.0)
                    + -1.0 / 720.0)
                + 1.0 / 24.0)
            + -0.5)
        + 1.0;
    let (ka, sa, ca) = (k.to_array(), s.to_array(), c.to_array());
    let mut so = [0.0; 2];
    let mut co = [0.0; 2];
    for l in 0..2 {
        (so[l], co[l]) = match (ka[l] as i64).rem_euclid(4) {
            0 => (sa[l], ca[l]),
            1 => (ca[l], -sa[l]),
            2 => (-sa[l], -ca[l]),
            _ => (-ca[l], sa[l]),
        };
    }
    (F2::new(so), F2::new(co))
}

/// x^v per lane for x > 0 (0 for x <= 0), identical to [`fastmath::pow_pos`].
#[inline(always)]
pub fn pow_pos(x: F2, v: f64) -> F2 {
    let xa = x.to_array();
    let normal = |x: f64| x <= 0.0 || (1e-300..=1e300).contains(&x);
    if !(normal(xa[0]) && normal(xa[1])) || v.abs() > 8.0 {
        return F2::new([fastmath::pow_pos(xa[0], v), fastmath::pow_pos(xa[1], v)]);
    }
    // ln: exponent and mantissa per lane, the series on both lanes at once.
    let mut ma = [1.0; 2];
    let mut ea = [0.0; 2];
    for l in 0..2 {
        if xa[l] > 0.0 {
            let bits = xa[l].to_bits();
            let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023;
            let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
            if m > std::f64::consts::SQRT_2 {
                m *= 0.5;
                e += 1;
            }
            (ma[l], ea[l]) = (m, e as f64);
        }
    }
    let m = F2::new(ma);
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let mut p = s2 / 21.0 + 1.0 / 19.0;
    for c in [
        1.0 / 17.0,
        1.0 / 15.0,
        1.0 / 13.0,
        1.0 / 11.0,
        1.0 / 9.0,
        1.0 / 7.0,
        1.0 / 5.0,
        1.0 / 3.0,
        1.0,
    ] {
        p = s2 * p + c;
    }
    let ln = s * 2.0 * p + F2::new(ea) * LN_2;
    // exp of v ln x.
    let y = ln * v;
    let k = round_fast(y * (1.0 / LN_2));
    let r = y - k * LN_2;
    let mut q = splat(1.0 / 87_178_291_200.0);
    for d in [
        6_227_020_800.0,
        479_001_600.0,
        39_916_800.0,
        3_628_800.0,
        362_880.0,
        40_320.0,
        5040.0,
        720.0,
        120.0,
        24.0,
        6.0,
        2.0,
        1.0,
        1.0,
    ] {
        q = q * r + 1.0 / d;
    }
    let ka = k.to_array();
    let scale = F2::new(ka.map(|k| f64::from_bits(((k as i64 + 1023) as u64) << 52)));
    let out = q * scale;
    // Lanes with x <= 0 give 0.
    x.cmp_gt(splat(0.0)).blend(out, splat(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_equal_scalar_bits() {
        for i in -20_000..20_000 {
            let a = i as f64 * 1.37e-3 + (i as f64 * 0.1).sin() * 1e-3;
            let b = -a * 0.7 + 0.3;
            let (s, c) = sin_cos(F2::new([a, b]));
            for (l, x) in [a, b].into_iter().enumerate() {
                let (ss, cc) = fastmath::sin_cos(x);
                assert_eq!(s.to_array()[l].to_bits(), ss.to_bits(), "sin {x}");
                assert_eq!(c.to_array()[l].to_bits(), cc.to_bits(), "cos {x}");
            }
            let (da, db) = (a.abs() * 1e-3, if i % 3 == 0 { 0.0 } else { -b * 1e-4 });
            for v in [0.9, 1.5] {
                let p = pow_pos(F2::new([da, db]), v).to_array();
                assert_eq!(
                    p[0].to_bits(),
                    fastmath::pow_pos(da, v).to_bits(),
                    "{da}^{v}"
                );
                assert_eq!(
                    p[1].to_bits(),
                    fastmath::pow_pos(db, v).to_bits(),
                    "{db}^{v}"
                );
            }
        }
    }
}
