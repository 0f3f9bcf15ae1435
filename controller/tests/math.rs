//! Accuracy of the f32 functions against f64 (the 1e-6 absolute bound).

use controller::math::{atan2, cos, sin, sin_cos, sqrt};

/// Largest |f32 result - f64 truth| over a grid.
fn max_err(n: usize, lo: f64, hi: f64, f: impl Fn(f32) -> f32, g: impl Fn(f64) -> f64) -> f64 {
    (0..=n)
        .map(|i| {
            let x = (lo + (hi - lo) * i as f64 / n as f64) as f32;
            (f(x) as f64 - g(x as f64)).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn sin_cos_within_1e6_on_controller_range() {
    // Planner arguments lie in [0, 4 pi]; kinematics angles in [-2 pi, 2 pi].
    for (lo, hi) in [(-7.0, 13.0), (-1000.0, 1000.0)] {
        let es = max_err(2_000_000, lo, hi, sin, f64::sin);
        let ec = max_err(2_000_000, lo, hi, cos, f64::cos);
        println!("[{lo}, {hi}]: sin max error {es:.2e}, cos {ec:.2e}");
        assert!(es <= 1e-6, "sin error {es:e} on [{lo}, {hi}]");
        assert!(ec <= 1e-6, "cos error {ec:e} on [{lo}, {hi}]");
    }
    let (s, c) = sin_cos(0.3);
    assert_eq!((s, c), (sin(0.3), cos(0.3)));
    assert!(sin(f32::NAN).is_nan() && cos(f32::INFINITY).is_nan());
}

#[test]
fn atan2_within_1e6_all_quadrants() {
    let mut worst = 0.0f64;
    let n = 1500;
    for i in 0..=n {
        for j in 0..=n {
            let y = (-3.0 + 6.0 * i as f64 / n as f64) as f32;
            let x = (-3.0 + 6.0 * j as f64 / n as f64) as f32;
            let e = (atan2(y, x) as f64 - (y as f64).atan2(x as f64)).abs();
            // +-pi is one point on the cut: compare modulo 2 pi there.
            let e = e.min((e - 2.0 * std::f64::consts::PI).abs());
            worst = worst.max(e);
        }
    }
    println!("atan2 max error {worst:.2e}");
    assert!(worst <= 1e-6, "atan2 error {worst:e}");
    // Around every octant boundary, finely.
    for k in 0..8 {
        let a0 = k as f64 * std::f64::consts::FRAC_PI_4;
        for d in -1000..=1000 {
            let a = a0 + d as f64 * 1e-6;
            let (y, x) = ((0.7 * a.sin()) as f32, (0.7 * a.cos()) as f32);
            let e = (atan2(y, x) as f64 - (y as f64).atan2(x as f64)).abs();
            let e = e.min((e - 2.0 * std::f64::consts::PI).abs());
            assert!(e <= 1e-6, "atan2({y}, {x}) error {e:e}");
        }
    }
    assert!(atan2(f32::NAN, 1.0).is_nan());
    assert_eq!(atan2(0.0, 0.0), 0.0);
    assert_eq!(atan2(1.0, f32::INFINITY), 0.0);
    assert!((atan2(f32::INFINITY, f32::INFINITY) - std::f32::consts::FRAC_PI_4).abs() < 1e-7);
}

#[test]
fn sqrt_relative_error_two_ulp() {
    let mut worst = 0.0f64;
    let mut x = 1e-40f32; // subnormal start
    while x < 1e38 {
        let want = (x as f64).sqrt();
        let rel = ((sqrt(x) as f64 - want) / want).abs();
        worst = worst.max(rel);
        x *= 1.000_37;
    }
    println!("sqrt max relative error {worst:.2e}");
    assert!(
        worst <= 2.0 * f32::EPSILON as f64,
        "sqrt rel error {worst:e}"
    );
    let abs = max_err(1_000_000, 0.0, 4.0, sqrt, f64::sqrt);
    assert!(abs <= 1e-6, "sqrt abs error {abs:e} on [0, 4]");
    assert!(sqrt(-1.0).is_nan() && sqrt(f32::NAN).is_nan());
    assert_eq!(sqrt(0.0), 0.0);
    assert_eq!(sqrt(f32::INFINITY), f32::INFINITY);
}

/// The correctly rounded root of `x` (the f64 root rounded to f32: f64 has
/// more than 2 * 24 + 2 bits, so the double rounding is innocuous).
fn cr_sqrt(x: f32) -> f32 {
    (x as f64).sqrt() as f32
}

/// `f` on every f32 whose bits lie in `lo..hi`; returns the first mismatch.
fn first_wrong(lo: u32, hi: u32, f: fn(f32) -> f32) -> Option<(f32, f32, f32)> {
    (lo..hi).map(f32::from_bits).find_map(|x| {
        let (got, want) = (f(x), cr_sqrt(x));
        (got.to_bits() != want.to_bits()).then_some((x, got, want))
    })
}

#[test]
fn sqrt_is_correctly_rounded_for_every_f32() {
    // The host's sqrt (libm::sqrtf, the SSE instruction) on the subnormals,
    // the lowest and highest two binades, [1, 4), and a stride through the
    // whole range; the targets' integer root is checked by their self-tests.
    let binade = |e: u32| e << 23;
    for (lo, hi) in [
        (1, binade(1)),
        (binade(1), binade(3)),
        (binade(127), binade(129)),
        (binade(253), binade(255)),
    ] {
        assert_eq!(first_wrong(lo, hi, sqrt), None, "sqrt");
    }
    let stride = (1..binade(255))
        .step_by(97)
        .map(f32::from_bits)
        .find(|&x| sqrt(x).to_bits() != cr_sqrt(x).to_bits());
    assert_eq!(stride, None);
    for x in [0.0f32, -0.0, f32::INFINITY] {
        assert_eq!(sqrt(x).to_bits(), x.to_bits());
    }
    assert!(sqrt(-1.0).is_nan() && sqrt(f32::NAN).is_nan());
    assert!(sqrt(f32::NEG_INFINITY).is_nan());
}

#[test]
fn micromath_is_too_coarse_for_ik_and_ours_is_not() {
    // The premise: micromath's sin error is near 1e-3, ours below 1e-6.
    use micromath::F32Ext;
    let ours = max_err(100_000, -7.0, 7.0, sin, f64::sin);
    let theirs = max_err(100_000, -7.0, 7.0, F32Ext::sin, f64::sin);
    println!("sin on [-7, 7]: ours {ours:.2e}, micromath {theirs:.2e}");
    assert!(theirs > 1e-4, "micromath sin error {theirs:e}");
    assert!(
        ours * 100.0 < theirs,
        "ours {ours:e} vs micromath {theirs:e}"
    );
}
