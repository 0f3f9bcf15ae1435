//! The gait clock against an exact rational reference: the cycle count is
//! exact and the cycle fraction within one f32 rounding at every tick up to
//! u32::MAX (10^7 ticks and beyond), and whole periods repeat bit for bit.

use controller::{leg_phase, Gait, GaitClock, LegConfig, Planner};

/// `x = m 2^e` exactly (m an integer).
fn dyadic(x: f32) -> (i128, i32) {
    assert!(x.is_finite() && x > 0.0);
    let mut m = x as f64;
    let mut e = 0;
    while m.fract() != 0.0 {
        m *= 2.0;
        e -= 1;
    }
    (m as i128, e)
}

/// u = k V_F / (L_S f_sc) - phi as the exact fraction num / den (den > 0).
fn exact_u(k: u32, ls: f32, f: f32, v: f32, phase: f32) -> (i128, i128) {
    let (ml, el) = dyadic(ls);
    let (mf, ef) = dyadic(f);
    let (mv, ev) = dyadic(v);
    let a = ev - el - ef; // k V/(L f) = k mv 2^a / (ml mf)
    let (num_phi, e_phi) = if phase == 0.0 { (0, a) } else { dyadic(phase) };
    // u = n 2^e / (ml mf) with n an integer.
    let e = a.min(e_phi);
    let shl = |x: i128, s: i32| x.checked_mul(1i128 << s).expect("fits i128");
    let n = shl(i128::from(k) * mv, a - e) - shl(num_phi * ml * mf, e_phi - e);
    let (num, den) = if e >= 0 {
        (shl(n, e), ml * mf)
    } else {
        (n, shl(ml * mf, -e))
    };
    (num, den)
}

/// Every leg phase of every gait for 6 legs at beta = 0.5 and 0.35.
fn phases() -> Vec<f32> {
    let mut v = Vec::new();
    for gait in Gait::ALL {
        for beta in [0.5, 0.35] {
            for leg in 1..=6 {
                v.push(leg_phase(gait, leg, 6, beta));
            }
        }
    }
    v
}

/// (L_S, f_sc, V_F): the paper's (2,000 ticks per cycle) and cycles that are not whole.
const CYCLES: [(f32, f32, f32); 4] = [
    (1.0, 2000.0, 1.0),
    (1.0, 2000.0, 0.3),
    (0.37, 1500.0, 0.9),
    (0.8, 2000.0, 1.7),
];

const TICKS: [u32; 12] = [
    0,
    1,
    999,
    1000,
    1999,
    2000,
    10_000_000,
    10_000_001,
    123_456_789,
    1 << 31,
    u32::MAX - 1,
    u32::MAX,
];

#[test]
fn position_matches_the_exact_rational_at_every_tested_tick() {
    let mut checked = 0;
    for (ls, f, v) in CYCLES {
        for phase in phases() {
            let clock = GaitClock::new(ls, f, v, phase);
            let ticks = TICKS.iter().copied().chain((0..5000).map(|i| i * 2003 + 7));
            for k in ticks {
                let (num, den) = exact_u(k, ls, f, v, phase);
                let lap = num.div_euclid(den) + 1;
                let w_exact = num.rem_euclid(den) as f64 / den as f64;
                let pos = clock.at(k);
                let what = format!("L_S {ls} f_sc {f} V_F {v} phi {phase} tick {k}: {pos:?}");
                if pos.w == 0.0 && w_exact > 0.5 {
                    // Rounded up to the next cycle's start.
                    assert!(1.0 - w_exact < 1e-7, "{what}");
                    assert_eq!(i128::from(pos.lap), lap + 1, "{what}");
                } else {
                    assert_eq!(i128::from(pos.lap), lap, "{what}");
                    assert!(
                        (f64::from(pos.w) - w_exact).abs() <= 2f64.powi(-22),
                        "{what}"
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 400_000);
}

#[test]
fn whole_cycles_are_exact_to_the_nearest_f32() {
    // The paper's default: 2,000 ticks per cycle, phases 0 and 1/2.
    for leg in 1..=6 {
        let cfg = LegConfig::paper_default(leg, 6);
        let planner = Planner::new(&cfg);
        assert_eq!(planner.clock().cycle_ticks(), (2000, 1));
        for k in TICKS {
            let (num, den) = exact_u(k, 1.0, 2000.0, 1.0, planner.phase());
            let want = (num.rem_euclid(den) as f64 / den as f64) as f32;
            assert_eq!(planner.clock().at(k).w, want, "leg {leg} tick {k}");
        }
    }
}

#[test]
fn whole_periods_repeat_bit_for_bit() {
    for (ls, f, v) in CYCLES {
        for phase in phases() {
            let clock = GaitClock::new(ls, f, v, phase);
            let (p, q) = clock.cycle_ticks();
            let Ok(p32) = u32::try_from(p) else { continue };
            for k0 in [0u32, 17, 1234] {
                let a = clock.at(k0);
                let mut m = 1u32;
                while let Some(k) = m.checked_mul(p32).and_then(|d| d.checked_add(k0)) {
                    let b = clock.at(k);
                    assert_eq!(b.w.to_bits(), a.w.to_bits(), "tick {k}");
                    assert_eq!(u64::from(b.lap - a.lap), u64::from(m) * q, "tick {k}");
                    m = m.saturating_mul(3);
                }
            }
        }
    }
}

#[test]
fn the_plan_after_ten_million_ticks_is_the_plan_of_its_cycle_position() {
    for leg in 1..=6 {
        let cfg = LegConfig::paper_default(leg, 6);
        let planner = Planner::new(&cfg);
        for k in [0u32, 333, 1000, 1777] {
            // 10^7 ticks = 5,000 cycles of 2,000 ticks: the foot-hip vector repeats exactly.
            let (a, b) = (planner.at_tick(k), planner.at_tick(k + 10_000_000));
            assert_eq!(a.d, b.d, "leg {leg} tick {k}");
            assert_eq!(a.phase, b.phase);
            // The hip has walked exactly 5,000 steps (to f32 rounding of ~5 km).
            let walked = f64::from(b.hip.p[0]) - f64::from(a.hip.p[0]);
            assert!((walked - 5000.0).abs() < 1e-3, "{walked}");
        }
    }
}

#[test]
fn out_of_range_inputs_give_a_clock_not_a_panic() {
    for (ls, f, v, phase) in [
        (f32::NAN, 2000.0, 1.0, 0.0),
        (1.0, 2000.0, 0.0, 0.5),
        (1.0, f32::INFINITY, 1.0, 0.5),
        (1e30, 1e30, 1e-30, 0.25),
        (1.0, 2000.0, 1.0, f32::NAN),
        (1.0, 2000.0, 1.0, 1e-40),
        (1.0, 2000.0, 1.0, 0.999_999_94),
    ] {
        let clock = GaitClock::new(ls, f, v, phase);
        for k in TICKS {
            let pos = clock.at(k);
            assert!((0.0..1.0).contains(&pos.w), "{pos:?}");
        }
    }
}
