//! Pade coefficients (Table III, Pade conditions), filter impulse and frequency response, usable band.

use controller::pade::{binomial_series, pade, PadeError, PadeTable, MAX_ORDER};
use controller::{FoDerivative, LegConfig, LegController, Sample};
use std::f64::consts::PI;

/// Table III from the in-repo copy of paper-tables.toml.
fn table_iii() -> (Vec<f64>, Vec<f64>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../reference/paper-tables.toml"
    );
    let text = std::fs::read_to_string(path).expect("reference/paper-tables.toml");
    let mut in_pade = false;
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            in_pade = line == "[pade]";
            continue;
        }
        if !in_pade {
            continue;
        }
        if let Some((key, value)) = line.split_once('=') {
            let list: Vec<f64> = value
                .trim()
                .trim_start_matches('[')
                .trim_end_matches(']')
                .split(',')
                .map(|v| v.trim().parse().expect("number"))
                .collect();
            match key.trim() {
                "a" => a = list,
                "b" => b = list,
                _ => {}
            }
        }
    }
    assert_eq!((a.len(), b.len()), (5, 5), "Table III has 5 + 5 entries");
    (a, b)
}

#[test]
fn alpha_half_order_four_is_table_iii() {
    let (a, b) = table_iii();
    let t = pade(0.5, 4).unwrap();
    for k in 0..5 {
        assert!(
            (t.a()[k] - a[k]).abs() <= 1e-12,
            "a{k}: {} vs {}",
            t.a()[k],
            a[k]
        );
        assert!(
            (t.b()[k] - b[k]).abs() <= 1e-12,
            "b{k}: {} vs {}",
            t.b()[k],
            b[k]
        );
    }
}

#[test]
fn pade_conditions_hold_for_every_alpha_and_order() {
    for order in 1..=MAX_ORDER {
        for i in 1..20 {
            let alpha = i as f64 / 20.0;
            let t = pade(alpha, order).unwrap();
            assert_eq!((t.a().len(), t.b().len()), (order + 1, order + 1));
            let mut got = vec![0.0; 2 * order + 2];
            let mut want = vec![0.0; 2 * order + 2];
            t.series(&mut got);
            binomial_series(alpha, &mut want);
            for k in 0..=2 * order {
                // f64 round-off grows with the coefficients (C(2N, N)-sized at high order).
                let tol = if order <= 8 { 1e-11 } else { 1e-7 };
                assert!(
                    (got[k] - want[k]).abs() <= tol * (1.0 + want[k].abs()),
                    "order {order} alpha {alpha}: x^{k} {} vs {}",
                    got[k],
                    want[k]
                );
            }
            // The first unmatched term differs: the approximant is exactly [N/N], no better.
            let k = 2 * order + 1;
            if order <= 8 {
                assert!(
                    (got[k] - want[k]).abs() > 1e-14,
                    "order {order} alpha {alpha}"
                );
            }
        }
    }
}

#[test]
fn bad_alpha_and_order_are_errors() {
    for alpha in [0.0, 1.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(pade(alpha, 4), Err(PadeError::Alpha { .. })),
            "{alpha}"
        );
    }
    assert_eq!(pade(0.5, 0), Err(PadeError::Order { order: 0 }));
    assert_eq!(
        pade(0.5, MAX_ORDER + 1),
        Err(PadeError::Order {
            order: MAX_ORDER + 1
        })
    );
    assert!(FoDerivative::<0>::new(0.5, 5e-4).is_err());
}

/// Schur-Cohn: all roots of z^N + c_1 z^(N-1) + ... + c_N strictly inside the unit circle.
fn schur_stable(c: &[f64]) -> bool {
    let mut p: Vec<f64> = c.to_vec(); // p[0] = 1
    while p.len() > 1 {
        let n = p.len() - 1;
        let k = p[n] / p[0];
        if k.abs() >= 1.0 {
            return false;
        }
        p = (0..n).map(|i| p[i] - k * p[n - i]).collect();
    }
    true
}

#[test]
fn filter_poles_stable_in_f32_for_orders_1_to_8() {
    for order in 1..=8 {
        for i in 1..100 {
            let alpha = i as f64 / 100.0;
            let t = pade(alpha, order).unwrap();
            // The coefficients as the f32 filter stores them.
            let b32: Vec<f64> = t.b().iter().map(|&v| v as f32 as f64).collect();
            assert!(
                schur_stable(&b32),
                "order {order} alpha {alpha}: B = {b32:?}"
            );
        }
    }
}

/// Impulse response of the real FoDerivative, divided by T_s^-alpha.
fn impulse<const N: usize>(alpha: f64, ts: f64, len: usize) -> Vec<f64> {
    let mut f = FoDerivative::<N>::new(alpha, ts).unwrap();
    let scale = ts.powf(-alpha);
    (0..len)
        .map(|k| f.step(if k == 0 { 1.0 } else { 0.0 }) as f64 / scale)
        .collect()
}

