//! viewer.html opens in headless Chromium without console errors, and the
//! drawing changes between two times (`viewer.html#t=...`).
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

#[test]
fn viewer_loads_without_console_errors_and_the_drawing_moves() {
    let dir = common::scratch("viewer-run");
    common::run(&dir, &["--duration", "1.5"]);
    let page = dir.join("viewer.html");
    assert!(page.is_file(), "hil run writes viewer.html");
    let html = std::fs::read_to_string(&page).unwrap();
    for banned in ["http://", "https://", "<link", " src="] {
        assert!(
            !html.contains(banned),
            "the viewer must not load anything ({banned:?} found)"
        );
    }
    let mut hashes = Vec::new();
    for t in ["0.2", "1.2"] {
        let profile = common::scratch(&format!("viewer-profile-{t}"));
        std::fs::create_dir_all(&profile).unwrap();
        let url = format!("file://{}#t={t}", page.canonicalize().unwrap().display());
        let (dom, log) = dump_dom(&url, &profile);
        let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
        assert!(
            console.is_empty(),
            "console messages at t = {t}: {console:?}"
        );
        assert_eq!(attr(&dom, "data-errors"), None, "script errors at t = {t}");
        assert_eq!(
            attr(&dom, "data-ready"),
            Some("1"),
            "the viewer script ran to the end at t = {t}"
        );
        let shown: f64 = attr(&dom, "data-t").unwrap().parse().unwrap();
        let asked: f64 = t.parse().unwrap();
        assert!(
            (shown - asked).abs() < 0.01,
            "asked t = {asked}, shown {shown}"
        );
        hashes.push(
            attr(&dom, "data-frame-hash")
                .expect("canvas hash")
                .to_string(),
        );
        std::fs::remove_dir_all(&profile).ok();
    }
    assert_ne!(
        hashes[0], hashes[1],
        "the drawing at t = 0.2 s and 1.2 s is the same"
    );
}
