//! Issue 20's acceptance on the default walk: with the backlash gap closures located within
//! the plant step, the gear impact counts at 40 and 80 kHz differ by at most 10 %, at 20 and
//! 80 kHz by at most 15 %, and the energy ledger's drift falls as the rate rises.

mod common;

#[test]
fn default_walk_impact_counts_converge_with_the_plant_rate() {
    let runs: Vec<(f64, f64)> = [20000, 40000, 80000]
        .iter()
        .map(|r| {
            let dir = common::scratch(&format!("backlash-rate-{r}"));
            let set = format!("controller.plant_rate_hz={r}");
            let s = common::run(&dir, &["--set", &set]);
            assert_eq!(s["status"], "completed", "{r} Hz: {}", s["failure"]);
            let impacts = s["backlash_impacts"].as_u64().unwrap() as f64;
            let drift = s["energy_j"]["balance_drift"].as_f64().unwrap().abs();
            (impacts, drift)
        })
        .collect();
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    let n: Vec<f64> = runs.iter().map(|r| r.0).collect();
    assert!(n[2] > 500.0, "the walk has gear impacts: {n:?}");
    assert!(rel(n[1], n[2]) <= 0.10, "40 vs 80 kHz: {n:?}");
    assert!(rel(n[0], n[2]) <= 0.15, "20 vs 80 kHz: {n:?}");
    let d: Vec<f64> = runs.iter().map(|r| r.1).collect();
    assert!(
        d[1] < d[0] && d[2] < d[1],
        "drift falls with the rate: {d:?}"
    );
}