fn check_impulse<const N: usize>(alpha: f64) {
    let t = pade(alpha, N).unwrap();
    let mut series = vec![0.0; 400];
    t.series(&mut series);
    let h = impulse::<N>(alpha, 5e-4, 400);
    // f32 rounding of coefficients that reach sum |b_k| (about 2^N) moves the
    // poles clustered near z = 1: the deviation grows steeply with the order.
    let sb = t.b().iter().map(|b| b.abs()).sum::<f64>();
    let tol = match N {
        0..=4 => 1e-6,
        5..=6 => 1e-5,
        _ => 1e-4,
    };
    let worst = (0..400)
        .map(|k| (h[k] - series[k]).abs())
        .fold(0.0, f64::max);
    println!("order {N} alpha {alpha}: max |h - series| = {worst:.2e} (sum |b| = {sb:.1})");
    for k in 0..400 {
        assert!(
            (h[k] - series[k]).abs() <= tol,
            "order {N} alpha {alpha} k {k}: {} vs {}",
            h[k],
            series[k]
        );
    }
}

#[test]
fn filter_impulse_response_is_the_series_of_a_over_b() {
    for alpha in [0.1, 0.5, 0.9] {
        check_impulse::<1>(alpha);
        check_impulse::<2>(alpha);
        check_impulse::<4>(alpha);
        check_impulse::<6>(alpha);
        check_impulse::<8>(alpha);
    }
}

#[test]
fn impulse_response_through_the_controller_tick() {
    // K_p = 0, K_alpha = 1: tau = D^alpha e. An error impulse of delta at tick k0.
    let mut cfg = LegConfig::paper_default(1, 6);
    for g in &mut cfg.gains {
        g.kp = 0.0;
        g.k_alpha = 1.0;
    }
    cfg.torque_max = 1e6;
    let mut ctl = LegController::<4>::new(cfg).unwrap();
    let planner = *ctl.planner();
    ctl.start();
    let (k0, delta) = (10u32, 0.01f32);
    let t = pade(0.5, 4).unwrap();
    let mut series = vec![0.0; 200];
    t.series(&mut series);
    let scale = (1.0f64 / 2000.0).powf(-0.5);
    for k in 0..200u32 {
        let r = controller::joint_reference(&planner.at_tick(k), cfg.link_lengths).unwrap();
        let d = if k == k0 { delta } else { 0.0 };
        let s = Sample {
            tick: k,
            theta: [r.theta[0] - d, r.theta[1] - d],
            foot_force: [0.0; 2],
        };
        let out = ctl.tick(k, Some(&s));
        let want = if k < k0 {
            0.0
        } else {
            scale * delta as f64 * series[(k - k0) as usize]
        };
        for j in 0..2 {
            assert!(
                (out.tau[j] as f64 - want).abs() <= 1e-4 * scale * delta as f64,
                "tick {k} joint {j}: {} vs {want}",
                out.tau[j]
            );
        }
    }
}

/// Phase error [deg] and magnitude error [dB] of T_s^-alpha A/B against (j omega)^alpha.
fn response_error(t: &PadeTable, f_hz: f64, rate_hz: f64) -> (f64, f64) {
    let w = 2.0 * PI * f_hz / rate_hz; // rad/sample
    let eval = |c: &[f64]| {
        c.iter().enumerate().fold((0.0, 0.0), |(re, im), (k, &ck)| {
            (
                re + ck * (k as f64 * w).cos(),
                im - ck * (k as f64 * w).sin(),
            )
        })
    };
    let (ar, ai) = eval(t.a());
    let (br, bi) = eval(t.b());
    let den = br * br + bi * bi;
    let (hr, hi) = ((ar * br + ai * bi) / den, (ai * br - ar * bi) / den);
    let alpha = t.alpha();
    let phase = hi.atan2(hr).to_degrees();
    let mag = (hr * hr + hi * hi).sqrt() * rate_hz.powf(alpha);
    let target = (2.0 * PI * f_hz).powf(alpha);
    (phase - alpha * 90.0, 20.0 * (mag / target).log10())
}

/// The widest band [f_lo, f_hi] [Hz] on a log grid where |phase error| <= 3 deg and |mag error| <= 1 dB.
fn usable_band(order: usize, alpha: f64, rate_hz: f64) -> Option<(f64, f64)> {
    let t = pade(alpha, order).unwrap();
    let per_decade = 400;
    let grid: Vec<f64> = (0..=5 * per_decade)
        .map(|i| 0.01 * 10f64.powf(i as f64 / per_decade as f64))
        .take_while(|&f| f < rate_hz / 2.0)
        .collect();
    let ok: Vec<bool> = grid
        .iter()
        .map(|&f| {
            let (p, m) = response_error(&t, f, rate_hz);
            p.abs() <= 3.0 && m.abs() <= 1.0
        })
        .collect();
    let (mut best, mut start) = (None::<(usize, usize)>, None);
    for i in 0..=ok.len() {
        match (ok.get(i).copied().unwrap_or(false), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if best.is_none_or(|(bs, be)| i - 1 - s > be - bs) {
                    best = Some((s, i - 1));
                }
                start = None;
            }
            _ => {}
        }
    }
    best.map(|(s, e)| (grid[s], grid[e]))
}

