//! `hil plan` writes the references the leg controllers follow: every
//! leg's joint angles are the run's `legN_thetaJ_d` of ticks.csv, cell for
//! cell, and the rates are the angles' derivative (a central difference of
//! the written angles agrees to within the curvature over one tick).

mod common;

fn table(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn the_plan_is_the_runs_references_and_their_rates() {
    let dir = common::scratch("plan");
    let plan = dir.join("plan.csv");
    let set = "run.duration_s=0.5";
    let out = common::hil(&["plan", "--set", set, "--out", plan.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = dir.join("run");
    common::run(&run, &["--set", set]);
    let (ph, pr) = table(&plan);
    let (th, tr) = table(&run.join("ticks.csv"));
    assert_eq!(pr.len(), 1000, "one row per tick of 0.5 s at 2 kHz");
    assert_eq!(pr.len(), tr.len());
    let at = |h: &[String], n: &str| h.iter().position(|x| x == n).unwrap();
    let mut worst: f64 = 0.0;
    for leg in 1..=6 {
        for j in 1..=2 {
            let name = format!("leg{leg}_theta{j}_d");
            let (a, b) = (at(&ph, &name), at(&th, &name));
            for (k, (p, t)) in pr.iter().zip(&tr).enumerate() {
                assert_eq!(p[a], t[b], "tick {k}: {name}");
            }
            let rate = at(&ph, &format!("leg{leg}_theta{j}_dot_d"));
            let x = |row: &[String]| row[a].parse::<f64>().unwrap();
            for w in pr.windows(3) {
                let diff = (x(&w[2]) - x(&w[0])) * 2000.0 / 2.0;
                let v: f64 = w[1][rate].parse().unwrap();
                worst = worst.max((diff - v).abs());
            }
        }
    }
    assert!(
        worst < 0.05,
        "rates against the angles' central difference: {worst} rad/s"
    );
    let bad = common::hil(&[
        "plan",
        "--set",
        "run.duration_s=-1",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("run.duration_s"));
}
