//! The micromath backend (feature `micromath`): the accuracy of
//! `controller::math`'s sin, cos, atan2 and sqrt when they are micromath's,
//! measured against f64 on the controller's ranges and held to bounds just
//! above the measurement (docs/PERFORMANCE.md has the table). Without the
//! feature the own functions are tested by tests/math.rs instead.
#![cfg(feature = "micromath")]

use controller::math::{atan2, cos, sin, sqrt};

/// Largest |f(x) - g(x)| over `n` points of [lo, hi].
fn max_err(n: usize, lo: f64, hi: f64, f: impl Fn(f32) -> f32, g: impl Fn(f64) -> f64) -> f64 {
    (0..=n)
        .map(|i| {
            let x = (lo + (hi - lo) * i as f64 / n as f64) as f32;
            (f64::from(f(x)) - g(f64::from(x))).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn sin_and_cos_within_micromaths_bound() {
    let s = max_err(100_000, -7.0, 7.0, sin, f64::sin);
    let c = max_err(100_000, -7.0, 7.0, cos, f64::cos);
    println!("micromath sin on [-7, 7]: {s:.2e}, cos {c:.2e} (absolute)");
    assert!(s < 1.2e-3 && c < 1.2e-3, "sin {s:e}, cos {c:e}");
    assert!(s > 1e-5, "sin {s:e}: is this micromath's?");
}

#[test]
fn atan2_within_micromaths_bound() {
    let mut worst = 0.0f64;
    for i in 0..=400 {
        for j in 0..=400 {
            let (y, x) = (-2.0 + 0.01 * i as f32, -2.0 + 0.01 * j as f32);
            let e = (f64::from(atan2(y, x)) - f64::from(y).atan2(f64::from(x))).abs();
            worst = worst.max(e);
        }
    }
    println!("micromath atan2 on a 401x401 grid of [-2, 2]^2: {worst:.2e} (absolute)");
    assert!(worst < 3e-3, "atan2 {worst:e}");
}

#[test]
fn sqrt_within_micromaths_bound() {
    let mut worst = 0.0f64;
    let mut x = 1e-6f32;
    while x < 1e6 {
        let want = f64::from(x).sqrt();
        worst = worst.max(((f64::from(sqrt(x)) - want) / want).abs());
        x *= 1.0007;
    }
    println!("micromath sqrt on [1e-6, 1e6]: {worst:.2e} (relative)");
    assert!(worst < 0.065, "sqrt {worst:e}");
    assert!(sqrt(-1.0).is_nan());
}