#[test]
fn order_four_at_2khz_is_fractional_from_20_to_100_hz() {
    // Magnitude within 1 dB of omega^0.5 over 20..=100 Hz. Phase within 3 deg of
    // 45 deg over 20..=68 Hz only: above that the backward difference's own
    // half-sample lag, alpha * omega T_s / 2 (3 deg at 67 Hz, 4.5 deg at 100 Hz),
    // exceeds the bound for every order. Over 20..=100 Hz the phase is within
    // 3 deg of that of the exact (1 - z^-1)^alpha, alpha (90 deg - omega T_s / 2).
    let t = pade(0.5, 4).unwrap();
    for i in 0..=80 {
        let f = 20.0 + i as f64;
        let (p, m) = response_error(&t, f, 2000.0);
        assert!(m.abs() <= 1.0, "{f} Hz: magnitude error {m} dB");
        let own_lag = 0.5 * (PI * f / 2000.0).to_degrees();
        assert!(
            (p + own_lag).abs() <= 3.0,
            "{f} Hz: phase error {p} deg vs (1-z^-1)^a"
        );
        if f <= 68.0 {
            assert!(p.abs() <= 3.0, "{f} Hz: phase error {p} deg");
        }
    }
    let (p100, _) = response_error(&t, 100.0, 2000.0);
    assert!(
        p100 < -3.0,
        "100 Hz phase error {p100}: the half-sample lag is gone?"
    );
    // ... and loses it at low frequency: about 22 deg at 5 Hz, 0 towards DC.
    let (p5, _) = response_error(&t, 5.0, 2000.0);
    assert!(
        (20.0..24.0).contains(&(p5 + 45.0)),
        "phase at 5 Hz {}",
        p5 + 45.0
    );
    let (p0, _) = response_error(&t, 0.01, 2000.0);
    assert!((p0 + 45.0).abs() < 1.0, "phase near DC {}", p0 + 45.0);
}

#[test]
fn measured_sine_response_of_the_f32_filter_matches() {
    // Drive the real filter with a sine; lock-in amplitude and phase over whole periods.
    for f in [20.0, 40.0, 50.0, 100.0] {
        let mut filt = FoDerivative::<4>::new(0.5, 5e-4).unwrap();
        let n_per = (2000.0 / f) as usize;
        let (skip, n) = (4000, 20 * n_per);
        let (mut sc, mut cc) = (0.0, 0.0);
        for k in 0..skip + n {
            let ph = 2.0 * PI * f * k as f64 / 2000.0;
            let y = filt.step(ph.sin() as f32) as f64;
            if k >= skip {
                sc += y * ph.sin();
                cc += y * ph.cos();
            }
        }
        let amp = 2.0 * (sc * sc + cc * cc).sqrt() / n as f64;
        let phase = cc.atan2(sc).to_degrees();
        let target = (2.0 * PI * f).sqrt();
        let db = 20.0 * (amp / target).log10();
        let own_lag = 0.5 * (PI * f / 2000.0).to_degrees();
        assert!(
            (phase - 45.0 + own_lag).abs() <= 3.0,
            "{f} Hz: phase {phase}"
        );
        if f <= 50.0 {
            assert!((phase - 45.0).abs() <= 3.0, "{f} Hz: phase {phase}");
        }
        assert!(db.abs() <= 1.0, "{f} Hz: {db} dB");
    }
}

/// The band table documented in the crate docs (lib.rs), alpha = 0.5, f_sc = 2 kHz.
const DOCUMENTED_BANDS: [(usize, f64, f64); 4] = [
    (2, BAND2.0, BAND2.1),
    (4, BAND4.0, BAND4.1),
    (6, BAND6.0, BAND6.1),
    (8, BAND8.0, BAND8.1),
];
const BAND2: (f64, f64) = (58.5, 108.0);
const BAND4: (f64, f64) = (15.7, 68.4);
const BAND6: (f64, f64) = (7.4, 66.1);
const BAND8: (f64, f64) = (4.3, 66.5);

#[test]
fn usable_bands_match_the_crate_docs() {
    for (order, lo, hi) in DOCUMENTED_BANDS {
        let (flo, fhi) = usable_band(order, 0.5, 2000.0).expect("a band");
        println!("order {order}: {flo:.2} .. {fhi:.1} Hz");
        // The documented figures are rounded to 3 significant digits; the grid step is 0.6 %.
        assert!(
            (flo / lo - 1.0).abs() < 0.02,
            "order {order}: lower edge {flo} vs {lo}"
        );
        assert!(
            (fhi / hi - 1.0).abs() < 0.02,
            "order {order}: upper edge {fhi} vs {hi}"
        );
    }
}
