//! `hil sweep`: a 100-point sweep, its two shards merged byte for byte,
//! resumption, failed points as rows, bad keys refused before any run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn hil(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hil"))
        .args(args)
        .output()
        .expect("the hil binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = hil(args);
    assert!(
        out.status.success(),
        "hil {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// 5 x 5 x 2 x 2 = 100 points of 0.25 s each.
const GRID: [&str; 10] = [
    "--set-grid",
    "controller.kp[0]=[1000,1250,1500,1750,2000]",
    "--range",
    "controller.k_alpha[0]=100:500:5",
    "--set-grid",
    "locomotion.gait=wg,epfc",
    "--set-grid",
    "locomotion.duty_factor=[0.5,0.6]",
    "--duration",
    "0.25",
];

fn sweep(out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["sweep", "--quiet", "--out", out.to_str().unwrap()];
    args.extend_from_slice(&GRID);
    args.extend_from_slice(extra);
    ok(&args)
}

fn rows(csv: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(csv).unwrap();
    text.lines().map(hil_report::sweep::table::fields).collect()
}

#[test]
fn hundred_points_and_the_merge_of_two_shards_is_the_whole() {
    let whole = scratch("sweep-whole");
    let said = sweep(&whole, &[]);
    assert!(said.contains("100 points in the sweep"), "{said}");
    let csv = whole.join("sweep.csv");
    let table = rows(&csv);
    assert_eq!(table.len(), 101, "header + 100 rows");
    let h = &table[0];
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    // Row order is the point order: the first key slowest, the last fastest.
    for (i, r) in table[1..].iter().enumerate() {
        assert_eq!(r[0], i.to_string());
        assert_eq!(r.len(), h.len());
        assert_eq!(r[col("status")], "completed", "point {i}: {r:?}");
        assert_eq!(r[col("log_sha256")].len(), 64);
        assert_eq!(r[col("ticks")], "500");
    }
    // --set-grid axes in order, then the --range axis (fastest).
    assert_eq!(table[1][col("controller.k_alpha[0]")], "100");
    assert_eq!(table[2][col("controller.k_alpha[0]")], "200");
    assert_eq!(table[5][col("locomotion.duty_factor")], "0.5");
    assert_eq!(table[6][col("locomotion.duty_factor")], "0.6");
    assert_eq!(table[11][col("locomotion.gait")], "epfc");
    assert_eq!(table[100][col("controller.kp[0]")], "2000");
    assert_eq!(table[100][col("controller.k_alpha[0]")], "500");
    // Gains matter: the swept points do not all walk alike.
    let foot: Vec<f64> = table[1..]
        .iter()
        .map(|r| r[col("tracking.foot_rms_m")].parse().unwrap())
        .collect();
    assert!(foot.iter().all(|x| x.is_finite() && *x > 0.0));
    let (lo, hi) = foot
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)));
    assert!(hi > 1.2 * lo, "{lo} .. {hi}");
    // Only what the sweep needs is kept per point.
    let run0 = whole.join("runs").join("00000000");
    assert!(run0.join("summary.json").exists());
    assert!(!run0.join("ticks.csv").exists() && !run0.join("bus.log").exists());

    let (a, b) = (scratch("sweep-shard0"), scratch("sweep-shard1"));
    let said = sweep(&a, &["--shard", "0/2", "--jobs", "1"]);
    assert!(said.contains("50 in this shard"), "{said}");
    sweep(&b, &["--shard", "1/2"]);
    assert_eq!(rows(&a.join("sweep.csv")).len(), 51);
    let merged = scratch("sweep-merged").with_extension("csv");
    let said = ok(&[
        "sweep",
        "merge",
        b.join("sweep.csv").to_str().unwrap(),
        a.join("sweep.csv").to_str().unwrap(),
        "-o",
        merged.to_str().unwrap(),
    ]);
    assert!(said.contains("100 points"), "{said}");
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&csv).unwrap(),
        "the merge of the shards equals the unsharded table byte for byte"
    );

    // A heat-map and a line plot of the table, with the best point named.
    let png = whole.join("heat.png");
    let said = ok(&[
        "sweep",
        "plot",
        csv.to_str().unwrap(),
        "--x",
        "controller.kp[0]",
        "--y",
        "controller.k_alpha[0]",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(said.contains("25 of 25 cells"), "{said}");
    let best = foot.iter().copied().fold(f64::MAX, f64::min);
    assert!(said.contains(&format!("= {best} at point")), "{said}");
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let said = ok(&[
        "sweep",
        "plot",
        csv.to_str().unwrap(),
        "--x",
        "controller.kp[0]",
        "--y",
        "controller.k_alpha[0]",
        "--where",
        "controller.kp[0]<=1500",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(said.contains("15 of 25 cells"), "{said}");
    let svg = whole.join("line.svg");
    ok(&[
        "sweep",
        "plot",
        csv.to_str().unwrap(),
        "--index",
        "peak_torque_hip_nm",
        "--x",
        "controller.k_alpha[0]",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains("peak_torque_hip_nm"));
}

#[test]
fn resumption_skips_the_points_already_done() {
    let args = |out: &Path| -> Vec<String> {
        [
            "sweep",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
            "--set-grid",
            "controller.kp[0]=[1200,1600,2000]",
            "--set-grid",
            "locomotion.gait=wg,bw",
            "--duration",
            "0.2",
        ]
        .map(String::from)
        .to_vec()
    };
    let run = |a: &[String], extra: &[&str]| {
        let mut v: Vec<&str> = a.iter().map(String::as_str).collect();
        v.extend_from_slice(extra);
        ok(&v)
    };
    let fresh = scratch("sweep-fresh");
    run(&args(&fresh), &[]);
    let dir = scratch("sweep-resume");
    let said = run(&args(&dir), &["--shard", "1/3"]);
    assert!(said.contains("2 run now, 0 already done"), "{said}");
    // Mark a done point: if it were run again, the mark would vanish.
    let p1 = dir.join("points").join("00000001.csv");
    let marked = std::fs::read_to_string(&p1)
        .unwrap()
        .replace(",completed,", ",completed-marked,");
    std::fs::write(&p1, &marked).unwrap();
    let csv = dir.join("sweep.csv");
    let text: String = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .map(|l| {
            let l = if l.starts_with("1,") {
                l.replace(",completed,", ",completed-marked,")
            } else {
                l.to_string()
            };
            l + "\n"
        })
        .collect();
    std::fs::write(&csv, text).unwrap();
    let said = run(&args(&dir), &[]);
    assert!(said.contains("4 run now, 2 already done"), "{said}");
    let resumed = std::fs::read_to_string(&csv).unwrap();
    assert!(
        resumed.contains(",completed-marked,"),
        "point 1 was skipped"
    );
    let said = run(&args(&dir), &[]);
    assert!(said.contains("0 run now, 6 already done"), "{said}");
    // Apart from the mark, the resumed table is the fresh one.
    assert_eq!(
        resumed.replace(",completed-marked,", ",completed,"),
        std::fs::read_to_string(fresh.join("sweep.csv")).unwrap()
    );
    // Another sweep into the same folder is refused.
    let mut other = args(&dir);
    other[5] = "controller.kp[0]=[1200,1600]".into();
    let v: Vec<&str> = other.iter().map(String::as_str).collect();
    let out = hil(&v);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("different sweep"));
}

#[test]
fn failed_points_are_rows_and_bad_keys_are_refused_before_any_run() {
    let dir = scratch("sweep-failures");
    let d = dir.to_str().unwrap();
    ok(&[
        "sweep",
        "--quiet",
        "--out",
        d,
        "--set-grid",
        "locomotion.step_length_m=[1.0,2.5]",
        "--set-grid",
        "locomotion.gait=wg,zz",
        "--duration",
        "0.1",
    ]);
    let t = rows(&dir.join("sweep.csv"));
    let h = &t[0];
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let status: Vec<&str> = t[1..].iter().map(|r| r[col("status")].as_str()).collect();
    assert_eq!(status, ["completed", "invalid", "invalid", "invalid"]);
    assert!(t[2][col("message")].contains("locomotion.gait"));
    assert!(t[3][col("message")].contains("unreachable"));
    assert_eq!(t[3][col("distance_m")], "");

    for (flag, bad, named) in [
        ("--set-grid", "controller.kpp=[1,2]", "controller.kpp"),
        ("--set-grid", "locomotion.gait=zz,yy", "locomotion.gait"),
        ("--range", "controller.k_alpha[0]=1:2", "lo:hi:n"),
        ("--set-grid", "run.mode=realtime", "lockstep"),
    ] {
        let fresh = scratch("sweep-badkey");
        let out = hil(&["sweep", "--out", fresh.to_str().unwrap(), flag, bad]);
        assert_eq!(out.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(named), "{bad}: {err}");
        assert!(!fresh.exists(), "{bad}: nothing was run");
    }
    let out = hil(&[
        "sweep",
        "--out",
        d,
        "--shard",
        "2/2",
        "--set-grid",
        "locomotion.gait=wg",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--shard"));
}
