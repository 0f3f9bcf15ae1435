//! `locomotion.time_origin` (docs/MODEL.md section 3.5): on the paper's
//! clock (leg 1 touches down at t = 0) leg 1 first touches the ground within
//! 0.93-0.97 s in the friction-and-flexibility walk (issue 20), as leg 2
//! does in the default clock's walk; with the default (leg 1 lifts off at
//! t = 0) leg 1 lands at the end of its first transfer instead.

mod common;

use std::path::Path;

/// Column `name` of a run's ticks.csv, parsed here (not by hil).
fn column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse::<f64>().unwrap())
        .collect()
}

/// Time of leg `leg`'s first landing [s]: the first logged sample in
/// contact after one without, past the middle of its first planned transfer
/// (the contact that ends it; the feet settle onto the ground at t = 0).
fn first_touchdown(dir: &Path, leg: u8) -> f64 {
    let t = column(dir, "t");
    let c = column(dir, &format!("leg{leg}_contact"));
    let s = column(dir, &format!("leg{leg}_support_d"));
    let a = s.iter().position(|x| *x < 0.5).expect("a planned transfer");
    let b = (a..s.len()).find(|&k| s[k] > 0.5).unwrap_or(s.len() - 1);
    let middle = 0.5 * (t[a] + t[b]);
    (1..t.len())
        .find(|&k| t[k] > middle && c[k] > 0.5 && c[k - 1] < 0.5)
        .map(|k| t[k])
        .unwrap_or_else(|| panic!("leg {leg} never lands in {}", dir.display()))
}

#[test]
fn touchdown_origin_puts_leg_1s_first_contact_where_the_paper_puts_it() {
    let flexible = ["--joint", "flexible", "--duration", "1.1"];
    let td = common::scratch("time-origin-touchdown");
    let mut args = flexible.to_vec();
    args.extend(["--set", "locomotion.time_origin=touchdown"]);
    common::run(&td, &args);
    let lo = common::scratch("time-origin-liftoff");
    common::run(&lo, &flexible);

    let t1 = first_touchdown(&td, 1);
    assert!((0.93..=0.97).contains(&t1), "leg 1 first touches at {t1} s");
    // Control: the default clock lands leg 1 at the end of its first
    // transfer (planned t_T = 0.5 s), a whole t_S = 0.5 s earlier ...
    let t1_lo = first_touchdown(&lo, 1);
    assert!(
        t1_lo < 0.5,
        "default clock: leg 1 first touches at {t1_lo} s"
    );
    // ... and its leg 2, half a cycle later, lands when leg 1 does on the
    // paper's clock (the planar model's left and right legs are alike).
    let t2_lo = first_touchdown(&lo, 2);
    assert!(
        (t2_lo - t1).abs() <= 1e-3,
        "leg 2 (lift-off clock) at {t2_lo} s, leg 1 (touchdown clock) at {t1} s"
    );
    // The resolved configuration names the origin, so the run can be rebuilt.
    let resolved = std::fs::read_to_string(td.join("resolved.toml")).unwrap();
    assert!(
        resolved.contains("time_origin = \"touchdown\""),
        "{resolved}"
    );
    std::fs::remove_dir_all(&td).ok();
    std::fs::remove_dir_all(&lo).ok();
}
