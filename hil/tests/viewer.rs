//! viewer.html opens in headless Chromium without console errors; two
//! signals picked and a zoom asked by URL are what the plot shows, at every
//! row of the log; the zoom changes the plot and not the stick figure, a
//! later time changes the stick figure; a leg the run faulted is marked;
//! the gait diagram is the contact column; the sides split; the panel
//! takes the window's width.
//!
//! Needs Debian's `chromium` (`./dev setup` installs it); the test fails,
//! naming the command, if it is missing.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Loads the page at `url` and returns (dumped DOM, chromium's stderr).
/// Output goes to files, not pipes: the DOM is megabytes and chromium would
/// block on a full pipe while the test waits for it.
fn dump_dom(url: &str, profile: &Path, window: (u32, u32)) -> (String, String) {
    let out_path = profile.join("dom.html");
    let err_path = profile.join("stderr.txt");
    let file = |p: &Path| std::fs::File::create(p).expect("scratch file");
    let mut child = Command::new(testkit::chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=3000",
        ])
        .arg(format!("--window-size={},{}", window.0, window.1))
        .arg(format!(
            "--user-data-dir={}",
            profile.join("user-data").display()
        ))
        .arg("--dump-dom")
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::from(file(&out_path)))
        .stderr(Stdio::from(file(&err_path)))
        .spawn()
        .unwrap_or_else(|e| panic!("chromium does not start ({e}); run `./dev setup`"));
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(s) = child.try_wait().expect("waiting for chromium") {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish loading {url} within 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let dom = std::fs::read_to_string(&out_path).unwrap_or_default();
    let log = std::fs::read_to_string(&err_path).unwrap_or_default();
    assert!(status.success(), "chromium failed on {url}: {log}");
    (dom, log)
}

/// The value of `name="..."` in the dumped DOM.
fn attr<'a>(dom: &'a str, name: &str) -> Option<&'a str> {
    let key = format!("{name}=\"");
    let start = dom.find(&key)? + key.len();
    dom[start..].split('"').next()
}

/// One page load: what the page reports about itself.
struct Shown {
    t: f64,
    series: String,
    xrange: (f64, f64),
    points: usize,
    faulted: String,
    fault_from: String,
    frame_hash: String,
    plot_hash: String,
    gait: Vec<f64>,
    gait_runs: Vec<usize>,
    gait_hash: String,
    panels: String,
    robot_width: u32,
}

fn load(page: &Path, fragment: &str, name: &str) -> Shown {
    load_at(page, fragment, name, (1280, 900))
}

fn load_at(page: &Path, fragment: &str, name: &str, window: (u32, u32)) -> Shown {
    let profile = common::scratch(&format!("viewer-profile-{name}"));
    std::fs::create_dir_all(&profile).unwrap();
    let url = format!(
        "file://{}#{fragment}",
        page.canonicalize().unwrap().display()
    );
    let (dom, log) = dump_dom(&url, &profile, window);
    let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(
        console.is_empty(),
        "console messages at {fragment}: {console:?}"
    );
    assert_eq!(
        attr(&dom, "data-errors"),
        None,
        "script errors at {fragment}"
    );
    assert_eq!(
        attr(&dom, "data-ready"),
        Some("1"),
        "the viewer script ran to the end at {fragment}"
    );
    let get = |k: &str| {
        attr(&dom, k)
            .unwrap_or_else(|| panic!("{k} missing at {fragment}"))
            .to_string()
    };
    let xr = get("data-xrange");
    let (a, b) = xr.split_once(',').unwrap();
    std::fs::remove_dir_all(&profile).ok();
    Shown {
        t: get("data-t").parse().unwrap(),
        series: get("data-series"),
        xrange: (a.parse().unwrap(), b.parse().unwrap()),
        points: get("data-points").parse().unwrap(),
        faulted: attr(&dom, "data-faulted").unwrap_or("").to_string(),
        fault_from: attr(&dom, "data-fault-from").unwrap_or("").to_string(),
        frame_hash: get("data-frame-hash"),
        plot_hash: get("data-plot-hash"),
        gait: get("data-gait")
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect(),
        gait_runs: get("data-gait-runs")
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect(),
        gait_hash: get("data-gait-hash"),
        panels: get("data-panels"),
        robot_width: get("data-robot-width").parse().unwrap(),
    }
}

