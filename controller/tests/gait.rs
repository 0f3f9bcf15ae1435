//! The phase table of MODEL.md section 3, written out for n = 4 and n = 6, and support counts.

use controller::gait::{in_support, leg_phase, min_support_count, support_count};
use controller::Gait;

const S: f32 = 1.0 / 6.0;

fn check(gait: Gait, n: u8, beta: f32, want: &[f32]) {
    for (i, &w) in want.iter().enumerate() {
        let got = leg_phase(gait, i as u8 + 1, n, beta);
        assert!(
            (got - w).abs() < 1e-6,
            "{} n={n} beta={beta} leg {}: {got} vs {w}",
            gait.name(),
            i + 1
        );
    }
}

#[test]
fn phase_table_n4_beta_06() {
    // Left legs 1, 3 (pairs m = 0, 1); right legs 2, 4 half a cycle later.
    check(Gait::Wg, 4, 0.6, &[0.0, 0.5, 0.6, 0.1]);
    check(Gait::Bw, 4, 0.6, &[0.0, 0.5, 0.4, 0.9]);
    check(Gait::Ephc, 4, 0.6, &[0.0, 0.5, 0.75, 0.25]);
    check(Gait::Bephc, 4, 0.6, &[0.0, 0.5, 0.25, 0.75]);
    check(Gait::Epfc, 4, 0.6, &[0.0, 0.5, 0.5, 0.0]);
    check(Gait::Bepfc, 4, 0.6, &[0.0, 0.5, 0.5, 0.0]);
}

#[test]
fn phase_table_n6_beta_06() {
    check(Gait::Wg, 6, 0.6, &[0.0, 0.5, 0.6, 0.1, 0.2, 0.7]);
    check(Gait::Bw, 6, 0.6, &[0.0, 0.5, 0.4, 0.9, 0.8, 0.3]);
    check(
        Gait::Ephc,
        6,
        0.6,
        &[0.0, 0.5, 5.0 * S, 2.0 * S, 4.0 * S, S],
    );
    check(
        Gait::Bephc,
        6,
        0.6,
        &[0.0, 0.5, S, 4.0 * S, 2.0 * S, 5.0 * S],
    );
    check(
        Gait::Epfc,
        6,
        0.6,
        &[0.0, 0.5, 4.0 * S, S, 2.0 * S, 5.0 * S],
    );
    check(
        Gait::Bepfc,
        6,
        0.6,
        &[0.0, 0.5, 2.0 * S, 5.0 * S, 4.0 * S, S],
    );
}

#[test]
fn wave_gait_at_half_duty_is_the_tripod() {
    check(Gait::Wg, 6, 0.5, &[0.0, 0.5, 0.5, 0.0, 0.0, 0.5]);
    // Legs 1, 4, 5 in transfer together, then 2, 3, 6.
    for w in [0.1f32, 0.25, 0.4] {
        let t: Vec<u8> = (1..=6)
            .filter(|&l| !in_support(Gait::Wg, l, 6, 0.5, w))
            .collect();
        assert_eq!(t, vec![1, 4, 5], "w = {w}");
        let t: Vec<u8> = (1..=6)
            .filter(|&l| !in_support(Gait::Wg, l, 6, 0.5, w + 0.5))
            .collect();
        assert_eq!(t, vec![2, 3, 6], "w = {}", w + 0.5);
    }
    assert_eq!(min_support_count(Gait::Wg, 6, 0.5), 3);
}

#[test]
fn support_counts_per_instant() {
    // WG, n = 6, beta = 0.6, phases [0, .5, .6, .1, .2, .7], transfer lasts 0.4 of a cycle.
    // w = 0.05: legs 1 ([0, .4)) and 6 ([.7, 1.1)) in transfer.
    assert_eq!(support_count(Gait::Wg, 6, 0.6, 0.05), 4);
    // w = 0.45: legs 4 ([.1, .5)) and 5 ([.2, .6)) in transfer.
    assert_eq!(support_count(Gait::Wg, 6, 0.6, 0.45), 4);
    // w = 0.15: legs 1, 4 in transfer; w = 0.3: legs 1, 4, 5.
    assert_eq!(support_count(Gait::Wg, 6, 0.6, 0.15), 4);
    assert_eq!(support_count(Gait::Wg, 6, 0.6, 0.3), 3);
    assert_eq!(min_support_count(Gait::Wg, 6, 0.6), 3);
    // The paper's EPFC at beta = 0.35, phases [0, .5, 2/3, 1/6, 1/3, 5/6], transfer 0.65:
    // at w = 0.1 only legs 4 and 5 are on the ground: allowed, and reported.
    assert_eq!(support_count(Gait::Epfc, 6, 0.35, 0.1), 2);
    assert!(min_support_count(Gait::Epfc, 6, 0.35) < 3);
    // Quadruped WG at beta = 0.75 (phases [0, .5, .75, .25]): one leg up at a time.
    for w in [0.1f32, 0.3, 0.6, 0.9] {
        assert_eq!(support_count(Gait::Wg, 4, 0.75, w), 3, "w = {w}");
    }
    assert_eq!(min_support_count(Gait::Wg, 4, 0.75), 3);
    // Octopod support is well defined too.
    assert_eq!(min_support_count(Gait::Wg, 8, 0.5), 4);
}

#[test]
fn names_round_trip() {
    for g in Gait::ALL {
        assert_eq!(Gait::parse(g.name()), Some(g));
        assert_eq!(Gait::parse(&g.name().to_uppercase()), Some(g));
    }
    assert_eq!(Gait::parse("tripod"), None);
    assert_eq!(
        controller::Trajectory::parse("sine"),
        Some(controller::Trajectory::Sine)
    );
}
