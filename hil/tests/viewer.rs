//! viewer.html opens in headless Chromium without console errors; two
//! signals picked and a zoom asked by URL are what the plot shows, at every
//! row of the log; the zoom changes the plot and not the stick figure, a
//! later time changes the stick figure; a leg the run faulted is marked.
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
fn dump_dom(url: &str, profile: &Path) -> (String, String) {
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
    frame_hash: String,
    plot_hash: String,
}

fn load(page: &Path, fragment: &str, name: &str) -> Shown {
    let profile = common::scratch(&format!("viewer-profile-{name}"));
    std::fs::create_dir_all(&profile).unwrap();
    let url = format!(
        "file://{}#{fragment}",
        page.canonicalize().unwrap().display()
    );
    let (dom, log) = dump_dom(&url, &profile);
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
        frame_hash: get("data-frame-hash"),
        plot_hash: get("data-plot-hash"),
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
    let rows = std::fs::read_to_string(dir.join("ticks.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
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
}