#[test]
fn viewer_plots_two_signals_zooms_follows_time_and_marks_a_faulted_leg() {
    let dir = common::scratch("viewer-run");
    // Leg 3 loses its link for 0.1 s from 0.6 s: its watchdog faults it.
    common::run(
        &dir,
        &[
            "--duration",
            "1.5",
            "--expect-faults",
            "--fault",
            "silence_leg=3",
            "--fault",
            "silence_from_s=0.6",
            "--fault",
            "silence_duration_s=0.1",
        ],
    );
    let page = dir.join("viewer.html");
    assert!(page.is_file(), "hil run writes viewer.html");
    let html = std::fs::read_to_string(&page).unwrap();
    for banned in [
        "<link",
        " src=",
        "fetch(",
        "XMLHttpRequest",
        "import(",
        "@import",
        "url(",
        "WebSocket",
    ] {
        assert!(
            !html.contains(banned),
            "the viewer must not load anything ({banned:?} found)"
        );
    }
    let csv = std::fs::read_to_string(dir.join("ticks.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    // Each leg's stance share and stance spells, from `contact`.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (mut share, mut spells) = (Vec::new(), Vec::new());
    for leg in 1..=6 {
        let c = header
            .iter()
            .position(|h| *h == format!("leg{leg}_contact"))
            .unwrap();
        let on: Vec<bool> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(c).unwrap() == "1")
            .collect();
        share.push(on.iter().filter(|x| **x).count() as f64 / rows as f64);
        spells.push(
            (0..on.len())
                .filter(|&k| on[k] && (k == 0 || !on[k - 1]))
                .count(),
        );
    }
    let two = "signals=leg1_fy,leg2_theta1";
    let whole = load(&page, &format!("t=0.2&{two}"), "whole");
    let zoomed = load(&page, &format!("t=0.2&{two}&zoom=0.5,1.0"), "zoomed");
    let later = load(&page, &format!("t=1.2&{two}&zoom=0.5,1.0"), "later");
    for s in [&whole, &zoomed, &later] {
        assert_eq!(
            s.series, "leg1_fy,leg2_theta1",
            "the two signals are plotted"
        );
        assert_eq!(s.points, rows, "the plot has every row of ticks.csv");
    }
    assert!((whole.t - 0.2).abs() < 0.01 && (later.t - 1.2).abs() < 0.01);
    assert!(
        whole.xrange.0 <= 0.001 && whole.xrange.1 >= 1.49,
        "unzoomed: the whole run {:?}",
        whole.xrange
    );
    assert!(
        (zoomed.xrange.0 - 0.5).abs() < 1e-3 && (zoomed.xrange.1 - 1.0).abs() < 1e-3,
        "zoomed to 0.5-1.0 s: {:?}",
        zoomed.xrange
    );
    assert_ne!(
        whole.plot_hash, zoomed.plot_hash,
        "the zoom changed the plot"
    );
    assert_eq!(
        whole.frame_hash, zoomed.frame_hash,
        "the zoom did not change the stick figure (same t)"
    );
    assert_ne!(
        zoomed.frame_hash, later.frame_hash,
        "the drawing at t = 0.2 s and 1.2 s is the same"
    );
    let s = common::summary(&dir);
    assert_eq!(s["status"], "faulted", "{s}");
    assert_eq!(whole.faulted, "", "no leg is faulted at 0.2 s");
    assert_eq!(later.faulted, "3", "leg 3 is marked faulted at 1.2 s");
    // One time per fault: the leg's own (summary.json's tick), also while
    // the plant had not yet heard of it (before its seen_tick).
    let f = &s["faults"][0];
    let (tick, seen) = (
        f["tick"].as_f64().unwrap(),
        f["seen_tick"].as_f64().unwrap(),
    );
    assert!(tick < seen, "the silenced leg's fault is heard late: {f}");
    assert_eq!(whole.fault_from, format!("3:{:.4}", tick / 2000.0));
    let unheard = load(
        &page,
        &format!("t={}&{two}", (tick + seen) / 2.0 / 2000.0),
        "unheard",
    );
    assert_eq!(unheard.faulted, "3", "faulted before the plant heard of it");
    // The gait diagram is the contact column: its stance share and its
    // stance bars per leg are those of ticks.csv, and its time line moves.
    for (k, (js, csv)) in whole.gait.iter().zip(&share).enumerate() {
        assert!(
            (js - csv).abs() <= 0.0005 + 1e-9,
            "leg {}: stance share {js} against ticks.csv's {csv}",
            k + 1
        );
    }
    assert!(
        share.iter().all(|&x| x > 0.2 && x < 0.95),
        "the legs step: {share:?}"
    );
    assert_eq!(whole.gait_runs, spells, "stance bars per leg");
    assert!(spells.iter().all(|&n| n >= 2), "{spells:?}");
    assert_eq!(
        whole.gait_hash, zoomed.gait_hash,
        "the plot's zoom is not the gait diagram's"
    );
    assert_ne!(
        zoomed.gait_hash, later.gait_hash,
        "the gait diagram's time line moves"
    );
    // Split by default: the left side's legs in one panel, the right's in the other.
    assert_eq!(whole.panels, "1,3,5|2,4,6");
    let one = load(&page, &format!("t=0.2&{two}&split=0"), "one-view");
    assert_eq!(one.panels, "2,4,6,1,3,5", "one view, the right legs behind");
    assert_ne!(
        one.frame_hash, whole.frame_hash,
        "the split is another picture"
    );
    // The panel takes the window's width (the page's margins aside).
    let wide = load_at(&page, &format!("t=0.2&{two}"), "wide", (1700, 900));
    assert!(
        wide.robot_width > whole.robot_width + 300
            && (1600..=1700).contains(&wide.robot_width)
            && (1180..=1280).contains(&whole.robot_width),
        "panel {} px in a 1700 px window, {} px in a 1280 px one",
        wide.robot_width,
        whole.robot_width
    );
}
