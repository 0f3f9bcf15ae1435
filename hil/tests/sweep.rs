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
    assert!(
        said.contains("100 points") && said.contains("the sweep has 100"),
        "{said}"
    );
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&csv).unwrap(),
        "the merge of the shards equals the unsharded table byte for byte"
    );
    // One shard alone: merged, but the missing points are named (exit 1).
    let half = scratch("sweep-merged-half").with_extension("csv");
    let out = hil(&[
        "sweep",
        "merge",
        a.join("sweep.csv").to_str().unwrap(),
        "-o",
        half.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("50 point(s) missing from the merged table: 1, 3, 5"),
        "{err}"
    );
    assert_eq!(rows(&half).len(), 51);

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
        "peak_torque_nm[0]",
        "--x",
        "controller.k_alpha[0]",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(std::fs::read_to_string(&svg)
        .unwrap()
        .contains("peak_torque_nm[0]"));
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
    // A value that is invalid in some point: the sweep is refused before it
    // starts, naming the point and the key; no folder is made.
    let out = hil(&[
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
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("2 of 4 sweep points have an invalid configuration"),
        "{err}"
    );
    assert!(
        err.contains("point 1 (") && err.contains("locomotion.gait"),
        "{err}"
    );
    assert!(!dir.exists(), "a refused sweep left a folder");
    // A valid point that cannot walk (an unreachable foot target) is a row.
    ok(&[
        "sweep",
        "--quiet",
        "--out",
        d,
        "--set-grid",
        "locomotion.step_length_m=[1.0,2.5]",
        "--duration",
        "0.1",
    ]);
    let t = rows(&dir.join("sweep.csv"));
    let h = &t[0];
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let status: Vec<&str> = t[1..].iter().map(|r| r[col("status")].as_str()).collect();
    assert_eq!(status, ["completed", "invalid"]);
    assert!(t[2][col("message")].contains("unreachable"));
    assert_eq!(t[2][col("distance_m")], "");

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

/// `hil sweep --shard auto` with a job array's variables (set on the child
/// only, never in this process): each task's folder `OUT/shard-i-of-N`, the
/// merge equal to the unsharded table; no array, or two that disagree, refused.
#[test]
fn shard_auto_takes_the_task_from_the_environment() {
    let grid = [
        "--set-grid",
        "controller.kp[0]=[1000,1500,2000]",
        "--duration",
        "0.25",
    ];
    let run = |out: &Path, env: &[(&str, &str)]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_hil"));
        c.args(["sweep", "--quiet", "--out", out.to_str().unwrap()])
            .args(["--shard", "auto"])
            .args(grid);
        for k in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_MAX",
            "SLURM_ARRAY_TASK_STEP",
            "SLURM_ARRAY_TASK_COUNT",
            "JOB_COMPLETION_INDEX",
        ] {
            c.env_remove(k);
        }
        c.envs(env.iter().copied()).output().expect("hil runs")
    };
    let whole = scratch("sweep-auto-whole");
    let mut args = vec!["sweep", "--quiet", "--out", whole.to_str().unwrap()];
    args.extend_from_slice(&grid);
    ok(&args);
    let arr = scratch("sweep-auto");
    // --array=3-5:2 (ids 3 and 5): tasks 0 and 1 of 2.
    for id in ["3", "5"] {
        let o = run(
            &arr,
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", "3"),
                ("SLURM_ARRAY_TASK_MAX", "5"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
            ],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let parts: Vec<String> = (0..2)
        .map(|i| {
            arr.join(format!("shard-{i}-of-2/sweep.csv"))
                .to_str()
                .unwrap()
                .to_string()
        })
        .collect();
    let merged = arr.join("sweep.csv");
    ok(&[
        "sweep",
        "merge",
        &parts[0],
        &parts[1],
        "-o",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(whole.join("sweep.csv")).unwrap()
    );
    // Kubernetes: the index and the count given as auto/N.
    let k8s = scratch("sweep-auto-k8s");
    let o = run(&k8s, &[("JOB_COMPLETION_INDEX", "1")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("auto/N"));
    let fresh = scratch("sweep-auto-none");
    let o = run(&fresh, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not in a job array"));
    let o = run(
        &fresh,
        &[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("JOB_COMPLETION_INDEX", "1"),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("Slurm says shard 0/2"));
    assert!(!fresh.exists(), "nothing was run");
}
